// 3D room segmentation (seed 001, Algorithms 1 and 2):
//  1. occupancy by ray casting from each scan's viewpoint (or the trajectory pose at each point's time),
//     Amanatides–Woo traversal, log-odds so one stray ray does not carve a wall;
//  1b. the unseen interior of each storey (unknown space enclosed by seen walls beside free space) is free, and
//     seeds no room (rooms/unseen_space.hpp);
//  2. exact Euclidean distance transform of free space to the nearest non-free voxel (separable, parallel);
//  3. inner-sphere packing above the door threshold: with door width w, voxels farther than w/2 from any
//     obstacle hold spheres of radius distance − w/2, placed greedily largest first (a priority queue, not
//     a re-sort per sphere), skipping candidates that overlap a placed sphere by more than δ, until the
//     radius falls to min_sphere_m or the voxel, whichever is larger. The seed stops at the voxel; at its
//     0.08 m the two agree, and a fixed floor keeps a passage of a given width closed or open to the chain of
//     spheres whatever the voxel (at 0.05 m, spheres of 0.05 m threaded 0.8 m doors a 0.08 m grid closes);
//  4. sphere graph (an edge where two spheres overlap), connected components, components under τ dropped:
//     the seed rooms;
//  5. wavefront growth over the free voxels (26-neighbourhood, from all seeds at once) so every reachable free
//     voxel gets a room: a priority flood by decreasing clearance (the distance transform), first in first out
//     within a quarter-voxel level, so that fronts meet at the narrowest place between two seeds (a door);
//     a diagonal step needs a path of face steps through free voxels (no cutting through the corners of a
//     thin wall drawn as a staircase of voxels);
//  6. splitting: seeds found with wider door thresholds (in 0.1 m steps up to max_door_width_m) that fall
//     into one room mean it holds a passage narrower than a door that the given width let the spheres
//     through; the room is re-grown from those seeds. This keeps the result stable across door widths
//     (the paper's method under-segments when the width is set below the real doors');
//  6a. with the walls' plans and a door width above max_door_width_m: rooms that one seed found at
//     max_door_width_m reaches into by τ each are one (a passage wider than a door leaf);
//  6b. joining: two spaces spanning storeys that touch over more than 1 m² are one (a stair well cut under a
//     flight), and so are two rooms one of which lies on the other over more than 1 m² of horizontal faces
//     (a well cut at a landing: rooms mostly on two storeys, or on one with more horizontal faces than
//     vertical); with the walls' plans, two rooms of one storey touching over more than
//     merge_contact_m2 too (a corridor cut at a pinch);
//  7. with the walls stage's plans: refinement by their closed room faces (src/rooms/wall_faces.cpp): a room over two
//     faces is split, rooms of one face touching over more than face_join_m are one;
//  8. ... and cuts at their door openings;
//  8b. with the walls' plans: rooms split at gaps in walls that are narrow for both spaces they join, whatever
//     their width (rooms/passages.hpp);
//  8c. a room for every station in free space no room holds (rooms/station_rooms.hpp);
//  9. a room smaller than min_room_m3 joins the room it touches most;
//  10. doors: the largest connected patch of where two rooms' voxels touch (centre, width along it: the
//     median over voxel layers, height).
// Known limit without plans: a long corridor whose width exceeds the door threshold gets several seeds and is
// split into pieces (seed 001 §5 names it), and a room whose seed reached into a piece through its door holds
// it; contact size alone cannot part that room from the piece. The faces and door cuts can.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"
#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/walls/walls.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace indoormap {

struct RoomParams {
    double voxel_m = 0.08;          ///< voxel edge [m]
    double door_width_m = 0.7;      ///< widest door: spheres start w/2 from obstacles [m]
    double overlap = 0.8;           ///< δ: max overlap degree (ri + rj − d) / min(ri, rj) of two spheres
    double min_sphere_m = 0.08;     ///< packing stops at spheres this small, or a voxel if larger (see 3.) [m]
    double min_volume_m3 = 0.3;     ///< τ: smaller seed rooms are dropped [m³]
    double hit_log_odds = 0.85;     ///< occupancy evidence of a return
    double miss_log_odds = -0.4;    ///< free evidence of a ray passing
    double free_log_odds = -2.0;    ///< a voxel with returns is free only below this log-odds
    double max_door_width_m = 0.8;  ///< rooms are also split at passages up to this width (see 6.): an interior door leaf [m]
    double merge_contact_m2 = 3.3;  ///< with the walls' plans, rooms of one storey touching over more than this are one (a door: ~1 m × 2.1 m); 0 = no joining (6b) [m²]
    double face_join_m = 1.1;       ///< with the walls' plans, rooms of one face touching over wider than this are one (see 7.): a doorway's rough opening [m]
    double min_room_m3 = 1.0;       ///< a smaller room joins the room it touches most; 0 = off [m³]
    double wall_door_max_m = 1.5;   ///< with the walls' plans: door openings up to this width cut rooms (see 8.); 0 = off [m]
    double wall_wide_door_max_m = 2.5;  ///< ... and wider ones up to this width where the free space widens past them on one side at least (a room's mouth, not a corridor's cross-section); <= wall_door_max_m = off [m]
    double min_part_m2 = 2.0;       ///< ... into parts of at least this floor area each [m²]
    double unseen_close_m = 0.4;    ///< 1b: walls seen in pieces are closed over gaps up to twice this, and the unknown space they enclose beside free space is free; 0 = off (rooms/unseen_space.hpp) [m]
    double unseen_pocket_m2 = 20.0; ///< 1b: ... when its pocket is no larger than this (the shadow of a room's corner), [m²]
    double unseen_span_m = 10.0;    ///< 1b: ... or where it lies in line between seen free space at most this far apart (a corridor between the fans its doors let the stations see) [m]
    double passage_ratio = 0.6;     ///< 8b, with the walls' plans (0.9 for floor plans empty at shoulder height, docs/rooms.md): a passage narrower than this share of the clearance of both spaces it joins is a doorway; 0 = off (rooms/passages.hpp)
    double passage_pinch_ratio = 0;  ///< 8b (0.5 for floor plans empty at shoulder height): ... the same for a narrowing that is no gap in a wall (a corridor's pinch, a shelf beside a wall)
    double passage_min_peak_m = 0.3;  ///< 8b: a space of smaller clearance (narrower than twice this) is no room of its own [m]
};

struct RoomInfo {
    int id = 0;
    std::vector<int> storeys;
    double volume_m3 = 0, floor_area_m2 = 0;
    double z_min = 0, z_max = 0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    std::vector<int> neighbours, doors;
};

struct DoorInfo {
    int id = 0;
    int room_a = 0, room_b = 0;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double width_m = 0, height_m = 0;
};

/// Label volume over the columns (x, y) that rays crossed: label 0 = not a room (occupied, unknown or unreached
/// free space). Voxel (x, y, z) is at z · columns + column[y · nx + x]; a column no ray crossed (column −1) holds
/// only unknown space and is not stored, so memory grows with the building's footprint, not with its bounding
/// box (a building at 45° to the axes fills half of it). Compact columns are numbered in (y, x) order, so voxel
/// indices increase in (z, y, x) order as in a dense grid. An empty `column` means every column, densely.
struct RoomVolume {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< world position of voxel (0,0,0)'s corner
    double voxel = 0.08;
    int nx = 0, ny = 0, nz = 0;
    std::vector<std::int32_t> column;  ///< compact column of (x, y) at y · nx + x, or −1; empty: dense
    std::vector<std::int32_t> xy;      ///< y · nx + x of each compact column
    std::vector<std::int32_t> label;
    std::vector<std::uint8_t> state;  ///< 0 unknown, 1 free, 2 occupied
    /// Where the points of each stored column lie within it, over the storeys' footprint bands, per quarter of
    /// the column: for each of its 4 rows of quarters (by y) the lowest and highest x of their points
    /// ([0..3], [4..7]), for each of its 4 columns of quarters (by x) the lowest and highest y ([8..11],
    /// [12..15]); in 1/256 of the voxel from the column's corner, low > high where no point lies. Empty: not
    /// known (a label grid alone). The footprints reach the walls' surfaces by it (outputs, room_footprints).
    std::vector<std::array<std::uint8_t, 16>> surface;

    /// Voxels per layer: the stride of z.
    std::size_t layer() const { return column.empty() ? std::size_t(nx) * std::size_t(ny) : xy.size(); }
    /// Whether column (x, y) is stored (x, y within the grid).
    bool stored(int x, int y) const { return column.empty() || column[std::size_t(y) * std::size_t(nx) + std::size_t(x)] >= 0; }
    /// Index of a voxel of a stored column.
    std::size_t index(int x, int y, int z) const {
        const std::size_t c = std::size_t(y) * std::size_t(nx) + std::size_t(x);
        return std::size_t(z) * layer() + (column.empty() ? c : std::size_t(column[c]));
    }
    /// Label of any voxel within the grid (0 in a column not stored).
    std::int32_t label_at(int x, int y, int z) const { return stored(x, y) ? label[index(x, y, z)] : 0; }
    /// State of any voxel within the grid (unknown in a column not stored).
    std::uint8_t state_at(int x, int y, int z) const { return stored(x, y) ? state[index(x, y, z)] : 0; }
};

struct RoomStepTimes {
    double occupancy = 0, edt = 0, packing = 0, growth = 0;
};

struct RoomSegmentation {
    RoomVolume volume;
    std::vector<RoomInfo> rooms;
    std::vector<DoorInfo> doors;
    std::vector<std::int32_t> point_room;  ///< room of every input point (0 = none)
    std::vector<std::uint8_t> unseen_free; ///< over volume's voxels: set free by step 1b, no ray crossed them (empty: none)
    std::size_t spheres = 0, seeds = 0;
    RoomStepTimes times;
};

/// The band a storey's footprints are taken in: 0.2 m above its floor to 2 m (below ceilings and lintels).
std::pair<double, double> footprint_band(const StoreyInfo& s);

/// Throws UsageError for parameters out of range; InputError when the points have no sensor positions.
/// With `plans` (the walls stage's floor plans), the closed room faces of the walls refine the rooms on
/// storeys they cover: a room that spans two faces is split along the wall between them (walls are physical
/// evidence the spheres can miss at an open door), and rooms of one face that touch over more than
/// max_door_width_m are one room (a long corridor that packing cut into pieces). Then each door opening of
/// the walls (up to wall_door_max_m wide), closed, cuts a room it separates into parts of min_part_m2 or more:
/// the spheres passed the open door and no closed face holds the room. Rooms spanning storeys are not split
/// by faces, and cut only on one storey: what of them lies there apart from where they continue to the next
/// storey (a corridor a stair well's seed reached through the well's door) becomes rooms of its own.
RoomSegmentation segment_rooms(const ScanSet& scans, const std::vector<StoreyInfo>& storeys, const RoomParams& params,
                               Context& ctx, const std::vector<FloorPlan>* plans = nullptr);

/// The room of each point of `scans` (0 = none), from the finished segmentation's label volume, as segment_rooms
/// labels its own points (RoomSegmentation::point_room): for points the stage did not see (the rest of a cloud
/// too large to hold, docs/streaming.md).
std::vector<std::int32_t> rooms_of_points(const ScanSet& scans, const RoomSegmentation& seg);

}  // namespace indoormap
