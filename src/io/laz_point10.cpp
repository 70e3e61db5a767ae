// The pointwise item codecs of LASzip 2 (compressor 2, LAS point formats 0-5), version 2 of each item:
// point10 (the 20-byte core of formats 0-5), GPS time, RGB and extra bytes. Written from the LAZ
// specification and LASzip's documented algorithms; every prediction and context must match the encoder's.
#include "laz_items.hpp"

#include <array>
#include <string>

namespace indoormap::io::laz {

// Return number r and number of returns n map to one of 16 contexts; pairs that well-formed files never
// hold (r = 0, r > n) get contexts of their own.
const std::uint8_t kNumberReturnMap[8][8] = {
    {15, 14, 13, 12, 11, 10, 9, 8},   {14, 0, 1, 3, 6, 10, 10, 9},    {13, 1, 2, 4, 7, 11, 11, 10},
    {12, 3, 4, 5, 8, 12, 12, 11},     {11, 6, 7, 8, 9, 13, 13, 12},   {10, 10, 11, 12, 13, 14, 14, 13},
    {9, 10, 11, 12, 13, 14, 15, 14},  {8, 9, 10, 11, 12, 13, 14, 15}};

// The same for LAS 1.4's 4-bit return fields, reduced to 6 contexts.
const std::uint8_t kNumberReturnMap6[16][16] = {
    {0, 1, 2, 3, 4, 5, 3, 4, 4, 5, 5, 5, 5, 5, 5, 5}, {1, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3},
    {2, 1, 2, 4, 4, 4, 4, 4, 4, 4, 4, 3, 3, 3, 3, 3}, {3, 3, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4},
    {3, 3, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4, 4}, {4, 3, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4, 4},
    {4, 3, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4, 4}, {5, 3, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4, 4},
    {5, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 4, 4, 4, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 4, 4, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4, 4}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 4},
    {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5}, {5, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5}};

namespace {

// `dec` is a local copy (see decode_rgb), so its state stays in registers.
inline void decode_rgb_local(ArithDecoder& dec, RgbModels& m, const std::uint16_t last[3], std::uint16_t out[3]) {
    // Bits 0-5 of `sym` say which of the six bytes changed; bit 6 says green and blue differ from red. Green
    // and blue are predicted from red's change.
    const std::uint32_t sym = dec.decode_symbol(m.used);
    const auto lo = [](std::uint16_t v) { return std::int32_t(v & 0xFF); };
    const auto hi = [](std::uint16_t v) { return std::int32_t(v >> 8); };
    std::uint32_t r = (sym & 1) ? fold(std::int32_t(dec.decode_symbol(m.diff[0])) + lo(last[0])) : lo(last[0]);
    r |= std::uint32_t((sym & 2) ? fold(std::int32_t(dec.decode_symbol(m.diff[1])) + hi(last[0])) : hi(last[0])) << 8;
    out[0] = std::uint16_t(r);
    if (!(sym & 64)) {
        out[1] = out[2] = out[0];
        return;
    }
    std::int32_t d = lo(out[0]) - lo(last[0]);
    std::uint32_t g = (sym & 4) ? fold(std::int32_t(dec.decode_symbol(m.diff[2])) + clamp_byte(d + lo(last[1]))) : lo(last[1]);
    std::uint32_t b = lo(last[2]);
    if (sym & 16) {
        const std::int32_t d2 = (d + (std::int32_t(g) - lo(last[1]))) / 2;
        b = fold(std::int32_t(dec.decode_symbol(m.diff[4])) + clamp_byte(d2 + lo(last[2])));
    }
    d = hi(out[0]) - hi(last[0]);
    std::uint32_t gh = (sym & 8) ? fold(std::int32_t(dec.decode_symbol(m.diff[3])) + clamp_byte(d + hi(last[1]))) : hi(last[1]);
    std::uint32_t bh = hi(last[2]);
    if (sym & 32) {
        const std::int32_t d2 = (d + (std::int32_t(gh) - hi(last[1]))) / 2;
        bh = fold(std::int32_t(dec.decode_symbol(m.diff[5])) + clamp_byte(d2 + hi(last[2])));
    }
    out[1] = std::uint16_t(g | (gh << 8));
    out[2] = std::uint16_t(b | (bh << 8));
}

}  // namespace

void decode_rgb(ArithDecoder& dec, RgbModels& m, const std::uint16_t last[3], std::uint16_t out[3]) {
    // Decoding on a copy keeps the coder's value and length out of memory, where every model count
    // update would make the compiler store and reload them (they might alias).
    ArithDecoder local = dec;
    decode_rgb_local(local, m, last, out);
    dec = local;
}

void encode_rgb(ArithEncoder& enc, RgbModels& m, const std::uint16_t last[3], const std::uint16_t rgb[3]) {
    const auto lo = [](std::uint16_t v) { return std::int32_t(v & 0xFF); };
    const auto hi = [](std::uint16_t v) { return std::int32_t(v >> 8); };
    std::uint32_t sym = 0;
    if (lo(last[0]) != lo(rgb[0])) sym |= 1;
    if (hi(last[0]) != hi(rgb[0])) sym |= 2;
    if (lo(last[1]) != lo(rgb[1])) sym |= 4;
    if (hi(last[1]) != hi(rgb[1])) sym |= 8;
    if (lo(last[2]) != lo(rgb[2])) sym |= 16;
    if (hi(last[2]) != hi(rgb[2])) sym |= 32;
    if (rgb[0] != rgb[1] || rgb[0] != rgb[2]) sym |= 64;
    enc.encode_symbol(m.used, sym);
    if (sym & 1) enc.encode_symbol(m.diff[0], fold(lo(rgb[0]) - lo(last[0])));
    if (sym & 2) enc.encode_symbol(m.diff[1], fold(hi(rgb[0]) - hi(last[0])));
    if (!(sym & 64)) return;
    std::int32_t d = lo(rgb[0]) - lo(last[0]);
    if (sym & 4) enc.encode_symbol(m.diff[2], fold(lo(rgb[1]) - clamp_byte(d + lo(last[1]))));
    if (sym & 16) {
        const std::int32_t d2 = (d + (lo(rgb[1]) - lo(last[1]))) / 2;
        enc.encode_symbol(m.diff[4], fold(lo(rgb[2]) - clamp_byte(d2 + lo(last[2]))));
    }
    d = hi(rgb[0]) - hi(last[0]);
    if (sym & 8) enc.encode_symbol(m.diff[3], fold(hi(rgb[1]) - clamp_byte(d + hi(last[1]))));
    if (sym & 32) {
        const std::int32_t d2 = (d + (hi(rgb[1]) - hi(last[1]))) / 2;
        enc.encode_symbol(m.diff[5], fold(hi(rgb[2]) - clamp_byte(d2 + hi(last[2]))));
    }
}

namespace {

// The 20-byte core of point formats 0-5.
struct Point10 {
    std::int32_t x, y, z;
    std::uint16_t intensity;
    std::uint8_t flags;  // return number (3 bits), number of returns (3), scan direction, edge of flight line
    std::uint8_t classification, scan_angle, user_data;
    std::uint16_t point_source;

    static Point10 from(const std::uint8_t* p) {
        return {get<std::int32_t>(p), get<std::int32_t>(p + 4), get<std::int32_t>(p + 8), get<std::uint16_t>(p + 12),
                p[14], p[15], p[16], p[17], get<std::uint16_t>(p + 18)};
    }
    void to(std::uint8_t* p) const {
        put(p, x);
        put(p + 4, y);
        put(p + 8, z);
        put(p + 12, intensity);
        p[14] = flags;
        p[15] = classification;
        p[16] = scan_angle;
        p[17] = user_data;
        put(p + 18, point_source);
    }
};

// A symbol model per previous value, created when that value first occurs (as LASzip does).
struct LazyModels {
    std::array<std::unique_ptr<SymbolModel>, 256> m;
    std::uint32_t symbols;
    explicit LazyModels(std::uint32_t n) : symbols(n) {}
    SymbolModel& operator[](std::size_t i) {
        if (!m[i]) m[i] = std::make_unique<SymbolModel>(symbols);
        return *m[i];
    }
};

class Point10v2Decoder final : public PointwiseDecoder {
public:
    void init(const std::uint8_t* raw) override {
        last_ = Point10::from(raw);
        last_.intensity = 0;  // the coder predicts intensity from the per-return history, which starts at 0
    }

    void read(ArithDecoder& dec, std::uint8_t* out) override {
        const std::uint32_t changed = dec.decode_symbol(changed_values_);
        if (changed != 0) read_changed_attributes(dec, changed);
        const std::uint32_t r = last_.flags & 7u, n = (last_.flags >> 3) & 7u;
        const std::uint32_t m = kNumberReturnMap[n][r], l = number_return_level8(n, r);
        read_coordinates(dec, n, m, l);
        last_.to(out);
    }

private:
    void read_changed_attributes(ArithDecoder& dec, std::uint32_t changed) {
        if (changed & 32) last_.flags = std::uint8_t(dec.decode_symbol(flag_models_[last_.flags]));
        const std::uint32_t r = last_.flags & 7u, n = (last_.flags >> 3) & 7u;
        const std::uint32_t m = kNumberReturnMap[n][r];
        if (changed & 16) {
            last_.intensity = std::uint16_t(intensity_.decompress(dec, last_intensity_[m], m < 3 ? m : 3));
            last_intensity_[m] = last_.intensity;
        } else {
            last_.intensity = last_intensity_[m];
        }
        if (changed & 8) last_.classification = std::uint8_t(dec.decode_symbol(class_models_[last_.classification]));
        if (changed & 4) {
            const std::uint32_t direction = (last_.flags >> 6) & 1u;
            last_.scan_angle = fold(std::int32_t(dec.decode_symbol(scan_angle_[direction])) + last_.scan_angle);
        }
        if (changed & 2) last_.user_data = std::uint8_t(dec.decode_symbol(user_models_[last_.user_data]));
        if (changed & 1) last_.point_source = std::uint16_t(point_source_.decompress(dec, last_.point_source));
    }

    void read_coordinates(ArithDecoder& dec, std::uint32_t n, std::uint32_t m, std::uint32_t l) {
        // x and y as differences predicted by the running median of this return context; the k of x's
        // corrector is the context of y's, both of z's.
        const std::int32_t dx = dx_.decompress(dec, last_dx_[m].get(), n == 1);
        last_.x = std::int32_t(std::uint32_t(last_.x) + std::uint32_t(dx));
        last_dx_[m].add(dx);
        std::uint32_t k = dx_.k();
        const std::int32_t dy = dy_.decompress(dec, last_dy_[m].get(), (n == 1) + (k < 20 ? (k & ~1u) : 20));
        last_.y = std::int32_t(std::uint32_t(last_.y) + std::uint32_t(dy));
        last_dy_[m].add(dy);
        k = (dx_.k() + dy_.k()) / 2;
        last_.z = z_.decompress(dec, last_height_[l], (n == 1) + (k < 18 ? (k & ~1u) : 18));
        last_height_[l] = last_.z;
    }

    Point10 last_{};
    std::uint16_t last_intensity_[16] = {};
    Median5 last_dx_[16], last_dy_[16];
    std::int32_t last_height_[8] = {};
    SymbolModel changed_values_{64};
    IntegerCodec intensity_{16, 4};
    SymbolModel scan_angle_[2] = {SymbolModel(256), SymbolModel(256)};
    IntegerCodec point_source_{16};
    LazyModels flag_models_{256}, class_models_{256}, user_models_{256};
    IntegerCodec dx_{32, 2}, dy_{32, 22}, z_{32, 20};
};

class GpsTime11v2Decoder final : public PointwiseDecoder {
public:
    void init(const std::uint8_t* raw) override { coder_.start(get<std::uint64_t>(raw)); }
    void read(ArithDecoder& dec, std::uint8_t* out) override { put(out, coder_.read(dec)); }

private:
    GpsTimeCoder coder_{false};
};

class Rgb12v2Decoder final : public PointwiseDecoder {
public:
    void init(const std::uint8_t* raw) override { std::memcpy(last_, raw, 6); }
    void read(ArithDecoder& dec, std::uint8_t* out) override {
        std::uint16_t rgb[3];
        decode_rgb(dec, models_, last_, rgb);
        std::memcpy(last_, rgb, 6);
        std::memcpy(out, rgb, 6);
    }

private:
    std::uint16_t last_[3] = {};
    RgbModels models_;
};

// Extra bytes: each byte its own model of its change from the previous point's.
class ByteV2Decoder final : public PointwiseDecoder {
public:
    explicit ByteV2Decoder(std::size_t n) : last_(n) {
        models_.reserve(n);
        for (std::size_t i = 0; i < n; ++i) models_.emplace_back(256);
    }
    void init(const std::uint8_t* raw) override { std::memcpy(last_.data(), raw, last_.size()); }
    void read(ArithDecoder& dec, std::uint8_t* out) override {
        for (std::size_t i = 0; i < last_.size(); ++i) {
            last_[i] = fold(std::int32_t(last_[i]) + std::int32_t(dec.decode_symbol(models_[i])));
            out[i] = last_[i];
        }
    }

private:
    std::vector<std::uint8_t> last_;
    std::vector<SymbolModel> models_;
};

}  // namespace

std::unique_ptr<PointwiseDecoder> make_pointwise_decoder(const Item& item) {
    if (item.version != 2)
        throw Corrupt("item version " + std::to_string(item.version) +
                      " of LASzip's pointwise compressor is not read (only version 2, LASzip 2.0 and later)");
    switch (item.type) {
        case ItemType::Point10: return std::make_unique<Point10v2Decoder>();
        case ItemType::GpsTime11: return std::make_unique<GpsTime11v2Decoder>();
        case ItemType::Rgb12: return std::make_unique<Rgb12v2Decoder>();
        case ItemType::Byte: return std::make_unique<ByteV2Decoder>(item.size);
        default: break;
    }
    throw Corrupt("item type " + std::to_string(unsigned(item.type)) + " (waveform packets or a LAS 1.4 item) is not "
                  "read with the pointwise compressor");
}

}  // namespace indoormap::io::laz
