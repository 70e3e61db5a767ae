// Internal: LASzip's integer compressor — a value is coded as its corrector from a prediction: first the
// number of significant bits k of the corrector (one adaptive model per context), then the corrector's
// position within its 2^k interval (the high bits through a model for that k, the rest raw).
#pragma once

#include "laz_arith.hpp"

#include <cstdint>
#include <vector>

namespace indoormap::io::laz {

class IntegerCodec {
public:
    /// `bits`: width of the values (32 means any int32, wrapping); `contexts`: independent k models;
    /// `bits_high`: corrector bits coded through a model, the rest are raw.
    explicit IntegerCodec(std::uint32_t bits = 16, std::uint32_t contexts = 1, std::uint32_t bits_high = 8,
                          std::uint32_t range = 0);
    /// Back to the start state of a chunk.
    void reset();

    std::int32_t decompress(ArithDecoder& dec, std::int32_t pred, std::uint32_t context = 0) {
        // Unsigned arithmetic: the sum wraps exactly as the 32-bit encoder's did, without signed overflow.
        // On a copy of the coder, so that its value and length stay in registers instead of being stored and
        // reloaded around every model count update (which the compiler must assume might alias them).
        ArithDecoder local = dec;
        std::uint32_t real = std::uint32_t(pred) + std::uint32_t(read_corrector(local, k_models_[context]));
        dec = local;
        // A negative value takes corr_range up, one at or past corr_range takes it down; with masks, as the
        // signs of coordinate differences are random and a branch on them would be mispredicted half the time.
        const std::uint32_t negative = 0u - (real >> 31);
        const std::uint32_t over = 0u - std::uint32_t(real >= corr_range_);
        real += corr_range_ & negative;
        real -= corr_range_ & over & ~negative;
        return std::int32_t(real);
    }
    void compress(ArithEncoder& enc, std::int32_t pred, std::int32_t real, std::uint32_t context = 0);

    /// The k of the last value coded: LASzip uses it as context for the next coordinates.
    std::uint32_t k() const { return k_; }

private:
    std::int32_t read_corrector(ArithDecoder& dec, SymbolModel& k_model) {
        k_ = dec.decode_symbol(k_model);
        if (k_ == 0) return std::int32_t(dec.decode_bit(zero_model_));  // the corrector is 0 or 1
        if (k_ >= 32) return corr_min_;
        std::uint32_t c;
        if (k_ <= bits_high_) {
            c = dec.decode_symbol(corr_models_[k_ - 1]);
        } else {
            const std::uint32_t k1 = k_ - bits_high_;
            c = dec.decode_symbol(corr_models_[k_ - 1]);
            c = (c << k1) | dec.read_bits(k1);
        }
        // Back from [0, 2^k) to [-(2^k - 1), -2^(k-1)] or [2^(k-1) + 1, 2^k] (a mask for the random sign).
        const std::uint32_t upper = 0u - std::uint32_t(c >= (1u << (k_ - 1)));
        c += (1u & upper) | ((1u - (1u << k_)) & ~upper);
        return std::int32_t(c);
    }
    void write_corrector(ArithEncoder& enc, std::int32_t c, SymbolModel& k_model);

    std::uint32_t bits_high_;
    std::uint32_t corr_bits_, corr_range_;
    std::int32_t corr_min_, corr_max_;
    std::uint32_t k_ = 0;
    std::vector<SymbolModel> k_models_;    // one per context, corr_bits + 1 symbols
    BitModel zero_model_;                  // k == 0
    std::vector<SymbolModel> corr_models_;  // k = 1 .. corr_bits
};

}  // namespace indoormap::io::laz
