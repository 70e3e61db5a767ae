#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/synth/dataset.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace indoormap;

namespace {

Context& ctx_n(int threads) {
    static Context one(ContextOptions{1, spdlog::level::warn, ProgressStyle::None});
    static Context two(ContextOptions{2, spdlog::level::warn, ProgressStyle::None});
    return threads == 1 ? one : two;
}

ScanSet synth_scans(const std::string& preset, const std::string& sensor, std::uint64_t seed, std::size_t points,
                    synth::Building* out_building = nullptr) {
    const synth::Building b = synth::generate_building({preset, seed, -1});
    synth::ScanParams sp;
    sp.sensor = sensor;
    sp.points = points;
    sp.seed = seed;
    ScanSet s = synth::to_scan_set(synth::simulate_scans(b, sp, ctx_n(2)));
    if (out_building) *out_building = b;
    return s;
}

std::vector<std::filesystem::path> apartment_files(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

// Pedestrian and wall points of a synth scan, and how many of each a dynamic-object mask removes.
struct Removed {
    std::size_t ped = 0, ped_removed = 0, wall = 0, wall_removed = 0;
};
Removed removed(const ScanSet& s, const std::vector<bool>& keep) {
    Removed r;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        const auto l = synth::Label(s.points.classification[i]);
        r.ped += l == synth::Label::Pedestrian;
        r.ped_removed += l == synth::Label::Pedestrian && !keep[i];
        r.wall += l == synth::Label::Wall;
        r.wall_removed += l == synth::Label::Wall && !keep[i];
    }
    return r;
}

}  // namespace

TEST(VoxelGrid, CentroidsPerVoxelAlignedToTheWorldGrid) {
    PointCloud c;
    c.resize(4);
    c.x = {0.01f, 0.03f, 0.11f, 0.12f};
    c.y = {0.0f, 0.0f, 0.0f, 0.0f};
    c.z = {0.0f, 0.02f, 0.0f, 0.0f};
    c.rgb = {Rgb{0, 0, 0}, Rgb{100, 200, 50}, Rgb{1, 1, 1}, Rgb{3, 3, 3}};
    const PointCloud v = voxel_downsample(c, {0.05}, ctx_n(2));
    ASSERT_EQ(v.size(), 2u);
    EXPECT_FLOAT_EQ(v.x[0], 0.02f);
    EXPECT_FLOAT_EQ(v.z[0], 0.01f);
    EXPECT_EQ(v.rgb[0], (Rgb{50, 100, 25}));
    EXPECT_FLOAT_EQ(v.x[1], 0.115f);
}

TEST(VoxelGrid, AnyExtentWithASmallLeaf) {
    // 400 km across at 1 cm: 4·10^7 voxels along x, far beyond a 32-bit index.
    PointCloud c;
    c.origin = {500000.0, 5000000.0, 0.0};
    c.resize(3);
    c.x = {-200000.0f, -200000.004f, 200000.0f};
    const PointCloud v = voxel_downsample(c, {0.01}, ctx_n(2));
    EXPECT_EQ(v.size(), 2u);
    EXPECT_THROW(voxel_downsample(c, {0.0}, ctx_n(2)), UsageError);
}

TEST(Outliers, RemovesIsolatedPointsAndIsThreadIndependent) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0, 4);
    PointCloud c;
    for (int i = 0; i < 20000; ++i) {  // a dense plane
        c.x.push_back(u(rng));
        c.y.push_back(u(rng));
        c.z.push_back(0);
    }
    for (int i = 0; i < 50; ++i) {  // far, isolated points
        c.x.push_back(u(rng));
        c.y.push_back(u(rng));
        c.z.push_back(1.0f + u(rng));
    }
    const auto a = statistical_outlier_mask(c, {20, 1.0}, ctx_n(1));
    const auto b = statistical_outlier_mask(c, {20, 1.0}, ctx_n(2));
    EXPECT_EQ(a, b);
    std::size_t removed_far = 0;
    for (std::size_t i = 20000; i < c.size(); ++i) removed_far += !a[i];
    EXPECT_EQ(removed_far, 50u);
    EXPECT_THROW(statistical_outlier_mask(c, {0, 1.0}, ctx_n(1)), UsageError);
    EXPECT_THROW(statistical_outlier_mask(c, {20, -1.0}, ctx_n(1)), UsageError);
}

TEST(Mls, SmoothsANoisyPlaneAndIsThreadIndependent) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0, 2);
    std::normal_distribution<float> noise(0, 0.01f);
    PointCloud c;
    for (int i = 0; i < 20000; ++i) {
        c.x.push_back(u(rng));
        c.y.push_back(u(rng));
        c.z.push_back(1.0f + noise(rng));
    }
    const PointCloud a = mls_smooth(c, {0.1, 2, 6}, ctx_n(1));
    const PointCloud b = mls_smooth(c, {0.1, 2, 6}, ctx_n(2));
    EXPECT_EQ(a.z, b.z);
    auto rms = [](const PointCloud& p) {
        double s = 0;
        for (float z : p.z) s += (z - 1.0) * (z - 1.0);
        return std::sqrt(s / double(p.size()));
    };
    EXPECT_LT(rms(a), 0.4 * rms(c));
    EXPECT_THROW(mls_smooth(c, {-0.1, 2, 6}, ctx_n(1)), UsageError);
}

TEST(Storeys, ApartmentIsOneStoreyWithItsFloorAtMinus173) {
    INDOORMAP_REQUIRE_SHARED(dir, "a1-apartment");
    const ScanSet s = io::read_scan_set(apartment_files(dir), {}, ctx_n(2));
    const auto st = detect_storeys(s, {}, ctx_n(2));
    ASSERT_EQ(st.size(), 1u);
    EXPECT_NEAR(st[0].floor_z, -1.73, 0.03);
    EXPECT_GT(st[0].ceiling_z, 0.5);
}

TEST(Storeys, HouseHasThreeStoreysAtTheirTrueHeights) {
    for (std::uint64_t seed : {1, 2}) {
        for (const char* sensor : {"tls", "mobile"}) {
            synth::Building b;
            ScanSet s = synth_scans("house", sensor, seed, 150000, &b);
            const auto st = detect_storeys(s, {}, ctx_n(2));
            ASSERT_EQ(st.size(), 3u) << sensor << " seed " << seed;
            for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(st[k].floor_z, b.storeys[k].floor_z, 0.03) << sensor << " " << k;
            // Without sensor positions the bottom-up pairing finds them too.
            for (auto& sc : s.scans) sc.viewpoint.reset();
            s.trajectory = Trajectory{};
            const auto blind = detect_storeys(s, {}, ctx_n(2));
            ASSERT_EQ(blind.size(), 3u) << sensor << " without viewpoints";
            for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(blind[k].floor_z, b.storeys[k].floor_z, 0.03) << sensor << " seed " << seed << " storey " << k << " without viewpoints";
        }
    }
}

TEST(DynamicObjects, PedestriansGoWallsStay) {
    for (const auto& [preset, sensor, seed] : std::vector<std::tuple<std::string, std::string, int>>{
             {"office", "tls", 3}, {"apartment", "tls", 4}, {"house", "tls", 2}}) {
        const ScanSet s = synth_scans(preset, sensor, std::uint64_t(seed), 300000);
        const auto [ped, ped_removed, wall, wall_removed] = removed(s, dynamic_object_mask(s, {}, ctx_n(2)));
        ASSERT_GT(ped, 100u) << preset << " " << sensor;
        EXPECT_GE(double(ped_removed), 0.9 * double(ped)) << preset << " " << sensor << ": " << ped_removed << " of " << ped;
        EXPECT_LT(double(wall_removed), 0.01 * double(wall)) << preset << " " << sensor << ": " << wall_removed << " of " << wall;
    }
}

TEST(DynamicObjects, MobileAndTabletRemovePedestriansKeepWalls) {
    // Along a trajectory and with the short range and mis-registration of tablet scans the rays see through
    // only part of a pedestrian (apartment mobile seed 3: a third of its points; the walk leaves the room
    // soon after passing it). Seen at one time only and apart from what was seen at other times, it is one
    // object, and goes whole; walls and furniture stay.
    for (const auto& [preset, sensor, seed] : std::vector<std::tuple<std::string, std::string, int>>{
             {"apartment", "mobile", 3}, {"office", "mobile", 5}, {"office", "tablet", 6}}) {
        const ScanSet s = synth_scans(preset, sensor, std::uint64_t(seed), 300000);
        const auto keep = dynamic_object_mask(s, {}, ctx_n(2));
        const auto [ped, ped_removed, wall, wall_removed] = removed(s, keep);
        ASSERT_GT(ped, 100u) << preset << " " << sensor;
        EXPECT_LT(double(wall_removed), 0.01 * double(wall)) << preset << " " << sensor;
        EXPECT_GE(double(ped_removed), 0.9 * double(ped)) << preset << " " << sensor << ": " << ped_removed << " of " << ped;
        std::size_t furniture = 0, furniture_removed = 0;
        for (std::size_t i = 0; i < s.points.size(); ++i)
            if (synth::Label(s.points.classification[i]) == synth::Label::Furniture) {
                ++furniture;
                furniture_removed += !keep[i];
            }
        EXPECT_LT(double(furniture_removed), 0.02 * double(furniture)) << preset << " " << sensor;
    }
}

TEST(DynamicObjects, ASampleOfTestedPointsDecidesForAll) {
    // Large clouds: surfaces and decisions for a sample, the other points take their nearest tested point's.
    const ScanSet s = synth_scans("apartment", "tls", 4, 300000);
    DynamicParams sampled;
    sampled.max_tested = 100000;
    const auto [ped, ped_removed, wall, wall_removed] = removed(s, dynamic_object_mask(s, sampled, ctx_n(2)));
    ASSERT_GT(ped, 100u);
    EXPECT_GE(double(ped_removed), 0.9 * double(ped)) << ped_removed << " of " << ped;
    EXPECT_LT(double(wall_removed), 0.01 * double(wall));
}

TEST(DynamicObjects, SameResultWithOneOrTwoThreads) {
    for (const char* sensor : {"mobile", "tls"}) {
        const ScanSet s = synth_scans("apartment", sensor, 3, 100000);
        EXPECT_EQ(dynamic_object_mask(s, {}, ctx_n(1)), dynamic_object_mask(s, {}, ctx_n(2))) << sensor;
    }
}

TEST(Pipeline, BadParametersAreUsageErrors) {
    const ScanSet s = synth_scans("apartment", "tls", 1, 20000);
    PreprocessParams p;
    p.voxel_grid.leaf_m = 100.0;
    EXPECT_THROW(preprocess(s, p, ctx_n(2)), UsageError);
    p = {};
    p.mls_params.radius_m = -1;
    EXPECT_THROW(preprocess(s, p, ctx_n(2)), UsageError);
    p = {};
    p.outlier.k = 0;
    EXPECT_THROW(preprocess(s, p, ctx_n(2)), UsageError);
    p = {};
    const auto r = preprocess(s, p, ctx_n(2));
    EXPECT_EQ(r.storeys.size(), 1u);
    EXPECT_LT(r.cloud.size(), s.points.size());
    EXPECT_EQ(r.steps.size(), 5u);
}
