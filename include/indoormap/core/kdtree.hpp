// Nearest-neighbour queries over a point cloud's local coordinates (nanoflann k-d tree).
// The index holds its own packed copy of the coordinates; results are indices into the cloud.
#pragma once

#include "indoormap/core/point_cloud.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

namespace indoormap {

class PointIndex {
public:
    explicit PointIndex(const PointCloud& cloud);
    ~PointIndex();
    PointIndex(const PointIndex&) = delete;
    PointIndex& operator=(const PointIndex&) = delete;

    /// The k nearest points to q (local coordinates), nearest first; the point itself is included when
    /// q is a point of the cloud. Returns how many were found (≤ k). Only points closer than
    /// sqrt(max_squared_distance) are considered: a known upper bound of the k-th distance (e.g. from a
    /// neighbouring query, by the triangle inequality) prunes the search without changing its result.
    /// Thread-safe.
    std::size_t knn(const float q[3], std::size_t k, std::uint32_t* indices, float* squared_distances,
                    float max_squared_distance = std::numeric_limits<float>::max()) const;
    /// All points within `radius` of q, as (index, squared distance), unsorted. Thread-safe.
    std::size_t radius(const float q[3], float radius, std::vector<std::pair<std::uint32_t, float>>& out) const;

    /// The cloud's indices in a space-filling-curve order: querying in this order keeps the tree in cache.
    const std::vector<std::uint32_t>& spatial_order() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace indoormap
