#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/height_histogram.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

using namespace indoormap;

namespace {
// A 6 x 4 m room: floor at f, ceiling at c, four walls, a table top at f + 0.75.
PointCloud box_room(double f, double c, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.005);
    PointCloud pc;
    auto add = [&](double x, double y, double z) {
        pc.x.push_back(float(x));
        pc.y.push_back(float(y));
        pc.z.push_back(float(z + noise(rng)));
    };
    for (int i = 0; i < 40000; ++i) add(6 * u(rng), 4 * u(rng), f);
    for (int i = 0; i < 40000; ++i) add(6 * u(rng), 4 * u(rng), c);
    for (int i = 0; i < 4000; ++i) add(2 + u(rng), 1 + u(rng), f + 0.75);
    for (int i = 0; i < 60000; ++i) {
        const double t = u(rng), z = f + (c - f) * u(rng);
        switch (i % 4) {
            case 0: add(6 * t, 0, z); break;
            case 1: add(6 * t, 4, z); break;
            case 2: add(0, 4 * t, z); break;
            default: add(6, 4 * t, z); break;
        }
    }
    return pc;
}
}  // namespace

TEST(HeightHistogram, FindsFloorAndCeilingOfABoxRoom) {
    const PointCloud pc = box_room(-1.73, 0.78, 1);
    const auto peaks = height_peaks(pc);
    ASSERT_GE(peaks.size(), 2u);
    EXPECT_NEAR(peaks.front().z, -1.73, 0.01);
    EXPECT_NEAR(peaks.back().z, 0.78, 0.01);
    const auto s = guess_storeys(peaks);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_NEAR(s[0].ceiling_z - s[0].floor_z, 2.51, 0.02);
}

TEST(HeightHistogram, RejectsBadBin) {
    PointCloud pc = box_room(0, 2.5, 2);
    HeightHistogramParams p;
    p.bin_m = 0;
    EXPECT_THROW(height_peaks(pc, p), UsageError);
}

TEST(HeightHistogram, ApartmentFloorNearMinus173) {
    INDOORMAP_REQUIRE_SHARED(dir, "a1-apartment");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    const ScanSet s = io::read_scan_set(files, {}, ctx);
    const auto peaks = height_peaks(s.points);
    ASSERT_FALSE(peaks.empty());
    EXPECT_NEAR(peaks.front().z, -1.73, 0.03);
}
