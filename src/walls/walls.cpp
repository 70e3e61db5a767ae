#include "indoormap/walls/walls.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/geometry2d.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <tuple>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace indoormap {

std::vector<RoomFace> wall_faces(const std::vector<WallSegment>& walls, double min_area_m2);

namespace {

using V2 = Eigen::Vector2d;

struct Line {
    V2 n = V2(1, 0);  // unit normal
    double c = 0;     // n·p = c
    V2 dir() const { return {-n.y(), n.x()}; }
    double dist(const V2& p) const { return n.dot(p) - c; }
    /// The line through p whose dir() is the unit vector d.
    static Line along(const V2& p, const V2& d) {
        Line l;
        l.n = V2(d.y(), -d.x());
        l.c = l.n.dot(p);
        return l;
    }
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
    bool facet = false;  // cut at a bend from a longer run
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

using V3 = Eigen::Vector3d;  // x, y (local) and height above the storey floor

// The element at the middle of the sorted values (the upper median for an even count).
double middle(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// Least-squares line y = intercept + slope * x through added points.
struct LineFit {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    void add(double x, double y) { n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y; }
    double spread() const { return sxx - sx * sx / n; }  // n times the variance of x
    double slope() const { return (sxy - sx * sy / n) / spread(); }
    double intercept(double slope) const { return (sy - slope * sx) / n; }
};

struct Extractor {
    const WallParams& p;
    std::vector<V2> pts;     // slice, thinned, local coordinates
    std::vector<double> hs;  // mean height above the floor of each thinned slice point
    std::vector<V3> low;     // the low band (openings)
    std::vector<V3> top;     // the slice's top 10 cm: walls reach it, cupboards and shelves do not
    std::vector<V3> bottom;  // the slice's bottom 10 cm: what the top is compared with
    std::vector<V3> mid;     // 1.0-1.6 m: doors and windows leave gaps here (the slice runs over their lintels)
    std::vector<V3> above;   // up to 0.6 m above the slice: the wall over a tall door or window
    std::unordered_set<std::uint64_t> floor_cells;  // 10 cm plan cells where the floor was seen
    std::mt19937_64 rng;
    std::vector<char> facet;  // per wall of cluster(): made of facets of a bent run

    // Where a straight run of points along a line bends (a faceted or curved wall seen as one RANSAC band):
    // Douglas-Peucker on the run's 10 cm profile of median offsets. Returns the cut positions along the line.
    std::vector<double> bends(const Line& line, const std::vector<std::pair<double, std::uint32_t>>& along, std::size_t s,
                              std::size_t e) const {
        std::vector<V2> prof;  // (u, median offset)
        const double bin = 0.1;
        for (std::size_t k = s; k < e;) {
            const double b0 = along[k].first;
            std::vector<double> o;
            double um = 0;
            std::size_t q = k;
            for (; q < e && along[q].first < b0 + bin; ++q) {
                o.push_back(line.dist(pts[along[q].second]));
                um += along[q].first;
            }
            if (o.size() >= 3) prof.push_back({um / double(q - k), middle(std::move(o))});
            k = q;
        }
        std::vector<double> cuts;
        if (prof.size() < 3) return cuts;
        // The profile's own noise, from the steps between neighbouring bins (a bend barely changes them).
        std::vector<double> steps;
        for (std::size_t k = 1; k < prof.size(); ++k) steps.push_back(std::abs(prof[k].y() - prof[k - 1].y()));
        const double noise = 1.4826 * middle(std::move(steps)) / std::sqrt(2.0);
        const double tol = std::max(p.bend_m, 4 * noise), min_side = 0.4;  // a facet's first or last 20 cm may be cut off
        std::function<void(std::size_t, std::size_t)> dp = [&](std::size_t i, std::size_t j) {
            if (j <= i + 1) return;
            const V2 a = prof[i], d = (prof[j] - a).normalized();
            double worst = 0;
            std::size_t at = i;
            for (std::size_t k = i + 1; k < j; ++k) {
                const V2 r = prof[k] - a;
                const double dev = std::abs(r.x() * d.y() - r.y() * d.x());
                if (dev > worst) worst = dev, at = k;
            }
            if (worst < tol || prof[at].x() - prof[i].x() < min_side / 2 || prof[j].x() - prof[at].x() < min_side / 2) return;
            // A bend turns the wall: the two sides' lines differ in direction and meet at the cut. A step (one
            // wall seen at two offsets, as mis-registered scans show it) keeps the direction and jumps.
            auto side = [&](std::size_t from, std::size_t to) {  // offset = c + slope * u
                LineFit fit;
                for (std::size_t k = from; k <= to; ++k) fit.add(prof[k].x() - prof[at].x(), prof[k].y());
                const double slope = fit.spread() > 1e-12 ? fit.slope() : 0.0;
                return V2(fit.intercept(slope), slope);  // offset at the cut, slope
            };
            const V2 l = side(i, at), r = side(at, j);
            const double turn = std::abs(std::atan(l.y()) - std::atan(r.y()));
            if (turn < p.min_bend_deg * M_PI / 180 || std::abs(l.x() - r.x()) > 2 * tol) return;
            dp(i, at);
            cuts.push_back(prof[at].x());
            dp(at, j);
        };
        dp(0, prof.size() - 1);
        return cuts;
    }

    // Lean of a wall from vertical: offsets from `L` grow by `slope` per metre of height. Fitted to the members'
    // slice points (each with its height) by least squares, starting from the largest piece and taking in the
    // points that the fitted plane explains. Returns the slope and the plane's offset at the floor (the face);
    // {0, 0} for an upright wall, i.e. unless the lean is clearly seen over the slice's height and explains a
    // fifth more points than an upright wall does; nothing for a surface steeper than a wall leans (a sloped
    // ceiling or roof met by the slice: not a wall).
    std::optional<V2> lean(const Line& L, const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, std::size_t ref) const {
        std::vector<std::uint32_t> all;
        for (auto m : members) all.insert(all.end(), pieces[m].points.begin(), pieces[m].points.end());
        std::vector<std::uint32_t> in = pieces[ref].points;
        double a = 0, slope = 0, window = p.inlier_m;
        for (int round = 0; round < 8 && in.size() >= 10; ++round) {
            LineFit fit;
            for (auto k : in) fit.add(hs[k], L.dist(pts[k]));
            if (fit.spread() < 1e-9 * fit.n) break;
            slope = fit.slope();
            a = fit.intercept(slope);
            // The window takes in the noise (3 robust sigmas of the residuals): cut at the noise's own width, it
            // keeps the points near the current plane and the fit stays near its start (a lean found too small).
            std::vector<double> res;
            for (auto k : in) res.push_back(std::abs(L.dist(pts[k]) - a - slope * hs[k]));
            window = std::clamp(3 * 1.4826 * middle(std::move(res)), p.inlier_m, 2.5 * p.inlier_m);
            std::vector<std::uint32_t> next;
            for (auto k : all)
                if (std::abs(L.dist(pts[k]) - a - slope * hs[k]) < window) next.push_back(k);
            if (next == in) break;
            in = std::move(next);
        }
        double h0 = 1e300, h1 = -1e300;
        for (auto k : in) h0 = std::min(h0, hs[k]), h1 = std::max(h1, hs[k]);
        if (std::atan(std::abs(slope)) * 180 / M_PI <= p.min_lean_deg) return V2::Zero();
        // A lean seen in the slice is refined over the wall's points 1.0-1.6 m above the floor too: twice the
        // lever arm, and the foot is where the line is extrapolated to.
        double u0 = 1e300, u1 = -1e300;
        for (auto k : all) u0 = std::min(u0, L.dir().dot(pts[k])), u1 = std::max(u1, L.dir().dot(pts[k]));
        std::vector<V3> below;
        for (const auto& q : mid) {
            const double u = L.dir().dot(q.head<2>());
            if (u >= u0 && u <= u1 && std::abs(L.dist(q.head<2>()) - a - slope * q.z()) < 0.3) below.push_back(q);
        }
        for (int round = 0; round < 4 && !below.empty(); ++round) {
            LineFit fit;
            auto add = [&](const V2& q, double h) {
                if (const double o = L.dist(q); std::abs(o - a - slope * h) < window) fit.add(h, o);
            };
            for (auto k : all) add(pts[k], hs[k]);
            for (const auto& q : below) add(q.head<2>(), q.z());
            if (fit.n < 20 || fit.spread() < 1e-9 * fit.n) break;
            slope = fit.slope();
            a = fit.intercept(slope);
        }
        // The vertical plane through the largest piece must explain clearly fewer points: a lean that a
        // vertical wall's points fit as well is the noise or the sensor's, not the wall's.
        std::vector<double> o;
        for (auto k : pieces[ref].points) o.push_back(L.dist(pts[k]));
        const double upright_offset = middle(std::move(o));
        std::size_t upright = 0, leaning = 0;  // points each plane explains within the RANSAC distance
        for (auto k : all) {
            upright += std::abs(L.dist(pts[k]) - upright_offset) < p.inlier_m;
            leaning += std::abs(L.dist(pts[k]) - a - slope * hs[k]) < p.inlier_m;
        }
        const bool seen = in.size() >= 20 && h1 - h0 >= 0.5 * (p.slice_to_m - p.slice_from_m) && double(leaning) >= 1.2 * double(upright);
        const double lean_deg = std::atan(std::abs(slope)) * 180 / M_PI;
        if (seen && lean_deg > p.max_lean_deg) return std::nullopt;
        return seen && lean_deg > p.min_lean_deg ? V2(slope, a) : V2::Zero();
    }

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
            std::vector<char> release(m, 0);  // inliers that belong to the next facet of a bent wall
            auto add_piece = [&](std::size_t s0, std::size_t s1, const Line& line, bool cut) {
                Piece pc;
                pc.line = line;
                pc.facet = cut;
                pc.u0 = along[s0].first;
                pc.u1 = along[s1 - 1].first;
                double ss = 0;
                for (std::size_t q = s0; q < s1; ++q) {
                    pc.points.push_back(along[q].second);
                    ss += line.dist(pts[along[q].second]) * line.dist(pts[along[q].second]);
                }
                pc.rms = std::sqrt(ss / double(s1 - s0));
                pieces.push_back(std::move(pc));
                any = true;
            };
            // A longer gap is bridged where it is a window in a glass front: the wall is seen under it in the
            // band below the slice (the sill; over two thirds of the gap's 10 cm bins hold points of that band
            // within twice the inlier distance of the line) and the slice sees nothing there within 0.15 m of
            // the line (glass returns nothing; its piers and frames are what the slice sees) over two thirds
            // of them. A door is open down to the floor; a wall seen twice (doubled tablet scans) or hidden by a
            // cupboard has points in the slice beside the line.
            std::vector<double> sill, slice_near;  // positions along the line of points on or near it; on demand
            bool near_ready = false;
            auto window_at = [&](double g0, double g1) {
                if (!near_ready) {
                    for (const auto& q : low)
                        if (std::abs(best.dist(q.head<2>())) < 2 * p.inlier_m) sill.push_back(dir.dot(q.head<2>()));
                    for (const auto& q : pts)
                        if (std::abs(best.dist(q)) < 0.15) slice_near.push_back(dir.dot(q));
                    std::sort(sill.begin(), sill.end());
                    std::sort(slice_near.begin(), slice_near.end());
                    near_ready = true;
                }
                // Strictly between the gap's two inliers (which lie near the line themselves).
                const double from = std::nextafter(g0, g1);
                return covered(sill, from, g1, 0.1) >= 2.0 / 3 && covered(slice_near, from, g1, 0.1) <= 1.0 / 3;
            };
            // A window stands between two stretches of wall, a pier or a frame: five points each at least (one stray
            // return beside a bed's side made a 2.9 m wall of 19 points).
            const double bridged = std::max(p.max_gap_m, p.grid_m);
            auto pier = [&](std::size_t from, std::size_t to) { return to - from >= 5; };
            std::size_t pier_start = 0;
            for (std::size_t k = 1; k <= along.size(); ++k) {
                if (k < along.size() && along[k].first - along[k - 1].first <= bridged) continue;
                if (k < along.size() && pier(pier_start, k)) {
                    std::size_t next = k + 1;
                    while (next < along.size() && along[next].first - along[next - 1].first <= bridged) ++next;
                    if (pier(k, next) && window_at(along[k - 1].first, along[k].first)) {
                        pier_start = k;
                        continue;
                    }
                }
                pier_start = k;
                const double u0 = along[s].first, u1 = along[k - 1].first;
                if (u1 - u0 < p.min_length_m && u1 - u0 >= p.min_length_m / 2 && k - s >= 10) {
                    // A fragment: sparse returns (far from an RGB-D sensor, along a walk) break a wall into
                    // stretches with gaps wider than max_gap. Kept for clustering; a wall needs the minimum
                    // length as a whole (cluster()), so a fragment alone — a cupboard's side — is no wall.
                    add_piece(s, k, best, false);
                } else if (u1 - u0 >= p.min_length_m && k - s >= 10) {
                    // One facet per stretch between bends, each with its own line. The run is long enough to be a
                    // wall, so are its facets down to half that length (a curved wall's chords); a shorter stretch
                    // is the start of the next facet, not this line's, and stays in the pool.
                    std::vector<double> cuts = bends(best, along, s, k);
                    cuts.push_back(1e300);
                    std::size_t f0 = s;
                    for (double cut : cuts) {
                        std::size_t f1 = f0;
                        while (f1 < k && along[f1].first < cut) ++f1;
                        if (f1 > f0 && along[f1 - 1].first - along[f0].first >= p.min_length_m / 2 && f1 - f0 >= 10) {
                            std::vector<std::uint32_t> idx;
                            for (std::size_t q = f0; q < f1; ++q) idx.push_back(along[q].second);
                            add_piece(f0, f1, cuts.size() == 1 ? best : fit_line(pts, idx), cuts.size() > 1);
                        } else if (cuts.size() > 1) {
                            for (std::size_t q = f0; q < f1; ++q) release[along[q].second] = 1;
                        }
                        f0 = f1;
                    }
                }
                s = k;
            }
            failures = any ? 0 : failures + 1;
            for (auto k : in) active[k] = release[k] ? 1 : 0;
            alive.erase(std::remove_if(alive.begin(), alive.end(), [&](std::uint32_t k) { return !active[k]; }), alive.end());
        }
        return pieces;
    }

    static std::uint64_t floor_cell(const V2& q) {
        return (std::uint64_t(std::int64_t(std::floor(q.x() / 0.1)) + (1 << 30)) << 32) |
               std::uint64_t(std::int64_t(std::floor(q.y() / 0.1)) + (1 << 30));
    }
    bool floor_at(const V2& q) const { return floor_cells.count(floor_cell(q)) > 0; }

    // Whether the stretch [g0, g1] along a line is open down to the floor rather than wall that went unseen
    // or an opening above a sill: over a third of it the floor is seen under the wall (offsets lo - 0.2 ...
    // hi + 0.2 from the line: between its faces and a little beyond) with no wall points 0.3-0.8 m above the
    // floor there. Under a window stands its sill, or a desk that hides the floor and the sill alike; a
    // cupboard or bookshelf at the wall hides the floor under it. A passage (`through`) has floor 0.3-0.6 m
    // beyond each face too over a third of it, where an outer wall's window has none outside. Offsets are
    // taken at the floor (a leaning wall's points at height h lie slope * h further in).
    bool open_to_floor(const Line& line, double g0, double g1, bool through, double lo = 0, double hi = 0, double slope = 0) const {
        const V2 dir = line.dir();
        const double bin = 0.1;
        const std::size_t n = g1 - g0 > 2 * bin ? std::size_t((g1 - g0) / bin) : 0;
        if (n == 0) return false;
        std::vector<char> wall(n, 0);
        for (const auto& q : low) {
            const double u = dir.dot(q.head<2>()), o = line.dist(q.head<2>()) - slope * q.z();
            if (u >= g0 && u < g0 + double(n) * bin && o > lo - 0.05 && o < hi + 0.05) wall[std::size_t((u - g0) / bin)] = 1;
        }
        std::size_t open = 0, left = 0, right = 0;
        for (std::size_t k = 0; k < n; ++k) {
            const double u = g0 + (double(k) + 0.5) * bin;
            auto seen = [&](double from, double to) {
                for (double o = from; o <= to + 1e-9; o += 0.05)
                    if (floor_at(dir * u + line.n * (line.c + o))) return true;
                return false;
            };
            open += !wall[k] && seen(lo - 0.2, hi + 0.2);
            left += seen(lo - 0.6, lo - 0.3);
            right += seen(hi + 0.3, hi + 0.6);
        }
        return 3 * open >= n && (!through || (3 * left >= n && 3 * right >= n));
    }

    std::vector<WallSegment> cluster(const std::vector<Piece>& pieces, std::vector<WallOpening>& openings) {
        facet.clear();
        const std::size_t n = pieces.size();
        std::vector<int> parent(n);
        std::iota(parent.begin(), parent.end(), 0);
        std::function<int(int)> find = [&](int x) { return parent[std::size_t(x)] == x ? x : parent[std::size_t(x)] = find(parent[std::size_t(x)]); };
        const double cos_tol = std::cos(p.cluster_angle_deg * M_PI / 180);
        const double max_opening = 3.0;
        // Pairs that may be one wall, joined closest in direction first; a join must keep the two walls'
        // directions within the angle. Chained pairwise, the chords of a curved wall (each a few degrees from
        // the next) would become one wall across the whole arc, its line fitted to one chord and the others lost.
        std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // |sin| of the angle, i, j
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
                // Two faces of one wall (or doubled faces) run side by side over most of the shorter one; pieces
                // of one face (split by a door or an occlusion) continue each other: the shorter one's ends lie on
                // the longer one's line. Facets of a bent wall do neither: they meet at an angle.
                const double overlap = -gap, shorter = std::min(a.u1 - a.u0, v1 - v0);
                const bool side_by_side = overlap >= 0.5 * shorter;
                const Piece& longer = a.u1 - a.u0 >= b.u1 - b.u0 ? a : b;
                const Piece& shorter_piece = &longer == &a ? b : a;
                auto end_off = [&](double u) {
                    return std::abs(longer.line.dist(shorter_piece.line.dir() * u + shorter_piece.line.n * shorter_piece.line.c));
                };
                const bool continued = end_off(shorter_piece.u0) <= p.collinear_m && end_off(shorter_piece.u1) <= p.collinear_m;
                // A fragment (shorter than a wall) beside another piece is the wall's other side only when as
                // close as a wall is thick (half the cluster distance): further off it may as well be a
                // cupboard's front or the next wall of a jog.
                const bool fragment = std::min(a.u1 - a.u0, b.u1 - b.u0) < p.min_length_m && !a.facet && !b.facet;
                const bool close = std::abs(a.line.dist(mid)) <= p.cluster_distance_m / 2;
                if (!continued && (!side_by_side || (fragment && !close))) continue;
                if (!side_by_side && gap > 0 && open_to_floor(a.line, v0 > a.u1 ? a.u1 : v1, v0 > a.u1 ? v0 : a.u0, true)) continue;
                pairs.emplace_back(std::sqrt(std::max(0.0, 1 - dot * dot)), i, j);
            }
        std::sort(pairs.begin(), pairs.end());
        // Each wall's direction: its pieces' normals weighted by their points, on doubled angles (a normal and
        // its opposite are one direction). Two walls join when their directions lie within the angle: a noisy
        // short piece of one face does not keep the wall's two faces apart, and a curved wall's chords stay
        // chords (a third chord lies further from the mean of two than the angle).
        std::vector<Eigen::Vector2d> doubled(n);
        for (std::size_t i = 0; i < n; ++i) {
            const V2 nn = pieces[i].line.n;
            doubled[i] = Eigen::Vector2d(nn.x() * nn.x() - nn.y() * nn.y(), 2 * nn.x() * nn.y()) * double(pieces[i].points.size());
        }
        const double cos2_tol = std::cos(2 * p.cluster_angle_deg * M_PI / 180);
        for (const auto& [angle, i, j] : pairs) {
            const int ri = find(int(i)), rj = find(int(j));
            if (ri == rj) continue;
            const Eigen::Vector2d& di = doubled[std::size_t(ri)];
            const Eigen::Vector2d& dj = doubled[std::size_t(rj)];
            if (di.normalized().dot(dj.normalized()) < cos2_tol) continue;
            parent[std::size_t(ri)] = rj;
            doubled[std::size_t(rj)] += di;
        }
        std::map<int, std::vector<std::size_t>> groups;
        for (std::size_t i = 0; i < n; ++i) groups[find(int(i))].push_back(i);
        // Groups to make walls of: the clusters, then what each left of its pieces as no face of its wall.
        std::deque<std::vector<std::size_t>> work;
        for (auto& [root, members] : groups) work.push_back(std::move(members));
        std::vector<WallSegment> walls;
        std::vector<std::vector<V2>> wall_points;  // per wall: its points (thinned slice)
        for (std::size_t group = 0; group < work.size(); ++group) {
            const std::vector<std::size_t> members = work[group];
            // Reference direction: the piece with most points; normals oriented alike.
            std::size_t ref = members[0];
            for (auto m : members)
                if (pieces[m].points.size() > pieces[ref].points.size()) ref = m;
            const Line L = pieces[ref].line;
            const V2 dir = L.dir();
            // Offsets are taken at the floor: a leaning wall's slice points lie further in the higher they are.
            const std::optional<V2> fitted = lean(L, pieces, members, ref);
            if (!fitted) continue;
            const V2 leaning = *fitted;
            const double slope = leaning.x();
            auto off = [&](const V2& q, double h) { return L.dist(q) - slope * h; };
            auto off3 = [&](const V3& q) { return off(q.head<2>(), q.z()); };
            // Faces: offsets of the members' points from L, clustered within 7 cm (doubled faces of
            // mis-registered scans stay one face).
            struct Face {
                double offset = 0;  // weighted sum, then mean
                std::size_t weight = 0;
                std::vector<std::size_t> pieces;
            };
            std::vector<std::pair<double, std::size_t>> offs;  // mean offset, member piece
            std::size_t total = 0;
            for (auto m : members) {
                double o = 0;
                for (auto k : pieces[m].points) o += off(pts[k], hs[k]);
                offs.push_back({o / double(pieces[m].points.size()), m});
                total += pieces[m].points.size();
            }
            std::sort(offs.begin(), offs.end());
            std::vector<Face> faces;
            for (const auto& [o, m] : offs) {
                const std::size_t w = pieces[m].points.size();
                if (faces.empty() || std::abs(o - faces.back().offset / double(faces.back().weight)) >= 0.07) faces.emplace_back();
                faces.back().offset += o * double(w);
                faces.back().weight += w;
                faces.back().pieces.push_back(m);
            }
            for (auto& f : faces) f.offset /= double(f.weight);
            // A leaning wall's face is where its fitted plane meets the floor: its pieces are 3 cm bands cut
            // across the lean, whose means lean towards each band's line.
            if (slope != 0) {
                auto& nearest = *std::min_element(faces.begin(), faces.end(), [&](const Face& x, const Face& y) {
                    return std::abs(x.offset - leaning.y()) < std::abs(y.offset - leaning.y());
                });
                nearest.offset = leaning.y();
            }
            // The face with most points is seen; another face is the wall's other side when it holds at least
            // 10 % of the points and runs alongside the first: at least half of it in 0.2 m cells along the wall
            // where the first face is also seen 1.0-1.6 m above the floor. What is seen through an opening of
            // the first face — a window's frame in its reveal, a door's leaf — is not a face and not the wall.
            // Faces run up through the slice's top 10 cm; a cupboard's or bookshelf's front standing before the
            // wall ends below it (share of its points there under 40 % of what an evenly seen face has there).
            std::vector<double> top_share(faces.size(), 0.0);
            for (std::size_t f = 0; f < faces.size(); ++f) {
                std::size_t up = 0;
                for (auto m : faces[f].pieces)
                    for (auto k : pieces[m].points) up += hs[k] >= p.slice_to_m - 0.1;
                top_share[f] = double(up) / double(faces[f].weight);
            }
            const double even_top = 0.1 / (p.slice_to_m - p.slice_from_m);
            auto reaches_top = [&](std::size_t f) { return top_share[f] >= 0.4 * even_top; };
            std::size_t primary = 0;
            for (std::size_t f = 0; f < faces.size(); ++f)
                if (reaches_top(f) && (!reaches_top(primary) || faces[f].weight > faces[primary].weight)) primary = f;
            auto cell_of = [&](const V2& q) { return std::int64_t(std::floor(dir.dot(q) / 0.2)); };
            std::set<std::int64_t> seen_cells;
            for (const auto& q : mid)
                if (std::abs(off3(q) - faces[primary].offset) < 0.05) seen_cells.insert(cell_of(q.head<2>()));
            std::vector<char> use(pieces.size(), 0);
            double lo = faces[primary].offset, hi = lo;
            for (std::size_t f = 0; f < faces.size(); ++f) {
                bool keep = f == primary;
                if (!keep && double(faces[f].weight) >= 0.1 * double(total) && reaches_top(f)) {
                    std::size_t along = 0;
                    for (auto m : faces[f].pieces)
                        for (auto k : pieces[m].points) along += seen_cells.count(cell_of(pts[k]));
                    if (2 * along >= faces[f].weight) {
                        keep = true;
                        lo = std::min(lo, faces[f].offset);
                        hi = std::max(hi, faces[f].offset);
                    }
                } else if (!keep) {
                    keep = std::abs(faces[f].offset - faces[primary].offset) < 0.07;
                }
                if (keep)
                    for (auto m : faces[f].pieces) use[m] = 1;
            }
            // Extent of pieces along the wall; the faces' so far.
            auto extent = [&](std::size_t m) {
                double a = 1e300, b = -1e300;
                for (auto k : pieces[m].points) a = std::min(a, dir.dot(pts[k])), b = std::max(b, dir.dot(pts[k]));
                return std::pair{a, b};
            };
            double u0 = 1e300, u1 = -1e300;
            for (auto m : members)
                if (use[m]) {
                    const auto [a, b] = extent(m);
                    u0 = std::min(u0, a), u1 = std::max(u1, b);
                }
            // Most of a piece beyond the faces' ends (four fifths of its length).
            auto beyond = [&](std::size_t m) {
                const auto [a, b] = extent(m);
                return std::max(0.0, std::min(b, u1) - std::max(a, u0)) <= 0.2 * (b - a);
            };
            // Small faces that reach the top (pieces of this wall seen at a slightly different offset) belong
            // to it where they lie at its faces; one further off is something else in line with the wall and
            // must not stretch it, nor one more than 5 cm off beyond the wall's ends (the next wall's face, as
            // below).
            for (std::size_t f = 0; f < faces.size(); ++f)
                if (double(faces[f].weight) < 0.1 * double(total) && reaches_top(f) && faces[f].offset > lo - 0.1 && faces[f].offset < hi + 0.1)
                    for (auto m : faces[f].pieces)
                        if ((faces[f].offset > lo - 0.05 && faces[f].offset < hi + 0.05) || !beyond(m)) use[m] = 1;
            // Pieces that are no face of this wall and lie beyond its ends are another wall's: a partition that
            // meets a cross wall staggered by its thickness, one face in line with a face of the partition
            // beyond the cross wall, by which the clustering chained the two. They are grouped again on their
            // own. What lies along the wall (a window's frame seen through it, a door's leaf, a cupboard's
            // front) is not.
            {
                std::vector<std::size_t> rest;
                for (auto m : members)
                    if (!use[m] && beyond(m)) rest.push_back(m);
                if (!rest.empty()) work.push_back(std::move(rest));
            }
            const bool two = hi - lo >= 0.05;
            const double centre = two ? (lo + hi) / 2 : lo;
            // A band point belongs to this wall when it lies between its faces, give or take 5 cm.
            auto on_wall = [&](const V3& q) {
                const double o = off3(q);
                return o > lo - 0.05 && o < hi + 0.05;
            };
            // Extent and occupancy along the wall.
            std::vector<double> u;
            double ss = 0;
            std::size_t cnt = 0;
            for (auto m : members) {
                if (!use[m]) continue;
                for (auto k : pieces[m].points) {
                    u.push_back(dir.dot(pts[k]));
                    const double o = off(pts[k], hs[k]);
                    const double face = two ? (std::abs(o - lo) < std::abs(o - hi) ? lo : hi) : lo;
                    ss += (o - face) * (o - face);
                    ++cnt;
                }
            }
            std::sort(u.begin(), u.end());
            // The minimum length holds for the wall, not for each of its pieces (facets of a bent wall: half).
            const bool bent = std::any_of(members.begin(), members.end(), [&](std::size_t m) { return pieces[m].facet; });
            if (u.back() + p.grid_m - u.front() < (bent ? p.min_length_m / 2 : p.min_length_m)) continue;
            // A wall is a sharp band of points: beside at least one of its sides (inside the wall, outside the
            // building, or the room) the slice holds clearly less per area than on its faces. The steps of a
            // stair, a railing's balusters or a shelf's contents fill the slice evenly on both sides of any line
            // drawn through them. Counted on the thinned slice (one point per 5 cm cube): area seen, not the
            // density near a scanner.
            {
                std::size_t on_faces = 0, before = 0, after = 0;
                for (std::size_t k = 0; k < pts.size(); ++k) {
                    const double v = dir.dot(pts[k]);
                    if (v < u.front() || v > u.back()) continue;
                    const double o = off(pts[k], hs[k]);
                    if (std::abs(o - lo) < 0.05 || (two && std::abs(o - hi) < 0.05)) ++on_faces;
                    else if (o < lo - 0.1 && o > lo - 0.3) ++before;
                    else if (o > hi + 0.1 && o < hi + 0.3) ++after;
                }
                const double face_density = double(on_faces) / (two ? 0.2 : 0.1);  // per metre of offset
                if (double(std::min(before, after)) / 0.2 > p.max_beside_share * face_density) continue;
            }
            WallSegment w;
            w.faces = two ? 2 : 1;
            w.thickness_m = two ? hi - lo : 0.0;
            w.lean_deg = std::atan(slope) * 180 / M_PI;
            const V2 base = L.n * (L.c + centre);
            w.a = base + dir * u.front();
            w.b = base + dir * (u.back() + p.grid_m);
            w.inliers = cnt;
            w.rms_m = std::sqrt(ss / double(std::max<std::size_t>(1, cnt)));
            w.coverage = covered(u, u.front(), u.back() + p.grid_m, p.grid_m);
            // Openings: gaps of at least 0.5 m in the wall's points 1.0-1.6 m above the floor, within its extent.
            std::vector<double> um;
            for (const auto& q : mid)
                if (on_wall(q)) {
                    const double v = dir.dot(q.head<2>());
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
                // A door leaves the wall open down to the floor, and the floor runs through it.
                op.door = open_to_floor(L, g0, g1, false, lo, hi, slope);
                openings.push_back(op);
            }
            // Tall furniture fills the slice but ends below its top; a wall runs on up. The top 10 cm band is
            // compared with the bottom 10 cm band of the slice, so the test does not depend on the density
            // (sparse mobile or far returns leave most 5 cm cells of a thin band empty on a wall too): on
            // cells coarse enough for the bottom band to be mostly covered, the top must be half as covered.
            std::vector<double> ut, ub;
            for (const auto& q : top)
                if (on_wall(q)) ut.push_back(dir.dot(q.head<2>()));
            for (const auto& q : bottom)
                if (on_wall(q)) ub.push_back(dir.dot(q.head<2>()));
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
            facet.push_back(bent);
            auto& wp = wall_points.emplace_back();
            for (auto m : members)
                if (use[m])
                    for (auto k : pieces[m].points) wp.push_back(pts[k]);
        }
        // A wall whose points lie within a stronger wall's thickness is that wall seen again: RANSAC can draw a
        // line across a thick wall, through what its faces' lines left of one face at one end and of the
        // other face at the other end, a few degrees off the wall (house mobile seed 3: 19 points over a
        // metre beside a door, whose barrier then closed the door). Four fifths of its points within the
        // stronger wall's faces (5 cm beyond them) and extent: it goes, with its openings.
        std::vector<char> drop(walls.size(), 0);
        for (std::size_t i = 0; i < walls.size(); ++i)
            for (std::size_t j = 0; j < walls.size() && !drop[i]; ++j) {
                if (j == i || drop[j] || walls[j].inliers <= walls[i].inliers) continue;
                const V2 a = walls[j].a, d = (walls[j].b - walls[j].a).normalized(), nrm(-d.y(), d.x());
                const double len = (walls[j].b - walls[j].a).norm(), half = walls[j].thickness_m / 2 + 0.05;
                std::size_t within = 0;
                for (const V2& q : wall_points[i]) {
                    const double u = d.dot(q - a);
                    within += u >= -0.05 && u <= len + 0.05 && std::abs(nrm.dot(q - a)) <= half;
                }
                drop[i] = 5 * within >= 4 * wall_points[i].size();
            }
        std::vector<int> renumber(walls.size(), -1);
        std::vector<WallSegment> kept;
        std::vector<char> kept_facet;
        for (std::size_t i = 0; i < walls.size(); ++i)
            if (!drop[i]) {
                renumber[i] = int(kept.size());
                kept.push_back(walls[i]);
                kept_facet.push_back(facet[i]);
            }
        facet = std::move(kept_facet);
        std::vector<WallOpening> kept_openings;  // every opening is one of this storey's walls'
        for (auto op : openings)
            if (renumber[std::size_t(op.wall)] >= 0) {
                op.wall = renumber[std::size_t(op.wall)];
                kept_openings.push_back(op);
            }
        openings = std::move(kept_openings);
        return kept;
    }
};

// Whether E meets a wall (lies within 10 cm of it) other than walls `skip` and `also_skip`.
bool meets_wall(const std::vector<WallSegment>& walls, const V2& E, std::size_t skip, std::size_t also_skip = std::size_t(-1)) {
    for (std::size_t k = 0; k < walls.size(); ++k)
        if (k != skip && k != also_skip && distance_to_segment(E, walls[k].a, walls[k].b) <= 0.1) return true;
    return false;
}

// Move wall ends onto the intersections with the walls they meet (L, T and X junctions): within `snap` of
// the end, or within `extend` where `seen(thickness, from, to)` says wall i (of that thickness) is seen along
// the way, or within `door` of a corner where the other wall meets a third. Two passes: an end may meet a
// wall only once that wall's own end has been extended (an L corner both walls stop short of).
template <class Seen>
void snap_junctions(std::vector<WallSegment>& walls, double snap, double extend, double door, const Seen& seen) {
    const std::size_t n = walls.size();
    for (int pass = 0; pass < 2; ++pass) {
        for (std::size_t i = 0; i < n; ++i) {
            for (int end = 0; end < 2; ++end) {
                V2& E = end ? walls[i].b : walls[i].a;
                const V2 d = (walls[i].b - walls[i].a).normalized();
                double best = std::max(snap, extend);
                V2 best_x = E;
                for (std::size_t j = 0; j < n; ++j) {
                    if (j == i) continue;
                    const V2 e = (walls[j].b - walls[j].a).normalized();
                    const double den = d.x() * e.y() - d.y() * e.x();
                    if (std::abs(den) < std::sin(1 * M_PI / 180)) continue;  // parallel: no junction
                    const V2 w0 = walls[j].a - walls[i].a;
                    const double t = (w0.x() * e.y() - w0.y() * e.x()) / den;
                    const V2 X = walls[i].a + d * t;
                    // X must lie on wall j (or within the snap distance of its ends). Walls meeting at a shallow
                    // angle (facets of a curved wall) meet end to end only.
                    const double s = (X - walls[j].a).dot(e), len_j = (walls[j].b - walls[j].a).norm();
                    if (s < -snap || s > len_j + snap) continue;
                    if (std::abs(den) < std::sin(20 * M_PI / 180) && std::min((X - walls[j].a).norm(), (X - walls[j].b).norm()) > snap)
                        continue;
                    const double dist = (X - E).norm();
                    if (dist >= best) continue;
                    if (dist > snap) {
                        // Further than the snap distance only outwards, and where wall i is seen on the way up to
                        // wall j's face (a window's sill, a lintel, the stub beyond an opening), or across a door's
                        // width to a corner where wall j ends at a third wall: a door beside the corner, its lintel
                        // unseen. (Across a door's width to the middle of a wall it may as well be a wardrobe's
                        // front; to a wall's free end, past a wall that went unseen.)
                        const double outwards = (X - E).dot(end ? d : V2(-d));
                        const double before_j = walls[j].thickness_m / 2 + 0.05;
                        if (outwards <= 0) continue;
                        bool doorway = false;
                        for (const V2& C : {walls[j].a, walls[j].b}) doorway = doorway || ((X - C).norm() <= 0.2 && meets_wall(walls, C, j, i));
                        // ... and the door's stretch is open: no other wall runs along it (the chords of a curved
                        // wall seen twice, side by side).
                        for (std::size_t k = 0; k < n && doorway; ++k)
                            doorway = k == i || k == j || distance_to_segment((E + X) / 2, walls[k].a, walls[k].b) > 0.3;
                        if (!(doorway && outwards - before_j <= door) && !seen(walls[i].thickness_m, E, X - (X - E).normalized() * before_j))
                            continue;
                    }
                    best = dist;
                    best_x = X;
                }
                E = best_x;
            }
        }
    }
}

// Does segment p0-p1 cross wall w (away from the segment's ends)?
bool crosses(const V2& p0, const V2& p1, const WallSegment& w) {
    const V2 r = p1 - p0, s = w.b - w.a;
    const double den = r.x() * s.y() - r.y() * s.x();
    if (std::abs(den) < 1e-12) return false;
    const V2 q = w.a - p0;
    const double t = (q.x() * s.y() - q.y() * s.x()) / den, u = (q.x() * r.y() - q.y() * r.x()) / den;
    return t > 0.02 && t < 0.98 && u >= 0 && u <= 1;
}

// Two walls that both stop short of one another (ends within `reach` of each other, each dangling: more than
// 10 cm from every other wall) close the room between them, which the snap distance and the seen extension left open:
//  - at the corner where their lines cross, when each end reaches it within `reach` (trimmed back by at
//    most `snap`): the corner was hidden (a cupboard, the scanner's shadow) or is a door next to the
//    corner. Nothing need be seen on the way, but `refuted(thickness, from, to)` must not say a stretch
//    added is a passage (floor seen under it and on both sides, and no wall over it), and no other wall may
//    stand in the way;
//  - by a jog, a new short wall from one end to the other, where the walls are offset in parallel (a niche,
//    a chimney breast, a pillar in the wall, shorter than the minimum length) and the slice's points run
//    along the jog: `backed(from, to)`. A jog in line with one of the walls is a gap in it, not a jog.
// Closest pairs first; each end closes once. Only the walls marked in `take_part` close (not those the
// junctions shrank below the minimum length, which go). The jogs are appended to `walls`.
template <class Refuted, class Backed>
void close_pairs(std::vector<WallSegment>& walls, const std::vector<char>& take_part, double snap, double reach,
                 const Refuted& refuted, const Backed& backed) {
    struct End {
        std::size_t wall;
        int end;
    };
    std::vector<End> ends;
    const std::size_t n = walls.size();
    for (std::size_t i = 0; i < n; ++i)
        for (int e = 0; e < 2; ++e)
            if (take_part[i] && !meets_wall(walls, e ? walls[i].b : walls[i].a, i)) ends.push_back({i, e});  // a dangling end
    auto pos = [&](const End& x) -> V2& { return x.end ? walls[x.wall].b : walls[x.wall].a; };
    auto out = [&](const End& x) {  // outward unit direction at the end
        const V2 d = (walls[x.wall].b - walls[x.wall].a).normalized();
        return x.end ? d : V2(-d);
    };
    struct Closure {
        double cost;
        std::size_t x, y;
        bool jog;
        V2 X;
    };
    std::vector<Closure> cand;
    for (std::size_t x = 0; x < ends.size(); ++x)
        for (std::size_t y = x + 1; y < ends.size(); ++y) {
            const End &ex = ends[x], &ey = ends[y];
            if (ex.wall == ey.wall) continue;
            const V2 P = pos(ex), Q = pos(ey), dp = out(ex), dq = out(ey);
            if ((P - Q).norm() > reach) continue;
            auto clear = [&](const V2& a, const V2& b) {
                for (std::size_t k = 0; k < walls.size(); ++k)
                    if (k != ex.wall && k != ey.wall && crosses(a, b, walls[k])) return false;
                return true;
            };
            const double den = dp.x() * dq.y() - dp.y() * dq.x();
            if (std::abs(den) >= std::sin(20 * M_PI / 180)) {
                const V2 w = Q - P;
                const double tp = (w.x() * dq.y() - w.y() * dq.x()) / den, tq = (w.x() * dp.y() - w.y() * dp.x()) / den;
                if (tp >= -snap && tq >= -snap && std::max(tp, tq) <= reach && std::max(tp, tq) > 0) {
                    const V2 X = P + dp * tp;
                    auto ok = [&](const End& e, double t) {
                        return t <= 0.05 || (clear(pos(e), X) && !refuted(walls[e.wall].thickness_m, pos(e), X));
                    };
                    if (ok(ex, tp) && ok(ey, tq)) {
                        cand.push_back({std::max(0.0, tp) + std::max(0.0, tq), x, y, false, X});
                        continue;
                    }
                }
            }
            const V2 j = (Q - P).normalized();
            const double in_line = std::sin(30 * M_PI / 180);
            if (std::abs(j.x() * dp.y() - j.y() * dp.x()) < in_line || std::abs(j.x() * dq.y() - j.y() * dq.x()) < in_line) continue;
            if (!clear(P, Q) || !backed(P, Q)) continue;
            cand.push_back({(Q - P).norm(), x, y, true, V2::Zero()});
        }
    std::sort(cand.begin(), cand.end(), [](const Closure& a, const Closure& b) { return std::tie(a.cost, a.x, a.y) < std::tie(b.cost, b.x, b.y); });
    std::vector<char> used(ends.size(), 0);
    for (const auto& c : cand) {
        if (used[c.x] || used[c.y]) continue;
        used[c.x] = used[c.y] = 1;
        if (!c.jog) {
            pos(ends[c.x]) = c.X;
            pos(ends[c.y]) = c.X;
            continue;
        }
        WallSegment jog;
        jog.a = pos(ends[c.x]);
        jog.b = pos(ends[c.y]);
        walls.push_back(jog);
    }
}

}  // namespace

std::vector<FloorPlan> extract_walls(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, const WallParams& p,
                                     Context& ctx, const std::vector<Eigen::Vector3d>& stations) {
    if (!(p.slice_to_m > p.slice_from_m)) throw UsageError("walls: the slice top must lie above its bottom");
    if (!(p.inlier_m > 0) || !(p.grid_m > 0) || p.ransac_iterations < 1 || !(p.max_beside_share > 0) || !(p.max_door_m >= 0)) throw UsageError("walls: thresholds must be positive");
    auto timer = ctx.timer("walls");
    std::vector<FloorPlan> plans;
    for (const auto& st : storeys) {
        FloorPlan fp;
        fp.storey = st.index;
        fp.floor_z = st.floor_z;
        Extractor ex{p, {}, {}, {}, {}, {}, {}, {}, {}, std::mt19937_64(p.seed * 7919 + std::uint64_t(st.index)), {}};
        // Slice, thinned to one point (the centroid) per 5 cm cube so that dense patches near a scanner do not
        // dominate; a wall's support is then its seen area, whatever the density.
        std::unordered_map<std::uint64_t, std::pair<V3, int>> thin;
        std::vector<std::uint64_t> order;
        std::vector<bool> keep(cloud.size(), false);
        for (std::size_t i = 0; i < cloud.size(); ++i) {
            const double z = cloud.origin.z() + cloud.z[i];
            if (z < st.z_min || z >= st.z_max) continue;
            const double h = z - st.floor_z;
            const V3 q(cloud.x[i], cloud.y[i], h);
            if (h >= p.slice_from_m && h <= p.slice_to_m) {
                keep[i] = true;
                if (h >= p.slice_to_m - 0.1) ex.top.push_back(q);
                if (h <= p.slice_from_m + 0.1) ex.bottom.push_back(q);
                const std::uint64_t k = (std::uint64_t(std::int64_t(std::floor(q.x() / 0.05)) + (1 << 23)) << 40) |
                                        (std::uint64_t(std::int64_t(std::floor(q.y() / 0.05)) + (1 << 23)) << 16) |
                                        std::uint64_t(std::int64_t(std::floor(h / 0.05)) + (1 << 15));
                auto [it, fresh] = thin.try_emplace(k, V3::Zero(), 0);
                if (fresh) order.push_back(k);
                it->second.first += q;
                ++it->second.second;
            } else if (h >= p.opening_band_from_m && h <= p.opening_band_to_m) {
                ex.low.push_back(q);
            } else if (std::any_of(st.floors.begin(), st.floors.end(), [&](double f) { return std::abs(z - f) < 0.1; }) ||
                       std::abs(h) < 0.1) {
                ex.floor_cells.insert(Extractor::floor_cell(q.head<2>()));
            } else if (h >= 1.0 && h <= 1.6) {
                ex.mid.push_back(q);
            } else if (h > p.slice_to_m && h <= p.slice_to_m + 0.6) {
                ex.above.push_back(q);
            }
        }
        // A sensor stands on floor: under each station of this storey 0.2-2.5 m above its floor, the disc a
        // scanner's blind cone hides (30° about the vertical, 0.2-1.0 m) is floor. A static scan set up in a
        // corridor in line with the partitions on both sides left the corridor's floor unseen there, and the
        // two partitions were one wall across it.
        for (const auto& s : stations) {
            const double h = s.z() - st.floor_z;
            if (s.z() < st.z_min || s.z() >= st.z_max || h < 0.2 || h > 2.5) continue;
            const double r = std::clamp(h * std::tan(30 * M_PI / 180), 0.2, 1.0);
            const V2 c = (s - cloud.origin).head<2>();
            for (double dy = -r; dy <= r + 1e-9; dy += 0.05)
                for (double dx = -r; dx <= r + 1e-9; dx += 0.05)
                    if (dx * dx + dy * dy <= r * r) ex.floor_cells.insert(Extractor::floor_cell(c + V2(dx, dy)));
        }
        for (auto k : order) {
            const V3 c = thin[k].first / double(thin[k].second);
            ex.pts.push_back(c.head<2>());
            ex.hs.push_back(c.z());
        }
        fp.slice = cloud;
        fp.slice.filter(keep);
        const auto pieces = ex.ransac();
        fp.walls = ex.cluster(pieces, fp.openings);
        std::vector<V2> starts, ends;
        for (const auto& w : fp.walls) starts.push_back(w.a), ends.push_back(w.b);
        // A wall is seen along a stretch when over half of its 25 cm bins hold points within the wall's
        // thickness (5 cm beyond its faces) in the slice, in the bands below it, or above it over at least
        // 15 cm of height (the wall over a door or window; a ceiling is flat). Where the stretch is a passage
        // (floor under it and on both sides), what stands in it below the slice's top (a person, a plant in a
        // corridor) is no wall: there the wall must be seen over the passage, in the slice's top 10 cm or
        // above it. And the points along the stretch must be a sharp band, as a wall's are (see cluster()).
        struct Evidence {
            bool sharp = true;     // no even fill on both sides
            bool backed = true;    // points along over half of the stretch
            bool passage = false;  // open to the floor through it, and no wall seen over it
        };
        const auto look = [&](double thickness, const V2& from, const V2& to) {
            Evidence ev;
            const V2 d = (to - from).normalized(), nrm(-d.y(), d.x());
            const double len = (to - from).norm(), half = thickness / 2 + 0.05;
            const std::size_t bins = std::size_t(std::ceil(len / 0.25));
            if (bins < 2) return ev;
            std::vector<char> hit(bins, 0), over(bins, 0);
            auto bin = [&](const V2& q) -> long {
                const double u = d.dot(q - from);
                if (u < 0 || u >= len || std::abs(nrm.dot(q - from)) > half) return -1;
                return long(std::min(bins - 1, std::size_t(u / 0.25)));
            };
            std::size_t on = 0, left = 0, right = 0;
            auto add = [&](const V2& q) {
                if (const long k = bin(q); k >= 0) {
                    hit[std::size_t(k)] = 1;
                    ++on;
                    return;
                }
                const double u = d.dot(q - from), o = nrm.dot(q - from);
                if (u < 0 || u >= len) return;
                if (o > half + 0.1 && o < half + 0.3) ++left;
                else if (o < -half - 0.1 && o > -half - 0.3) ++right;
            };
            for (const auto& q : ex.pts) add(q);
            for (const auto* band : {&ex.mid, &ex.low})
                for (const auto& q : *band) add(q.head<2>());
            // A wall is a sharp band: the steps of a stair or a shelf's contents fill both sides as well.
            ev.sharp = double(std::min(left, right)) / 0.2 <= p.max_beside_share * double(on) / (2 * half);
            for (const auto& q : ex.top)
                if (const long k = bin(q.head<2>()); k >= 0) over[std::size_t(k)] = 1;
            std::vector<double> h0(bins, 1e9), h1(bins, -1e9);
            for (const auto& q : ex.above)
                if (const long k = bin(q.head<2>()); k >= 0) h0[std::size_t(k)] = std::min(h0[std::size_t(k)], q.z()), h1[std::size_t(k)] = std::max(h1[std::size_t(k)], q.z());
            for (std::size_t k = 0; k < bins; ++k) {
                over[k] |= h1[k] - h0[k] >= 0.15;
                hit[k] |= over[k];
            }
            ev.backed = 2 * std::size_t(std::count(hit.begin(), hit.end(), 1)) > bins;
            const double u0 = d.dot(from);
            ev.passage = 2 * std::size_t(std::count(over.begin(), over.end(), 1)) <= bins &&
                         ex.open_to_floor(Line::along(from, d), u0, u0 + len, true, -thickness / 2, thickness / 2);
            return ev;
        };
        const auto seen = [&](double thickness, const V2& from, const V2& to) {
            const Evidence ev = look(thickness, from, to);
            return ev.sharp && ev.backed && !ev.passage;
        };
        const auto refuted = [&](double thickness, const V2& from, const V2& to) { return look(thickness, from, to).passage; };
        snap_junctions(fp.walls, p.snap_m, p.extend_m, p.max_door_m, seen);
        const std::size_t found = fp.walls.size();
        const auto long_enough = [&](std::size_t i) { return fp.walls[i].length() >= (ex.facet[i] ? p.min_length_m / 2 : p.min_length_m); };
        std::vector<char> take_part(found);
        for (std::size_t i = 0; i < found; ++i) take_part[i] = long_enough(i);
        close_pairs(fp.walls, take_part, p.snap_m, p.extend_m + p.snap_m, refuted, [&](const V2& from, const V2& to) { return seen(0.0, from, to); });
        for (std::size_t i = found; i < fp.walls.size(); ++i) {
            // A jog's quality, from the slice's points along it.
            auto& w = fp.walls[i];
            starts.push_back(w.a), ends.push_back(w.b);
            const V2 d = (w.b - w.a).normalized();
            std::vector<double> u;
            double ss = 0;
            for (const V2& q : ex.pts) {
                const double v = d.dot(q - w.a), o = V2(-d.y(), d.x()).dot(q - w.a);
                if (v < 0 || v > w.length() || std::abs(o) > 0.05) continue;
                u.push_back(v);
                ss += o * o;
            }
            std::sort(u.begin(), u.end());
            w.inliers = u.size();
            w.rms_m = std::sqrt(ss / double(std::max<std::size_t>(1, u.size())));
            w.coverage = covered(u, 0, w.length(), p.grid_m);
        }
        // Openings are measured from a wall's start: follow it where snapping moved it.
        for (auto& op : fp.openings) {
            const auto& w = fp.walls[std::size_t(op.wall)];
            const double moved = (w.a - starts[std::size_t(op.wall)]).dot((w.b - w.a).normalized());
            op.s0 -= moved;
            op.s1 -= moved;
        }
        // Where an end was extended, the stretch added may hold an opening (the door or window the wall ran
        // on over): gaps of at least 0.5 m in the wall's points 1.0-1.6 m above the floor, as in cluster().
        for (std::size_t i = 0; i < fp.walls.size(); ++i) {
            const WallSegment& w = fp.walls[i];
            const V2 d = (w.b - w.a).normalized();
            const double len = w.length(), half = w.thickness_m / 2 + 0.05;
            const double was0 = d.dot(starts[i] - w.a), was1 = d.dot(ends[i] - w.a);
            for (const auto& [g0, g1] : {std::pair{0.0, was0}, std::pair{was1, len}}) {
                if (g1 - g0 < 0.5) continue;
                std::vector<double> um{g0, g1};
                for (const auto& q : ex.mid) {
                    const double u = d.dot(q.head<2>() - w.a);
                    if (u >= g0 && u <= g1 && std::abs(V2(-d.y(), d.x()).dot(q.head<2>() - w.a)) <= half) um.push_back(u);
                }
                const auto runs = occupied_runs(um, p.grid_m, 0.1);
                for (std::size_t r = 0; r + 1 < runs.size(); ++r) {
                    if (runs[r + 1].first - runs[r].second < 0.5) continue;
                    const double base = d.dot(w.a);
                    fp.openings.push_back({int(i), runs[r].second, runs[r + 1].first,
                                           ex.open_to_floor(Line::along(w.a, d), base + runs[r].second, base + runs[r + 1].first, false,
                                                            -w.thickness_m / 2, w.thickness_m / 2)});
                }
            }
        }
        std::sort(fp.openings.begin(), fp.openings.end(),
                  [](const WallOpening& x, const WallOpening& y) { return std::tie(x.wall, x.s0) < std::tie(y.wall, y.s0); });
        // Drop walls that snapping shrank below the minimum length (half of it for the facets of a bent wall,
        // which is longer as a whole); renumber.
        std::vector<WallSegment> kept;
        std::vector<int> new_id(fp.walls.size(), -1);
        for (std::size_t i = 0; i < fp.walls.size(); ++i)
            if (i >= found || long_enough(i)) {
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
