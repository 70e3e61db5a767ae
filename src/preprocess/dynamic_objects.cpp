#include "indoormap/preprocess/dynamic_objects.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/kdtree.hpp"
#include "indoormap/core/voxel_traversal.hpp"

#include <Eigen/Dense>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <cmath>
#include <cstdio>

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
    std::vector<std::uint8_t> seen_through(n, 0);  // bytes: written from worker threads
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
                        seen_through[i] = 1;
                        break;
                    }
                }
            }
        });
        progress.advance();
        ctx.check_cancelled();
    }
    std::vector<bool> keep(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = !seen_through[i];
    return keep;
}

// The points the rays test: all, or a uniform sample of at most max_tested (the others then take the decision of
// their nearest tested point).
struct Tested {
    std::size_t stride = 1;
    PointCloud sample;              // when stride > 1
    std::vector<std::uint32_t> of;  // tested point -> cloud index
    std::size_t original(std::size_t i) const { return stride > 1 ? std::size_t(of[i]) : i; }
};

// Every stride-th point of c, the stride such that at most max_tested are taken.
Tested tested_points(const PointCloud& c, std::size_t max_tested) {
    const std::size_t n = c.size();
    Tested t;
    t.stride = std::max<std::size_t>(1, (n + max_tested - 1) / std::max<std::size_t>(1, max_tested));
    if (t.stride > 1) {
        t.sample.origin = c.origin;
        for (std::size_t i = 0; i < n; i += t.stride) {
            t.of.push_back(std::uint32_t(i));
            t.sample.x.push_back(c.x[i]);
            t.sample.y.push_back(c.y[i]);
            t.sample.z.push_back(c.z[i]);
        }
    }
    return t;
}

// When a point was measured: its scan, or its time along the walk (from the walk's start, in float).
struct Clock {
    const ScanSet& s;
    bool static_scans;
    float operator()(std::size_t i) const {
        return static_scans ? float(s.points.scan_id[i]) : float(s.points.time[i] - s.trajectory.poses.front().time);
    }
};

// A tested point's local surface: the plane through the mean of its k nearest points of all times and the
// ellipse of their spread in it (1 σ along each in-plane axis).
struct Patch {
    Eigen::Vector3f mean, normal, u;
    float inv_su = 0, inv_sv = 0;  // 0: no surface here
};

// The surface of the points idx[0, found) of T into f; false (f untouched) where they are none. *horizontal,
// when given, says whether their plane is level.
bool fit_patch(const PointCloud& T, const std::uint32_t* idx, std::size_t found, Patch& f, std::uint8_t* horizontal = nullptr) {
    const LocalShape sh = local_shape(T, idx, found);
    const bool level = std::abs(sh.axes.col(0).z()) > std::cos(25.0 * M_PI / 180.0);
    if (horizontal) *horizontal = level;
    // A surface only where the neighbourhood is one: not a line (a scan line of sparse data gives no
    // plane) and thin across.
    const Eigen::Vector3d& ev = sh.eigenvalues;
    if (!(ev(1) > 0.05 * ev(2)) || !(ev(0) < 0.25 * ev(1))) return false;
    // Horizontal surfaces are floors, ceilings, table tops: seen at grazing angles through the noise of
    // far returns, and what a pedestrian shows of them is little.
    if (level) return false;
    f.mean = sh.mean.cast<float>();
    f.normal = sh.axes.col(0).cast<float>();
    f.u = sh.axes.col(2).cast<float>();
    f.inv_su = float(1.0 / std::sqrt(ev(2)));
    f.inv_sv = float(1.0 / std::sqrt(ev(1)));
    return true;
}

// Where the k points are no surface (a corner, an object's edge), their nearest half may be: fitted into f.
void fit_nearest_half(const PointCloud& T, const std::uint32_t* idx, const float* d2, std::size_t found, Patch& f) {
    std::pair<float, std::uint32_t> by_distance[64];
    const std::size_t m = std::min<std::size_t>(64, found);
    for (std::size_t j = 0; j < m; ++j) by_distance[j] = {d2[j], idx[j]};
    const std::size_t h = std::max<std::size_t>(4, m / 2);
    std::partial_sort(by_distance, by_distance + h, by_distance + m);
    std::uint32_t half[64];
    for (std::size_t j = 0; j < h; ++j) half[j] = by_distance[j].second;
    fit_patch(T, half, h, f);
}

// Whether tested point i, with its k nearest points idx and squared distances d2, was seen at one observation
// only (no point of another observation within link2); reach2[i] becomes how far it links (link2; sparse
// points, far from the sensor, as far as twice their 4th neighbour's distance).
bool observed_once(std::size_t i, const std::uint32_t* idx, const float* d2, std::size_t found, const Clock& when, const Tested& tested,
                   float link2, float object_time, std::vector<float>& reach2) {
    const float wi = when(tested.original(i));
    float nearest[4] = {1e30f, 1e30f, 1e30f, 1e30f};
    bool once = true;
    for (std::size_t j = 0; j < found; ++j) {
        if (idx[j] == i) continue;
        if (d2[j] <= link2) once = once && std::abs(when(tested.original(idx[j])) - wi) < object_time;
        if (d2[j] < nearest[3]) {
            std::size_t q = 3;
            while (q > 0 && nearest[q - 1] > d2[j]) nearest[q] = nearest[q - 1], --q;
            nearest[q] = d2[j];
        }
    }
    reach2[i] = std::max(link2, nearest[3] < 1e30f ? 4.0f * nearest[3] : 0.0f);
    return once;
}

// Per tested point: its surface; and for the object vote, whether it was seen at one observation only and is no
// horizontal surface, and how far it links (the vectors of the vote empty without one).
struct Surfaces {
    std::vector<Patch> patch;
    std::vector<std::uint8_t> one_time;
    std::vector<std::uint8_t> flat;  // the k nearest points spread horizontally (floors, table tops)
    std::vector<float> reach2;
};

// The surfaces of the tested points T from their k nearest points (index over T). For the object vote: whether a
// point was seen at one observation only (no point of another scan, or of a time object_time_s apart, within
// object_link_m) and is no horizontal surface (the floor a pedestrian stands on, seen at that time too, would
// join it to the room); and how far it links.
Surfaces local_surfaces(const PointCloud& T, const PointIndex& index, std::size_t k, const Tested& tested, const Clock& when,
                        const DynamicParams& p, bool static_scans, bool vote) {
    const std::size_t nt = T.size();
    Surfaces sf;
    sf.patch.resize(nt);
    const float object_time = static_scans ? 0.5f : float(p.object_time_s);
    const float link2 = float(p.object_link_m * p.object_link_m);
    sf.one_time.assign(vote ? nt : 0, 0);
    sf.flat.assign(vote ? nt : 0, 0);
    sf.reach2.assign(vote ? nt : 0, 0.0f);
    index.all_knn(k, [&](std::size_t i, const std::uint32_t* idx, const float* d2, std::size_t found) {
        const bool once = vote && observed_once(i, idx, d2, found, when, tested, link2, object_time, sf.reach2);
        const bool surface = found >= 4 && fit_patch(T, idx, found, sf.patch[i], vote ? &sf.flat[i] : nullptr);
        if (vote) sf.one_time[i] = once && !sf.flat[i];
        if (found < 4 || surface) return;
        fit_nearest_half(T, idx, d2, found, sf.patch[i]);
    });
    return sf;
}

// The traversal voxels over c's bounds (local coordinates), coarsened if the grid would be huge.
Grid traversal_grid(const PointCloud& c, double voxel_m) {
    const Bounds b = c.bounds();
    Grid g;
    g.voxel = voxel_m;
    const Eigen::Vector3d ext = b.size();
    while ((ext.x() / g.voxel + 3) * (ext.y() / g.voxel + 3) * (ext.z() / g.voxel + 3) > 1e8) g.voxel *= 1.5;
    g.lo = b.min - c.origin - Eigen::Vector3d::Constant(g.voxel);
    g.nx = int(ext.x() / g.voxel) + 3;
    g.ny = int(ext.y() / g.voxel) + 3;
    g.nz = int(ext.z() / g.voxel) + 3;
    return g;
}

// The surfaces binned by voxel, stored in voxel order (a voxel's records sit together in memory), in float:
// pu and pv are the in-plane offsets in units of σ.
struct Record {
    float mx, my, mz, nx, ny, nz, ux, uy, uz, vx, vy, vz;
    float when;
    std::uint32_t point;
};
struct Bins {
    std::vector<std::uint32_t> start;  // voxel v's records: [start[v], start[v + 1])
    std::vector<Record> records;
};

// The tested points' surfaces (patch, for the points T) binned by the voxel of g their point lies in.
Bins bin_surfaces(const Grid& g, const PointCloud& T, const std::vector<Patch>& patch, const Clock& when, const Tested& tested) {
    const std::size_t nt = T.size();
    Bins bins;
    std::vector<std::uint32_t>& start = bins.start;
    start.assign(g.size() + 1, 0);
    std::vector<std::size_t> cell_of(nt, SIZE_MAX);
    for (std::size_t i = 0; i < nt; ++i) {
        if (patch[i].inv_su == 0.0f) continue;
        int x, y, z;
        g.cell(Eigen::Vector3d(T.x[i], T.y[i], T.z[i]), x, y, z);
        cell_of[i] = g.index(x, y, z);
        ++start[cell_of[i] + 1];
    }
    for (std::size_t v = 0; v < g.size(); ++v) start[v + 1] += start[v];
    std::vector<Record>& records = bins.records;
    records.resize(start.back());
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < nt; ++i) {
        if (cell_of[i] == SIZE_MAX) continue;
        const Patch& f = patch[i];
        const Eigen::Vector3f u = f.u * f.inv_su, v = f.normal.cross(f.u) * f.inv_sv;
        records[fill[cell_of[i]]++] = {f.mean.x(), f.mean.y(), f.mean.z(), f.normal.x(), f.normal.y(), f.normal.z(),
                                       u.x(), u.y(), u.z(), v.x(), v.y(), v.z(), when(tested.original(i)), std::uint32_t(i)};
    }
    return bins;
}

// Rays: a uniform sample of the points, each from its sensor position. A ray crosses point i when it
// passes through the plane of i's surface inside its 1 σ ellipse (at an edge that ellipse stays inside the
// surface, so rays passing a door jamb do not count), steeper than 10°, clearly before its own end, at
// another time than i was measured (same_time apart at least). Returns the crossings of each of the nt
// tested points.
std::vector<std::atomic<std::uint16_t>> count_crossings(const ScanSet& s, const DynamicParams& p, const Grid& g, const Bins& bins,
                                                        const Clock& when, float same_time, std::size_t nt, Context& ctx) {
    const PointCloud& c = s.points;
    const std::size_t n = c.size();
    const std::vector<std::uint32_t>& start = bins.start;
    const std::vector<Record>& records = bins.records;
    const std::size_t stride = std::max<std::size_t>(1, (n + p.max_rays - 1) / p.max_rays);
    std::vector<std::atomic<std::uint16_t>> crossed(nt);
    const Eigen::Vector3d origin = c.origin;
    const double sin_min = std::sin(10.0 * M_PI / 180.0);
    Progress progress(ctx, "dynamic objects", n / stride);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n / stride, 4096), [&](const auto& r) {
        for (std::size_t j = r.begin(); j < r.end(); ++j) {
            const std::size_t ray = j * stride;
            const auto sp = s.sensor_position(ray);
            if (!sp) continue;
            const Eigen::Vector3d a = *sp - origin, e(c.x[ray], c.y[ray], c.z[ray]);
            const Eigen::Vector3d d = e - a;
            const double len = d.norm();
            if (len < 2 * p.end_margin_m) continue;
            const double t_end = 1.0 - p.end_margin_m / len;
            const float t_ray = when(ray);
            const float ax = float(a.x()), ay = float(a.y()), az = float(a.z());
            const float dx = float(d.x()), dy = float(d.y()), dz = float(d.z());
            const float min_dn = float(sin_min * len), te = float(t_end);
            traverse(g, a, e, [&](int x, int y, int z) {
                const std::size_t v = g.index(x, y, z);
                for (std::uint32_t m = start[v]; m < start[v + 1]; ++m) {
                    const Record& f = records[m];
                    if (std::abs(f.when - t_ray) < same_time) continue;
                    const float dn = f.nx * dx + f.ny * dy + f.nz * dz;
                    if (std::abs(dn) < min_dn) continue;
                    const float t = (f.nx * (f.mx - ax) + f.ny * (f.my - ay) + f.nz * (f.mz - az)) / dn;
                    if (t <= 0 || t >= te) continue;
                    const float ox = ax + t * dx - f.mx, oy = ay + t * dy - f.my, oz = az + t * dz - f.mz;
                    const float pu = ox * f.ux + oy * f.uy + oz * f.uz, pv = ox * f.vx + oy * f.vy + oz * f.vz;
                    if (pu * pu + pv * pv > 1.0f) continue;
                    std::atomic<std::uint16_t>& cr = crossed[f.point];
                    std::uint16_t old = cr.load(std::memory_order_relaxed);
                    while (old < 0xffff && !cr.compare_exchange_weak(old, std::uint16_t(old + 1), std::memory_order_relaxed)) {
                    }
                }
            });
        }
        progress.advance(r.size());
        ctx.check_cancelled();
    });
    return crossed;
}

// Objects for the vote: points seen once, joined as a pass goes (a lock-free union-find, the smaller index the
// root: the components do not depend on the order).
struct Objects {
    std::vector<std::atomic<std::uint32_t>> parent;
    explicit Objects(std::size_t n) : parent(n) {
        for (std::size_t i = 0; i < parent.size(); ++i) parent[i].store(std::uint32_t(i), std::memory_order_relaxed);
    }
    std::uint32_t find(std::uint32_t x) {
        for (;;) {
            std::uint32_t up = parent[x].load(std::memory_order_relaxed);
            if (up == x) return x;
            const std::uint32_t upup = parent[up].load(std::memory_order_relaxed);
            if (upup != up) parent[x].compare_exchange_weak(up, upup, std::memory_order_relaxed);
            x = upup;
        }
    }
    void unite(std::uint32_t a, std::uint32_t b) {
        for (;;) {
            a = find(a), b = find(b);
            if (a == b) return;
            if (a < b) std::swap(a, b);
            std::uint32_t expected = a;
            if (parent[a].compare_exchange_strong(expected, b, std::memory_order_relaxed)) return;
        }
    }
};

// A point is dynamic when its neighbourhood (its k nearest tested points) was crossed: enough crossings in all,
// and a share of its neighbours crossed at least once (a lone crossing near a door jamb or a grazed edge is not
// enough). In the same pass, with a vote, the points seen once are joined within their reach into objects.
std::vector<std::uint8_t> crossed_neighbourhoods(const PointIndex& index, std::size_t k, const DynamicParams& p, const Surfaces& sf,
                                                 const std::vector<std::atomic<std::uint16_t>>& crossed, bool vote, Objects& objects) {
    std::vector<std::uint8_t> dynamic(sf.patch.size(), 0);
    index.all_knn(k, [&](std::size_t i, const std::uint32_t* idx, const float* d2, std::size_t found) {
        if (vote && sf.one_time[i])
            for (std::size_t j = 0; j < found; ++j)
                if (idx[j] != i && sf.one_time[idx[j]] && d2[j] <= sf.reach2[i]) objects.unite(std::uint32_t(i), idx[j]);
        // The share counts the neighbours a ray could cross (those with a surface).
        std::size_t total = 0, hit = 0, testable = 0;
        for (std::size_t j = 0; j < found; ++j) {
            const std::uint16_t x = crossed[idx[j]].load(std::memory_order_relaxed);
            total += x;
            hit += x > 0;
            testable += sf.patch[idx[j]].inv_su != 0.0f;
        }
        dynamic[i] = total >= std::size_t(p.min_crossings) && double(hit) >= p.min_crossed_share * double(testable);
    });
    return dynamic;
}

// Object vote. A pedestrian or a moved object is a surface seen at one observation only, apart from
// anything seen at other times: the points of such a patch, linked within object_link_m, form one
// object. Where the rays show part of it seen through (at least object_share of its points), all of it
// goes: the rest had no ray of another time near it (a walk leaves the room soon after passing) or no
// surface of its own, not evidence of being static. A floor, wall or piece of furniture seen at other
// times too is no part of such an object, so the vote never reaches it.
void vote_objects(const std::vector<std::uint8_t>& one_time, Objects& objects, double object_share, std::vector<std::uint8_t>& dynamic) {
    const std::size_t nt = one_time.size();
    std::vector<std::uint32_t> size(nt, 0), moving(nt, 0);
    for (std::size_t i = 0; i < nt; ++i)
        if (one_time[i]) {
            const std::uint32_t r = objects.find(std::uint32_t(i));
            ++size[r];
            moving[r] += dynamic[i];
        }
    for (std::size_t i = 0; i < nt; ++i)
        if (one_time[i]) {
            const std::uint32_t r = objects.find(std::uint32_t(i));
            if (double(moving[r]) >= object_share * double(size[r])) dynamic[i] = 1;
        }
}

// keep, less the dynamic points: the tested ones' own decisions, the others' their nearest tested point's.
void drop_dynamic(const PointCloud& c, const Tested& tested, const PointIndex& index, const std::vector<std::uint8_t>& dynamic,
                  std::vector<bool>& keep) {
    const std::size_t n = c.size();
    if (tested.stride == 1) {
        for (std::size_t i = 0; i < n; ++i) keep[i] = keep[i] && !dynamic[i];
        return;
    }
    std::vector<std::uint8_t> nearest_dynamic(n, 0);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        const float q[3] = {c.x[i], c.y[i], c.z[i]};
        std::uint32_t nearest = 0;
        float d2 = 0;
        nearest_dynamic[i] = index.knn(q, 1, &nearest, &d2) == 1 && dynamic[nearest];
    });
    for (std::size_t i = 0; i < n; ++i) keep[i] = keep[i] && !nearest_dynamic[i];
}

}  // namespace

std::vector<bool> dynamic_object_mask(const ScanSet& s, const DynamicParams& p, Context& ctx) {
    if (!(p.voxel_m > 0)) throw UsageError("dynamic objects: voxel must be positive");
    if (!(p.object_link_m > 0) || !(p.object_time_s > 0) || !(p.object_share > 0 && p.object_share <= 1))
        throw UsageError("dynamic objects: the object vote needs a positive link distance and time, and a share in (0, 1]");
    const PointCloud& c = s.points;
    const std::size_t n = c.size();
    std::vector<bool> keep(n, true);
    if (n == 0 || !s.has_sensor_positions()) return keep;
    auto timer = ctx.timer("dynamic objects");
    const bool static_scans = s.viewpoint_count() == s.scans.size() && s.scans.size() > 1;
    if (!static_scans && (s.trajectory.empty() || !c.has_time())) return keep;
    // Static scans have two kinds of evidence: the range images of the other scans (dense where a scan
    // sees well) and the rays themselves; a point either finds seen through is dynamic.
    if (static_scans) keep = seen_through_static(s, p, ctx);

    const Tested tested = tested_points(c, p.max_tested);
    const PointCloud& T = tested.stride > 1 ? tested.sample : c;
    const std::size_t nt = T.size();
    const Clock when{s, static_scans};
    const std::size_t k = std::max<std::size_t>(4, p.neighbours);
    const PointIndex index(T);
    const bool vote = p.object_share < 1;
    const Surfaces sf = local_surfaces(T, index, k, tested, when, p, static_scans, vote);
    ctx.check_cancelled();

    const Grid g = traversal_grid(c, p.voxel_m);
    const Bins bins = bin_surfaces(g, T, sf.patch, when, tested);
    const float same_time = static_scans ? 0.5f : float(p.same_time_s);
    const auto crossed = count_crossings(s, p, g, bins, when, same_time, nt, ctx);

    Objects objects(vote ? nt : 0);
    std::vector<std::uint8_t> dynamic = crossed_neighbourhoods(index, k, p, sf, crossed, vote, objects);
    if (static_scans)  // the range images' decisions count too
        for (std::size_t i = 0; i < nt; ++i) dynamic[i] = dynamic[i] || !keep[tested.original(i)];
    if (vote) vote_objects(sf.one_time, objects, p.object_share, dynamic);
    drop_dynamic(c, tested, index, dynamic, keep);
    return keep;
}

}  // namespace indoormap
