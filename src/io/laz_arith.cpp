#include "laz_arith.hpp"

#include <algorithm>

namespace indoormap::io::laz {

SymbolModel::SymbolModel(std::uint32_t n) : symbols(n), last_symbol(n - 1) {
    if (n < 2 || n > (1u << 11)) throw std::logic_error("LAZ symbol model size out of range");
    // Alphabets above 16 symbols get a lookup table that narrows the decoder's search to a few entries:
    // the smallest power of two >= 2n entries, at most 2^12.
    if (n > 16) {
        std::uint32_t table_bits = 2;
        while ((1u << table_bits) < 2 * n && table_bits < 12) ++table_bits;
        table_size = 1u << table_bits;
        table_shift = std::uint32_t(kSymbolLengthShift) - table_bits;
        // Entries past table_size (all the last symbol) cover every dv the decoder can compute, up to
        // 2^15 + 64 (see decode_symbol), and the entry after that.
        decoder_table.assign(table_size + 2 + (64u >> table_shift) + 1, 0);
    }
    distribution.assign(n + 2, 0xFFFFFFFFu);
    symbol_count.assign(n, 0);
    reset();
}

void SymbolModel::reset() {
    total_count = 0;
    update_cycle = symbols;
    for (auto& c : symbol_count) c = 1;
    update();
    symbols_until_update = update_cycle = (symbols + 6) >> 1;
}

void SymbolModel::update(bool with_table) {
    // Halve the counts when their total passes the limit, so the model keeps adapting.
    if ((total_count += update_cycle) > kSymbolMaxCount) {
        total_count = 0;
        for (auto& c : symbol_count) total_count += (c = (c + 1) >> 1);
    }
    std::uint32_t sum = 0;
    const std::uint32_t scale = 0x80000000u / total_count;
    if (table_size == 0 || !with_table) {
        for (std::uint32_t k = 0; k < symbols; ++k) {
            distribution[k] = (scale * sum) >> (31 - kSymbolLengthShift);
            sum += symbol_count[k];
        }
    } else {
        // Entry s >= 1 is the last symbol whose value >> table_shift is below s (so the symbol of any value
        // in slice s is at least entry s and at most entry s + 1): the number of such symbols less one,
        // counted as a histogram and a prefix sum rather than with a loop per symbol.
        std::fill(decoder_table.begin(), decoder_table.end(), std::uint16_t(0));
        for (std::uint32_t k = 0; k < symbols; ++k) {
            distribution[k] = (scale * sum) >> (31 - kSymbolLengthShift);
            sum += symbol_count[k];
            ++decoder_table[(distribution[k] >> table_shift) + 1];
        }
        std::uint16_t below = 0;
        for (std::size_t t = 1; t < decoder_table.size(); ++t) {
            below = std::uint16_t(below + decoder_table[t]);
            decoder_table[t] = std::uint16_t(below - 1);
        }
    }
    // Updates become rarer as the model settles.
    update_cycle = (5 * update_cycle) >> 2;
    const std::uint32_t max_cycle = (symbols + 6) << 3;
    if (update_cycle > max_cycle) update_cycle = max_cycle;
    symbols_until_update = update_cycle;
}

void BitModel::update() {
    if ((bit_count += update_cycle) > kBitMaxCount) {
        bit_count = (bit_count + 1) >> 1;
        bit_0_count = (bit_0_count + 1) >> 1;
        if (bit_0_count == bit_count) ++bit_count;
    }
    const std::uint32_t scale = 0x80000000u / bit_count;
    bit_0_prob = (bit_0_count * scale) >> (31 - kBitLengthShift);
    update_cycle = (5 * update_cycle) >> 2;
    if (update_cycle > 64) update_cycle = 64;
    bits_until_update = update_cycle;
}

void ArithDecoder::init(const std::byte* begin, const std::byte* end) {
    p_ = begin;
    end_ = end;
    length_ = kMaxLength;
    value_ = 0;
    for (int k = 0; k < 4; ++k) value_ = (value_ << 8) | next_byte();
    // Every later step keeps value < length whatever the bytes are (so no symbol or table index can leave
    // its range); only this start value can break it.
    if (value_ >= length_) throw Corrupt("the compressed stream starts with an impossible value");
}

void ArithDecoder::past_end() { throw Corrupt("the compressed stream runs past the end of its bytes"); }

void ArithEncoder::propagate_carry() {
    std::size_t i = out_.size();
    while (i > 0 && out_[i - 1] == 0xFF) out_[--i] = 0;
    if (i > 0) ++out_[i - 1];
}

void ArithEncoder::renorm() {
    do {
        out_.push_back(std::uint8_t(base_ >> 24));
        base_ <<= 8;
    } while ((length_ <<= 8) < kMinLength);
}

void ArithEncoder::encode_bit(BitModel& m, std::uint32_t bit) {
    const std::uint32_t x = m.bit_0_prob * (length_ >> kBitLengthShift);
    if (bit == 0) {
        length_ = x;
        ++m.bit_0_count;
    } else {
        const std::uint32_t init_base = base_;
        base_ += x;
        length_ -= x;
        if (init_base > base_) propagate_carry();
    }
    if (length_ < kMinLength) renorm();
    if (--m.bits_until_update == 0) m.update();
}

void ArithEncoder::encode_symbol(SymbolModel& m, std::uint32_t sym) {
    const std::uint32_t init_base = base_;
    if (sym == m.last_symbol) {
        const std::uint32_t x = m.distribution[sym] * (length_ >> kSymbolLengthShift);
        base_ += x;
        length_ -= x;
    } else {
        length_ >>= kSymbolLengthShift;
        const std::uint32_t x = m.distribution[sym] * length_;
        base_ += x;
        length_ = m.distribution[sym + 1] * length_ - x;
    }
    if (init_base > base_) propagate_carry();
    if (length_ < kMinLength) renorm();
    ++m.symbol_count[sym];
    if (--m.symbols_until_update == 0) m.update(false);
}

void ArithEncoder::write_bits(std::uint32_t bits, std::uint32_t value) {
    if (bits > 19) {
        write_short(value & 0xFFFFu);
        value >>= 16;
        bits -= 16;
    }
    const std::uint32_t init_base = base_;
    base_ += value * (length_ >>= bits);
    if (init_base > base_) propagate_carry();
    if (length_ < kMinLength) renorm();
}

void ArithEncoder::write_short(std::uint32_t value) {
    const std::uint32_t init_base = base_;
    base_ += (value & 0xFFFFu) * (length_ >>= 16);
    if (init_base > base_) propagate_carry();
    if (length_ < kMinLength) renorm();
}

void ArithEncoder::write_int(std::uint32_t value) {
    write_short(value & 0xFFFFu);
    write_short(value >> 16);
}

void ArithEncoder::done() {
    // Pick a final value inside the interval that needs as few bytes as possible, then pad with zeros so
    // the decoder's 4-byte look-ahead stays inside the stream.
    const std::uint32_t init_base = base_;
    bool another_byte = true;
    if (length_ > 2 * kMinLength) {
        base_ += kMinLength;
        length_ = kMinLength >> 1;
    } else {
        base_ += kMinLength >> 1;
        length_ = kMinLength >> 9;
        another_byte = false;
    }
    if (init_base > base_) propagate_carry();
    renorm();
    out_.push_back(0);
    out_.push_back(0);
    if (another_byte) out_.push_back(0);
}

}  // namespace indoormap::io::laz
