#include "indoormap/rooms/rooms.hpp"

#include "indoormap/rooms/passages.hpp"
#include "indoormap/rooms/station_rooms.hpp"
#include "indoormap/rooms/unseen_space.hpp"

#include "indoormap/core/distance_transform.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/core/geometry2d.hpp"
#include "indoormap/core/voxel_traversal.hpp"

#include <Eigen/Dense>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

namespace indoormap {

namespace {

double since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Union-find over labels 0..n-1. A join keeps the smaller root, so a group is named by its smallest label.
class LabelSets {
public:
    explicit LabelSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
    int find(int a) {
        while (parent_[std::size_t(a)] != a) {
            parent_[std::size_t(a)] = parent_[std::size_t(parent_[std::size_t(a)])];
            a = parent_[std::size_t(a)];
        }
        return a;
    }
    /// False when a and b were one group already.
    bool join(int a, int b) {
        a = find(a), b = find(b);
        if (a == b) return false;
        parent_[std::size_t(std::max(a, b))] = std::min(a, b);
        return true;
    }

private:
    std::vector<int> parent_;
};

// Hash key of an integer cell (each coordinate within ±2^20).
std::uint64_t cell_key(int x, int y, int z) {
    return (std::uint64_t(x + (1 << 20)) << 42) | (std::uint64_t(y + (1 << 20)) << 21) | std::uint64_t(z + (1 << 20));
}


// Occupancy without sensor positions: voxels holding points are occupied; free are the voxels between a
// storey's floor and ceiling above its footprint — the columns where floor or ceiling points were seen,
// closed over gaps up to 0.3 m and with enclosed holes (furniture shadows, pillars' lees) filled — and
// everything else unknown. Rooms then come out as with ray casting, except that space seen through windows
// and open doors to the outside is not free.
template <class Cell>
void interior_occupancy(const PointCloud& c, const std::vector<StoreyInfo>& storeys, const Eigen::Vector3d& lo, RoomVolume& V, Cell&& cell) {
    const double vox = V.voxel;
    const std::size_t plane = std::size_t(V.nx) * std::size_t(V.ny);
    for (std::size_t i = 0; i < c.size(); ++i) {
        int x, y, z;
        if (cell(Eigen::Vector3d(c.x[i], c.y[i], c.z[i]), x, y, z)) V.state[V.index(x, y, z)] = 2;
    }
    for (const auto& st : storeys) {
        const double f = st.floor_z - c.origin.z(), top = (st.ceiling_z > st.floor_z + 1.0 ? st.ceiling_z : st.floor_z + 2.5) - c.origin.z();
        std::vector<std::uint8_t> mask(plane, 0);
        for (std::size_t i = 0; i < c.size(); ++i) {
            const double z = c.z[i];
            if (!((z > f - 0.1 && z < f + 0.1) || (z > top - 0.15 && z < top + 0.1))) continue;
            int x, y, zz;
            if (cell(Eigen::Vector3d(c.x[i], c.y[i], z), x, y, zz)) mask[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)] = 1;
        }
        // Closing (dilate, then erode) by r voxels, with a square element.
        const int r = std::max(1, int(std::ceil(0.3 / vox / 2)));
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
        // Holes: cells not reachable from the border outside the mask.
        std::vector<std::uint8_t> outside(plane, 0);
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
        const int z0 = std::max(0, int(std::floor((f - lo.z()) / vox)) + 1), z1 = std::min(V.nz - 1, int(std::floor((top - lo.z()) / vox)) - 1);
        for (int z = z0; z <= z1; ++z)
            for (std::size_t k = 0; k < plane; ++k)
                if (!outside[k] && V.state[std::size_t(z) * plane + k] == 0) V.state[std::size_t(z) * plane + k] = 1;
    }
}

}  // namespace

RoomSegmentation segment_rooms(const ScanSet& scans, const std::vector<StoreyInfo>& storeys, const RoomParams& p, Context& ctx,
                               const std::vector<FloorPlan>* plans) {
    if (!(p.voxel_m > 0)) throw UsageError("rooms: voxel must be positive");
    if (!(p.door_width_m > 0)) throw UsageError("rooms: door width must be positive");
    if (!(p.overlap >= 0)) throw UsageError("rooms: overlap must not be negative");
    if (!(p.min_sphere_m >= 0)) throw UsageError("rooms: min sphere must not be negative");
    if (!(p.wall_door_max_m >= 0) || !(p.min_part_m2 >= 0) || !(p.face_join_m >= 0))
        throw UsageError("rooms: wall door width, face join width and part area must not be negative");
    const PointCloud& c = scans.points;
    const bool rays = scans.has_sensor_positions();
    if (!rays)
        ctx.log().warn("rooms: no viewpoints or trajectory: free space is taken as each storey's interior between its floor and "
                       "ceiling (docs/rooms.md); give --viewpoints or --trajectory for ray casting");
    auto timer = ctx.timer("rooms");
    RoomSegmentation out;
    RoomVolume& V = out.volume;
    V.voxel = p.voxel_m;
    const double vox = p.voxel_m;

    // ---- 1. occupancy -------------------------------------------------------------------------------------
    auto t0 = std::chrono::steady_clock::now();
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
    auto cell = [&](const Eigen::Vector3d& q, int& x, int& y, int& z) {
        x = int(std::floor((q.x() - lo.x()) / vox));
        y = int(std::floor((q.y() - lo.y()) / vox));
        z = int(std::floor((q.z() - lo.z()) / vox));
        return x >= 0 && y >= 0 && z >= 0 && x < V.nx && y < V.ny && z < V.nz;
    };
    // The columns stored (RoomVolume): with rays, those the rays cross, found on a grid F voxels coarse and
    // dilated by one coarse cell (a voxel the fine traversal visits lies on the ray, whose projection the coarse
    // traversal follows up to rounding; a fine voxel outside the stored columns is skipped all the same).
    // Without rays, every column: the fallback fills each storey's footprint.
    V.column.assign(plane, -1);
    V.xy.clear();
    if (rays) {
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
        for (std::size_t k = 0; k < plane; ++k) V.column[k] = std::int32_t(k), V.xy.push_back(std::int32_t(k));
    }
    const std::size_t C = V.xy.size(), N = C * std::size_t(V.nz);  // stored columns, voxels
    if (N > 1'500'000'000ull) throw UsageError(fmt::format("rooms: {} voxels at {} m; use a larger --voxel", N, vox));
    auto x_of = [&](std::size_t col) { return int(std::size_t(V.xy[col]) % std::size_t(V.nx)); };
    auto y_of = [&](std::size_t col) { return int(std::size_t(V.xy[col]) / std::size_t(V.nx)); };
    if (rays) {
        std::vector<std::atomic<std::uint32_t>> hits(N), misses(N);
        {
            Progress progress(ctx, "rooms: ray casting", c.size());
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 4096), [&](const auto& r) {
                for (std::size_t i = r.begin(); i < r.end(); ++i) {
                    const auto sp = scans.sensor_position(i);
                    if (!sp) continue;
                    const Eigen::Vector3d a = *sp - c.origin, e(c.x[i], c.y[i], c.z[i]);
                    int x, y, z, ex, ey, ez;
                    if (!cell(e, ex, ey, ez)) continue;
                    if (V.stored(ex, ey)) hits[V.index(ex, ey, ez)].fetch_add(1, std::memory_order_relaxed);
                    if (!cell(a, x, y, z)) continue;
                    // Free evidence along the ray, from the sensor to the voxel before the hit.
                    traverse_voxels(a, e, lo, vox, {V.nx, V.ny, V.nz}, {x, y, z}, {ex, ey, ez}, [&](int qx, int qy, int qz) {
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
    } else {
        V.state.assign(N, 0);
        interior_occupancy(c, storeys, lo, V, cell);
    }
    // ---- 1b. the unseen space of a storey's interior is free (rooms/unseen_space.hpp) --------------------------
    std::vector<std::uint8_t> unseen;  // voxels 1b set free: no seed there
    if (rays) free_unseen_interior(V, storeys, p, &unseen);
    out.times.occupancy = since(t0);

    // ---- 2. distance transform: distance of free voxels to the nearest non-free voxel --------------------
    t0 = std::chrono::steady_clock::now();
    std::vector<float> dist(N);
    for (std::size_t i = 0; i < N; ++i) dist[i] = V.state[i] == 1 ? 1e20f : 0.0f;
    // Lines along x and y are gathered from the stored columns, a column not stored being 0 (unknown); a run of
    // them ends a line's lower envelope, so a line needs only its stored span and a 0 on each side.
    std::vector<std::size_t> row_begin(std::size_t(V.ny) + 1, 0);  // stored columns of row y: [row_begin[y], row_begin[y+1])
    for (std::size_t col = 0; col < C; ++col) ++row_begin[std::size_t(y_of(col)) + 1];
    for (int y = 0; y < V.ny; ++y) row_begin[std::size_t(y) + 1] += row_begin[std::size_t(y)];
    std::vector<std::pair<int, int>> y_span(std::size_t(V.nx), {V.ny, -1});  // stored rows of column x
    for (std::size_t col = 0; col < C; ++col) {
        auto& sp = y_span[std::size_t(x_of(col))];
        sp = {std::min(sp.first, y_of(col)), std::max(sp.second, y_of(col))};
    }
    tbb::parallel_for(0, V.nz, [&](int z) {
        EdtScratch scratch;
        std::vector<float> line;
        const std::size_t zc = std::size_t(z) * C;
        for (int y = 0; y < V.ny; ++y) {
            const std::size_t b0 = row_begin[std::size_t(y)], b1 = row_begin[std::size_t(y) + 1];
            if (b0 == b1) continue;
            const int x0 = std::max(0, x_of(b0) - 1), x1 = std::min(V.nx - 1, x_of(b1 - 1) + 1);
            line.assign(std::size_t(x1 - x0 + 1), 0.0f);
            for (std::size_t col = b0; col < b1; ++col) line[std::size_t(x_of(col) - x0)] = dist[zc + col];
            squared_edt_1d(line.data(), line.size(), 1, scratch);
            for (std::size_t col = b0; col < b1; ++col) dist[zc + col] = line[std::size_t(x_of(col) - x0)];
        }
        for (int x = 0; x < V.nx; ++x) {
            const auto [y0s, y1s] = y_span[std::size_t(x)];
            if (y1s < y0s) continue;
            const int y0 = std::max(0, y0s - 1), y1 = std::min(V.ny - 1, y1s + 1);
            line.assign(std::size_t(y1 - y0 + 1), 0.0f);
            for (int y = y0; y <= y1; ++y)
                if (const int col = V.column[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)]; col >= 0) line[std::size_t(y - y0)] = dist[zc + std::size_t(col)];
            squared_edt_1d(line.data(), line.size(), 1, scratch);
            for (int y = y0; y <= y1; ++y)
                if (const int col = V.column[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)]; col >= 0) dist[zc + std::size_t(col)] = line[std::size_t(y - y0)];
        }
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, C, 1024), [&](const auto& r) {
        EdtScratch scratch;
        for (std::size_t col = r.begin(); col < r.end(); ++col) squared_edt_1d(dist.data() + col, std::size_t(V.nz), C, scratch);
    });
    tbb::parallel_for(std::size_t(0), N, [&](std::size_t i) { dist[i] = std::sqrt(dist[i]) * float(vox); });
    out.times.edt = since(t0);

    // ---- 3.-4. sphere packing and seed rooms, for a door threshold ---------------------------------------
    t0 = std::chrono::steady_clock::now();
    auto centre_of = [&](std::uint32_t i) {
        const int x = x_of(i % C), y = y_of(i % C), z = int(i / C);
        return Eigen::Vector3d(lo.x() + (x + 0.5) * vox, lo.y() + (y + 0.5) * vox, lo.z() + (z + 0.5) * vox);
    };
    struct Sphere {
        Eigen::Vector3d c;
        double r;
    };
    // Seed labels (1..n, 0 = none) for door width w; returns n.
    const double r_min = std::max(vox, p.min_sphere_m);
    auto seed_rooms = [&](double w, std::vector<std::int32_t>& seed, std::size_t* sphere_count) {
        const double thr = w / 2;
        std::vector<std::uint32_t> cand;
        for (std::size_t i = 0; i < N; ++i)
            if (V.state[i] == 1 && dist[i] > thr + r_min && (unseen.empty() || !unseen[i])) cand.push_back(std::uint32_t(i));
        tbb::parallel_sort(cand.begin(), cand.end(), [&](std::uint32_t a, std::uint32_t b2) {
            return dist[a] != dist[b2] ? dist[a] > dist[b2] : a < b2;
        });
        std::vector<Sphere> spheres;
        std::vector<char> covered(N, 0);
        const double max_r = cand.empty() ? 0.0 : dist[cand.front()] - thr;
        const double hcell = std::max(2 * max_r, vox);
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> hash;
        auto near_spheres = [&](const Eigen::Vector3d& q, auto&& fn) {
            const int hx = int(std::floor(q.x() / hcell)), hy = int(std::floor(q.y() / hcell)), hz = int(std::floor(q.z() / hcell));
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        auto it = hash.find(cell_key(hx + dx, hy + dy, hz + dz));
                        if (it == hash.end()) continue;
                        for (auto j : it->second) fn(j);
                    }
        };
        // Largest first from one sorted list; voxels inside placed spheres are skipped, like the paper's
        // erase-and-re-sort but without re-sorting.
        for (std::uint32_t v : cand) {
            if (covered[v]) continue;
            const double r = dist[v] - thr;
            if (r <= r_min) break;
            const Eigen::Vector3d q = centre_of(v);
            bool reject = false;
            near_spheres(q, [&](std::uint32_t j) {
                const double d = (spheres[j].c - q).norm();
                if (d < r + spheres[j].r && (r + spheres[j].r - d) / std::min(r, spheres[j].r) > p.overlap) reject = true;
            });
            covered[v] = 1;
            if (reject) continue;
            const std::uint32_t id = std::uint32_t(spheres.size());
            spheres.push_back({q, r});
            hash[cell_key(int(std::floor(q.x() / hcell)), int(std::floor(q.y() / hcell)), int(std::floor(q.z() / hcell)))].push_back(id);
            int cx, cy, cz;
            cell(q, cx, cy, cz);
            const int R = int(std::ceil(r / vox));
            for (int z = std::max(0, cz - R); z <= std::min(V.nz - 1, cz + R); ++z)
                for (int y = std::max(0, cy - R); y <= std::min(V.ny - 1, cy + R); ++y)
                    for (int x = std::max(0, cx - R); x <= std::min(V.nx - 1, cx + R); ++x)
                        if (double((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz)) * vox * vox <= r * r && V.stored(x, y))
                            covered[V.index(x, y, z)] = 1;
        }
        if (sphere_count) *sphere_count = spheres.size();
        // Sphere graph: an edge where two spheres overlap; its connected components are the seed rooms.
        using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
        Graph g(spheres.size());
        for (std::uint32_t i = 0; i < spheres.size(); ++i)
            near_spheres(spheres[i].c, [&](std::uint32_t j) {
                if (j > i && (spheres[j].c - spheres[i].c).norm() < spheres[i].r + spheres[j].r) boost::add_edge(i, j, g);
            });
        std::vector<int> comp(spheres.size());
        const int ncomp = spheres.empty() ? 0 : boost::connected_components(g, comp.data());
        seed.assign(N, 0);
        std::vector<std::size_t> comp_voxels(static_cast<std::size_t>(ncomp), 0);
        for (std::uint32_t i = 0; i < spheres.size(); ++i) {
            int cx, cy, cz;
            cell(spheres[i].c, cx, cy, cz);
            const double r = spheres[i].r;
            const int R = int(std::ceil(r / vox));
            for (int z = std::max(0, cz - R); z <= std::min(V.nz - 1, cz + R); ++z)
                for (int y = std::max(0, cy - R); y <= std::min(V.ny - 1, cy + R); ++y)
                    for (int x = std::max(0, cx - R); x <= std::min(V.nx - 1, cx + R); ++x) {
                        if (!V.stored(x, y)) continue;
                        const std::size_t k = V.index(x, y, z);
                        if (V.state[k] == 1 && seed[k] == 0 &&
                            double((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz)) * vox * vox <= r * r) {
                            seed[k] = comp[i] + 1;
                            ++comp_voxels[std::size_t(comp[i])];
                        }
                    }
        }
        // Components under τ are dropped; the others are numbered 1.. in order of their first voxel.
        std::vector<int> remap(static_cast<std::size_t>(ncomp) + 1, 0);
        int n = 0;
        for (std::size_t k = 0; k < N; ++k) {
            const int l = seed[k];
            if (l == 0) continue;
            if (remap[std::size_t(l)] == 0)
                remap[std::size_t(l)] = double(comp_voxels[std::size_t(l - 1)]) * vox * vox * vox >= p.min_volume_m3 ? ++n : -1;
            seed[k] = std::max(0, remap[std::size_t(l)]);
        }
        return n;
    };
    // The stored columns around each stored column: nb[9 · col + 3 · (dy + 1) + dx + 1], −1 where none.
    std::vector<std::int32_t> nb(9 * C, -1);
    tbb::parallel_for(std::size_t(0), C, [&](std::size_t col) {
        const int x = x_of(col), y = y_of(col);
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (x + dx >= 0 && y + dy >= 0 && x + dx < V.nx && y + dy < V.ny)
                    nb[9 * col + std::size_t(3 * (dy + 1) + dx + 1)] = V.column[std::size_t(y + dy) * std::size_t(V.nx) + std::size_t(x + dx)];
    });
    // The voxel (dx, dy, dz) from the voxel of column `col` in layer z, or −1 where it is not stored.
    auto step_at = [&](std::size_t col, int z, int dx, int dy, int dz) -> std::ptrdiff_t {
        const int Z = z + dz;
        if (Z < 0 || Z >= V.nz) return -1;
        const std::int32_t n = nb[9 * col + std::size_t(3 * (dy + 1) + dx + 1)];
        return n < 0 ? -1 : std::ptrdiff_t(std::size_t(Z) * C + std::size_t(n));
    };
    // The 26 neighbours of voxel k with z in [z_lo, z_hi].
    auto neighbours = [&](std::size_t k, int z_lo, int z_hi, auto&& fn) {
        const std::size_t col = k % C;
        const int z = int(k / C);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if ((dx | dy | dz) == 0 || z + dz < z_lo || z + dz > z_hi) continue;
                    if (const std::ptrdiff_t n = step_at(col, z, dx, dy, dz); n >= 0) fn(std::size_t(n));
                }
    };
    // Growth from the labelled voxels over free voxels (26-neighbourhood) for which `open`, by decreasing
    // clearance: a priority flood over the distance transform (buckets of a quarter voxel, first in first out
    // within one), each voxel entering at the lower of its own clearance and its finder's. Fronts then meet at
    // the narrowest places between seeds — a door — not wherever breadth-first fronts happen to collide: a
    // room's seed near its door no longer spills through it into a corridor whose own seeds lie far away.
    const double level_scale = 4.0 / vox;
    // The seeds are the labelled voxels of `within` (in increasing order), or of the whole volume.
    auto grow = [&](std::vector<std::int32_t>& label, auto&& open, const std::vector<std::uint32_t>* within = nullptr) {
        std::vector<std::vector<std::uint32_t>> bucket;
        auto level = [&](std::size_t k) { return std::size_t(double(dist[k]) * level_scale); };
        auto push = [&](std::size_t lv, std::size_t k) {
            if (lv >= bucket.size()) bucket.resize(lv + 1);
            bucket[lv].push_back(std::uint32_t(k));
        };
        if (within) {
            for (const std::uint32_t k : *within)
                if (label[k] > 0) push(level(k), k);
        } else {
            for (std::size_t k = 0; k < N; ++k)
                if (label[k] > 0) push(level(k), k);
        }
        // The 26 moves.
        struct Move {
            int d[3];
            int axes;
        };
        std::vector<Move> moves;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if (dx | dy | dz) moves.push_back({{dx, dy, dz}, (dx != 0) + (dy != 0) + (dz != 0)});
        auto is_free = [&](std::ptrdiff_t q) { return q >= 0 && V.state[std::size_t(q)] == 1; };
        for (std::size_t b = bucket.size(); b-- > 0;) {
            for (std::size_t i = 0; i < bucket[b].size(); ++i) {
                const std::uint32_t k = bucket[b][i];
                const std::size_t col = k % C;
                const int z = int(k / C);
                std::ptrdiff_t around[27];  // the 3 × 3 × 3 voxels around k, −1 where not stored
                for (int dz = -1; dz <= 1; ++dz)
                    for (int j = 0; j < 9; ++j) around[9 * (dz + 1) + j] = step_at(col, z, j % 3 - 1, j / 3 - 1, dz);
                auto at = [&](int dx, int dy, int dz) { return around[9 * (dz + 1) + 3 * (dy + 1) + dx + 1]; };
                for (const Move& mv : moves) {
                    const std::ptrdiff_t n = at(mv.d[0], mv.d[1], mv.d[2]);
                    if (n < 0 || V.state[std::size_t(n)] != 1 || label[std::size_t(n)] != 0 || !open(std::size_t(n))) continue;
                    // No corner cutting: a diagonal step needs a path of face steps through free voxels within
                    // its cube, or a wall seen as a staircase of voxels (a thin wall at an angle to the grid)
                    // would let the front through its corners.
                    if (mv.axes >= 2) {
                        auto part = [&](int a, int a2) {  // the step's components along axes a and a2 (a2 = a: one)
                            return at(a == 0 || a2 == 0 ? mv.d[0] : 0, a == 1 || a2 == 1 ? mv.d[1] : 0, a == 2 || a2 == 2 ? mv.d[2] : 0);
                        };
                        bool through = false;
                        for (int a = 0; a < 3 && !through; ++a) {
                            if (mv.d[a] == 0 || !is_free(part(a, a))) continue;
                            if (mv.axes == 2) through = true;
                            for (int c2 = 0; c2 < 3 && !through; ++c2) through = c2 != a && mv.d[c2] != 0 && is_free(part(a, c2));
                        }
                        if (!through) continue;
                    }
                    label[std::size_t(n)] = label[k];
                    push(std::min(b, level(std::size_t(n))), std::size_t(n));
                }
            }
            std::vector<std::uint32_t>().swap(bucket[b]);
        }
    };
    int next = seed_rooms(p.door_width_m, V.label, &out.spheres) + 1;
    out.seeds = std::size_t(next - 1);
    out.times.packing = since(t0);

    // ---- 5. wavefront growth ---------------------------------------------------------------------------------
    t0 = std::chrono::steady_clock::now();
    grow(V.label, [](std::size_t) { return true; });
    // ---- 6. split rooms at passages up to the widest door: seeds at wider door thresholds that fall in one
    // room mean it holds a door-narrow passage the given width let the spheres through.
    // Each room to split is re-grown over its own voxels only (a list, in increasing order, and one scratch
    // label volume cleared over them after each).
    std::vector<std::int32_t> sub;
    for (double w = p.door_width_m + 0.1; w <= p.max_door_width_m + 1e-9; w += 0.1) {
        std::vector<std::int32_t> seed;
        const int n = seed_rooms(w, seed, nullptr);
        if (n < 2) continue;
        std::vector<std::map<int, std::size_t>> in_room(static_cast<std::size_t>(n) + 1);
        for (std::size_t k = 0; k < N; ++k)
            if (seed[k] > 0 && V.label[k] > 0) ++in_room[std::size_t(seed[k])][V.label[k]];
        std::map<int, std::vector<int>> seeds_of_room;
        for (int sd = 1; sd <= n; ++sd) {
            if (in_room[std::size_t(sd)].empty()) continue;
            auto best = std::max_element(in_room[std::size_t(sd)].begin(), in_room[std::size_t(sd)].end(),
                                         [](const auto& a, const auto& b2) { return a.second < b2.second; });
            seeds_of_room[best->first].push_back(sd);
        }
        std::vector<int> slot(static_cast<std::size_t>(next), -1);  // room -> its voxel list below
        std::vector<std::vector<std::uint32_t>> voxels_of;
        for (const auto& [room, sds] : seeds_of_room)
            if (sds.size() >= 2) slot[std::size_t(room)] = int(voxels_of.size()), voxels_of.emplace_back();
        if (voxels_of.empty()) continue;
        for (std::size_t k = 0; k < N; ++k)
            if (V.label[k] > 0 && slot[std::size_t(V.label[k])] >= 0) voxels_of[std::size_t(slot[std::size_t(V.label[k])])].push_back(std::uint32_t(k));
        if (sub.empty()) sub.assign(N, 0);
        for (const auto& [room, sds] : seeds_of_room) {
            if (sds.size() < 2) continue;
            const std::vector<std::uint32_t>& vs = voxels_of[std::size_t(slot[std::size_t(room)])];
            std::map<int, int> id;
            for (std::size_t i = 0; i < sds.size(); ++i) id[sds[i]] = i == 0 ? room : next++;
            for (const std::uint32_t k : vs)
                if (seed[k] > 0 && id.count(seed[k])) sub[k] = id[seed[k]];
            grow(sub, [&](std::size_t k) { return V.label[k] == room; }, &vs);
            for (const std::uint32_t k : vs) {
                if (sub[k] > 0) V.label[k] = sub[k];
                sub[k] = 0;
            }
        }
    }
    // ---- 6a. ... and, with the walls' plans, join rooms at passages wider than a door leaf when the given
    // width is wider still: a seed at max_door_width_m that holds at least τ of free space in each of two
    // rooms shows a passage wider than an interior door between them, which the given width kept the spheres
    // out of (an open hall between a corridor and a living room). With 6., the rooms no longer depend on a
    // door width above the leaf's. Only with the plans: a seed at the leaf width also spills past doors of
    // the rooms the given width grew, and the walls' door cuts (8.) part what that joins at a wall; without
    // them nothing would.
    if (plans && !plans->empty() && p.door_width_m > p.max_door_width_m + 1e-9 && next > 2) {
        std::vector<std::int32_t> seed;
        const int n = seed_rooms(p.max_door_width_m, seed, nullptr);
        std::map<std::pair<int, int>, std::size_t> in_room;  // (seed, room) -> voxels
        for (std::size_t k = 0; k < N; ++k)
            if (seed[k] > 0 && V.label[k] > 0) ++in_room[{seed[k], V.label[k]}];
        const double min_voxels = p.min_volume_m3 / (vox * vox * vox);
        std::vector<int> first(static_cast<std::size_t>(n) + 1, 0);  // per seed: the first room it holds τ of
        LabelSets sets(static_cast<std::size_t>(next));
        for (const auto& [sr, count] : in_room) {
            if (double(count) < min_voxels) continue;
            int& f = first[std::size_t(sr.first)];
            if (f == 0) f = sr.second;
            else sets.join(f, sr.second);
        }
        for (auto& l : V.label)
            if (l > 0) l = sets.find(l);
    }
    // Rooms numbered 1.. in order of their first voxel, each label first mapped to its room by `room_of`.
    auto renumber = [&](auto&& room_of) {
        std::map<int, int> order;
        for (auto& l : V.label)
            if (l > 0) {
                auto [it, fresh] = order.try_emplace(room_of(l), int(order.size()) + 1);
                l = it->second;
            }
        next = int(order.size()) + 1;
    };
    renumber([](int l) { return l; });
    struct Contact {
        std::vector<Eigen::Vector3d> pts;  ///< centres of the voxel faces between the two rooms
        double faces[3] = {0, 0, 0};       ///< ... counted by the axis they face
        // Area of the contact: a plane with unit normal n shows area·|n_k| of faces along axis k, so the norm of
        // the counts is its area whatever its orientation to the grid (their sum would be up to √3 times more).
        double area(double voxel) const { return std::sqrt(faces[0] * faces[0] + faces[1] * faces[1] + faces[2] * faces[2]) * voxel * voxel; }
    };
    auto contacts = [&]() {
        std::map<std::pair<int, int>, Contact> m;
        for (std::size_t k = 0; k < N; ++k) {
            const int a = V.label[k];
            if (a == 0) continue;
            const std::size_t col = k % C;
            const int z = int(k / C);
            for (int axis = 0; axis < 3; ++axis) {
                const std::ptrdiff_t n = step_at(col, z, axis == 0, axis == 1, axis == 2);
                if (n < 0) continue;
                const int b2 = V.label[std::size_t(n)];
                if (b2 == 0 || a == b2) continue;
                Contact& ct = m[{std::min(a, b2), std::max(a, b2)}];
                const int x = x_of(col), y = y_of(col);
                ct.pts.push_back(lo + Eigen::Vector3d(x + 0.5 + 0.5 * (axis == 0), y + 0.5 + 0.5 * (axis == 1), z + 0.5 + 0.5 * (axis == 2)) * vox);
                ++ct.faces[axis];
            }
        }
        return m;
    };
    // Centre, height and width of a contact; the width over all its faces, or (`per_layer`, for a door's
    // size) the median over the voxel layers of the extent in each, so that a few layers where the fronts
    // also meet beside a jamb do not widen the door.
    auto extent = [&](const Contact& ct, double& width, double& height, Eigen::Vector3d& centre, bool per_layer = false) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& q : ct.pts) mean += q;
        mean /= double(ct.pts.size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        double zlo = 1e300, zhi = -1e300;
        for (const auto& q : ct.pts) {
            const Eigen::Vector2d d = (q - mean).head<2>();
            cov += d * d.transpose();
            zlo = std::min(zlo, q.z());
            zhi = std::max(zhi, q.z());
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
        const Eigen::Vector2d axis = es.eigenvectors().col(1);
        std::map<long, std::pair<double, double>> layer;  // extent along the axis per voxel layer (one layer if not per_layer)
        for (const auto& q : ct.pts) {
            const double t = (q - mean).head<2>().dot(axis);
            auto [it, fresh] = layer.try_emplace(per_layer ? long(std::floor(q.z() / vox)) : 0L, t, t);
            it->second.first = std::min(it->second.first, t);
            it->second.second = std::max(it->second.second, t);
        }
        std::vector<double> widths;
        for (const auto& [z, e] : layer) widths.push_back(e.second - e.first);
        std::nth_element(widths.begin(), widths.begin() + std::ptrdiff_t(widths.size() / 2), widths.end());
        // The faces' own size; per layer also the jambs' voxels, which hold returns and are on average half
        // open on each side (a door's faces span only its wholly free voxels).
        width = widths[widths.size() / 2] + (per_layer ? 2 : 1) * vox;
        height = zhi - zlo + vox;
        centre = mean;
    };
    // The largest connected patch of a contact (faces sharing an edge or side by side): the door, where two
    // rooms also touch through gaps of a sparsely seen wall elsewhere along it.
    auto largest_patch = [&](const Contact& ct) {
        const std::size_t n = ct.pts.size();
        LabelSets sets(n);
        std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;  // face centres by voxel
        auto at = [&](std::size_t i, int k) { return int(std::floor((ct.pts[i][k] - lo[k]) / vox)); };
        for (std::size_t i = 0; i < n; ++i) cells[cell_key(at(i, 0), at(i, 1), at(i, 2))].push_back(i);
        for (std::size_t i = 0; i < n; ++i)
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        auto it = cells.find(cell_key(at(i, 0) + dx, at(i, 1) + dy, at(i, 2) + dz));
                        if (it == cells.end()) continue;
                        for (std::size_t j : it->second)
                            if (j > i && (ct.pts[i] - ct.pts[j]).norm() < 1.01 * vox) sets.join(int(i), int(j));
                    }
        std::vector<std::size_t> size(n, 0);
        for (std::size_t i = 0; i < n; ++i) ++size[std::size_t(sets.find(int(i)))];
        const std::size_t best = std::size_t(std::max_element(size.begin(), size.end()) - size.begin());
        Contact patch;
        for (std::size_t i = 0; i < n; ++i)
            if (std::size_t(sets.find(int(i))) == best) patch.pts.push_back(ct.pts[i]);
        return patch;
    };
    // A room is on a storey that holds 10 % of its voxels, or a stair well's share of one storey (20 m³, a 2 by
    // 3.5 m well 3 m high): a well whose seed reached a corridor and its rooms is a tenth of them on the other
    // storeys, and taken for a room of the corridor's storey it was cut into one room per storey.
    auto on_storey = [&](std::size_t n, std::size_t total) { return double(n) >= 0.1 * double(total) || double(n) * vox * vox * vox >= 20.0; };
    // Rooms (by label) that span storeys: they are on more than one. `main`: each room's storey of most voxels.
    auto spanning_storeys = [&](std::vector<int>* main = nullptr) {
        std::vector<std::map<int, std::size_t>> by_storey(static_cast<std::size_t>(next));
        for (int z = 0; z < V.nz; ++z) {
            const int st = storey_of(storeys, V.origin.z() + (z + 0.5) * vox);
            for (std::size_t k = std::size_t(z) * C; k < std::size_t(z + 1) * C; ++k)
                if (V.label[k] > 0) ++by_storey[std::size_t(V.label[k])][st];
        }
        std::vector<char> multi(static_cast<std::size_t>(next), 0);
        for (int l = 1; l < next; ++l) {
            std::size_t total = 0, big = 0;
            for (const auto& [st, n] : by_storey[std::size_t(l)]) total += n;
            for (const auto& [st, n] : by_storey[std::size_t(l)]) big += on_storey(n, total);
            multi[std::size_t(l)] = big > 1;
        }
        if (main) {
            main->assign(static_cast<std::size_t>(next), -1);
            for (int l = 1; l < next; ++l) {
                std::size_t most = 0;
                for (const auto& [st, n] : by_storey[std::size_t(l)])
                    if (n > most) most = n, (*main)[std::size_t(l)] = st;
            }
        }
        return multi;
    };
    // ---- 6b. rooms of one storey that touch over more than a door's area (merge_contact_m2) are one room:
    // pieces of a corridor whose sphere chain broke at a pinch. The growth's fronts meet at the narrowest place
    // between two seeds, so two real rooms meet at their door. A space spanning storeys and a room of one storey
    // stay apart however widely they touch side by side (a gallery beside a double-height room's void, a room
    // whose thin wall to the void the rays carved); two spaces spanning storeys that touch over more than a
    // square metre are one
    // (a stair well whose chain broke under a flight: the halves meet along the flight, not at a door). Two
    // rooms of which one lies on the other over more than a square metre of horizontal faces are one, whatever
    // their storeys: a well's pieces cut at a landing (a door's fronts meet horizontally under its lintel over a
    // few tenths of a square metre; a floor slab parts the rooms of two storeys).
    // Rooms of one storey are joined only with the walls stage's plans: a room whose seed reached through its
    // door into a corridor piece without a seed of its own touches the next piece widely, and only the door
    // cuts of step 8 part the two again.
    const bool with_walls = plans && !plans->empty();
    if (p.merge_contact_m2 > 0 && next > 2) {
        std::vector<int> main;
        const std::vector<char> multi = spanning_storeys(&main);
        LabelSets sets(static_cast<std::size_t>(next));
        bool merged = false;
        for (const auto& [ab, ct] : contacts()) {
            const bool ma = multi[std::size_t(ab.first)], mb = multi[std::size_t(ab.second)];
            // One above the other (a well, a void): over a square metre of horizontal faces, between rooms mostly
            // on two storeys or, on one storey, with more horizontal faces than vertical ones. Fronts that meet at
            // a door in sparsely seen space meet over a ragged surface whose steps are horizontal faces too: at
            // 0.05 m voxels, a square metre of them beside two of vertical ones. (A well's pieces meet along its
            // flight as much as at a landing, so between storeys the share is not asked.)
            const bool stacked = ct.faces[2] * vox * vox > 1.0 &&
                                 (main[std::size_t(ab.first)] != main[std::size_t(ab.second)] || ct.faces[2] > ct.faces[0] + ct.faces[1]);
            if (!stacked && (ma != mb || (!ma && !with_walls) || ct.area(vox) <= (ma ? 1.0 : p.merge_contact_m2))) continue;
            merged = sets.join(ab.first, ab.second) || merged;
        }
        if (merged) renumber([&](int l) { return sets.find(l); });
    }
    // ---- 7. the walls stage's room faces (see rooms.hpp) ------------------------------------------------------
    if (plans && !plans->empty() && next > 1) {
        const std::vector<char> multi = spanning_storeys();
        // Parts: (room, storey, face) -> new label; the face of a column from the storey's plan.
        std::map<std::tuple<int, int, int>, int> part_id;
        std::vector<std::tuple<int, int, int>> part_key{{0, 0, 0}};
        std::vector<std::int32_t> relabel(N, 0);
        for (const auto& fp : *plans) {
            if (fp.faces.empty()) continue;
            const StoreyInfo& st = storeys[std::size_t(fp.storey)];
            std::vector<std::int32_t> face(plane, 0);  // over the bounding box's columns
            for (std::size_t f = 0; f < fp.faces.size(); ++f) {
                Eigen::Vector2d fmin = fp.faces[f].ring[0], fmax = fmin;
                for (const auto& q : fp.faces[f].ring) fmin = fmin.cwiseMin(q), fmax = fmax.cwiseMax(q);
                const int x0 = std::max(0, int((fmin.x() - V.origin.x()) / vox)), x1 = std::min(V.nx - 1, int((fmax.x() - V.origin.x()) / vox));
                const int y0 = std::max(0, int((fmin.y() - V.origin.y()) / vox)), y1 = std::min(V.ny - 1, int((fmax.y() - V.origin.y()) / vox));
                for (int y = y0; y <= y1; ++y)
                    for (int x = x0; x <= x1; ++x) {
                        const Eigen::Vector2d q = V.origin.head<2>() + Eigen::Vector2d(x + 0.5, y + 0.5) * vox;
                        auto& cellf = face[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)];
                        if (!cellf && fp.faces[f].contains(q)) cellf = int(f) + 1;
                    }
            }
            const int z0 = std::max(0, int((st.z_min - V.origin.z()) / vox)), z1 = std::min(V.nz - 1, int((st.z_max - V.origin.z()) / vox));
            // The faces must cover the storey's rooms: most of their voxels lie inside a face.
            std::size_t in = 0, all = 0;
            for (int z = z0; z <= z1; ++z)
                for (std::size_t c2 = 0; c2 < C; ++c2) {
                    const int l = V.label[std::size_t(z) * C + c2];
                    if (l <= 0 || multi[std::size_t(l)]) continue;
                    ++all;
                    in += face[std::size_t(V.xy[c2])] > 0;
                }
            if (all == 0 || double(in) < 0.7 * double(all)) continue;
            for (int z = z0; z <= z1; ++z)
                for (std::size_t c2 = 0; c2 < C; ++c2) {
                    const std::size_t k = std::size_t(z) * C + c2;
                    const int l = V.label[k], f = face[std::size_t(V.xy[c2])];
                    if (l <= 0 || multi[std::size_t(l)] || f == 0) continue;
                    auto [it, fresh] = part_id.try_emplace({l, fp.storey, f}, int(part_key.size()));
                    if (fresh) part_key.push_back({l, fp.storey, f});
                    relabel[k] = it->second;
                }
        }
        if (part_key.size() > 1) {
            // Parts smaller than a room (under 1 m² of floor), and a room's voxels outside every face, go to
            // the room's largest part.
            std::vector<std::size_t> part_voxels(part_key.size(), 0), part_columns(part_key.size(), 0);
            std::vector<std::size_t> last_column(part_key.size(), C);  // a part's columns counted once each
            for (std::size_t col = 0; col < C; ++col)
                for (int z = 0; z < V.nz; ++z) {
                    const int q = relabel[std::size_t(z) * C + col];
                    if (q <= 0) continue;
                    ++part_voxels[std::size_t(q)];
                    if (last_column[std::size_t(q)] != col) last_column[std::size_t(q)] = col, ++part_columns[std::size_t(q)];
                }
            std::map<int, int> largest;  // room -> part
            for (std::size_t q = 1; q < part_key.size(); ++q) {
                const int l = std::get<0>(part_key[q]);
                if (!largest.count(l) || part_voxels[q] > part_voxels[std::size_t(largest[l])]) largest[l] = int(q);
            }
            std::vector<int> target(part_key.size());
            for (std::size_t q = 1; q < part_key.size(); ++q)
                target[q] = double(part_columns[q]) * vox * vox < 1.0 ? largest[std::get<0>(part_key[q])] : int(q);
            const int base = int(part_key.size());  // rooms without parts keep their label, moved past the parts
            for (std::size_t k = 0; k < N; ++k) {
                const int l = V.label[k];
                if (l <= 0) continue;
                if (relabel[k] > 0) V.label[k] = target[std::size_t(relabel[k])];
                else V.label[k] = largest.count(l) ? largest[l] : base + l;
            }
            // Rooms of one face touching over more than a doorway's width (face_join_m) are one room: a corridor
            // that packing cut into pieces. A narrower contact may be a doorway without a leaf between two
            // rooms of an open plan, in a face that no wall closes (the apartment's hall and the room it opens
            // into, 0.93 m).
            // Joined parts are measured again as one: three pieces meeting at one cut of the corridor (two of
            // them side by side, each touching the third over part of the corridor's width) touch the third over
            // the whole width once the two are one. A group is named by its smallest part, of the same face.
            LabelSets sets(std::size_t(base + next));  // labels are parts (< base) and base + untouched rooms
            for (bool joined = true; joined;) {
                joined = false;
                for (const auto& [ab, ct] : contacts()) {
                    const int a = ab.first, b2 = ab.second;
                    if (a >= base || b2 >= base) continue;
                    const auto &ka = part_key[std::size_t(a)], &kb = part_key[std::size_t(b2)];
                    if (std::get<1>(ka) != std::get<1>(kb) || std::get<2>(ka) != std::get<2>(kb)) continue;
                    double width = 0, height = 0;
                    Eigen::Vector3d centre;
                    extent(ct, width, height, centre);
                    if (width <= std::max(p.max_door_width_m, p.face_join_m)) continue;
                    joined = sets.join(a, b2) || joined;
                }
                if (joined)
                    for (auto& l : V.label)
                        if (l > 0) l = sets.find(l);
            }
            renumber([&](int l) { return sets.find(l); });
        }
    }
    // ---- 8. the walls stage's walls, doors closed: a room that they cut into parts of at least min_part_m2
    // each is that many rooms (the spheres passed an open door, and no closed face holds the room because a
    // wall elsewhere was not seen; the room's own occupancy closes the plan there). A cut along a wall the
    // room does not cross changes nothing.
    if (plans && !plans->empty() && next > 1 && p.wall_door_max_m > 0) {
        const int uncut = next;
        std::vector<int> cut_from(static_cast<std::size_t>(next));  // the room a label was cut from
        std::iota(cut_from.begin(), cut_from.end(), 0);
        std::vector<std::int32_t> part_of(N, 0), owner_of(N, 0);  // step 8's parts, see below
        std::vector<char> col_mark(C, 0);
        std::vector<std::size_t> touched;
        for (const auto& fp : *plans) {
            const StoreyInfo& st = storeys[std::size_t(fp.storey)];
            const int z0 = std::max(0, int((st.z_min - V.origin.z()) / vox)), z1 = std::min(V.nz - 1, int((st.z_max - V.origin.z()) / vox));
            // Barrier cells: every wall, its door openings closed (those wider than wall_door_max_m left open),
            // extended by a voxel at each end and drawn 4-connected so that no diagonal step crosses it. The
            // walls seal what the occupancy leaves open along them: where two walls' voxels meet at a corner
            // only diagonally, a wall seen in the slice but not below it. (Drawing only the doors and the walls'
            // ends found 139 of 168 synth rooms, whole walls 157.)
            std::vector<char> barrier(plane, 0);  // over the bounding box's columns
            auto on_barrier = [&](std::size_t k) { return barrier[std::size_t(V.xy[k % C])] != 0; };
            auto draw = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
                const Eigen::Vector2d A = (a - V.origin.head<2>()) / vox, B = (b - V.origin.head<2>()) / vox;
                const int steps = std::max(1, int(std::ceil((B - A).norm() * 4)));
                int px = -1, py = -1;
                for (int s = 0; s <= steps; ++s) {
                    const Eigen::Vector2d q = A + (B - A) * (double(s) / steps);
                    const int x = int(std::floor(q.x())), y = int(std::floor(q.y()));
                    auto mark = [&](int cx, int cy) {
                        if (cx < 0 || cy < 0 || cx >= V.nx || cy >= V.ny) return;
                        barrier[std::size_t(cy) * std::size_t(V.nx) + std::size_t(cx)] = 1;
                    };
                    mark(x, y);
                    if (px >= 0 && px != x && py != y) mark(x, py);  // close the diagonal step
                    px = x, py = y;
                }
            };
            bool any = false;
            for (std::size_t wi = 0; wi < fp.walls.size(); ++wi) {
                const WallSegment& w = fp.walls[wi];
                const Eigen::Vector2d d = (w.b - w.a).normalized();
                std::vector<std::pair<double, double>> open;
                for (const auto& op : fp.openings)
                    if (op.wall == int(wi) + 1 && op.door && op.s1 - op.s0 > p.wall_door_max_m) open.push_back({op.s0, op.s1});
                std::sort(open.begin(), open.end());
                double from = -vox;
                for (const auto& [s0, s1] : open) {
                    if (s0 > from) draw(w.a + d * from, w.a + d * s0);
                    from = std::max(from, s1);
                }
                if (w.length() + vox > from) draw(w.a + d * from, w.a + d * (w.length() + vox));
                any = true;
            }
            if (!any) continue;
            // Rooms of this storey by their voxels (of a room spanning storeys, those on this storey). The cut is made
            // in 3D: over a room's 2D columns a taller space above a lower room's ceiling would join its two sides.
            const std::vector<char> multi = spanning_storeys();
            std::map<int, std::vector<std::size_t>> voxels;
            for (int z = z0; z <= z1; ++z)
                for (std::size_t c2 = 0; c2 < C; ++c2)
                    if (const int l = V.label[std::size_t(z) * C + c2]; l > 0) voxels[l].push_back(std::size_t(z) * C + c2);
            std::vector<char> standing(std::size_t(V.nz), 0);  // voxel layers within 0.4 m above a floor level
            for (double f : st.floors.empty() ? std::vector<double>{st.floor_z} : st.floors)
                for (int z = std::max(0, int(std::floor((f - V.origin.z()) / vox))); z < V.nz && V.origin.z() + z * vox < f + 0.4; ++z)
                    standing[std::size_t(z)] = 1;
            for (auto& [l, vs] : voxels) {
                if (std::none_of(vs.begin(), vs.end(), on_barrier)) continue;
                // A space spanning storeys (a stair well) is cut only in what of it lies on this storey and is not
                // joined to it on another: a corridor its seed reached through the well's door on this storey.
                // Its parts that reach the storey's bottom or top layer and meet the space there stay the space
                // whatever their size.
                const bool spans = multi[std::size_t(l)] != 0;
                // Parts: 26-connected components of the room's voxels off the barrier; their floor areas (the
                // columns where the part holds free space within 0.4 m above one of the storey's floor levels:
                // space over a cupboard or under a sloped ceiling is no floor to stand on).
                // part_of / owner_of: dense over the volume, allocated once and cleared over the room's voxels.
                std::vector<std::size_t> area{0};
                std::vector<char> anchored{0};
                std::deque<std::size_t> queue;
                for (std::size_t v0 : vs) {
                    if (part_of[v0] || on_barrier(v0)) continue;
                    const int id = int(area.size());
                    std::size_t cols = 0;
                    bool anchor = false;
                    part_of[v0] = id;
                    queue.push_back(v0);
                    while (!queue.empty()) {
                        const std::size_t k = queue.front();
                        queue.pop_front();
                        if (standing[k / C] && !col_mark[k % C]) col_mark[k % C] = 1, touched.push_back(k % C), ++cols;
                        if (const int z = int(k / C); spans && !anchor && (z == z0 || z == z1)) {
                            const int beyond = z == z0 ? z0 - 1 : z1 + 1;  // the layer under or over the storey
                            if (beyond >= 0 && beyond < V.nz)
                                neighbours(k, beyond, beyond, [&](std::size_t n) { anchor = anchor || V.label[n] == l; });
                        }
                        neighbours(k, z0, z1, [&](std::size_t n) {
                            if (V.label[n] != l || on_barrier(n) || part_of[n]) return;
                            part_of[n] = id;
                            queue.push_back(n);
                        });
                    }
                    for (std::size_t col : touched) col_mark[col] = 0;
                    touched.clear();
                    area.push_back(cols);
                    anchored.push_back(anchor);
                }
                // Big parts: the space's anchored parts first (one label, the room's), then those of min_part_m2.
                std::vector<int> big_parts;
                for (std::size_t q = 1; q < area.size(); ++q)
                    if (anchored[q]) big_parts.push_back(int(q));
                const std::size_t kept = big_parts.size();
                for (std::size_t q = 1; q < area.size(); ++q)
                    if (!anchored[q] && double(area[q]) * vox * vox >= p.min_part_m2) big_parts.push_back(int(q));
                if (big_parts.size() < 2 || (spans && (kept == 0 || kept == big_parts.size()))) {
                    for (std::size_t v0 : vs) part_of[v0] = 0;
                    continue;
                }
                // Every voxel of the room joins the big part it reaches first (the barrier, small parts).
                std::map<int, int> new_label;
                for (std::size_t q = 0; q < big_parts.size(); ++q) {
                    const bool same = q == 0 || q < kept;
                    new_label[big_parts[q]] = same ? l : next++;
                    if (!same) cut_from.push_back(cut_from[std::size_t(l)]);
                }
                for (std::size_t v0 : vs)
                    if (part_of[v0] && new_label.count(part_of[v0])) {
                        owner_of[v0] = part_of[v0];
                        queue.push_back(v0);
                    }
                while (!queue.empty()) {
                    const std::size_t k = queue.front();
                    queue.pop_front();
                    neighbours(k, z0, z1, [&](std::size_t n) {
                        if (V.label[n] != l || owner_of[n]) return;
                        owner_of[n] = owner_of[k];
                        queue.push_back(n);
                    });
                }
                for (std::size_t v0 : vs) {
                    if (owner_of[v0]) V.label[v0] = new_label[owner_of[v0]];
                    part_of[v0] = owner_of[v0] = 0;
                }
            }
        }
        // Parts of one room that touch over more than a door's area (wall_door_max_m by 2.2 m) were cut where no
        // wall stands (a wall line through open floor: a balcony's edge, a wall extended too far): they are one
        // room again. The area, not the contact's extent: parts cut at a door may also touch at a corner far
        // from it, through a gap of a voxel or two.
        LabelSets sets(static_cast<std::size_t>(next));
        bool merged = false;
        if (next > uncut)
            for (const auto& [ab, ct] : contacts()) {
                if (cut_from[std::size_t(ab.first)] != cut_from[std::size_t(ab.second)]) continue;
                if (ct.area(vox) <= p.wall_door_max_m * 2.2) continue;
                merged = sets.join(ab.first, ab.second) || merged;
            }
        if (merged) renumber([&](int l) { return sets.find(l); });
    }
    // ---- 8b. with the walls' plans, doorways of any width: saddles of the plan's clearance (rooms/passages.hpp) -
    if (plans && !plans->empty()) {
        std::vector<Eigen::Vector3d> sensors;
        for (const auto& sc : scans.scans)
            if (sc.viewpoint) sensors.push_back(sc.viewpoint->position);
        for (const auto& pose : scans.trajectory.poses) sensors.push_back(pose.position);
        next = split_at_passages(V, storeys, p, next, sensors);
    }
    // ---- 8c. a room for every station in free space no room holds (rooms/station_rooms.hpp) --------------------
    next = station_rooms(V, scans, p, next);
    // ---- 9. a room smaller than min_room_m3 (a pocket under a landing or a table that kept a seed) joins the
    // room it touches over the largest area.
    if (p.min_room_m3 > 0 && next > 2) {
        std::vector<std::size_t> size(static_cast<std::size_t>(next), 0);
        for (const auto l : V.label)
            if (l > 0) ++size[std::size_t(l)];
        std::map<int, std::pair<double, int>> best;  // small room -> (contact area, neighbour)
        for (const auto& [ab, ct] : contacts())
            for (const auto& [a, b2] : {ab, std::pair{ab.second, ab.first}}) {
                if (double(size[std::size_t(a)]) * vox * vox * vox >= p.min_room_m3) continue;
                auto& bst = best[a];
                if (ct.area(vox) > bst.first) bst = {ct.area(vox), b2};
            }
        if (!best.empty()) {
            LabelSets sets(static_cast<std::size_t>(next));
            for (const auto& [a, nb] : best) sets.join(a, nb.second);
            renumber([&](int l) { return sets.find(l); });
        }
    }
    out.times.growth = since(t0);

    // ---- rooms, doors, point labels -------------------------------------------------------------------------
    out.rooms.resize(std::size_t(next - 1));
    std::vector<std::size_t> count(static_cast<std::size_t>(next), 0);
    std::vector<std::vector<char>> column(static_cast<std::size_t>(next));
    for (int l = 1; l < next; ++l) {
        out.rooms[std::size_t(l - 1)].id = l;
        out.rooms[std::size_t(l - 1)].z_min = 1e300;
        out.rooms[std::size_t(l - 1)].z_max = -1e300;
        column[std::size_t(l)].assign(C, 0);
    }
    std::vector<std::map<int, std::size_t>> per_storey(static_cast<std::size_t>(next));
    for (std::size_t k = 0; k < N; ++k) {
        const int l = V.label[k];
        if (l <= 0) continue;
        RoomInfo& r = out.rooms[std::size_t(l - 1)];
        const std::size_t col = k % C;
        const Eigen::Vector3d q = V.origin + Eigen::Vector3d(x_of(col) + 0.5, y_of(col) + 0.5, double(k / C) + 0.5) * vox;
        r.centroid += q;
        r.z_min = std::min(r.z_min, q.z() - vox / 2);
        r.z_max = std::max(r.z_max, q.z() + vox / 2);
        ++count[std::size_t(l)];
        column[std::size_t(l)][col] = 1;
        ++per_storey[std::size_t(l)][storey_of(storeys, q.z())];
    }
    for (int l = 1; l < next; ++l) {
        RoomInfo& r = out.rooms[std::size_t(l - 1)];
        r.centroid /= double(std::max<std::size_t>(1, count[std::size_t(l)]));
        r.volume_m3 = double(count[std::size_t(l)]) * vox * vox * vox;
        r.floor_area_m2 = double(std::count(column[std::size_t(l)].begin(), column[std::size_t(l)].end(), 1)) * vox * vox;
        for (const auto& [s, n] : per_storey[std::size_t(l)])
            if (s >= 0 && on_storey(n, count[std::size_t(l)])) r.storeys.push_back(s);
    }
    int door_id = 1;
    for (const auto& [ab, ct] : contacts()) {
        DoorInfo d;
        d.id = door_id++;
        d.room_a = ab.first;
        d.room_b = ab.second;
        extent(largest_patch(ct), d.width_m, d.height_m, d.centre, true);
        d.centre += c.origin;
        out.doors.push_back(d);
        for (int s : {0, 1}) {
            RoomInfo& r = out.rooms[std::size_t((s ? ab.second : ab.first) - 1)];
            r.neighbours.push_back(s ? ab.first : ab.second);
            r.doors.push_back(d.id);
        }
    }
    out.point_room.assign(c.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 8192), [&](const auto& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const auto sp = scans.sensor_position(i);
            const Eigen::Vector3d e(c.x[i], c.y[i], c.z[i]);
            if (!sp) {
                // No sensor: the first labelled voxel among the point's 26 neighbours, in a fixed order.
                int x, y, z;
                if (!cell(e, x, y, z)) continue;
                for (int dz = -1; dz <= 1 && !out.point_room[i]; ++dz)
                    for (int dy = -1; dy <= 1 && !out.point_room[i]; ++dy)
                        for (int dx = -1; dx <= 1 && !out.point_room[i]; ++dx) {
                            const int X = x + dx, Y = y + dy, Z = z + dz;
                            if (X >= 0 && Y >= 0 && Z >= 0 && X < V.nx && Y < V.ny && Z < V.nz) out.point_room[i] = std::max(0, V.label_at(X, Y, Z));
                        }
                continue;
            }
            const Eigen::Vector3d toward = (*sp - c.origin - e).normalized();
            // The free voxel in front of the surface the point lies on.
            for (double back : {1.0, 2.0}) {
                int x, y, z;
                if (!cell(e + toward * (back * vox), x, y, z)) continue;
                const int l = V.label_at(x, y, z);
                if (l > 0) {
                    out.point_room[i] = l;
                    break;
                }
            }
        }
    });
    return out;
}

}  // namespace indoormap
