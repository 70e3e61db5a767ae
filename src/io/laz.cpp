// LAZ (LASzip-compressed LAS) reader: the laszip VLR says how the points are compressed, the chunk table
// where each chunk of points starts, and every chunk decodes on its own — so chunks decode in parallel
// (TBB), each into LAS records that go through the LAS reader's own conversion (LasCloudBuilder). A LAZ file
// therefore gives exactly the cloud its uncompressed LAS twin gives.
//
// Read: compressors 1-3 (pointwise, pointwise chunked, layered chunked), point formats 0-3 (point10,
// gpstime11, rgb12, byte, all version 2) and 6-8 (point14, rgb14, rgbnir14, byte14, version 3), fixed and
// variable chunk sizes (COPC files are LAZ 1.4 with variable chunks). Not read: waveform packets (formats
// 4, 5, 9, 10), the version-1 items of LASzip 1.x, files whose writer never wrote the chunk table.
#include "binary.hpp"
#include "las_internal.hpp"
#include "laz_chunks.hpp"
#include "laz_items.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace indoormap::io::detail {

namespace {

using laz::Corrupt;
using laz::Item;
using laz::ItemType;

enum Compressor : std::uint16_t { kNone = 0, kPointwise = 1, kPointwiseChunked = 2, kLayeredChunked = 3 };

template <class T>
T le(const std::byte* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

LazInfo parse_laszip_vlr(const std::string& path, const LasHeader& h) {
    if (h.laszip_vlr == nullptr)
        throw InputError(path, "the point format says LAZ but the file has no 'laszip encoded' VLR");
    const std::byte* v = h.laszip_vlr;
    if (h.laszip_vlr_size < 34) throw InputError(path, "the laszip VLR is too short");
    LazInfo info;
    info.compressor = le<std::uint16_t>(v);
    const auto coder = le<std::uint16_t>(v + 2);
    info.chunk_size = le<std::uint32_t>(v + 12);
    const auto n_items = le<std::uint16_t>(v + 32);
    if (coder != 0) throw InputError(path, fmt::format("LAZ coder {} is unknown (0, arithmetic, is read)", coder));
    if (info.compressor > kLayeredChunked)
        throw InputError(path, fmt::format("LAZ compressor {} is unknown", info.compressor));
    if (34 + std::size_t(n_items) * 6 > h.laszip_vlr_size)
        throw InputError(path, fmt::format("the laszip VLR lists {} items but holds {} bytes", n_items, h.laszip_vlr_size));
    for (std::size_t i = 0; i < n_items; ++i) {
        const std::byte* q = v + 34 + 6 * i;
        info.items.push_back({ItemType(le<std::uint16_t>(q)), le<std::uint16_t>(q + 2), le<std::uint16_t>(q + 4)});
    }
    if (info.compressor != kPointwise && info.chunk_size == 0) throw InputError(path, "the laszip VLR gives a chunk size of 0");
    return info;
}

// The items a record of this format and length is made of, in record order; the file's list must be this
// one, or its items would not line up with the LAS record layout.
std::vector<std::pair<ItemType, std::size_t>> expected_items(int format, std::size_t record_length) {
    using T = ItemType;
    static const std::vector<std::pair<T, std::size_t>> base[11] = {
        {{T::Point10, 20}},
        {{T::Point10, 20}, {T::GpsTime11, 8}},
        {{T::Point10, 20}, {T::Rgb12, 6}},
        {{T::Point10, 20}, {T::GpsTime11, 8}, {T::Rgb12, 6}},
        {{T::Point10, 20}, {T::GpsTime11, 8}, {T::WavePacket13, 29}},
        {{T::Point10, 20}, {T::GpsTime11, 8}, {T::Rgb12, 6}, {T::WavePacket13, 29}},
        {{T::Point14, 30}},
        {{T::Point14, 30}, {T::Rgb14, 6}},
        {{T::Point14, 30}, {T::RgbNir14, 8}},
        {{T::Point14, 30}, {T::WavePacket14, 29}},
        {{T::Point14, 30}, {T::RgbNir14, 8}, {T::WavePacket14, 29}}};
    auto items = base[format];
    const std::size_t extra = record_length - kLasBaseSize[std::size_t(format)];
    if (extra > 0) items.push_back({format >= 6 ? T::Byte14 : T::Byte, extra});
    return items;
}

void check_items(const std::string& path, const LasHeader& h, const LazInfo& info) {
    const auto want = expected_items(h.format, h.record_length);
    bool same = want.size() == info.items.size();
    for (std::size_t i = 0; same && i < want.size(); ++i)
        same = info.items[i].type == want[i].first && info.items[i].size == want[i].second;
    if (!same)
        throw InputError(path, fmt::format("the laszip VLR's {} items do not make up a point of format {} ({} bytes)",
                                           info.items.size(), h.format, h.record_length));
    for (const Item& it : info.items)
        if (it.type == ItemType::WavePacket13 || it.type == ItemType::WavePacket14)
            throw InputError(path, fmt::format("LAZ point format {} holds waveform packets, which are not read", h.format));
    const bool layered = info.compressor == kLayeredChunked;
    if (layered != (h.format >= 6))
        throw InputError(path, fmt::format("LAZ compressor {} does not go with point format {}", info.compressor, h.format));
}

}  // namespace


namespace {

// Points are decoded a batch at a time into a small buffer that stays in cache, and each batch goes to
// `emit(records, first point of the chunk in it, count)` before the next is decoded.
constexpr std::size_t kBatchBytes = 32 * 1024;

struct RecordBatch {
    explicit RecordBatch(std::size_t record_length)
        : points(std::max<std::size_t>(1, kBatchBytes / record_length)),
          bytes(new std::uint8_t[points * record_length]) {}  // not zeroed: every record is written whole
    std::size_t points;
    std::unique_ptr<std::uint8_t[]> bytes;
};

// A chunk's `points` records a batch at a time: the first (raw, already in `out`) and then each one
// `read(record)` decodes, every batch handed to `emit` when full.
template <class Read, class Emit>
void decode_in_batches(RecordBatch& batch, std::size_t points, std::size_t record_length, Read&& read, Emit&& emit) {
    std::uint8_t* out = batch.bytes.get();
    for (std::size_t first = 0; first < points; first += batch.points) {
        const std::size_t n = std::min(batch.points, points - first);
        for (std::size_t j = first == 0 ? 1 : 0; j < n; ++j) read(out + j * record_length);
        emit(out, first, n);
    }
}

// A chunk of the pointwise compressors: the first point raw, then one arithmetic stream for all items.
template <class Emit>
void decode_pointwise_chunk(const LazInfo& info, const std::byte* p, const std::byte* end, std::size_t points,
                            std::size_t record_length, Emit&& emit) {
    std::vector<std::unique_ptr<laz::PointwiseDecoder>> items;
    std::vector<std::size_t> offsets;
    std::size_t off = 0;
    for (const Item& it : info.items) {
        items.push_back(laz::make_pointwise_decoder(it));
        offsets.push_back(off);
        off += it.size;
    }
    RecordBatch batch(record_length);
    std::uint8_t* out = batch.bytes.get();
    std::memcpy(out, p, record_length);
    for (std::size_t k = 0; k < items.size(); ++k) items[k]->init(out + offsets[k]);
    laz::ArithDecoder dec;
    if (points > 1) dec.init(p + record_length, end);
    decode_in_batches(
        batch, points, record_length,
        [&](std::uint8_t* rec) {
            for (std::size_t k = 0; k < items.size(); ++k) items[k]->read(dec, rec + offsets[k]);
        },
        emit);
}

// The layer sizes of a layered chunk, after its raw first point at q: the number of points, then every item's
// layer sizes, checked against the `rest` bytes of the chunk after that point (then the layers themselves,
// item by item).
std::vector<std::size_t> layer_sizes(const std::byte* q, std::size_t rest, std::size_t points, std::size_t n_layers) {
    if (rest < 4 + 4 * n_layers) throw Corrupt("the chunk is too short for its layer sizes");
    const auto count = le<std::uint32_t>(q);
    if (count != points) throw Corrupt(fmt::format("the chunk says {} points where the chunk table says {}", count, points));
    std::vector<std::size_t> sizes(n_layers);
    std::size_t left = rest - 4 - 4 * n_layers;
    for (std::size_t i = 0; i < n_layers; ++i) {
        sizes[i] = le<std::uint32_t>(q + 4 + 4 * i);
        if (sizes[i] > left) throw Corrupt("a layer runs past the end of its chunk");
        left -= sizes[i];
    }
    return sizes;
}

std::vector<laz::Layer> chunk_layers(const std::byte* q, const std::byte* end, std::size_t points, std::size_t n_layers) {
    const std::vector<std::size_t> sizes = layer_sizes(q, std::size_t(end - q), points, n_layers);
    std::vector<laz::Layer> layers(n_layers);
    const std::byte* body = q + 4 + 4 * n_layers;
    for (std::size_t i = 0; i < n_layers; ++i) {
        layers[i] = {body, sizes[i]};
        body += sizes[i];
    }
    return layers;
}

// A chunk of the layered compressor: the first point raw, then the layers (chunk_layers).
template <class Emit>
void decode_layered_chunk(const LazInfo& info, const std::byte* p, const std::byte* end, std::size_t points,
                          std::size_t record_length, Emit&& emit) {
    std::vector<std::unique_ptr<laz::LayeredDecoder>> items;
    std::vector<std::size_t> offsets;
    std::size_t off = 0, n_layers = 0;
    for (const Item& it : info.items) {
        items.push_back(laz::make_layered_decoder(it));
        offsets.push_back(off);
        off += it.size;
        n_layers += items.back()->layer_count();
    }
    const std::vector<laz::Layer> layers = chunk_layers(p + record_length, end, points, n_layers);
    RecordBatch batch(record_length);
    std::uint8_t* out = batch.bytes.get();
    std::memcpy(out, p, record_length);
    std::uint32_t context = 0;
    std::size_t first_layer = 0;
    for (std::size_t k = 0; k < items.size(); ++k) {
        const std::size_t nl = items[k]->layer_count();
        items[k]->init(out + offsets[k], std::span<const laz::Layer>(layers.data() + first_layer, nl), context);
        first_layer += nl;
    }
    decode_in_batches(
        batch, points, record_length,
        [&](std::uint8_t* rec) {
            for (std::size_t k = 0; k < items.size(); ++k) items[k]->read(rec + offsets[k], context);
        },
        emit);
}

}  // namespace

LazInfo laz_info(const std::string& path, const LasHeader& h) {
    LazInfo info = parse_laszip_vlr(path, h);
    check_items(path, h, info);
    return info;
}

void decode_laz_chunk(const std::string& path, const LasHeader& h, const LazInfo& info,
                      const std::vector<LazChunk>& chunks, std::size_t c, const std::byte* p, const LazRecordSink& emit) {
    const LazChunk& ch = chunks[c];
    const std::size_t rl = h.record_length;
    try {
        if (info.compressor == kLayeredChunked) decode_layered_chunk(info, p, p + ch.bytes, std::size_t(ch.points), rl, emit);
        else decode_pointwise_chunk(info, p, p + ch.bytes, std::size_t(ch.points), rl, emit);
    } catch (const Corrupt& e) {
        throw InputError(path, fmt::format("corrupt LAZ chunk {} of {} (points {} to {}): {}", c, chunks.size(),
                                           ch.first_point, ch.first_point + ch.points - 1, e.what()));
    }
}

std::vector<std::size_t> laz_layer_sizes(const std::string& path, const LasHeader& h, const LazInfo& info,
                                         const std::vector<LazChunk>& chunks, std::size_t c, const std::byte* p,
                                         std::size_t available) {
    std::size_t n_layers = 0;
    for (const Item& it : info.items) n_layers += laz::make_layered_decoder(it)->layer_count();
    const LazChunk& ch = chunks[c];
    const std::size_t rl = h.record_length;
    try {
        if (ch.bytes < rl) throw Corrupt("the chunk is too short for its first point");
        if (available < std::min<std::size_t>(ch.bytes, rl + 4 + 4 * n_layers))
            throw std::logic_error("laz_layer_sizes: the bytes given stop before the layer sizes");
        return layer_sizes(p + rl, std::size_t(ch.bytes) - rl, std::size_t(ch.points), n_layers);
    } catch (const Corrupt& e) {
        throw InputError(path, fmt::format("corrupt LAZ chunk {} of {} (points {} to {}): {}", c, chunks.size(),
                                           ch.first_point, ch.first_point + ch.points - 1, e.what()));
    }
}

CloudFile read_laz_points(const MappedFile& file, const LasHeader& h, const ReadOptions& options) {
    const std::string& path = file.path();
    const LazInfo info = laz_info(path, h);
    const std::string encoding = fmt::format("LAZ {}.{} format {}", h.major, h.minor, h.format);
    if (h.count == 0) return LasCloudBuilder(h, 0, nullptr).finish(path, options, encoding);
    const std::vector<LazChunk> chunks = laz_chunk_table(file, h, info.compressor, info.chunk_size);
    // The first point of the first chunk is stored raw: it picks the cloud's origin as in the LAS reader.
    LasCloudBuilder builder(h, std::size_t(h.count), file.data() + chunks.front().offset);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t c = r.begin(); c < r.end(); ++c) {
            const std::size_t first_point = std::size_t(chunks[c].first_point);
            decode_laz_chunk(path, h, info, chunks, c, file.data() + chunks[c].offset,
                             [&](const std::uint8_t* recs, std::size_t first, std::size_t n) {
                                 builder.add(reinterpret_cast<const std::byte*>(recs), first_point + first, n);
                             });
        }
    });
    return builder.finish(path, options, encoding);
}

}  // namespace indoormap::io::detail
