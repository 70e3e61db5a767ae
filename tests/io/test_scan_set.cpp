#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/io/scan_set_stream.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace indoormap;

namespace {
Context& quiet_context() {
    static Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    return ctx;
}
void write_text(const std::filesystem::path& p, const std::string& s) { std::ofstream(p) << s; }
}  // namespace

TEST(ScanSet, ApartmentHas561113PointsAnd16Viewpoints) {
    INDOORMAP_REQUIRE_SHARED(dir, "a1-apartment");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    ASSERT_EQ(files.size(), 16u);
    const ScanSet s = io::read_scan_set(files, {}, quiet_context());
    EXPECT_EQ(s.points.size(), 561113u);
    EXPECT_EQ(s.viewpoint_count(), 16u);
    EXPECT_TRUE(s.has_sensor_positions());
    EXPECT_TRUE(s.points.has_rgb());
    // scan16's VIEWPOINT is exactly the origin: a real viewpoint, not a missing one.
    const auto it = std::find_if(s.scans.begin(), s.scans.end(), [](const Scan& sc) { return sc.source.find("scan16") != std::string::npos; });
    ASSERT_NE(it, s.scans.end());
    ASSERT_TRUE(it->viewpoint);
    EXPECT_TRUE(it->viewpoint->position.isZero());
    // Every point knows its scan.
    for (std::size_t k = 0; k < s.scans.size(); ++k)
        for (std::size_t i = s.scans[k].begin; i < s.scans[k].end; i += 997) ASSERT_EQ(s.points.scan_id[i], k);
    // The floor lies near z = -1.73 m.
    const Bounds b = s.points.bounds();
    EXPECT_LT(b.min.z(), -1.73);
    EXPECT_GT(b.min.z(), -2.2);
}

TEST(ScanSet, ViewpointsFileOverridesAndMustMatchFileCount) {
    test::TempDir d;
    io::write_cloud(d / "a.ply", test::random_cloud(10, Eigen::Vector3d::Zero(), 1));
    io::write_cloud(d / "b.ply", test::random_cloud(20, Eigen::Vector3d::Zero(), 2));
    write_text(d / "vp.txt", "# x y z\n1 2 1.5\n3 4 1.5\n");
    io::ScanSetOptions o;
    o.viewpoints_file = d / "vp.txt";
    const ScanSet s = io::read_scan_set({d / "a.ply", d / "b.ply"}, o, quiet_context());
    ASSERT_EQ(s.scans.size(), 2u);
    EXPECT_EQ(s.points.size(), 30u);
    EXPECT_EQ(s.scans[1].begin, 10u);
    EXPECT_EQ(s.scans[1].viewpoint->position, Eigen::Vector3d(3, 4, 1.5));
    EXPECT_EQ(*s.sensor_position(15), Eigen::Vector3d(3, 4, 1.5));
    write_text(d / "vp1.txt", "1 2 1.5\n");
    o.viewpoints_file = d / "vp1.txt";
    EXPECT_THROW(io::read_scan_set({d / "a.ply", d / "b.ply"}, o, quiet_context()), InputError);
}

TEST(ScanSet, JsonViewpointsRoundTrip) {
    test::TempDir d;
    std::vector<Scan> scans(2);
    scans[0].source = "a.ply";
    scans[0].viewpoint = Viewpoint{{1, 2, 3}, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))};
    scans[1].source = "b.ply";
    scans[1].viewpoint = Viewpoint{{-1, 0, 1.25}, Eigen::Quaterniond::Identity()};
    io::write_viewpoints_json(d / "vp.json", scans);
    const auto v = io::read_viewpoints(d / "vp.json");
    ASSERT_EQ(v.size(), 2u);
    EXPECT_NEAR((v[0].position - scans[0].viewpoint->position).norm(), 0, 1e-12);
    EXPECT_NEAR(v[0].orientation.angularDistance(scans[0].viewpoint->orientation), 0, 1e-9);
    write_text(d / "bare.json", "[[1, 2, 3], {\"position\": [4, 5, 6]}]");
    EXPECT_EQ(io::read_viewpoints(d / "bare.json")[1].position, Eigen::Vector3d(4, 5, 6));
    write_text(d / "bad.json", "{\"viewpoints\": [[1, 2]]}");
    EXPECT_THROW(io::read_viewpoints(d / "bad.json"), InputError);
    write_text(d / "broken.json", "{\"viewpoints\": [");
    EXPECT_THROW(io::read_viewpoints(d / "broken.json"), InputError);
}

TEST(ScanSet, TrajectoryAssociatesPointsByTime) {
    test::TempDir d;
    PointCloud c;
    c.resize(3);
    c.time = {10.5, 11.0, 12.75};
    io::write_cloud(d / "m.ply", c);
    write_text(d / "traj.txt", "# time x y z qx qy qz qw\n12 2 0 1.6 0 0 0 1\n10 0 0 1.6 0 0 0 1\n11 1 0 1.6 0 0 0 1\n"
                               "13 3 0 1.6 0 0 0 1\n");
    io::ScanSetOptions o;
    o.trajectory_file = d / "traj.txt";
    const ScanSet s = io::read_scan_set({d / "m.ply"}, o, quiet_context());
    ASSERT_EQ(s.trajectory.size(), 4u);
    EXPECT_TRUE(s.trajectory.has_orientation);
    EXPECT_NEAR(s.sensor_position(0)->x(), 0.5, 1e-9);
    EXPECT_NEAR(s.sensor_position(2)->x(), 2.75, 1e-9);
    io::write_trajectory(d / "t2.txt", s.trajectory);
    EXPECT_EQ(io::read_trajectory(d / "t2.txt").size(), 4u);
    // Points without time cannot use a trajectory.
    io::write_cloud(d / "notime.ply", test::random_cloud(3));
    PointCloud nt;
    nt.resize(2);
    io::write_cloud(d / "nt.ply", nt);
    EXPECT_THROW(io::read_scan_set({d / "nt.ply"}, o, quiet_context()), InputError);
    write_text(d / "dup.txt", "1 0 0 0\n1 1 1 1\n");
    EXPECT_THROW(io::read_trajectory(d / "dup.txt"), InputError);
}

namespace {

// Every point and field of two clouds, bit for bit (coordinates relative to the same origin).
void expect_same_points(const PointCloud& a, const PointCloud& b) {
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.origin, b.origin);
    ASSERT_EQ(a.field_names(), b.field_names());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.x[i], b.x[i]) << i;
        ASSERT_EQ(a.y[i], b.y[i]) << i;
        ASSERT_EQ(a.z[i], b.z[i]) << i;
        ASSERT_EQ(a.time[i], b.time[i]) << i;
        ASSERT_EQ(a.scan_id[i], b.scan_id[i]) << i;
    }
    for (std::size_t f = 0; f < a.extra.size(); ++f)
        for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.extra[f].values[i], b.extra[f].values[i]) << a.extra[f].name << " " << i;
}

}  // namespace

TEST(ScanSetStream, AnInputUnderTheLimitIsReadAsReadScanSetReadsIt) {
    test::TempDir d;
    io::write_cloud(d / "a.ply", test::random_cloud(1000, Eigen::Vector3d::Zero(), 1));
    io::write_cloud(d / "b.ply", test::random_cloud(2000, Eigen::Vector3d(500000, 5000000, 100), 2));  // UTM-like: another origin
    io::write_cloud(d / "c.las", test::random_cloud(300, Eigen::Vector3d::Zero(), 3));
    const std::vector<std::filesystem::path> files{d / "a.ply", d / "b.ply", d / "c.las"};
    const ScanSet whole = io::read_scan_set(files, {}, quiet_context());
    const io::ScanSetStream stream(files, {});
    EXPECT_EQ(stream.declared_points(), 3300u);
    for (std::size_t chunk : {7ul, 1000ul, 100000ul}) {
        const io::SampledScanSet s = io::read_sample(stream, 1000000, chunk, quiet_context());
        EXPECT_EQ(s.points, 3300u);
        expect_same_points(s.set.points, whole.points);
        ASSERT_EQ(s.set.scans.size(), 3u);
        for (std::size_t k = 0; k < 3; ++k) {
            EXPECT_EQ(s.set.scans[k].begin, whole.scans[k].begin);
            EXPECT_EQ(s.set.scans[k].end, whole.scans[k].end);
            EXPECT_EQ(s.set.scans[k].source, whole.scans[k].source);
        }
        const Bounds b = whole.points.bounds();
        EXPECT_EQ(s.bounds.min, b.min);
        EXPECT_EQ(s.bounds.max, b.max);
    }
}

TEST(ScanSetStream, ALargerInputIsSampledEvenlyWhateverTheChunks) {
    test::TempDir d;
    io::write_cloud(d / "a.ply", test::random_cloud(1000, Eigen::Vector3d::Zero(), 1));
    io::write_cloud(d / "b.ply", test::random_cloud(2000, Eigen::Vector3d::Zero(), 2));
    io::write_cloud(d / "c.ply", test::random_cloud(500, Eigen::Vector3d::Zero(), 3));
    const std::vector<std::filesystem::path> files{d / "a.ply", d / "b.ply", d / "c.ply"};
    const ScanSet whole = io::read_scan_set(files, {}, quiet_context());
    const io::ScanSetStream stream(files, {});
    const io::SampledScanSet s = io::read_sample(stream, 700, 13, quiet_context());
    EXPECT_EQ(s.points, 3500u);
    ASSERT_EQ(s.set.points.size(), 700u);
    // One point in five, each scan its share, and the same points in chunks of any size.
    EXPECT_EQ(s.set.scans[0].size(), 200u);
    EXPECT_EQ(s.set.scans[1].size(), 400u);
    EXPECT_EQ(s.set.scans[2].size(), 100u);
    EXPECT_EQ(s.scan_points, (std::vector<std::size_t>{1000, 2000, 500}));  // every point of each scan counted
    for (std::size_t i = 0; i < 700; ++i) {
        ASSERT_EQ(s.set.points.x[i], whole.points.x[5 * i + 4]) << i;
        ASSERT_EQ(s.set.points.scan_id[i], whole.points.scan_id[5 * i + 4]) << i;
    }
    expect_same_points(io::read_sample(stream, 700, 100000, quiet_context()).set.points, s.set.points);
    const Bounds b = whole.points.bounds();
    EXPECT_EQ(s.bounds.min, b.min);
    EXPECT_EQ(s.bounds.max, b.max);
    EXPECT_EQ(s.layout.size(), 1u);
    EXPECT_EQ(s.layout.field_names(), whole.points.field_names());
}
