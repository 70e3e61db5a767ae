// Taut links and sight-line shortcuts over the walkable raster. The skeleton follows the medial axis, so a
// route along it zig-zags across open rooms and bends with every pixel step; a person walks straight where
// the floor lets them. Both passes stay inside the walkable area (the agent's clearance holds).
#include "indoormap/navigation/navgraph.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace indoormap {

bool line_of_sight(const NavRaster& R, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* clearance) {
    const Eigen::Vector2d d = (b - a).head<2>();
    const int steps = std::max(1, int(std::ceil(3 * d.norm() / R.cell)));
    const bool with_clearance = clearance && R.clearance.size() == R.walkable.size();
    if (clearance) *clearance = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= steps; ++s) {
        const Eigen::Vector2d q = a.head<2>() + d * (double(s) / steps);
        const int x = int(std::floor((q.x() - R.origin.x()) / R.cell)), y = int(std::floor((q.y() - R.origin.y()) / R.cell));
        if (x < 0 || y < 0 || x >= R.w || y >= R.h) return false;
        const std::size_t k = std::size_t(y) * std::size_t(R.w) + std::size_t(x);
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
            NavLink l;
            l.id = int(g.links.size()) + 1;
            l.a = int(a);
            l.b = int(b);
            l.polyline = {na.position, g.nodes[b].position};
            l.length_m = e;
            l.clearance_m = clearance;
            l.via = "shortcut";
            g.links.push_back(l);
            boost::add_edge(a, b, e, G);
            // The distances from a with the new link, for the remaining candidates.
            boost::dijkstra_shortest_paths(G, a, boost::distance_map(dist.data()));
        }
    }
}

}  // namespace indoormap
