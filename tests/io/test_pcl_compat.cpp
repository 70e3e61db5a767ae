// Our PCD/PLY readers and writers against PCL's, an independent implementation of the same formats.
#include "indoormap/io/cloud_io.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

using namespace indoormap;

TEST(PclCompat, ApartmentScanReadsAsPclReadsIt) {
    INDOORMAP_REQUIRE_SHARED(dir, "a1-apartment");
    for (const char* name : {"scan1.pcd", "scan16.pcd"}) {
        const auto path = dir / name;
        pcl::PointCloud<pcl::PointXYZRGB> ref;
        ASSERT_EQ(pcl::io::loadPCDFile(path.string(), ref), 0);
        const auto ours = io::read_cloud(path);
        ASSERT_EQ(ours.cloud.size(), ref.size()) << name;
        for (std::size_t i = 0; i < ref.size(); ++i) {
            ASSERT_EQ(ours.cloud.x[i], ref[i].x);
            ASSERT_EQ(ours.cloud.y[i], ref[i].y);
            ASSERT_EQ(ours.cloud.z[i], ref[i].z);
            ASSERT_EQ(ours.cloud.rgb[i], (Rgb{ref[i].r, ref[i].g, ref[i].b}));
        }
        ASSERT_TRUE(ours.viewpoint);
        EXPECT_NEAR(ours.viewpoint->position.x(), ref.sensor_origin_.x(), 1e-6);
        EXPECT_NEAR(ours.viewpoint->position.y(), ref.sensor_origin_.y(), 1e-6);
    }
}

namespace {
pcl::PointCloud<pcl::PointXYZRGB> pcl_cloud(std::size_t n) {
    const PointCloud c = test::random_cloud(n);
    pcl::PointCloud<pcl::PointXYZRGB> p;
    p.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        p[i].x = c.x[i];
        p[i].y = c.y[i];
        p[i].z = c.z[i];
        p[i].r = c.rgb[i].r;
        p[i].g = c.rgb[i].g;
        p[i].b = c.rgb[i].b;
    }
    p.sensor_origin_ = Eigen::Vector4f(1.0f, 2.0f, 3.0f, 0.0f);
    return p;
}
void expect_equal(const PointCloud& ours, const pcl::PointCloud<pcl::PointXYZRGB>& ref) {
    ASSERT_EQ(ours.size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) {
        ASSERT_EQ(ours.x[i], ref[i].x);
        ASSERT_EQ(ours.z[i], ref[i].z);
        ASSERT_EQ(ours.rgb[i], (Rgb{ref[i].r, ref[i].g, ref[i].b}));
    }
}
}  // namespace

TEST(PclCompat, ReadsWhatPclWrites) {
    test::TempDir d;
    const auto ref = pcl_cloud(3000);
    ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed((d / "c.pcd").string(), ref), 0);
    ASSERT_EQ(pcl::io::savePCDFileBinary((d / "b.pcd").string(), ref), 0);
    ASSERT_EQ(pcl::io::savePCDFileASCII((d / "a.pcd").string(), ref), 0);
    ASSERT_EQ(pcl::io::savePLYFileBinary((d / "b.ply").string(), ref), 0);
    for (const char* f : {"c.pcd", "b.pcd", "b.ply"}) {
        SCOPED_TRACE(f);
        expect_equal(io::read_cloud(d / f).cloud, ref);
    }
    const auto a = io::read_cloud(d / "a.pcd");  // PCL's ascii keeps 8 significant digits
    ASSERT_EQ(a.cloud.size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(a.cloud.x[i], ref[i].x, 1e-5);
    const auto c = io::read_cloud(d / "c.pcd");
    ASSERT_TRUE(c.viewpoint);
    EXPECT_EQ(c.viewpoint->position, Eigen::Vector3d(1, 2, 3));
}

TEST(PclCompat, PclReadsWhatWeWrite) {
    test::TempDir d;
    const PointCloud c = test::random_cloud(2000);
    io::WriteOptions w;
    w.viewpoint = Viewpoint{{4, 5, 6}, Eigen::Quaterniond::Identity()};
    for (auto enc : {io::Encoding::Binary, io::Encoding::Ascii}) {
        w.encoding = enc;
        io::write_cloud(d / "o.pcd", c, w);
        pcl::PointCloud<pcl::PointXYZRGB> ref;
        ASSERT_EQ(pcl::io::loadPCDFile((d / "o.pcd").string(), ref), 0);
        ASSERT_EQ(ref.size(), c.size());
        for (std::size_t i = 0; i < c.size(); ++i) {
            ASSERT_NEAR(ref[i].x, c.x[i], enc == io::Encoding::Ascii ? 6e-5 : 0.0);
            ASSERT_EQ((Rgb{ref[i].r, ref[i].g, ref[i].b}), c.rgb[i]);
        }
        EXPECT_FLOAT_EQ(ref.sensor_origin_.z(), 6.0f);
        io::write_cloud(d / "o.ply", c, w);
        pcl::PointCloud<pcl::PointXYZ> plyref;
        ASSERT_EQ(pcl::io::loadPLYFile((d / "o.ply").string(), plyref), 0);
        ASSERT_EQ(plyref.size(), c.size());
        EXPECT_NEAR(plyref[17].y, c.y[17], 6e-5);
    }
}
