// Routes on the navigation graph: Dijkstra (Boost.Graph) and Yen's k shortest loop-free paths, for an agent
// profile that rules out links too narrow or too steep for it.
#include "indoormap/core/grid_path.hpp"
#include "indoormap/navigation/navgraph.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>

#include <algorithm>
#include <limits>
#include <map>
#include <set>

namespace indoormap {

namespace {

constexpr double kBlocked = 1e30;

using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                    boost::property<boost::edge_index_t, std::size_t>>;
using Edge = boost::graph_traits<Graph>::edge_descriptor;

struct Path {
    std::vector<int> nodes, links;  // indices; nodes.size() == links.size() + 1
    double cost = 0;
};

bool usable(const NavLink& l, const AgentProfile& agent) { return l.clearance_m + 1e-9 >= agent.radius_m && l.step_m <= agent.max_step_m; }

class Router {
public:
    Router(const NavGraph& g, const AgentProfile& agent) : g_(g), G_(g.nodes.size()), base_(g.links.size()) {
        for (std::size_t i = 0; i < g.links.size(); ++i) {
            const auto& l = g.links[i];
            boost::add_edge(std::size_t(l.a), std::size_t(l.b), i, G_);
            base_[i] = usable(l, agent) ? l.length_m : kBlocked;
        }
    }
    const std::vector<double>& base() const { return base_; }
    std::optional<Path> shortest(int s, int t, const std::vector<double>& w) const {
        const std::size_t n = g_.nodes.size();
        std::vector<double> dist(n);
        std::vector<Edge> pred(n);
        std::vector<std::uint8_t> reached(n, 0);
        auto index = boost::get(boost::edge_index, G_);
        boost::dijkstra_shortest_paths(
            G_, std::size_t(s),
            boost::weight_map(boost::make_iterator_property_map(w.begin(), index))
                .distance_map(dist.data())
                .visitor(boost::make_dijkstra_visitor(
                    boost::record_edge_predecessors(boost::make_iterator_property_map(pred.begin(), boost::get(boost::vertex_index, G_)),
                                                    boost::on_edge_relaxed()))));
        if (dist[std::size_t(t)] >= kBlocked / 2) return std::nullopt;
        Path p;
        p.cost = dist[std::size_t(t)];
        for (std::size_t v = std::size_t(t); v != std::size_t(s);) {
            const Edge e = pred[v];
            p.links.push_back(int(index[e]));
            p.nodes.push_back(int(v));
            v = boost::source(e, G_) == v ? boost::target(e, G_) : boost::source(e, G_);
        }
        p.nodes.push_back(s);
        std::reverse(p.nodes.begin(), p.nodes.end());
        std::reverse(p.links.begin(), p.links.end());
        return p;
    }
    void block_node(std::vector<double>& w, int v) const {
        for (auto [e, end] = boost::out_edges(std::size_t(v), G_); e != end; ++e) w[boost::get(boost::edge_index, G_, *e)] = kBlocked;
    }

private:
    const NavGraph& g_;
    Graph G_;
    std::vector<double> base_;
};

// Where a point joins the graph: a point of a usable link, or its node when that is the link's end.
struct Snap {
    int link = -1, node = -1;
    std::size_t seg = 0;  // polyline segment
    double t = 0;         // along it
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    double cost = std::numeric_limits<double>::infinity();
};

// Whether q is in sight of v, a point of the graph, at distance dist: the line from v crosses walkable cells
// only but for its last 0.6 m (q may stand closer to a wall or a table than the agent's radius, off the
// walkable area).
bool in_sight(const NavRaster& R, const Eigen::Vector3d& v, const Eigen::Vector3d& q, double dist) {
    return dist <= 0.6 || line_of_sight(R, v, q + (v - q) * (0.6 / dist));
}

// Per connected part of the graph (component id -> best), the usable link point nearest to q; a point out
// of q's sight across the walkable area (when the storey's raster is known) costs 1 km more, so links in
// sight win and a link behind a wall is taken only when nothing is in sight.
std::map<int, Snap> snaps(const NavGraph& g, const std::vector<int>& component, const Eigen::Vector3d& q, const AgentProfile& agent) {
    std::map<int, Snap> best;
    for (std::size_t i = 0; i < g.links.size(); ++i) {
        const NavLink& l = g.links[i];
        if (!usable(l, agent) || l.polyline.empty()) continue;
        const PolylinePoint p = nearest_on_polyline(l.polyline, q, false);
        Snap s{int(i), -1, p.seg, p.t, p.at, p.distance};
        Snap& b = best[component[std::size_t(l.a)]];
        if (s.cost >= b.cost) continue;  // the sight penalty only adds
        if (const NavRaster* R = g.raster(g.nodes[std::size_t(l.a)].storey); R && !in_sight(*R, s.at, q, s.cost)) s.cost += 1000;
        if (s.cost < b.cost) b = s;
    }
    for (auto& [c, s] : best) {
        const NavLink& l = g.links[std::size_t(s.link)];
        if (s.seg == 0 && s.t <= 1e-9) s.node = l.a;
        else if (s.seg + 2 >= l.polyline.size() && s.t >= 1 - 1e-9) s.node = l.b;
        if (s.node >= 0) s.at = g.nodes[std::size_t(s.node)].position;
    }
    return best;
}

// The join as a node of aug: its node, or a new node (id -1: not a node of the stored graph) splitting the
// link.
int split_at(NavGraph& g, const Snap& s) {
    if (s.node >= 0) return s.node;
    NavNode n;
    n.id = -1;
    n.storey = g.nodes[std::size_t(g.links[std::size_t(s.link)].a)].storey;
    n.degree = 2;
    n.room = g.nodes[std::size_t(g.links[std::size_t(s.link)].a)].room;
    return split_link(g, std::size_t(s.link), s.seg, s.at, n);
}

// The graph's floor heights, each with its storey (the nodes' heights).
std::map<double, int> floor_heights(const NavGraph& g) {
    std::map<double, int> storey_at;
    for (const auto& n : g.nodes) storey_at.emplace(n.position.z(), n.storey);
    return storey_at;
}

// The raster of the storey whose floor lies within 0.5 m of height z (nullptr: none).
const NavRaster* raster_at(const NavGraph& g, const std::map<double, int>& storey_at, double z) {
    const NavRaster* best = nullptr;
    double best_d = 0.5;
    for (const auto& [f, st] : storey_at)
        if (std::abs(f - z) < best_d)
            if (const NavRaster* R = g.raster(st)) best = R, best_d = std::abs(f - z);
    return best;
}

double plan_length(const std::vector<Eigen::Vector3d>& pl, std::size_t first, std::size_t last) {
    double s = 0;
    for (std::size_t k = first; k < last; ++k) s += (pl[k + 1] - pl[k]).head<2>().norm();
    return s;
}

// The route's way over each floor it crosses, re-found on the storey's walkable raster within `band` of the
// graph's way (grid_shortest_path, cells with the agent's clearance): the skeleton's links meet at nodes that
// may lie a metre off the way a person takes from one door to the next, a detour that sight lines along the
// graph's way (pull_taut) cannot always cut, as a corner hides the next door. The band keeps the graph's
// choice of doors and corridors; where the raster does not join the way's ends within it (a closed door the
// graph links through), that floor's way stays as it was. The length drops by what the new way saves.
void refine_on_raster(const NavGraph& g, Route& r, double radius, double band) {
    const auto& pl = r.polyline;
    if (pl.size() < 3 || g.rasters.empty()) return;
    const auto storey_at = floor_heights(g);
    std::vector<Eigen::Vector3d> out;
    double saved = 0;
    for (std::size_t i = 0; i < pl.size();) {
        std::size_t j = i;
        while (j + 1 < pl.size() && std::abs(pl[j + 1].z() - pl[j].z()) < 0.5) ++j;
        // pl[i..j]: one floor's way.
        std::vector<Eigen::Vector3d> piece(pl.begin() + std::ptrdiff_t(i), pl.begin() + std::ptrdiff_t(j + 1));
        const NavRaster* R = raster_at(g, storey_at, pl[i].z());
        if (R && j > i) {
            const double c = R->cell;
            // The crop: the way's box and the band, clipped to the raster.
            int x0 = R->w, y0 = R->h, x1 = -1, y1 = -1;
            const int bc = int(std::ceil(band / c));
            for (const auto& p : piece) {
                const auto [x, y] = R->cell_xy(p);
                x0 = std::min(x0, x - bc), y0 = std::min(y0, y - bc), x1 = std::max(x1, x + bc), y1 = std::max(y1, y + bc);
            }
            x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, R->w - 1), y1 = std::min(y1, R->h - 1);
            const int cw = x1 - x0 + 1, ch = y1 - y0 + 1;
            if (cw > 0 && ch > 0) {
                std::vector<std::uint8_t> allowed(std::size_t(cw) * std::size_t(ch), 0);
                auto usable_cell = [&](int x, int y) {
                    const std::size_t k = std::size_t(y) * std::size_t(R->w) + std::size_t(x);
                    return R->walkable[k] && (R->clearance.size() != R->walkable.size() || double(R->clearance[k]) + 1e-9 >= radius);
                };
                for (std::size_t s = 0; s + 1 < piece.size(); ++s) {
                    const Eigen::Vector2d a = piece[s].head<2>(), b = piece[s + 1].head<2>();
                    const auto [ax, ay] = R->cell_xy(piece[s]);
                    const auto [bx, by] = R->cell_xy(piece[s + 1]);
                    for (int y = std::max(y0, std::min(ay, by) - bc); y <= std::min(y1, std::max(ay, by) + bc); ++y)
                        for (int x = std::max(x0, std::min(ax, bx) - bc); x <= std::min(x1, std::max(ax, bx) + bc); ++x) {
                            std::uint8_t& m = allowed[std::size_t(y - y0) * std::size_t(cw) + std::size_t(x - x0)];
                            if (m) continue;
                            const Eigen::Vector2d q = R->origin + c * Eigen::Vector2d(x + 0.5, y + 0.5);
                            const Eigen::Vector2d ab = b - a;
                            const double t = ab.squaredNorm() > 0 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
                            if ((a + t * ab - q).norm() <= band && usable_cell(x, y)) m = 1;
                        }
                }
                auto inside = [&](const Eigen::Vector3d& p) {
                    const auto [x, y] = R->cell_xy(p);
                    return x >= x0 && y >= y0 && x <= x1 && y <= y1 && allowed[std::size_t(y - y0) * std::size_t(cw) + std::size_t(x - x0)];
                };
                // The way's ends may stand off the walkable area (a point next to a wall): the raster way runs
                // from the first point along the way that is on it to the last one, the rest as it was.
                std::vector<Eigen::Vector3d> samples;
                std::vector<std::size_t> seg;  // the piece segment a sample lies on
                for (std::size_t s = 0; s + 1 < piece.size(); ++s) {
                    const int steps = std::max(1, int(std::ceil((piece[s + 1] - piece[s]).head<2>().norm() / (0.5 * c))));
                    for (int k = 0; k < steps; ++k) {
                        samples.push_back(piece[s] + (piece[s + 1] - piece[s]) * (double(k) / steps));
                        seg.push_back(s);
                    }
                }
                samples.push_back(piece.back());
                seg.push_back(piece.size() - 1);
                std::size_t first = 0, last = samples.size() - 1;
                while (first < samples.size() && !inside(samples[first])) ++first;
                while (last > first && !inside(samples[last])) --last;
                if (first < last) {
                    std::vector<std::pair<int, int>> way;
                    const auto [sx, sy] = R->cell_xy(samples[first]);
                    const auto [gx, gy] = R->cell_xy(samples[last]);
                    const double cells = grid_shortest_path(allowed, cw, ch, {sx - x0, sy - y0}, {gx - x0, gy - y0}, &way);
                    if (cells >= 0) {
                        std::vector<Eigen::Vector3d> np(piece.begin(), piece.begin() + std::ptrdiff_t(seg[first] + 1));
                        np.push_back(samples[first]);
                        for (std::size_t k = 1; k + 1 < way.size(); ++k)
                            np.push_back(R->cell_centre(std::int64_t(way[k].second + y0) * R->w + (way[k].first + x0), piece.front().z()));
                        np.push_back(samples[last]);
                        for (std::size_t k = seg[last] + 1; k < piece.size(); ++k) np.push_back(piece[k]);
                        const double new_len = plan_length(np, 0, np.size() - 1), cur = plan_length(piece, 0, piece.size() - 1);
                        if (new_len + 1e-9 < cur) {
                            saved += cur - new_len;
                            piece = std::move(np);
                        }
                    }
                }
            }
        }
        out.insert(out.end(), piece.begin(), piece.end());
        i = j + 1;
    }
    r.polyline = std::move(out);
    r.length_m = std::max(0.0, r.length_m - saved);
}

// The route's polyline pulled taut over the walkable raster of each storey it crosses. The polyline is
// sampled every 0.2 m; from each kept point the route runs straight on to the farthest later sample it sees
// (with the agent's clearance), looking on until 3 m of the way after the last one seen are out of sight —
// so a way that heads past a door's corner and comes back is cut at the corner. The graph's links follow
// the skeleton and meet at its nodes; a person walks straight across a room and cuts a door's corner. The
// length drops by what the straight runs save; a stair link (a change of floor height) is kept as it is.
void pull_taut(const NavGraph& g, Route& r, double radius) {
    if (r.polyline.size() < 3 || g.rasters.empty()) return;
    const auto storey_at = floor_heights(g);
    auto sees = [&](const NavRaster& R, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        double c = 0;
        return line_of_sight(R, a, b, &c) && c + 1e-9 >= radius;
    };
    // Samples, with their way along the route (plan) and whether the step to them stays on one floor.
    std::vector<Eigen::Vector3d> pts{r.polyline.front()};
    std::vector<double> along{0};
    std::vector<char> flat{0};
    for (std::size_t k = 1; k < r.polyline.size(); ++k) {
        const Eigen::Vector3d a = r.polyline[k - 1], b = r.polyline[k];
        const bool level = std::abs(b.z() - a.z()) < 0.5;
        const double len = (b - a).head<2>().norm();
        const int steps = level ? std::max(1, int(std::ceil(len / 0.2))) : 1;
        for (int s = 1; s <= steps; ++s) {
            pts.push_back(a + (b - a) * (double(s) / steps));
            along.push_back(along.back() + len / steps);
            flat.push_back(level);
        }
    }
    std::vector<Eigen::Vector3d> out{pts.front()};
    double saved = 0;
    std::size_t i = 0;
    while (i + 1 < pts.size()) {
        std::size_t best = i + 1;
        if (const NavRaster* R = flat[i + 1] ? raster_at(g, storey_at, pts[i].z()) : nullptr) {
            for (std::size_t j = i + 2; j < pts.size() && flat[j] && along[j] - along[best] <= 3.0; ++j)
                if (sees(*R, pts[i], pts[j])) best = j;
            saved += along[best] - along[i] - (pts[best] - pts[i]).head<2>().norm();
        }
        // Only the corners are kept: a sample in line with its neighbours adds nothing.
        if (out.size() >= 2 && best < pts.size() - 1) {
            const Eigen::Vector2d u = (pts[i] - out[out.size() - 2]).head<2>(), v = (pts[best] - pts[i]).head<2>();
            if (std::abs(u.x() * v.y() - u.y() * v.x()) < 1e-9 * (u.norm() * v.norm() + 1e-12) && u.dot(v) > 0) out.back() = pts[best];
            else out.push_back(pts[best]);
        } else {
            out.push_back(pts[best]);
        }
        i = best;
    }
    r.polyline = std::move(out);
    r.length_m = std::max(0.0, r.length_m - saved);
}

Route to_route(const NavGraph& g, const Path& p) {
    Route r;
    r.length_m = p.cost;
    for (int v : p.nodes) r.nodes.push_back(g.nodes[std::size_t(v)].id);
    for (std::size_t k = 0; k < p.links.size(); ++k) {
        const NavLink& l = g.links[std::size_t(p.links[k])];
        r.links.push_back(l.id);
        std::vector<Eigen::Vector3d> pl = l.polyline;
        if (l.a != p.nodes[k]) std::reverse(pl.begin(), pl.end());
        r.polyline.insert(r.polyline.end(), pl.begin() + (r.polyline.empty() ? 0 : 1), pl.end());
    }
    if (r.polyline.empty() && !p.nodes.empty()) r.polyline.push_back(g.nodes[std::size_t(p.nodes.front())].position);
    return r;
}

}  // namespace

std::vector<int> node_components(const NavGraph& g) {
    std::vector<int> parent(g.nodes.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = int(i);
    auto find = [&](int i) {
        while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
        return i;
    };
    for (const auto& l : g.links) parent[std::size_t(find(l.a))] = find(l.b);
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = find(int(i));
    return parent;
}

namespace {

std::vector<Route> yen(const NavGraph& g, const Eigen::Vector3d& from, const Eigen::Vector3d& to, std::size_t k, const AgentProfile& agent,
                       bool sight_joins) {
    if (g.nodes.empty() || k == 0) return {};
    // The two points join the graph where it passes nearest to them: the links there are split by a node.
    NavGraph aug;
    aug.nodes = g.nodes;
    aug.links = g.links;
    // Both points join the same connected part: the one where the two joins cost least together.
    // (Found on g, which has the rasters: aug's nodes and links are g's until the splits below.)
    const auto component = node_components(g);
    const auto from_snaps = snaps(g, component, from, agent), to_snaps = snaps(g, component, to, agent);
    const Snap *sf = nullptr, *st = nullptr;
    for (const auto& [c, f] : from_snaps)
        if (const auto it = to_snaps.find(c); it != to_snaps.end() && (!sf || f.cost + it->second.cost < sf->cost + st->cost))
            sf = &f, st = &it->second;
    if (!sf) return {};
    // Two joins on one link: the later one along it first, so the earlier one still lies on the link's
    // first part (split_at keeps the polyline up to the cut).
    const bool same = sf->node < 0 && st->node < 0 && sf->link == st->link;
    const bool from_later = sf->seg > st->seg || (sf->seg == st->seg && sf->t > st->t);
    int s, t;
    if (same && from_later) {
        s = split_at(aug, *sf);
        t = split_at(aug, *st);
    } else {
        t = split_at(aug, *st);
        s = split_at(aug, *sf);
    }
    // With the storey's raster, each point itself becomes a node (id -1), linked straight to its join and to
    // every usable node within 10 m that it sees, and to the other point when they see each other: the
    // route runs from the point to the node it is best to head for, not via the nearest link.
    if (const NavRaster* R = g.raster(g.nodes[std::size_t(g.links[std::size_t(sf->link)].a)].storey); R && sight_joins) {
        std::vector<std::uint8_t> has_usable(g.nodes.size(), 0);
        for (const auto& l : g.links)
            if (usable(l, agent)) has_usable[std::size_t(l.a)] = has_usable[std::size_t(l.b)] = 1;
        auto sees = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& v) { return in_sight(*R, v, p, (v - p).head<2>().norm()); };
        auto add = [&](int a, int b, const Eigen::Vector3d& pa, const Eigen::Vector3d& pb) {
            NavLink l;
            l.id = -1;
            l.a = a;
            l.b = b;
            l.polyline = {pa, pb};
            l.length_m = (pb - pa).norm();
            l.clearance_m = agent.radius_m;
            l.via = "join";
            aug.links.push_back(l);
        };
        auto point_node = [&](const Eigen::Vector3d& q, int join) {
            NavNode n;
            n.id = -1;
            n.storey = R->storey;
            n.position = q;
            aug.nodes.push_back(n);
            const int v = int(aug.nodes.size()) - 1;
            add(v, join, q, aug.nodes[std::size_t(join)].position);
            for (std::size_t i = 0; i < g.nodes.size(); ++i)
                if (has_usable[i] && int(i) != join && g.nodes[i].storey == R->storey && (g.nodes[i].position - q).head<2>().norm() <= 10.0 &&
                    std::abs(g.nodes[i].position.z() - q.z()) < 1.5 && sees(q, g.nodes[i].position))
                    add(v, int(i), q, g.nodes[i].position);
            return v;
        };
        const int ps = point_node(from, s), pt = point_node(to, t);
        if (sees(from, to) && sees(to, from)) add(ps, pt, from, to);
        s = ps;
        t = pt;
    }
    const Router router(aug, agent);
    if (s == t) return {to_route(aug, Path{{s}, {}, 0})};
    std::vector<Path> A;
    if (auto p = router.shortest(s, t, router.base())) A.push_back(*p);
    else return {};
    // Candidates ordered by cost, then by link sequence (deterministic ties).
    auto less = [](const Path& a, const Path& b) { return a.cost != b.cost ? a.cost < b.cost : a.links < b.links; };
    std::set<Path, decltype(less)> B(less);
    std::set<std::vector<int>> seen{A.front().links};
    while (A.size() < k) {
        const Path prev = A.back();
        for (std::size_t i = 0; i < prev.links.size(); ++i) {
            const int spur = prev.nodes[i];
            const std::vector<int> root(prev.links.begin(), prev.links.begin() + std::ptrdiff_t(i));
            std::vector<double> w = router.base();
            for (const auto& p : A)
                if (p.links.size() > i && std::equal(root.begin(), root.end(), p.links.begin())) w[std::size_t(p.links[i])] = kBlocked;
            for (std::size_t j = 0; j < i; ++j) router.block_node(w, prev.nodes[j]);
            auto sp = router.shortest(spur, t, w);
            if (!sp) continue;
            Path total;
            total.nodes.assign(prev.nodes.begin(), prev.nodes.begin() + std::ptrdiff_t(i));
            total.nodes.insert(total.nodes.end(), sp->nodes.begin(), sp->nodes.end());
            total.links = root;
            total.links.insert(total.links.end(), sp->links.begin(), sp->links.end());
            for (int l : total.links) total.cost += router.base()[std::size_t(l)];
            if (seen.insert(total.links).second) B.insert(std::move(total));
        }
        if (B.empty()) break;
        A.push_back(*B.begin());
        B.erase(B.begin());
    }
    std::vector<Route> out;
    for (const auto& p : A) {
        out.push_back(to_route(aug, p));
        refine_on_raster(g, out.back(), agent.radius_m, 1.5);  // g holds the rasters (aug only the split graph)
        pull_taut(g, out.back(), agent.radius_m);
    }
    return out;
}

// The graph without its open-floor nodes (lattice and corners) and their links: the skeleton's corridors.
NavGraph corridors(const NavGraph& g) {
    NavGraph out;
    out.rasters = g.rasters;
    std::vector<int> at(g.nodes.size(), -1);
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (!g.nodes[i].open_floor()) {
            at[i] = int(out.nodes.size());
            out.nodes.push_back(g.nodes[i]);
        }
    for (const auto& l : g.links)
        if (at[std::size_t(l.a)] >= 0 && at[std::size_t(l.b)] >= 0) {
            out.links.push_back(l);
            out.links.back().a = at[std::size_t(l.a)];
            out.links.back().b = at[std::size_t(l.b)];
        }
    return out;
}

}  // namespace

std::vector<Route> k_shortest_routes(const NavGraph& g, const Eigen::Vector3d& from, const Eigen::Vector3d& to, std::size_t k,
                                     const AgentProfile& agent) {
    std::vector<Route> out = yen(g, from, to, 1, agent, true);
    if (out.empty() || k < 2) return out;
    // Alternatives: Yen's routes over the skeleton's corridors, joined at the nearest link: over the lattice,
    // or with a straight join to every node in sight, the next routes would differ by a step.
    // The corridors' own first route is the best route's way along the skeleton: the alternatives are the
    // ones after it.
    const NavGraph c = corridors(g);
    auto alternatives = yen(c, from, to, k, agent, false);
    for (std::size_t i = 1; i < alternatives.size(); ++i) {
        Route& r = alternatives[i];
        if (out.size() == k) break;
        bool repeat = false;
        for (const auto& o : out) repeat |= o.links == r.links;
        if (repeat) continue;
        // From point to point as the best route runs: the straight stubs to the joins added.
        if (!out.front().polyline.empty() && !r.polyline.empty() && (out.front().polyline.front() - from).norm() < 1e-9) {
            if ((r.polyline.front() - from).norm() > 1e-9) {
                r.length_m += (r.polyline.front() - from).norm();
                r.polyline.insert(r.polyline.begin(), from);
                r.nodes.insert(r.nodes.begin(), -1);
                r.links.insert(r.links.begin(), -1);
            }
            if ((r.polyline.back() - to).norm() > 1e-9) {
                r.length_m += (r.polyline.back() - to).norm();
                r.polyline.push_back(to);
                r.nodes.push_back(-1);
                r.links.push_back(-1);
            }
        }
        out.push_back(std::move(r));
    }
    // Shortest first (a corridor route may join its link a little better than the best route's join).
    std::stable_sort(out.begin(), out.end(), [](const Route& a, const Route& b) { return a.length_m < b.length_m; });
    return out;
}

std::optional<Route> shortest_route(const NavGraph& g, const Eigen::Vector3d& from, const Eigen::Vector3d& to, const AgentProfile& agent) {
    auto r = yen(g, from, to, 1, agent, true);
    if (r.empty()) return std::nullopt;
    return r.front();
}

}  // namespace indoormap
