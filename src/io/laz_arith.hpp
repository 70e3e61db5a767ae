// Internal: the adaptive arithmetic (range) coder LAZ is built on — Amir Said's FastAC as LASzip adapted it:
// 32-bit base and length, symbol models with periodic count updates and a decoding table, bit models, and
// raw bit reads. A LAZ file decodes only when every model update happens exactly as the encoder did it, so
// the constants and update rules below are those of the published coder, not tuning knobs.
#pragma once

#include <bit>
#include <cstddef>
#include <cstring>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace indoormap::io::laz {

/// Thrown by the coders for corrupt compressed data; the LAZ reader turns it into an InputError naming the
/// file and the chunk.
struct Corrupt : std::runtime_error {
    using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kMinLength = 0x01000000u;  // renormalise below this interval length
inline constexpr std::uint32_t kMaxLength = 0xFFFFFFFFu;
inline constexpr int kBitLengthShift = 13;     // bit model probabilities have 13 bits
inline constexpr std::uint32_t kBitMaxCount = 1u << kBitLengthShift;
inline constexpr int kSymbolLengthShift = 15;  // symbol model distributions have 15 bits
inline constexpr std::uint32_t kSymbolMaxCount = 1u << kSymbolLengthShift;  // keeps every symbol at least 1 wide

/// An adaptive model of `symbols` symbols (2 to 2048). reset() returns it to the uniform start state that
/// both coder sides begin every chunk with.
class SymbolModel {
public:
    explicit SymbolModel(std::uint32_t symbols);
    void reset();
    /// Recompute the distribution from the counts (every `update_cycle` symbols, as the encoder does), and
    /// the decoding table unless `with_table` is false (the encoder's models never read it).
    void update(bool with_table = true);

    std::uint32_t symbols, last_symbol;
    std::uint32_t table_size = 0, table_shift = 0;
    std::uint32_t total_count = 0, update_cycle = 0, symbols_until_update = 0;
    // `symbols` + 2 entries: the last two are sentinels above every value the decoder compares with them.
    std::vector<std::uint32_t> distribution;
    std::vector<std::uint32_t> symbol_count;
    // For alphabets above 16 symbols: per slice of the distribution's range, the first symbol in it. The
    // table is a decoder's search aid only (the symbol found is the one the distribution says), so it is
    // finer than LASzip's: two to four entries per symbol, so that a slice mostly holds one or two symbols
    // (measured faster than four to eight: less to rebuild at each update, less cache).
    std::vector<std::uint16_t> decoder_table;
};

class BitModel {
public:
    BitModel() { reset(); }
    void reset() {
        bit_0_count = 1;
        bit_count = 2;
        bit_0_prob = 1u << (kBitLengthShift - 1);
        update_cycle = bits_until_update = 4;
    }
    void update();

    std::uint32_t bit_0_count, bit_count, bit_0_prob, update_cycle, bits_until_update;
};

/// Decodes one byte range (a chunk, or one layer of a chunk). It never reads outside [begin, end): a stream
/// that asks for more bytes than it has is corrupt.
class ArithDecoder {
public:
    /// Starts decoding at `begin` (reads the 4 bytes of the initial value).
    void init(const std::byte* begin, const std::byte* end);

    std::uint32_t decode_bit(BitModel& m) {
        const std::uint32_t x = m.bit_0_prob * (length_ >> kBitLengthShift);
        const std::uint32_t sym = value_ >= x;
        if (sym == 0) {
            length_ = x;
            ++m.bit_0_count;
        } else {
            value_ -= x;
            length_ -= x;
        }
        renorm();
        if (--m.bits_until_update == 0) m.update();
        return sym;
    }

    std::uint32_t decode_symbol(SymbolModel& m) {
        std::uint32_t sym, x, y = length_;
        if (!m.decoder_table.empty()) {
            length_ >>= kSymbolLengthShift;
            const std::uint32_t dv = value_ / length_;
            // value < length holds for any input bytes (init checks it, every step keeps it), so
            // dv < 2^15 + 2^15 / (length >> 15) <= 2^15 + 64: the table has entries up to there.
            const std::uint32_t t = dv >> m.table_shift;
            const std::uint32_t* dist = m.distribution.data();
            sym = m.decoder_table[t];
            std::uint32_t n = m.decoder_table[t + 1] + 1u;
            // The symbol is the last one whose distribution value is <= dv, in [sym, n). Bisect down to two
            // candidates (rarely needed with the fine table), then one branch-free step (the sentinel after
            // the last symbol stops it there).
            while (n > sym + 2) {
                const std::uint32_t k = (sym + n) >> 1;
                if (dist[k] > dv) n = k; else sym = k;
            }
            // The three bounds load together, so the choice costs one load on the decoder's critical path.
            const std::uint32_t d0 = dist[sym], d1 = dist[sym + 1], d2 = dist[sym + 2];
            sym += d1 <= dv ? 1u : 0u;
            std::uint32_t lo = d0, hi = d1;
            select_if_at_least(dv, d1, lo, d1, hi, d2);
            x = lo * length_;
            const std::uint32_t upper = hi * length_;  // wraps for the last symbol: unused then
            y = sym != m.last_symbol ? upper : y;
        } else {
            x = sym = 0;
            length_ >>= kSymbolLengthShift;
            std::uint32_t n = m.symbols, k = n >> 1;
            do {
                const std::uint32_t z = length_ * m.distribution[k];
                if (z > value_) {
                    n = k;
                    y = z;
                } else {
                    sym = k;
                    x = z;
                }
            } while ((k = (sym + n) >> 1) != sym);
        }
        value_ -= x;
        length_ = y - x;
        renorm();
        ++m.symbol_count[sym];
        if (--m.symbols_until_update == 0) m.update();
        return sym;
    }

    /// `bits` (1..32) raw bits, coded with a uniform distribution.
    std::uint32_t read_bits(std::uint32_t bits) {
        if (bits > 19) {
            const std::uint32_t low = read_short();
            const std::uint32_t high = read_bits(bits - 16) << 16;
            return high | low;
        }
        length_ >>= bits;
        const std::uint32_t sym = value_ / length_;
        value_ -= length_ * sym;
        renorm();
        return sym;
    }
    std::uint32_t read_short() {
        length_ >>= 16;
        const std::uint32_t sym = value_ / length_;
        value_ -= length_ * sym;
        renorm();
        return sym & 0xFFFFu;
    }
    std::uint32_t read_int() {
        const std::uint32_t low = read_short();
        return (read_short() << 16) | low;
    }

private:
    /// lo = a1 and hi = b1 when v >= bound. The data makes this a coin toss, and compilers turn the ?: into
    /// a branch whatever they are told; conditional moves keep it off the decoder's critical path.
    static void select_if_at_least(std::uint32_t v, std::uint32_t bound, std::uint32_t& lo, std::uint32_t a1,
                                   std::uint32_t& hi, std::uint32_t b1) {
#if defined(__GNUC__) && defined(__x86_64__)
        asm("cmpl %[bound], %[v]\n\tcmovael %[a1], %[lo]\n\tcmovael %[b1], %[hi]"
            : [lo] "+r"(lo), [hi] "+r"(hi)
            : [v] "r"(v), [bound] "r"(bound), [a1] "r"(a1), [b1] "r"(b1)
            : "cc");
#else
        const std::uint32_t mask = 0u - std::uint32_t(v >= bound);
        lo ^= (lo ^ a1) & mask;
        hi ^= (hi ^ b1) & mask;
#endif
    }

    /// Shifts in the bytes a short interval needs (none once length >= kMinLength). length > 0 always, so
    /// that is 0 to 3 bytes: as many as the leading zero bytes of length. With 4 bytes left they are read at
    /// once, without a branch on whether or how many are needed (which the data decides, so it would often
    /// be mispredicted); near the end of the stream byte by byte.
    void renorm() {
        if (end_ - p_ >= 4) [[likely]] {
            const unsigned bits = unsigned(__builtin_clz(length_)) & 24u;  // 8 per byte; length > 0
            std::uint32_t w;
            std::memcpy(&w, p_, 4);
            if constexpr (std::endian::native == std::endian::little) w = __builtin_bswap32(w);
            value_ = std::uint32_t(((std::uint64_t(value_) << 32) | w) >> (32 - bits));
            length_ <<= bits;
            p_ += bits >> 3;
            return;
        }
        while (length_ < kMinLength) {
            value_ = (value_ << 8) | next_byte();
            length_ <<= 8;
        }
    }
    std::uint32_t next_byte() {
        if (p_ == end_) past_end();
        return std::uint32_t(std::to_integer<std::uint8_t>(*p_++));
    }
    [[noreturn]] static void past_end();

    const std::byte* p_ = nullptr;
    const std::byte* end_ = nullptr;
    std::uint32_t value_ = 0, length_ = kMaxLength;
};

/// Encodes into a growing byte buffer; done() flushes so that a decoder reads exactly the bytes written.
class ArithEncoder {
public:
    ArithEncoder() { out_.reserve(1 << 16); }
    void encode_bit(BitModel& m, std::uint32_t bit);
    void encode_symbol(SymbolModel& m, std::uint32_t sym);
    void write_bits(std::uint32_t bits, std::uint32_t value);
    void write_short(std::uint32_t value);
    void write_int(std::uint32_t value);
    /// Flush the interval; the bytes are in bytes() afterwards.
    void done();
    const std::vector<std::uint8_t>& bytes() const { return out_; }

private:
    void propagate_carry();
    void renorm();

    std::vector<std::uint8_t> out_;
    std::uint32_t base_ = 0, length_ = kMaxLength;
};

}  // namespace indoormap::io::laz
