// Step 8b of the rooms stage: rooms split at the doorways of their plan (include/indoormap/rooms/passages.hpp).
#include "indoormap/rooms/passages.hpp"

#include "band_plan.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace indoormap {

namespace {

struct UnionFind {
    std::vector<int> parent;
    std::vector<float> peak;
    std::vector<std::size_t> size;
    int find(int a) {
        while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
        return a;
    }
    void join(int keep, int gone) {
        parent[std::size_t(gone)] = keep;
        peak[std::size_t(keep)] = std::max(peak[std::size_t(keep)], peak[std::size_t(gone)]);
        size[std::size_t(keep)] += size[std::size_t(gone)];
    }
};

/// Whether stepping from cell (x, y) across a wall of direction (ux, uy), both ways (±n), the walls beside
/// the way end within kMaxWall: the free run along ±u grows past d + kBeyond.
bool walls_end_both_ways(const BandPlan& B, int x, int y, double d, double ux, double uy) {
    constexpr double kMaxWall = 0.8, kBeyond = 0.3;  // [m]
    const double nx = -uy, ny = ux, far = (d + kBeyond) / B.cell, reach = kMaxWall / B.cell;
    for (const double side : {1.0, -1.0}) {
        bool ended = false;
        for (double t = 0; t <= reach && !ended; t += 1.0) {
            const double px = x + side * nx * t, py = y + side * ny * t;
            if (B.occupied_at(px + 0.5, py + 0.5)) break;
            ended = B.free_run(px, py, ux, uy, far + 1) > far && B.free_run(px, py, -ux, -uy, far + 1) > far;
        }
        if (!ended) return false;
    }
    return true;
}

/// Whether the narrowing at cell (x, y), of clearance d [m], is a gap in a wall: for the wall through its
/// nearest occupied cell (a jamb), or the wall across that direction (a door in a corridor's side, whose
/// nearest obstacle may be the corridor's far wall), stepping through the gap the walls beside the way end on
/// both sides within a wall's thickness. In a corridor, or between a shelf and a wall, they go on.
bool wall_gap(const BandPlan& B, int x, int y, double d) {
    const int R = int(std::ceil(d / B.cell)) + 1;
    double best = 1e300, ax = 0, ay = 0;
    for (int dy = -R; dy <= R; ++dy)
        for (int dx = -R; dx <= R; ++dx)
            if (B.occupied_at(x + dx, y + dy) && dx * dx + dy * dy < best) best = dx * dx + dy * dy, ax = dx, ay = dy;
    if (best > 1e299 || best == 0) return false;
    const double len = std::sqrt(best), ux = ax / len, uy = ay / len;
    return walls_end_both_ways(B, x, y, d, ux, uy) || walls_end_both_ways(B, x, y, d, -uy, ux);
}

/// The cells of one room, flooded from their clearance maxima down (a watershed of the clearance): where two
/// floods meet, they are one when the meeting cell's clearance is at least `ratio` of the lower of their two
/// peaks (a bump of the walls, a corridor's joint) and stay apart when it is narrower (a doorway). Returns a
/// region per cell of `cells` (0-based, dense).
std::vector<int> flood_regions(const BandPlan& B, const std::vector<std::size_t>& cells, const RoomParams& p) {
    std::vector<std::size_t> order(cells.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        const float da = B.clearance[cells[a]], db = B.clearance[cells[b]];
        return da != db ? da > db : cells[a] < cells[b];
    });
    std::map<std::size_t, int> slot;  // cell -> index into cells
    for (std::size_t i = 0; i < cells.size(); ++i) slot[cells[i]] = int(i);
    UnionFind uf{std::vector<int>(cells.size()), std::vector<float>(cells.size(), 0.0f), std::vector<std::size_t>(cells.size(), 1)};
    std::vector<char> done(cells.size(), 0);
    std::vector<std::pair<int, int>> apart;  // floods kept apart at their saddle
    const double min_peak = p.passage_min_peak_m;
    for (const std::size_t i : order) {
        const std::size_t c = cells[i];
        const float d = B.clearance[c];
        uf.parent[i] = int(i);
        uf.peak[i] = d;
        done[i] = 1;
        const int x = int(c % std::size_t(B.nx)), y = int(c / std::size_t(B.nx));
        // The cell drains to its steepest neighbour (the highest clearance among those already flooded), so
        // that where two floods stay apart the border runs through the saddle, not along the walls' margins.
        std::vector<int> roots;
        int steepest = -1;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if ((dx | dy) == 0 || x + dx < 0 || y + dy < 0 || x + dx >= B.nx || y + dy >= B.ny) continue;
                const auto it = slot.find(std::size_t(y + dy) * std::size_t(B.nx) + std::size_t(x + dx));
                if (it == slot.end() || !done[std::size_t(it->second)]) continue;
                if (steepest < 0 || B.clearance[cells[std::size_t(it->second)]] > B.clearance[cells[std::size_t(steepest)]]) steepest = it->second;
                const int r = uf.find(it->second);
                if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
            }
        if (roots.empty()) continue;
        std::swap(*std::find(roots.begin(), roots.end(), uf.find(steepest)), roots[0]);
        uf.join(roots[0], int(i));
        for (std::size_t r = 1; r < roots.size(); ++r) {
            const int ra = uf.find(roots[0]), rb = uf.find(roots[r]);
            if (ra == rb) continue;
            bool kept_apart = false;  // decided at an earlier contact of the two (their saddle)
            for (const auto& [u, v] : apart) kept_apart = kept_apart || (uf.find(u) == ra && uf.find(v) == rb) || (uf.find(u) == rb && uf.find(v) == ra);
            if (kept_apart) continue;
            const float lower = std::min(uf.peak[std::size_t(ra)], uf.peak[std::size_t(rb)]);
            const double ratio = wall_gap(B, x, y, d) ? p.passage_ratio : p.passage_pinch_ratio;
            if (lower < min_peak || d >= ratio * lower) uf.join(ra, rb);
            else apart.emplace_back(ra, rb);
        }
    }
    std::vector<int> region(cells.size(), -1);
    std::map<int, int> dense;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        const auto [it, fresh] = dense.try_emplace(uf.find(int(i)), int(dense.size()));
        region[i] = it->second;
    }
    return region;
}

/// Weak regions (under min_cells, or, when `witnessed` is given, with no cell of it) join the neighbouring
/// region they share the longest border with, smallest first. A region no sensor stood in that passes into
/// another room more widely than into any region of its own (the highest saddle of the clearance on its border:
/// a piece of a corridor whose station is elsewhere, joined to this room through a door) leaves it instead:
/// returns those regions (join_left_pieces then joins each to the room it passes into most widely).
std::vector<int> absorb_weak(const BandPlan& B, std::int32_t room, const std::vector<std::size_t>& cells, std::vector<int>& region,
                             double min_cells, const std::vector<std::uint8_t>* witnessed) {
    std::map<std::size_t, int> slot;
    for (std::size_t i = 0; i < cells.size(); ++i) slot[cells[i]] = int(i);
    std::vector<int> leaving;
    for (;;) {
        std::map<int, std::size_t> size;
        for (const int r : region) ++size[r];
        if (size.size() < 2) return leaving;
        std::map<int, bool> seen_from;
        if (witnessed)
            for (std::size_t i = 0; i < cells.size(); ++i) seen_from[region[i]] = seen_from[region[i]] || (*witnessed)[cells[i]];
        int small = -1;
        for (const auto& [r, n] : size)
            if ((double(n) < min_cells || (witnessed && !seen_from[r])) && (small < 0 || n < size[small]) &&
                std::find(leaving.begin(), leaving.end(), r) == leaving.end())
                small = r;
        if (small < 0) return leaving;
        std::map<int, int> border;              // regions of the room
        float inside = 0, beyond = 0;           // the highest saddle into a region of the room, into another room
        for (std::size_t i = 0; i < cells.size(); ++i) {
            if (region[i] != small) continue;
            B.for_each_side(cells[i], [&](std::size_t n) {
                const auto it = slot.find(n);
                const float saddle = std::min(B.clearance[cells[i]], B.clearance[n]);
                if (it != slot.end() && region[std::size_t(it->second)] != small) {
                    ++border[region[std::size_t(it->second)]];
                    inside = std::max(inside, saddle);
                } else if (it == slot.end() && B.room[n] > 0 && B.room[n] != room && B.free(n)) {
                    beyond = std::max(beyond, saddle);
                }
            });
        }
        int into = -1;
        for (const auto& [r, n] : border)
            if (into < 0 || n > border[into]) into = r;
        if (witnessed && !seen_from[small] && double(size[small]) >= min_cells && beyond > inside) {
            leaving.push_back(small);
            continue;
        }
        if (into < 0) {  // touches no other region of the room (8-connected only): leave it to the largest
            for (const auto& [r, n] : size)
                if (r != small && (into < 0 || n > size[into])) into = r;
        }
        for (int& r : region)
            if (r == small) r = into;
    }
}

/// A room no sensor stood in that passes into another room as widely as it is wide inside (its highest saddle
/// into a neighbour at least 0.9 of its own clearance peak: no doorway between them) is a piece of that space,
/// cut where it runs on (a corridor's piece beyond a wall line drawn across it). A closet seen through its door
/// narrows there and stays a room.
bool piece_of_a_wider_space(const BandPlan& B, std::int32_t room, const std::vector<std::size_t>& cells,
                            const std::vector<std::uint8_t>& witnessed) {
    float peak = 0, beyond = 0;
    for (const std::size_t c : cells) {
        if (witnessed[c]) return false;
        peak = std::max(peak, B.clearance[c]);
        B.for_each_side(c, [&](std::size_t n) {
            if (B.room[n] > 0 && B.room[n] != room && B.free(n)) beyond = std::max(beyond, std::min(B.clearance[c], B.clearance[n]));
        });
    }
    return peak > 0 && beyond >= 0.9f * peak;
}

/// The pieces that left their rooms (labels in `left`), each joined to the room (or piece) it passes into most
/// widely (the highest saddle of the clearance on their border) on the storey's band, smallest first; a piece
/// that borders none stays a room.
void join_left_pieces(RoomVolume& V, int z0, int z1, const std::vector<int>& left) {
    if (left.empty()) return;
    const BandPlan B = band_plan(V, z0, z1);
    std::map<int, int> into;  // piece -> label it joins
    std::map<int, std::map<std::int32_t, float>> border;  // piece -> neighbour -> highest saddle
    std::map<int, std::size_t> size;
    for (int l : left) border[l], size[l] = 0;
    for (std::size_t c = 0; c < B.room.size(); ++c) {
        const auto it = border.find(B.room[c]);
        if (it == border.end() || !B.free(c)) continue;
        ++size[B.room[c]];
        B.for_each_side(c, [&](std::size_t n) {
            if (B.room[n] > 0 && B.room[n] != B.room[c] && B.free(n)) {
                float& saddle = it->second[B.room[n]];
                saddle = std::max(saddle, std::min(B.clearance[c], B.clearance[n]));
            }
        });
    }
    std::vector<int> order(left);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return size[a] != size[b] ? size[a] < size[b] : a < b; });
    auto find = [&](int l) {
        while (into.count(l)) l = into[l];
        return l;
    };
    for (int l : order) {
        std::map<std::int32_t, float> by;  // the saddle by the label each neighbour is now part of
        for (const auto& [n, k] : border[l])
            if (find(n) != l) by[find(n)] = std::max(by[find(n)], k);
        int best = 0;
        float most = 0;
        for (const auto& [n, k] : by)
            if (k > most) best = n, most = k;
        if (best > 0) into[l] = best;
    }
    if (into.empty()) return;
    for (auto& l : V.label)
        if (l > 0 && into.count(l)) l = find(l);
}

}  // namespace

int split_at_passages(RoomVolume& V, const std::vector<StoreyInfo>& storeys, const RoomParams& p, int next,
                      const std::vector<Eigen::Vector3d>& sensors) {
    if (!(p.passage_ratio > 0) || storeys.empty() || sensors.empty()) return next;
    const double vox = V.voxel;
    const std::size_t N = V.label.size();
    // A room is split only on a storey that holds all of it: rooms over storeys (stair wells) are left alone.
    std::vector<int> z_lo(std::size_t(next), V.nz), z_hi(std::size_t(next), -1);
    const std::size_t L = V.layer();
    for (std::size_t k = 0; k < N; ++k)
        if (const int l = V.label[k]; l > 0) {
            const int z = int(k / L);
            z_lo[std::size_t(l)] = std::min(z_lo[std::size_t(l)], z);
            z_hi[std::size_t(l)] = std::max(z_hi[std::size_t(l)], z);
        }
    for (const auto& st : storeys) {
        int z0, z1;
        if (!band_layers(V, st, z0, z1)) continue;
        const int s_lo = int(std::floor((st.z_min - V.origin.z()) / vox)), s_hi = int(std::ceil((st.z_max - V.origin.z()) / vox));
        const BandPlan B = band_plan(V, z0, z1);
        // The columns a sensor stood in on this storey, and those beside them.
        std::vector<std::uint8_t> witnessed(B.state.size(), 0);
        for (const auto& q : sensors) {
            if (q.z() < st.z_min || q.z() >= st.z_max) continue;
            const int sx = int(std::floor((q.x() - V.origin.x()) / vox)), sy = int(std::floor((q.y() - V.origin.y()) / vox));
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if (sx + dx >= 0 && sy + dy >= 0 && sx + dx < B.nx && sy + dy < B.ny) witnessed[std::size_t(sy + dy) * std::size_t(B.nx) + std::size_t(sx + dx)] = 1;
        }
        std::map<std::int32_t, std::vector<std::size_t>> cells_of;
        for (std::size_t c = 0; c < B.room.size(); ++c)
            if (B.room[c] > 0) cells_of[B.room[c]].push_back(c);
        // Each room's voxels (in increasing order), gathered once for the storey, not once per room.
        std::map<std::int32_t, std::vector<std::size_t>> voxels_of;
        for (std::size_t k = 0; k < N; ++k)
            if (V.label[k] > 0 && cells_of.count(V.label[k])) voxels_of[V.label[k]].push_back(k);
        std::vector<int> left;  // labels of the pieces that left their rooms
        for (const auto& [room, cells] : cells_of) {
            if (z_lo[std::size_t(room)] < s_lo || z_hi[std::size_t(room)] > s_hi) continue;
            std::vector<int> region = flood_regions(B, cells, p);
            const std::vector<int> leaving = absorb_weak(B, room, cells, region, p.min_part_m2 / (vox * vox), &witnessed);
            if (*std::max_element(region.begin(), region.end()) == 0) {
                if (piece_of_a_wider_space(B, room, cells, witnessed)) left.push_back(room);
                continue;
            }
            // Every column of the room takes the region of the nearest band cell of it (a breadth-first flood
            // over the room's columns), so voxels above, below and beside the band follow.
            std::vector<int> col_region(B.room.size(), -1);
            std::vector<std::size_t> queue;
            for (std::size_t i = 0; i < cells.size(); ++i) {
                col_region[cells[i]] = region[i];
                queue.push_back(cells[i]);
            }
            const std::vector<std::size_t>& voxels = voxels_of[room];
            auto column_of = [&](std::size_t k) { return V.column.empty() ? k % L : std::size_t(V.xy[k % L]); };
            std::vector<char> in_room(B.room.size(), 0);
            for (const std::size_t k : voxels) in_room[column_of(k)] = 1;
            for (std::size_t q = 0; q < queue.size(); ++q) {
                B.for_each_side(queue[q], [&](std::size_t n) {
                    if (in_room[n] && col_region[n] < 0) {
                        col_region[n] = col_region[queue[q]];
                        queue.push_back(n);
                    }
                });
            }
            std::map<int, int> id;  // region -> label: region 0 keeps the room's
            for (const std::size_t k : voxels) {
                const int r = col_region[column_of(k)];
                if (r <= 0) continue;
                auto [it, fresh] = id.try_emplace(r, next);
                if (fresh) ++next;
                V.label[k] = it->second;
            }
            for (const int r : leaving)
                if (r == 0) left.push_back(room);
                else if (const auto f = id.find(r); f != id.end()) left.push_back(f->second);
        }
        join_left_pieces(V, z0, z1, left);
    }
    return next;
}

}  // namespace indoormap
