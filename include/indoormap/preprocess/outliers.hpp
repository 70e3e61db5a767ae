// Statistical outlier removal (seed 000 §4.1): for every point the mean distance to its k nearest
// neighbours; with μ and σ the mean and standard deviation of those means over the cloud, points whose mean
// distance exceeds μ + α·σ are outliers. Like PCL's StatisticalOutlierRemoval, which the seed used, only
// the upper side is rejected: points in dense areas are not outliers. Parallel, deterministic.
// Cost: one k-d tree build and n k-NN queries.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/point_cloud.hpp"

#include <vector>

namespace indoormap {

struct OutlierParams {
    int k = 20;          ///< neighbours per point [Limit: >= 1]
    double alpha = 1.0;  ///< standard-deviation multiplier [Limit: >= 0]
};

/// keep[i] is false for outliers. Throws UsageError for k < 1 or alpha < 0.
std::vector<bool> statistical_outlier_mask(const PointCloud& cloud, const OutlierParams& params, Context& ctx);

}  // namespace indoormap
