// Height filters relative to each storey's floor (seed 000 §4.1 removes floors and ceilings; seed 000 §4.2
// slices 1.7–2.3 m for walls; seed 002 §2.1 clips −0.1…2.6 m for navigation).
#pragma once

#include "indoormap/preprocess/storeys.hpp"

#include <vector>

namespace indoormap {

/// keep[i]: the point lies in [floor + from_m, floor + to_m] of its storey.
std::vector<bool> storey_band_mask(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, double from_m,
                                   double to_m);

struct FloorCeilingParams {
    double floor_margin_m = 0.15;    ///< points up to this height above a floor level are floor [m]
    double ceiling_margin_m = 0.15;  ///< points this close below any ceiling level or above are ceiling [m]
};

/// keep[i]: the point is neither floor nor ceiling of its storey.
std::vector<bool> floor_ceiling_mask(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys,
                                     const FloorCeilingParams& params);

}  // namespace indoormap
