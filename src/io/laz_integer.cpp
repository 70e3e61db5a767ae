#include "laz_integer.hpp"

#include <limits>

namespace indoormap::io::laz {

IntegerCodec::IntegerCodec(std::uint32_t bits, std::uint32_t contexts, std::uint32_t bits_high, std::uint32_t range)
    : bits_high_(bits_high) {
    if (range != 0) {
        corr_bits_ = 0;
        corr_range_ = range;
        for (std::uint32_t r = range; r != 0; r >>= 1) ++corr_bits_;
        if (corr_range_ == (1u << (corr_bits_ - 1))) --corr_bits_;
        corr_min_ = -std::int32_t(corr_range_ / 2);
        corr_max_ = std::int32_t(std::int64_t(corr_min_) + corr_range_ - 1);
    } else if (bits != 0 && bits < 32) {
        corr_bits_ = bits;
        corr_range_ = 1u << bits;
        corr_min_ = -std::int32_t(corr_range_ / 2);
        corr_max_ = std::int32_t(std::int64_t(corr_min_) + corr_range_ - 1);
    } else {
        corr_bits_ = 32;
        corr_range_ = 0;
        corr_min_ = std::numeric_limits<std::int32_t>::min();
        corr_max_ = std::numeric_limits<std::int32_t>::max();
    }
    k_models_.reserve(contexts);
    for (std::uint32_t i = 0; i < contexts; ++i) k_models_.emplace_back(corr_bits_ + 1);
    corr_models_.reserve(corr_bits_);
    for (std::uint32_t i = 1; i <= corr_bits_; ++i) corr_models_.emplace_back(i <= bits_high_ ? 1u << i : 1u << bits_high_);
}

void IntegerCodec::reset() {
    for (auto& m : k_models_) m.reset();
    zero_model_.reset();
    for (auto& m : corr_models_) m.reset();
    k_ = 0;
}

void IntegerCodec::compress(ArithEncoder& enc, std::int32_t pred, std::int32_t real, std::uint32_t context) {
    // The corrector lies in [-(range - 1), range - 1]; fold it into [corr_min, corr_max] (wrapping for 32 bits).
    std::int64_t corr = std::int64_t(real) - std::int64_t(pred);
    if (corr_range_ != 0) {
        if (corr < corr_min_) corr += corr_range_;
        else if (corr > corr_max_) corr -= corr_range_;
    } else {
        corr = std::int32_t(std::uint32_t(std::int64_t(real) - std::int64_t(pred)));
    }
    write_corrector(enc, std::int32_t(corr), k_models_[context]);
}

void IntegerCodec::write_corrector(ArithEncoder& enc, std::int32_t c, SymbolModel& k_model) {
    // k: the smallest interval [-(2^k - 1), 2^k] holding c.
    std::uint32_t c1 = c <= 0 ? std::uint32_t(0) - std::uint32_t(c) : std::uint32_t(c) - 1;
    k_ = 0;
    while (c1 != 0) {
        c1 >>= 1;
        ++k_;
    }
    enc.encode_symbol(k_model, k_);
    if (k_ == 0) {
        enc.encode_bit(zero_model_, std::uint32_t(c));
        return;
    }
    if (k_ >= 32) return;  // only corr_min itself needs 32 bits, and k says it all
    std::uint32_t u = c < 0 ? std::uint32_t(c) + ((1u << k_) - 1) : std::uint32_t(c) - 1;
    if (k_ <= bits_high_) {
        enc.encode_symbol(corr_models_[k_ - 1], u);
    } else {
        const std::uint32_t k1 = k_ - bits_high_;
        enc.encode_symbol(corr_models_[k_ - 1], u >> k1);
        enc.write_bits(k1, u & ((1u << k1) - 1));
    }
}

}  // namespace indoormap::io::laz
