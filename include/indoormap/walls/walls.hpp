// Wall extraction and floor plans (seed 000 §4.2), per storey:
//  1. slice the points 1.7–2.3 m above the floor (above furniture, below ceiling decoration);
//  2. iterative RANSAC of vertical planes, i.e. 2D lines of the slice, seeded and deterministic;
//  3. clip each line into continuous segments along a 5 cm grid, bridging gaps shorter than 0.5 m, and cut
//     them where the points bend away from the line (the facets of a curved or faceted wall);
//  4. drop segments shorter than 1 m;
//  5. cluster segments by orientation and distance: the two faces of a wall (and the doubled faces of
//     mis-registered scans) become one wall, whose thickness is the faces' distance;
//  6. fit one segment per cluster (total least squares); a wall that leans (its slice points lie further
//     in the higher they are) gets its lean, and its line is where it stands on the floor;
//  7. extend or trim walls to meet their neighbours at L, T and X junctions; two walls that stop short of
//     each other meet at their corner, or are joined by a short jog where they are offset in parallel;
//  8. report openings (gaps along a wall: doors when the wall is also missing near the floor, windows when
//     a sill is there) and per-wall quality.
// Walls may have any direction: nothing assumes right angles.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/point_cloud.hpp"
#include "indoormap/preprocess/storeys.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <array>
#include <vector>

namespace indoormap {

struct WallParams {
    double slice_from_m = 1.7;         ///< slice bottom above the storey floor [m]
    double slice_to_m = 2.3;           ///< slice top above the storey floor [m]
    double inlier_m = 0.03;            ///< RANSAC: max distance of an inlier to its line [m]
    int ransac_iterations = 300;       ///< RANSAC: hypotheses per line
    std::size_t min_inliers = 40;      ///< RANSAC: stop when the best line has fewer inliers
    double grid_m = 0.05;              ///< clipping grid cell along a line [m]
    double max_gap_m = 0.5;            ///< gaps shorter than this are bridged [m]
    double min_length_m = 1.0;         ///< shorter walls are dropped; stretches of half of it are fragments of longer walls [m]
    double cluster_angle_deg = 5.0;    ///< segments within this angle ...
    double cluster_distance_m = 0.35;  ///< ... and this distance are one wall [m]
    double thick_wall_m = 0.6;         ///< faces side by side up to this far apart are one thick wall where no floor is seen between them [m]
    double collinear_m = 0.05;         ///< pieces of one face continue each other: ends this close to the line [m]
    double bend_m = 0.015;             ///< a run whose median offset bends away by this much ...
    double min_bend_deg = 2.0;         ///< ... turning by at least this angle is two facets [deg]
    double min_lean_deg = 2.0;         ///< walls leaning less than this from vertical are vertical [deg]
    double max_lean_deg = 15.0;        ///< steeper leans are sloped ceilings met by the slice: dropped [deg]
    double max_beside_share = 0.25;    ///< a wall's emptier side (0.1-0.3 m off its faces) holds at most this share of its faces' points per area
    double snap_m = 0.6;               ///< walls are extended or trimmed to junctions within this distance [m]
    double extend_m = 2.0;             ///< ... and extended this far onto a wall they point at where they are seen on the way; two ends stopping short of each other meet within extend_m + snap_m [m]
    double max_door_m = 1.1;           ///< an end this short of a corner (the wall it points at meets a third wall there) runs on
                                       ///< to it whatever is seen on the way: a door beside the corner, its lintel unseen [m]
    double max_doorway_m = 2.5;        ///< a free wall end this short of a wall ahead or of a wall in line is a doorway's jamb
                                       ///< where the gap parts two spaces that each hold a sensor station (doorways.cpp); 0 = off [m]
    double opening_band_from_m = 0.3;  ///< band that tells doors (open) from windows (sill) [m above floor]
    double opening_band_to_m = 0.8;
    std::uint64_t seed = 1;
};

struct WallOpening {
    int wall = 0;
    double s0 = 0, s1 = 0;  ///< along the wall from its start [m]
    bool door = false;      ///< open down to the floor (else a window or unseen stretch above a sill)
};

struct WallSegment {
    int id = 0;
    int storey = 0;
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();  ///< world x, y [m]
    double thickness_m = 0;  ///< distance of the two faces; 0 when one face was seen
    double lean_deg = 0;     ///< lean from vertical, > 0 towards the left of a→b; a, b lie on the floor
    int faces = 1;
    double z_min = 0, z_max = 0;
    std::size_t inliers = 0;
    double rms_m = 0;        ///< RMS distance of the inliers to their face line
    double coverage = 0;     ///< share of the length backed by points
    double length() const { return (b - a).norm(); }
};

/// A closed region bounded by walls: a room of the plan. Walls standing free inside it (a nested room's)
/// are its holes.
struct RoomFace {
    std::vector<Eigen::Vector2d> ring;                ///< outer boundary, counter-clockwise
    std::vector<std::vector<Eigen::Vector2d>> holes;  ///< inner boundaries
    bool contains(const Eigen::Vector2d& q) const;    ///< inside the ring and in no hole
    double area() const;                              ///< ring minus holes [m²]
};

/// The face as a floor plan draws the room: each edge of its rings along a wall seen with both faces moved
/// into the face by half the wall's thickness (onto the wall's surface; the faces themselves run on the walls'
/// axes, which partition the storey); an edge along a wall seen from one side stays (its line is that side's
/// surface). A ring the move would fold (a face narrower than its walls) stays as it was.
RoomFace at_wall_surfaces(const RoomFace& face, const std::vector<WallSegment>& walls);

struct FloorPlan {
    int storey = 0;
    double floor_z = 0;
    std::vector<WallSegment> walls;
    std::vector<WallOpening> openings;
    std::vector<RoomFace> faces;                       ///< closed regions bounded by walls (rooms)
    PointCloud slice;                                  ///< the points the walls were found in
};

/// The two ends of an opening on its wall (world x, y; from the wall's start).
std::array<Eigen::Vector2d, 2> opening_ends(const FloorPlan& fp, const WallOpening& op);

/// `stations`: where sensors stood (ScanSet::sensor_stations, world coordinates). The floor under each, which
/// a scanner on a tripod or a walker's sensor does not see (the blind cone below it), is taken as floor when
/// deciding whether a gap in a wall is open to the floor (a door, a passage between two walls in line).
std::vector<FloorPlan> extract_walls(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys,
                                     const WallParams& params, Context& ctx, const std::vector<Eigen::Vector3d>& stations = {});

}  // namespace indoormap
