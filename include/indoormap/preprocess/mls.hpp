// Moving least squares smoothing (seed 000 §4.1): every point is projected onto a polynomial surface fitted
// to its neighbours within a radius, weighted by a Gaussian of their distance (as PCL's
// MovingLeastSquares with its default projection). Parallel; each point depends only on the input.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/point_cloud.hpp"

namespace indoormap {

struct MlsParams {
    double radius_m = 0.1;  ///< neighbourhood radius [m] [Limit: > 0]
    int order = 2;          ///< polynomial order: 1 = plane, 2 = quadric [Limit: 1..2]
    int min_neighbours = 6; ///< fewer neighbours: the point is kept as it is
};

/// The same points (and fields), moved onto the fitted surfaces.
PointCloud mls_smooth(const PointCloud& cloud, const MlsParams& params, Context& ctx);

}  // namespace indoormap
