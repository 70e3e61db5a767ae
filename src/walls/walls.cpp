// Wall extraction (seed 000 §4.2): the driver. The steps, each in its own file, are listed in steps.hpp.
#include "indoormap/walls/walls.hpp"

#include "steps.hpp"

#include "indoormap/core/error.hpp"

#include <fmt/format.h>

#include <tuple>

namespace indoormap {

namespace {

using namespace walls::detail;

// Drop the walls that the junction step shrank below the minimum length (half of it for the facets of a bent
// wall, which is longer as a whole; jogs, from `found` on, stay); renumber them and their openings.
void drop_short_walls(FloorPlan& fp, std::size_t found, const Extractor& ex) {
    std::vector<WallSegment> kept;
    std::vector<int> new_id(fp.walls.size(), -1);
    for (std::size_t i = 0; i < fp.walls.size(); ++i)
        if (i >= found || ex.long_enough(fp.walls, i)) {
            new_id[i] = int(kept.size());
            kept.push_back(fp.walls[i]);
        }
    std::vector<WallOpening> ops;
    for (auto op : fp.openings)
        if (new_id[std::size_t(op.wall)] >= 0) {
            op.wall = new_id[std::size_t(op.wall)];
            ops.push_back(op);
        }
    fp.walls = kept;
    fp.openings = ops;
}

// Walls numbered from 1, in world coordinates, spanning the slice's heights; openings numbered alike.
void to_world(FloorPlan& fp, const StoreyInfo& st, const Eigen::Vector3d& origin, const WallParams& p) {
    for (std::size_t i = 0; i < fp.walls.size(); ++i) {
        auto& w = fp.walls[i];
        w.id = int(i) + 1;
        w.storey = st.index;
        w.a += origin.head<2>();
        w.b += origin.head<2>();
        w.z_min = st.floor_z + p.slice_from_m;
        w.z_max = st.floor_z + p.slice_to_m;
    }
    for (auto& op : fp.openings) op.wall += 1;
}

// The stations of the storey (0.2-2.5 m above its floor, as floor_under_stations takes them), local x, y.
std::vector<V2> storey_stations(const std::vector<Eigen::Vector3d>& stations, const StoreyInfo& st, const Eigen::Vector3d& origin) {
    std::vector<V2> out;
    for (const auto& s : stations) {
        const double h = s.z() - st.floor_z;
        if (s.z() >= st.z_min && s.z() < st.z_max && h >= 0.2 && h <= 2.5) out.push_back((s - origin).head<2>());
    }
    return out;
}

}  // namespace

std::vector<FloorPlan> extract_walls(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, const WallParams& p,
                                     Context& ctx, const std::vector<Eigen::Vector3d>& stations) {
    if (!(p.slice_to_m > p.slice_from_m)) throw UsageError("walls: the slice top must lie above its bottom");
    if (!(p.inlier_m > 0) || !(p.grid_m > 0) || p.ransac_iterations < 1 || !(p.max_beside_share > 0) || !(p.max_door_m >= 0) || !(p.max_doorway_m >= 0)) throw UsageError("walls: thresholds must be positive");
    auto timer = ctx.timer("walls");
    std::vector<FloorPlan> plans;
    for (const auto& st : storeys) {
        FloorPlan fp;
        fp.storey = st.index;
        fp.floor_z = st.floor_z;
        Extractor ex(p, p.seed * 7919 + std::uint64_t(st.index));
        fp.slice = slice_storey(cloud, st, p, ex);                     // 1. slice and bands
        floor_under_stations(stations, st, cloud.origin, ex);
        const auto pieces = ex.ransac();                               // 2-4. lines, clipped
        fp.walls = ex.cluster(pieces, fp.openings);                    // 5-6. clusters, one segment each
        WallEnds before;
        before.add(fp.walls, 0);
        const std::size_t found = ex.junctions(fp.walls);              // 7. junctions, jogs
        before.add(fp.walls, found);
        ex.rate_jogs(fp.walls, found);
        follow_moved_starts(fp.walls, before, fp.openings);            // 8. openings
        ex.openings_on_extensions(fp.walls, before, fp.openings);
        std::sort(fp.openings.begin(), fp.openings.end(),
                  [](const WallOpening& x, const WallOpening& y) { return std::tie(x.wall, x.s0) < std::tie(y.wall, y.s0); });
        drop_short_walls(fp, found, ex);
        ex.close_doorways(fp.walls, fp.openings, storey_stations(stations, st, cloud.origin));  // 9. doorways
        to_world(fp, st, cloud.origin, p);
        fp.faces = wall_faces(fp.walls, 1.0);
        keep_seen_faces(fp.faces, cloud, st);
        ctx.log().debug("storey {}: {} slice points, {} pieces, {} walls, {} faces", st.index, ex.pts.size(), pieces.size(),
                        fp.walls.size(), fp.faces.size());
        plans.push_back(std::move(fp));
    }
    return plans;
}

}  // namespace indoormap
