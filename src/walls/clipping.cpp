// Steps 3 and 4 of the wall extraction: a RANSAC line's inliers clipped into continuous stretches along a
// 5 cm grid, gaps shorter than max_gap_m bridged (longer ones too where they are a window of a glass front),
// cut where the points bend away from the line (the facets of a curved or faceted wall); stretches shorter
// than the minimum length are left out, or kept as fragments of a longer wall down to half of it.
#include "steps.hpp"

#include <functional>

namespace indoormap::walls::detail {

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
    if (b <= a) return 0;
    const std::size_t cells = std::size_t(std::ceil((b - a) / cell));
    std::vector<bool> occ(cells, false);
    for (double v : u_sorted)
        if (v >= a && v < b) occ[std::min(cells - 1, std::size_t((v - a) / cell))] = true;
    return double(std::count(occ.begin(), occ.end(), true)) / double(cells);
}

// Douglas-Peucker on the run's 10 cm profile of median offsets (a faceted or curved wall seen as one RANSAC band).
std::vector<double> Extractor::bends(const Line& line, const Along& along, std::size_t s, std::size_t e) const {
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

Piece Extractor::piece_of(const Along& along, std::size_t s0, std::size_t s1, const Line& line, bool cut) const {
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
    return pc;
}

void Extractor::facets(const Line& best, const Along& along, std::size_t s, std::size_t k, std::vector<Piece>& pieces,
                       std::vector<char>& release) const {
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
            pieces.push_back(piece_of(along, f0, f1, cuts.size() == 1 ? best : fit_line(pts, idx), cuts.size() > 1));
        } else if (cuts.size() > 1) {
            for (std::size_t q = f0; q < f1; ++q) release[along[q].second] = 1;
        }
        f0 = f1;
    }
}

namespace {

// A longer gap is bridged where it is a window in a glass front: the wall is seen under it in the band below
// the slice (the sill; over two thirds of the gap's 10 cm bins hold points of that band within twice the
// inlier distance of the line) and the slice sees nothing there within 0.15 m of the line (glass returns
// nothing; its piers and frames are what the slice sees) over two thirds of them. A door is open down to the
// floor; a wall seen twice (doubled tablet scans) or hidden by a cupboard has points in the slice beside the line.
struct WindowTest {
    const Slice& slice;
    const Line& line;
    double inlier_m;
    std::vector<double> sill, slice_near;  // positions along the line of points on or near it; on demand
    bool near_ready = false;

    bool operator()(double g0, double g1) {
        const V2 dir = line.dir();
        if (!near_ready) {
            for (const auto& q : slice.low)
                if (std::abs(line.dist(q.head<2>())) < 2 * inlier_m) sill.push_back(dir.dot(q.head<2>()));
            for (const auto& q : slice.pts)
                if (std::abs(line.dist(q)) < 0.15) slice_near.push_back(dir.dot(q));
            std::sort(sill.begin(), sill.end());
            std::sort(slice_near.begin(), slice_near.end());
            near_ready = true;
        }
        // Strictly between the gap's two inliers (which lie near the line themselves).
        const double from = std::nextafter(g0, g1);
        return covered(sill, from, g1, 0.1) >= 2.0 / 3 && covered(slice_near, from, g1, 0.1) <= 1.0 / 3;
    }
};

}  // namespace

void Extractor::clip(const Line& best, const std::vector<std::uint32_t>& in, std::vector<Piece>& pieces,
                     std::vector<char>& release) const {
    const V2 dir = best.dir();
    Along along;
    for (auto k : in) along.push_back({dir.dot(pts[k]), k});
    std::sort(along.begin(), along.end());
    std::size_t s = 0;
    WindowTest window_at{*this, best, p.inlier_m, {}, {}, false};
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
            pieces.push_back(piece_of(along, s, k, best, false));
        } else if (u1 - u0 >= p.min_length_m && k - s >= 10) {
            facets(best, along, s, k, pieces, release);
        }
        s = k;
    }
}

}  // namespace indoormap::walls::detail
