// The voxels a segment crosses (Amanatides & Woo), shared by the ray casting of the dynamic-object filter and
// of the rooms stage.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>

namespace indoormap {

/// Visits the voxels of a grid (corner `lo`, edge `voxel`, `dims` cells per axis) that the segment from a
/// (in voxel `start`) to b (in voxel `end`) crosses, from a's voxel up to but not including b's, calling
/// visit(x, y, z). Stops where the segment leaves the grid.
template <class Visit>
void traverse_voxels(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& lo, double voxel,
                     const std::array<int, 3>& dims, const std::array<int, 3>& start, const std::array<int, 3>& end, Visit&& visit) {
    const Eigen::Vector3d d = b - a;
    int step[3];
    double tmax[3], tdelta[3];
    for (int k = 0; k < 3; ++k) {
        step[k] = d[k] > 0 ? 1 : (d[k] < 0 ? -1 : 0);
        if (step[k] == 0) {
            tmax[k] = tdelta[k] = 1e300;
            continue;
        }
        tmax[k] = (lo[k] + (start[k] + (step[k] > 0 ? 1 : 0)) * voxel - a[k]) / d[k];
        tdelta[k] = voxel / std::abs(d[k]);
    }
    std::array<int, 3> c = start;
    // A segment inside the grid crosses at most dims[0] + dims[1] + dims[2] voxels.
    for (int guard = dims[0] + dims[1] + dims[2]; guard >= 0; --guard) {
        if (c == end) return;
        visit(c[0], c[1], c[2]);
        const int k = tmax[0] < tmax[1] ? (tmax[0] < tmax[2] ? 0 : 2) : (tmax[1] < tmax[2] ? 1 : 2);
        if (tmax[k] > 1.0) return;
        c[std::size_t(k)] += step[k];
        tmax[k] += tdelta[k];
        if (c[std::size_t(k)] < 0 || c[std::size_t(k)] >= dims[std::size_t(k)]) return;
    }
}

}  // namespace indoormap
