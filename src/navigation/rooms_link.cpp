// The navigation graph joined to the rooms stage: room ids on nodes, door nodes, links through doors.
#include "indoormap/navigation/navgraph.hpp"

#include "indoormap/core/geometry2d.hpp"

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
            if (const int l = V.label_at(x, y, z); l > 0) {
                best = l;
                best_d = d;
            }
        }
    return best;
}

// A wall cell, or a cell no ray saw (R.rayless: the core of a wall): never stepped on, nor cut past at a corner.
bool blocked(const NavRaster& R, std::size_t c) { return R.cls[c] == 2 || (!R.rayless.empty() && R.rayless[c]); }

// A cell with a blocked cell among its eight neighbours (on a 5 cm raster: within a cell of a wall's face).
bool next_to_blocked(const NavRaster& R, std::int64_t c) {
    const int x = int(c % R.w), y = int(c / R.w);
    for (int v = std::max(0, y - 1); v <= std::min(R.h - 1, y + 1); ++v)
        for (int u = std::max(0, x - 1); u <= std::min(R.w - 1, x + 1); ++u)
            if (blocked(R, std::size_t(v) * std::size_t(R.w) + std::size_t(u))) return true;
    return false;
}

// Where a path through a door starts: the door's centre cell, or where that lies in or against a wall (a door's
// centre is its contact's centroid, which can fall on a jamb or a wall's corner), the nearest cell within 0.5 m
// that is open with its eight neighbours. -1 outside the raster.
std::int64_t door_start(const NavRaster& R, const Eigen::Vector3d& centre) {
    const std::int64_t c0 = R.cell_at(centre);
    if (c0 < 0) return c0;
    auto open = [&](std::int64_t c) { return !next_to_blocked(R, c); };
    if (open(c0)) return c0;
    const int x0 = int(c0 % R.w), y0 = int(c0 / R.w), r = int(std::ceil(0.5 / R.cell));
    std::int64_t best = c0;
    int best_d = std::numeric_limits<int>::max();
    for (int y = std::max(0, y0 - r); y <= std::min(R.h - 1, y0 + r); ++y)
        for (int x = std::max(0, x0 - r); x <= std::min(R.w - 1, x0 + r); ++x) {
            const int d = (x - x0) * (x - x0) + (y - y0) * (y - y0);
            const std::int64_t c = std::int64_t(y) * R.w + x;
            if (d <= r * r && d < best_d && open(c)) best = c, best_d = d;
        }
    return best;
}

// Cheapest path over non-wall cells from any source cell to any target cell, within `reach_m` of the first
// source: floor costs 1 per cell, objects and unobserved cells 5 (a squeeze past clutter, not a wall); never
// over a cell no ray saw (R.rayless: the core of a wall), nor diagonally past the corner of such a cell or a wall's;
// a cell next to one costs three times as much.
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
                if (blocked(R, std::size_t(v)) || std::hypot(nx - cx, ny - cy) > limit) continue;
                if (nx != ux && ny != uy &&
                    (blocked(R, std::size_t(uy) * std::size_t(R.w) + std::size_t(nx)) || blocked(R, std::size_t(ny) * std::size_t(R.w) + std::size_t(ux))))
                    continue;
                // Along a wall's face costs three times as much: a way through a door keeps off its jambs.
                const float step = (nx != ux && ny != uy ? 1.41421356f : 1.0f) * (R.cls[std::size_t(v)] == 1 ? 1.0f : 5.0f) *
                                   (next_to_blocked(R, v) ? 3.0f : 1.0f);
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
                if (auto c = R->cell_at(g.nodes[std::size_t(i)].position); c >= 0) src.push_back(c);
            std::map<std::int64_t, int> node_at;
            for (const auto& [root, members] : comps)
                if (root != main)
                    for (int i : members)
                        if (auto c = R->cell_at(g.nodes[std::size_t(i)].position); c >= 0) dst.push_back(c), node_at[c] = i;
            const auto path = raster_path(*R, src, dst, 30.0);
            if (path.empty()) break;
            int from = -1;
            for (int i : comps[main])
                if (R->cell_at(g.nodes[std::size_t(i)].position) == path.front()) from = i;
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
                    if (auto c = R.cell_at(g.nodes[i].position); c >= 0) dst.push_back(c), node_at[c] = int(i);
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

// Whether the graph joins the door's two rooms at all (a node of one and a node of the other in one component).
bool rooms_connected(const NavGraph& g, const DoorInfo& d) {
    const auto cc = node_components(g);
    std::set<int> ca;
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (on_door_storey(g.nodes[i], d) && g.nodes[i].room == d.room_a) ca.insert(cc[i]);
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (on_door_storey(g.nodes[i], d) && g.nodes[i].room == d.room_b && ca.count(cc[i])) return true;
    return false;
}

// Whether a link of the graph joins the door's two rooms directly: from a node of one to a node of the other,
// or through a node in the door itself.
bool door_passed(const NavGraph& g, const DoorInfo& d) {
    std::vector<std::set<int>> rooms_next(g.nodes.size());
    for (const auto& l : g.links) {
        const auto& na = g.nodes[std::size_t(l.a)];
        const auto& nb = g.nodes[std::size_t(l.b)];
        if (!on_door_storey(na, d) || !on_door_storey(nb, d)) continue;
        if ((na.room == d.room_a && nb.room == d.room_b) || (na.room == d.room_b && nb.room == d.room_a)) return true;
        rooms_next[std::size_t(l.a)].insert(nb.room);
        rooms_next[std::size_t(l.b)].insert(na.room);
    }
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
        if (g.nodes[i].door == d.id && rooms_next[i].count(d.room_a) && rooms_next[i].count(d.room_b)) return true;
    return false;
}

// Whether the walls stage has a door 0.6 m wide or more at door d: an opening open to the floor, its line
// within 0.3 m of d's centre, on d's storey.
bool wall_door_at(const std::vector<FloorPlan>* plans, const DoorInfo& d) {
    if (!plans) return false;
    for (const auto& fp : *plans) {
        if (std::abs(d.centre.z() - (fp.floor_z + 1.0)) > 1.2) continue;
        for (const auto& op : fp.openings) {
            if (!op.door || op.s1 - op.s0 < 0.6) continue;
            const auto [a, b] = opening_ends(fp, op);
            if (distance_to_segment(d.centre.head<2>(), a, b) <= 0.3) return true;
        }
    }
    return false;
}

// A door no link passes (closed, too narrow for the agent's clearance, under a lintel below the head, or its
// two rooms joined only the long way round): a door node and links along the cheapest non-wall paths to the
// nearest node of each room (marked via = "door").
void join_through_door(NavGraph& g, const DoorInfo& d, const std::vector<FloorPlan>* plans) {
    // A contact a person could not pass upright or stooping (a gap under a wall, a crack beside a jamb) only
    // when the graph has no other way between its rooms; a door of the walls stage there says it is a door.
    const bool passable = (d.width_m >= 0.6 && d.height_m >= 1.5) || wall_door_at(plans, d);
    if (passable ? door_passed(g, d) : rooms_connected(g, d)) return;
    std::vector<int> in_a, in_b;
    for (std::size_t i = 0; i < g.nodes.size(); ++i) {
        const auto& n = g.nodes[i];
        if (!on_door_storey(n, d)) continue;
        if (n.room == d.room_a) in_a.push_back(int(i));
        if (n.room == d.room_b) in_b.push_back(int(i));
    }
    if (in_a.empty() || in_b.empty()) return;
    const int storey = g.nodes[std::size_t(in_a.front())].storey;
    const NavRaster* R = g.raster(storey);
    if (!R) return;
    const std::int64_t start = door_start(*R, d.centre);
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
            if (auto c = R->cell_at(g.nodes[std::size_t(i)].position); c >= 0) dst.push_back(c), node_at[c] = i;
        auto path = raster_path(*R, {start}, dst, 6.0);
        if (path.empty()) return;
        // The way from the door into a room runs over floor: one that crosses a cell of neither floor nor wall
        // (a crack beside a partition's end that no ray closed, an obstacle) leaves the door by another way
        // than its own, and the two rooms stay apart. In the door's own opening (within half its width and a
        // thick wall's half, 0.35 m, of its centre) what stands over the way is the door's lintel or leaf.
        const double own = d.width_m / 2 + 0.35;
        for (const auto c : path)
            if (R->cls[std::size_t(c)] != 1 && (R->cell_centre(c, 0).head<2>() - d.centre.head<2>()).norm() > own) return;
        ends.push_back(node_at[path.back()]);
        paths.push_back(std::move(path));
    }
    g.nodes.push_back(door);
    const int m = int(g.nodes.size()) - 1;
    for (std::size_t k = 0; k < 2; ++k) add_raster_link(g, *R, m, ends[k], paths[k], "door");
}

// A flight of stairs (or a ramp) seen on a storey's raster: where it starts and where it was last seen
// climbing, and the rooms of the free space above it.
struct Flight {
    int storey = 0;
    Eigen::Vector2d foot = Eigen::Vector2d::Zero(), top = Eigen::Vector2d::Zero();  // plan centroids [m]
    double top_h = 0;  // height of the top above the storey's floor [m]
    std::set<int> rooms;
};

// A surface that climbs from near the floor to above a person's waist in steps a person takes. Cells of the
// storey's raster whose top (DSM) lies 0.1-2.5 m above the floor are joined when they lie within 0.15 m of
// each other (sparse returns leave gaps between a tread's cells) and their tops differ by at most 0.25 m (a
// riser); a part that reaches from below 0.35 m to above 1 m climbs. Its foot is the centroid of its cells
// in its lowest 0.3 m, its top that of its highest 0.3 m; its rooms hold the free space just above at least
// a fifth of its cells. Furniture stands at a few heights with larger jumps between them (seat 0.45, table
// 0.75, cupboard 2 m); a double-height room's upper floor is a gallery's, above the storey's clip; below eye
// level a scanner on the floor sees a flight's treads from above.
std::vector<Flight> flights(const NavGraph& g, const RoomVolume& V, const std::map<int, double>& floor_of) {
    std::vector<Flight> out;
    for (const auto& R : g.rasters) {
        const auto f = floor_of.find(R.storey);
        if (f == floor_of.end()) continue;
        const std::size_t n = R.dsm.size();
        std::vector<std::int64_t> parent(n, -1);
        auto find = [&](std::int64_t x) {
            while (parent[std::size_t(x)] != x) x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
            return x;
        };
        for (std::size_t k = 0; k < n; ++k)
            if (R.cls[k] != 2 && R.dsm[k] >= 0.1f && R.dsm[k] < 2.5f) parent[k] = std::int64_t(k);
        const int reach = std::max(1, int(std::round(0.15 / R.cell)));
        for (int y = 0; y < R.h; ++y)
            for (int x = 0; x < R.w; ++x) {
                const std::size_t k = std::size_t(y) * std::size_t(R.w) + std::size_t(x);
                if (parent[k] < 0) continue;
                for (int dy = 0; dy <= reach; ++dy)
                    for (int dx = -reach; dx <= reach; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if ((dy == 0 && dx <= 0) || xx < 0 || xx >= R.w || yy >= R.h) continue;
                        const std::size_t j = std::size_t(yy) * std::size_t(R.w) + std::size_t(xx);
                        if (parent[j] < 0 || std::abs(R.dsm[j] - R.dsm[k]) > 0.25f) continue;
                        const auto a = find(std::int64_t(k)), b = find(std::int64_t(j));
                        if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
                    }
            }
        std::map<std::int64_t, std::vector<std::size_t>> parts;
        for (std::size_t k = 0; k < n; ++k)
            if (parent[k] >= 0) parts[find(std::int64_t(k))].push_back(k);
        for (const auto& [root, cells] : parts) {
            float lo = 1e9f, hi = -1e9f;
            for (auto k : cells) lo = std::min(lo, R.dsm[k]), hi = std::max(hi, R.dsm[k]);
            if (lo > 0.35f || hi < 1.0f) continue;
            Flight fl;
            fl.storey = R.storey;
            std::size_t n_foot = 0, n_top = 0;
            std::map<int, std::size_t> rooms;
            for (auto k : cells) {
                const Eigen::Vector3d c = R.cell_centre(std::int64_t(k), f->second + R.dsm[k] + 0.15);
                if (R.dsm[k] <= lo + 0.3f) fl.foot += c.head<2>(), ++n_foot;
                if (R.dsm[k] >= hi - 0.3f) fl.top += c.head<2>(), ++n_top;
                const int x = int(std::floor((c.x() - V.origin.x()) / V.voxel)), y = int(std::floor((c.y() - V.origin.y()) / V.voxel)),
                          z = int(std::floor((c.z() - V.origin.z()) / V.voxel));
                if (x < 0 || y < 0 || z < 0 || x >= V.nx || y >= V.ny || z >= V.nz) continue;
                if (const int l = V.label_at(x, y, z); l > 0) ++rooms[l];
            }
            fl.foot /= double(n_foot);
            fl.top /= double(n_top);
            fl.top_h = hi;
            for (const auto& [room, c] : rooms)
                if (5 * c >= cells.size()) fl.rooms.insert(room);
            if (!fl.rooms.empty()) out.push_back(std::move(fl));
        }
    }
    return out;
}

// Stair links (see attach_rooms): a flight on a storey joins it to the storey above when one of its rooms
// reaches that storey — spans it, or touches a room of it through a door of the rooms stage up to 1 m below
// or 0.5 m above the upper floor (a horizontal contact: the stair's opening in the slab, wherever the rooms
// stage cut the stair well). The link runs from the storey's node nearest to the flight's foot (within 2 m)
// over the flight's foot and top to the node above (see below). A double-height room's floor and a gallery
// above it are not joined: no flight climbs there.
void join_storeys(NavGraph& g, const RoomSegmentation& seg) {
    std::map<int, double> floor_of;  // storey -> floor height (nodes stand on it)
    for (const auto& n : g.nodes) floor_of.emplace(n.storey, n.position.z());
    if (seg.volume.label.empty()) return;
    auto on = [&](int room, int st) {
        const auto& r = seg.rooms[std::size_t(room - 1)].storeys;
        return std::find(r.begin(), r.end(), st) != r.end();
    };
    auto add_stair = [&](int a, int b, const Flight& fl) {
        const int storey = fl.storey;
        NavLink l;
        l.a = a;
        l.b = b;
        l.via = "stair";
        // Over the flight as far as it was seen: its foot, its top, then on to the upper node.
        const Eigen::Vector3d pa = g.nodes[std::size_t(a)].position, pb = g.nodes[std::size_t(b)].position;
        l.polyline = {pa, Eigen::Vector3d(fl.foot.x(), fl.foot.y(), pa.z()), Eigen::Vector3d(fl.top.x(), fl.top.y(), pa.z() + fl.top_h), pb};
        const double rise = std::abs(pb.z() - pa.z());
        l.length_m = (pb - pa).head<2>().norm() + 2 * rise;
        l.step_m = rise / std::max(1.0, std::round(rise / 0.175));  // risers of about 17.5 cm
        l.clearance_m = std::numeric_limits<double>::max();
        if (const NavRaster* R = g.raster(storey))
            if (auto cell = R->cell_at(l.polyline[0]); cell >= 0) l.clearance_m = R->clearance[std::size_t(cell)];
        for (int e : {a, b})
            if (g.nodes[std::size_t(e)].kind != "junction" && g.nodes[std::size_t(e)].kind != "door") g.nodes[std::size_t(e)].kind = "stair";
        g.links.push_back(std::move(l));
    };
    std::set<std::pair<int, int>> linked;  // (node below, node above)
    // Stair links end on the skeleton's nodes where the room has one (the open floor's lattice and corner
    // nodes stand anywhere), else on the open floor's.
    auto nearest = [&](int storey, int room, const Eigen::Vector2d& q, double within) {
        int best = -1;
        for (const bool open_floor : {false, true}) {
            double best_d = within;
            for (std::size_t i = 0; i < g.nodes.size(); ++i) {
                const NavNode& nd = g.nodes[i];
                if (nd.storey != storey || nd.open_floor() != open_floor || (room > 0 && nd.room != room)) continue;
                if (const double d = (nd.position.head<2>() - q).norm(); d < best_d) best_d = d, best = int(i);
            }
            if (best >= 0) break;
        }
        return best;
    };
    for (const Flight& fl : flights(g, seg.volume, floor_of)) {
        const auto up = floor_of.find(fl.storey + 1);
        if (up == floor_of.end()) continue;
        for (int r : fl.rooms) {
            // The foot: the flight's room's node nearest to it, else any room's.
            int a = nearest(fl.storey, r, fl.foot, 2.0);
            if (a < 0) a = nearest(fl.storey, 0, fl.foot, 2.0);
            if (a < 0) continue;
            const Eigen::Vector2d pa = g.nodes[std::size_t(a)].position.head<2>();
            // The top: the room's own node on the storey above nearest to the foot's (a stair well the rooms
            // stage kept whole); else, through each contact at the upper floor's level, the node of the room
            // above nearest to it; else the upper node nearest to the foot's within 2.5 m (the stair well's
            // upper part holds no skeleton node: a U-shaped stair arrives above its foot).
            const bool spans = on(r, fl.storey + 1);
            const int own = spans ? nearest(fl.storey + 1, r, pa, 1e9) : -1;
            std::vector<int> tops;
            if (own >= 0) {
                tops.push_back(own);
            } else {
                for (const auto& d : seg.doors) {
                    if ((d.room_a != r && d.room_b != r) || d.centre.z() < up->second - 1.0 || d.centre.z() > up->second + 0.5) continue;
                    const int other = d.room_a == r ? d.room_b : d.room_a;
                    if (on(other, fl.storey + 1)) tops.push_back(nearest(fl.storey + 1, other, d.centre.head<2>(), 1e9));
                }
                if (spans && std::none_of(tops.begin(), tops.end(), [](int b) { return b >= 0; }))
                    tops.push_back(nearest(fl.storey + 1, 0, pa, 2.5));
            }
            for (int b : tops)
                if (b >= 0 && linked.insert({a, b}).second) add_stair(a, b, fl);
        }
    }
}

}  // namespace

void attach_rooms(NavGraph& g, const RoomSegmentation& seg, const std::vector<FloorPlan>* plans) {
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
    link_door_nodes(g, 3.0);
    reach_every_room(g, seg);
    join_within_rooms(g);
    // Doors whose two rooms the graph does not connect (closed, or too narrow for the agent's clearance):
    // a path over the raster's non-wall cells from the door to the nearest node of each room, as links
    // marked via = "door".
    for (const auto& d : seg.doors) join_through_door(g, d, plans);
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
