// Nearest-neighbour queries over a point cloud's local coordinates (nanoflann k-d tree).
// The index holds its own packed copy of the coordinates; results are indices into the cloud.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/point_cloud.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace indoormap {

/// The spread of a neighbourhood (points of the cloud by index): mean, covariance eigenvalues ascending
/// (normalised by the count) and their eigenvectors as columns — col(0) is a surface's normal.
struct LocalShape {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
    Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
};
LocalShape local_shape(const PointCloud& cloud, const std::uint32_t* indices, std::size_t count);

class PointIndex {
public:
    explicit PointIndex(const PointCloud& cloud);
    ~PointIndex();
    PointIndex(const PointIndex&) = delete;
    PointIndex& operator=(const PointIndex&) = delete;

    /// The k nearest points to q (local coordinates), nearest first; the point itself is included when
    /// q is a point of the cloud. Returns how many were found (≤ k). Thread-safe.
    std::size_t knn(const float q[3], std::size_t k, std::uint32_t* indices, float* squared_distances) const;

    /// For every point i of the cloud, its k nearest points (itself included) as knn() finds them, in no
    /// order to rely on (docs/design/point-index.md): fn(i, indices, squared_distances, found). Computed a tree leaf at a time — one radius
    /// query gathers the candidates of the leaf's points, which are then compared by brute force; a point
    /// whose neighbours might lie outside the gathered ball gets a query of its own — in parallel; fn must be
    /// thread-safe.
    using KnnVisitor = std::function<void(std::size_t i, const std::uint32_t* indices, const float* squared_distances,
                                          std::size_t found)>;
    void all_knn(std::size_t k, const KnnVisitor& fn, Progress* progress = nullptr) const;

    /// For every point i of the cloud, all points within `radius` of it (itself included), unsorted:
    /// fn(i, indices, squared_distances, count). A tree leaf at a time, as all_knn: one query gathers the
    /// candidates of the leaf's points (within radius + the leaf's half diagonal of its centre), compared by
    /// brute force; in parallel; fn must be thread-safe.
    using RadiusVisitor = KnnVisitor;
    void all_radius(float radius, const RadiusVisitor& fn, Progress* progress = nullptr) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace indoormap
