#include "indoormap/navigation/navgraph.hpp"

#include "indoormap/core/distance_transform.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/core/grid_flood.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>

namespace indoormap {

namespace {

// Zhang–Suen thinning of a binary image (1 = foreground), in place.
void thin(std::vector<std::uint8_t>& img, int w, int h) {
    auto at = [&](int x, int y) -> int { return x < 0 || y < 0 || x >= w || y >= h ? 0 : img[std::size_t(y) * std::size_t(w) + std::size_t(x)]; };
    bool changed = true;
    std::vector<std::size_t> del;
    while (changed) {
        changed = false;
        for (int step = 0; step < 2; ++step) {
            del.clear();
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    if (!at(x, y)) continue;
                    const int p2 = at(x, y - 1), p3 = at(x + 1, y - 1), p4 = at(x + 1, y), p5 = at(x + 1, y + 1), p6 = at(x, y + 1),
                              p7 = at(x - 1, y + 1), p8 = at(x - 1, y), p9 = at(x - 1, y - 1);
                    const int b = p2 + p3 + p4 + p5 + p6 + p7 + p8 + p9;
                    if (b < 2 || b > 6) continue;
                    const int seq[9] = {p2, p3, p4, p5, p6, p7, p8, p9, p2};
                    int a = 0;
                    for (int k = 0; k < 8; ++k) a += seq[k] == 0 && seq[k + 1] == 1;
                    if (a != 1) continue;
                    if (step == 0 ? (p2 * p4 * p6 != 0 || p4 * p6 * p8 != 0) : (p2 * p4 * p8 != 0 || p2 * p6 * p8 != 0)) continue;
                    del.push_back(std::size_t(y) * std::size_t(w) + std::size_t(x));
                }
            for (auto i : del) img[i] = 0;
            changed = changed || !del.empty();
        }
    }
}

// Barriers (wall segments of the walls stage, door openings left out) of storey `storey` become wall cells: they
// seal the stretches where a wall's points are too sparse or too low for the body-band rule.
void draw_barriers(NavRaster& R, const std::vector<Barrier>& barriers, int storey) {
    const double c = R.cell;
    for (const auto& bar : barriers) {
        if (bar.storey != storey) continue;
        const double len = (bar.b - bar.a).norm();
        const int steps = std::max(1, int(std::ceil(len / (c / 2))));
        for (int k = 0; k <= steps; ++k) {
            const Eigen::Vector2d q = bar.a + (bar.b - bar.a) * (double(k) / steps);
            const int x = int(std::floor((q.x() - R.origin.x()) / c)), y = int(std::floor((q.y() - R.origin.y()) / c));
            // The cell and its 4-neighbours: a 4-connected band that no 8-connected path slips through.
            for (const auto& [dx, dy] : {std::pair{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}})
                if (x + dx >= 0 && y + dy >= 0 && x + dx < R.w && y + dy < R.h)
                    R.cls[std::size_t(y + dy) * std::size_t(R.w) + std::size_t(x + dx)] = 2;
        }
    }
}

// Sparse floors: far from the sensor floor returns are centimetres to decimetres apart, so unobserved
// cells next to floor cells are floor (grown `floor_gap_m`, into unobserved cells only).
void grow_sparse_floor(NavRaster& R, double floor_gap_m) {
    for (int it = 0; it < int(std::ceil(floor_gap_m / R.cell)); ++it) {
        std::vector<std::size_t> grow;
        for (int y = 1; y + 1 < R.h; ++y)
            for (int x = 1; x + 1 < R.w; ++x) {
                const std::size_t k = std::size_t(y) * std::size_t(R.w) + std::size_t(x);
                if (R.cls[k] != 0) continue;
                if (R.cls[k - 1] == 1 || R.cls[k + 1] == 1 || R.cls[k - std::size_t(R.w)] == 1 || R.cls[k + std::size_t(R.w)] == 1)
                    grow.push_back(k);
            }
        for (auto k : grow) R.cls[k] = 1;
    }
}

// Gaps between floor returns: the rings a scanner's lines draw on a floor far away lie decimetres apart,
// further than the growth bridges, and open onto the outside through an outer door. Unobserved cells in
// the morphological closing of the floor by a disk of floor_close_m (dilated by it, then eroded) are
// floor: a gap narrower than twice the radius between floor cells closes, while a floor's outer edge, an
// outer door and a void wider than that stay as they are (a void's corners round off by the radius).
void close_floor_gaps(NavRaster& R, double floor_close_m) {
    const double c = R.cell;
    const std::size_t n = R.cls.size();
    auto edt = [&](std::vector<float>& d) { squared_edt_2d(d.data(), std::size_t(R.w), std::size_t(R.h)); };
    const float r2 = float(floor_close_m / c) * float(floor_close_m / c);
    std::vector<float> d(n);
    for (std::size_t k = 0; k < n; ++k) d[k] = R.cls[k] == 1 ? 0.0f : 1e20f;
    edt(d);  // squared distance to floor, in cells
    for (std::size_t k = 0; k < n; ++k) d[k] = d[k] <= r2 ? 1e20f : 0.0f;
    edt(d);  // squared distance to what the dilation leaves out
    for (std::size_t k = 0; k < n; ++k)
        if (R.cls[k] == 0 && d[k] > r2) R.cls[k] = 1;
}

// Cells no ray saw (class 4) in runs of at most `max_cells` (4-connected) with no wall or object cell beside
// them are gaps between the rooms stage's rays (one to each point, the points centimetres to decimetres apart
// far from the sensor), not the core of a wall or pillar, whose faces return points: they go back to
// unobserved, for the gaps and holes to fill. Under a doorway's lintel, past the legs of a desk beside it,
// single cells had gone unseen and blocked the doorway.
void ray_gaps_unobserved(NavRaster& R, std::size_t max_cells) {
    const std::size_t n = R.cls.size();
    std::vector<std::uint8_t> seen(n, 0);
    for (std::size_t k0 = 0; k0 < n; ++k0) {
        if (R.cls[k0] != 4 || seen[k0]) continue;
        const auto run = flood4(R.w, R.h, {k0}, seen, [&](std::size_t m) { return R.cls[m] == 4; });
        if (run.size() > max_cells) continue;
        bool beside_solid = false;
        for (const auto k : run) {
            const int x = int(k % std::size_t(R.w)), y = int(k / std::size_t(R.w));
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if (x + dx < 0 || y + dy < 0 || x + dx >= R.w || y + dy >= R.h) continue;
                    const std::uint8_t cl = R.cls[std::size_t(y + dy) * std::size_t(R.w) + std::size_t(x + dx)];
                    beside_solid = beside_solid || cl == 2 || cl == 3;
                }
        }
        if (!beside_solid)
            for (const auto k : run) R.cls[k] = 0;
    }
}

// Floor holes: empty cells not reachable from the border through empty cells. Each enclosed empty region is
// floor when small (a shadow, up to max_hole_m2) and its rim mostly floor; left unobserved when large (a void)
// or walled in (the core of a thick wall, a pillar).
void fill_floor_holes(NavRaster& R, double max_hole_m2) {
    const double c = R.cell;
    const std::size_t n = R.cls.size();
    std::vector<std::uint8_t> outside(n, 0), seen(n, 0);
    auto empty = [&](std::size_t m) { return R.cls[m] == 0 || R.cls[m] == 4; };  // 4: no ray saw it (build_navgraph)
    std::vector<std::size_t> border;
    auto add = [&](int x, int y) {
        if (const std::size_t k = std::size_t(y) * std::size_t(R.w) + std::size_t(x); empty(k)) border.push_back(k);
    };
    for (int x = 0; x < R.w; ++x)
        for (int y : {0, R.h - 1}) add(x, y);
    for (int y = 0; y < R.h; ++y)
        for (int x : {0, R.w - 1}) add(x, y);
    flood4(R.w, R.h, border, outside, empty);
    const std::size_t max_cells = std::size_t(max_hole_m2 / (c * c));
    for (std::size_t k0 = 0; k0 < n; ++k0) {
        if (R.cls[k0] != 0 || outside[k0] || seen[k0]) continue;
        const auto region = flood4(R.w, R.h, {k0}, seen, [&](std::size_t m) { return R.cls[m] == 0 && !outside[m]; });
        if (region.size() > max_cells) continue;
        // A hole walled in (most of its rim wall: the core of a thick wall, a pillar) is solid; one in the floor
        // (its rim mostly floor: the shadow of furniture) is floor.
        std::size_t rim_floor = 0, rim_wall = 0;
        for (const auto k : region) {
            const int x = int(k % std::size_t(R.w)), y = int(k / std::size_t(R.w));
            for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                if (x + dx < 0 || y + dy < 0 || x + dx >= R.w || y + dy >= R.h) continue;
                const std::uint8_t cl = R.cls[std::size_t(y + dy) * std::size_t(R.w) + std::size_t(x + dx)];
                rim_floor += cl == 1;
                rim_wall += cl == 2;
            }
        }
        if (rim_wall > rim_floor) continue;
        for (auto k : region) R.cls[k] = 1;
    }
}

// Clearance: distance to the nearest non-floor cell; walkable where an agent of agent_radius_m fits; the
// skeleton, the walkable cells thinned.
void clearance_and_skeleton(NavRaster& R, double agent_radius_m) {
    const std::size_t n = R.cls.size();
    std::vector<float> d(n);
    for (std::size_t k = 0; k < n; ++k) d[k] = R.cls[k] == 1 ? 1e20f : 0.0f;
    squared_edt_2d(d.data(), std::size_t(R.w), std::size_t(R.h));
    R.clearance.resize(n);
    R.walkable.assign(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
        R.clearance[k] = std::sqrt(d[k]) * float(R.cell);
        R.walkable[k] = R.cls[k] == 1 && R.clearance[k] >= agent_radius_m;
    }
    R.skeleton = R.walkable;
    thin(R.skeleton, R.w, R.h);
}

// Whether pixel (x, y) is on the skeleton (false outside the raster).
bool on_skeleton(const NavRaster& R, int x, int y) {
    return x >= 0 && y >= 0 && x < R.w && y < R.h && R.skeleton[std::size_t(y) * std::size_t(R.w) + std::size_t(x)];
}

// The skeleton pixels among the 8 neighbours of (x, y), row by row.
std::vector<std::pair<int, int>> skeleton_neighbours(const NavRaster& R, int x, int y) {
    std::vector<std::pair<int, int>> out;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            if ((dx || dy) && on_skeleton(R, x + dx, y + dy)) out.push_back({x + dx, y + dy});
    return out;
}

// World position of pixel (x, y)'s centre at height floor_z.
Eigen::Vector3d pixel_centre(const NavRaster& R, int x, int y, double floor_z) {
    return Eigen::Vector3d(R.origin.x() + (x + 0.5) * R.cell, R.origin.y() + (y + 0.5) * R.cell, floor_z);
}

// Graph from the skeleton: nodes where a pixel has one or more than two neighbours, appended to g.nodes.
// Returns the node index of each such pixel.
std::map<std::size_t, int> skeleton_nodes(NavGraph& g, const NavRaster& R, const StoreyInfo& st) {
    std::map<std::size_t, int> node_at;
    for (int y = 0; y < R.h; ++y)
        for (int x = 0; x < R.w; ++x) {
            if (!on_skeleton(R, x, y)) continue;
            const auto nb = skeleton_neighbours(R, x, y);
            // Crossing number: branches leaving the pixel; 2 means it lies inside a link.
            const int ring[8][2] = {{0, -1}, {1, -1}, {1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}};
            int cn = 0;
            for (int q = 0; q < 8; ++q)
                cn += !on_skeleton(R, x + ring[q][0], y + ring[q][1]) && on_skeleton(R, x + ring[(q + 1) % 8][0], y + ring[(q + 1) % 8][1]);
            if (cn == 2) continue;
            NavNode nd;
            nd.id = int(g.nodes.size()) + 1;
            nd.storey = st.index;
            nd.position = pixel_centre(R, x, y, st.floor_z);
            nd.degree = int(nb.size());
            node_at[std::size_t(y) * std::size_t(R.w) + std::size_t(x)] = int(g.nodes.size());
            g.nodes.push_back(nd);
        }
    return node_at;
}

// Links traced from every node (node_at: pixel -> node) along the skeleton to the next node, appended to
// g.links, each once.
void trace_links(NavGraph& g, const NavRaster& R, const std::map<std::size_t, int>& node_at, double floor_z) {
    std::vector<std::uint8_t> used(R.cls.size(), 0);
    for (const auto& [start, ni] : node_at) {
        const int sx = int(start % std::size_t(R.w)), sy = int(start / std::size_t(R.w));
        for (const auto& first : skeleton_neighbours(R, sx, sy)) {
            std::vector<std::pair<int, int>> path{{sx, sy}, first};
            int px = sx, py = sy, cx = first.first, cy = first.second;
            bool ok = true;
            while (!node_at.count(std::size_t(cy) * std::size_t(R.w) + std::size_t(cx))) {
                const std::size_t k = std::size_t(cy) * std::size_t(R.w) + std::size_t(cx);
                if (used[k]) {
                    ok = false;
                    break;
                }
                used[k] = 1;
                // Next pixel: a node if one is adjacent (links end at junctions), else an unvisited pixel.
                int nx = -1, ny = -1;
                for (const auto& q : skeleton_neighbours(R, cx, cy)) {
                    if (q.first == px && q.second == py) continue;
                    const std::size_t m = std::size_t(q.second) * std::size_t(R.w) + std::size_t(q.first);
                    if (node_at.count(m) && !(q.first == sx && q.second == sy && path.size() < 3)) {
                        nx = q.first;
                        ny = q.second;
                        break;
                    }
                    if (nx < 0 && !used[m]) {
                        nx = q.first;
                        ny = q.second;
                    }
                }
                if (nx < 0) {
                    ok = false;
                    break;
                }
                px = cx;
                py = cy;
                cx = nx;
                cy = ny;
                path.push_back({cx, cy});
            }
            if (!ok) continue;
            const int nj = node_at.at(std::size_t(cy) * std::size_t(R.w) + std::size_t(cx));
            if (nj == ni && path.size() < 4) continue;
            // Each link once: from the node with the smaller index (or a loop).
            if (nj < ni) continue;
            NavLink l;
            l.a = ni;
            l.b = nj;
            l.clearance_m = 1e30;
            for (std::size_t k = 0; k < path.size(); ++k) {
                l.polyline.push_back(pixel_centre(R, path[k].first, path[k].second, floor_z));
                if (k) l.length_m += (l.polyline[k] - l.polyline[k - 1]).norm();
                l.clearance_m = std::min(l.clearance_m, double(R.clearance[std::size_t(path[k].second) * std::size_t(R.w) + std::size_t(path[k].first)]));
            }
            g.links.push_back(l);
        }
    }
}

// g's links less the short spurs (links ending in a node of degree 1, shorter than min_spur_m), pruned once.
std::vector<NavLink> prune_spurs(const NavGraph& g, double min_spur_m) {
    std::vector<int> degree(g.nodes.size(), 0);
    for (const auto& l : g.links) {
        ++degree[std::size_t(l.a)];
        ++degree[std::size_t(l.b)];
    }
    std::vector<NavLink> kept;
    for (const auto& l : g.links) {
        const bool spur = (degree[std::size_t(l.a)] == 1) != (degree[std::size_t(l.b)] == 1);
        if (spur && l.length_m < min_spur_m) continue;
        kept.push_back(l);
    }
    return kept;
}

// g becomes the links `kept` (of g's nodes) and the nodes that have links among them, renumbered from 1 in
// their old order, with their degrees and kinds anew.
void renumber(NavGraph& g, std::vector<NavLink> kept) {
    std::vector<int> keep_id(g.nodes.size(), -1);
    std::vector<NavNode> nodes;
    for (const auto& l : kept)
        for (int e : {l.a, l.b})
            if (keep_id[std::size_t(e)] < 0) {
                keep_id[std::size_t(e)] = int(nodes.size());
                nodes.push_back(g.nodes[std::size_t(e)]);
            }
    std::sort(nodes.begin(), nodes.end(), [](const NavNode& a, const NavNode& b2) { return a.id < b2.id; });
    std::map<int, int> by_old;
    for (std::size_t i = 0; i < nodes.size(); ++i) by_old[nodes[i].id] = int(i);
    for (auto& l : kept) {
        l.a = by_old[g.nodes[std::size_t(l.a)].id];
        l.b = by_old[g.nodes[std::size_t(l.b)].id];
    }
    for (std::size_t i = 0; i < nodes.size(); ++i) nodes[i].id = int(i) + 1;
    std::vector<int> degree(nodes.size(), 0);
    for (std::size_t i = 0; i < kept.size(); ++i) {
        kept[i].id = int(i) + 1;
        ++degree[std::size_t(kept[i].a)];
        ++degree[std::size_t(kept[i].b)];
    }
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        nodes[i].degree = degree[i];
        nodes[i].kind = degree[i] == 1 ? "end" : degree[i] >= 3 ? "junction" : "bend";
    }
    g.nodes = std::move(nodes);
    g.links = std::move(kept);
}

}  // namespace

NavRaster rasterise_storey(const PointCloud& cloud, const StoreyInfo& st, const Bounds& b, const NavParams& p) {
    const double c = p.cell_m;
    NavRaster R;
    R.storey = st.index;
    R.cell = c;
    R.origin = b.min.head<2>() - Eigen::Vector2d(c, c);
    R.w = int((b.max.x() - b.min.x()) / c) + 3;
    R.h = int((b.max.y() - b.min.y()) / c) + 3;
    const std::size_t n = std::size_t(R.w) * std::size_t(R.h);
    // Per cell: the highest point, and the lowest and highest point in the body band (above the floor
    // band, below head height): only those block a pedestrian; lintels, lamps and low ceilings do not.
    std::vector<float> hi(n, -1e30f), lo(n, 1e30f), bhi(n, -1e30f);
    std::vector<std::uint32_t> count(n, 0), body(n, 0), low(n, 0);
    // In the cloud's local float coordinates: cell = (x - ox) / c, height = z - floor.
    const float ox = float(R.origin.x() - cloud.origin.x()), oy = float(R.origin.y() - cloud.origin.y());
    const float floor = float(st.floor_z - cloud.origin.z()), inv = float(1.0 / c);
    const float from = float(p.clip_from_m), to = float(p.clip_to_m), body_lo = float(p.floor_max_m), body_hi = float(p.head_m);
    const float* X = cloud.x.data();
    const float* Y = cloud.y.data();
    const float* Z = cloud.z.data();
    for (std::size_t i = 0, m = cloud.size(); i < m; ++i) {
        const float rel = Z[i] - floor;
        if (!(rel >= from && rel <= to)) continue;
        const float fx = (X[i] - ox) * inv, fy = (Y[i] - oy) * inv;
        if (!(fx >= 0 && fy >= 0)) continue;
        const int x = int(fx), y = int(fy);
        if (x >= R.w || y >= R.h) continue;
        const std::size_t k = std::size_t(y) * std::size_t(R.w) + std::size_t(x);
        hi[k] = std::max(hi[k], rel);
        ++count[k];
        low[k] += rel < body_lo;
        if (rel >= body_lo && rel <= body_hi) {
            lo[k] = std::min(lo[k], rel);
            bhi[k] = std::max(bhi[k], rel);
            ++body[k];
        }
    }
    R.cls.assign(n, 0);
    R.dsm.assign(n, std::numeric_limits<float>::quiet_NaN());
    for (std::size_t k = 0; k < n; ++k) {
        if (!count[k]) continue;
        R.dsm[k] = hi[k];
        // Floor is what is seen near the floor; a cell seen only overhead (a lamp, a lintel, the top of the
        // clip over a double-height space's void) says nothing of a floor and stays unobserved.
        if (!body[k]) R.cls[k] = low[k] ? 1 : 0;
        else if (bhi[k] - lo[k] >= p.wall_extent_m) R.cls[k] = 2;
        else R.cls[k] = 3;
    }
    return R;
}

NavGraph build_navgraph(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, const NavParams& p, Context& ctx,
                        const std::vector<Barrier>& barriers, const RoomSegmentation* rays) {
    if (!(p.cell_m > 0) || !(p.agent_radius_m >= 0)) throw UsageError("navigation: cell must be positive, radius not negative");
    auto timer = ctx.timer("navigation");
    NavGraph g;
    const Bounds b = cloud.bounds();
    if (b.empty()) return g;
    for (const auto& st : storeys) {
        NavRaster R = rasterise_storey(cloud, st, b, p);
        draw_barriers(R, barriers, st.index);
        // Cells no ray saw are set aside (class 4) while the gaps and holes are filled, then unobserved again.
        std::vector<std::uint8_t> ev;
        if (rays) {
            ev = ray_evidence(R, *rays, st, p);
            apply_ray_evidence(R, ev);
            for (std::size_t k = 0; k < R.cls.size(); ++k)
                if (R.cls[k] == 0 && ev[k] == RayEvidence::None) R.cls[k] = 4;
            ray_gaps_unobserved(R, 4);
        }
        grow_sparse_floor(R, p.floor_gap_m);
        if (p.floor_close_m > 0) close_floor_gaps(R, p.floor_close_m);
        fill_floor_holes(R, p.max_hole_m2);
        if (rays) {
            R.rayless.assign(R.cls.size(), 0);
            for (std::size_t k = 0; k < R.cls.size(); ++k) R.rayless[k] = R.cls[k] == 4;
        }
        for (auto& c : R.cls) c = c == 4 ? 0 : c;
        clearance_and_skeleton(R, p.agent_radius_m);
        const auto node_at = skeleton_nodes(g, R, st);
        trace_links(g, R, node_at, st.floor_z);
        g.rasters.push_back(std::move(R));
    }
    renumber(g, prune_spurs(g, p.min_spur_m));
    straighten_links(g);
    add_lattice(g, p.lattice_m);
    add_shortcuts(g, p.shortcut_max_m, p.shortcut_min_saving);
    return g;
}

int split_link(NavGraph& g, std::size_t link, std::size_t seg, const Eigen::Vector3d& at, NavNode node) {
    const int v = int(g.nodes.size());
    node.position = at;
    g.nodes.push_back(std::move(node));
    NavLink& l = g.links[link];
    NavLink tail = l;
    tail.a = v;
    tail.polyline.assign(1, at);
    tail.polyline.insert(tail.polyline.end(), l.polyline.begin() + std::ptrdiff_t(seg) + 1, l.polyline.end());
    const double total = l.length_m, full = polyline_length(l.polyline);
    l.b = v;
    l.polyline.resize(seg + 1);
    l.polyline.push_back(at);
    const double share = full > 0 ? polyline_length(l.polyline) / full : 0.5;
    l.length_m = total * share;
    tail.length_m = total * (1 - share);
    g.links.push_back(std::move(tail));
    return v;
}

PolylinePoint nearest_on_polyline(const std::vector<Eigen::Vector3d>& pl, const Eigen::Vector3d& q, bool planar) {
    PolylinePoint best;
    best.distance = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d mask(1, 1, planar ? 0 : 1);
    for (std::size_t k = 0; k + 1 < std::max<std::size_t>(2, pl.size()); ++k) {
        const Eigen::Vector3d a = pl[k], b = pl[std::min(k + 1, pl.size() - 1)];
        const Eigen::Vector3d ab = (b - a).cwiseProduct(mask);
        const double len2 = ab.squaredNorm();
        const double t = len2 > 0 ? std::clamp((q - a).cwiseProduct(mask).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const Eigen::Vector3d p = a + t * (b - a);
        const double d = (p - q).cwiseProduct(mask).norm();
        if (d < best.distance) best = {k, t, p, d};
    }
    return best;
}

double polyline_length(const std::vector<Eigen::Vector3d>& pl) {
    double s = 0;
    for (std::size_t k = 1; k < pl.size(); ++k) s += (pl[k] - pl[k - 1]).norm();
    return s;
}

}  // namespace indoormap
