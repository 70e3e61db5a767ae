// Dynamic objects (pedestrians, moved furniture) — seed 002 removed them by hand. A point is dynamic when
// the space it occupies was seen empty at another time.
//
// Static scans (viewpoints): each scan becomes a spherical range image (cells twice its angular point
// spacing, each holding the nearest return); a point of one scan is dynamic when one of the
// `compare_scans` nearest other scans saw clearly farther — by `end_margin_m` + 1 % of the range — in its
// direction, taking the nearest return of the cell and its 8 neighbours so that depth edges never count and
// cells without returns (glass, out of range) veto.
//
// Mobile mapping (trajectory): observations are 10-second slices of the walk, and rays are traced instead.
// Rays are traversed voxel by voxel (Amanatides–Woo) from the sensor to each point of a sample. Per voxel we
// count the hits of each observation and the pass-throughs of observations that did not hit it; in a voxel
// whose points form a plane, a ray passes through only where it crosses that plane inside the voxel (a ray
// grazing a wall runs beside it), elsewhere it must pass near the points' centre; the last `end_margin_m` of
// a ray (its own surface, blurred by noise) proves nothing. A point is dynamic when the pass-throughs by
// others reach both `min_free_rays` and `free_to_hit_ratio` × the voxel's hits.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"

#include <vector>

namespace indoormap {

struct DynamicParams {
    double voxel_m = 0.2;           ///< traversal voxel [m]
    std::size_t max_rays = 4'000'000; ///< rays traced at most (a uniform sample of the points)
    int min_free_rays = 3;          ///< pass-throughs by other observations needed at least
    double free_to_hit_ratio = 0.2; ///< and at least this multiple of the voxel's hits
    double slice_s = 10.0;          ///< trajectory: observations are slices of this duration [s]
    double end_margin_m = 0.25;     ///< a ray proves nothing within this distance of its own end [m]
    std::size_t compare_scans = 8;  ///< static scans: compare with this many nearest other scans
    double min_cell_rad = 0.004;    ///< static scans: finest range-image cell [rad]
};

/// keep[i] is false for dynamic points. Needs sensor positions (viewpoints or a trajectory); with fewer than
/// two observations nothing is removed.
std::vector<bool> dynamic_object_mask(const ScanSet& scans, const DynamicParams& params, Context& ctx);

}  // namespace indoormap
