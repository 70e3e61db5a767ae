#include "record_stream.hpp"

#include "binary.hpp"

namespace indoormap::io::detail {

namespace {

class RecordReader final : public StreamedReader {
public:
    RecordReader(RecordBody body, CloudHeader h, bool drop)
        : StreamedReader(body.file->path(), drop), body_(std::move(body)) {
        header = std::move(h);
        header.points = body_.count;
        if (body_.count > 0) {
            std::vector<std::byte> first(body_.stride);
            body_.file->read_at(body_.offset, body_.stride, first.data());
            header.origin = origin_of_record(first.data(), body_.columns, body_.swap);
        }
    }

protected:
    void decode(PointCloud& chunk, std::size_t first, std::size_t count) override {
        const RecordBody& b = body_;
        prepare_chunk(chunk, b.columns, columns_, layout_, count);
        chunk.origin = header.origin;
        for_each_record_block(
            *b.file, b.offset + first * b.stride, b.stride, count,
            [&](const std::byte* recs, std::size_t at, std::size_t n) { decode_records(recs, b.stride, at, n, columns_, b.swap, chunk); },
            buffer_);
    }

private:
    RecordBody body_;
    std::vector<Column> columns_;
    ChunkLayout layout_;
    Array<std::byte> buffer_;
};

}  // namespace

std::unique_ptr<CloudReader::Impl> make_record_reader(RecordBody body, CloudHeader header, bool drop) {
    return std::make_unique<RecordReader>(std::move(body), std::move(header), drop);
}

}  // namespace indoormap::io::detail
