// Step 1 of the rooms stage: the voxel grid and its occupancy, by ray casting or, without sensor positions,
// from the storeys' interiors; then 1b (unseen_space.cpp). See steps.hpp.
#include "steps.hpp"

#include "indoormap/rooms/unseen_space.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/voxel_traversal.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <array>
#include <atomic>
#include <deque>
#include <limits>

namespace indoormap::rooms::detail {

Grid bounding_grid(const ScanSet& scans, const RoomParams& p, RoomVolume& V) {
    const PointCloud& c = scans.points;
    V.voxel = p.voxel_m;
    const double vox = p.voxel_m;
    Bounds b = c.bounds();
    for (const auto& s : scans.scans)
        if (s.viewpoint) b.extend(s.viewpoint->position);
    const Eigen::Vector3d lo = b.min - Eigen::Vector3d::Constant(2 * vox) - c.origin;  // local
    V.origin = lo + c.origin;
    V.nx = int((b.max.x() - b.min.x()) / vox) + 5;
    V.ny = int((b.max.y() - b.min.y()) / vox) + 5;
    V.nz = int((b.max.z() - b.min.z()) / vox) + 5;
    const std::size_t plane = std::size_t(V.nx) * std::size_t(V.ny);  // columns of the bounding box
    if (plane > std::size_t(std::numeric_limits<std::int32_t>::max()) || plane * std::size_t(V.nz) > 40'000'000'000ull)
        throw UsageError(fmt::format("rooms: a {} by {} by {} voxel grid at {} m; use a larger --voxel", V.nx, V.ny, V.nz, vox));
    return Grid{V, lo, vox, plane, 0, 0, {}};
}

// The columns stored (RoomVolume): with rays, those the rays cross, found on a grid F voxels coarse and
// dilated by one coarse cell (a voxel the fine traversal visits lies on the ray, whose projection the coarse
// traversal follows up to rounding; a fine voxel outside the stored columns is skipped all the same).
// Without rays, every column: the fallback fills each storey's footprint.
void stored_columns(const ScanSet& scans, const RoomParams& p, Context& ctx, Grid& g) {
    RoomVolume& V = g.V;
    const PointCloud& c = scans.points;
    const double vox = g.vox;
    const Eigen::Vector3d& lo = g.lo;
    V.column.assign(g.plane, -1);
    V.xy.clear();
    if (scans.has_sensor_positions()) {
        constexpr int F = 4;
        const int gx = (V.nx + F - 1) / F, gy = (V.ny + F - 1) / F;
        std::vector<std::atomic<std::uint8_t>> crossed(std::size_t(gx) * std::size_t(gy));
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 4096), [&](const auto& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) {
                const auto sp = scans.sensor_position(i);
                if (!sp) continue;
                const Eigen::Vector3d a = *sp - c.origin, e(c.x[i], c.y[i], c.z[i]);
                auto coarse = [&](const Eigen::Vector3d& q) {
                    return std::array<int, 3>{std::clamp(int(std::floor((q.x() - lo.x()) / (F * vox))), 0, gx - 1),
                                              std::clamp(int(std::floor((q.y() - lo.y()) / (F * vox))), 0, gy - 1), 0};
                };
                const Eigen::Vector3d a2(a.x(), a.y(), lo.z() + 0.5 * F * vox), e2(e.x(), e.y(), a2.z());
                const auto ca = coarse(a2), ce = coarse(e2);
                crossed[std::size_t(ce[1]) * std::size_t(gx) + std::size_t(ce[0])].store(1, std::memory_order_relaxed);
                traverse_voxels(a2, e2, lo, F * vox, {gx, gy, 1}, ca, ce, [&](int qx, int qy, int) {
                    crossed[std::size_t(qy) * std::size_t(gx) + std::size_t(qx)].store(1, std::memory_order_relaxed);
                });
            }
            ctx.check_cancelled();
        });
        // Columns no ray crossed but enclosed by crossed ones are stored too: step 1b may find them the
        // unseen part of a storey's interior (a corridor between the fans its doors let the stations see).
        std::vector<std::uint8_t> stored_coarse(crossed.size());
        for (std::size_t k = 0; k < crossed.size(); ++k) stored_coarse[k] = crossed[k].load(std::memory_order_relaxed);
        if (p.unseen_close_m > 0) fill_enclosed_cells(stored_coarse, gx, gy);
        auto near_crossed = [&](int x, int y) {
            const int X = x / F, Y = y / F;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if (X + dx >= 0 && Y + dy >= 0 && X + dx < gx && Y + dy < gy &&
                        stored_coarse[std::size_t(Y + dy) * std::size_t(gx) + std::size_t(X + dx)])
                        return true;
            return false;
        };
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x)
                if (near_crossed(x, y)) {
                    V.column[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)] = std::int32_t(V.xy.size());
                    V.xy.push_back(std::int32_t(std::size_t(y) * std::size_t(V.nx) + std::size_t(x)));
                }
    } else {
        for (std::size_t k = 0; k < g.plane; ++k) V.column[k] = std::int32_t(k), V.xy.push_back(std::int32_t(k));
    }
    g.C = V.xy.size(), g.N = g.C * std::size_t(V.nz);  // stored columns, voxels
    if (g.N > 1'500'000'000ull) throw UsageError(fmt::format("rooms: {} voxels at {} m; use a larger --voxel", g.N, vox));
}

void cast_rays(const ScanSet& scans, const RoomParams& p, Context& ctx, const Grid& g) {
    RoomVolume& V = g.V;
    const PointCloud& c = scans.points;
    const std::size_t N = g.N;
    std::vector<std::atomic<std::uint32_t>> hits(N), misses(N);
    {
        Progress progress(ctx, "rooms: ray casting", c.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 4096), [&](const auto& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) {
                const auto sp = scans.sensor_position(i);
                if (!sp) continue;
                const Eigen::Vector3d a = *sp - c.origin, e(c.x[i], c.y[i], c.z[i]);
                int x, y, z, ex, ey, ez;
                if (!g.cell(e, ex, ey, ez)) continue;
                if (V.stored(ex, ey)) hits[V.index(ex, ey, ez)].fetch_add(1, std::memory_order_relaxed);
                if (!g.cell(a, x, y, z)) continue;
                // Free evidence along the ray, from the sensor to the voxel before the hit.
                traverse_voxels(a, e, g.lo, g.vox, {V.nx, V.ny, V.nz}, {x, y, z}, {ex, ey, ez}, [&](int qx, int qy, int qz) {
                    if (V.stored(qx, qy)) misses[V.index(qx, qy, qz)].fetch_add(1, std::memory_order_relaxed);
                });
            }
            progress.advance(r.size());
            ctx.check_cancelled();
        });
    }
    V.state.assign(N, 0);
    tbb::parallel_for(std::size_t(0), N, [&](std::size_t i) {
        const double h = hits[i].load(), m = misses[i].load();
        // A voxel with returns stays occupied unless rays crossed it many times more (log-odds below
        // `free_log_odds`): rays grazing a surface cross the voxels it lies in without carving it.
        const double L = h * p.hit_log_odds + m * p.miss_log_odds;
        V.state[i] = h > 0 && L > p.free_log_odds ? 2 : (m > 0 ? 1 : 0);
    });
}

namespace {

// The storey's columns where floor or ceiling points were seen (floor at f, ceiling at top, local z).
std::vector<std::uint8_t> floor_or_ceiling_seen(const PointCloud& c, const Grid& g, double f, double top) {
    std::vector<std::uint8_t> mask(g.plane, 0);
    for (std::size_t i = 0; i < c.size(); ++i) {
        const double z = c.z[i];
        if (!((z > f - 0.1 && z < f + 0.1) || (z > top - 0.15 && z < top + 0.1))) continue;
        int x, y, zz;
        if (g.cell(Eigen::Vector3d(c.x[i], c.y[i], z), x, y, zz)) mask[std::size_t(y) * std::size_t(g.V.nx) + std::size_t(x)] = 1;
    }
    return mask;
}

// Closing (dilate, then erode) of the mask by r voxels, with a square element.
void close_mask(std::vector<std::uint8_t>& mask, const RoomVolume& V, int r) {
    const std::size_t plane = mask.size();
    auto morph = [&](bool dilate) {
        std::vector<std::uint8_t> out(plane, 0);
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x) {
                bool any = false, all = true;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        const int X = x + dx, Y = y + dy;
                        const bool v = X >= 0 && Y >= 0 && X < V.nx && Y < V.ny && mask[std::size_t(Y) * std::size_t(V.nx) + std::size_t(X)];
                        any = any || v;
                        all = all && v;
                    }
                out[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)] = dilate ? any : all;
            }
        mask.swap(out);
    };
    morph(true);
    morph(false);
}

// The cells outside the mask reachable from the border outside it (the rest of the mask's complement: holes).
std::vector<std::uint8_t> outside_of(const std::vector<std::uint8_t>& mask, const RoomVolume& V) {
    std::vector<std::uint8_t> outside(mask.size(), 0);
    std::deque<std::size_t> q;
    for (int x = 0; x < V.nx; ++x)
        for (int y : {0, V.ny - 1}) q.push_back(std::size_t(y) * std::size_t(V.nx) + std::size_t(x));
    for (int y = 0; y < V.ny; ++y)
        for (int x : {0, V.nx - 1}) q.push_back(std::size_t(y) * std::size_t(V.nx) + std::size_t(x));
    while (!q.empty()) {
        const std::size_t k = q.front();
        q.pop_front();
        if (mask[k] || outside[k]) continue;
        outside[k] = 1;
        const int x = int(k % std::size_t(V.nx)), y = int(k / std::size_t(V.nx));
        if (x > 0) q.push_back(k - 1);
        if (x + 1 < V.nx) q.push_back(k + 1);
        if (y > 0) q.push_back(k - std::size_t(V.nx));
        if (y + 1 < V.ny) q.push_back(k + std::size_t(V.nx));
    }
    return outside;
}

}  // namespace

// Occupancy without sensor positions: voxels holding points are occupied; free are the voxels between a
// storey's floor and ceiling above its footprint — the columns where floor or ceiling points were seen,
// closed over gaps up to 0.3 m and with enclosed holes (furniture shadows, pillars' lees) filled — and
// everything else unknown. Rooms then come out as with ray casting, except that space seen through windows
// and open doors to the outside is not free.
void interior_occupancy(const PointCloud& c, const std::vector<StoreyInfo>& storeys, const Grid& g) {
    RoomVolume& V = g.V;
    const double vox = g.vox;
    const std::size_t plane = g.plane;
    V.state.assign(g.N, 0);
    for (std::size_t i = 0; i < c.size(); ++i) {
        int x, y, z;
        if (g.cell(Eigen::Vector3d(c.x[i], c.y[i], c.z[i]), x, y, z)) V.state[V.index(x, y, z)] = 2;
    }
    for (const auto& st : storeys) {
        const double f = st.floor_z - c.origin.z(), top = (st.ceiling_z > st.floor_z + 1.0 ? st.ceiling_z : st.floor_z + 2.5) - c.origin.z();
        std::vector<std::uint8_t> mask = floor_or_ceiling_seen(c, g, f, top);
        close_mask(mask, V, std::max(1, int(std::ceil(0.3 / vox / 2))));
        const std::vector<std::uint8_t> outside = outside_of(mask, V);
        const int z0 = std::max(0, int(std::floor((f - g.lo.z()) / vox)) + 1), z1 = std::min(V.nz - 1, int(std::floor((top - g.lo.z()) / vox)) - 1);
        for (int z = z0; z <= z1; ++z)
            for (std::size_t k = 0; k < plane; ++k)
                if (!outside[k] && V.state[std::size_t(z) * plane + k] == 0) V.state[std::size_t(z) * plane + k] = 1;
    }
}

Grid occupancy(const ScanSet& scans, const std::vector<StoreyInfo>& storeys, const RoomParams& p, Context& ctx, RoomVolume& V,
               UnseenVoxels& unseen) {
    Grid g = bounding_grid(scans, p, V);
    stored_columns(scans, p, ctx, g);
    if (scans.has_sensor_positions()) {
        cast_rays(scans, p, ctx, g);
        // 1b. the unseen space of a storey's interior is free (rooms/unseen_space.hpp); it seeds no room.
        free_unseen_interior(V, storeys, p, &unseen);
    } else {
        interior_occupancy(scans.points, storeys, g);
    }
    column_surfaces(scans.points, storeys, g);  // 1c.
    return g;
}

}  // namespace indoormap::rooms::detail
