#include "indoormap/preprocess/dynamic_objects.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/voxel_traversal.hpp"

#include <Eigen/Dense>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <cmath>

namespace indoormap {

namespace {

struct Grid {
    Eigen::Vector3d lo;  // local coordinates of the grid corner
    double voxel = 0.2;
    int nx = 0, ny = 0, nz = 0;
    std::size_t size() const { return std::size_t(nx) * std::size_t(ny) * std::size_t(nz); }
    bool cell(const Eigen::Vector3d& p, int& x, int& y, int& z) const {
        x = int(std::floor((p.x() - lo.x()) / voxel));
        y = int(std::floor((p.y() - lo.y()) / voxel));
        z = int(std::floor((p.z() - lo.z()) / voxel));
        return x >= 0 && y >= 0 && z >= 0 && x < nx && y < ny && z < nz;
    }
    std::size_t index(int x, int y, int z) const { return (std::size_t(z) * std::size_t(ny) + std::size_t(y)) * std::size_t(nx) + std::size_t(x); }
};

struct Surface {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    std::uint32_t hits = 0;
    std::uint64_t observers = 0;  // bit (observation mod 64) of every observation that hit the voxel
    Eigen::Vector3d centre, normal;
    bool planar = false;
};

// Visit the voxels a segment from a to b crosses (Amanatides & Woo), up to but not including b's voxel.
template <class F>
void traverse(const Grid& g, const Eigen::Vector3d& a, const Eigen::Vector3d& b, F&& visit) {
    int x, y, z, ex, ey, ez;
    if (!g.cell(a, x, y, z)) return;  // sensors outside the grid: skipped
    g.cell(b, ex, ey, ez);
    traverse_voxels(a, b, g.lo, g.voxel, {g.nx, g.ny, g.nz}, {x, y, z}, {ex, ey, ez}, visit);
}

// Static scans: a spherical range image per scan, each cell holding the nearest return in it. A point of
// scan A lies in space scan B saw as empty when B's nearest return around its direction (the cell and its 8
// neighbours, so depth edges never count) is clearly farther than the point.
std::vector<bool> seen_through_static(const ScanSet& s, const DynamicParams& p, Context& ctx) {
    const PointCloud& c = s.points;
    const std::size_t n = c.size(), m = s.scans.size();
    struct Image {
        Eigen::Vector3d vp;
        int w = 0, h = 0;
        double step = 0;
        std::vector<float> range;
        int cell(const Eigen::Vector3d& d, int& x, int& y) const {
            const double az = std::atan2(d.y(), d.x()) + M_PI, el = std::atan2(d.z(), std::hypot(d.x(), d.y())) + M_PI / 2;
            x = std::min(w - 1, int(az / step));
            y = std::min(h - 1, int(el / step));
            return 0;
        }
    };
    std::vector<Image> img(m);
    tbb::parallel_for(std::size_t(0), m, [&](std::size_t k) {
        const Scan& sc = s.scans[k];
        Image& im = img[k];
        im.vp = sc.viewpoint->position - c.origin;
        // Cells twice the mean angular spacing of the scan's returns, so the image has no holes between them.
        const double np = std::max<double>(double(sc.size()), 100.0);
        im.step = std::clamp(2.0 * std::sqrt(4 * M_PI / np), p.min_cell_rad, 0.2);
        im.w = int(std::ceil(2 * M_PI / im.step));
        im.h = int(std::ceil(M_PI / im.step)) + 1;
        im.range.assign(std::size_t(im.w) * std::size_t(im.h), std::numeric_limits<float>::infinity());
        for (std::size_t i = sc.begin; i < sc.end; ++i) {
            const Eigen::Vector3d d = Eigen::Vector3d(c.x[i], c.y[i], c.z[i]) - im.vp;
            int x, y;
            im.cell(d, x, y);
            float& r = im.range[std::size_t(y) * std::size_t(im.w) + std::size_t(x)];
            r = std::min(r, float(d.norm()));
        }
        // Cells without a return (glass, sky, beyond range) say nothing: mark them "unknown" as 0.
        for (auto& r : im.range)
            if (!std::isfinite(r)) r = 0.0f;
    });
    std::vector<bool> keep(n, true);
    Progress progress(ctx, "dynamic objects", m);
    for (std::size_t a = 0; a < m; ++a) {
        // Compare with the nearest other scans only.
        std::vector<std::pair<double, std::size_t>> near;
        for (std::size_t b = 0; b < m; ++b)
            if (b != a) near.push_back({(img[b].vp - img[a].vp).norm(), b});
        std::sort(near.begin(), near.end());
        if (near.size() > p.compare_scans) near.resize(p.compare_scans);
        const Scan& sa = s.scans[a];
        tbb::parallel_for(tbb::blocked_range<std::size_t>(sa.begin, sa.end, 4096), [&](const auto& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) {
                const Eigen::Vector3d q(c.x[i], c.y[i], c.z[i]);
                for (const auto& [dist, b] : near) {
                    const Image& im = img[b];
                    const Eigen::Vector3d d = q - im.vp;
                    const double len = d.norm();
                    int x, y;
                    im.cell(d, x, y);
                    float nearest = std::numeric_limits<float>::infinity();
                    for (int dy = -1; dy <= 1; ++dy) {
                        const int yy = y + dy;
                        if (yy < 0 || yy >= im.h) continue;
                        for (int dx = -1; dx <= 1; ++dx) {
                            const int xx = (x + dx + im.w) % im.w;
                            const float rr = im.range[std::size_t(yy) * std::size_t(im.w) + std::size_t(xx)];
                            nearest = std::min(nearest, rr == 0.0f ? 0.0f : rr);  // unknown cells veto
                        }
                    }
                    if (nearest > len + p.end_margin_m + 0.01 * len) {
                        keep[i] = false;
                        break;
                    }
                }
            }
        });
        progress.advance();
        ctx.check_cancelled();
    }
    return keep;
}

}  // namespace

std::vector<bool> dynamic_object_mask(const ScanSet& s, const DynamicParams& p, Context& ctx) {
    if (!(p.voxel_m > 0)) throw UsageError("dynamic objects: voxel must be positive");
    const PointCloud& c = s.points;
    const std::size_t n = c.size();
    std::vector<bool> keep(n, true);
    if (n == 0 || !s.has_sensor_positions()) return keep;
    auto timer = ctx.timer("dynamic objects");
    // Observation of each point: its scan, or its slice of the trajectory.
    std::vector<std::uint32_t> obs(n, 0);
    std::uint32_t n_obs = 0;
    const bool static_scans = s.viewpoint_count() == s.scans.size() && s.scans.size() > 1;
    if (static_scans) {
        for (std::size_t i = 0; i < n; ++i) obs[i] = c.scan_id[i];
        n_obs = std::uint32_t(s.scans.size());
    } else if (!s.trajectory.empty() && c.has_time()) {
        const double t0 = s.trajectory.poses.front().time;
        for (std::size_t i = 0; i < n; ++i) {
            obs[i] = std::uint32_t(std::max(0.0, (c.time[i] - t0) / p.slice_s));
            n_obs = std::max(n_obs, obs[i] + 1);
        }
    }
    if (n_obs < 2) return keep;
    if (static_scans) return seen_through_static(s, p, ctx);

    // Grid over the points (local coordinates), coarsened if it would be huge.
    Bounds b = c.bounds();
    Grid g;
    g.voxel = p.voxel_m;
    const Eigen::Vector3d ext = b.size();
    while ((ext.x() / g.voxel + 3) * (ext.y() / g.voxel + 3) * (ext.z() / g.voxel + 3) > 2e8) g.voxel *= 1.5;
    g.lo = b.min - c.origin - Eigen::Vector3d::Constant(g.voxel);
    g.nx = int(ext.x() / g.voxel) + 3;
    g.ny = int(ext.y() / g.voxel) + 3;
    g.nz = int(ext.z() / g.voxel) + 3;
    std::vector<std::int32_t> slot(g.size(), -1);
    std::vector<Surface> surf;
    std::vector<std::int32_t> point_slot(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
        int x, y, z;
        const Eigen::Vector3d q(c.x[i], c.y[i], c.z[i]);
        if (!g.cell(q, x, y, z)) continue;
        std::int32_t& sl = slot[g.index(x, y, z)];
        if (sl < 0) {
            sl = std::int32_t(surf.size());
            surf.emplace_back();
        }
        Surface& f = surf[std::size_t(sl)];
        f.sum += q;
        f.outer += q * q.transpose();
        ++f.hits;
        f.observers |= std::uint64_t(1) << (obs[i] % 64);
        point_slot[i] = sl;
    }
    tbb::parallel_for(std::size_t(0), surf.size(), [&](std::size_t k) {
        Surface& f = surf[k];
        f.centre = f.sum / double(f.hits);
        if (f.hits < 3) return;
        const Eigen::Matrix3d cov = f.outer / double(f.hits) - f.centre * f.centre.transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(cov);
        f.normal = es.eigenvectors().col(0);
        f.planar = es.eigenvalues()(0) < 0.1 * es.eigenvalues()(1);
    });
    // Rays: a uniform sample of the points, each from its sensor position.
    const std::size_t stride = std::max<std::size_t>(1, (n + p.max_rays - 1) / p.max_rays);
    std::vector<std::atomic<std::uint32_t>> through(surf.size());
    const Eigen::Vector3d origin = c.origin;
    Progress progress(ctx, "dynamic objects", n / stride);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n / stride, 4096), [&](const auto& r) {
        for (std::size_t j = r.begin(); j < r.end(); ++j) {
            const std::size_t i = j * stride;
            const auto sp = s.sensor_position(i);
            if (!sp) continue;
            const Eigen::Vector3d a = *sp - origin, e(c.x[i], c.y[i], c.z[i]);
            const Eigen::Vector3d d = e - a;
            const std::uint64_t bit = std::uint64_t(1) << (obs[i] % 64);
            const double len = d.norm();
            if (len < 2 * p.end_margin_m) continue;
            const double t_end = 1.0 - p.end_margin_m / len;  // the ray's own surface: noise puts it there
            traverse(g, a, e, [&](int x, int y, int z) {
                const std::int32_t sl = slot[g.index(x, y, z)];
                if (sl < 0) return;
                const Surface& f = surf[std::size_t(sl)];
                if (f.observers & bit) return;
                double t;
                if (f.planar) {
                    // A planar voxel counts a ray only where it crosses the plane inside the voxel: a ray that
                    // grazes a wall runs beside its plane and proves nothing.
                    const double dn = f.normal.dot(d);
                    if (std::abs(dn) < 1e-9 * len) return;
                    t = f.normal.dot(f.centre - a) / dn;
                    const Eigen::Vector3d hit = a + t * d;
                    const Eigen::Vector3d lo = g.lo + Eigen::Vector3d(x, y, z) * g.voxel;
                    if ((hit.array() < lo.array() - 1e-3).any() || (hit.array() > lo.array() + g.voxel + 1e-3).any()) return;
                } else {
                    // Scattered points: the ray must pass close to their centre.
                    t = (f.centre - a).dot(d) / (len * len);
                    if ((a + t * d - f.centre).norm() > 0.35 * g.voxel) return;
                }
                if (t <= 0 || t >= t_end) return;
                through[std::size_t(sl)].fetch_add(1, std::memory_order_relaxed);
            });
        }
        progress.advance(r.size());
        ctx.check_cancelled();
    });
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t sl = point_slot[i];
        if (sl < 0) continue;
        const double free_rays = double(through[std::size_t(sl)].load());
        keep[i] = !(free_rays >= p.min_free_rays && free_rays * double(stride) >= p.free_to_hit_ratio * double(surf[std::size_t(sl)].hits));
    }
    return keep;
}

}  // namespace indoormap
