// A scan set: the points of one or more scans in one frame, plus where the sensor was.
//
// Static scans (TLS, RGB-D panoramas) carry one viewpoint each; mobile mapping carries a trajectory of
// time-stamped poses and points carry their time. Later stages only ask "where was the sensor when it
// measured point i" (sensor_position), whatever the kind of sensor.
#pragma once

#include "indoormap/core/point_cloud.hpp"

#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace indoormap {

struct Viewpoint {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();                    ///< world frame [m]
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();      ///< sensor to world
};

struct TrajectoryPose {
    double time = 0.0;  ///< seconds, same clock as PointCloud::time
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// Time-ordered sensor poses of a mobile mapper.
class Trajectory {
public:
    std::vector<TrajectoryPose> poses;  ///< sorted by time, strictly increasing
    bool has_orientation = false;

    bool empty() const { return poses.empty(); }
    std::size_t size() const { return poses.size(); }
    /// Largest gap between consecutive poses [s].
    double max_gap() const;
    /// Position at time t: linear interpolation between the bracketing poses; clamped to the first/last pose
    /// when t lies outside by at most `max_extrapolation_s`, std::nullopt further out or when empty.
    std::optional<Eigen::Vector3d> position_at(double t, double max_extrapolation_s = 1.0) const;
};

struct Scan {
    std::string source;                   ///< file the scan came from
    std::string name;                     ///< its name within its file (E57 data3D name), empty for formats without scans
    std::optional<Viewpoint> viewpoint;   ///< scanner position, when known
    std::size_t begin = 0, end = 0;       ///< its points are [begin, end) of ScanSet::points
    std::size_t size() const { return end - begin; }
};

struct ScanSet {
    PointCloud points;        ///< all scans, concatenated; points.scan_id indexes `scans`
    std::vector<Scan> scans;  ///< one entry per input file (per scan of a multi-scan file), in input order
    Trajectory trajectory;    ///< mobile mapping: sensor poses (empty for static scans)

    std::size_t viewpoint_count() const;
    bool has_sensor_positions() const { return viewpoint_count() == scans.size() || !trajectory.empty(); }
    /// Where the sensor was when point i was measured: its scan's viewpoint, else the trajectory at the
    /// point's time. std::nullopt when neither is known.
    std::optional<Eigen::Vector3d> sensor_position(std::size_t i) const;
    /// Where sensors stood: every scan's viewpoint, and the trajectory's positions at least `spacing` apart.
    std::vector<Eigen::Vector3d> sensor_stations(double spacing = 0.25) const;
};

}  // namespace indoormap
