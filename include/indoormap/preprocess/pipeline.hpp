// The preprocessing chain (seed 000 §4.1, seed 002 §2.1), each step switchable:
//   storeys → dynamic objects → statistical outliers → voxel grid → moving least squares → floor/ceiling filter
// Storeys and dynamic objects run on the raw scans (they need every ray); the floor/ceiling filter is off by
// default because the room and navigation stages need the floors.
#pragma once

#include "indoormap/preprocess/dynamic_objects.hpp"
#include "indoormap/preprocess/height_filter.hpp"
#include "indoormap/preprocess/mls.hpp"
#include "indoormap/preprocess/outliers.hpp"
#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/preprocess/voxel_grid.hpp"

#include <string>
#include <vector>

namespace indoormap {

struct PreprocessParams {
    StoreyParams storeys;
    bool dynamic_objects = true;
    DynamicParams dynamic;
    bool outliers = true;
    OutlierParams outlier;
    bool voxel = true;
    VoxelGridParams voxel_grid;
    bool mls = true;
    MlsParams mls_params;
    bool floor_ceiling = false;
    FloorCeilingParams floor_ceiling_params;
};

struct StepReport {
    std::string step;
    std::size_t points_in = 0, points_out = 0;
    double seconds = 0;
};

struct PreprocessResult {
    PointCloud cloud;  ///< cleaned points (scan_id kept where the voxel grid keeps it)
    std::vector<StoreyInfo> storeys;
    std::vector<StepReport> steps;
};

/// Throws UsageError for parameters out of range (checked before any work).
void check_params(const PreprocessParams& p, const Bounds& scene);

PreprocessResult preprocess(const ScanSet& scans, const PreprocessParams& params, Context& ctx);

}  // namespace indoormap
