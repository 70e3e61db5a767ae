// Internal: the steps of the 3D room segmentation (seed 001, Algorithms 1 and 2, and our refinements) and the
// structures they pass on. The step numbers are those of include/indoormap/rooms/rooms.hpp.
//  occupancy.cpp           1. the voxel grid over the columns the rays cross; occupancy by ray casting, or the
//                             storeys' interiors without sensor positions (1b: unseen_space.cpp; 1c: where
//                             each column's points lie, column_surfaces.cpp)
//  distance_transform.cpp  2. distance transform of free space to the nearest non-free voxel
//  sphere_packing.cpp      3.-4. inner-sphere packing above the door threshold; sphere graph, seed rooms
//  wavefront_growth.cpp    5. wavefront growth from the seeds by decreasing clearance
//  splitting.cpp           6. rooms split at passages narrower than a door; 6a. joined at passages wider
//  joining.cpp             6b. rooms touching over more than a door's area joined; 9. small rooms joined
//  wall_faces.cpp          7. the walls stage's room faces split rooms and join those of one face
//  door_cuts.cpp           8. the walls stage's walls, doors closed, cut rooms into parts
//                          (8b: passages.cpp, band_plan.cpp; 8c: station_rooms.cpp)
//  contacts.cpp            where rooms touch (contacts, their extent and largest patch); rooms spanning storeys
//  rooms_and_doors.cpp     10. rooms, doors, the room of each point
// rooms.cpp calls them in order (segment_rooms).
#pragma once

#include "indoormap/rooms/rooms.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

namespace indoormap::rooms::detail {

inline double since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Union-find over labels 0..n-1. A join keeps the smaller root, so a group is named by its smallest label.
class LabelSets {
public:
    explicit LabelSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
    int find(int a) {
        while (parent_[std::size_t(a)] != a) {
            parent_[std::size_t(a)] = parent_[std::size_t(parent_[std::size_t(a)])];
            a = parent_[std::size_t(a)];
        }
        return a;
    }
    /// False when a and b were one group already.
    bool join(int a, int b) {
        a = find(a), b = find(b);
        if (a == b) return false;
        parent_[std::size_t(std::max(a, b))] = std::min(a, b);
        return true;
    }

private:
    std::vector<int> parent_;
};

// Hash key of an integer cell (each coordinate within ±2^20).
inline std::uint64_t cell_key(int x, int y, int z) {
    return (std::uint64_t(x + (1 << 20)) << 42) | (std::uint64_t(y + (1 << 20)) << 21) | std::uint64_t(z + (1 << 20));
}

// A room label per stored voxel (RoomVolume's layout): 0 none.
using Labels = std::vector<std::int32_t>;
// Step 2's result: per stored voxel, the distance of a free voxel to the nearest non-free one [m], 0 elsewhere.
using Clearance = std::vector<float>;
// Per stored voxel, 1 where step 1b set it free (unseen space: no seed there); empty when 1b did not run.
using UnseenVoxels = std::vector<std::uint8_t>;

// The voxel of local point q in a volume whose corner is `lo` (local) and edge `vox`; false outside it.
inline bool voxel_of(const RoomVolume& V, const Eigen::Vector3d& lo, double vox, const Eigen::Vector3d& q, int& x, int& y, int& z) {
    x = int(std::floor((q.x() - lo.x()) / vox));
    y = int(std::floor((q.y() - lo.y()) / vox));
    z = int(std::floor((q.z() - lo.z()) / vox));
    return x >= 0 && y >= 0 && z >= 0 && x < V.nx && y < V.ny && z < V.nz;
}

// The voxel grid of step 1, as the later steps walk it: the volume it lays out (whose states and labels they
// change through it), its corner, and its stored columns and their neighbours.
struct Grid {
    RoomVolume& V;
    Eigen::Vector3d lo;     // the grid's corner, in the cloud's local coordinates
    double vox = 0;         // the voxel's edge
    std::size_t plane = 0;  // columns of the bounding box
    std::size_t C = 0;      // stored columns (stored_columns)
    std::size_t N = 0;      // stored voxels
    std::vector<std::int32_t> nb;  // the stored columns around each stored column (link_columns)

    int x_of(std::size_t col) const { return int(std::size_t(V.xy[col]) % std::size_t(V.nx)); }
    int y_of(std::size_t col) const { return int(std::size_t(V.xy[col]) / std::size_t(V.nx)); }
    // The voxel of local point q; false outside the grid.
    bool cell(const Eigen::Vector3d& q, int& x, int& y, int& z) const { return voxel_of(V, lo, vox, q, x, y, z); }
    // The centre of stored voxel i, local.
    Eigen::Vector3d centre_of(std::uint32_t i) const {
        const int x = x_of(i % C), y = y_of(i % C), z = int(i / C);
        return Eigen::Vector3d(lo.x() + (x + 0.5) * vox, lo.y() + (y + 0.5) * vox, lo.z() + (z + 0.5) * vox);
    }
    // Fills nb: nb[9 · col + 3 · (dy + 1) + dx + 1], −1 where none (wavefront_growth.cpp).
    void link_columns();
    // The voxel (dx, dy, dz) from the voxel of column `col` in layer z, or −1 where it is not stored.
    std::ptrdiff_t step_at(std::size_t col, int z, int dx, int dy, int dz) const {
        const int Z = z + dz;
        if (Z < 0 || Z >= V.nz) return -1;
        const std::int32_t n = nb[9 * col + std::size_t(3 * (dy + 1) + dx + 1)];
        return n < 0 ? -1 : std::ptrdiff_t(std::size_t(Z) * C + std::size_t(n));
    }
    // The 26 neighbours of voxel k with z in [z_lo, z_hi].
    template <class F>
    void neighbours(std::size_t k, int z_lo, int z_hi, F&& fn) const {
        const std::size_t col = k % C;
        const int z = int(k / C);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if ((dx | dy | dz) == 0 || z + dz < z_lo || z + dz > z_hi) continue;
                    if (const std::ptrdiff_t n = step_at(col, z, dx, dy, dz); n >= 0) fn(std::size_t(n));
                }
    }
};

// ---- 1. occupancy (occupancy.cpp) ------------------------------------------------------------------------

// Step 1 and 1b: the grid over the points and viewpoints, its stored columns, every voxel's state; `unseen`
// the voxels 1b set free (with sensor positions only).
Grid occupancy(const ScanSet& scans, const std::vector<StoreyInfo>& storeys, const RoomParams& p, Context& ctx, RoomVolume& V,
               UnseenVoxels& unseen);
// The grid's extent over the points and the viewpoints (sets V's origin and size); no column stored yet.
Grid bounding_grid(const ScanSet& scans, const RoomParams& p, RoomVolume& V);
// The columns stored: with rays, those the rays cross (and those they enclose); without, every column.
void stored_columns(const ScanSet& scans, const RoomParams& p, Context& ctx, Grid& g);
// Occupancy by ray casting: hits and misses per voxel, log-odds.
void cast_rays(const ScanSet& scans, const RoomParams& p, Context& ctx, const Grid& g);
// Occupancy without sensor positions: each storey's interior between its floor and ceiling is free.
void interior_occupancy(const PointCloud& c, const std::vector<StoreyInfo>& storeys, const Grid& g);
// 1c. Where the points of each stored column lie within it, over the storeys' footprint bands
// (RoomVolume::surface; column_surfaces.cpp).
void column_surfaces(const PointCloud& c, const std::vector<StoreyInfo>& storeys, const Grid& g);

// ---- 2. distance transform (distance_transform.cpp) ------------------------------------------------------

Clearance distance_transform(const Grid& g);

// ---- 3.-4. sphere packing, sphere graph, seed rooms (sphere_packing.cpp) ---------------------------------

struct Sphere {
    Eigen::Vector3d c;
    double r;
};

// Step 3's spheres, hashed by cells of `hcell` (twice the largest radius) for their neighbours.
struct SpherePacking {
    std::vector<Sphere> spheres;
    double hcell = 0;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> hash;
    // fn(j) for each sphere j hashed in the 27 cells around q.
    template <class F>
    void near(const Eigen::Vector3d& q, F&& fn) const {
        const int hx = int(std::floor(q.x() / hcell)), hy = int(std::floor(q.y() / hcell)), hz = int(std::floor(q.z() / hcell));
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    auto it = hash.find(cell_key(hx + dx, hy + dy, hz + dz));
                    if (it == hash.end()) continue;
                    for (auto j : it->second) fn(j);
                }
    }
};

// The seed rooms for one door width: labels 1..count per voxel (0 none), and the spheres packed.
struct Seeds {
    Labels label;
    int count = 0;
    std::size_t spheres = 0;
};

// Step 3: spheres of radius clearance − w/2, largest first, of at most δ overlap.
SpherePacking pack_spheres(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, double w);
// Step 4: the sphere graph's connected components of at least τ, numbered in order of their first voxel.
Seeds sphere_graph_seeds(const Grid& g, const SpherePacking& packing, const RoomParams& p);
// Steps 3 and 4 for door width w.
Seeds seed_rooms(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, double w);

// ---- 5. wavefront growth (wavefront_growth.cpp) ----------------------------------------------------------

// Growth of `label` from its labelled voxels over the free voxels, by decreasing clearance; with `only_room`,
// only into voxels of that room of the volume's labels; the seeds are the labelled voxels of `within` (in
// increasing order), or of the whole volume.
void grow(const Grid& g, const Clearance& dist, Labels& label, int only_room = 0, const std::vector<std::uint32_t>* within = nullptr);

// ---- 6.-6a. splitting at narrower passages, joining at wider ones (splitting.cpp) ------------------------

// Step 6: rooms re-grown from the seeds of wider door thresholds that fall into them; returns the next label.
int split_at_narrower_passages(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, int next);
// Step 6a: rooms that one seed at max_door_width_m holds τ of each are one (labels not renumbered).
void join_at_wide_passages(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, int next);

// Rooms numbered 1.. in order of their first voxel, each label first mapped to its room by `room_of`; returns
// the next free label.
template <class F>
int renumber(Labels& label, F&& room_of) {
    std::map<int, int> order;
    for (auto& l : label)
        if (l > 0) {
            auto [it, fresh] = order.try_emplace(room_of(l), int(order.size()) + 1);
            l = it->second;
        }
    return int(order.size()) + 1;
}

// ---- where rooms touch (contacts.cpp) --------------------------------------------------------------------

struct Contact {
    std::vector<Eigen::Vector3d> pts;  ///< centres of the voxel faces between the two rooms
    double faces[3] = {0, 0, 0};       ///< ... counted by the axis they face
    // Area of the contact: a plane with unit normal n shows area·|n_k| of faces along axis k, so the norm of
    // the counts is its area whatever its orientation to the grid (their sum would be up to √3 times more).
    double area(double voxel) const { return std::sqrt(faces[0] * faces[0] + faces[1] * faces[1] + faces[2] * faces[2]) * voxel * voxel; }
    // Its vertical extent, from the lowest face centre's voxel to the highest's.
    double height(double voxel) const {
        double lo = 1e300, hi = -1e300;
        for (const auto& q : pts) lo = std::min(lo, q.z()), hi = std::max(hi, q.z());
        return hi - lo + voxel;
    }
    // Its width across that height, area over height: a doorway open to the ceiling is as wide as its opening,
    // as one under a lintel is; a contact across open floor is as wide as the floor it crosses.
    double width(double voxel) const { return area(voxel) / height(voxel); }
};
// Per pair of rooms (smaller label first) that touch: where.
using Contacts = std::map<std::pair<int, int>, Contact>;

Contacts contacts(const Grid& g);
// Centre, height and width of a contact; the width over all its faces, or (`per_layer`, for a door's size) the
// median over the voxel layers of the extent in each.
void extent(const Contact& ct, double vox, double& width, double& height, Eigen::Vector3d& centre, bool per_layer = false);
// The largest connected patch of a contact (faces sharing an edge or side by side), its faces counted by axis.
Contact largest_patch(const Contact& ct, const Eigen::Vector3d& lo, double vox);
// A room is on a storey that holds 10 % of its voxels, or a stair well's share of one storey (20 m³).
inline bool on_storey(std::size_t n, std::size_t total, double vox) {
    return double(n) >= 0.1 * double(total) || double(n) * vox * vox * vox >= 20.0;
}
// Rooms (by label, below `next`) that span storeys: they are on more than one. `main`: each room's storey of
// most voxels.
std::vector<char> spanning_storeys(const Grid& g, const std::vector<StoreyInfo>& storeys, int next, std::vector<int>* main = nullptr);

// ---- 6b., 9. joining (joining.cpp) -----------------------------------------------------------------------

// Step 6b: rooms that touch over more than a door's area, or lie on each other, are one; returns the next label.
int join_touching_rooms(const Grid& g, const std::vector<StoreyInfo>& storeys, const RoomParams& p, bool with_walls, int next);
// Step 9: a room smaller than min_room_m3 joins the room it touches over the largest area.
int join_small_rooms(const Grid& g, const RoomParams& p, int next);

// ---- 7. the walls stage's room faces (wall_faces.cpp) ----------------------------------------------------

int split_at_wall_faces(const Grid& g, const std::vector<StoreyInfo>& storeys, const std::vector<FloorPlan>& plans,
                        const RoomParams& p, int next);

// ---- 8. door cuts (door_cuts.cpp) ------------------------------------------------------------------------

int cut_at_wall_doors(const Grid& g, const std::vector<StoreyInfo>& storeys, const std::vector<FloorPlan>& plans,
                      const RoomParams& p, int next);

// ---- 10. rooms, doors, point labels (rooms_and_doors.cpp) ------------------------------------------------

// The rooms 1..next−1: centroid, extent in z, volume, floor area, storeys.
void describe_rooms(const Grid& g, const std::vector<StoreyInfo>& storeys, int next, std::vector<RoomInfo>& rooms);
// A door per pair of touching rooms, at the largest patch of their contact; the rooms' neighbours and doors.
void find_doors(const Grid& g, const Eigen::Vector3d& origin, RoomSegmentation& out);
// The room of every input point: the free voxel in front of it, toward its sensor (or around it, without one).
void label_points(const ScanSet& scans, const Grid& g, std::vector<std::int32_t>& point_room);
// The same over a finished volume whose corner is `lo` in the points' local coordinates.
void label_points(const ScanSet& scans, const RoomVolume& V, const Eigen::Vector3d& lo, std::vector<std::int32_t>& point_room);

}  // namespace indoormap::rooms::detail
