// Walls of the walls stage as barriers of the walkable raster (see navgraph.hpp).
#include "indoormap/navigation/navgraph.hpp"

#include <algorithm>
#include <cmath>

namespace indoormap {

std::vector<Barrier> barriers_from_walls(const std::vector<FloorPlan>& plans, const RoomSegmentation& seg) {
    std::vector<Barrier> out;
    for (const auto& fp : plans)
        for (const auto& w : fp.walls) {
            const double len = w.length();
            if (len <= 0) continue;
            const Eigen::Vector2d d = (w.b - w.a) / len;
            std::vector<std::pair<double, double>> gaps;  // along the wall [m]
            for (const auto& o : fp.openings)
                if (o.wall == w.id && o.door) gaps.push_back({o.s0, o.s1});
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
