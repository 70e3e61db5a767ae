// Internal: LASzip's item codecs — how each part of a point record (the point10/point14 core, GPS time, RGB,
// NIR, extra bytes) is predicted from the previous point and coded. Two families:
//  - pointwise (LASzip 2, compressor 2; point formats 0-5): all items of a chunk share one arithmetic
//    stream, item by item, point by point (laz_point10.cpp);
//  - layered (LASzip 3, compressor 3; point formats 6-10): each field group has its own stream ("layer")
//    in the chunk, and the scanner channel selects one of four contexts (laz_point14.cpp).
// Every chunk starts with its first point stored raw; the codecs start from it.
#pragma once

#include "laz_arith.hpp"
#include "laz_integer.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

namespace indoormap::io::laz {

static_assert(std::endian::native == std::endian::little, "the LAZ codec reads and writes little-endian records");

/// Item types of the laszip VLR's item list.
enum class ItemType : std::uint16_t {
    Byte = 0, Point10 = 6, GpsTime11 = 7, Rgb12 = 8, WavePacket13 = 9,
    Point14 = 10, Rgb14 = 11, RgbNir14 = 12, WavePacket14 = 13, Byte14 = 14
};

struct Item {
    ItemType type;
    std::uint16_t size;
    std::uint16_t version;
};

template <class T>
inline T get(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
template <class T>
inline void put(std::uint8_t* p, T v) {
    std::memcpy(p, &v, sizeof v);
}

/// The three-of-five running median LASzip predicts coordinate differences with.
struct Median5 {
    std::int32_t v[5] = {0, 0, 0, 0, 0};
    bool high = true;
    std::int32_t get() const { return v[2]; }
    /// Drops the largest value (while `high`) or the smallest, and puts x in order: the five sorted values
    /// LASzip's insertion gives (equal values are interchangeable), computed with min/max instead of its
    /// data-dependent branches. The end to drop next switches when x falls on the other side of the median.
    void add(std::int32_t x) {
        const std::int32_t* keep = high ? v : v + 1;
        const std::int32_t a0 = keep[0], a1 = keep[1], a2 = keep[2], a3 = keep[3];
        high = high ? x < v[2] : x <= v[2];
        v[0] = std::min(a0, x);
        v[1] = std::max(a0, std::min(a1, x));
        v[2] = std::max(a1, std::min(a2, x));
        v[3] = std::max(a2, std::min(a3, x));
        v[4] = std::max(a3, x);
    }
};

/// GPS time prediction state: four sequences (for interleaved pulses from several mirrors or scanners), each
/// with its last time and its last 32-bit time difference.
struct GpsTimeState {
    std::uint32_t last = 0, next = 0;
    std::uint64_t time[4] = {0, 0, 0, 0};  // the double's bits, predicted as integers
    std::int32_t diff[4] = {0, 0, 0, 0};
    std::int32_t extreme[4] = {0, 0, 0, 0};
};

/// The GPS time coder of gpstime11 v2 (`layered` false) and of point14 v3's gps_time layer (true); the two
/// differ only in their symbol codes. Encoding is v3 only.
class GpsTimeCoder {
public:
    explicit GpsTimeCoder(bool layered);
    /// Start a chunk (or a scanner channel) from its first point's time.
    void start(std::uint64_t first_time);
    std::uint64_t read(ArithDecoder& dec);
    void write(ArithEncoder& enc, std::uint64_t time);

private:
    bool read_after_zero_diff(ArithDecoder& dec);
    bool read_after_diff(ArithDecoder& dec);
    void read_full(ArithDecoder& dec);
    void write_full(ArithEncoder& enc, std::uint64_t time);
    void write_multiple(ArithEncoder& enc, std::int32_t diff);
    std::uint32_t other_sequence(std::uint64_t time) const;
    std::int32_t times(std::int32_t multi) const;
    void count_extreme(std::int32_t diff);

    bool layered_;
    std::uint32_t code_full_;
    GpsTimeState s_;
    SymbolModel multi_, zero_diff_;
    IntegerCodec ic_{32, 9};
};

/// Models for RGB as both families code it: which bytes changed, and per byte the change from a prediction.
struct RgbModels {
    SymbolModel used{128};
    SymbolModel diff[6] = {SymbolModel(256), SymbolModel(256), SymbolModel(256),
                           SymbolModel(256), SymbolModel(256), SymbolModel(256)};
};
void decode_rgb(ArithDecoder& dec, RgbModels& m, const std::uint16_t last[3], std::uint16_t out[3]);
void encode_rgb(ArithEncoder& enc, RgbModels& m, const std::uint16_t last[3], const std::uint16_t rgb[3]);

// ---- pointwise family -------------------------------------------------------------------------------

class PointwiseDecoder {
public:
    virtual ~PointwiseDecoder() = default;
    /// Start a chunk from its first (raw) point's bytes of this item.
    virtual void init(const std::uint8_t* raw) = 0;
    /// Decode the next point's bytes of this item into `out`.
    virtual void read(ArithDecoder& dec, std::uint8_t* out) = 0;
};
/// Throws Corrupt for an item type or version this reader does not decode.
std::unique_ptr<PointwiseDecoder> make_pointwise_decoder(const Item& item);

// ---- layered family ---------------------------------------------------------------------------------

/// One layer of a chunk: its bytes in the mapped file.
struct Layer {
    const std::byte* begin = nullptr;
    std::size_t size = 0;
};

class LayeredDecoder {
public:
    virtual ~LayeredDecoder() = default;
    /// How many layer sizes this item stores in the chunk header.
    virtual std::size_t layer_count() const = 0;
    /// Start a chunk: its first raw point's bytes of this item and this item's layers. The point14 item sets
    /// `context` (the scanner channel); the others follow it.
    virtual void init(const std::uint8_t* raw, std::span<const Layer> layers, std::uint32_t& context) = 0;
    virtual void read(std::uint8_t* out, std::uint32_t& context) = 0;
};
std::unique_ptr<LayeredDecoder> make_layered_decoder(const Item& item);

/// Encoders of the layered family (the LAZ writer writes formats 6-8). Each layer's encoder is finished
/// into its bytes by layers().
class LayeredEncoder {
public:
    virtual ~LayeredEncoder() = default;
    virtual void init(const std::uint8_t* raw, std::uint32_t& context) = 0;
    virtual void write(const std::uint8_t* item, std::uint32_t& context) = 0;
    /// Finish the chunk: the bytes of each layer, in the file's order (empty when a field never changed).
    virtual std::vector<std::vector<std::uint8_t>> layers() = 0;
};
std::unique_ptr<LayeredEncoder> make_layered_encoder(const Item& item);

// Tables shared by the coders of both families (laz_point10.cpp).
extern const std::uint8_t kNumberReturnMap[8][8];
extern const std::uint8_t kNumberReturnMap6[16][16];
/// How deep a return is in its pulse (|n - r|), capped at 7: the context of z predictions.
inline std::uint32_t number_return_level8(std::uint32_t n, std::uint32_t r) {
    const std::uint32_t d = n > r ? n - r : r - n;
    return d < 7 ? d : 7;
}

inline std::uint8_t fold(std::int32_t v) { return std::uint8_t(v); }  // wrap into a byte, as U8_FOLD
inline std::int32_t clamp_byte(std::int32_t v) { return v <= 0 ? 0 : (v >= 255 ? 255 : v); }

}  // namespace indoormap::io::laz
