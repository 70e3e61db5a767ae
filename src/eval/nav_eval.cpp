#include "indoormap/eval/nav_eval.hpp"

#include "indoormap/core/distance_transform.hpp"
#include "indoormap/core/geometry2d.hpp"
#include "indoormap/core/grid_path.hpp"
#include "indoormap/eval/rooms_eval.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <unordered_map>

namespace indoormap {

namespace {

using Ring = std::vector<Eigen::Vector2d>;

// Inside a polygon given as rings (the outer one first, then holes).
bool in_polygon(const std::vector<Ring>& rings, const Eigen::Vector2d& p) {
    if (rings.empty() || !point_in_ring(rings[0], p)) return false;
    for (std::size_t h = 1; h < rings.size(); ++h)
        if (point_in_ring(rings[h], p)) return false;
    return true;
}

bool in_footprint(const Footprint& f, const Eigen::Vector2d& p) {
    for (const auto& poly : f.polygons)
        if (in_polygon(poly, p)) return true;
    return false;
}

// The truth's walkable area of one storey on a raster.
struct WalkRaster {
    int storey = 0;
    double floor_z = 0, cell = 0.05;
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();
    int w = 0, h = 0;
    std::vector<std::uint8_t> walk;
    Eigen::Vector2d centre(int x, int y) const { return origin + cell * Eigen::Vector2d(x + 0.5, y + 0.5); }
    bool at(int x, int y) const { return x >= 0 && y >= 0 && x < w && y < h && walk[std::size_t(y) * std::size_t(w) + std::size_t(x)]; }
};

std::vector<WalkRaster> truth_walkable(const nlohmann::json& truth, const std::vector<Footprint>& rooms, double radius, double cell) {
    std::map<int, int> first_storey;  // room -> the storey whose floor it has
    for (const auto& r : truth.at("rooms")) first_storey[r.at("id").get<int>()] = r.at("storeys").at(0).get<int>();
    std::vector<WalkRaster> out;
    for (const auto& st : truth.at("storeys")) {
        WalkRaster R;
        R.storey = st.at("index").get<int>();
        R.floor_z = st.at("floor_z").get<double>();
        R.cell = cell;
        std::vector<const Footprint*> floors;
        Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
        for (const auto& f : rooms)
            if (f.storey == R.storey && first_storey[f.id] == R.storey) {
                floors.push_back(&f);
                for (const auto& poly : f.polygons)
                    for (const auto& p : poly[0]) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
            }
        if (floors.empty()) continue;
        R.origin = lo - Eigen::Vector2d::Constant(2 * cell);
        R.w = int((hi.x() - R.origin.x()) / cell) + 3;
        R.h = int((hi.y() - R.origin.y()) / cell) + 3;
        std::vector<std::uint8_t> free(std::size_t(R.w) * std::size_t(R.h), 0);
        // Fill the cells whose centres lie in a polygon (outer ring, holes), or clear them.
        auto paint = [&](const std::vector<Ring>& rings, std::uint8_t v) {
            Eigen::Vector2d a(1e300, 1e300), b(-1e300, -1e300);
            for (const auto& p : rings[0]) a = a.cwiseMin(p), b = b.cwiseMax(p);
            const int x0 = std::max(0, int((a.x() - R.origin.x()) / cell)), x1 = std::min(R.w - 1, int((b.x() - R.origin.x()) / cell));
            const int y0 = std::max(0, int((a.y() - R.origin.y()) / cell)), y1 = std::min(R.h - 1, int((b.y() - R.origin.y()) / cell));
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x)
                    if (in_polygon(rings, R.centre(x, y))) free[std::size_t(y) * std::size_t(R.w) + std::size_t(x)] = v;
        };
        for (const Footprint* f : floors)
            for (const auto& poly : f->polygons) paint(poly, 1);
        // Open doors: the passage through the wall, the door's width by the wall's thickness and a cell.
        std::map<int, const nlohmann::json*> walls;
        for (const auto& wl : truth.at("walls")) walls[wl.at("id").get<int>()] = &wl;
        for (const auto& d : truth.at("doors")) {
            if (!d.value("open", true) || d.at("storey").get<int>() != R.storey || !walls.count(d.at("wall").get<int>())) continue;
            const auto& wl = *walls[d.at("wall").get<int>()];
            const Eigen::Vector2d a(wl.at("a")[0].get<double>(), wl.at("a")[1].get<double>());
            const Eigen::Vector2d b(wl.at("b")[0].get<double>(), wl.at("b")[1].get<double>());
            const Eigen::Vector2d u = (b - a).normalized(), n(-u.y(), u.x());
            const Eigen::Vector2d c(d.at("centre")[0].get<double>(), d.at("centre")[1].get<double>());
            const double hw = d.at("width").get<double>() / 2, ht = wl.at("thickness_m").get<double>() / 2 + 2 * cell;
            paint({{c - hw * u - ht * n, c + hw * u - ht * n, c + hw * u + ht * n, c - hw * u + ht * n}}, 1);
        }
        if (truth.contains("obstacles"))
            for (const auto& o : truth.at("obstacles"))
                if (o.at("storey").get<int>() == R.storey) paint({ring_from_json(o.at("polygon"))}, 0);
        for (const auto& s : truth.at("stairs"))
            if (s.at("storeys")[0].get<int>() == R.storey || s.at("storeys")[1].get<int>() == R.storey) paint({ring_from_json(s.at("footprint"))}, 0);
        // Where the agent's circle fits: the exact distance to the nearest non-free cell.
        std::vector<float> d2(free.size());
        for (std::size_t i = 0; i < free.size(); ++i) d2[i] = free[i] ? 1e20f : 0.0f;
        squared_edt_2d(d2.data(), std::size_t(R.w), std::size_t(R.h));
        R.walk.resize(free.size());
        const double r_cells = radius / cell;
        for (std::size_t i = 0; i < free.size(); ++i) R.walk[i] = free[i] && double(d2[i]) >= r_cells * r_cells;
        out.push_back(std::move(R));
    }
    return out;
}

// Geodesic distance on the raster [m] (grid_shortest_path: within ~1 % of the any-angle optimum). -1: not joined.
double geodesic(const WalkRaster& R, int sx, int sy, int gx, int gy) {
    const double cells = grid_shortest_path(R.walk, R.w, R.h, {sx, sy}, {gx, gy});
    return cells < 0 ? -1 : cells * R.cell;
}

// Truth room of a floor position on a storey (0 = none: a doorway, a wall's thickness, outside).
int truth_room_at(const std::vector<Footprint>& rooms, const Eigen::Vector3d& p, int storey) {
    for (const auto& f : rooms)
        if (f.storey == storey && in_footprint(f, p.head<2>())) return f.id;
    return 0;
}

// The pairs of truth rooms the graph joins: along each link, the transitions between truth rooms; a node outside
// every room (in a doorway), or a run of such nodes linked outside every room, joins the rooms its links lead
// into. Meanwhile m gets the clearance figures and the count of marked links.
std::set<std::pair<int, int>> joined_rooms(const NavGraph& g, const std::vector<Footprint>& rooms, double agent_radius_m, NavMetrics& m) {
    std::set<std::pair<int, int>> found;
    auto add_pair = [&](int a, int b) {
        if (a > 0 && b > 0 && a != b) found.insert({std::min(a, b), std::max(a, b)});
    };
    std::vector<int> node_room(g.nodes.size());
    for (std::size_t i = 0; i < g.nodes.size(); ++i) node_room[i] = truth_room_at(rooms, g.nodes[i].position, g.nodes[i].storey);
    // Along each link: transitions between truth rooms; per end, the first room met going away from the node.
    std::vector<std::vector<int>> first_room_at(g.nodes.size());
    std::vector<char> outside_rooms;  // per link: it runs outside every room, from end to end
    m.min_clearance_m = std::numeric_limits<double>::infinity();
    for (const auto& l : g.links) {
        const int storey = g.nodes[std::size_t(l.a)].storey;
        std::vector<int> seq;
        // Every 0.1 m along the polyline (its vertices can be metres apart).
        for (std::size_t k = 0; k < l.polyline.size(); ++k) {
            seq.push_back(truth_room_at(rooms, l.polyline[k], storey));
            if (k + 1 == l.polyline.size()) break;
            const Eigen::Vector3d a = l.polyline[k], b = l.polyline[k + 1];
            const int steps = int((b - a).head<2>().norm() / 0.1);
            for (int s = 1; s < steps; ++s) seq.push_back(truth_room_at(rooms, a + (b - a) * (double(s) / steps), storey));
        }
        seq.push_back(node_room[std::size_t(l.b)]);
        seq.insert(seq.begin(), node_room[std::size_t(l.a)]);
        int last = 0;
        for (int r : seq)
            if (r > 0) {
                add_pair(last, r);
                last = r;
            }
        auto first_nonzero = [](auto begin, auto end) {
            for (auto it = begin; it != end; ++it)
                if (*it > 0) return *it;
            return 0;
        };
        const int from_a = first_nonzero(seq.begin(), seq.end());
        outside_rooms.push_back(from_a == 0);
        first_room_at[std::size_t(l.a)].push_back(from_a);
        first_room_at[std::size_t(l.b)].push_back(first_nonzero(seq.rbegin(), seq.rend()));
        if (l.via.empty() || l.via == "shortcut" || l.via == "lattice") {
            m.min_clearance_m = std::min(m.min_clearance_m, l.clearance_m);
            m.links_below_radius += l.clearance_m < agent_radius_m - 1e-6;
        } else {
            ++m.marked_links;
        }
    }
    if (!std::isfinite(m.min_clearance_m)) m.min_clearance_m = 0;
    // A node outside every room (in a doorway) joins the rooms its links lead into; nodes outside every room
    // linked to one another outside every room (a door node, and one on a divider of the truth just beyond
    // the door) join them as one.
    std::vector<std::size_t> root(g.nodes.size());
    for (std::size_t i = 0; i < root.size(); ++i) root[i] = i;
    auto find = [&](std::size_t i) {
        while (root[i] != i) i = root[i] = root[root[i]];
        return i;
    };
    for (std::size_t k = 0; k < g.links.size(); ++k)
        if (outside_rooms[k]) root[find(std::size_t(g.links[k].a))] = find(std::size_t(g.links[k].b));
    std::map<std::size_t, std::set<int>> led_into;
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (node_room[i] == 0)
            for (int a : first_room_at[i]) led_into[find(i)].insert(a);
    for (const auto& [r, rooms_led] : led_into)
        for (int a : rooms_led)
            for (int b : rooms_led) add_pair(a, b);
    return found;
}

// The room pairs found against the truth's connectivity (open and closed doors): counts, precision, recall,
// and the false and missed pairs, into m.
void score_pairs(const nlohmann::json& truth, const std::set<std::pair<int, int>>& found, NavMetrics& m) {
    std::set<std::pair<int, int>> open, closed;
    for (const auto& c : truth.at("connectivity")) {
        const int a = c.at("rooms")[0].get<int>(), b = c.at("rooms")[1].get<int>();
        const std::pair<int, int> p{std::min(a, b), std::max(a, b)};
        if (c.value("open", true)) open.insert(p);
        else closed.insert(p);
    }
    for (const auto& p : open) closed.erase(p);  // two rooms joined by an open and a closed door are joined
    m.truth_pairs = open.size();
    m.closed_pairs = closed.size();
    for (const auto& p : found) {
        if (open.count(p)) ++m.matched_pairs;
        else if (closed.count(p)) ++m.closed_joined;
        else {
            ++m.found_pairs;  // counted below as a false pair
            m.false_pairs.push_back(p);
        }
    }
    for (const auto& p : open)
        if (!found.count(p)) m.missed_pairs.push_back(p);
    const std::size_t false_pairs = m.found_pairs;
    m.found_pairs = found.size();
    m.precision = m.found_pairs ? double(m.found_pairs - false_pairs) / double(m.found_pairs) : 0.0;
    m.recall = m.truth_pairs ? double(m.matched_pairs) / double(m.truth_pairs) : 1.0;
}

// The 1 m bucket of plan position (x, y).
std::int64_t bucket_key(double x, double y) { return (std::int64_t(std::floor(x)) << 32) ^ (std::int64_t(std::floor(y)) & 0xffffffff); }

// Coverage: the share of the cells of the truth walkable rasters with a graph point (a link's vertex, or a point
// every 0.25 m along its straight stretches) within 1 m.
double coverage(const NavGraph& g, const std::vector<WalkRaster>& walk) {
    std::map<int, std::unordered_map<std::int64_t, std::vector<Eigen::Vector2d>>> grid;  // storey -> 1 m buckets
    for (const auto& l : g.links) {
        auto& G = grid[g.nodes[std::size_t(l.a)].storey];
        for (std::size_t k = 0; k < l.polyline.size(); ++k) {
            G[bucket_key(l.polyline[k].x(), l.polyline[k].y())].push_back(l.polyline[k].head<2>());
            if (k + 1 < l.polyline.size()) {  // straight stretches are filled in every 0.25 m
                const Eigen::Vector2d a = l.polyline[k].head<2>(), b = l.polyline[k + 1].head<2>();
                const int steps = int((b - a).norm() / 0.25);
                for (int s = 1; s <= steps; ++s) {
                    const Eigen::Vector2d q = a + (b - a) * (double(s) / (steps + 1));
                    G[bucket_key(q.x(), q.y())].push_back(q);
                }
            }
        }
    }
    std::size_t samples = 0, covered = 0;
    for (const auto& R : walk) {
        const auto git = grid.find(R.storey);
        for (int y = 0; y < R.h; ++y)
            for (int x = 0; x < R.w; ++x) {
                if (!R.at(x, y)) continue;
                ++samples;
                if (git == grid.end()) continue;
                const Eigen::Vector2d p = R.centre(x, y);
                bool hit = false;
                for (int dy = -1; dy <= 1 && !hit; ++dy)
                    for (int dx = -1; dx <= 1 && !hit; ++dx) {
                        const auto it = git->second.find(bucket_key(p.x() + dx, p.y() + dy));
                        if (it == git->second.end()) continue;
                        for (const auto& q : it->second)
                            if ((q - p).squaredNorm() <= 1.0) {
                                hit = true;
                                break;
                            }
                    }
                covered += hit;
            }
    }
    return samples ? double(covered) / double(samples) : 0.0;
}

// Route length against the geodesic optimum, for up to route_pairs random pairs (from seed) of walkable cells
// of one storey at least 2 m apart: the counts and the median ratio into m.
void score_routes(const NavGraph& g, const std::vector<WalkRaster>& walk, std::size_t route_pairs, std::uint64_t seed, NavMetrics& m) {
    std::mt19937_64 rng(seed);
    std::vector<double> ratios;
    std::vector<std::pair<const WalkRaster*, std::size_t>> cells;
    for (const auto& R : walk)
        for (std::size_t i = 0; i < R.walk.size(); ++i)
            if (R.walk[i]) cells.push_back({&R, i});
    for (std::size_t attempt = 0; attempt < 20 * route_pairs && ratios.size() < route_pairs && !cells.empty(); ++attempt) {
        const auto [R, a] = cells[std::uniform_int_distribution<std::size_t>(0, cells.size() - 1)(rng)];
        const auto [R2, b] = cells[std::uniform_int_distribution<std::size_t>(0, cells.size() - 1)(rng)];
        if (R != R2) continue;
        const int ax = int(a % std::size_t(R->w)), ay = int(a / std::size_t(R->w)), bx = int(b % std::size_t(R->w)), by = int(b / std::size_t(R->w));
        const Eigen::Vector2d pa = R->centre(ax, ay), pb = R->centre(bx, by);
        if ((pa - pb).norm() < 2.0) continue;
        const double opt = geodesic(*R, ax, ay, bx, by);
        if (opt <= 0) continue;  // not joined in the truth (a closed door)
        const Eigen::Vector3d from(pa.x(), pa.y(), R->floor_z), to(pb.x(), pb.y(), R->floor_z);
        const auto route = shortest_route(g, from, to);
        double len = std::numeric_limits<double>::infinity();
        if (route && !route->polyline.empty()) {
            len = (route->polyline.front() - from).head<2>().norm() + route->length_m + (route->polyline.back() - to).head<2>().norm();
            ++m.routed_pairs;
        }
        ratios.push_back(len / opt);
    }
    m.route_pairs = ratios.size();
    if (!ratios.empty()) {
        std::sort(ratios.begin(), ratios.end());
        m.median_route_ratio = ratios[ratios.size() / 2];
    }
}

// Stairs: does a link climb from the lower storey to the upper one at the stair (both its ends within
// 1.5 m of the stair's footprint in plan)? A link up through a double-height room elsewhere climbs no stair.
void score_stairs(const NavGraph& g, const nlohmann::json& truth, NavMetrics& m) {
    if (!truth.contains("stairs")) return;
    for (const auto& st : truth.at("stairs")) {
        const int lo = st.at("storeys")[0].get<int>(), hi = st.at("storeys")[1].get<int>();
        const auto ring = ring_from_json(st.at("footprint"));
        auto near = [&](const Eigen::Vector3d& p) { return distance_to_ring(ring, p.head<2>()) <= 1.5; };
        ++m.stairs;
        bool joined = false;
        for (const auto& l : g.links) {
            const auto &na = g.nodes[std::size_t(l.a)], &nb = g.nodes[std::size_t(l.b)];
            if (std::minmax(na.storey, nb.storey) != std::minmax(lo, hi)) continue;
            if (near(na.position) && near(nb.position)) joined = true;
        }
        m.stairs_joined += joined;
    }
}

}  // namespace

NavMetrics evaluate_navgraph(const NavGraph& g, const nlohmann::json& truth, double agent_radius_m, std::size_t route_pairs,
                             std::uint64_t seed) {
    NavMetrics m;
    m.nodes = g.nodes.size();
    m.links = g.links.size();
    const auto rooms = truth_rooms_from_json(truth);
    score_pairs(truth, joined_rooms(g, rooms, agent_radius_m, m), m);
    const auto walk = truth_walkable(truth, rooms, agent_radius_m, 0.05);
    m.coverage = coverage(g, walk);
    score_routes(g, walk, route_pairs, seed, m);
    score_stairs(g, truth, m);
    return m;
}

std::size_t links_crossing_plan(const NavGraph& graph, const std::vector<std::uint8_t>& occupied, int w, int h, double cell) {
    auto blocked = [&](const Eigen::Vector3d& p) {
        const long x = long(std::floor(p.x() / cell)), y = long(std::floor(p.y() / cell));
        return x >= 0 && y >= 0 && x < w && y < h && occupied[std::size_t(y) * std::size_t(w) + std::size_t(x)];
    };
    std::size_t crossing = 0;
    for (const auto& l : graph.links) {
        bool hit = false;
        for (std::size_t i = 0; i + 1 < l.polyline.size() && !hit; ++i) {
            const Eigen::Vector3d a = l.polyline[i], b = l.polyline[i + 1];
            const int steps = std::max(1, int(std::ceil((b - a).head<2>().norm() / (cell / 4))));
            for (int k = 0; k <= steps && !hit; ++k) hit = blocked(a + (b - a) * (double(k) / steps));
        }
        crossing += hit;
    }
    return crossing;
}

}  // namespace indoormap
