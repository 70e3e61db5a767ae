// Step 2b of the navigation stage: what the rooms stage's rays say of each cell (see navgraph.hpp).
#include "indoormap/navigation/navgraph.hpp"

#include "ray_state.hpp"

#include "indoormap/core/distance_transform.hpp"

#include <algorithm>
#include <cmath>

namespace indoormap {

namespace {
const double unseen_reach_m = 0.45;  // the rooms' step 1b widens the unseen interior by 0.4 m up to the walls
}  // namespace

std::vector<std::uint8_t> ray_evidence(const NavRaster& R, const RoomSegmentation& rooms, const StoreyInfo& st, const NavParams& p) {
    const RoomVolume& V = rooms.volume;
    // A voxel's state as the rays left it: what step 1b set free was unknown. Within 1b's reach of a wall cell
    // the rays' word alone counts: 1b widens what it frees up to the walls, and where a wall's far face went
    // unseen that takes in the wall's core. Away from walls step 1b's counts too, for free and unknown alike:
    // the unseen interior between a corridor's fans (a corridor with no station of its own, seen only
    // through its doors at a slant) is no core of a wall or pillar (1b leaves those unknown), and a person
    // walks there; its strip along the walls stays unobserved, narrower than an agent's clearance.
    auto state = [&](int x, int y, int z) { return nav_detail::ray_state(rooms, x, y, z); };
    std::vector<std::uint8_t> ev(R.cls.size(), RayEvidence::Seen);
    if (V.nx <= 0 || V.ny <= 0 || V.nz <= 0) return ev;
    const double vox = V.voxel;
    const int z0 = std::max(0, int(std::floor((st.floor_z + p.floor_max_m - V.origin.z()) / vox)));
    const int z1 = std::min(V.nz - 1, int(std::floor((st.floor_z + p.head_m - V.origin.z()) / vox)));
    const int below = int(std::floor((st.floor_z - 0.15 - V.origin.z()) / vox));  // a voxel under the floor's surface
    if (z1 < z0) return ev;
    std::vector<float> to_wall(R.cls.size());
    for (std::size_t k = 0; k < to_wall.size(); ++k) to_wall[k] = R.cls[k] == 2 ? 0.0f : 1e20f;
    squared_edt_2d(to_wall.data(), std::size_t(R.w), std::size_t(R.h));
    const float near_wall = float(std::pow(unseen_reach_m / R.cell, 2));
    for (int y = 0; y < R.h; ++y)
        for (int x = 0; x < R.w; ++x) {
            const Eigen::Vector3d c = R.cell_centre(std::int64_t(y) * R.w + x, st.floor_z);
            const int vx = int(std::floor((c.x() - V.origin.x()) / vox)), vy = int(std::floor((c.y() - V.origin.y()) / vox));
            if (vx < 0 || vy < 0 || vx >= V.nx || vy >= V.ny) {
                ev[std::size_t(y) * std::size_t(R.w) + std::size_t(x)] = RayEvidence::None;
                continue;
            }
            const bool by_wall = to_wall[std::size_t(y) * std::size_t(R.w) + std::size_t(x)] <= near_wall;
            int free = 0, occupied = 0, unknown = 0;
            for (int z = z0; z <= z1; ++z) {
                const std::uint8_t s = by_wall ? state(vx, vy, z) : V.state_at(vx, vy, z);
                free += s == 1, occupied += s == 2, unknown += s == 0;
            }
            const bool void_below = below >= 0 && below < V.nz && state(vx, vy, below) == 1;
            std::uint8_t& e = ev[std::size_t(y) * std::size_t(R.w) + std::size_t(x)];
            if (unknown == z1 - z0 + 1) e = RayEvidence::None;
            else if (occupied == 0 && 5 * free >= 4 * (z1 - z0 + 1) && !void_below) e = RayEvidence::Free;
        }
    return ev;
}

void apply_ray_evidence(NavRaster& R, const std::vector<std::uint8_t>& ev) {
    for (std::size_t k = 0; k < R.cls.size(); ++k)
        if (R.cls[k] == 0 && ev[k] == RayEvidence::Free) R.cls[k] = 1;
}

}  // namespace indoormap
