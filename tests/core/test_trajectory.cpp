#include "indoormap/core/scan_set.hpp"

#include <gtest/gtest.h>

using namespace indoormap;

namespace {
Trajectory line_trajectory() {
    Trajectory t;
    for (int k = 0; k <= 10; ++k) {
        TrajectoryPose p;
        p.time = 100.0 + k;
        p.position = {double(k), 0.0, 1.5};
        t.poses.push_back(p);
    }
    return t;
}
}  // namespace

TEST(Trajectory, InterpolatesLinearlyBetweenPoses) {
    const Trajectory t = line_trajectory();
    auto p = t.position_at(103.25);
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x(), 3.25, 1e-12);
    EXPECT_NEAR(p->z(), 1.5, 1e-12);
    EXPECT_NEAR(t.position_at(100.0)->x(), 0.0, 1e-12);
    EXPECT_NEAR(t.position_at(110.0)->x(), 10.0, 1e-12);
    EXPECT_DOUBLE_EQ(t.max_gap(), 1.0);
}

TEST(Trajectory, RefusesTimesFarOutsideItsSpan) {
    const Trajectory t = line_trajectory();
    EXPECT_TRUE(t.position_at(99.5));  // within the 1 s tolerance: clamped
    EXPECT_FALSE(t.position_at(90.0));
    EXPECT_FALSE(t.position_at(120.0));
    EXPECT_FALSE(Trajectory{}.position_at(0.0));
}

TEST(ScanSet, SensorPositionComesFromViewpointOrTrajectory) {
    ScanSet s;
    s.points.resize(2);
    s.points.scan_id = {0, 1};
    s.points.time = {0.0, 104.5};
    s.scans.resize(2);
    s.scans[0].viewpoint = Viewpoint{{1.0, 2.0, 3.0}, Eigen::Quaterniond::Identity()};
    s.trajectory = line_trajectory();
    EXPECT_EQ(*s.sensor_position(0), Eigen::Vector3d(1.0, 2.0, 3.0));
    EXPECT_NEAR(s.sensor_position(1)->x(), 4.5, 1e-12);
    EXPECT_EQ(s.viewpoint_count(), 1u);
}
