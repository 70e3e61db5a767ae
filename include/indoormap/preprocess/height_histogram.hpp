// Height histogram: horizontal surfaces (floors, ceilings, table tops) show as peaks in the distribution of
// point heights. A quick look at a cloud's vertical structure; the storey detector refines it with normals.
#pragma once

#include "indoormap/core/point_cloud.hpp"

#include <vector>

namespace indoormap {

struct HeightPeak {
    double z = 0.0;           ///< bin centre [m, world]
    std::size_t count = 0;    ///< points within ±bin/2 (after smoothing)
    double share = 0.0;       ///< count / all points
};

struct HeightHistogramParams {
    double bin_m = 0.05;              ///< bin height [m] [Limit: > 0]
    double min_peak_ratio = 0.2;      ///< a peak holds at least this share of the largest bin [0..1]
    double min_separation_m = 0.4;    ///< of two peaks closer than this, the smaller is dropped [m]
};

/// Peaks of the z histogram, ordered by height.
std::vector<HeightPeak> height_peaks(const PointCloud& cloud, const HeightHistogramParams& params = {});

/// A first guess of one storey's floor and ceiling: the lowest and the highest peak.
struct StoreyGuess {
    double floor_z = 0.0, ceiling_z = 0.0;
};
std::vector<StoreyGuess> guess_storeys(const std::vector<HeightPeak>& peaks, double min_storey_height_m = 2.0);

}  // namespace indoormap
