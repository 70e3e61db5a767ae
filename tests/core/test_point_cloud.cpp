#include "indoormap/core/point_cloud.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

using namespace indoormap;

TEST(PointCloud, ResizeKeepsOptionalFieldsAbsentOrSized) {
    PointCloud c;
    c.resize(10);
    EXPECT_EQ(c.size(), 10u);
    EXPECT_FALSE(c.has_rgb());
    c.rgb.resize(10);
    c.add_field("room", ScalarType::Int32, 3.0f);
    c.resize(20);
    EXPECT_EQ(c.rgb.size(), 20u);
    EXPECT_EQ(c.find_field("room")->values.size(), 20u);
    EXPECT_EQ(c.find_field("room")->values[5], 3.0f);
    EXPECT_NO_THROW(c.check_consistent());
    c.intensity.resize(3);
    EXPECT_THROW(c.check_consistent(), std::logic_error);
}

TEST(PointCloud, AppendReexpressesCoordinatesAgainstOwnOrigin) {
    PointCloud a;
    a.origin = {500000.0, 5400000.0, 300.0};
    a.resize(1);
    a.x[0] = 1.25f;
    PointCloud b;
    b.origin = {500010.0, 5400000.0, 300.0};
    b.resize(1);
    b.x[0] = 0.5f;
    b.add_field("room", ScalarType::UInt16, 7.0f);
    a.append(b);
    ASSERT_EQ(a.size(), 2u);
    EXPECT_DOUBLE_EQ(a.world(1).x(), 500010.5);
    EXPECT_DOUBLE_EQ(a.world(0).x(), 500001.25);
    // A field present in only one side is kept and zero for the other.
    ASSERT_NE(a.find_field("room"), nullptr);
    EXPECT_EQ(a.find_field("room")->values[0], 0.0f);
    EXPECT_EQ(a.find_field("room")->values[1], 7.0f);
}

TEST(PointCloud, FilterKeepsOrderAndAllFields) {
    PointCloud c = test::random_cloud(100);
    const float x7 = c.x[7], l7 = c.find_field("label")->values[7];
    std::vector<bool> keep(100, false);
    keep[3] = keep[7] = true;
    c.filter(keep);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(c.x[1], x7);
    EXPECT_EQ(c.find_field("label")->values[1], l7);
    EXPECT_EQ(c.rgb.size(), 2u);
    EXPECT_NO_THROW(c.check_consistent());
}

TEST(PointCloud, ASliceIsTheFilterOfItsRange) {
    const PointCloud c = test::random_cloud(100, Eigen::Vector3d(500, 0, 0));
    std::vector<bool> keep(100, false);
    for (std::size_t i = 20; i < 45; ++i) keep[i] = true;
    PointCloud f = c;
    f.filter(keep);
    const PointCloud s = c.slice(20, 45);
    ASSERT_EQ(s.size(), 25u);
    EXPECT_EQ(s.origin, c.origin);
    EXPECT_EQ(s.field_names(), f.field_names());
    EXPECT_TRUE(s.x == f.x && s.y == f.y && s.z == f.z && s.rgb == f.rgb && s.time == f.time && s.intensity == f.intensity);
    EXPECT_EQ(s.find_field("label")->values, f.find_field("label")->values);
    EXPECT_NO_THROW(s.check_consistent());
    EXPECT_EQ(c.slice(100, 100).size(), 0u);
    EXPECT_THROW(c.slice(50, 101), std::logic_error);
}

TEST(PointCloud, BoundsAreInWorldCoordinates) {
    PointCloud c;
    c.origin = {1000.0, 2000.0, 0.0};
    c.resize(2);
    c.x = {-1.0f, 2.0f};
    c.y = {0.5f, -0.5f};
    c.z = {0.0f, 3.0f};
    const Bounds b = c.bounds();
    EXPECT_DOUBLE_EQ(b.min.x(), 999.0);
    EXPECT_DOUBLE_EQ(b.max.x(), 1002.0);
    EXPECT_DOUBLE_EQ(b.min.y(), 1999.5);
    EXPECT_DOUBLE_EQ(b.max.z(), 3.0);
    EXPECT_TRUE(PointCloud{}.bounds().empty());
}

TEST(PointCloud, LocalOriginKeepsSmallFramesAtZeroAndShiftsGeoreferencedOnes) {
    EXPECT_TRUE(local_origin_for({12.0, -40.0, 2.0}).isZero());
    const Eigen::Vector3d o = local_origin_for({512345.678, 5412345.9, 312.0});
    EXPECT_DOUBLE_EQ(o.x(), 512300.0);
    EXPECT_DOUBLE_EQ(o.y(), 5412300.0);
    EXPECT_DOUBLE_EQ(o.z(), 300.0);
    // The float residual of a UTM coordinate is then well below a millimetre.
    const double world = 512345.678;
    EXPECT_NEAR(o.x() + double(float(world - o.x())), world, 1e-5);
}
