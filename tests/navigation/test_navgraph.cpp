#include "indoormap/core/error.hpp"
#include "indoormap/eval/nav_eval.hpp"
#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/synth/dataset.hpp"
#include "indoormap/synth/scanner.hpp"
#include "indoormap/walls/walls.hpp"

#include "indoormap/core/geometry2d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <set>

using namespace indoormap;

namespace {
Context& quiet() {
    static Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    return ctx;
}

// A synth building scanned by static scanners, preprocessed as the navigation stage is (dynamic objects and
// the voxel grid), with its truth.
struct Scanned {
    synth::Building b;
    synth::ScanParams sp;
    ScanSet s;
    PreprocessResult pre;
    nlohmann::json truth;
};
Scanned scan(const std::string& preset, std::uint64_t seed) {
    Scanned r;
    r.b = synth::generate_building({preset, seed, -1});
    r.sp.points = 300000;
    r.sp.seed = seed;
    const auto sim = synth::simulate_scans(r.b, r.sp, quiet());
    r.s = synth::to_scan_set(sim);
    PreprocessParams pp;
    pp.outliers = pp.mls = false;
    r.pre = preprocess(r.s, pp, quiet());
    r.truth = synth::truth_json(r.b, r.sp, sim);
    return r;
}
}  // namespace

TEST(NavGraph, ApartmentRoomsJoinedThroughTheirOpenDoorsWithClearance) {
    for (std::uint64_t seed : {1, 2, 3}) {
        const Scanned sc = scan("apartment", seed);
        const auto& b = sc.b;
        const auto& pre = sc.pre;
        const NavParams np;
        const NavGraph g = build_navgraph(pre.cloud, pre.storeys, np, quiet());
        ASSERT_FALSE(g.links.empty());
        std::vector<int> parent(g.nodes.size());
        std::iota(parent.begin(), parent.end(), 0);
        std::function<int(int)> find = [&](int x) { return parent[std::size_t(x)] == x ? x : parent[std::size_t(x)] = find(parent[std::size_t(x)]); };
        for (const auto& l : g.links) {
            parent[std::size_t(find(l.a))] = find(l.b);
            // No link passes closer to an obstacle than the agent radius (one cell of rasterisation).
            EXPECT_GE(l.clearance_m, np.agent_radius_m - 1e-6);
        }
        std::map<int, std::set<int>> comps;
        for (std::size_t i = 0; i < g.nodes.size(); ++i)
            if (const int r = b.room_at(g.nodes[i].position + Eigen::Vector3d(0, 0, 1.0))) comps[r].insert(find(int(i)));
        EXPECT_EQ(comps.size(), b.rooms.size()) << "seed " << seed;
        for (const auto& d : b.doors) {
            if (!d.open || !d.room_a || !d.room_b) continue;
            bool joined = false;
            for (int c : comps[d.room_a]) joined = joined || comps[d.room_b].count(c);
            EXPECT_TRUE(joined) << "seed " << seed << ": rooms " << d.room_a << " and " << d.room_b;
        }
        // A route between two rooms follows links and is at least as long as the straight line.
        const auto r = shortest_route(g, g.nodes.front().position, g.nodes.back().position);
        if (r) {
            EXPECT_GE(r->length_m + 1e-9, (g.nodes.front().position - g.nodes.back().position).norm() - 0.1);
        }
    }
}

TEST(NavGraph, BadParameters) {
    NavParams p;
    p.cell_m = 0;
    EXPECT_THROW(build_navgraph(PointCloud{}, {}, p, quiet()), UsageError);
}

TEST(NavGraph, JoinedToTheRoomsStageEveryDoorIsCrossedAndNoMarkedLinkCrossesAWall) {
    for (const char* preset : {"apartment", "office"}) {
        const Scanned sc = scan(preset, 1);
        const ScanSet& s = sc.s;
        const auto& pre = sc.pre;
        const RoomSegmentation seg = segment_rooms(s, pre.storeys, RoomParams{}, quiet());
        NavGraph g = build_navgraph(pre.cloud, pre.storeys, NavParams{}, quiet());
        attach_rooms(g, seg);
        std::size_t with_room = 0, standing = 0;  // door nodes stand between two rooms
        for (const auto& n : g.nodes)
            if (n.kind != "door") with_room += n.room > 0, ++standing;
        EXPECT_GT(with_room, standing * 3 / 4) << preset;
        std::vector<int> parent(g.nodes.size());
        std::iota(parent.begin(), parent.end(), 0);
        std::function<int(int)> find = [&](int x) { return parent[std::size_t(x)] == x ? x : parent[std::size_t(x)] = find(parent[std::size_t(x)]); };
        for (const auto& l : g.links) {
            parent[std::size_t(find(l.a))] = find(l.b);
            if (l.via.empty()) continue;
            const NavRaster& R = g.rasters.front();
            for (const auto& q : l.polyline) {
                const int x = int(std::floor((q.x() - R.origin.x()) / R.cell)), y = int(std::floor((q.y() - R.origin.y()) / R.cell));
                EXPECT_NE(R.cls[std::size_t(y) * std::size_t(R.w) + std::size_t(x)], 2) << preset << ": a " << l.via << " link crosses a wall";
            }
        }
        // Every door of the rooms stage joins its two rooms in the graph.
        for (const auto& d : seg.doors) {
            std::set<int> ca, cb;
            for (std::size_t i = 0; i < g.nodes.size(); ++i) {
                if (g.nodes[i].room == d.room_a) ca.insert(find(int(i)));
                if (g.nodes[i].room == d.room_b) cb.insert(find(int(i)));
            }
            if (ca.empty() || cb.empty()) continue;
            bool joined = false;
            for (int c : ca) joined = joined || cb.count(c);
            EXPECT_TRUE(joined) << preset << ": door " << d.id << " between rooms " << d.room_a << " and " << d.room_b;
            // A door a person passes is crossed by a link of its own: from one room to the other, or through a
            // node in it — not only the long way round through other rooms.
            if (d.width_m < 0.6 || d.height_m < 1.5) continue;
            std::vector<std::set<int>> next(g.nodes.size());
            bool direct = false;
            for (const auto& l : g.links) {
                const int ra = g.nodes[std::size_t(l.a)].room, rb = g.nodes[std::size_t(l.b)].room;
                direct = direct || (ra == d.room_a && rb == d.room_b) || (ra == d.room_b && rb == d.room_a);
                next[std::size_t(l.a)].insert(rb);
                next[std::size_t(l.b)].insert(ra);
            }
            for (std::size_t i = 0; i < g.nodes.size(); ++i)
                direct = direct || (g.nodes[i].door == d.id && next[i].count(d.room_a) && next[i].count(d.room_b));
            EXPECT_TRUE(direct) << preset << ": door " << d.id << " between rooms " << d.room_a << " and " << d.room_b << " has no link through it";
        }
        // Against the truth: every pair of rooms joined by an open door is joined by the graph.
        const NavMetrics m = evaluate_navgraph(g, sc.truth, 0.3);
        EXPECT_GE(m.recall, 0.9) << preset;
        EXPECT_GE(m.precision, 0.8) << preset;
        EXPECT_EQ(m.links_below_radius, 0u) << preset;
        // Two points of the truth's walkable floor that the truth joins are joined by a route close to the
        // shortest way (corner and lattice nodes, straight joins, the way re-found on the raster; the
        // skeleton alone gave 1.7 on the apartment), and the graph passes within 1 m of all but 1 % of the
        // walkable floor (lattice nodes where it did not reach).
        EXPECT_EQ(m.routed_pairs, m.route_pairs) << preset;
        EXPECT_LT(m.median_route_ratio, 1.03) << preset;
        EXPECT_GE(m.coverage, 0.99) << preset;
        std::printf("%s: coverage %.3f, median route ratio %.3f over %zu pairs\n", preset, m.coverage, m.median_route_ratio, m.route_pairs);
    }
}

namespace {
// A hand-made graph: a square 0-1-2-3 with a diagonal 0-2 that is narrow, and a stair 2-4.
NavGraph square() {
    NavGraph g;
    const Eigen::Vector3d p[5] = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {4, 4, 3}};
    for (int i = 0; i < 5; ++i) {
        NavNode n;
        n.id = i + 1;
        n.position = p[i];
        n.storey = i == 4;
        g.nodes.push_back(n);
    }
    auto link = [&](int a, int b, double clearance, double step) {
        NavLink l;
        l.id = int(g.links.size()) + 1;
        l.a = a;
        l.b = b;
        l.polyline = {p[a], p[b]};
        l.length_m = (p[a] - p[b]).norm();
        l.clearance_m = clearance;
        l.step_m = step;
        g.links.push_back(l);
    };
    link(0, 1, 0.5, 0);
    link(1, 2, 0.5, 0);
    link(2, 3, 0.5, 0);
    link(3, 0, 0.5, 0);
    link(0, 2, 0.2, 0);  // narrow diagonal
    link(2, 4, 0.5, 0.18);
    return g;
}
}  // namespace

TEST(Routing, YenGivesDistinctLoopFreeRoutesShortestFirst) {
    const NavGraph g = square();
    const auto r = k_shortest_routes(g, {0, 0, 0}, {4, 4, 0}, 5);
    ASSERT_EQ(r.size(), 3u);  // the diagonal, and the two ways round the square
    EXPECT_NEAR(r[0].length_m, std::sqrt(32.0), 1e-9);
    EXPECT_NEAR(r[1].length_m, 8.0, 1e-9);
    EXPECT_NEAR(r[2].length_m, 8.0, 1e-9);
    EXPECT_NE(r[1].links, r[2].links);
    for (const auto& route : r) {
        std::set<int> nodes(route.nodes.begin(), route.nodes.end());
        EXPECT_EQ(nodes.size(), route.nodes.size());  // loop-free
        EXPECT_EQ(route.nodes.front(), 1);
        EXPECT_EQ(route.nodes.back(), 3);
        EXPECT_NEAR((route.polyline.back() - Eigen::Vector3d(4, 4, 0)).norm(), 0.0, 1e-9);
    }
    // Deterministic: the same call gives the same routes.
    const auto again = k_shortest_routes(g, {0, 0, 0}, {4, 4, 0}, 5);
    for (std::size_t k = 0; k < r.size(); ++k) EXPECT_EQ(again[k].links, r[k].links);
}

TEST(Routing, PointsJoinTheGraphMidLink) {
    const NavGraph g = square();
    AgentProfile wide;
    wide.radius_m = 0.3;  // the diagonal is too narrow
    // From beside side 0-1 to beside side 2-3: round either corner, 8 m.
    const auto r = shortest_route(g, {1.5, -0.4, 0}, {2.5, 4.4, 0}, wide);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->length_m, 8.0, 1e-9);
    EXPECT_NEAR((r->polyline.front() - Eigen::Vector3d(1.5, 0, 0)).norm(), 0.0, 1e-9);
    EXPECT_NEAR((r->polyline.back() - Eigen::Vector3d(2.5, 4, 0)).norm(), 0.0, 1e-9);
    EXPECT_EQ(r->nodes.front(), -1);
    EXPECT_EQ(r->nodes.back(), -1);
    EXPECT_EQ(r->links.front(), 1);  // the link ids of the graph, split or not
    EXPECT_EQ(r->links.back(), 3);
    // Both points on one link: along it, not round the square.
    const auto same = shortest_route(g, {1, 0.2, 0}, {3, -0.2, 0}, wide);
    ASSERT_TRUE(same);
    EXPECT_NEAR(same->length_m, 2.0, 1e-9);
}

TEST(Routing, AgentProfileExcludesNarrowAndSteepLinks) {
    const NavGraph g = square();
    AgentProfile wide;
    wide.radius_m = 0.3;
    const auto r = shortest_route(g, {0, 0, 0}, {4, 4, 0}, wide);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->length_m, 8.0, 1e-9);  // not through the narrow diagonal
    EXPECT_TRUE(shortest_route(g, {0, 0, 0}, {4, 4, 3}));
    AgentProfile wheelchair;
    wheelchair.max_step_m = 0.02;
    const auto w = shortest_route(g, {0, 0, 0}, {4, 4, 3}, wheelchair);
    ASSERT_TRUE(w);
    EXPECT_EQ(w->nodes.back(), 3);  // the upper storey is out of reach: the route ends at the stair's foot
}

TEST(NavGraph, HouseStoreysAreJoinedByStairLinks) {
    for (std::uint64_t seed : {1, 2}) {
        const Scanned sc = scan("house", seed);
        const ScanSet& s = sc.s;
        const auto& pre = sc.pre;
        ASSERT_EQ(pre.storeys.size(), 3u);
        NavGraph g = build_navgraph(pre.cloud, pre.storeys, NavParams{}, quiet());
        attach_rooms(g, segment_rooms(s, pre.storeys, RoomParams{}, quiet()));
        const NavMetrics m = evaluate_navgraph(g, sc.truth, 0.3);
        EXPECT_EQ(m.stairs, 2u);
        EXPECT_EQ(m.stairs_joined, 2u) << "seed " << seed;
        // Every stair link stands at a stair: its ends within 1.5 m of a truth stair's footprint (the house's
        // double-height room has floor on two storeys and no stair).
        std::vector<std::vector<Eigen::Vector2d>> footprints;
        for (const auto& st : sc.truth.at("stairs")) {
            footprints.emplace_back();
            for (const auto& q : st.at("footprint")) footprints.back().emplace_back(q[0].get<double>(), q[1].get<double>());
        }
        auto at_stair = [&](const Eigen::Vector3d& p) {
            return std::any_of(footprints.begin(), footprints.end(), [&](const auto& f) { return distance_to_ring(f, p.head<2>()) <= 1.5; });
        };
        for (const auto& l : g.links)
            if (l.via == "stair") {
                EXPECT_EQ(std::abs(g.nodes[std::size_t(l.a)].storey - g.nodes[std::size_t(l.b)].storey), 1);
                EXPECT_GT(l.step_m, 0.1);
                EXPECT_LT(l.step_m, 0.25);
                EXPECT_TRUE(at_stair(l.polyline.front()) && at_stair(l.polyline.back()))
                    << "seed " << seed << ": stair link " << l.id << " from " << l.polyline.front().transpose() << " to "
                    << l.polyline.back().transpose();
            }
    }
}

// The graph as `indoormap run` builds it: the walls stage's walls as barriers, joined to the rooms stage.
NavGraph graph_as_run(const Scanned& sc) {
    const auto plans = extract_walls(sc.pre.cloud, sc.pre.storeys, WallParams{}, quiet(), sc.s.sensor_stations());
    const RoomSegmentation seg = segment_rooms(sc.s, sc.pre.storeys, RoomParams{}, quiet());
    NavGraph g = build_navgraph(sc.pre.cloud, sc.pre.storeys, NavParams{}, quiet(), barriers_from_walls(plans, seg));
    attach_rooms(g, seg);
    return g;
}

TEST(NavGraph, FarFloorSeenInRingsIsWalkable) {
    // The hall's floor far from the scanners comes as rings of returns decimetres apart, open to the outside
    // through the outer door: the floor's closing fills them, so the graph covers the hall.
    const Scanned sc = scan("hall", 1);
    const NavGraph g = graph_as_run(sc);
    const NavMetrics m = evaluate_navgraph(g, sc.truth, 0.3);
    EXPECT_GE(m.coverage, 0.95);
    EXPECT_EQ(m.precision, 1.0);
    EXPECT_EQ(m.recall, 1.0);
}

TEST(Routing, RoutesArePulledTautOnTheWalkableArea) {
    // Routes across the office: no straight run of the polyline crosses a wall, the length is the
    // polyline's, and the median route is within 2 % of the geodesic optimum on the truth's raster (found
    // again on the walkable raster along the graph's way; pulled taut along the graph alone: 3.3 %).
    const Scanned sc = scan("office", 1);
    const auto& pre = sc.pre;
    const NavGraph g = graph_as_run(sc);
    const NavRaster& R = *g.raster(0);
    std::mt19937_64 rng(5);
    std::vector<std::size_t> cells;
    for (std::size_t k = 0; k < R.walkable.size(); ++k)
        if (R.walkable[k]) cells.push_back(k);
    std::size_t routed = 0;
    for (int n = 0; n < 30; ++n) {
        const auto a = R.cell_centre(std::int64_t(cells[rng() % cells.size()]), pre.storeys[0].floor_z);
        const auto b = R.cell_centre(std::int64_t(cells[rng() % cells.size()]), pre.storeys[0].floor_z);
        const auto r = shortest_route(g, a, b);
        if (!r) continue;
        ++routed;
        double len = 0;
        for (std::size_t k = 1; k < r->polyline.size(); ++k) {
            len += (r->polyline[k] - r->polyline[k - 1]).head<2>().norm();
            // No run crosses a wall cell of the raster (sampled every quarter cell).
            const Eigen::Vector2d p0 = r->polyline[k - 1].head<2>(), p1 = r->polyline[k].head<2>();
            const int steps = std::max(1, int(std::ceil(4 * (p1 - p0).norm() / R.cell)));
            for (int t = 0; t <= steps; ++t) {
                const Eigen::Vector2d q = p0 + (p1 - p0) * (double(t) / steps);
                const int x = int(std::floor((q.x() - R.origin.x()) / R.cell)), y = int(std::floor((q.y() - R.origin.y()) / R.cell));
                ASSERT_TRUE(x >= 0 && y >= 0 && x < R.w && y < R.h);
                EXPECT_NE(R.cls[std::size_t(y) * std::size_t(R.w) + std::size_t(x)], 2) << "route " << n << " run " << k << " at " << q.transpose();
            }
        }
        EXPECT_NEAR(r->length_m, len, 1e-6) << "route " << n;
    }
    EXPECT_GE(routed, 25u);
    EXPECT_LE(evaluate_navgraph(g, sc.truth, 0.3).median_route_ratio, 1.02);
}

TEST(NavGraph, WallsOfTheWallsStageKeepTheGraphOutOfNeighbouringRooms) {
    // Office partitions are thin and, seen past desks and shelves, too sparse for the body-band rule alone:
    // the walls stage's walls seal them, so the graph joins only rooms that share an open door.
    const Scanned sc = scan("office", 1);
    const ScanSet& s = sc.s;
    const auto& pre = sc.pre;
    const auto plans = extract_walls(pre.cloud, pre.storeys, WallParams{}, quiet(), s.sensor_stations());
    const RoomSegmentation seg = segment_rooms(s, pre.storeys, RoomParams{}, quiet());
    const auto& truth = sc.truth;
    NavGraph g = build_navgraph(pre.cloud, pre.storeys, NavParams{}, quiet(), barriers_from_walls(plans, seg));
    attach_rooms(g, seg);
    const NavMetrics m = evaluate_navgraph(g, truth, 0.3);
    EXPECT_EQ(m.precision, 1.0) << "false pairs: " << m.false_pairs.size();
    EXPECT_GE(m.recall, 0.9);
    // Without the walls, the links added through doors cross partitions (what the barriers are for; no
    // shortcuts or lattice, which would join those rooms before the doors are looked at).
    NavParams no_shortcuts;
    no_shortcuts.shortcut_max_m = 0;
    no_shortcuts.lattice_m = 0;
    NavGraph bare = build_navgraph(pre.cloud, pre.storeys, no_shortcuts, quiet());
    attach_rooms(bare, seg);
    const auto mb = evaluate_navgraph(bare, truth, 0.3);
    EXPECT_LT(mb.precision, 1.0);
}

namespace {

// A corridor `len` long and `wid` wide along x from the origin: its walls and end walls seen floor to 2.6 m,
// its floor seen where `floor_seen(x)`.
PointCloud walled_corridor(double len, double wid, const std::function<bool(double)>& floor_seen) {
    PointCloud cloud;
    auto add = [&](double x, double y, double z) {
        cloud.x.push_back(float(x)), cloud.y.push_back(float(y)), cloud.z.push_back(float(z));
    };
    for (double x = 0; x <= len; x += 0.02)
        for (double z = 0.02; z <= 2.6; z += 0.05) add(x, 0, z), add(x, wid, z);
    for (double z = 0.02; z <= 2.6; z += 0.05)
        for (double y = 0; y <= wid; y += 0.02) add(0, y, z), add(len, y, z);
    for (double y = 0.05; y <= wid - 0.05 + 1e-9; y += 0.05)
        for (double x = 0.05; x <= len + 1e-9; x += 0.05)
            if (floor_seen(x)) add(x, y, 0);
    return cloud;
}

// One storey, floor at 0 and ceiling at 2.6 m.
StoreyInfo flat_storey() {
    StoreyInfo st;
    st.floor_z = 0, st.ceiling_z = 2.6, st.floors = {0}, st.ceilings = {2.6}, st.z_min = -0.3, st.z_max = 3.0;
    return st;
}

// A rooms stage's occupancy of nx × ny × 35 voxels of 0.1 m from (-0.5, -0.5, -0.5), no labels: each voxel's
// state from `state(x, y, z)` at its centre, which sets `guessed` where step 1b set it free.
RoomSegmentation occupancy_of(int nx, int ny, const std::function<std::uint8_t(double, double, double, bool&)>& state) {
    RoomSegmentation seg;
    RoomVolume& V = seg.volume;
    V.voxel = 0.1, V.origin = Eigen::Vector3d(-0.5, -0.5, -0.5), V.nx = nx, V.ny = ny, V.nz = 35;
    V.state.assign(std::size_t(V.nx) * V.ny * V.nz, 0);
    V.label.assign(V.state.size(), 0);
    seg.unseen_free.assign(V.state.size(), 0);
    for (int z = 0; z < V.nz; ++z)
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x) {
                bool guessed = false;
                const std::size_t i = V.index(x, y, z);
                V.state[i] = state(V.origin.x() + (x + 0.5) * V.voxel, V.origin.y() + (y + 0.5) * V.voxel, V.origin.z() + (z + 0.5) * V.voxel, guessed);
                seg.unseen_free[i] = guessed;
            }
    return seg;
}

}  // namespace

TEST(NavGraph, TheRoomsRaysMakeFloorOfWhatTheyCrossedAndNothingOfWhatNoRaySaw) {
    // A corridor 7 m long and 2 m wide between two walls whose floor was seen only over its first metre (a scan
    // at its end, the floor beyond too far for returns). In it stand two blocks of 0.8 x 0.6 m that no ray
    // entered and whose faces returned no points: A, the core of a pillar, unknown to the rooms stage; B, which
    // its step 1b took for unseen interior and set free. The occupancy is free elsewhere between the walls, the
    // slab under the floor occupied. Without it only the first metre is walkable; with it the corridor is, around
    // both blocks; A, a hole in the floor small enough to be taken for a shadow, is not; B, more than 0.45 m from
    // the walls, is free by step 1b's word.
    const PointCloud cloud = walled_corridor(7.0, 2.0, [](double x) { return x <= 1.0 + 1e-9; });
    const StoreyInfo st = flat_storey();
    const RoomSegmentation seg = occupancy_of(85, 30, [](double cx, double cy, double cz, bool& guessed) -> std::uint8_t {
        const bool inside = cx > 0.05 && cx < 6.95 && cy > 0.05 && cy < 1.95 && cz < 2.6;
        const bool a = cx > 3.0 && cx < 3.8 && cy > 0.9 && cy < 1.5, b = cx > 5.0 && cx < 5.8 && cy > 0.9 && cy < 1.5;
        if (cz < 0) return 2;  // the slab
        guessed = inside && !a && b;
        return inside && !a ? 1 : 0;
    });
    auto walkable = [](const NavGraph& g, double x, double y) {
        const NavRaster& R = g.rasters.at(0);
        const std::int64_t c = R.cell_at(x, y);
        return c >= 0 && R.walkable[std::size_t(c)] != 0;
    };
    NavParams p;
    p.lattice_m = 0, p.shortcut_max_m = 0;
    const NavGraph without = build_navgraph(cloud, {st}, p, quiet());
    EXPECT_TRUE(walkable(without, 0.5, 1.0));
    EXPECT_FALSE(walkable(without, 2.0, 1.0));
    const NavGraph with = build_navgraph(cloud, {st}, p, quiet(), {}, &seg);
    for (double x : {0.5, 2.0, 4.4, 6.4}) EXPECT_TRUE(walkable(with, x, 1.2)) << x;
    for (double x : {0.5, 2.0, 3.4, 4.4, 5.4, 6.4}) EXPECT_TRUE(walkable(with, x, 0.45)) << x;  // beside the blocks
    EXPECT_FALSE(walkable(with, 3.4, 1.2));  // A: no ray saw it
    const NavRaster& R = with.rasters.at(0);
    const auto ev = ray_evidence(R, seg, st, p);
    EXPECT_EQ(ev.at(std::size_t(R.cell_at(3.4, 1.2))), RayEvidence::None);
    EXPECT_EQ(ev.at(std::size_t(R.cell_at(5.4, 1.2))), RayEvidence::Free);  // B: free by step 1b alone
    EXPECT_EQ(ev.at(std::size_t(R.cell_at(4.4, 1.2))), RayEvidence::Free);
    // The raster keeps what no ray saw: the links the rooms stage adds through doors and squeezes avoid it.
    ASSERT_EQ(R.rayless.size(), R.cls.size());
    EXPECT_EQ(R.rayless.at(std::size_t(R.cell_at(3.4, 1.2))), 1);
    EXPECT_EQ(R.rayless.at(std::size_t(R.cell_at(4.4, 1.2))), 0);
    EXPECT_TRUE(without.rasters.at(0).rayless.empty());
}

TEST(NavGraph, ACorridorSeenOnlyThroughItsDoorsIsWalkableDownItsMiddle) {
    // A corridor 8 m long and 2.2 m wide with no station of its own: rays from the rooms beside it crossed it only
    // in two fans through doors at its ends (x < 1.5 m and x > 6.5 m), where its floor was seen too; between them
    // the rooms stage's step 1b set the unseen interior free. The walls were seen from the rooms behind them.
    // Walkable down its middle; within 0.45 m of a wall, what step 1b guessed is no ray's word (it widens its
    // guess up to the walls, where a wall's unseen far side would take in the wall's core).
    const PointCloud cloud = walled_corridor(8.0, 2.2, [](double x) { return x < 1.0 || x > 7.0; });
    const StoreyInfo st = flat_storey();
    const RoomSegmentation seg = occupancy_of(95, 32, [](double cx, double cy, double cz, bool& guessed) -> std::uint8_t {
        const bool inside = cx > 0.05 && cx < 7.95 && cy > 0.05 && cy < 2.15 && cz < 2.6;
        if (cz < 0) return 2;  // the slab
        guessed = inside && cx > 1.5 && cx < 6.5;
        return inside ? 1 : 0;
    });
    NavParams p;
    p.lattice_m = 0, p.shortcut_max_m = 0;
    const NavGraph g = build_navgraph(cloud, {st}, p, quiet(), {}, &seg);
    const NavRaster& R = g.rasters.at(0);
    for (double x = 0.5; x <= 7.5; x += 0.25) EXPECT_NE(R.walkable.at(std::size_t(R.cell_at(x, 1.1))), 0) << x;
    const auto ev = ray_evidence(R, seg, st, p);
    EXPECT_EQ(ev.at(std::size_t(R.cell_at(4.0, 1.1))), RayEvidence::Free);
    EXPECT_EQ(ev.at(std::size_t(R.cell_at(4.0, 0.3))), RayEvidence::None);
    EXPECT_EQ(ev.at(std::size_t(R.cell_at(4.0, 1.9))), RayEvidence::None);
    // One piece: a path of links from one end to the other.
    std::vector<int> comp(g.nodes.size());
    for (std::size_t i = 0; i < comp.size(); ++i) comp[i] = int(i);
    std::function<int(int)> root = [&](int i) { return comp[std::size_t(i)] == i ? i : comp[std::size_t(i)] = root(comp[std::size_t(i)]); };
    for (const auto& l : g.links) comp[std::size_t(root(l.a))] = root(l.b);
    std::set<int> pieces;
    for (std::size_t i = 0; i < g.nodes.size(); ++i) pieces.insert(root(int(i)));
    EXPECT_EQ(pieces.size(), 1u);
}

TEST(NavGraph, AnOpeningTheRaysCrossedBelowSillHeightIsNoBarrier) {
    // A wall 7 m long with three openings the walls stage took for windows (it saw no floor under them). Through
    // the first, at 1-2 m, rays passed at 0.3-0.8 m above the floor (a doorway seen at a slant): no barrier
    // there. The second, at 3.5-4.5 m, has a sill that returned points (occupied up to 0.9 m, free above): a
    // window, a barrier. The third, at 5.5-6.5 m, is free below sill height only by step 1b's guess: a barrier.
    FloorPlan fp;
    fp.floor_z = 0;
    WallSegment w;
    w.id = 1, w.a = Eigen::Vector2d(0, 0), w.b = Eigen::Vector2d(7, 0);
    fp.walls = {w};
    fp.openings = {{1, 1.0, 2.0, false}, {1, 3.5, 4.5, false}, {1, 5.5, 6.5, false}};
    const RoomSegmentation seg = occupancy_of(80, 10, [](double cx, double, double cz, bool& guessed) -> std::uint8_t {
        if (cz < 0) return 2;
        if (cx > 3.5 && cx < 4.5) return cz < 0.9 ? 2 : 1;
        guessed = cx > 5.5 && cx < 6.5 && cz < 0.9;
        return 1;
    });
    const auto bars = barriers_from_walls({fp}, seg);
    auto barred = [&](double x) {
        for (const auto& b : bars)
            if (std::min(b.a.x(), b.b.x()) <= x && x <= std::max(b.a.x(), b.b.x())) return true;
        return false;
    };
    for (double x : {0.5, 2.5, 3.0, 5.0, 6.8}) EXPECT_TRUE(barred(x)) << x;
    EXPECT_FALSE(barred(1.5));
    EXPECT_TRUE(barred(4.0));
    EXPECT_TRUE(barred(6.0));
}

TEST(NavGraph, ADoorThroughOneFaceOfAWallOpensTheFaceBesideIt) {
    // A wall 0.25 m thick whose two faces the walls stage took for two walls: the north face has a door
    // opening at 3-4 m, the south face ran on across the doorway with none (it met a partition beyond). The
    // door passes through both faces: neither bars 3-4 m. A wall 1.5 m away (across a corridor) is no face of
    // it and keeps its barrier there.
    FloorPlan fp;
    fp.floor_z = 0;
    WallSegment north, south, across;
    north.id = 1, north.a = Eigen::Vector2d(0, 0.25), north.b = Eigen::Vector2d(7, 0.25);
    south.id = 2, south.a = Eigen::Vector2d(7, 0), south.b = Eigen::Vector2d(0, 0.02);  // a little off parallel
    across.id = 3, across.a = Eigen::Vector2d(0, -1.5), across.b = Eigen::Vector2d(7, -1.5);
    fp.walls = {north, south, across};
    fp.openings = {{1, 3.0, 4.0, true}};
    const auto bars = barriers_from_walls({fp}, RoomSegmentation{});
    auto barred = [&](double x, double y) {
        for (const auto& b : bars) {
            const Eigen::Vector2d d = b.b - b.a;
            const double t = std::clamp((Eigen::Vector2d(x, y) - b.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
            if ((b.a + t * d - Eigen::Vector2d(x, y)).norm() < 0.05) return true;
        }
        return false;
    };
    for (double x : {3.1, 3.5, 3.9}) {
        EXPECT_FALSE(barred(x, 0.25)) << x;
        EXPECT_FALSE(barred(x, 0.02 * (7 - x) / 7)) << x;
        EXPECT_TRUE(barred(x, -1.5)) << x;
    }
    for (double x : {1.0, 2.8, 4.2, 6.0}) {
        EXPECT_TRUE(barred(x, 0.25)) << x;
        EXPECT_TRUE(barred(x, 0.02 * (7 - x) / 7)) << x;
    }
}

TEST(NavEval, AWayThroughTwoNodesInADoorwayJoinsTheRoomsEitherSide) {
    // Two truth rooms with a 0.2 m door stroke between them (outside both). The graph's way from one room to
    // the other runs through two nodes in the stroke (a door node, and one on the line beyond it): the pair
    // is joined. A way that turns back in the stroke joins nothing.
    const auto square = [](double x0, double x1) { return nlohmann::json::array({{x0, 0}, {x1, 0}, {x1, 4}, {x0, 4}}); };
    nlohmann::json truth = {{"rooms", {{{"id", 1}, {"storeys", {0}}, {"polygon", square(0, 4)}, {"holes", nlohmann::json::array()}},
                                       {{"id", 2}, {"storeys", {0}}, {"polygon", square(4.2, 8)}, {"holes", nlohmann::json::array()}}}},
                            {"storeys", {{{"index", 0}, {"floor_z", 0.0}}}},
                            {"walls", nlohmann::json::array()},
                            {"doors", nlohmann::json::array()},
                            {"stairs", nlohmann::json::array()},
                            {"connectivity", {{{"rooms", {1, 2}}, {"open", true}}}}};
    auto graph = [](const std::vector<double>& xs) {
        NavGraph g;
        for (std::size_t i = 0; i < xs.size(); ++i) {
            NavNode n;
            n.id = int(i) + 1;
            n.position = Eigen::Vector3d(xs[i], 2, 0);
            g.nodes.push_back(n);
        }
        for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
            NavLink l;
            l.id = int(i) + 1, l.a = int(i), l.b = int(i) + 1;
            l.polyline = {g.nodes[i].position, g.nodes[i + 1].position};
            l.length_m = std::abs(xs[i + 1] - xs[i]);
            g.links.push_back(l);
        }
        return g;
    };
    const NavMetrics through = evaluate_navgraph(graph({2, 4.05, 4.15, 6}), truth, 0.3, 0);
    EXPECT_EQ(through.matched_pairs, 1u);
    EXPECT_EQ(through.recall, 1.0);
    const NavMetrics back = evaluate_navgraph(graph({2, 4.05, 4.15}), truth, 0.3, 0);
    EXPECT_EQ(back.matched_pairs, 0u);
}

namespace {

// Two rooms of 4 x 4 m either side of a partition at x = 4 with a doorway at y 1-1.7 (a lintel over it from
// lintel_z, when below 2.6 m) and, when `passage`, a 1.2 m passage at y 2.8-4; floor seen everywhere. The
// rooms stage's occupancy is free inside but for the partition (and the lintel), labelled 1 west and 2 east,
// its doors `doors`.
struct PartitionedRooms {
    PointCloud cloud;
    RoomSegmentation seg;
    PartitionedRooms(bool passage, double lintel_z, const std::vector<DoorInfo>& doors) {
        auto add = [&](double x, double y, double z) { cloud.x.push_back(float(x)), cloud.y.push_back(float(y)), cloud.z.push_back(float(z)); };
        auto wall = [&](double x0, double y0, double x1, double y1, double z0) {
            const double len = std::hypot(x1 - x0, y1 - y0);
            for (double s = 0; s <= len + 1e-9; s += 0.02)
                for (double z = z0 + 0.02; z <= 2.6; z += 0.05) add(x0 + (x1 - x0) * s / len, y0 + (y1 - y0) * s / len, z);
        };
        wall(0, 0, 8, 0, 0), wall(8, 0, 8, 4, 0), wall(8, 4, 0, 4, 0), wall(0, 4, 0, 0, 0);
        wall(4, 0, 4, 1.0, 0), wall(4, 1.7, 4, passage ? 2.8 : 4, 0);
        if (lintel_z < 2.6) wall(4, 1.0, 4, 1.7, lintel_z);
        for (double x = 0.05; x < 7.96; x += 0.05)
            for (double y = 0.05; y < 3.96; y += 0.05) add(x, y, 0);
        seg = occupancy_of(90, 50, [&](double cx, double cy, double cz, bool&) -> std::uint8_t {
            if (cz < 0) return 2;
            const bool partition = std::abs(cx - 4) < 0.05 && (cy < 1.0 || (cy > 1.7 && (!passage || cy < 2.8)) || cz > lintel_z);
            return cx > 0 && cx < 8 && cy > 0 && cy < 4 && cz < 2.6 && !partition ? 1 : 2;
        });
        RoomVolume& V = seg.volume;
        for (int z = 0; z < V.nz; ++z)
            for (int y = 0; y < V.ny; ++y)
                for (int x = 0; x < V.nx; ++x)
                    if (V.state[V.index(x, y, z)] == 1) V.label[V.index(x, y, z)] = V.origin.x() + (x + 0.5) * V.voxel < 4 ? 1 : 2;
        seg.doors = doors;
    }
    // The door links' polyline points within 0.3 m of the doorway's centre, after attach_rooms.
    int door_links_at_the_doorway(const NavParams& p, const std::vector<FloorPlan>* plans) const {
        NavGraph g = build_navgraph(cloud, {flat_storey()}, p, quiet(), {}, &seg);
        EXPECT_FALSE(g.rasters.at(0).walkable.at(std::size_t(g.rasters.at(0).cell_at(4, 1.35))));
        attach_rooms(g, seg, plans);
        int n = 0;
        for (const auto& l : g.links)
            if (l.via == "door")
                for (const auto& q : l.polyline) n += (q.head<2>() - Eigen::Vector2d(4, 1.35)).norm() < 0.3;
        return n;
    }
};

}  // namespace

TEST(NavGraph, ADoorOfTheWallsStageVouchesForANarrowContactOfTheRooms) {
    // The doorway is 0.7 m wide, open to the ceiling, beside the passage. For an agent of 0.4 m radius only the
    // passage is walkable. The rooms stage's contact through the doorway is 0.45 x 0.8 m (a walk's noisy jambs,
    // rays that crossed it at a slant): taken alone, a crack beside a jamb, and no link goes through it while
    // the passage joins the rooms. The walls stage has a door of 0.7 m there: then a door link passes it.
    const PartitionedRooms scene(true, 2.6, {{1, 1, 2, Eigen::Vector3d(4, 1.35, 1.2), 0.45, 0.8}, {2, 1, 2, Eigen::Vector3d(4, 3.4, 1.3), 1.2, 2.6}});
    FloorPlan fp;
    fp.floor_z = 0;
    WallSegment partition;
    partition.id = 1, partition.a = Eigen::Vector2d(4, 0), partition.b = Eigen::Vector2d(4, 2.8);
    fp.walls = {partition};
    fp.openings = {{1, 1.0, 1.7, true}};
    NavParams p;
    p.agent_radius_m = 0.4, p.lattice_m = 0, p.shortcut_max_m = 0;
    EXPECT_EQ(scene.door_links_at_the_doorway(p, nullptr), 0);
    const std::vector<FloorPlan> plans{fp};
    EXPECT_GT(scene.door_links_at_the_doorway(p, &plans), 0);
}

TEST(NavGraph, ADoorUnderALintelLowerThanTheHeadHasItsDoorLink) {
    // The 0.7 m doorway has a lintel from 1.6 m: lower than a person's head (1.9 m), its cells are objects on
    // the raster, and for an agent of 0.4 m radius only the passage is walkable. The rooms stage's door
    // (0.7 x 1.6 m) is one a person passes, stooping: a door link runs through it over the lintel's cells.
    const PartitionedRooms scene(true, 1.6, {{1, 1, 2, Eigen::Vector3d(4, 1.35, 0.8), 0.7, 1.6}, {2, 1, 2, Eigen::Vector3d(4, 3.4, 1.3), 1.2, 2.6}});
    NavParams p;
    p.agent_radius_m = 0.4, p.lattice_m = 0, p.shortcut_max_m = 0;
    EXPECT_GT(scene.door_links_at_the_doorway(p, nullptr), 0);
}

TEST(NavGraph, ACellNoRaySawAmidTheFloorIsAGapBetweenRaysNotAPillar) {
    // A corridor 7 m long and 2 m wide, its floor seen but for a 10 cm square at x 3.4-3.5, y 0.9-1.0 and a
    // block of 0.8 x 0.6 m at x 5-5.8, y 0.7-1.3; no ray of the rooms stage crossed either. The square is a
    // gap between the rays (one to each point): floor, walkable. The block, larger than
    // a few cells, stays what no ray saw, off the walkable area.
    PointCloud all = walled_corridor(7.0, 2.0, [](double) { return true; });
    auto in_square = [](double x, double y) { return x > 3.4 && x < 3.5 && y > 0.9 && y < 1.0; };
    auto in_block = [](double x, double y) { return x > 5.0 && x < 5.8 && y > 0.7 && y < 1.3; };
    PointCloud cloud;
    for (std::size_t i = 0; i < all.size(); ++i)
        if (!in_square(all.x[i], all.y[i]) && !in_block(all.x[i], all.y[i]))
            cloud.x.push_back(all.x[i]), cloud.y.push_back(all.y[i]), cloud.z.push_back(all.z[i]);
    const RoomSegmentation seg = occupancy_of(85, 30, [&](double cx, double cy, double cz, bool&) -> std::uint8_t {
        if (cz < 0) return 2;
        const bool inside = cx > 0.05 && cx < 6.95 && cy > 0.05 && cy < 1.95 && cz < 2.6;
        return inside && !in_square(cx, cy) && !in_block(cx, cy) ? 1 : 0;
    });
    NavParams p;
    p.lattice_m = 0, p.shortcut_max_m = 0;
    const NavGraph g = build_navgraph(cloud, {flat_storey()}, p, quiet(), {}, &seg);
    const NavRaster& R = g.rasters.at(0);
    auto walkable = [&](double x, double y) { return R.walkable.at(std::size_t(R.cell_at(x, y))) != 0; };
    EXPECT_TRUE(walkable(3.45, 0.95));
    EXPECT_TRUE(walkable(3.45, 1.2));
    EXPECT_EQ(R.rayless.at(std::size_t(R.cell_at(3.45, 0.95))), 0);
    EXPECT_FALSE(walkable(5.4, 1.0));
    EXPECT_EQ(R.rayless.at(std::size_t(R.cell_at(5.4, 1.0))), 1);
}
