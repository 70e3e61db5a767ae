// Step 1b of the rooms stage: the unseen interior of a storey is free (include/indoormap/rooms/unseen_space.hpp).
#include "indoormap/rooms/unseen_space.hpp"

#include "band_plan.hpp"
#include "indoormap/core/distance_transform.hpp"
#include "indoormap/core/grid_flood.hpp"

#include <cmath>

namespace indoormap {

namespace {

/// Cells within r cells of a set cell of `mask` (r² compared with the squared distance transform).
std::vector<std::uint8_t> within(const std::vector<std::uint8_t>& mask, int w, int h, double r) {
    std::vector<float> d(mask.size());
    for (std::size_t c = 0; c < mask.size(); ++c) d[c] = mask[c] ? 0.0f : 1e20f;
    squared_edt_2d(d.data(), std::size_t(w), std::size_t(h));
    std::vector<std::uint8_t> out(mask.size());
    for (std::size_t c = 0; c < mask.size(); ++c) out[c] = d[c] <= float(r * r);
    return out;
}

/// Unknown columns outside the widened walls that a flood from the border, from columns no ray crossed, or
/// (when `from_free`) from free columns reaches.
std::vector<std::uint8_t> reached(const RoomVolume& V, const BandPlan& B, const std::vector<std::uint8_t>& walls, bool from_free) {
    const int w = B.nx, h = B.ny;
    std::vector<std::size_t> seeds;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t c = std::size_t(y) * std::size_t(w) + std::size_t(x);
            if (from_free ? B.state[c] == 1 : (!V.stored(x, y) || x == 0 || y == 0 || x == w - 1 || y == h - 1)) seeds.push_back(c);
        }
    std::vector<std::uint8_t> seen(B.state.size(), 0);
    flood4(w, h, seeds, seen, [&](std::size_t c) {
        return V.stored(int(c % std::size_t(w)), int(c / std::size_t(w))) && !walls[c] && B.state[c] == 0;
    });
    return seen;
}

/// Unknown cells that lie in line between two free cells at most `span` cells apart, over unknown cells outside
/// the widened walls, in one of eight directions (every 22.5°): the gap between two fans of free space in a
/// corridor, not the inside of a solid block that free space touches on one side only. Two sweeps per direction
/// give each cell its distance to the nearest free cell behind and ahead of it.
std::vector<std::uint8_t> between_free(const BandPlan& B, const std::vector<std::uint8_t>& walls, double span) {
    const int w = B.nx, h = B.ny;
    const std::size_t n = std::size_t(w) * std::size_t(h);
    constexpr float inf = 1e30f;
    std::vector<std::uint8_t> out(n, 0);
    std::vector<float> ahead(n), behind(n);
    auto sweep = [&](int dx, int dy, std::vector<float>& d) {
        const float step = float(std::hypot(dx, dy));
        for (int k = 0; k < h; ++k) {
            const int y = dy > 0 ? k : h - 1 - k;
            for (int j = 0; j < w; ++j) {
                const int x = dx > 0 ? j : w - 1 - j;
                const std::size_t c = std::size_t(y) * std::size_t(w) + std::size_t(x);
                if (B.state[c] == 1) d[c] = 0.0f;
                else if (B.state[c] == 2 || walls[c]) d[c] = inf;
                else if (const int px = x - dx, py = y - dy; px < 0 || py < 0 || px >= w || py >= h) d[c] = inf;
                else d[c] = d[std::size_t(py) * std::size_t(w) + std::size_t(px)] + step;
            }
        }
    };
    for (const auto& [dx, dy] : {std::pair{1, 0}, {0, 1}, {1, 1}, {1, -1}, {2, 1}, {1, 2}, {2, -1}, {1, -2}}) {
        sweep(dx, dy, behind);
        sweep(-dx, -dy, ahead);
        for (std::size_t c = 0; c < n; ++c) out[c] |= B.state[c] == 0 && behind[c] + ahead[c] <= float(span);
    }
    return out;
}

/// Clears the set cells of `mask` whose 4-connected component is larger than `max_cells` and not `keep`: a
/// pocket of unseen space is the shadow of a room's corner, a larger one only where it lies between seen space.
void small_pockets_or(std::vector<std::uint8_t>& mask, const std::vector<std::uint8_t>& keep, int w, int h, std::size_t max_cells) {
    std::vector<std::uint8_t> done(mask.size(), 0);
    for (std::size_t s = 0; s < mask.size(); ++s) {
        if (!mask[s] || done[s]) continue;
        const auto part = flood4(w, h, {s}, done, [&](std::size_t c) { return mask[c] != 0; });
        if (part.size() > max_cells)
            for (const std::size_t c : part) mask[c] = keep[c];
    }
}

}  // namespace

void fill_enclosed_cells(std::vector<std::uint8_t>& mask, int w, int h) {
    std::vector<std::size_t> border;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if ((x == 0 || y == 0 || x == w - 1 || y == h - 1) && !mask[std::size_t(y) * std::size_t(w) + std::size_t(x)])
                border.push_back(std::size_t(y) * std::size_t(w) + std::size_t(x));
    std::vector<std::uint8_t> out(mask.size(), 0);
    flood4(w, h, border, out, [&](std::size_t c) { return !mask[c]; });
    for (std::size_t c = 0; c < mask.size(); ++c) mask[c] = mask[c] || !out[c];
}

std::size_t free_unseen_interior(RoomVolume& V, const std::vector<StoreyInfo>& storeys, const RoomParams& p,
                                 std::vector<std::uint8_t>* freed_mask) {
    if (freed_mask) freed_mask->assign(V.state.size(), 0);
    if (!(p.unseen_close_m > 0)) return 0;
    const double vox = V.voxel;
    std::size_t freed = 0;
    for (const auto& st : storeys) {
        int z0, z1;
        if (!band_layers(V, st, z0, z1)) continue;
        const BandPlan B = band_plan(V, z0, z1);
        // Walls widened by r: a wall seen in pieces (gaps up to 2r) is a barrier to the floods; the unseen
        // interior is what a flood from free space reaches and one from the outside does not, widened by r
        // again up to the walls.
        const double r = p.unseen_close_m / vox;
        std::vector<std::uint8_t> occupied(B.state.size());
        for (std::size_t c = 0; c < occupied.size(); ++c) occupied[c] = B.state[c] == 2;
        const auto walls = within(occupied, B.nx, B.ny, r);
        const auto outside = reached(V, B, walls, false), inside = reached(V, B, walls, true);
        const auto between = between_free(B, walls, p.unseen_span_m / vox);
        std::vector<std::uint8_t> interior(B.state.size());
        for (std::size_t c = 0; c < interior.size(); ++c) interior[c] = B.state[c] == 0 && inside[c] && !outside[c];
        small_pockets_or(interior, between, B.nx, B.ny, std::size_t(p.unseen_pocket_m2 / (vox * vox)));
        const auto unseen = within(interior, B.nx, B.ny, r);
        const int f = std::max(0, int(std::floor((st.floor_z - V.origin.z()) / vox)) + 1);
        const int t = std::min(V.nz - 1, int(std::floor((st.ceiling_z - V.origin.z()) / vox)) - 1);
        for (int y = 0; y < B.ny; ++y)
            for (int x = 0; x < B.nx; ++x) {
                const std::size_t c = std::size_t(y) * std::size_t(B.nx) + std::size_t(x);
                if (B.state[c] != 0 || !unseen[c] || !V.stored(x, y)) continue;
                for (int z = f; z <= t; ++z)
                    if (std::uint8_t& s = V.state[V.index(x, y, z)]; s == 0) {
                        s = 1;
                        if (freed_mask) (*freed_mask)[V.index(x, y, z)] = 1;
                        ++freed;
                    }
            }
    }
    return freed;
}

}  // namespace indoormap
