// The layered item decoders of LASzip 3 (compressor 3, LAS point formats 6-10), version 3 of each item:
// point14 (the 30-byte core of formats 6-10), RGB, RGB+NIR and extra bytes. Each field group is its own
// arithmetic stream in the chunk, so a layer whose field never changes in a chunk is absent (size 0) and
// the field keeps its first point's value. Four scanner-channel contexts keep separate predictions.
#include "laz_point14.hpp"

#include <string>

namespace indoormap::io::laz {

Point14 Point14::from(const std::uint8_t* p) {
    Point14 q;
    q.x = get<std::int32_t>(p);
    q.y = get<std::int32_t>(p + 4);
    q.z = get<std::int32_t>(p + 8);
    q.intensity = get<std::uint16_t>(p + 12);
    q.r = p[14] & 15u;
    q.n = p[14] >> 4;
    q.class_flags = p[15] & 15u;
    q.channel = (p[15] >> 4) & 3u;
    q.scan_dir = (p[15] >> 6) & 1u;
    q.edge = p[15] >> 7;
    q.classification = p[16];
    q.user_data = p[17];
    q.scan_angle = get<std::int16_t>(p + 18);
    q.point_source = get<std::uint16_t>(p + 20);
    q.gps = get<std::uint64_t>(p + 22);
    return q;
}

void Point14::to(std::uint8_t* p) const {
    put(p, x);
    put(p + 4, y);
    put(p + 8, z);
    put(p + 12, intensity);
    p[14] = std::uint8_t(r | (n << 4));
    p[15] = std::uint8_t(class_flags | (channel << 4) | (scan_dir << 6) | (edge << 7));
    p[16] = classification;
    p[17] = user_data;
    put(p + 18, scan_angle);
    put(p + 20, point_source);
    put(p + 22, gps);
}

Point14Models::Point14Models() {
    changed.reserve(8);
    for (int i = 0; i < 8; ++i) changed.emplace_back(128);
}

void Point14Context::start(const Point14& item) {
    // A context starts from the point it is created at: the chunk's first point, or the last point of the
    // channel that was current when a new channel appeared.
    m = std::make_unique<Point14Models>();
    for (auto& v : last_dx) v = Median5{};
    for (auto& v : last_dy) v = Median5{};
    for (auto& v : last_z) v = item.z;
    for (auto& v : last_intensity) v = item.intensity;
    m->gps.start(item.gps);
    last = item;
    last.gps_change = false;
    used = true;
}

namespace {

class Point14Decoder final : public LayeredDecoder {
public:
    std::size_t layer_count() const override { return kPoint14Layers; }

    void init(const std::uint8_t* raw, std::span<const Layer> layers, std::uint32_t& context) override {
        for (std::size_t i = 0; i < kPoint14Layers; ++i) {
            changed_[i] = layers[i].size > 0;
            if (changed_[i]) dec_[i].init(layers[i].begin, layers[i].begin + layers[i].size);
        }
        for (auto& c : ctx_) c.used = false;
        const Point14 first = Point14::from(raw);
        cur_ = first.channel;
        context = cur_;
        ctx_[cur_].start(first);
    }

    void read(std::uint8_t* out, std::uint32_t& context) override {
        if (!changed_[kXY]) throw Corrupt("a chunk of several points has no coordinate layer");
        Point14* last = &ctx_[cur_].last;
        // Context of the change mask: was the previous point a first / last return, did its time change.
        const std::uint32_t lpr = (last->r == 1 ? 1u : 0u) + (last->r >= last->n ? 2u : 0u) + (last->gps_change ? 4u : 0u);
        const std::uint32_t changed = dec_[kXY].decode_symbol(ctx_[cur_].m->changed[lpr]);
        if (changed & 64) {
            const std::uint32_t channel = (cur_ + dec_[kXY].decode_symbol(ctx_[cur_].m->channel) + 1) % 4;
            if (!ctx_[channel].used) ctx_[channel].start(*last);
            cur_ = channel;
            context = cur_;
            last = &ctx_[cur_].last;
            last->channel = std::uint8_t(channel);
        }
        Point14Context& c = ctx_[cur_];
        const bool gps_change = (changed & 16) != 0;
        read_returns(c, changed, gps_change);
        const std::uint32_t n = last->n, r = last->r;
        const std::uint32_t cpr = (r == 1 ? 1u : 0u) + (r >= n ? 2u : 0u);
        read_xyz(c, n, r, gps_change);
        read_attributes(c, changed, cpr, gps_change);
        last->to(out);
        last->gps_change = gps_change;
    }

private:
    void read_returns(Point14Context& c, std::uint32_t changed, bool gps_change) {
        Point14& last = c.last;
        ArithDecoder& dec = dec_[kXY];
        const std::uint32_t last_n = last.n, last_r = last.r;
        if (changed & 4) last.n = std::uint8_t(dec.decode_symbol(c.m->number_of_returns[last_n]));
        switch (changed & 3) {
            case 0: break;
            case 1: last.r = std::uint8_t((last_r + 1) % 16); break;
            case 2: last.r = std::uint8_t((last_r + 15) % 16); break;
            default:
                if (gps_change) last.r = std::uint8_t(dec.decode_symbol(c.m->return_number[last_r]));
                else last.r = std::uint8_t((last_r + dec.decode_symbol(c.m->return_number_gps_same) + 2) % 16);
        }
    }

    void read_xyz(Point14Context& c, std::uint32_t n, std::uint32_t r, bool gps_change) {
        Point14& last = c.last;
        ArithDecoder& dec = dec_[kXY];
        const std::uint32_t m = kNumberReturnMap6[n][r], l = number_return_level8(n, r);
        const std::uint32_t idx = (m << 1) | (gps_change ? 1u : 0u);
        const std::int32_t dx = c.m->dx.decompress(dec, c.last_dx[idx].get(), n == 1);
        last.x = std::int32_t(std::uint32_t(last.x) + std::uint32_t(dx));
        c.last_dx[idx].add(dx);
        std::uint32_t k = c.m->dx.k();
        const std::int32_t dy = c.m->dy.decompress(dec, c.last_dy[idx].get(), (n == 1) + (k < 20 ? (k & ~1u) : 20));
        last.y = std::int32_t(std::uint32_t(last.y) + std::uint32_t(dy));
        c.last_dy[idx].add(dy);
        if (changed_[kZ]) {
            k = (c.m->dx.k() + c.m->dy.k()) / 2;
            last.z = c.m->z.decompress(dec_[kZ], c.last_z[l], (n == 1) + (k < 18 ? (k & ~1u) : 18));
            c.last_z[l] = last.z;
        }
    }

    void read_attributes(Point14Context& c, std::uint32_t changed, std::uint32_t cpr, bool gps_change) {
        Point14& last = c.last;
        if (changed_[kClassification]) {
            const std::uint32_t ccc = ((last.classification & 0x1Fu) << 1) + (cpr == 3 ? 1u : 0u);
            last.classification = std::uint8_t(dec_[kClassification].decode_symbol(c.m->classification[ccc]));
        }
        if (changed_[kFlags]) {
            const std::uint32_t before = (std::uint32_t(last.edge) << 5) | (std::uint32_t(last.scan_dir) << 4) | last.class_flags;
            const std::uint32_t flags = dec_[kFlags].decode_symbol(c.m->flags[before]);
            last.edge = std::uint8_t((flags >> 5) & 1u);
            last.scan_dir = std::uint8_t((flags >> 4) & 1u);
            last.class_flags = std::uint8_t(flags & 15u);
        }
        if (changed_[kIntensity]) {
            const std::uint32_t ii = (cpr << 1) | (gps_change ? 1u : 0u);
            last.intensity = std::uint16_t(c.m->intensity.decompress(dec_[kIntensity], c.last_intensity[ii], cpr));
            c.last_intensity[ii] = last.intensity;
        }
        if (changed_[kScanAngle] && (changed & 8))
            last.scan_angle = std::int16_t(c.m->scan_angle.decompress(dec_[kScanAngle], last.scan_angle, gps_change));
        if (changed_[kUserData])
            last.user_data = std::uint8_t(dec_[kUserData].decode_symbol(c.m->user_data[last.user_data / 4]));
        if (changed_[kPointSource] && (changed & 32))
            last.point_source = std::uint16_t(c.m->point_source.decompress(dec_[kPointSource], last.point_source));
        if (changed_[kGpsTime] && gps_change) last.gps = c.m->gps.read(dec_[kGpsTime]);
    }

    ArithDecoder dec_[kPoint14Layers];
    bool changed_[kPoint14Layers] = {};
    Point14Context ctx_[4];
    std::uint32_t cur_ = 0;
};

// RGB (and NIR) per scanner channel. When the channel switches to one already in use, LASzip keeps
// predicting from the previous channel's last colour (and updates that one); files are written that way,
// so the decoder must do the same.
class Rgb14Decoder final : public LayeredDecoder {
public:
    explicit Rgb14Decoder(bool nir) : nir_(nir) {}
    std::size_t layer_count() const override { return nir_ ? 2 : 1; }

    void init(const std::uint8_t* raw, std::span<const Layer> layers, std::uint32_t& context) override {
        for (std::size_t i = 0; i < layer_count(); ++i) {
            changed_[i] = layers[i].size > 0;
            if (changed_[i]) dec_[i].init(layers[i].begin, layers[i].begin + layers[i].size);
        }
        for (auto& c : ctx_) c.used = false;
        cur_ = context;
        start(cur_, raw);
    }

    void read(std::uint8_t* out, std::uint32_t& context) override {
        std::uint16_t* last = ctx_[cur_].last;
        if (cur_ != context) {
            cur_ = context;
            if (!ctx_[cur_].used) {
                start(cur_, last);
                last = ctx_[cur_].last;
            }
        }
        Context& c = ctx_[cur_];
        std::uint16_t v[4];
        if (changed_[0]) {
            decode_rgb(dec_[0], *c.rgb, last, v);
            std::memcpy(last, v, 6);
        } else {
            std::memcpy(v, last, 6);
        }
        if (nir_) v[3] = read_nir(c, last);
        std::memcpy(out, v, nir_ ? 8 : 6);
    }

private:
    struct Context {
        bool used = false;
        std::uint16_t last[4] = {};
        std::unique_ptr<RgbModels> rgb;
        std::unique_ptr<SymbolModel> nir_used, nir_diff[2];
    };

    void start(std::uint32_t ch, const void* from) {
        Context& c = ctx_[ch];
        c.rgb = std::make_unique<RgbModels>();
        if (nir_) {
            c.nir_used = std::make_unique<SymbolModel>(4);
            c.nir_diff[0] = std::make_unique<SymbolModel>(256);
            c.nir_diff[1] = std::make_unique<SymbolModel>(256);
        }
        std::memcpy(c.last, from, nir_ ? 8 : 6);
        c.used = true;
    }

    std::uint16_t read_nir(Context& c, std::uint16_t* last) {
        if (!changed_[1]) return last[3];
        const std::uint32_t sym = dec_[1].decode_symbol(*c.nir_used);
        std::uint32_t lo = last[3] & 0xFFu, hi = last[3] >> 8;
        if (sym & 1) lo = fold(std::int32_t(dec_[1].decode_symbol(*c.nir_diff[0]) + lo));
        if (sym & 2) hi = fold(std::int32_t(dec_[1].decode_symbol(*c.nir_diff[1]) + hi));
        last[3] = std::uint16_t(lo | (hi << 8));
        return last[3];
    }

    bool nir_;
    ArithDecoder dec_[2];
    bool changed_[2] = {};
    Context ctx_[4];
    std::uint32_t cur_ = 0;
};

// Extra bytes: one layer per byte, each byte predicted from the channel's previous point.
class Byte14Decoder final : public LayeredDecoder {
public:
    explicit Byte14Decoder(std::size_t n) : n_(n), dec_(n), changed_(n) {}
    std::size_t layer_count() const override { return n_; }

    void init(const std::uint8_t* raw, std::span<const Layer> layers, std::uint32_t& context) override {
        for (std::size_t i = 0; i < n_; ++i) {
            changed_[i] = layers[i].size > 0;
            if (changed_[i]) dec_[i].init(layers[i].begin, layers[i].begin + layers[i].size);
        }
        for (auto& c : ctx_) c.used = false;
        cur_ = context;
        ctx_[cur_].start(raw, n_);
    }

    void read(std::uint8_t* out, std::uint32_t& context) override {
        std::uint8_t* last = ctx_[cur_].last.data();
        if (cur_ != context) {
            cur_ = context;
            if (!ctx_[cur_].used) {
                ctx_[cur_].start(last, n_);
                last = ctx_[cur_].last.data();
            }
        }
        Byte14Context& c = ctx_[cur_];
        for (std::size_t i = 0; i < n_; ++i) {
            if (changed_[i]) last[i] = fold(std::int32_t(last[i]) + std::int32_t(dec_[i].decode_symbol(c.models[i])));
            out[i] = last[i];
        }
    }

private:
    std::size_t n_;
    std::vector<ArithDecoder> dec_;
    std::vector<char> changed_;
    Byte14Context ctx_[4];
    std::uint32_t cur_ = 0;
};

}  // namespace

std::unique_ptr<LayeredDecoder> make_layered_decoder(const Item& item) {
    if (item.version != 3)
        throw Corrupt("item version " + std::to_string(item.version) +
                      " of LASzip's layered compressor is not read (only version 3)");
    switch (item.type) {
        case ItemType::Point14: return std::make_unique<Point14Decoder>();
        case ItemType::Rgb14: return std::make_unique<Rgb14Decoder>(false);
        case ItemType::RgbNir14: return std::make_unique<Rgb14Decoder>(true);
        case ItemType::Byte14: return std::make_unique<Byte14Decoder>(item.size);
        default: break;
    }
    throw Corrupt("item type " + std::to_string(unsigned(item.type)) +
                  " (waveform packets or a LAS 1.0-1.3 item) is not read with the layered compressor");
}

}  // namespace indoormap::io::laz
