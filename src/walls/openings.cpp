// Step 8 of the wall extraction: openings, gaps along a wall 1.0-1.6 m above the floor (the slice runs over
// their lintels); doors when the wall is open down to the floor there, windows when a sill is there.
#include "steps.hpp"

namespace indoormap::walls::detail {

// Whether the stretch [g0, g1] along a line is open down to the floor rather than wall that went unseen
// or an opening above a sill: over a third of it the floor is seen under the wall (offsets lo - 0.2 ...
// hi + 0.2 from the line: between its faces and a little beyond) with no wall points 0.3-0.8 m above the
// floor there. Under a window stands its sill, or a desk that hides the floor and the sill alike; a
// cupboard or bookshelf at the wall hides the floor under it. A passage (`through`) has floor 0.3-0.6 m
// beyond each face too over a third of it, where an outer wall's window has none outside. Offsets are
// taken at the floor (a leaning wall's points at height h lie slope * h further in).
bool Slice::open_to_floor(const Line& line, double g0, double g1, bool through, double lo, double hi, double slope) const {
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

std::vector<WallOpening> Extractor::wall_openings(const WallFit& w, const WallExtent& e, int wall) const {
    // Openings: gaps of at least 0.5 m in the wall's points 1.0-1.6 m above the floor, within its extent.
    const std::vector<double>& u = e.u;
    std::vector<WallOpening> openings;
    std::vector<double> um;
    for (const auto& q : mid)
        if (w.on_wall(q)) {
            const double v = w.dir.dot(q.head<2>());
            if (v >= u.front() && v <= u.back()) um.push_back(v);
        }
    um.push_back(u.front());
    um.push_back(u.back());
    const auto runs = occupied_runs(um, p.grid_m, 0.1);
    for (std::size_t r = 0; r + 1 < runs.size(); ++r) {
        const double g0 = runs[r].second, g1 = runs[r + 1].first;
        if (g1 - g0 < 0.5) continue;
        WallOpening op;
        op.wall = wall;
        op.s0 = g0 - u.front();
        op.s1 = g1 - u.front();
        // A door leaves the wall open down to the floor, and the floor runs through it.
        op.door = open_to_floor(w.L, g0, g1, false, w.lo, w.hi, w.slope);
        openings.push_back(op);
    }
    return openings;
}

void follow_moved_starts(const std::vector<WallSegment>& walls, const WallEnds& before, std::vector<WallOpening>& openings) {
    for (auto& op : openings) {
        const auto& w = walls[std::size_t(op.wall)];
        const double moved = (w.a - before.starts[std::size_t(op.wall)]).dot((w.b - w.a).normalized());
        op.s0 -= moved;
        op.s1 -= moved;
    }
}

namespace {

// How far the stretch added at an end of wall i runs on in line with another wall's: where the end met the end
// of a wall in line (within 10 cm, within 10 degrees) that was extended to the same point, as two jambs of a
// doorway are when a partition beyond it ends in the doorway's middle and both sides snap to that end, the
// position along wall i (from w.a) of that wall's end before the junctions; `at` otherwise.
double runs_on_in_line(const std::vector<WallSegment>& walls, const WallEnds& before, std::size_t i, int end, double at) {
    const WallSegment& w = walls[i];
    const V2 d = (w.b - w.a).normalized(), E = end ? w.b : w.a;
    for (std::size_t k = 0; k < walls.size(); ++k) {
        if (k == i) continue;
        const V2 e = (walls[k].b - walls[k].a).normalized();
        if (!e.allFinite() || std::abs(e.dot(d)) < std::cos(10 * M_PI / 180)) continue;
        for (int ke = 0; ke < 2; ++ke) {
            const V2 K = ke ? walls[k].b : walls[k].a, was = ke ? before.ends[k] : before.starts[k];
            if ((K - E).norm() > 0.1 || (was - K).norm() < 0.05) continue;
            const double u = d.dot(was - w.a);
            if (end ? u > at : u < at) return u;
        }
    }
    return at;
}

}  // namespace

void Extractor::openings_on_extensions(const std::vector<WallSegment>& walls, const WallEnds& before,
                                       std::vector<WallOpening>& openings) const {
    // Where an end was extended, the stretch added may hold an opening (the door or window the wall ran
    // on over): gaps of at least 0.5 m in the wall's points 1.0-1.6 m above the floor, as in cluster(). A
    // stretch that runs on in line with another wall's stretch (runs_on_in_line) is looked at with it, and
    // each wall takes its own part of a gap the two share.
    for (std::size_t i = 0; i < walls.size(); ++i) {
        const WallSegment& w = walls[i];
        const V2 d = (w.b - w.a).normalized();
        const double len = w.length(), half = w.thickness_m / 2 + 0.05;
        const double was0 = d.dot(before.starts[i] - w.a), was1 = d.dot(before.ends[i] - w.a);
        for (const auto& [g0, g1, end] : {std::tuple{0.0, was0, 0}, std::tuple{was1, len, 1}}) {
            if (g1 - g0 < 0.05) continue;
            const double f0 = end ? g0 : runs_on_in_line(walls, before, i, 0, g0), f1 = end ? runs_on_in_line(walls, before, i, 1, g1) : g1;
            if (f1 - f0 < 0.5) continue;
            std::vector<double> um{f0, f1};
            for (const auto& q : mid) {
                const double u = d.dot(q.head<2>() - w.a);
                if (u >= f0 && u <= f1 && std::abs(V2(-d.y(), d.x()).dot(q.head<2>() - w.a)) <= half) um.push_back(u);
            }
            const auto runs = occupied_runs(um, p.grid_m, 0.1);
            for (std::size_t r = 0; r + 1 < runs.size(); ++r) {
                const double r0 = runs[r].second, r1 = runs[r + 1].first, s0 = std::max(r0, g0), s1 = std::min(r1, g1);
                if (r1 - r0 < 0.5 || s1 - s0 < 0.05) continue;
                const double base = d.dot(w.a);
                openings.push_back({int(i), s0, s1, open_to_floor(Line::along(w.a, d), base + r0, base + r1, false, -w.thickness_m / 2, w.thickness_m / 2)});
            }
        }
    }
}

}  // namespace indoormap::walls::detail

namespace indoormap {

std::array<Eigen::Vector2d, 2> opening_ends(const FloorPlan& fp, const WallOpening& op) {
    const WallSegment& w = fp.walls[std::size_t(op.wall - 1)];
    const Eigen::Vector2d d = (w.b - w.a).normalized();
    return {w.a + d * op.s0, w.a + d * op.s1};
}

}  // namespace indoormap
