// CloudReader and CloudWriter: the format's streaming implementation where it has one, else the whole-file one.
// Read chunk by chunk: binary PLY, binary PCD, LAS, LAZ, E57 (e57_stream.cpp: scan after scan, a chunk's
// records decoded in parallel batches) and XYZ text (xyz.cpp: a chunk's lines parsed in parallel a window at
// a time). Read whole (WholeFileReader): ascii PLY and PCD, binary_compressed PCD (one LZF block).
#include "indoormap/io/cloud_stream.hpp"

#include "binary.hpp"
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
        : path_(path), cloud_(layout.slice(0, 0)), options_(options) {}  // its origin and extra fields
    void append(const PointCloud& chunk) override { cloud_.append(chunk); }
    void commit() override { write_cloud(path_, cloud_, options_); }

private:
    std::filesystem::path path_;
    PointCloud cloud_;
    WriteOptions options_;
};

}  // namespace

ChunkLayout layout_of(const PointCloud& chunk) {
    ChunkLayout l{chunk.field_names(), {}};
    for (const auto& f : chunk.extra) l.extra_types.push_back(f.type);
    return l;
}

bool is_layout(const PointCloud& chunk, const ChunkLayout& layout) {
    return !chunk.empty() && !layout.names.empty() && layout_of(chunk) == layout;
}

StreamedReader::StreamedReader(std::string path, bool drop) : path_(std::move(path)), drop_(drop) { streamed = true; }

bool StreamedReader::next(PointCloud& chunk, std::size_t max_points) {
    while (at_ < header.points) {
        const std::size_t first = at_, count = std::min(max_points, header.points - at_);
        decode(chunk, first, count);
        at_ += count;
        dropped_invalid += check_finite(chunk, path_, drop_, first, false);
        if (!chunk.empty()) return true;
    }
    chunk = PointCloud{};
    chunk.origin = header.origin;
    return false;
}

namespace {

std::unique_ptr<CloudReader::Impl> make_reader(const std::filesystem::path& path, const ReadOptions& options) {
    const CloudFormat format = format_for_path(path);
    sniff(path, format);
    std::unique_ptr<CloudReader::Impl> streamed;
    if (format == CloudFormat::Ply) streamed = make_ply_reader(path, options);
    else if (format == CloudFormat::Pcd) streamed = make_pcd_reader(path, options);
    else if (format == CloudFormat::Las) streamed = make_las_reader(path, options);
    else if (format == CloudFormat::E57) streamed = make_e57_reader(path, options);
    else if (format == CloudFormat::Xyz) streamed = make_xyz_reader(path, options);
    return streamed ? std::move(streamed) : make_whole_file_reader(path, options);
}

}  // namespace

std::unique_ptr<CloudReader::Impl> make_whole_file_reader(const std::filesystem::path& path, const ReadOptions& options) {
    return std::make_unique<WholeFileReader>(path, options);
}

std::unique_ptr<CloudWriter::Impl> make_whole_file_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                          const WriteOptions& options) {
    return std::make_unique<WholeFileWriter>(path, layout, options);
}

void write_as_one_chunk(std::unique_ptr<CloudWriter::Impl> writer, const PointCloud& cloud) {
    if (!cloud.empty()) writer->append(cloud);
    writer->commit();
}

}  // namespace detail

CloudReader::CloudReader(const std::filesystem::path& path, const ReadOptions& options)
    : impl_(detail::make_reader(path, options)) {}
CloudReader::~CloudReader() = default;
const CloudHeader& CloudReader::header() const { return impl_->header; }
bool CloudReader::next(PointCloud& chunk, std::size_t max_points) {
    if (max_points == 0) throw std::invalid_argument("CloudReader::next: max_points must be positive");
    return impl_->next(chunk, max_points);
}
std::size_t CloudReader::dropped_invalid() const { return impl_->dropped_invalid; }
std::size_t CloudReader::dropped_flagged() const { return impl_->dropped_flagged; }
bool CloudReader::streamed() const { return impl_->streamed; }

namespace {

// The format's streaming writer. XYZ (text rows: it could stream as PLY ascii does) and E57 (its XML section,
// written last, names every scan's byte ranges) stay on the whole-file writer for now: their chunks are
// gathered and written at commit, so memory grows with the cloud.
std::unique_ptr<CloudWriter::Impl> make_writer(const std::filesystem::path& path, const PointCloud& layout,
                                               std::size_t count, const Bounds& bounds, const WriteOptions& options) {
    switch (format_for_path(path)) {
        case CloudFormat::Ply: return detail::make_ply_writer(path, layout, count, options);
        case CloudFormat::Pcd: return detail::make_pcd_writer(path, layout, count, options);
        case CloudFormat::Las: return detail::make_las_writer(path, layout, count, bounds, options);
        case CloudFormat::Xyz:
        case CloudFormat::E57: break;
    }
    return detail::make_whole_file_writer(path, layout, options);
}

std::string extras_of(const PointCloud& c) {
    std::string s;
    for (const auto& f : c.extra) s += fmt::format(" {}:{}", f.name, int(f.type));
    return s;
}

// The fields a chunk carries, as a string to compare and to print.
std::string fields_of(const PointCloud& c) {
    std::string s = "x y z";
    if (c.has_intensity()) s += " intensity";
    if (c.has_rgb()) s += " rgb";
    if (c.has_time()) s += " time";
    if (c.has_scan_id()) s += " scan_id";
    if (c.has_classification()) s += " classification";
    return s + extras_of(c);
}

// The chunk expressed in `origin`, as PointCloud::append re-expresses the points it appends.
PointCloud in_origin(const PointCloud& chunk, const Eigen::Vector3d& origin) {
    PointCloud c = chunk;
    c.move_origin(origin);
    return c;
}

}  // namespace

CloudWriter::CloudWriter(const std::filesystem::path& path, const PointCloud& layout, std::size_t count,
                         const Bounds& bounds, const WriteOptions& options)
    : impl_(make_writer(path, layout, count, bounds, options)) {
    impl_->count = count;
    impl_->origin = layout.origin;
    impl_->extras = extras_of(layout);
    if (!layout.empty()) impl_->fields = fields_of(layout);
}
CloudWriter::~CloudWriter() = default;
void CloudWriter::append(const PointCloud& chunk) {
    if (impl_->committed) throw std::logic_error("CloudWriter: append after commit");
    const std::size_t total = impl_->appended + chunk.size();
    if (total > impl_->count)
        throw std::logic_error(fmt::format("CloudWriter: {} points appended, more than the {} announced", total, impl_->count));
    if (chunk.empty()) return;
    chunk.check_consistent();
    const std::string fields = fields_of(chunk);
    if (extras_of(chunk) != impl_->extras)
        throw std::logic_error(fmt::format("CloudWriter: a chunk's fields ({}) lack or add extra fields of the layout's ({})",
                                           fields, impl_->extras));
    if (!impl_->fields.empty() && fields != impl_->fields)
        throw std::logic_error(fmt::format("CloudWriter: a chunk's fields ({}) differ from the first chunk's ({})", fields,
                                           impl_->fields));
    impl_->fields = fields;
    // A refused chunk is not counted: the writer holds the chunks before it, and may take another.
    if (chunk.origin == impl_->origin) impl_->append(chunk);
    else impl_->append(in_origin(chunk, impl_->origin));
    impl_->appended = total;
}
void CloudWriter::commit() {
    if (impl_->committed) throw std::logic_error("CloudWriter: committed twice");
    if (impl_->appended != impl_->count)
        throw std::logic_error(fmt::format("CloudWriter: {} points appended of the {} announced", impl_->appended, impl_->count));
    impl_->commit();
    impl_->committed = true;
}
bool CloudWriter::streamed() const { return impl_->streamed; }

}  // namespace indoormap::io
