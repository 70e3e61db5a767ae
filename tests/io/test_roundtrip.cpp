// Every writer's output read back by our reader gives the same cloud (within the format's resolution).
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

using namespace indoormap;

namespace {

struct Case {
    std::string name;
    std::string ext;
    io::Encoding encoding;
    double coord_tol;  // [m]
    bool keeps_viewpoint;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

void expect_same(const PointCloud& a, const PointCloud& b, double tol) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Eigen::Vector3d d = a.world(i) - b.world(i);
        ASSERT_LE(d.cwiseAbs().maxCoeff(), tol) << "point " << i;
    }
    ASSERT_EQ(b.intensity.size(), a.size());
    ASSERT_EQ(b.rgb.size(), a.size());
    ASSERT_EQ(b.time.size(), a.size());
    ASSERT_EQ(b.classification.size(), a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.intensity[i], b.intensity[i]) << i;
        ASSERT_EQ(a.rgb[i], b.rgb[i]) << i;
        ASSERT_DOUBLE_EQ(a.time[i], b.time[i]) << i;
        ASSERT_EQ(a.classification[i], b.classification[i]) << i;
    }
    for (const auto& f : a.extra) {
        const ScalarField* g = b.find_field(f.name);
        ASSERT_NE(g, nullptr) << f.name;
        for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(f.values[i], g->values[i]) << f.name << " " << i;
    }
}

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, LocalFrame) {
    const Case& c = GetParam();
    test::TempDir dir;
    const PointCloud a = test::random_cloud(5000);
    io::WriteOptions w;
    w.encoding = c.encoding;
    w.viewpoint = Viewpoint{{1.5, -2.25, 1.2}, Eigen::Quaterniond(0.9, 0.1, 0.3, 0.2).normalized()};
    const auto path = dir / ("cloud." + c.ext);
    io::write_cloud(path, a, w);
    const io::CloudFile f = io::read_cloud(path);
    expect_same(a, f.cloud, c.coord_tol);
    if (c.keeps_viewpoint) {
        ASSERT_TRUE(f.viewpoint);
        EXPECT_NEAR((f.viewpoint->position - w.viewpoint->position).norm(), 0.0, 1e-6);
        EXPECT_NEAR(f.viewpoint->orientation.angularDistance(w.viewpoint->orientation), 0.0, 1e-5);
    }
}

TEST_P(RoundTrip, GeoreferencedCoordinatesKeepMillimetres) {
    const Case& c = GetParam();
    test::TempDir dir;
    const PointCloud a = test::random_cloud(2000, {512300.0, 5412300.0, 300.0}, 7);
    const auto path = dir / ("utm." + c.ext);
    io::WriteOptions w;
    w.encoding = c.encoding;
    io::write_cloud(path, a, w);
    const io::CloudFile f = io::read_cloud(path);
    EXPECT_FALSE(f.cloud.origin.isZero()) << "a georeferenced cloud should get a local origin";
    expect_same(a, f.cloud, std::max(c.coord_tol, 1e-4));
}

TEST_P(RoundTrip, EmptyCloud) {
    const Case& c = GetParam();
    test::TempDir dir;
    PointCloud a;
    const auto path = dir / ("empty." + c.ext);
    io::WriteOptions w;
    w.encoding = c.encoding;
    io::write_cloud(path, a, w);
    if (c.ext == "xyz") {
        EXPECT_THROW(io::read_cloud(path), InputError);  // a text file of no points says so
    } else {
        EXPECT_EQ(io::read_cloud(path).cloud.size(), 0u);
    }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(Case{"ply_binary", "ply", io::Encoding::Binary, 1e-6, true},
                                           Case{"ply_ascii", "ply", io::Encoding::Ascii, 6e-5, true},
                                           Case{"pcd_binary", "pcd", io::Encoding::Binary, 1e-6, true},
                                           Case{"pcd_ascii", "pcd", io::Encoding::Ascii, 6e-5, true},
                                           Case{"las", "las", io::Encoding::Binary, 5.1e-4, false},
                                           Case{"xyz", "xyz", io::Encoding::Ascii, 6e-5, false}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
