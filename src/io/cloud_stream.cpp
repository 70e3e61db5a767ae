// CloudReader and CloudWriter: the format's streaming implementation where it has one, else the whole-file one.
#include "indoormap/io/cloud_stream.hpp"

#include "stream_impl.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace indoormap::io {

namespace detail {

namespace {

class WholeFileReader final : public CloudReader::Impl {
public:
    WholeFileReader(const std::filesystem::path& path, const ReadOptions& options) : file_(read_cloud(path, options)) {
        header.points = file_.cloud.size() + file_.dropped_invalid + file_.dropped_flagged;
        header.origin = file_.cloud.origin;
        header.viewpoint = file_.viewpoint;
        header.encoding = file_.encoding;
        header.scans = file_.scans;
        dropped_invalid = file_.dropped_invalid;
        dropped_flagged = file_.dropped_flagged;
    }
    bool next(PointCloud& chunk, std::size_t max_points) override {
        const std::size_t n = file_.cloud.size();
        const std::size_t end = std::min(n, at_ + max_points);
        chunk = file_.cloud.slice(at_, end);
        at_ = end;
        return !chunk.empty();
    }

private:
    CloudFile file_;
    std::size_t at_ = 0;
};

class WholeFileWriter final : public CloudWriter::Impl {
public:
    WholeFileWriter(const std::filesystem::path& path, const PointCloud& layout, const WriteOptions& options)
        : path_(path), options_(options) {
        cloud_.origin = layout.origin;  // the fields come with the chunks
    }
    void append(const PointCloud& chunk) override { cloud_.append(chunk); }
    void commit() override { write_cloud(path_, cloud_, options_); }

private:
    std::filesystem::path path_;
    PointCloud cloud_;
    WriteOptions options_;
};

}  // namespace

std::unique_ptr<CloudReader::Impl> make_whole_file_reader(const std::filesystem::path& path, const ReadOptions& options) {
    return std::make_unique<WholeFileReader>(path, options);
}

std::unique_ptr<CloudWriter::Impl> make_whole_file_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                          const WriteOptions& options) {
    return std::make_unique<WholeFileWriter>(path, layout, options);
}

}  // namespace detail

CloudReader::CloudReader(const std::filesystem::path& path, const ReadOptions& options)
    : impl_(detail::make_whole_file_reader(path, options)) {}
CloudReader::~CloudReader() = default;
const CloudHeader& CloudReader::header() const { return impl_->header; }
bool CloudReader::next(PointCloud& chunk, std::size_t max_points) {
    if (max_points == 0) throw std::invalid_argument("CloudReader::next: max_points must be positive");
    return impl_->next(chunk, max_points);
}
std::size_t CloudReader::dropped_invalid() const { return impl_->dropped_invalid; }
std::size_t CloudReader::dropped_flagged() const { return impl_->dropped_flagged; }
bool CloudReader::streamed() const { return impl_->streamed; }

CloudWriter::CloudWriter(const std::filesystem::path& path, const PointCloud& layout, std::size_t count, const Bounds&,
                         const WriteOptions& options)
    : impl_(detail::make_whole_file_writer(path, layout, options)) {
    impl_->count = count;
}
CloudWriter::~CloudWriter() = default;
void CloudWriter::append(const PointCloud& chunk) {
    impl_->appended += chunk.size();
    if (impl_->appended > impl_->count)
        throw std::logic_error(fmt::format("CloudWriter: {} points appended, more than the {} announced", impl_->appended, impl_->count));
    impl_->append(chunk);
}
void CloudWriter::commit() {
    if (impl_->appended != impl_->count)
        throw std::logic_error(fmt::format("CloudWriter: {} points appended of the {} announced", impl_->appended, impl_->count));
    impl_->commit();
    impl_->committed = true;
}
bool CloudWriter::streamed() const { return impl_->streamed; }

}  // namespace indoormap::io
