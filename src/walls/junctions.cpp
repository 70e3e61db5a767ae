// Step 7 of the wall extraction: wall ends extended or trimmed to meet their neighbours at L, T and X
// junctions (onto a wall further ahead where the wall is seen on the way); two walls that stop short of each
// other meet at their corner, or are joined by a short jog where they are offset in parallel.
#include "steps.hpp"

#include "indoormap/core/geometry2d.hpp"

namespace indoormap::walls::detail {

bool meets_wall(const std::vector<WallSegment>& walls, const V2& E, std::size_t skip, std::size_t also_skip) {
    for (std::size_t k = 0; k < walls.size(); ++k)
        if (k != skip && k != also_skip && distance_to_segment(E, walls[k].a, walls[k].b) <= 0.1) return true;
    return false;
}

bool crosses(const V2& p0, const V2& p1, const WallSegment& w) {
    const V2 r = p1 - p0, s = w.b - w.a;
    const double den = r.x() * s.y() - r.y() * s.x();
    if (std::abs(den) < 1e-12) return false;
    const V2 q = w.a - p0;
    const double t = (q.x() * s.y() - q.y() * s.x()) / den, u = (q.x() * r.y() - q.y() * r.x()) / den;
    return t > 0.02 && t < 0.98 && u >= 0 && u <= 1;
}

namespace {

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

// A wall is seen along a stretch when over half of its 25 cm bins hold points within the wall's
// thickness (5 cm beyond its faces) in the slice, in the bands below it, or above it over at least
// 15 cm of height (the wall over a door or window; a ceiling is flat). Where the stretch is a passage
// (floor under it and on both sides), what stands in it below the slice's top (a person, a plant in a
// corridor) is no wall: there the wall must be seen over the passage, in the slice's top 10 cm or
// above it. And the points along the stretch must be a sharp band, as a wall's are (see sharp_band()).
Evidence Extractor::look(double thickness, const V2& from, const V2& to) const {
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
    for (const auto& q : pts) add(q);
    for (const auto* band : {&mid, &low})
        for (const auto& q : *band) add(q.head<2>());
    // A wall is a sharp band: the steps of a stair or a shelf's contents fill both sides as well.
    ev.sharp = double(std::min(left, right)) / 0.2 <= p.max_beside_share * double(on) / (2 * half);
    for (const auto& q : top)
        if (const long k = bin(q.head<2>()); k >= 0) over[std::size_t(k)] = 1;
    std::vector<double> h0(bins, 1e9), h1(bins, -1e9);
    for (const auto& q : above)
        if (const long k = bin(q.head<2>()); k >= 0) h0[std::size_t(k)] = std::min(h0[std::size_t(k)], q.z()), h1[std::size_t(k)] = std::max(h1[std::size_t(k)], q.z());
    for (std::size_t k = 0; k < bins; ++k) {
        over[k] |= h1[k] - h0[k] >= 0.15;
        hit[k] |= over[k];
    }
    ev.backed = 2 * std::size_t(std::count(hit.begin(), hit.end(), 1)) > bins;
    const double u0 = d.dot(from);
    ev.passage = 2 * std::size_t(std::count(over.begin(), over.end(), 1)) <= bins &&
                 open_to_floor(Line::along(from, d), u0, u0 + len, true, -thickness / 2, thickness / 2);
    return ev;
}

std::size_t Extractor::junctions(std::vector<WallSegment>& walls) const {
    const auto seen = [&](double thickness, const V2& from, const V2& to) {
        const Evidence ev = look(thickness, from, to);
        return ev.sharp && ev.backed && !ev.passage;
    };
    const auto refuted = [&](double thickness, const V2& from, const V2& to) { return look(thickness, from, to).passage; };
    snap_junctions(walls, p.snap_m, p.extend_m, p.max_door_m, seen);
    const std::size_t found = walls.size();
    std::vector<char> take_part(found);
    for (std::size_t i = 0; i < found; ++i) take_part[i] = long_enough(walls, i);
    close_pairs(walls, take_part, p.snap_m, p.extend_m + p.snap_m, refuted, [&](const V2& from, const V2& to) { return seen(0.0, from, to); });
    return found;
}

void Extractor::rate_jogs(std::vector<WallSegment>& walls, std::size_t found) const {
    for (std::size_t i = found; i < walls.size(); ++i) {
        // A jog's quality, from the slice's points along it.
        auto& w = walls[i];
        const V2 d = (w.b - w.a).normalized();
        std::vector<double> u;
        double ss = 0;
        for (const V2& q : pts) {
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
}

}  // namespace indoormap::walls::detail
