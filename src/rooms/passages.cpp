// Step 8b of the rooms stage: rooms split at the doorways of their plan (include/indoormap/rooms/passages.hpp).
#include "indoormap/rooms/passages.hpp"

#include "indoormap/core/distance_transform.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace indoormap {

namespace {

constexpr double kBandFrom = 1.0, kBandTo = 1.8;  // the band's bottom and top above the floor [m]

/// A storey's plan at the height of a person's shoulders: per column (x, y) of the volume, whether the band
/// is free (a free voxel and no occupied one), and the room most of its free voxels belong to.
struct BandPlan {
    int nx = 0, ny = 0;
    std::vector<std::uint8_t> free;
    std::vector<std::int32_t> room;
    std::vector<float> clearance;  ///< to the nearest column that is not free [m]
};

BandPlan band_plan(const RoomVolume& V, int z0, int z1) {
    BandPlan B;
    B.nx = V.nx;
    B.ny = V.ny;
    const std::size_t n = std::size_t(V.nx) * std::size_t(V.ny);
    B.free.assign(n, 0);
    B.room.assign(n, 0);
    std::vector<std::uint8_t> occupied_band(n, 0);
    for (int y = 0; y < V.ny; ++y)
        for (int x = 0; x < V.nx; ++x) {
            if (!V.stored(x, y)) continue;
            bool any_free = false, occupied = false;
            std::map<std::int32_t, int> votes;
            for (int z = z0; z <= z1; ++z) {
                const std::size_t k = V.index(x, y, z);
                occupied = occupied || V.state[k] == 2;
                if (V.state[k] == 1) {
                    any_free = true;
                    if (V.label[k] > 0) ++votes[V.label[k]];
                }
            }
            const std::size_t c = std::size_t(y) * std::size_t(V.nx) + std::size_t(x);
            B.free[c] = any_free && !occupied;
            occupied_band[c] = occupied;
            if (B.free[c] && !votes.empty())
                B.room[c] = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first;
        }
    // Clearance to what the band saw occupied: unknown columns (a corridor seen from far away, the space
    // behind a wall) are no obstacle, or every patch a station did not see would be a narrowing.
    B.clearance.resize(n);
    for (std::size_t c = 0; c < n; ++c) B.clearance[c] = occupied_band[c] ? 0.0f : 1e20f;
    squared_edt_2d(B.clearance.data(), std::size_t(V.nx), std::size_t(V.ny));
    for (auto& d : B.clearance) d = std::sqrt(d) * float(V.voxel);
    return B;
}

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
            const float lower = std::min(uf.peak[std::size_t(roots[0])], uf.peak[std::size_t(roots[r])]);
            if (lower < min_peak || d >= p.passage_ratio * lower) uf.join(roots[0], roots[r]);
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

/// Regions under min_area join the neighbouring region they share the longest border with, smallest first.
void absorb_small(const BandPlan& B, const std::vector<std::size_t>& cells, std::vector<int>& region, double min_cells) {
    std::map<std::size_t, int> slot;
    for (std::size_t i = 0; i < cells.size(); ++i) slot[cells[i]] = int(i);
    for (;;) {
        std::map<int, std::size_t> size;
        for (const int r : region) ++size[r];
        if (size.size() < 2) return;
        int small = -1;
        for (const auto& [r, n] : size)
            if (double(n) < min_cells && (small < 0 || n < size[small])) small = r;
        if (small < 0) return;
        std::map<int, int> border;
        for (std::size_t i = 0; i < cells.size(); ++i) {
            if (region[i] != small) continue;
            const int x = int(cells[i] % std::size_t(B.nx)), y = int(cells[i] / std::size_t(B.nx));
            for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                if (x + dx < 0 || y + dy < 0 || x + dx >= B.nx || y + dy >= B.ny) continue;
                const auto it = slot.find(std::size_t(y + dy) * std::size_t(B.nx) + std::size_t(x + dx));
                if (it != slot.end() && region[std::size_t(it->second)] != small) ++border[region[std::size_t(it->second)]];
            }
        }
        int into = -1;
        for (const auto& [r, n] : border)
            if (into < 0 || n > border[into]) into = r;
        if (into < 0) {  // touches no other region of the room (8-connected only): leave it to the largest
            for (const auto& [r, n] : size)
                if (r != small && (into < 0 || n > size[into])) into = r;
        }
        for (int& r : region)
            if (r == small) r = into;
    }
}

}  // namespace

int split_at_passages(RoomVolume& V, const std::vector<StoreyInfo>& storeys, const RoomParams& p, int next) {
    if (!(p.passage_ratio > 0) || storeys.empty()) return next;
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
        const double top = std::min(st.floor_z + kBandTo, st.ceiling_z - 0.1);
        const int z0 = std::max(0, int(std::floor((st.floor_z + kBandFrom - V.origin.z()) / vox)));
        const int z1 = std::min(V.nz - 1, int(std::floor((top - V.origin.z()) / vox)));
        if (z1 < z0) continue;
        const int s_lo = int(std::floor((st.z_min - V.origin.z()) / vox)), s_hi = int(std::ceil((st.z_max - V.origin.z()) / vox));
        const BandPlan B = band_plan(V, z0, z1);
        std::map<std::int32_t, std::vector<std::size_t>> cells_of;
        for (std::size_t c = 0; c < B.room.size(); ++c)
            if (B.room[c] > 0) cells_of[B.room[c]].push_back(c);
        for (const auto& [room, cells] : cells_of) {
            if (z_lo[std::size_t(room)] < s_lo || z_hi[std::size_t(room)] > s_hi) continue;
            std::vector<int> region = flood_regions(B, cells, p);
            absorb_small(B, cells, region, p.min_part_m2 / (vox * vox));
            if (*std::max_element(region.begin(), region.end()) == 0) continue;
            // Every column of the room takes the region of the nearest band cell of it (a breadth-first flood
            // over the room's columns), so voxels above, below and beside the band follow.
            std::vector<int> col_region(B.room.size(), -1);
            std::vector<std::size_t> queue;
            for (std::size_t i = 0; i < cells.size(); ++i) {
                col_region[cells[i]] = region[i];
                queue.push_back(cells[i]);
            }
            std::vector<char> in_room(B.room.size(), 0);
            for (std::size_t k = 0; k < N; ++k)
                if (V.label[k] == room) in_room[V.column.empty() ? k % L : std::size_t(V.xy[k % L])] = 1;
            for (std::size_t q = 0; q < queue.size(); ++q) {
                const int x = int(queue[q] % std::size_t(B.nx)), y = int(queue[q] / std::size_t(B.nx));
                for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                    if (x + dx < 0 || y + dy < 0 || x + dx >= B.nx || y + dy >= B.ny) continue;
                    const std::size_t n = std::size_t(y + dy) * std::size_t(B.nx) + std::size_t(x + dx);
                    if (in_room[n] && col_region[n] < 0) {
                        col_region[n] = col_region[queue[q]];
                        queue.push_back(n);
                    }
                }
            }
            std::map<int, int> id;  // region -> label: region 0 keeps the room's
            for (std::size_t k = 0; k < N; ++k) {
                if (V.label[k] != room) continue;
                const int r = col_region[V.column.empty() ? k % L : std::size_t(V.xy[k % L])];
                if (r <= 0) continue;
                auto [it, fresh] = id.try_emplace(r, next);
                if (fresh) ++next;
                V.label[k] = it->second;
            }
        }
    }
    return next;
}

}  // namespace indoormap
