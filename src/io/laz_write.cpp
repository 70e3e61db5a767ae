// LAZ writer: the LAS writer's records (LAS 1.4 format 6, 7 with colour, extra bytes as byte14) compressed
// with LASzip's layered compressor in chunks of 50,000 points. Appended points are held as records until a
// batch of chunks is full; the batch's chunks are encoded in parallel (each one starts from fresh models) and
// written in order. The chunk table follows the last chunk, its offset is patched in after the header. Chunks
// always start at multiples of 50,000 points, so the bytes depend neither on the appends nor on the threads.
#include "binary.hpp"
#include "las_internal.hpp"
#include "laz_items.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>

namespace indoormap::io::detail {

namespace {

using laz::Item;
using laz::ItemType;

constexpr std::uint32_t kChunkPoints = 50000;

std::vector<Item> items_for(const LasLayoutOut& l) {
    std::vector<Item> items = {{ItemType::Point14, 30, 3}};
    if (l.format == 7) items.push_back({ItemType::Rgb14, 6, 3});
    const std::size_t extra = l.record_length - kLasBaseSize[std::size_t(l.format)];
    if (extra > 0) items.push_back({ItemType::Byte14, std::uint16_t(extra), 3});
    return items;
}

// The "laszip encoded" VLR (record 22204): compressor 3 (layered, chunked), arithmetic coder, the item list.
std::vector<std::byte> laszip_vlr(const std::vector<Item>& items) {
    const std::size_t body = 34 + 6 * items.size();
    std::vector<std::byte> v(54 + body, std::byte{0});
    const char user[] = "laszip encoded", description[] = "indoormap LAZ";
    std::memcpy(v.data() + 2, user, sizeof user - 1);
    store<std::uint16_t>(v.data() + 18, 22204);
    store<std::uint16_t>(v.data() + 20, std::uint16_t(body));
    std::memcpy(v.data() + 22, description, sizeof description - 1);
    std::byte* b = v.data() + 54;
    store<std::uint16_t>(b, 3);      // compressor: layered chunked
    store<std::uint16_t>(b + 2, 0);  // coder: arithmetic
    b[4] = std::byte{3};             // the LASzip version whose format this is (3.4 r3)
    b[5] = std::byte{4};
    store<std::uint16_t>(b + 6, 3);
    store<std::uint32_t>(b + 8, 0);
    store<std::uint32_t>(b + 12, kChunkPoints);
    store<std::int64_t>(b + 16, -1);  // no special EVLRs
    store<std::int64_t>(b + 24, -1);
    store<std::uint16_t>(b + 32, std::uint16_t(items.size()));
    for (std::size_t i = 0; i < items.size(); ++i) {
        store<std::uint16_t>(b + 34 + 6 * i, std::uint16_t(items[i].type));
        store<std::uint16_t>(b + 36 + 6 * i, items[i].size);
        store<std::uint16_t>(b + 38 + 6 * i, items[i].version);
    }
    return v;
}

void append(std::vector<std::uint8_t>& out, const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    out.insert(out.end(), b, b + n);
}

// One chunk: its first record raw, the point count, every layer's size, then the layers.
std::vector<std::uint8_t> encode_chunk(const std::vector<Item>& items, const std::uint8_t* records, std::size_t points,
                                       std::size_t rl) {
    std::vector<std::unique_ptr<laz::LayeredEncoder>> enc;
    std::uint32_t context = 0;
    std::size_t off = 0;
    std::vector<std::size_t> offsets;
    for (const Item& it : items) {
        enc.push_back(laz::make_layered_encoder(it));
        offsets.push_back(off);
        enc.back()->init(records + off, context);
        off += it.size;
    }
    for (std::size_t i = 1; i < points; ++i)
        for (std::size_t k = 0; k < enc.size(); ++k) enc[k]->write(records + i * rl + offsets[k], context);
    std::vector<std::uint8_t> out;
    append(out, records, rl);
    const auto count = std::uint32_t(points);
    append(out, &count, 4);
    std::vector<std::vector<std::uint8_t>> layers;
    for (auto& e : enc)
        for (auto& l : e->layers()) layers.push_back(std::move(l));
    for (const auto& l : layers) {
        const auto size = std::uint32_t(l.size());
        append(out, &size, 4);
    }
    for (const auto& l : layers) append(out, l.data(), l.size());
    return out;
}

// The chunk table: version 0, the number of chunks, each chunk's byte size predicted from the previous one.
std::vector<std::uint8_t> chunk_table(const std::vector<std::uint32_t>& sizes) {
    std::vector<std::uint8_t> out;
    const std::uint32_t head[2] = {0, std::uint32_t(sizes.size())};
    append(out, head, 8);
    laz::ArithEncoder enc;
    laz::IntegerCodec ic(32, 2);
    std::uint32_t last = 0;
    for (const std::uint32_t size : sizes) {
        ic.compress(enc, std::int32_t(last), std::int32_t(size), 1);
        last = size;
    }
    enc.done();
    append(out, enc.bytes().data(), enc.bytes().size());
    return out;
}

// Chunks encoded together: a few per thread, so that memory stays at a few chunks' records.
std::size_t batch_chunks() {
    const std::size_t threads = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    return std::clamp<std::size_t>(4 * threads, 4, 64);
}

class LazSink final : public LasPointSink {
public:
    LazSink(const LasLayoutOut& layout, std::size_t count, AtomicFile& file)
        : layout_(layout), items_(items_for(layout)), file_(file), table_offset_at_(file.size()),
          batch_points_(batch_chunks() * kChunkPoints) {
        const std::uint64_t placeholder = 0;
        file_.write(&placeholder, 8);
        records_.resize(std::min(batch_points_, count) * layout_.record_length);
    }
    void add(const PointCloud& chunk) override {
        for (std::size_t first = 0; first < chunk.size();) {
            const std::size_t n = std::min(chunk.size() - first, batch_points_ - held_);
            encode(chunk, first, n);
            held_ += n;
            first += n;
            if (held_ == batch_points_) flush();
        }
    }
    void finish() override {
        flush();
        const std::uint64_t table_at = file_.size();
        const std::vector<std::uint8_t> table = chunk_table(sizes_);
        file_.write(table.data(), table.size());
        file_.write_at(table_offset_at_, &table_at, 8);
    }

private:
    // Points [first, first + n) of the chunk as records after the ones held (records are independent).
    void encode(const PointCloud& chunk, std::size_t first, std::size_t n) {
        if ((held_ + n) * layout_.record_length > records_.size()) records_.resize((held_ + n) * layout_.record_length);
        std::byte* out = records_.data() + held_ * layout_.record_length;
        const std::size_t rl = layout_.record_length;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
            las_encode_records(chunk, layout_, first + r.begin(), r.size(), out + r.begin() * rl);
        });
    }
    // The held records as chunks of kChunkPoints (the last one shorter only at the end of the points).
    void flush() {
        const std::size_t rl = layout_.record_length;
        std::vector<std::vector<std::uint8_t>> chunks((held_ + kChunkPoints - 1) / kChunkPoints);
        tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
            const std::size_t first = c * kChunkPoints, count = std::min<std::size_t>(kChunkPoints, held_ - first);
            const auto* records = reinterpret_cast<const std::uint8_t*>(records_.data() + first * rl);
            chunks[c] = encode_chunk(items_, records, count, rl);
        });
        for (const auto& c : chunks) {
            file_.write(c.data(), c.size());
            sizes_.push_back(std::uint32_t(c.size()));
        }
        held_ = 0;
    }

    LasLayoutOut layout_;
    std::vector<Item> items_;
    AtomicFile& file_;
    std::uint64_t table_offset_at_;
    std::size_t batch_points_, held_ = 0;
    std::vector<std::byte> records_;
    std::vector<std::uint32_t> sizes_;
};

}  // namespace

std::vector<std::byte> laszip_vlr_for(const LasLayoutOut& layout) { return laszip_vlr(items_for(layout)); }

std::unique_ptr<LasPointSink> make_laz_sink(const LasLayoutOut& layout, std::size_t count, AtomicFile& file) {
    return std::make_unique<LazSink>(layout, count, file);
}

}  // namespace indoormap::io::detail
