#include "indoormap/eval/nav_eval.hpp"

#include "indoormap/core/geometry2d.hpp"
#include "indoormap/eval/rooms_eval.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

namespace indoormap {

namespace {

using Ring = std::vector<Eigen::Vector2d>;

bool in_footprint(const Footprint& f, const Eigen::Vector2d& p) {
    for (const auto& poly : f.polygons) {
        if (poly.empty() || !point_in_ring(poly[0], p)) continue;
        bool hole = false;
        for (std::size_t h = 1; h < poly.size() && !hole; ++h) hole = point_in_ring(poly[h], p);
        if (!hole) return true;
    }
    return false;
}

}  // namespace

NavMetrics evaluate_navgraph(const NavGraph& g, const nlohmann::json& truth, double agent_radius_m) {
    NavMetrics m;
    m.nodes = g.nodes.size();
    m.links = g.links.size();
    const auto rooms = truth_rooms_from_json(truth);
    // Truth room of a floor position on a storey (0 = none: a doorway, a wall's thickness, outside).
    auto room_of = [&](const Eigen::Vector3d& p, int storey) {
        for (const auto& f : rooms)
            if (f.storey == storey && in_footprint(f, p.head<2>())) return f.id;
        return 0;
    };
    std::set<std::pair<int, int>> found;
    auto add_pair = [&](int a, int b) {
        if (a > 0 && b > 0 && a != b) found.insert({std::min(a, b), std::max(a, b)});
    };
    std::vector<int> node_room(g.nodes.size());
    for (std::size_t i = 0; i < g.nodes.size(); ++i) node_room[i] = room_of(g.nodes[i].position, g.nodes[i].storey);
    // Along each link: transitions between truth rooms; per end, the first room met going away from the node.
    std::vector<std::vector<int>> first_room_at(g.nodes.size());
    m.min_clearance_m = std::numeric_limits<double>::infinity();
    for (const auto& l : g.links) {
        const int storey = g.nodes[std::size_t(l.a)].storey;
        std::vector<int> seq;
        for (std::size_t k = 0; k < l.polyline.size(); k += 2) seq.push_back(room_of(l.polyline[k], storey));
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
        first_room_at[std::size_t(l.a)].push_back(first_nonzero(seq.begin(), seq.end()));
        first_room_at[std::size_t(l.b)].push_back(first_nonzero(seq.rbegin(), seq.rend()));
        if (l.via.empty()) {
            m.min_clearance_m = std::min(m.min_clearance_m, l.clearance_m);
            m.links_below_radius += l.clearance_m < agent_radius_m - 1e-6;
        } else {
            ++m.marked_links;
        }
    }
    if (!std::isfinite(m.min_clearance_m)) m.min_clearance_m = 0;
    // A node outside every room (in a doorway) joins the rooms its links lead into.
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (node_room[i] == 0)
            for (int a : first_room_at[i])
                for (int b : first_room_at[i]) add_pair(a, b);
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
    // Coverage: truth floor sampled every 0.1 m; a sample is covered with a graph point within 1 m.
    std::map<int, std::unordered_map<std::int64_t, std::vector<Eigen::Vector2d>>> grid;  // storey -> 1 m buckets
    auto key = [](double x, double y) { return (std::int64_t(std::floor(x)) << 32) ^ (std::int64_t(std::floor(y)) & 0xffffffff); };
    for (const auto& l : g.links) {
        auto& G = grid[g.nodes[std::size_t(l.a)].storey];
        for (std::size_t k = 0; k < l.polyline.size(); ++k) {
            G[key(l.polyline[k].x(), l.polyline[k].y())].push_back(l.polyline[k].head<2>());
            if (k + 1 < l.polyline.size()) {  // straight stretches are filled in every 0.25 m
                const Eigen::Vector2d a = l.polyline[k].head<2>(), b = l.polyline[k + 1].head<2>();
                const int steps = int((b - a).norm() / 0.25);
                for (int s = 1; s <= steps; ++s) {
                    const Eigen::Vector2d q = a + (b - a) * (double(s) / (steps + 1));
                    G[key(q.x(), q.y())].push_back(q);
                }
            }
        }
    }
    std::size_t samples = 0, covered = 0;
    for (const auto& f : rooms) {
        double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
        for (const auto& poly : f.polygons)
            for (const auto& p : poly[0]) x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
        const auto git = grid.find(f.storey);
        for (double y = std::floor(y0 * 10) / 10 + 0.05; y < y1; y += 0.1)
            for (double x = std::floor(x0 * 10) / 10 + 0.05; x < x1; x += 0.1) {
                const Eigen::Vector2d p(x, y);
                if (!in_footprint(f, p)) continue;
                ++samples;
                if (git == grid.end()) continue;
                bool hit = false;
                for (int dy = -1; dy <= 1 && !hit; ++dy)
                    for (int dx = -1; dx <= 1 && !hit; ++dx) {
                        const auto it = git->second.find(key(x + dx, y + dy));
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
    m.coverage = samples ? double(covered) / double(samples) : 0.0;
    // Stairs: is there a path from the lower storey's nodes to the upper storey's?
    const auto component = node_components(g);
    if (truth.contains("stairs"))
        for (const auto& st : truth.at("stairs")) {
            const int lo = st.at("storeys")[0].get<int>(), hi = st.at("storeys")[1].get<int>();
            ++m.stairs;
            std::set<int> below;
            for (std::size_t i = 0; i < g.nodes.size(); ++i)
                if (g.nodes[i].storey == lo) below.insert(component[i]);
            bool joined = false;
            for (std::size_t i = 0; i < g.nodes.size() && !joined; ++i) joined = g.nodes[i].storey == hi && below.count(component[i]);
            m.stairs_joined += joined;
        }
    return m;
}

}  // namespace indoormap
