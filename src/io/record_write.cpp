// The streaming writer of the formats whose file is a text header then one record per point (PLY, PCD): the
// header once the first chunk shows the fields, then each chunk's points as they come, as binary records or
// text rows. Records are per point, so the bytes do not depend on how the points are split into chunks.
#include "record_codec.hpp"

#include <algorithm>

namespace indoormap::io::detail {

namespace {

class RecordWriter final : public CloudWriter::Impl {
public:
    RecordWriter(const std::filesystem::path& path, const PointCloud& layout, std::size_t points,
                 const WriteOptions& options, RecordFileFormat format)
        : file_(path), layout_(layout.slice(0, std::min<std::size_t>(1, layout.size()))), options_(options),
          format_(format), points_(points) {
        streamed = true;
    }
    void append(const PointCloud& chunk) override {
        if (!started_) start(chunk);
        if (options_.encoding == Encoding::Ascii) write_text_rows(file_, chunk, columns_);
        else write_binary_records(file_, chunk, columns_, record_size_);
    }
    void commit() override {
        if (!started_) start(layout_);
        file_.commit();
    }

private:
    void start(const PointCloud& fields) {
        columns_ = format_.columns(fields, record_size_);
        file_.write(format_.header(columns_, points_, options_));
        started_ = true;
    }

    AtomicFile file_;
    PointCloud layout_;
    WriteOptions options_;
    RecordFileFormat format_;
    std::size_t points_ = 0, record_size_ = 0;
    std::vector<Column> columns_;
    bool started_ = false;
};

}  // namespace

std::unique_ptr<CloudWriter::Impl> make_record_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                      std::size_t count, const WriteOptions& options,
                                                      RecordFileFormat format) {
    return std::make_unique<RecordWriter>(path, layout, count, options, format);
}

}  // namespace indoormap::io::detail
