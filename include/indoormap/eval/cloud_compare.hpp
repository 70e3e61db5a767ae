// Cloud-to-cloud distance (seed 000 §5.1, Fig. 5): for every point of a cloud, the distance to the nearest
// point of a reference (k-d tree), or — with a local model — to the plane fitted to its k nearest reference
// points, as CloudCompare's C2C tool does. How a user judges a tablet scan against a TLS reference.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/point_cloud.hpp"

#include <vector>

namespace indoormap {

struct CompareParams {
    bool local_plane = false;  ///< distance to a plane through the k nearest reference points
    int k = 6;                 ///< neighbours of the local plane
};

struct DistanceSummary {
    std::size_t points = 0;
    double mean = 0, median = 0, rms = 0, p95 = 0, max = 0;
    double within_5cm = 0;  ///< share of points closer than 5 cm
};

std::vector<float> cloud_to_cloud(const PointCloud& reference, const PointCloud& cloud, const CompareParams& params, Context& ctx);
DistanceSummary summarise(const std::vector<float>& distances);

}  // namespace indoormap
