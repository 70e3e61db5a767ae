// GPS time as LASzip codes it (the gpstime11 v2 item and the gps_time layer of point14 v3): a time is the
// previous time of its sequence plus a 32-bit integer difference of the doubles' bit patterns, itself
// predicted as a multiple of the sequence's last difference. Up to four sequences are tracked, for the
// interleaved pulses of several mirror facets or scanners.
#include "laz_items.hpp"

#include <cmath>

namespace indoormap::io::laz {

namespace {
constexpr std::int32_t kMulti = 500;       // largest multiplier coded directly
constexpr std::int32_t kMultiMinus = -10;  // smallest negative multiplier coded directly
}  // namespace

GpsTimeCoder::GpsTimeCoder(bool layered)
    : layered_(layered),
      // v2 keeps a symbol for "unchanged"; v3 has none (the point14 layer flags unchanged times itself).
      code_full_(std::uint32_t(kMulti - kMultiMinus) + (layered ? 1 : 2)),
      multi_(std::uint32_t(kMulti - kMultiMinus) + (layered ? 5 : 6)),
      zero_diff_(layered ? 5 : 6) {}

void GpsTimeCoder::start(std::uint64_t first_time) {
    s_ = GpsTimeState{};
    s_.time[0] = first_time;
}

std::int32_t GpsTimeCoder::times(std::int32_t multi) const {
    return std::int32_t(std::uint32_t(multi) * std::uint32_t(s_.diff[s_.last]));
}

void GpsTimeCoder::count_extreme(std::int32_t d) {
    // A difference far off the last one replaces it only after it has recurred.
    if (++s_.extreme[s_.last] > 3) {
        s_.diff[s_.last] = d;
        s_.extreme[s_.last] = 0;
    }
}

void GpsTimeCoder::read_full(ArithDecoder& dec) {
    // A time far from every sequence starts a new one: its upper 32 bits predicted from the current
    // sequence's, its lower ones raw.
    s_.next = (s_.next + 1) & 3;
    const auto high = std::uint32_t(ic_.decompress(dec, std::int32_t(s_.time[s_.last] >> 32), 8));
    s_.time[s_.next] = (std::uint64_t(high) << 32) | dec.read_int();
    s_.last = s_.next;
    s_.diff[s_.last] = 0;
    s_.extreme[s_.last] = 0;
}

std::uint64_t GpsTimeCoder::read(ArithDecoder& dec) {
    // A sequence switch is followed by a time of the new sequence; an encoder never switches twice in a
    // row, so a stream that keeps switching is corrupt (and must not loop without end).
    for (int switches = 0; switches < 4; ++switches) {
        const bool done = s_.diff[s_.last] == 0 ? read_after_zero_diff(dec) : read_after_diff(dec);
        if (done) return s_.time[s_.last];
    }
    throw Corrupt("GPS time switches sequence without end");
}

bool GpsTimeCoder::read_after_zero_diff(ArithDecoder& dec) {
    std::uint32_t multi = dec.decode_symbol(zero_diff_);
    if (!layered_) {
        if (multi == 0) return true;  // the time did not change
        --multi;                      // v2's codes are v3's plus one
    }
    if (multi == 0) {
        s_.diff[s_.last] = ic_.decompress(dec, 0, 0);
        s_.time[s_.last] += std::uint64_t(std::int64_t(s_.diff[s_.last]));
        s_.extreme[s_.last] = 0;
    } else if (multi == 1) {
        read_full(dec);
    } else {
        s_.last = (s_.last + multi - 1) & 3;
        return false;
    }
    return true;
}

bool GpsTimeCoder::read_after_diff(ArithDecoder& dec) {
    const std::uint32_t multi = dec.decode_symbol(multi_);
    if (multi == 1) {
        s_.time[s_.last] += std::uint64_t(std::int64_t(ic_.decompress(dec, s_.diff[s_.last], 1)));
        s_.extreme[s_.last] = 0;
    } else if (multi <= std::uint32_t(kMulti - kMultiMinus)) {
        std::int32_t d;
        if (multi == 0) {
            d = ic_.decompress(dec, 0, 7);
            count_extreme(d);
        } else if (multi < std::uint32_t(kMulti)) {
            d = ic_.decompress(dec, times(std::int32_t(multi)), multi < 10 ? 2 : 3);
        } else if (multi == std::uint32_t(kMulti)) {
            d = ic_.decompress(dec, times(kMulti), 4);
            count_extreme(d);
        } else {
            const std::int32_t neg = kMulti - std::int32_t(multi);
            if (neg > kMultiMinus) {
                d = ic_.decompress(dec, times(neg), 5);
            } else {
                d = ic_.decompress(dec, times(kMultiMinus), 6);
                count_extreme(d);
            }
        }
        s_.time[s_.last] += std::uint64_t(std::int64_t(d));
    } else if (multi < code_full_) {
        // v2's "unchanged" code
    } else if (multi == code_full_) {
        read_full(dec);
    } else {
        s_.last = (s_.last + multi - code_full_) & 3;
        return false;
    }
    return true;
}

// ---- encoding (v3 codes only: the LAZ writer writes the layered formats) --------------------------------

namespace {
bool fits32(std::int64_t d) { return d == std::int64_t(std::int32_t(d)); }
}  // namespace

void GpsTimeCoder::write_full(ArithEncoder& enc, std::uint64_t t) {
    ic_.compress(enc, std::int32_t(s_.time[s_.last] >> 32), std::int32_t(t >> 32), 8);
    enc.write_int(std::uint32_t(t));
    s_.next = (s_.next + 1) & 3;
    s_.last = s_.next;
    s_.diff[s_.last] = 0;
    s_.extreme[s_.last] = 0;
}

// Another sequence whose last time is within 32 bits of t, or 0.
std::uint32_t GpsTimeCoder::other_sequence(std::uint64_t t) const {
    for (std::uint32_t i = 1; i < 4; ++i)
        if (fits32(std::int64_t(t - s_.time[(s_.last + i) & 3]))) return i;
    return 0;
}

void GpsTimeCoder::write(ArithEncoder& enc, std::uint64_t t) {
    const std::int64_t d64 = std::int64_t(t - s_.time[s_.last]);
    if (s_.diff[s_.last] == 0) {
        if (fits32(d64)) {
            enc.encode_symbol(zero_diff_, 0);
            ic_.compress(enc, 0, std::int32_t(d64), 0);
            s_.diff[s_.last] = std::int32_t(d64);
            s_.extreme[s_.last] = 0;
        } else if (const std::uint32_t i = other_sequence(t)) {
            enc.encode_symbol(zero_diff_, i + 1);
            s_.last = (s_.last + i) & 3;
            return write(enc, t);
        } else {
            enc.encode_symbol(zero_diff_, 1);
            write_full(enc, t);
        }
    } else if (fits32(d64)) {
        write_multiple(enc, std::int32_t(d64));
    } else if (const std::uint32_t i = other_sequence(t)) {
        enc.encode_symbol(multi_, code_full_ + i);
        s_.last = (s_.last + i) & 3;
        return write(enc, t);
    } else {
        enc.encode_symbol(multi_, code_full_);
        write_full(enc, t);
    }
    s_.time[s_.last] = t;
}

void GpsTimeCoder::write_multiple(ArithEncoder& enc, std::int32_t d) {
    const float f = float(d) / float(s_.diff[s_.last]);
    const std::int32_t multi = f >= 0 ? std::int32_t(std::min(f + 0.5f, 2.0e9f)) : std::int32_t(std::max(f - 0.5f, -2.0e9f));
    if (multi == 1) {
        enc.encode_symbol(multi_, 1);
        ic_.compress(enc, s_.diff[s_.last], d, 1);
        s_.extreme[s_.last] = 0;
    } else if (multi > 0 && multi < kMulti) {
        enc.encode_symbol(multi_, std::uint32_t(multi));
        ic_.compress(enc, times(multi), d, multi < 10 ? 2 : 3);
    } else if (multi >= kMulti) {
        enc.encode_symbol(multi_, std::uint32_t(kMulti));
        ic_.compress(enc, times(kMulti), d, 4);
        count_extreme(d);
    } else if (multi < 0 && multi > kMultiMinus) {
        enc.encode_symbol(multi_, std::uint32_t(kMulti - multi));
        ic_.compress(enc, times(multi), d, 5);
    } else if (multi < 0) {
        enc.encode_symbol(multi_, std::uint32_t(kMulti - kMultiMinus));
        ic_.compress(enc, times(kMultiMinus), d, 6);
        count_extreme(d);
    } else {
        enc.encode_symbol(multi_, 0);
        ic_.compress(enc, 0, d, 7);
        count_extreme(d);
    }
}

}  // namespace indoormap::io::laz
