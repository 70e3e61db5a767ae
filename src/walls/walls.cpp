#include "indoormap/walls/walls.hpp"

#include "indoormap/core/error.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <unordered_map>

namespace indoormap {

std::vector<std::vector<Eigen::Vector2d>> wall_faces(const std::vector<WallSegment>& walls, double min_area_m2);

namespace {

using V2 = Eigen::Vector2d;

struct Line {
    V2 n = V2(1, 0);  // unit normal
    double c = 0;     // n·p = c
    V2 dir() const { return {-n.y(), n.x()}; }
    double dist(const V2& p) const { return n.dot(p) - c; }
};

Line fit_line(const std::vector<V2>& pts, const std::vector<std::uint32_t>& idx) {
    V2 mean = V2::Zero();
    for (auto i : idx) mean += pts[i];
    mean /= double(idx.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (auto i : idx) {
        const V2 d = pts[i] - mean;
        cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Line l;
    l.n = es.eigenvectors().col(0).normalized();
    l.c = l.n.dot(mean);
    return l;
}

// A face segment found by RANSAC + clipping.
struct Piece {
    Line line;
    double u0 = 0, u1 = 0;              // along line.dir()
    std::vector<std::uint32_t> points;  // into the slice points
    double rms = 0;
};

// Occupied stretches of sorted 1D coordinates on a grid, bridging gaps below max_gap.
std::vector<std::pair<double, double>> occupied_runs(std::vector<double> u, double cell, double max_gap) {
    std::vector<std::pair<double, double>> out;
    if (u.empty()) return out;
    std::sort(u.begin(), u.end());
    double s = u.front(), e = u.front();
    for (std::size_t i = 1; i < u.size(); ++i) {
        if (u[i] - e > std::max(max_gap, cell)) {
            out.push_back({s, e + cell});
            s = u[i];
        }
        e = u[i];
    }
    out.push_back({s, e + cell});
    return out;
}

double covered(const std::vector<double>& u_sorted, double a, double b, double cell) {
    // Share of the cells of [a, b] that hold a point.
    if (b <= a) return 0;
    const std::size_t cells = std::size_t(std::ceil((b - a) / cell));
    std::vector<bool> occ(cells, false);
    for (double v : u_sorted)
        if (v >= a && v < b) occ[std::min(cells - 1, std::size_t((v - a) / cell))] = true;
    return double(std::count(occ.begin(), occ.end(), true)) / double(cells);
}

struct Extractor {
    const WallParams& p;
    std::vector<V2> pts;  // slice, thinned, local coordinates
    std::vector<V2> low;  // the low band (openings)
    std::vector<V2> top;     // the slice's top 10 cm: walls reach it, cupboards and shelves do not
    std::vector<V2> bottom;  // the slice's bottom 10 cm: what the top is compared with
    std::vector<V2> mid;  // 1.0-1.6 m: doors and windows leave gaps here (the slice runs over their lintels)
    std::mt19937_64 rng;

    std::vector<Piece> ransac() {
        std::vector<Piece> pieces;
        const std::size_t m = pts.size();
        std::vector<char> active(m, 1);
        // Neighbour cells for sampling pairs on the same wall.
        const double cell = 0.5;
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
        auto key = [&](const V2& q) {
            return (std::uint64_t(std::int64_t(std::floor(q.x() / cell)) + (1 << 24)) << 32) |
                   std::uint64_t(std::int64_t(std::floor(q.y() / cell)) + (1 << 24));
        };
        for (std::uint32_t i = 0; i < m; ++i) grid[key(pts[i])].push_back(i);
        std::vector<std::uint32_t> alive(m);
        std::iota(alive.begin(), alive.end(), 0);
        int failures = 0;
        while (alive.size() >= p.min_inliers && pieces.size() < 2000 && failures < 200) {
            // Score hypotheses on a sample of the remaining points.
            std::vector<std::uint32_t> sample;
            const std::size_t step = std::max<std::size_t>(1, alive.size() / 3000);
            for (std::size_t k = 0; k < alive.size(); k += step) sample.push_back(alive[k]);
            Line best;
            std::size_t best_score = 0;
            for (int it = 0; it < p.ransac_iterations; ++it) {
                const std::uint32_t i = alive[std::uniform_int_distribution<std::size_t>(0, alive.size() - 1)(rng)];
                // A partner from the same or a neighbouring cell.
                std::vector<std::uint32_t> cand;
                const std::int64_t cx = std::int64_t(std::floor(pts[i].x() / cell)), cy = std::int64_t(std::floor(pts[i].y() / cell));
                for (int dx = -1; dx <= 1; ++dx)
                    for (int dy = -1; dy <= 1; ++dy) {
                        auto g = grid.find((std::uint64_t(cx + dx + (1 << 24)) << 32) | std::uint64_t(cy + dy + (1 << 24)));
                        if (g == grid.end()) continue;
                        for (auto j : g->second)
                            if (active[j] && (pts[j] - pts[i]).norm() > 0.15) cand.push_back(j);
                    }
                if (cand.empty()) continue;
                const std::uint32_t j = cand[std::uniform_int_distribution<std::size_t>(0, cand.size() - 1)(rng)];
                const V2 d = (pts[j] - pts[i]).normalized();
                Line l;
                l.n = V2(-d.y(), d.x());
                l.c = l.n.dot(pts[i]);
                std::size_t score = 0;
                for (auto k : sample) score += std::abs(l.dist(pts[k])) < p.inlier_m;
                if (score > best_score) {
                    best_score = score;
                    best = l;
                }
            }
            if (best_score == 0) break;
            // Refine on all remaining points: inliers, total least squares, inliers again.
            std::vector<std::uint32_t> in;
            for (int round = 0; round < 2; ++round) {
                in.clear();
                for (auto k : alive)
                    if (std::abs(best.dist(pts[k])) < p.inlier_m) in.push_back(k);
                if (in.size() < 2) break;
                best = fit_line(pts, in);
            }
            if (in.size() < p.min_inliers) break;  // no line with enough support is left
            // Clip the line into continuous stretches.
            const V2 dir = best.dir();
            std::vector<std::pair<double, std::uint32_t>> along;
            for (auto k : in) along.push_back({dir.dot(pts[k]), k});
            std::sort(along.begin(), along.end());
            std::size_t s = 0;
            bool any = false;
            for (std::size_t k = 1; k <= along.size(); ++k) {
                if (k < along.size() && along[k].first - along[k - 1].first <= std::max(p.max_gap_m, p.grid_m)) continue;
                const double u0 = along[s].first, u1 = along[k - 1].first;
                if (u1 - u0 >= p.min_length_m && k - s >= 10) {
                    Piece pc;
                    pc.line = best;
                    pc.u0 = u0;
                    pc.u1 = u1;
                    double ss = 0;
                    for (std::size_t q = s; q < k; ++q) {
                        pc.points.push_back(along[q].second);
                        ss += best.dist(pts[along[q].second]) * best.dist(pts[along[q].second]);
                    }
                    pc.rms = std::sqrt(ss / double(k - s));
                    pieces.push_back(std::move(pc));
                    any = true;
                }
                s = k;
            }
            failures = any ? 0 : failures + 1;
            for (auto k : in) active[k] = 0;
            alive.erase(std::remove_if(alive.begin(), alive.end(), [&](std::uint32_t k) { return !active[k]; }), alive.end());
        }
        return pieces;
    }

    std::vector<WallSegment> cluster(const std::vector<Piece>& pieces, std::vector<WallOpening>& openings) {
        const std::size_t n = pieces.size();
        std::vector<int> parent(n);
        std::iota(parent.begin(), parent.end(), 0);
        std::function<int(int)> find = [&](int x) { return parent[std::size_t(x)] == x ? x : parent[std::size_t(x)] = find(parent[std::size_t(x)]); };
        const double cos_tol = std::cos(p.cluster_angle_deg * M_PI / 180);
        const double max_opening = 3.0;
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j) {
                const auto &a = pieces[i], &b = pieces[j];
                const double dot = a.line.n.dot(b.line.n);
                if (std::abs(dot) < cos_tol) continue;
                const V2 dir = a.line.dir();
                // b's stretch in a's frame.
                const V2 b0 = b.line.dir() * b.u0 + b.line.n * b.line.c, b1 = b.line.dir() * b.u1 + b.line.n * b.line.c;
                double v0 = dir.dot(b0), v1 = dir.dot(b1);
                if (v0 > v1) std::swap(v0, v1);
                const double gap = std::max(v0 - a.u1, a.u0 - v1);
                if (gap > max_opening) continue;
                const V2 mid = (b0 + b1) / 2;
                if (std::abs(a.line.dist(mid)) > p.cluster_distance_m) continue;
                // Pieces on one line but far apart along it are separate walls; parallel faces must overlap.
                if (std::abs(a.line.dist(mid)) > 0.06 && gap > 0) continue;
                parent[std::size_t(find(int(i)))] = find(int(j));
            }
        std::map<int, std::vector<std::size_t>> groups;
        for (std::size_t i = 0; i < n; ++i) groups[find(int(i))].push_back(i);
        std::vector<WallSegment> walls;
        for (auto& [root, members] : groups) {
            // Reference direction: the piece with most points; normals oriented alike.
            std::size_t ref = members[0];
            for (auto m : members)
                if (pieces[m].points.size() > pieces[ref].points.size()) ref = m;
            const Line L = pieces[ref].line;
            const V2 dir = L.dir();
            // Faces: offsets of the members' points from L, clustered within 7 cm (doubled faces of
            // mis-registered scans stay one face).
            std::vector<std::pair<double, std::size_t>> offs;
            std::size_t total = 0;
            for (auto m : members) {
                double o = 0;
                for (auto k : pieces[m].points) o += L.dist(pts[k]);
                offs.push_back({o / double(pieces[m].points.size()), pieces[m].points.size()});
                total += pieces[m].points.size();
            }
            std::sort(offs.begin(), offs.end());
            std::vector<std::pair<double, std::size_t>> faces;  // mean offset, weight
            for (const auto& [o, w] : offs) {
                if (!faces.empty() && std::abs(o - faces.back().first / double(faces.back().second)) < 0.07) {
                    faces.back().first += o * double(w);
                    faces.back().second += w;
                } else {
                    faces.push_back({o * double(w), w});
                }
            }
            for (auto& f : faces) f.first /= double(f.second);
            // Keep the two faces farthest apart that each hold at least 10 % of the points.
            double lo = 1e300, hi = -1e300;
            for (const auto& f : faces)
                if (double(f.second) >= 0.1 * double(total)) {
                    lo = std::min(lo, f.first);
                    hi = std::max(hi, f.first);
                }
            const bool two = hi - lo >= 0.05;
            const double centre = two ? (lo + hi) / 2 : lo;
            // Extent and occupancy along the wall.
            std::vector<double> u;
            double ss = 0;
            std::size_t cnt = 0;
            for (auto m : members)
                for (auto k : pieces[m].points) {
                    u.push_back(dir.dot(pts[k]));
                    const double o = L.dist(pts[k]);
                    const double face = two ? (std::abs(o - lo) < std::abs(o - hi) ? lo : hi) : lo;
                    ss += (o - face) * (o - face);
                    ++cnt;
                }
            std::sort(u.begin(), u.end());
            WallSegment w;
            w.faces = two ? 2 : 1;
            w.thickness_m = two ? hi - lo : 0.0;
            const V2 base = L.n * (L.c + centre);
            w.a = base + dir * u.front();
            w.b = base + dir * (u.back() + p.grid_m);
            w.inliers = cnt;
            w.rms_m = std::sqrt(ss / double(std::max<std::size_t>(1, cnt)));
            w.coverage = covered(u, u.front(), u.back() + p.grid_m, p.grid_m);
            // Openings: gaps of at least 0.5 m in the wall's points 1.0-1.6 m above the floor, within its extent.
            std::vector<double> um;
            for (const auto& q : mid)
                if (L.dist(q) > lo - 0.05 && L.dist(q) < hi + 0.05) {
                    const double v = dir.dot(q);
                    if (v >= u.front() && v <= u.back()) um.push_back(v);
                }
            um.push_back(u.front());
            um.push_back(u.back());
            const auto runs = occupied_runs(um, p.grid_m, 0.1);
            for (std::size_t r = 0; r + 1 < runs.size(); ++r) {
                const double g0 = runs[r].second, g1 = runs[r + 1].first;
                if (g1 - g0 < 0.5) continue;
                WallOpening op;
                op.wall = int(walls.size());
                op.s0 = g0 - u.front();
                op.s1 = g1 - u.front();
                // A door leaves the wall open near the floor too; a window has its sill there.
                std::vector<double> ul;
                for (const auto& q : low)
                    if (L.dist(q) > lo - 0.05 && L.dist(q) < hi + 0.05) ul.push_back(dir.dot(q));
                std::sort(ul.begin(), ul.end());
                op.door = covered(ul, g0 + 0.05, g1 - 0.05, p.grid_m) < 0.3;
                openings.push_back(op);
            }
            // Tall furniture fills the slice but ends below its top; a wall runs on up. The top 10 cm band is
            // compared with the bottom 10 cm band of the slice, so the test does not depend on the density
            // (sparse mobile or far returns leave most 5 cm cells of a thin band empty on a wall too): on
            // cells coarse enough for the bottom band to be mostly covered, the top must be half as covered.
            std::vector<double> ut, ub;
            for (const auto& q : top)
                if (L.dist(q) > lo - 0.05 && L.dist(q) < hi + 0.05) ut.push_back(dir.dot(q));
            for (const auto& q : bottom)
                if (L.dist(q) > lo - 0.05 && L.dist(q) < hi + 0.05) ub.push_back(dir.dot(q));
            std::sort(ut.begin(), ut.end());
            std::sort(ub.begin(), ub.end());
            double cmp_cell = p.grid_m, bottom_cover = covered(ub, u.front(), u.back() + cmp_cell, cmp_cell);
            for (int k = 0; k < 3 && bottom_cover < 0.6; ++k) {
                cmp_cell *= 2;
                bottom_cover = covered(ub, u.front(), u.back() + cmp_cell, cmp_cell);
            }
            const double top_cover = covered(ut, u.front(), u.back() + cmp_cell, cmp_cell);
            if (top_cover < 0.5 * bottom_cover) {
                while (!openings.empty() && openings.back().wall == int(walls.size())) openings.pop_back();
                continue;
            }
            walls.push_back(w);
        }
        return walls;
    }
};

// Move wall ends onto the intersections with the walls they meet (L, T and X junctions).
void snap_junctions(std::vector<WallSegment>& walls, double snap) {
    const std::size_t n = walls.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (int end = 0; end < 2; ++end) {
            V2& E = end ? walls[i].b : walls[i].a;
            const V2 d = (walls[i].b - walls[i].a).normalized();
            double best = snap;
            V2 best_x = E;
            for (std::size_t j = 0; j < n; ++j) {
                if (j == i) continue;
                const V2 e = (walls[j].b - walls[j].a).normalized();
                const double den = d.x() * e.y() - d.y() * e.x();
                if (std::abs(den) < std::sin(20 * M_PI / 180)) continue;  // nearly parallel
                const V2 w0 = walls[j].a - walls[i].a;
                const double t = (w0.x() * e.y() - w0.y() * e.x()) / den;
                const V2 X = walls[i].a + d * t;
                // X must lie on wall j (or within the snap distance of its ends).
                const double s = (X - walls[j].a).dot(e), len_j = (walls[j].b - walls[j].a).norm();
                if (s < -snap || s > len_j + snap) continue;
                const double dist = (X - E).norm();
                if (dist < best) {
                    best = dist;
                    best_x = X;
                }
            }
            E = best_x;
        }
    }
}

}  // namespace

std::vector<FloorPlan> extract_walls(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, const WallParams& p,
                                     Context& ctx) {
    if (!(p.slice_to_m > p.slice_from_m)) throw UsageError("walls: the slice top must lie above its bottom");
    if (!(p.inlier_m > 0) || !(p.grid_m > 0) || p.ransac_iterations < 1) throw UsageError("walls: thresholds must be positive");
    auto timer = ctx.timer("walls");
    std::vector<FloorPlan> plans;
    for (const auto& st : storeys) {
        FloorPlan fp;
        fp.storey = st.index;
        fp.floor_z = st.floor_z;
        Extractor ex{p, {}, {}, {}, {}, {}, std::mt19937_64(p.seed * 7919 + std::uint64_t(st.index))};
        // Slice, thinned to one point per 2 cm cell so that dense patches near a scanner do not dominate.
        std::unordered_map<std::uint64_t, std::pair<V2, int>> thin;
        std::vector<std::uint64_t> order;
        std::vector<bool> keep(cloud.size(), false);
        for (std::size_t i = 0; i < cloud.size(); ++i) {
            const double z = cloud.origin.z() + cloud.z[i];
            if (z < st.z_min || z >= st.z_max) continue;
            const double h = z - st.floor_z;
            const V2 q(cloud.x[i], cloud.y[i]);
            if (h >= p.slice_from_m && h <= p.slice_to_m) {
                keep[i] = true;
                if (h >= p.slice_to_m - 0.1) ex.top.push_back(q);
                if (h <= p.slice_from_m + 0.1) ex.bottom.push_back(q);
                const std::uint64_t k = (std::uint64_t(std::int64_t(std::floor(q.x() / 0.02)) + (1 << 26)) << 32) |
                                        std::uint64_t(std::int64_t(std::floor(q.y() / 0.02)) + (1 << 26));
                auto [it, fresh] = thin.try_emplace(k, V2::Zero(), 0);
                if (fresh) order.push_back(k);
                it->second.first += q;
                ++it->second.second;
            } else if (h >= p.opening_band_from_m && h <= p.opening_band_to_m) {
                ex.low.push_back(q);
            } else if (h >= 1.0 && h <= 1.6) {
                ex.mid.push_back(q);
            }
        }
        for (auto k : order) ex.pts.push_back(thin[k].first / double(thin[k].second));
        fp.slice = cloud;
        fp.slice.filter(keep);
        const auto pieces = ex.ransac();
        fp.walls = ex.cluster(pieces, fp.openings);
        snap_junctions(fp.walls, p.snap_m);
        // Drop walls that snapping shrank below the minimum length; renumber.
        std::vector<WallSegment> kept;
        std::vector<int> new_id(fp.walls.size(), -1);
        for (std::size_t i = 0; i < fp.walls.size(); ++i)
            if (fp.walls[i].length() >= p.min_length_m) {
                new_id[i] = int(kept.size());
                kept.push_back(fp.walls[i]);
            }
        std::vector<WallOpening> ops;
        for (auto op : fp.openings)
            if (new_id[std::size_t(op.wall)] >= 0) {
                op.wall = new_id[std::size_t(op.wall)];
                ops.push_back(op);
            }
        fp.walls = kept;
        fp.openings = ops;
        for (std::size_t i = 0; i < fp.walls.size(); ++i) {
            auto& w = fp.walls[i];
            w.id = int(i) + 1;
            w.storey = st.index;
            w.a += cloud.origin.head<2>();
            w.b += cloud.origin.head<2>();
            w.z_min = st.floor_z + p.slice_from_m;
            w.z_max = st.floor_z + p.slice_to_m;
        }
        for (auto& op : fp.openings) op.wall += 1;
        fp.faces = wall_faces(fp.walls, 1.0);
        ctx.log().debug("storey {}: {} slice points, {} pieces, {} walls, {} faces", st.index, ex.pts.size(), pieces.size(),
                        fp.walls.size(), fp.faces.size());
        plans.push_back(std::move(fp));
    }
    return plans;
}

}  // namespace indoormap
