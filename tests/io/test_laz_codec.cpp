// The layered LAZ item codecs on their own: records that switch between scanner channels (which none of
// the shared files do), odd return numbers, time jumps between sequences, scan angles and point sources
// — encoded by our encoders and decoded by our decoders record for record.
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
