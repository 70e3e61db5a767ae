// LAZ writer: the LAS writer's records (LAS 1.4 format 6, 7 with colour, extra bytes as byte14) compressed
// with LASzip's layered compressor in chunks of 50,000 points. Chunks are encoded in parallel (each one
// starts from fresh models), then written in order with the chunk table after them.
#include "binary.hpp"
#include "las_internal.hpp"
#include "laz_items.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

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
std::vector<std::uint8_t> chunk_table(const std::vector<std::vector<std::uint8_t>>& chunks) {
    std::vector<std::uint8_t> out;
    const std::uint32_t head[2] = {0, std::uint32_t(chunks.size())};
    append(out, head, 8);
    laz::ArithEncoder enc;
    laz::IntegerCodec ic(32, 2);
    std::uint32_t last = 0;
    for (const auto& c : chunks) {
        ic.compress(enc, std::int32_t(last), std::int32_t(c.size()), 1);
        last = std::uint32_t(c.size());
    }
    enc.done();
    append(out, enc.bytes().data(), enc.bytes().size());
    return out;
}

}  // namespace

void write_laz_points(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
    const LasLayoutOut layout = las_layout_for(path, cloud, options);
    const std::vector<Item> items = items_for(layout);
    const std::vector<std::byte> header = las_header_bytes(cloud, layout, laszip_vlr(items), true);
    const std::size_t n = cloud.size(), rl = layout.record_length;
    std::vector<std::vector<std::uint8_t>> chunks((n + kChunkPoints - 1) / kChunkPoints);
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        const std::size_t first = c * kChunkPoints, count = std::min<std::size_t>(kChunkPoints, n - first);
        std::vector<std::byte> records(count * rl);
        las_encode_records(cloud, layout, first, count, records.data());
        chunks[c] = encode_chunk(items, reinterpret_cast<const std::uint8_t*>(records.data()), count, rl);
    });
    std::uint64_t table_at = header.size() + 8;
    for (const auto& c : chunks) table_at += c.size();
    AtomicFile f(path);
    f.write(header.data(), header.size());
    f.write(&table_at, 8);
    for (const auto& c : chunks) f.write(c.data(), c.size());
    const std::vector<std::uint8_t> table = chunk_table(chunks);
    f.write(table.data(), table.size());
    f.commit();
}

}  // namespace indoormap::io::detail
