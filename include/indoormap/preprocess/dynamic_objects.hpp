// Dynamic objects (pedestrians, moved furniture) — seed 002 removed them by hand. A point is dynamic when
// the space it occupies was seen empty at another time.
//
// Static scans (viewpoints), range images: each scan becomes a spherical range image (cells twice its angular point
// spacing, each holding the nearest return); a point of one scan is dynamic when one of the
// `compare_scans` nearest other scans saw clearly farther — by `end_margin_m` + 1 % of the range — in its
// direction, taking the nearest return of the cell and its 8 neighbours so that depth edges never count and
// cells without returns (glass, out of range) veto.
//
// Rays (both kinds of data; for static scans a point either test finds seen through is dynamic): every
// point gets a local surface from its `neighbours` nearest points of all times — the plane through their
// mean and the 1 σ ellipse of their spread in it (where the k points are no surface, their nearest half; a
// line of points, as a scan line of sparse data, gives none, nor does a horizontal surface: floors, ceilings and
// table tops are seen at grazing angles through the noise of far returns). Each measured point is a ray from its sensor
// position (a uniform sample of at most `max_rays`), traversed voxel by voxel (Amanatides–Woo); it crosses
// a point when it passes through that point's plane inside its ellipse — at an edge the ellipse stays inside
// the surface, so rays passing a door jamb or a wall's end do not count — steeper than 10°, more than
// `end_margin_m` before its own end, and at another time (another scan, or more than `same_time_s` apart
// along a trajectory). A point is dynamic when its k nearest points were crossed `min_crossings` times in
// all and `min_crossed_share` of those with a surface at least once. Surfaces and decisions are made for a
// uniform sample of at most `max_tested` points; the others take the decision of their nearest tested point.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"

#include <vector>

namespace indoormap {

struct DynamicParams {
    double voxel_m = 0.2;             ///< traversal voxel [m]
    std::size_t max_rays = 2'000'000; ///< rays traced at most (a uniform sample of the points)
    std::size_t neighbours = 16;      ///< points defining each point's local surface
    std::size_t max_tested = 1'000'000; ///< points given a surface and a decision at most (a uniform sample;
                                        ///< the others take their nearest tested point's)
    double same_time_s = 1.0;         ///< trajectory: rays this close in time to a point say nothing of it [s]
    int min_crossings = 3;            ///< crossings of a point's neighbourhood needed at least
    double min_crossed_share = 0.3;   ///< and this share of its neighbours crossed at least once
    double end_margin_m = 0.25;       ///< a ray proves nothing within this distance of its own end [m]
    double object_link_m = 0.12;      ///< object vote: points seen at one observation, this close (sparse ones: twice
                                      ///< their 4th neighbour's distance), are one object [m]
    double object_time_s = 10.0;      ///< trajectory: one observation spans this long at most [s]
    double object_share = 0.25;       ///< an object with this share of its points seen through goes whole (1: no vote)
    std::size_t compare_scans = 8;    ///< static scans: compare with this many nearest other scans
    double min_cell_rad = 0.004;      ///< static scans: finest range-image cell [rad]
};

/// keep[i] is false for dynamic points. Needs sensor positions (viewpoints or a trajectory); with fewer than
/// two observations nothing is removed.
std::vector<bool> dynamic_object_mask(const ScanSet& scans, const DynamicParams& params, Context& ctx);

}  // namespace indoormap
