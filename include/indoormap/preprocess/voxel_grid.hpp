// Voxel-grid downsampling (seed 000 §4.1): all points in a cubic voxel are replaced by their centroid.
// The grid is aligned to multiples of the leaf in world coordinates. Voxel keys hold 32 bits per axis, so any
// building-sized extent works with any leaf (4·10^9 voxels along an axis) (PCL's VoxelGrid refuses small leaves on large clouds because its
// 32-bit index overflows). Colour, intensity and time are averaged; classification,
// scan id and extra fields are taken from the voxel's first point. Output order: by voxel index (z, then
// y, then x), independent of the thread count. Cost: a parallel sort of n 128-bit values (key and index).
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/point_cloud.hpp"

namespace indoormap {

struct VoxelGridParams {
    double leaf_m = 0.05;       ///< voxel edge [m] [Limit: > 0]
    bool average_time = true;   ///< false: the first point's time (its sensor pose stays meaningful)
};

PointCloud voxel_downsample(const PointCloud& cloud, const VoxelGridParams& params, Context& ctx);

}  // namespace indoormap
