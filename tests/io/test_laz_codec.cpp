// The layered LAZ item codecs on their own: records that switch between scanner channels (which none of
// the shared files do), odd return numbers, time jumps between sequences, scan angles and point sources
// — encoded by our encoders and decoded by our decoders record for record. And the coder's pieces that the
// decoder computes differently from LASzip for speed (the running median, the symbol search) against
// LASzip's way of computing them.
#include "../../src/io/laz_items.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace indoormap::io::laz;

namespace {

constexpr std::size_t kRecord = 30 + 6 + 3;  // point14, rgb14, three extra bytes

std::vector<std::uint8_t> random_records(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<std::uint8_t> recs(n * kRecord);
    std::int32_t x = 1000, y = -5000, z = 300;
    double t[4] = {1.0e5, 2.0e5, 3.0e5, 4.0e5};
    for (std::size_t i = 0; i < n; ++i) {
        std::uint8_t* p = recs.data() + i * kRecord;
        const std::uint32_t ch = rng() % 10 < 7 ? 0 : rng() % 4;  // mostly one channel, switches now and then
        x += int(rng() % 200) - 100;
        y += int(rng() % 200) - 90;
        z += int(rng() % 21) - 10;
        put(p, x);
        put(p + 4, y);
        put(p + 8, z);
        put(p + 12, std::uint16_t(rng() % 3 == 0 ? rng() : 500));
        const std::uint32_t nret = 1 + rng() % 15, ret = rng() % 8 == 0 ? rng() % 16 : 1 + rng() % nret;
        p[14] = std::uint8_t(ret | (nret << 4));
        p[15] = std::uint8_t((rng() % 16) * (rng() % 4 == 0) | (ch << 4) | ((rng() % 2) << 6));
        p[16] = std::uint8_t(rng() % 5 == 0 ? rng() : 2);
        p[17] = std::uint8_t(rng() % 7 == 0 ? rng() : 0);
        put(p + 18, std::int16_t(rng() % 4 == 0 ? int(rng() % 60000) - 30000 : -20));
        put(p + 20, std::uint16_t(rng() % 50 == 0 ? rng() : 7));
        if (rng() % 3 != 0) t[ch] += rng() % 100 == 0 ? 1.0e4 : 1.0e-5 * double(1 + rng() % 3);
        put(p + 22, t[ch]);
        for (int c = 0; c < 3; ++c) put(p + 30 + 2 * c, std::uint16_t(rng() % 4 == 0 ? rng() : 40000));
        for (int b = 0; b < 3; ++b) p[36 + b] = std::uint8_t(b == 2 ? 9 : rng());
    }
    return recs;
}

}  // namespace

TEST(LazCodec, LayeredRecordsRoundTripAcrossScannerChannels) {
    const std::vector<Item> items = {{ItemType::Point14, 30, 3}, {ItemType::Rgb14, 6, 3}, {ItemType::Byte14, 3, 3}};
    const std::size_t offsets[3] = {0, 30, 36};
    for (unsigned seed : {1u, 2u, 3u}) {
        const std::size_t n = 20000;
        const auto recs = random_records(n, seed);
        std::vector<std::unique_ptr<LayeredEncoder>> enc;
        std::uint32_t context = 0;
        for (std::size_t k = 0; k < items.size(); ++k) {
            enc.push_back(make_layered_encoder(items[k]));
            enc.back()->init(recs.data() + offsets[k], context);
        }
        for (std::size_t i = 1; i < n; ++i)
            for (std::size_t k = 0; k < items.size(); ++k) enc[k]->write(recs.data() + i * kRecord + offsets[k], context);
        std::vector<std::vector<std::uint8_t>> bytes;
        for (auto& e : enc)
            for (auto& l : e->layers()) bytes.push_back(std::move(l));
        ASSERT_EQ(bytes.size(), 9u + 1u + 3u);
        EXPECT_TRUE(bytes[12].empty()) << "a byte that never changes has no layer";

        std::vector<Layer> layers;
        for (const auto& b : bytes) layers.push_back({reinterpret_cast<const std::byte*>(b.data()), b.size()});
        std::vector<std::unique_ptr<LayeredDecoder>> dec;
        std::vector<std::uint8_t> out(n * kRecord);
        std::memcpy(out.data(), recs.data(), kRecord);
        std::size_t first_layer = 0;
        context = 0;
        for (std::size_t k = 0; k < items.size(); ++k) {
            dec.push_back(make_layered_decoder(items[k]));
            const std::size_t nl = dec.back()->layer_count();
            dec.back()->init(out.data() + offsets[k], std::span<const Layer>(layers.data() + first_layer, nl), context);
            first_layer += nl;
        }
        for (std::size_t i = 1; i < n; ++i)
            for (std::size_t k = 0; k < items.size(); ++k) dec[k]->read(out.data() + i * kRecord + offsets[k], context);
        std::size_t first_bad = n;
        for (std::size_t i = 0; i < n && first_bad == n; ++i)
            if (std::memcmp(out.data() + i * kRecord, recs.data() + i * kRecord, kRecord) != 0) first_bad = i;
        EXPECT_EQ(first_bad, n) << "seed " << seed;
    }
}

namespace {

// LASzip's running median insertion, as its encoder and decoder do it: the reference for Median5::add.
struct ReferenceMedian5 {
    std::int32_t v[5] = {0, 0, 0, 0, 0};
    bool high = true;
    void add(std::int32_t x) {
        if (high) {
            if (x < v[2]) {
                v[4] = v[3];
                v[3] = v[2];
                if (x < v[0]) {
                    v[2] = v[1];
                    v[1] = v[0];
                    v[0] = x;
                } else if (x < v[1]) {
                    v[2] = v[1];
                    v[1] = x;
                } else {
                    v[2] = x;
                }
            } else {
                if (x < v[3]) {
                    v[4] = v[3];
                    v[3] = x;
                } else {
                    v[4] = x;
                }
                high = false;
            }
        } else {
            if (v[2] < x) {
                v[0] = v[1];
                v[1] = v[2];
                if (v[4] < x) {
                    v[2] = v[3];
                    v[3] = v[4];
                    v[4] = x;
                } else if (v[3] < x) {
                    v[2] = v[3];
                    v[3] = x;
                } else {
                    v[2] = x;
                }
            } else {
                if (v[1] < x) {
                    v[0] = v[1];
                    v[1] = x;
                } else {
                    v[0] = x;
                }
                high = true;
            }
        }
    }
};

}  // namespace

TEST(LazCodec, RunningMedianFollowsLaszipsInsertion) {
    std::mt19937 rng(7);
    for (int range : {3, 50, 1 << 30}) {  // many ties, some, almost none
        Median5 m;
        ReferenceMedian5 ref;
        for (int i = 0; i < 100000; ++i) {
            const std::int32_t x = rng() % 10 == 0 ? std::int32_t(rng()) : std::int32_t(rng() % range) - range / 2;
            m.add(x);
            ref.add(x);
            ASSERT_EQ(m.get(), ref.v[2]) << "range " << range << ", value " << i;
            for (int k = 0; k < 5; ++k) ASSERT_EQ(m.v[k], ref.v[k]) << "range " << range << ", value " << i;
            ASSERT_EQ(m.high, ref.high) << "range " << range << ", value " << i;
        }
    }
}

TEST(LazCodec, SymbolsOfAnyDistributionDecodeAsEncoded) {
    // Alphabets with and without a decoding table, symbols drawn uniformly, concentrated on a few values
    // (many rare symbols share a table slice) and piled on the last symbol, mixed with raw bits and bits,
    // and long enough for the models to update many times.
    std::mt19937 rng(11);
    for (std::uint32_t symbols : {2u, 5u, 16u, 17u, 33u, 128u, 256u, 516u, 2048u}) {
        for (int shape = 0; shape < 3; ++shape) {
            const std::size_t n = 60000;
            std::vector<std::uint32_t> sym(n), raw(n), bits(n);
            for (std::size_t i = 0; i < n; ++i) {
                const std::uint32_t u = rng() % symbols;
                sym[i] = shape == 0 ? u : shape == 1 ? (rng() % 8 == 0 ? u : u % 3) : (rng() % 4 == 0 ? u : symbols - 1);
                bits[i] = 1 + rng() % 32;
                raw[i] = std::uint32_t(rng()) >> (32 - bits[i]);
            }
            SymbolModel em(symbols), dm(symbols);
            BitModel eb, db;
            ArithEncoder enc;
            for (std::size_t i = 0; i < n; ++i) {
                enc.encode_symbol(em, sym[i]);
                if (i % 5 == 0) enc.write_bits(bits[i], raw[i]);
                if (i % 3 == 0) enc.encode_bit(eb, sym[i] & 1);
            }
            enc.done();
            const auto& b = enc.bytes();
            ArithDecoder dec;
            const auto* begin = reinterpret_cast<const std::byte*>(b.data());
            dec.init(begin, begin + b.size());
            for (std::size_t i = 0; i < n; ++i) {
                ASSERT_EQ(dec.decode_symbol(dm), sym[i]) << symbols << " symbols, shape " << shape << ", symbol " << i;
                if (i % 5 == 0) {
                    ASSERT_EQ(dec.read_bits(bits[i]), raw[i]) << symbols << " symbols, raw " << i;
                }
                if (i % 3 == 0) {
                    ASSERT_EQ(dec.decode_bit(db), sym[i] & 1) << symbols << " symbols, bit " << i;
                }
            }
        }
    }
}
