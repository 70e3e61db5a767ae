// LAZ against files other programs wrote (../shared/data/las, from laspy's test data): each LAZ file decodes
// to exactly the cloud of its uncompressed LAS twin, field by field and point by point; COPC files read as
// LAZ. Bad LAZ input ends in one InputError line, never a crash, hang or huge allocation.
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>

using namespace indoormap;

namespace {



template <class A>
std::size_t first_difference(const A& a, const A& b) {
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!(a[i] == b[i])) return i;
    return a.size();
}

// Every field the LAS reader fills, compared exactly (the same records give the same floats).
void expect_same_cloud(const PointCloud& a, const PointCloud& b) {
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_EQ(first_difference(a.x, b.x), a.size()) << "x";
    EXPECT_EQ(first_difference(a.y, b.y), a.size()) << "y";
    EXPECT_EQ(first_difference(a.z, b.z), a.size()) << "z";
    ASSERT_EQ(a.intensity.size(), b.intensity.size());
    EXPECT_EQ(first_difference(a.intensity, b.intensity), a.intensity.size()) << "intensity";
    ASSERT_EQ(a.classification.size(), b.classification.size());
    EXPECT_EQ(first_difference(a.classification, b.classification), a.classification.size()) << "classification";
    ASSERT_EQ(a.time.size(), b.time.size());
    EXPECT_EQ(first_difference(a.time, b.time), a.time.size()) << "time";
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    for (std::size_t i = 0; i < a.rgb.size(); ++i) {
        if (a.rgb[i].r != b.rgb[i].r || a.rgb[i].g != b.rgb[i].g || a.rgb[i].b != b.rgb[i].b) {
            ADD_FAILURE() << "rgb differs at point " << i;
            break;
        }
    }
    ASSERT_EQ(a.scan_id.size(), b.scan_id.size());
    EXPECT_EQ(first_difference(a.scan_id, b.scan_id), a.scan_id.size()) << "scan_id";
    ASSERT_EQ(a.extra.size(), b.extra.size());
    for (std::size_t k = 0; k < a.extra.size(); ++k) {
        EXPECT_EQ(a.extra[k].name, b.extra[k].name);
        EXPECT_EQ(first_difference(a.extra[k].values, b.extra[k].values), a.size()) << a.extra[k].name;
    }
}

}  // namespace

class LazPairs : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(LazPairs, DecodesToTheRecordsOfItsLasTwin) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    const auto [laz, las] = GetParam();
    const auto z = io::read_cloud(dir / laz);
    const auto l = io::read_cloud(dir / las);
    EXPECT_EQ(z.encoding.substr(0, 3), "LAZ");
    expect_same_cloud(z.cloud, l.cloud);
}

INSTANTIATE_TEST_SUITE_P(SharedFiles, LazPairs,
                         ::testing::Values(std::make_pair("simple.laz", "simple.las"),
                                           std::make_pair("1_4_w_evlr.laz", "1_4_w_evlr.las"),
                                           std::make_pair("extra.laz", "extrabytes.las")));

TEST(Laz, SameCloudForOneThreadAndMany) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    const auto many = io::read_cloud(dir / "simple.copc.laz");
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const auto single = io::read_cloud(dir / "simple.copc.laz");
    expect_same_cloud(many.cloud, single.cloud);
}

TEST(Laz, CopcReadsAsLaz) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    const auto f = io::read_cloud(dir / "simple.copc.laz");
    EXPECT_EQ(f.cloud.size(), 1065u);
    EXPECT_EQ(f.encoding, "LAZ 1.4 format 7");
    EXPECT_TRUE(f.cloud.has_rgb());
    EXPECT_TRUE(f.cloud.has_time());
    // Its points are simple.las's in octree order: the same bounds.
    const auto las = io::read_cloud(dir / "simple.las");
    const Bounds a = f.cloud.bounds(), b = las.cloud.bounds();
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.min[k], b.min[k], 1e-3);
        EXPECT_NEAR(a.max[k], b.max[k], 1e-3);
    }
}

namespace {

std::string read_bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

using test::write_bytes;

template <class T>
T get_at(const std::string& s, std::size_t off) {
    T v{};
    if (off + sizeof v <= s.size()) std::memcpy(&v, s.data() + off, sizeof v);
    return v;
}

template <class T>
void put_at(std::string& s, std::size_t off, T v) {
    if (off + sizeof v <= s.size()) std::memcpy(s.data() + off, &v, sizeof v);
}

// Where the laszip VLR's header starts (the 54 bytes before its body), or 0.
std::size_t laszip_vlr_at(const std::string& s) {
    std::size_t pos = get_at<std::uint16_t>(s, 94);
    const auto n = get_at<std::uint32_t>(s, 100);
    for (std::uint32_t k = 0; k < n && pos + 54 <= s.size(); ++k) {
        if (std::memcmp(s.data() + pos + 2, "laszip encoded", 14) == 0) return pos;
        pos += 54 + get_at<std::uint16_t>(s, pos + 20);
    }
    return 0;
}

// One deterministic mutation of a LAZ file: flipped bytes anywhere or in the points, a truncation, a lying
// chunk table (offset, count or entries), a lying laszip VLR (length, item list, chunk size) or lying layer
// sizes in the first chunk.
std::string mutate(const std::string& good, int kind, std::mt19937& rng) {
    std::string s = good;
    const std::size_t point_offset = get_at<std::uint32_t>(s, 96);
    const auto table = std::size_t(get_at<std::int64_t>(s, point_offset));
    const std::size_t vlr = laszip_vlr_at(s);
    auto pick = [&](std::size_t lo, std::size_t hi) { return lo + rng() % std::max<std::size_t>(1, hi - lo); };
    switch (kind) {
        case 0:  // flip 1-8 bytes anywhere
            for (int i = 0, n = 1 + int(rng() % 8); i < n; ++i) s[pick(0, s.size())] ^= char(1 + rng() % 255);
            break;
        case 1:  // flip bytes in the compressed points
            for (int i = 0, n = 1 + int(rng() % 4); i < n; ++i) s[pick(point_offset + 8, table)] ^= char(1 + rng() % 255);
            break;
        case 2: s.resize(pick(0, s.size())); break;
        case 3: put_at<std::int64_t>(s, point_offset, std::int64_t(rng() % (2 * s.size())) - 8); break;
        case 4: put_at<std::uint32_t>(s, table + 4, std::uint32_t(rng())); break;
        case 5:
            for (int i = 0; i < 4; ++i) s[pick(table + 8, s.size())] = char(rng());
            break;
        case 6: put_at<std::uint16_t>(s, vlr + 20, std::uint16_t(rng())); break;
        case 7: put_at<std::uint16_t>(s, vlr + 54 + 32, std::uint16_t(rng() % 6)); break;
        case 8: put_at<std::uint32_t>(s, vlr + 54 + 12, std::uint32_t(rng() % 3 == 0 ? 0xFFFFFFFFu : rng() % 2000)); break;
        default: {  // layer sizes or item sizes
            put_at<std::uint32_t>(s, point_offset + 8 + get_at<std::uint16_t>(s, 105) + 4 * (rng() % 10), std::uint32_t(rng()));
            put_at<std::uint16_t>(s, vlr + 54 + 36 + 6 * (rng() % 3), std::uint16_t(rng() % 64));
        }
    }
    return s;
}

}  // namespace

TEST(Laz, MutatedFilesGiveOneLineErrorsNeverACrash) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    test::TempDir d;
    std::mt19937 rng(25);
    int read = 0, refused = 0;
    for (const char* name : {"simple.laz", "1_4_w_evlr.laz", "extra.laz", "simple.copc.laz"}) {
        const std::string good = read_bytes(dir / name);
        for (int i = 0; i < 80; ++i) {
            const int kind = i % 10;
            const auto p = d / (std::string("m") + std::to_string(i) + "-" + name);
            write_bytes(p, mutate(good, kind, rng));
            try {
                io::read_cloud(p);
                ++read;
            } catch (const InputError& e) {
                ++refused;
                const std::string m = e.what();
                EXPECT_NE(m.find(p.string()), std::string::npos) << m;
                EXPECT_EQ(m.find('\n'), std::string::npos) << m;
            } catch (const std::exception& e) {
                ADD_FAILURE() << name << " mutation " << i << " (kind " << kind << "): not an InputError: " << e.what();
            }
        }
    }
    EXPECT_EQ(read + refused, 320);
    EXPECT_GT(refused, 160) << "most mutations must be caught";
}

TEST(Laz, TruncatedInsideThePointsOrChunkTableIsRefused) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    test::TempDir d;
    for (const char* name : {"simple.laz", "1_4_w_evlr.laz", "extra.laz", "simple.copc.laz"}) {
        const std::string good = read_bytes(dir / name);
        const std::size_t point_offset = get_at<std::uint32_t>(good, 96);
        const auto table = std::size_t(get_at<std::int64_t>(good, point_offset));
        for (std::size_t cut : {std::size_t(0), std::size_t(100), point_offset, point_offset + 9, point_offset + 500,
                                good.size() / 2, table - 1, table + 4, table + 9}) {
            const auto p = d / (std::to_string(cut) + name);
            write_bytes(p, good.substr(0, cut));
            EXPECT_THROW(io::read_cloud(p), InputError) << name << " cut at " << cut;
        }
    }
}

namespace {

// A cloud in the shape of a scan: points along scan lines (so the coordinate predictions matter), times that
// mostly advance regularly with jumps, colour, classes, scan ids, extra fields — and its LAS and LAZ files.
PointCloud scan_like_cloud(std::size_t n, unsigned seed) {
    PointCloud c = test::random_cloud(n, Eigen::Vector3d(500000.0, 4000000.0, 100.0), seed);
    std::mt19937 rng(seed);
    c.scan_id.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const float t = float(i) * 0.001f;
        c.x[i] = 3.0f * std::cos(t) + float(rng() % 100) * 1e-4f;
        c.y[i] = 3.0f * std::sin(t);
        c.z[i] = float(i % 977) * 0.003f;
        c.time[i] = 1.7e9 + double(i) * 1e-5 + (i % 5000 == 0 ? 3.0 : 0.0);
        c.scan_id[i] = std::uint16_t(i / 20000);
        if (i % 3 == 0 && i > 0) c.rgb[i] = c.rgb[i - 1];  // runs of equal colour, as scanners give
    }
    return c;
}

}  // namespace

TEST(LazWrite, WhatWeWriteDecodesToWhatWeEncoded) {
    test::TempDir d;
    // 120,000 points: three chunks, the last one partial.
    for (const bool colour : {true, false}) {
        PointCloud c = scan_like_cloud(120000, colour ? 7u : 8u);
        if (!colour) c.rgb.clear();
        io::write_cloud(d / "a.las", c);
        io::write_cloud(d / "a.laz", c);
        const auto las = io::read_cloud(d / "a.las");
        const auto laz = io::read_cloud(d / "a.laz");
        EXPECT_EQ(laz.encoding, colour ? "LAZ 1.4 format 7" : "LAZ 1.4 format 6");
        expect_same_cloud(laz.cloud, las.cloud);
        EXPECT_LT(std::filesystem::file_size(d / "a.laz"), std::filesystem::file_size(d / "a.las") / 2);
    }
}

TEST(LazWrite, EmptyAndSinglePointClouds) {
    test::TempDir d;
    for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(2), std::size_t(50001)}) {
        const PointCloud c = scan_like_cloud(n, 3);
        io::write_cloud(d / "a.las", c);
        io::write_cloud(d / "a.laz", c);
        expect_same_cloud(io::read_cloud(d / "a.laz").cloud, io::read_cloud(d / "a.las").cloud);
    }
}
