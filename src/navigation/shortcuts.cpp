// Taut links and sight-line shortcuts over the walkable raster. The skeleton follows the medial axis, so a
// route along it zig-zags across open rooms and bends with every pixel step; a person walks straight where
// the floor lets them. Both passes stay inside the walkable area (the agent's clearance holds).
#include "indoormap/core/distance_transform.hpp"
#include "indoormap/navigation/navgraph.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace indoormap {

namespace {
// A straight link between two nodes of a storey (its length in plan).
void add_straight_link(NavGraph& g, int a, int b, double clearance, const char* via) {
    NavLink l;
    l.id = int(g.links.size()) + 1;
    l.a = a;
    l.b = b;
    l.polyline = {g.nodes[std::size_t(a)].position, g.nodes[std::size_t(b)].position};
    l.length_m = (l.polyline[1] - l.polyline[0]).head<2>().norm();
    l.clearance_m = clearance;
    l.via = via;
    g.links.push_back(std::move(l));
}
}  // namespace

bool line_of_sight(const NavRaster& R, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* clearance) {
    const Eigen::Vector2d d = (b - a).head<2>();
    const int steps = std::max(1, int(std::ceil(3 * d.norm() / R.cell)));
    const bool with_clearance = clearance && R.clearance.size() == R.walkable.size();
    if (clearance) *clearance = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= steps; ++s) {
        const Eigen::Vector2d q = a.head<2>() + d * (double(s) / steps);
        const std::int64_t cell = R.cell_at(q.x(), q.y());
        if (cell < 0) return false;
        const std::size_t k = std::size_t(cell);
        if (!R.walkable[k]) return false;
        if (with_clearance) *clearance = std::min(*clearance, double(R.clearance[k]));
    }
    return true;
}

void straighten_links(NavGraph& g) {
    for (auto& l : g.links) {
        if (!l.via.empty() || l.polyline.size() < 3) continue;
        const NavRaster* R = g.raster(g.nodes[std::size_t(l.a)].storey);
        if (!R) continue;
        // String pulling: from each kept vertex, on to the farthest vertex it still sees.
        std::vector<Eigen::Vector3d> out{l.polyline.front()};
        double clearance = std::numeric_limits<double>::infinity();
        std::size_t i = 0;
        while (i + 1 < l.polyline.size()) {
            std::size_t best = i + 1;
            double best_c = 0, c = 0;
            line_of_sight(*R, l.polyline[i], l.polyline[best], &best_c);
            for (std::size_t j = i + 2; j < l.polyline.size(); ++j) {
                if (!line_of_sight(*R, l.polyline[i], l.polyline[j], &c)) break;
                best = j;
                best_c = c;
            }
            out.push_back(l.polyline[best]);
            clearance = std::min(clearance, best_c);
            i = best;
        }
        l.polyline = std::move(out);
        l.length_m = polyline_length(l.polyline);
        if (std::isfinite(clearance)) l.clearance_m = clearance;
    }
}

void add_shortcuts(NavGraph& g, double max_m, double min_saving) {
    if (!(max_m > 0) || g.nodes.size() < 2) return;
    using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                        boost::property<boost::edge_weight_t, double>>;
    const std::size_t n = g.nodes.size();
    Graph G(n);
    for (const auto& l : g.links) boost::add_edge(std::size_t(l.a), std::size_t(l.b), l.length_m, G);
    // Candidates: node pairs of a storey closer than max_m whose graph distance the straight line beats by
    // min_saving; nearest pairs first, and a pair is added only when the links added so far do not already
    // give it (graph distances are recomputed from each node with the shortcuts taken so far).
    std::vector<double> dist(n);
    for (std::size_t a = 0; a < n; ++a) {
        const NavNode& na = g.nodes[a];
        const NavRaster* R = g.raster(na.storey);
        if (!R) continue;
        boost::dijkstra_shortest_paths(G, a, boost::distance_map(dist.data()));
        std::vector<std::pair<double, std::size_t>> near;
        for (std::size_t b = a + 1; b < n; ++b) {
            const NavNode& nb = g.nodes[b];
            if (nb.storey != na.storey) continue;
            const double e = (nb.position - na.position).head<2>().norm();
            if (e > max_m || e < 1e-6) continue;
            if (e < (1 - min_saving) * dist[b]) near.push_back({e, b});
        }
        std::sort(near.begin(), near.end());
        for (const auto& [e, b] : near) {
            if (e >= (1 - min_saving) * dist[b]) continue;  // a shortcut added just now gives it
            double clearance = 0;
            if (!line_of_sight(*R, na.position, g.nodes[b].position, &clearance)) continue;
            add_straight_link(g, int(a), int(b), clearance, "shortcut");
            boost::add_edge(a, b, e, G);
            // The distances from a with the new link, for the remaining candidates.
            boost::dijkstra_shortest_paths(G, a, boost::distance_map(dist.data()));
        }
    }
}

void link_door_nodes(NavGraph& g, double reach_m) {
    std::set<std::pair<int, int>> linked;
    for (const auto& l : g.links) linked.insert(std::minmax(l.a, l.b));
    const std::size_t n = g.nodes.size();
    for (std::size_t a = 0; a < n; ++a) {
        if (g.nodes[a].kind != "door") continue;
        const NavRaster* R = g.raster(g.nodes[a].storey);
        if (!R || R->walkable.size() != std::size_t(R->w) * std::size_t(R->h)) continue;
        for (std::size_t b = 0; b < n; ++b) {
            if (b == a || g.nodes[b].storey != g.nodes[a].storey || linked.count(std::minmax(int(a), int(b)))) continue;
            if ((g.nodes[b].position - g.nodes[a].position).head<2>().norm() > reach_m) continue;
            double clearance = 0;
            if (!line_of_sight(*R, g.nodes[a].position, g.nodes[b].position, &clearance)) continue;
            add_straight_link(g, int(a), int(b), clearance, "lattice");
            linked.insert(std::minmax(int(a), int(b)));
        }
    }
}

void add_lattice(NavGraph& g, double spacing_m) {
    if (!(spacing_m > 0)) return;
    const double reach = 2.3 * spacing_m;
    for (const NavRaster& R : g.rasters) {
        if (R.walkable.size() != std::size_t(R.w) * std::size_t(R.h)) continue;
        // The storey's nodes so far, and a bucket grid of `reach` cells over them and the new ones.
        std::vector<int> on_storey;
        double z = 0;
        for (std::size_t i = 0; i < g.nodes.size(); ++i)
            if (g.nodes[i].storey == R.storey) on_storey.push_back(int(i)), z = g.nodes[i].position.z();
        if (on_storey.empty()) continue;
        auto key = [&](const Eigen::Vector3d& q) {
            return std::pair{int(std::floor((q.x() - R.origin.x()) / reach)), int(std::floor((q.y() - R.origin.y()) / reach))};
        };
        std::map<std::pair<int, int>, std::vector<int>> bucket;
        for (int i : on_storey) bucket[key(g.nodes[std::size_t(i)].position)].push_back(i);
        auto near = [&](const Eigen::Vector3d& q, double r) {
            std::vector<int> out;
            const auto [kx, ky] = key(q);
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const auto it = bucket.find({kx + dx, ky + dy});
                    if (it == bucket.end()) continue;
                    for (int j : it->second)
                        if ((g.nodes[std::size_t(j)].position - q).head<2>().norm() <= r) out.push_back(j);
                }
            return out;
        };
        std::vector<int> added;
        auto add_node = [&](const Eigen::Vector3d& q, const char* kind) {
            NavNode nd;
            nd.id = int(g.nodes.size()) + 1;
            nd.storey = R.storey;
            nd.position = q;
            nd.kind = kind;
            bucket[key(q)].push_back(int(g.nodes.size()));
            added.push_back(int(g.nodes.size()));
            g.nodes.push_back(nd);
        };
        auto walk = [&](int x, int y) { return x >= 0 && y >= 0 && x < R.w && y < R.h && R.walkable[std::size_t(y) * std::size_t(R.w) + std::size_t(x)]; };
        auto centre = [&](int x, int y) { return R.cell_centre(std::int64_t(y) * R.w + x, z); };
        // Corners: where the walkable area wraps round an obstacle's corner (a wall's end at a door, a table's
        // corner), shortest ways bend; a boundary cell is one when walkable cells fill >= 62 % of the disk of
        // 0.25 m round it (a straight edge fills half, a room's corner a quarter), the fullest within 0.5 m.
        {
            const int rad = std::max(2, int(std::lround(0.25 / R.cell)));
            std::vector<std::pair<double, std::size_t>> cand;
            for (int y = 0; y < R.h; ++y)
                for (int x = 0; x < R.w; ++x) {
                    if (!walk(x, y) || (walk(x - 1, y) && walk(x + 1, y) && walk(x, y - 1) && walk(x, y + 1))) continue;
                    int in = 0, all = 0;
                    for (int dy = -rad; dy <= rad; ++dy)
                        for (int dx = -rad; dx <= rad; ++dx)
                            if (dx * dx + dy * dy <= rad * rad) ++all, in += walk(x + dx, y + dy);
                    const double share = double(in) / double(all);
                    if (share >= 0.62) cand.push_back({-share, std::size_t(y) * std::size_t(R.w) + std::size_t(x)});
                }
            std::sort(cand.begin(), cand.end());
            for (const auto& [share, k] : cand) {
                const Eigen::Vector3d q = R.cell_centre(std::int64_t(k), z);
                if (!near(q, 0.5).empty()) continue;
                add_node(q, "corner");
            }
        }
        // Lattice points on walkable cells, not within half a spacing of a node already there.
        const int step = std::max(1, int(std::lround(spacing_m / R.cell)));
        for (int y = step / 2; y < R.h; y += step)
            for (int x = step / 2; x < R.w; x += step) {
                if (!walk(x, y)) continue;
                const Eigen::Vector3d q = centre(x, y);
                if (!near(q, 0.5 * spacing_m).empty()) continue;
                add_node(q, "lattice");
            }
        // The graph's reach: a walkable cell further than 0.6 spacings (0.9 m) from every link and node so far
        // (an exact distance transform over the rasterised graph) gets a lattice node, the furthest first
        // and none within that distance of another — the end of a narrow room beyond the skeleton's last
        // node and between the lattice's points, so that one joins the graph from anywhere on the floor.
        {
            const double cover = 0.6 * spacing_m;
            const std::size_t n = std::size_t(R.w) * std::size_t(R.h);
            std::vector<float> d2(n, 1e20f);
            auto mark = [&](const Eigen::Vector3d& q) {
                if (const std::int64_t cell = R.cell_at(q); cell >= 0) d2[std::size_t(cell)] = 0;
            };
            for (const auto& l : g.links) {
                if (g.nodes[std::size_t(l.a)].storey != R.storey || g.nodes[std::size_t(l.b)].storey != R.storey) continue;
                for (std::size_t k = 0; k + 1 < l.polyline.size(); ++k) {
                    const Eigen::Vector3d a = l.polyline[k], b = l.polyline[k + 1];
                    const int steps = std::max(1, int(std::ceil(2 * (b - a).head<2>().norm() / R.cell)));
                    for (int t = 0; t <= steps; ++t) mark(a + (b - a) * (double(t) / steps));
                }
            }
            for (int i : on_storey) mark(g.nodes[std::size_t(i)].position);
            for (int i : added) mark(g.nodes[std::size_t(i)].position);
            squared_edt_2d(d2.data(), std::size_t(R.w), std::size_t(R.h));
            const double cover_cells2 = (cover / R.cell) * (cover / R.cell);
            std::vector<std::pair<float, std::size_t>> far;
            for (std::size_t k = 0; k < n; ++k)
                if (R.walkable[k] && double(d2[k]) > cover_cells2) far.push_back({-d2[k], k});
            std::sort(far.begin(), far.end());
            for (const auto& [d, k] : far) {
                const Eigen::Vector3d q = R.cell_centre(std::int64_t(k), z);
                if (!near(q, cover).empty()) continue;
                add_node(q, "lattice");
            }
        }
        // Each lattice node to every node within reach that it sees (a pair once: lattice pairs from the
        // lower index).
        for (int a : added)
            for (int b : near(g.nodes[std::size_t(a)].position, reach)) {
                if (b == a || (g.nodes[std::size_t(b)].open_floor() && b < a)) continue;
                double clearance = 0;
                if (line_of_sight(R, g.nodes[std::size_t(a)].position, g.nodes[std::size_t(b)].position, &clearance))
                    add_straight_link(g, a, b, clearance, "lattice");
            }
    }
    // A lattice node that sees nothing is dropped; the others get their degree.
    std::vector<int> degree(g.nodes.size(), 0);
    for (const auto& l : g.links) ++degree[std::size_t(l.a)], ++degree[std::size_t(l.b)];
    std::vector<int> new_id(g.nodes.size(), -1);
    std::vector<NavNode> nodes;
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (!g.nodes[i].open_floor() || degree[i] > 0) {
            new_id[i] = int(nodes.size());
            nodes.push_back(g.nodes[i]);
            nodes.back().id = int(nodes.size());
            if (nodes.back().open_floor()) nodes.back().degree = degree[i];
        }
    for (auto& l : g.links) l.a = new_id[std::size_t(l.a)], l.b = new_id[std::size_t(l.b)];
    g.nodes = std::move(nodes);
}

}  // namespace indoormap
