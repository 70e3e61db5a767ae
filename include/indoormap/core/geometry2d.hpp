// Plane geometry shared by the stages, the evaluation and the generator.
#pragma once

#include <Eigen/Core>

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

}  // namespace indoormap
