// Walls of the walls stage as barriers of the walkable raster (see navgraph.hpp).
#include "indoormap/navigation/navgraph.hpp"

#include "ray_state.hpp"

#include <algorithm>
#include <cmath>

namespace indoormap {

namespace {

// Whether the rays of the rooms stage passed low through an opening the walls stage took for a window (it saw
// no floor under it: a doorway seen at a slant from afar): over 0.3 m of it at least, its columns on the
// wall's line have a voxel of the sill band (0.3-0.8 m above the floor) free by the rays themselves (not by
// step 1b's guess) and none occupied there. A sill stops the rays, or returns them; a window's rays pass above it.
bool open_low_by_rays(const RoomSegmentation& seg, const WallSegment& w, const WallOpening& o, double floor_z) {
    const RoomVolume& V = seg.volume;
    if (V.state.empty() || V.voxel <= 0) return false;
    const Eigen::Vector2d d = (w.b - w.a).normalized();
    const int z0 = int(std::floor((floor_z + 0.3 - V.origin.z()) / V.voxel)), z1 = int(std::floor((floor_z + 0.8 - V.origin.z()) / V.voxel));
    if (z0 < 0 || z1 >= V.nz || z1 < z0) return false;
    const double step = 0.05;
    int open = 0;
    for (double s = o.s0 + step / 2; s < o.s1; s += step) {
        const Eigen::Vector2d q = w.a + d * s;
        const int x = int(std::floor((q.x() - V.origin.x()) / V.voxel)), y = int(std::floor((q.y() - V.origin.y()) / V.voxel));
        if (x < 0 || y < 0 || x >= V.nx || y >= V.ny) continue;
        int free = 0, occupied = 0;
        for (int z = z0; z <= z1; ++z) {
            const std::uint8_t s = nav_detail::ray_state(seg, x, y, z);
            free += s == 1, occupied += s == 2;
        }
        open += free > 0 && occupied == 0;
    }
    return double(open) * step >= 0.3 - 1e-9;
}

// Door openings of walls beside w and in line with it (within 15 degrees, both ends of the opening within a
// thick wall's 0.6 m of w's line) as stretches of w [m from w.a]: a door passes through both faces of a wall.
// Where the walls stage took a wall's two faces for separate walls (a walk's noisy points, a fuzzy jamb), one
// of them may have run on into the doorway to meet a partition beyond it, with no opening of its own.
std::vector<std::pair<double, double>> doors_beside(const FloorPlan& fp, const WallSegment& w) {
    std::vector<std::pair<double, double>> out;
    const double len = w.length();
    const Eigen::Vector2d d = (w.b - w.a) / len;
    for (const auto& o : fp.openings) {
        if (!o.door || o.wall == w.id) continue;
        const auto [p, q] = opening_ends(fp, o);
        const Eigen::Vector2d e = (q - p).normalized();
        if (!e.allFinite() || std::abs(e.dot(d)) < std::cos(15 * M_PI / 180)) continue;
        auto off = [&](const Eigen::Vector2d& x) { return std::abs((x - w.a).x() * d.y() - (x - w.a).y() * d.x()); };
        if (off(p) > 0.6 || off(q) > 0.6) continue;
        const double s0 = std::max(0.0, std::min(d.dot(p - w.a), d.dot(q - w.a))), s1 = std::min(len, std::max(d.dot(p - w.a), d.dot(q - w.a)));
        if (s1 - s0 >= 0.1) out.push_back({s0, s1});
    }
    return out;
}

}  // namespace

std::vector<Barrier> barriers_from_walls(const std::vector<FloorPlan>& plans, const RoomSegmentation& seg) {
    std::vector<Barrier> out;
    for (const auto& fp : plans)
        for (const auto& w : fp.walls) {
            const double len = w.length();
            if (len <= 0) continue;
            const Eigen::Vector2d d = (w.b - w.a) / len;
            std::vector<std::pair<double, double>> gaps;  // along the wall [m]
            for (const auto& o : fp.openings)
                if (o.wall == w.id && (o.door || open_low_by_rays(seg, w, o, fp.floor_z))) gaps.push_back({o.s0, o.s1});
            for (const auto& g : doors_beside(fp, w)) gaps.push_back(g);
            for (auto& [g0, g1] : gaps)
                for (const auto& door : seg.doors) {
                    const Eigen::Vector2d q = door.centre.head<2>() - w.a;
                    const double s = q.dot(d), off = std::abs(q.x() * d.y() - q.y() * d.x());
                    if (off > 0.3 || std::abs(door.centre.z() - (fp.floor_z + 1.0)) > 1.2) continue;
                    const double d0 = s - door.width_m / 2, d1 = s + door.width_m / 2;
                    if (d0 < g1 + 0.1 && d1 > g0 - 0.1) g0 = std::min(g0, d0), g1 = std::max(g1, d1);
                }
            std::sort(gaps.begin(), gaps.end());
            double at = 0;
            for (const auto& [g0, g1] : gaps) {
                if (g0 > at) out.push_back({fp.storey, w.a + d * at, w.a + d * std::min(g0, len)});
                at = std::max(at, g1);
            }
            if (at < len) out.push_back({fp.storey, w.a + d * at, w.b});
        }
    return out;
}

}  // namespace indoormap
