// Plane geometry shared by the stages, the evaluation and the generator.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <vector>

namespace indoormap {

/// Even-odd test of a point against a ring (open or closed, either orientation).
inline bool point_in_ring(const std::vector<Eigen::Vector2d>& r, const Eigen::Vector2d& q) {
    bool in = false;
    for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
        if ((r[i].y() > q.y()) != (r[j].y() > q.y()) && q.x() < (r[j].x() - r[i].x()) * (q.y() - r[i].y()) / (r[j].y() - r[i].y()) + r[i].x())
            in = !in;
    return in;
}

/// Distance from q to segment ab (to a when a and b coincide).
inline double distance_to_segment(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d ab = b - a;
    const double t = ab.squaredNorm() > 0 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + t * ab - q).norm();
}

/// Plan distance from q to a ring's nearest edge, inside or outside it.
inline double distance_to_edges(const std::vector<Eigen::Vector2d>& r, const Eigen::Vector2d& q) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) best = std::min(best, distance_to_segment(q, r[j], r[i]));
    return best;
}

/// Plan distance from q to a ring's area: 0 inside, else to its nearest edge.
inline double distance_to_ring(const std::vector<Eigen::Vector2d>& r, const Eigen::Vector2d& q) {
    return point_in_ring(r, q) ? 0.0 : distance_to_edges(r, q);
}

}  // namespace indoormap
