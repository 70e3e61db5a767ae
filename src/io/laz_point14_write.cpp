// The layered item encoders (LASzip 3, version 3 items) for the LAZ writer: point14, RGB and extra bytes —
// the mirror of laz_point14.cpp, making the same predictions from the same state so the decoder (ours or
// LASzip's) follows. A layer whose field never changes within a chunk is left out (size 0).
#include "laz_point14.hpp"

#include <string>

namespace indoormap::io::laz {

namespace {

std::vector<std::uint8_t> finish(ArithEncoder& enc) {
    enc.done();
    return enc.bytes();
}

class Point14Encoder final : public LayeredEncoder {
public:
    void init(const std::uint8_t* raw, std::uint32_t& context) override {
        const Point14 first = Point14::from(raw);
        cur_ = first.channel;
        context = cur_;
        ctx_[cur_].start(first);
    }

    void write(const std::uint8_t* raw, std::uint32_t& context) override {
        const Point14 item = Point14::from(raw);
        const Point14& prev = ctx_[cur_].last;
        const std::uint32_t lpr = (prev.r == 1 ? 1u : 0u) + (prev.r >= prev.n ? 2u : 0u) + (prev.gps_change ? 4u : 0u);
        const std::uint32_t ch = item.channel;
        // Changes are relative to the last point of the item's own channel (or of the current one when the
        // item's channel is new: the new context starts as a copy of it).
        const Point14& base = (ch != cur_ && ctx_[ch].used) ? ctx_[ch].last : prev;
        const bool gps_change = item.gps != base.gps;
        std::uint32_t changed = (ch != cur_ ? 64u : 0u) | (item.point_source != base.point_source ? 32u : 0u) |
                                (gps_change ? 16u : 0u) | (item.scan_angle != base.scan_angle ? 8u : 0u) |
                                (item.n != base.n ? 4u : 0u);
        if (item.r != base.r) changed |= item.r == (base.r + 1) % 16 ? 1u : (item.r == (base.r + 15) % 16 ? 2u : 3u);
        enc_[kXY].encode_symbol(ctx_[cur_].m->changed[lpr], changed);
        if (changed & 64) {
            enc_[kXY].encode_symbol(ctx_[cur_].m->channel, (ch + 4 - cur_) % 4 - 1);
            if (!ctx_[ch].used) ctx_[ch].start(ctx_[cur_].last);
            cur_ = ch;
            context = cur_;
        }
        Point14Context& c = ctx_[cur_];
        write_returns(c, item, changed, gps_change);
        write_xyz(c, item, gps_change);
        write_attributes(c, item, changed, gps_change);
        c.last = item;
        c.last.gps_change = gps_change;
    }

    std::vector<std::vector<std::uint8_t>> layers() override {
        std::vector<std::vector<std::uint8_t>> out(kPoint14Layers);
        for (std::size_t i = 0; i < kPoint14Layers; ++i)
            if (i == kXY || i == kZ || changed_[i]) out[i] = finish(enc_[i]);
        return out;
    }

private:
    void write_returns(Point14Context& c, const Point14& item, std::uint32_t changed, bool gps_change) {
        const Point14& last = c.last;
        if (changed & 4) enc_[kXY].encode_symbol(c.m->number_of_returns[last.n], item.n);
        if ((changed & 3) == 3) {
            if (gps_change) enc_[kXY].encode_symbol(c.m->return_number[last.r], item.r);
            else enc_[kXY].encode_symbol(c.m->return_number_gps_same, (std::uint32_t(item.r) + 16 - last.r - 2) % 16);
        }
    }

    void write_xyz(Point14Context& c, const Point14& item, bool gps_change) {
        const Point14& last = c.last;
        const std::uint32_t n = item.n, r = item.r;
        const std::uint32_t m = kNumberReturnMap6[n][r], l = number_return_level8(n, r);
        const std::uint32_t idx = (m << 1) | (gps_change ? 1u : 0u);
        const auto dx = std::int32_t(std::uint32_t(item.x) - std::uint32_t(last.x));
        c.m->dx.compress(enc_[kXY], c.last_dx[idx].get(), dx, n == 1);
        c.last_dx[idx].add(dx);
        std::uint32_t k = c.m->dx.k();
        const auto dy = std::int32_t(std::uint32_t(item.y) - std::uint32_t(last.y));
        c.m->dy.compress(enc_[kXY], c.last_dy[idx].get(), dy, (n == 1) + (k < 20 ? (k & ~1u) : 20));
        c.last_dy[idx].add(dy);
        k = (c.m->dx.k() + c.m->dy.k()) / 2;
        c.m->z.compress(enc_[kZ], c.last_z[l], item.z, (n == 1) + (k < 18 ? (k & ~1u) : 18));
        c.last_z[l] = item.z;
    }

    void write_attributes(Point14Context& c, const Point14& item, std::uint32_t changed, bool gps_change) {
        const Point14& last = c.last;
        const std::uint32_t cpr = (item.r == 1 ? 1u : 0u) + (item.r >= item.n ? 2u : 0u);
        changed_[kClassification] |= item.classification != last.classification;
        const std::uint32_t ccc = ((last.classification & 0x1Fu) << 1) + (cpr == 3 ? 1u : 0u);
        enc_[kClassification].encode_symbol(c.m->classification[ccc], item.classification);
        const auto flags_of = [](const Point14& p) {
            return (std::uint32_t(p.edge) << 5) | (std::uint32_t(p.scan_dir) << 4) | p.class_flags;
        };
        changed_[kFlags] |= flags_of(item) != flags_of(last);
        enc_[kFlags].encode_symbol(c.m->flags[flags_of(last)], flags_of(item));
        changed_[kIntensity] |= item.intensity != last.intensity;
        const std::uint32_t ii = (cpr << 1) | (gps_change ? 1u : 0u);
        c.m->intensity.compress(enc_[kIntensity], c.last_intensity[ii], item.intensity, cpr);
        c.last_intensity[ii] = item.intensity;
        if (changed & 8) {
            changed_[kScanAngle] = true;
            c.m->scan_angle.compress(enc_[kScanAngle], last.scan_angle, item.scan_angle, gps_change);
        }
        changed_[kUserData] |= item.user_data != last.user_data;
        enc_[kUserData].encode_symbol(c.m->user_data[last.user_data / 4], item.user_data);
        if (changed & 32) {
            changed_[kPointSource] = true;
            c.m->point_source.compress(enc_[kPointSource], last.point_source, item.point_source);
        }
        if (gps_change) {
            changed_[kGpsTime] = true;
            c.m->gps.write(enc_[kGpsTime], item.gps);
        }
    }

    ArithEncoder enc_[kPoint14Layers];
    bool changed_[kPoint14Layers] = {};
    Point14Context ctx_[4];
    std::uint32_t cur_ = 0;
};

// RGB per scanner channel, with the decoder's rule for channel switches (see Rgb14Decoder).
class Rgb14Encoder final : public LayeredEncoder {
public:
    void init(const std::uint8_t* raw, std::uint32_t& context) override {
        cur_ = context;
        start(cur_, raw);
    }

    void write(const std::uint8_t* raw, std::uint32_t& context) override {
        std::uint16_t* last = ctx_[cur_].last;
        if (cur_ != context) {
            cur_ = context;
            if (!ctx_[cur_].used) {
                start(cur_, last);
                last = ctx_[cur_].last;
            }
        }
        std::uint16_t rgb[3];
        std::memcpy(rgb, raw, 6);
        changed_ |= std::memcmp(rgb, last, 6) != 0;
        encode_rgb(enc_, *ctx_[cur_].models, last, rgb);
        std::memcpy(last, rgb, 6);
    }

    std::vector<std::vector<std::uint8_t>> layers() override {
        std::vector<std::vector<std::uint8_t>> out(1);
        if (changed_) out[0] = finish(enc_);
        return out;
    }

private:
    struct Context {
        bool used = false;
        std::uint16_t last[3] = {};
        std::unique_ptr<RgbModels> models;
    };
    void start(std::uint32_t ch, const void* from) {
        ctx_[ch].models = std::make_unique<RgbModels>();
        std::memcpy(ctx_[ch].last, from, 6);
        ctx_[ch].used = true;
    }

    ArithEncoder enc_;
    bool changed_ = false;
    Context ctx_[4];
    std::uint32_t cur_ = 0;
};

class Byte14Encoder final : public LayeredEncoder {
public:
    explicit Byte14Encoder(std::size_t n) : n_(n), enc_(n), changed_(n, 0) {}

    void init(const std::uint8_t* raw, std::uint32_t& context) override {
        cur_ = context;
        ctx_[cur_].start(raw, n_);
    }

    void write(const std::uint8_t* raw, std::uint32_t& context) override {
        std::uint8_t* last = ctx_[cur_].last.data();
        if (cur_ != context) {
            cur_ = context;
            if (!ctx_[cur_].used) {
                ctx_[cur_].start(last, n_);
                last = ctx_[cur_].last.data();
            }
        }
        for (std::size_t i = 0; i < n_; ++i) {
            changed_[i] |= raw[i] != last[i];
            enc_[i].encode_symbol(ctx_[cur_].models[i], fold(std::int32_t(raw[i]) - std::int32_t(last[i])));
            last[i] = raw[i];
        }
    }

    std::vector<std::vector<std::uint8_t>> layers() override {
        std::vector<std::vector<std::uint8_t>> out(n_);
        for (std::size_t i = 0; i < n_; ++i)
            if (changed_[i]) out[i] = finish(enc_[i]);
        return out;
    }

private:
    std::size_t n_;
    std::vector<ArithEncoder> enc_;
    std::vector<char> changed_;
    Byte14Context ctx_[4];
    std::uint32_t cur_ = 0;
};

}  // namespace

std::unique_ptr<LayeredEncoder> make_layered_encoder(const Item& item) {
    switch (item.type) {
        case ItemType::Point14: return std::make_unique<Point14Encoder>();
        case ItemType::Rgb14: return std::make_unique<Rgb14Encoder>();
        case ItemType::Byte14: return std::make_unique<Byte14Encoder>(item.size);
        default: break;
    }
    throw std::logic_error("the LAZ writer has no encoder for item type " + std::to_string(unsigned(item.type)));
}

}  // namespace indoormap::io::laz
