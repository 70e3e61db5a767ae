#include "indoormap/core/scan_set.hpp"

#include <algorithm>

namespace indoormap {

double Trajectory::max_gap() const {
    double g = 0.0;
    for (std::size_t i = 1; i < poses.size(); ++i) g = std::max(g, poses[i].time - poses[i - 1].time);
    return g;
}

std::optional<Eigen::Vector3d> Trajectory::position_at(double t, double max_extrapolation_s) const {
    if (poses.empty()) return std::nullopt;
    if (t <= poses.front().time) {
        if (poses.front().time - t > max_extrapolation_s) return std::nullopt;
        return poses.front().position;
    }
    if (t >= poses.back().time) {
        if (t - poses.back().time > max_extrapolation_s) return std::nullopt;
        return poses.back().position;
    }
    auto hi = std::upper_bound(poses.begin(), poses.end(), t,
                               [](double v, const TrajectoryPose& p) { return v < p.time; });
    auto lo = hi - 1;
    const double w = (t - lo->time) / (hi->time - lo->time);
    return Eigen::Vector3d((1.0 - w) * lo->position + w * hi->position);
}

std::size_t ScanSet::viewpoint_count() const {
    return std::size_t(std::count_if(scans.begin(), scans.end(), [](const Scan& s) { return s.viewpoint.has_value(); }));
}

std::vector<Eigen::Vector3d> ScanSet::sensor_stations(double spacing) const {
    std::vector<Eigen::Vector3d> out;
    for (const auto& s : scans)
        if (s.viewpoint) out.push_back(s.viewpoint->position);
    for (const auto& pose : trajectory.poses)
        if (out.size() == viewpoint_count() || (pose.position - out.back()).norm() >= spacing) out.push_back(pose.position);
    return out;
}

std::optional<Eigen::Vector3d> ScanSet::sensor_position(std::size_t i) const {
    if (points.has_scan_id()) {
        const auto s = points.scan_id[i];
        if (s < scans.size() && scans[s].viewpoint) return scans[s].viewpoint->position;
    }
    if (!trajectory.empty() && points.has_time()) return trajectory.position_at(points.time[i]);
    return std::nullopt;
}

}  // namespace indoormap
