// The navigation graph joined to the rooms stage: room ids on nodes, door nodes, links through doors.
#include "indoormap/navigation/navgraph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>

namespace indoormap {

namespace {

// Room of the free space at standing height (1 m) above a floor position: the label of that voxel, or the
// nearest labelled voxel within 0.3 m (a node can sit on a room's rim, next to a wall or door leaf).
int room_at(const RoomVolume& V, const Eigen::Vector3d& p) {
    if (V.label.empty()) return 0;
    const int x0 = int(std::floor((p.x() - V.origin.x()) / V.voxel)), y0 = int(std::floor((p.y() - V.origin.y()) / V.voxel));
    const int z = int(std::floor((p.z() + 1.0 - V.origin.z()) / V.voxel));
    if (z < 0 || z >= V.nz) return 0;
    const int r = std::max(1, int(std::ceil(0.3 / V.voxel)));
    int best = 0, best_d = std::numeric_limits<int>::max();
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
            const int x = x0 + dx, y = y0 + dy, d = dx * dx + dy * dy;
            if (x < 0 || y < 0 || x >= V.nx || y >= V.ny || d > r * r || d >= best_d) continue;
            if (const int l = V.label[V.index(x, y, z)]; l > 0) {
                best = l;
                best_d = d;
            }
        }
    return best;
}

std::int64_t cell_of(const NavRaster& R, const Eigen::Vector3d& p) {
    const int x = int(std::floor((p.x() - R.origin.x()) / R.cell)), y = int(std::floor((p.y() - R.origin.y()) / R.cell));
    return x < 0 || y < 0 || x >= R.w || y >= R.h ? -1 : std::int64_t(y) * R.w + x;
}

// Cheapest path over non-wall cells from any source cell to any target cell, within `reach_m` of the first
// source: floor costs 1 per cell, objects and unobserved cells 5 (a squeeze past clutter, not a wall).
// Returns the cells from the source to the target reached, empty when none is.
std::vector<std::int64_t> raster_path(const NavRaster& R, const std::vector<std::int64_t>& sources, const std::vector<std::int64_t>& targets,
                                      double reach_m) {
    if (sources.empty() || targets.empty()) return {};
    const std::size_t n = std::size_t(R.w) * std::size_t(R.h);
    std::vector<float> dist(n, std::numeric_limits<float>::infinity());
    std::vector<std::int64_t> prev(n, -1);
    std::vector<std::uint8_t> is_target(n, 0);
    for (auto t : targets) is_target[std::size_t(t)] = 1;
    using Item = std::pair<float, std::int64_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    for (auto s : sources) {
        dist[std::size_t(s)] = 0;
        q.push({0.0f, s});
    }
    const int cx = int(sources.front() % R.w), cy = int(sources.front() / R.w);
    const double limit = reach_m / R.cell;
    while (!q.empty()) {
        const auto [du, u] = q.top();
        q.pop();
        if (du > dist[std::size_t(u)]) continue;
        if (is_target[std::size_t(u)]) {
            std::vector<std::int64_t> path;
            for (std::int64_t c = u; c >= 0; c = prev[std::size_t(c)]) path.push_back(c);
            std::reverse(path.begin(), path.end());
            return path;
        }
        const int ux = int(u % R.w), uy = int(u / R.w);
        for (int ny = uy - 1; ny <= uy + 1; ++ny)
            for (int nx = ux - 1; nx <= ux + 1; ++nx) {
                if (nx < 0 || ny < 0 || nx >= R.w || ny >= R.h || (nx == ux && ny == uy)) continue;
                const std::int64_t v = std::int64_t(ny) * R.w + nx;
                if (R.cls[std::size_t(v)] == 2 || std::hypot(nx - cx, ny - cy) > limit) continue;
                // No corner cutting between two wall cells.
                if (nx != ux && ny != uy &&
                    (R.cls[std::size_t(uy) * std::size_t(R.w) + std::size_t(nx)] == 2 || R.cls[std::size_t(ny) * std::size_t(R.w) + std::size_t(ux)] == 2))
                    continue;
                const float step = (nx != ux && ny != uy ? 1.41421356f : 1.0f) * (R.cls[std::size_t(v)] == 1 ? 1.0f : 5.0f);
                if (du + step < dist[std::size_t(v)]) {
                    dist[std::size_t(v)] = du + step;
                    prev[std::size_t(v)] = u;
                    q.push({du + step, v});
                }
            }
    }
    return {};
}

// A link along raster cells between two nodes (the path's ends are replaced by the nodes' positions).
void add_raster_link(NavGraph& g, const NavRaster& R, int a, int b, const std::vector<std::int64_t>& cells, const char* via) {
    NavLink l;
    l.a = a;
    l.b = b;
    l.via = via;
    l.clearance_m = std::numeric_limits<double>::max();
    const double z = g.nodes[std::size_t(a)].position.z();
    for (auto c : cells) {
        l.polyline.push_back(R.cell_centre(c, z));
        l.clearance_m = std::min(l.clearance_m, double(R.clearance[std::size_t(c)]));
    }
    l.polyline.front() = g.nodes[std::size_t(a)].position;
    l.polyline.back() = g.nodes[std::size_t(b)].position;
    l.length_m = polyline_length(l.polyline);
    g.links.push_back(std::move(l));
}

bool on_door_storey(const NavNode& n, const DoorInfo& d) {
    return d.centre.z() - n.position.z() >= 0 && d.centre.z() - n.position.z() <= 2.5;
}

// The nodes of one room, split into graph components: where clutter or a squeeze interrupts the walkable
// area inside a room, each smaller component is joined to the rest by the cheapest non-wall path
// (links marked via = "narrow").
void join_within_rooms(NavGraph& g) {
    std::map<std::pair<int, int>, std::vector<int>> by_room;  // (storey, room) -> nodes
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (g.nodes[i].room > 0) by_room[{g.nodes[i].storey, g.nodes[i].room}].push_back(int(i));
    for (const auto& [key, nodes] : by_room) {
        const NavRaster* R = g.raster(key.first);
        if (!R) continue;
        for (;;) {
            const auto cc = node_components(g);
            std::map<int, std::vector<int>> comps;
            for (int i : nodes) comps[cc[std::size_t(i)]].push_back(i);
            if (comps.size() < 2) break;
            // Join the component of the room's first node to the nearest other one.
            const int main = cc[std::size_t(nodes.front())];
            std::vector<std::int64_t> src, dst;
            for (int i : comps[main])
                if (auto c = cell_of(*R, g.nodes[std::size_t(i)].position); c >= 0) src.push_back(c);
            std::map<std::int64_t, int> node_at;
            for (const auto& [root, members] : comps)
                if (root != main)
                    for (int i : members)
                        if (auto c = cell_of(*R, g.nodes[std::size_t(i)].position); c >= 0) dst.push_back(c), node_at[c] = i;
            const auto path = raster_path(*R, src, dst, 30.0);
            if (path.empty()) break;
            int from = -1;
            for (int i : comps[main])
                if (cell_of(*R, g.nodes[std::size_t(i)].position) == path.front()) from = i;
            if (from < 0) break;
            add_raster_link(g, *R, from, node_at[path.back()], path, "narrow");
        }
    }
}

// A room with walkable floor but no node (a small room the skeleton only grazes): a node at its widest
// walkable cell, joined to the nearest node of its storey by the cheapest non-wall path (via = "narrow").
void reach_every_room(NavGraph& g, const RoomSegmentation& seg) {
    for (const NavRaster& R : g.rasters) {
        if (R.walkable.size() != std::size_t(R.w) * std::size_t(R.h) || R.clearance.size() != R.walkable.size()) continue;
        std::set<int> with_node;
        double z = 0;
        bool any = false;
        for (const auto& n : g.nodes)
            if (n.storey == R.storey) with_node.insert(n.room), z = n.position.z(), any = true;
        if (!any) continue;
        std::map<int, std::int64_t> widest;  // room -> cell
        for (std::size_t k = 0; k < R.walkable.size(); ++k) {
            if (!R.walkable[k]) continue;
            const int room = room_at(seg.volume, R.cell_centre(std::int64_t(k), z));
            if (room <= 0 || with_node.count(room)) continue;
            auto [it, fresh] = widest.try_emplace(room, std::int64_t(k));
            if (!fresh && R.clearance[k] > R.clearance[std::size_t(it->second)]) it->second = std::int64_t(k);
        }
        for (const auto& [room, cell] : widest) {
            std::vector<std::int64_t> dst;
            std::map<std::int64_t, int> node_at;
            for (std::size_t i = 0; i < g.nodes.size(); ++i)
                if (g.nodes[i].storey == R.storey)
                    if (auto c = cell_of(R, g.nodes[i].position); c >= 0) dst.push_back(c), node_at[c] = int(i);
            const auto path = raster_path(R, {cell}, dst, 30.0);
            if (path.empty()) continue;
            NavNode n;
            n.id = int(g.nodes.size()) + 1;
            n.storey = R.storey;
            n.position = R.cell_centre(cell, z);
            n.room = room;
            n.kind = "end";
            g.nodes.push_back(n);
            add_raster_link(g, R, int(g.nodes.size()) - 1, node_at[path.back()], path, "narrow");
        }
    }
}

// A door whose two rooms the graph does not connect: a door node and links along the cheapest non-wall
// paths to the nearest node of each room (marked via = "door").
void join_through_door(NavGraph& g, const DoorInfo& d) {
    const auto cc = node_components(g);
    std::vector<int> in_a, in_b;
    for (std::size_t i = 0; i < g.nodes.size(); ++i) {
        const auto& n = g.nodes[i];
        if (!on_door_storey(n, d)) continue;
        if (n.room == d.room_a) in_a.push_back(int(i));
        if (n.room == d.room_b) in_b.push_back(int(i));
    }
    if (in_a.empty() || in_b.empty()) return;
    for (int a : in_a)
        for (int b : in_b)
            if (cc[std::size_t(a)] == cc[std::size_t(b)]) return;
    const int storey = g.nodes[std::size_t(in_a.front())].storey;
    const NavRaster* R = g.raster(storey);
    if (!R) return;
    const std::int64_t start = cell_of(*R, d.centre);
    if (start < 0) return;
    NavNode door;
    door.id = int(g.nodes.size()) + 1;
    door.storey = storey;
    door.position = R->cell_centre(start, g.nodes[std::size_t(in_a.front())].position.z());
    door.kind = "door";
    door.door = d.id;
    std::vector<std::vector<std::int64_t>> paths;
    std::vector<int> ends;
    for (const auto* side : {&in_a, &in_b}) {
        std::vector<std::int64_t> dst;
        std::map<std::int64_t, int> node_at;
        for (int i : *side)
            if (auto c = cell_of(*R, g.nodes[std::size_t(i)].position); c >= 0) dst.push_back(c), node_at[c] = i;
        auto path = raster_path(*R, {start}, dst, 6.0);
        if (path.empty()) return;
        ends.push_back(node_at[path.back()]);
        paths.push_back(std::move(path));
    }
    g.nodes.push_back(door);
    const int m = int(g.nodes.size()) - 1;
    for (std::size_t k = 0; k < 2; ++k) add_raster_link(g, *R, m, ends[k], paths[k], "door");
}

// Stair links (see attach_rooms): between a room's nodes on two consecutive storeys, and through a door of
// the rooms stage that lies at the upper storey's floor level (a horizontal contact: the stair opening in
// the slab) between a room below and a room above.
void join_storeys(NavGraph& g, const RoomSegmentation& seg) {
    std::map<int, double> floor_of;  // storey -> floor height (nodes stand on it)
    for (const auto& n : g.nodes) floor_of.emplace(n.storey, n.position.z());
    struct Candidate {
        int room_lo, room_hi, storey_lo;
        const DoorInfo* opening = nullptr;  // the slab opening, when the link goes through a door
    };
    std::vector<Candidate> cand;
    for (const auto& r : seg.rooms)
        for (std::size_t k = 0; k + 1 < r.storeys.size(); ++k)
            if (r.storeys[k + 1] == r.storeys[k] + 1) cand.push_back({r.id, r.id, r.storeys[k]});
    for (const auto& d : seg.doors)
        for (const auto& [s, f] : floor_of) {
            if (!floor_of.count(s - 1) || std::abs(d.centre.z() - f) > 0.5) continue;
            const auto& ra = seg.rooms[std::size_t(d.room_a - 1)];
            const auto& rb = seg.rooms[std::size_t(d.room_b - 1)];
            auto on = [](const RoomInfo& r, int st) { return std::find(r.storeys.begin(), r.storeys.end(), st) != r.storeys.end(); };
            // The room below must end below the upper floor: a double-height room reaches the upper storey too,
            // and where it touches an upper room there (over a gallery's rail) is air, not a stair's top.
            if (on(ra, s - 1) && !on(ra, s) && on(rb, s)) cand.push_back({ra.id, rb.id, s - 1, &d});
            if (on(rb, s - 1) && !on(rb, s) && on(ra, s)) cand.push_back({rb.id, ra.id, s - 1, &d});
        }
    std::set<std::pair<int, int>> linked;  // (node below, node above)
    // Stair links end on the skeleton's nodes (the open floor's lattice and corner nodes stand anywhere).
    for (const auto& c : cand) {
        int best_a = -1, best_b = -1;
        double best = std::numeric_limits<double>::max();
        for (std::size_t i = 0; i < g.nodes.size(); ++i) {
            if (g.nodes[i].room != c.room_lo || g.nodes[i].storey != c.storey_lo || g.nodes[i].open_floor()) continue;
            for (std::size_t j = 0; j < g.nodes.size(); ++j) {
                if (g.nodes[j].room != c.room_hi || g.nodes[j].storey != c.storey_lo + 1 || g.nodes[j].open_floor()) continue;
                // Through a slab opening: the nodes nearest to it on both storeys (the stair's landings), else
                // the room's nodes nearest to each other.
                const Eigen::Vector2d pi = g.nodes[i].position.head<2>(), pj = g.nodes[j].position.head<2>();
                const double d = c.opening ? (pi - c.opening->centre.head<2>()).norm() + (pj - c.opening->centre.head<2>()).norm() : (pi - pj).norm();
                if (d < best) best = d, best_a = int(i), best_b = int(j);
            }
        }
        if (best_a < 0 || !linked.insert({best_a, best_b}).second) continue;
        best = (g.nodes[std::size_t(best_a)].position.head<2>() - g.nodes[std::size_t(best_b)].position.head<2>()).norm();
        NavLink l;
        l.a = best_a;
        l.b = best_b;
        l.via = "stair";
        l.polyline = {g.nodes[std::size_t(best_a)].position, g.nodes[std::size_t(best_b)].position};
        const double rise = std::abs(l.polyline[1].z() - l.polyline[0].z());
        l.length_m = best + 2 * rise;
        l.step_m = rise / std::max(1.0, std::round(rise / 0.175));  // risers of about 17.5 cm
        l.clearance_m = std::numeric_limits<double>::max();
        if (const NavRaster* R = g.raster(c.storey_lo))
            if (auto cell = cell_of(*R, l.polyline[0]); cell >= 0) l.clearance_m = R->clearance[std::size_t(cell)];
        for (int e : {best_a, best_b})
            if (g.nodes[std::size_t(e)].kind != "junction" && g.nodes[std::size_t(e)].kind != "door") g.nodes[std::size_t(e)].kind = "stair";
        g.links.push_back(std::move(l));
    }
}

}  // namespace

void attach_rooms(NavGraph& g, const RoomSegmentation& seg) {
    for (auto& n : g.nodes) n.room = room_at(seg.volume, n.position);
    for (const auto& d : seg.doors) {
        // Links on the door's storey: their nodes stand on a floor 0–2.5 m below the door's centre.
        auto on_storey = [&](const NavNode& n) { return on_door_storey(n, d); };
        const double reach = std::max(0.4, d.width_m / 2 + 0.2);
        // The nearest point of a link to the door's centre (links are straight between their vertices).
        std::size_t best_link = g.links.size(), best_k = 0;
        double best = reach, best_t = 0;
        for (std::size_t li = 0; li < g.links.size(); ++li) {
            const auto& l = g.links[li];
            if (!on_storey(g.nodes[std::size_t(l.a)]) || l.via == "stair" || l.polyline.size() < 2) continue;
            const PolylinePoint p = nearest_on_polyline(l.polyline, d.centre, true);
            if (p.distance < best) best = p.distance, best_link = li, best_k = p.seg, best_t = p.t;
        }
        if (best_link < g.links.size()) {
            NavLink& l = g.links[best_link];
            const double seg_len = (l.polyline[best_k + 1] - l.polyline[best_k]).head<2>().norm();
            const bool at_a = best_k == 0 && best_t * seg_len < 0.05;
            const bool at_b = best_k + 2 == l.polyline.size() && (1 - best_t) * seg_len < 0.05;
            if (at_a || at_b) {
                // The door is at a node: that node is the portal unless it is a junction.
                NavNode& n = g.nodes[std::size_t(at_a ? l.a : l.b)];
                if (n.kind != "junction" && n.kind != "door") {
                    n.kind = "door";
                    n.door = d.id;
                }
                continue;
            }
            const Eigen::Vector3d at = l.polyline[best_k] + best_t * (l.polyline[best_k + 1] - l.polyline[best_k]);
            NavNode n;
            n.id = int(g.nodes.size()) + 1;
            n.storey = g.nodes[std::size_t(l.a)].storey;
            n.kind = "door";
            n.door = d.id;
            split_link(g, best_link, best_k, at, n);
        }
    }
    // Doors whose two rooms the graph does not connect (closed, or too narrow for the agent's clearance):
    // a path over the raster's non-wall cells from the door to the nearest node of each room, as links
    // marked via = "door".
    reach_every_room(g, seg);
    join_within_rooms(g);
    for (const auto& d : seg.doors) join_through_door(g, d);
    join_storeys(g, seg);
    std::vector<int> degree(g.nodes.size(), 0);
    for (std::size_t i = 0; i < g.links.size(); ++i) {
        g.links[i].id = int(i) + 1;
        ++degree[std::size_t(g.links[i].a)];
        ++degree[std::size_t(g.links[i].b)];
    }
    for (std::size_t i = 0; i < g.nodes.size(); ++i) g.nodes[i].degree = degree[i];
}

}  // namespace indoormap
