// Step 9 of the wall extraction: doorways close the faces. A wall end that meets no wall after the junction
// step and points at a wall (or just past a wall's end where it turns a corner with a wall in line with this
// one), or at another such end in line, across a gap up to `max_doorway_m` is a doorway's jamb: the wall runs on across the gap with a door opening there (a door or open passage up to the
// ceiling, no lintel in the slice), or the two walls in line are one wall with the opening between them.
// Not a way's mouth: where walls run on square to the gap from both its ends, a corridor opens into a room
// without narrowing and stays open to it.
// A room is a space somebody scanned from: a doorway is kept only where it parts two spaces of the plan that
// each hold a sensor's station (a static scan's position, a walk's poses) and room to stand; otherwise it is
// a divider's or wardrobe's free end in one room and stays open. Without stations nothing tells the two apart
// and no doorway closes.
#include "steps.hpp"

#include "indoormap/core/distance_transform.hpp"
#include "indoormap/core/geometry2d.hpp"

#include <map>
#include <set>

namespace indoormap::walls::detail {

namespace {

// A way's mouth: on one side of the gap from P to Q walls run on away from both its ends, square to it, so the
// space there is no wider than the gap (a corridor running on into a room, not a door out of it).
bool mouth(const std::vector<WallSegment>& walls, const V2& P, const V2& Q) {
    const V2 g = (Q - P).normalized(), n(-g.y(), g.x());
    for (double side : {1.0, -1.0}) {
        auto walled = [&](const V2& at) {
            for (const auto& w : walls) {
                const V2 d = (w.b - w.a).normalized();
                if (std::abs(d.dot(n)) >= std::cos(20 * M_PI / 180) && distance_to_segment(at + n * (side * 0.5), w.a, w.b) <= 0.2) return true;
            }
            return false;
        };
        if (walled(P) && walled(Q)) return true;
    }
    return false;
}

// The end of w nearer to q (b when both are as near).
V2 nearest_end(const WallSegment& w, const V2& q) { return (w.a - q).norm() < (w.b - q).norm() ? w.a : w.b; }

// End `end` of wall j is a corner with a third wall in line with the wall (other than `skip`) whose end at P
// points along `out`: that wall lies ahead of P, parallel within 10° and within 0.35 m of P's line.
bool corner_in_line(const std::vector<WallSegment>& walls, std::size_t j, int end, std::size_t skip, const V2& P, const V2& out) {
    const V2 C = end ? walls[j].b : walls[j].a;
    for (std::size_t k = 0; k < walls.size(); ++k) {
        if (k == j || k == skip) continue;
        const V2 d = (walls[k].b - walls[k].a).normalized();
        if (!d.allFinite() || std::abs(d.dot(out)) < std::cos(10 * M_PI / 180)) continue;
        const V2 near_end = nearest_end(walls[k], C);
        const V2 g = near_end - P;
        if ((near_end - C).norm() <= 0.2 && g.dot(out) > 0 && std::abs(out.x() * g.y() - out.y() * g.x()) <= 0.35) return true;
    }
    return false;
}

// The way from P to Q as a wall seen in pieces: the slice points within `near` of it leave no empty stretch
// longer than max_doorway, and there are two of them a metre or more. True with the empty stretches of 0.6 m
// (a door) or more, positions along the way, in `empty`: the doors among them are not told from the gaps
// between a far scanner's successive rays, and a door left closed would be a wall to the navigation graph.
bool seen_in_pieces(const std::vector<V2>& pts, const V2& P, const V2& Q, double near, double max_doorway,
                    std::vector<std::pair<double, double>>& empty) {
    const double len = (Q - P).norm();
    if (!(len > 0)) return false;
    const V2 d = (Q - P) / len;
    std::vector<double> u{0.0, len};
    for (const V2& q : pts) {
        const V2 r = q - P;
        const double t = r.dot(d);
        if (t > 0 && t < len && std::abs(d.x() * r.y() - d.y() * r.x()) <= near) u.push_back(t);
    }
    if (double(u.size() - 2) < 2 * len) return false;
    std::sort(u.begin(), u.end());
    empty.clear();
    for (std::size_t k = 1; k < u.size(); ++k) {
        const double e = u[k] - u[k - 1];
        if (e > max_doorway) return false;
        if (e >= 0.6) empty.push_back({u[k - 1], u[k]});
    }
    return true;
}

}  // namespace

std::vector<Doorway> doorway_candidates(const std::vector<WallSegment>& walls, double max_doorway, const std::vector<V2>* seen) {
    struct End {
        std::size_t wall;
        int end;
        V2 at, out;  // position, outward unit direction
    };
    std::vector<End> ends;
    for (std::size_t i = 0; i < walls.size(); ++i) {
        const V2 d = (walls[i].b - walls[i].a).normalized();
        if (!d.allFinite()) continue;
        if (!meets_wall(walls, walls[i].a, i)) ends.push_back({i, 0, walls[i].a, -d});
        if (!meets_wall(walls, walls[i].b, i)) ends.push_back({i, 1, walls[i].b, d});
    }
    auto clear = [&](const V2& a, const V2& b, std::size_t i, std::size_t j) {
        for (std::size_t k = 0; k < walls.size(); ++k)
            if (k != i && k != j && crosses(a, b, walls[k])) return false;
        return true;
    };
    std::vector<Doorway> cand;
    const double reach = seen ? 4 * max_doorway : max_doorway;  // a wall in pieces is closed this far
    for (std::size_t x = 0; x < ends.size(); ++x) {
        const End& e = ends[x];
        // Another free end in line, facing back: the two walls are one, with a doorway between them.
        for (std::size_t y = 0; y < ends.size(); ++y) {
            const End& f = ends[y];
            if (y <= x || f.wall == e.wall) continue;
            const V2 g = f.at - e.at;
            const double along = g.dot(e.out), aside = std::abs(e.out.x() * g.y() - e.out.y() * g.x());
            if (along <= 0.1 || along > reach || aside > 0.35 || e.out.dot(f.out) > -std::cos(10 * M_PI / 180)) continue;
            Doorway c{along, e.wall, e.end, f.wall, f.end, e.at, f.at, true, false, {}};
            if (along > max_doorway && !(c.in_pieces = seen_in_pieces(*seen, e.at, f.at, 0.1 + aside / 2, max_doorway, c.empty))) continue;
            if (!clear(e.at, f.at, e.wall, f.wall)) continue;
            if (!mouth(walls, e.at, f.at)) cand.push_back(std::move(c));
        }
        // The first wall ahead, met at 20° or more within its extent, or up to 0.35 m past an end of it that is a
        // corner with a wall in line with this one (a door beside the corner: the corner's wall ahead runs on to
        // meet this one; other_end ≥ 0 says so).
        double best = reach;
        std::size_t hit = walls.size();
        int hit_end = -1;
        V2 X = e.at;
        for (std::size_t j = 0; j < walls.size(); ++j) {
            if (j == e.wall) continue;
            const V2 s = walls[j].b - walls[j].a;
            const double len = s.norm(), den = e.out.x() * s.y() - e.out.y() * s.x();
            if (len < 1e-9 || std::abs(den) < std::sin(20 * M_PI / 180) * len) continue;
            const V2 q = walls[j].a - e.at;
            const double t = (q.x() * s.y() - q.y() * s.x()) / den, u = (q.x() * e.out.y() - q.y() * e.out.x()) / den;
            if (t <= 0.1 || t >= best) continue;
            int end = -1;
            if (u * len < -0.1 || u * len > len + 0.1) {
                end = u < 0 ? 0 : 1;
                if ((u < 0 ? -u * len : (u - 1) * len) > 0.35 || !corner_in_line(walls, j, end, e.wall, e.at, e.out)) continue;
            }
            best = t, hit = j, hit_end = end, X = e.at + e.out * t;
        }
        if (hit == walls.size() || !clear(e.at, X, e.wall, hit) || mouth(walls, e.at, X)) continue;
        Doorway c{best, e.wall, e.end, hit, hit_end, e.at, X, false, false, {}};
        if (best > max_doorway && !(c.in_pieces = seen_in_pieces(*seen, e.at, X, 0.1, max_doorway, c.empty))) continue;
        cand.push_back(std::move(c));
    }
    // Closest first; each end closes once.
    std::sort(cand.begin(), cand.end(), [](const Doorway& a, const Doorway& b) {
        return std::tie(a.gap, a.wall, a.end, a.other, a.other_end) < std::tie(b.gap, b.wall, b.end, b.other, b.other_end);
    });
    std::vector<Doorway> out;
    std::set<std::pair<std::size_t, int>> used;
    for (const auto& c : cand) {
        if (used.count({c.wall, c.end}) || (c.in_line && used.count({c.other, c.other_end}))) continue;
        used.insert({c.wall, c.end});
        if (c.in_line) used.insert({c.other, c.other_end});
        out.push_back(c);
    }
    return out;
}

namespace {

const double min_room_m2 = 1.0;           // a space parted by a doorway is a room: as large as the smallest face (walls.cpp)
const double min_room_clearance_m = 0.35;  // ... and 0.7 m wide somewhere, wider than a door leaf

// The plan drawn on a grid: walls (lengthened by 10 cm at each end, so that ends meeting within that close)
// are barriers; free cells in 4-connected components, numbered from 1.
struct SpaceGrid {
    double cell = 0.05;
    V2 origin = V2::Zero();
    int nx = 0, ny = 0;
    std::vector<int> comp;  // 0: wall
    std::vector<double> area_m2, clearance_m;  // per component: its area, its largest distance to a wall

    SpaceGrid(const std::vector<WallSegment>& walls, const std::vector<V2>& extra_from, const std::vector<V2>& extra_to,
              const std::vector<V2>& stations) {
        Eigen::AlignedBox2d box;
        for (const auto& w : walls) box.extend(w.a), box.extend(w.b);
        for (const auto& s : stations) box.extend(s);
        origin = box.min() - V2(1, 1);
        const V2 size = box.max() - box.min() + V2(2, 2);
        nx = int(std::ceil(size.x() / cell)), ny = int(std::ceil(size.y() / cell));
        std::vector<char> wall(std::size_t(nx) * std::size_t(ny), 0);
        auto draw = [&](V2 a, V2 b) {
            const V2 d = (b - a).normalized() * 0.1;
            if (!d.allFinite()) return;
            a -= d, b += d;
            const V2 A = (a - origin) / cell, B = (b - origin) / cell;
            const int steps = std::max(1, int(std::ceil((B - A).norm() * 4)));
            int px = -1, py = -1;
            for (int k = 0; k <= steps; ++k) {
                const V2 q = A + (B - A) * (double(k) / steps);
                const int x = std::clamp(int(std::floor(q.x())), 0, nx - 1), y = std::clamp(int(std::floor(q.y())), 0, ny - 1);
                wall[std::size_t(y) * std::size_t(nx) + std::size_t(x)] = 1;
                if (px >= 0 && px != x && py != y) wall[std::size_t(py) * std::size_t(nx) + std::size_t(x)] = 1;  // no diagonal leak
                px = x, py = y;
            }
        };
        for (const auto& w : walls) draw(w.a, w.b);
        for (std::size_t k = 0; k < extra_from.size(); ++k) draw(extra_from[k], extra_to[k]);
        comp.assign(wall.size(), 0);
        int next = 0;
        std::vector<std::size_t> stack;
        for (std::size_t c0 = 0; c0 < wall.size(); ++c0) {
            if (wall[c0] || comp[c0]) continue;
            comp[c0] = ++next;
            stack.push_back(c0);
            while (!stack.empty()) {
                const std::size_t c = stack.back();
                stack.pop_back();
                const int x = int(c % std::size_t(nx)), y = int(c / std::size_t(nx));
                for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
                    const int X = x + dx, Y = y + dy;
                    if (X < 0 || Y < 0 || X >= nx || Y >= ny) continue;
                    const std::size_t n = std::size_t(Y) * std::size_t(nx) + std::size_t(X);
                    if (!wall[n] && !comp[n]) comp[n] = next, stack.push_back(n);
                }
            }
        }
        // Distance to the nearest wall cell (exact, core's distance transform), its largest value per component.
        std::vector<float> dist(wall.size());
        for (std::size_t c = 0; c < wall.size(); ++c) dist[c] = wall[c] ? 0.0f : 1e20f;
        squared_edt_2d(dist.data(), std::size_t(nx), std::size_t(ny));
        area_m2.assign(std::size_t(next) + 1, 0.0);
        clearance_m.assign(std::size_t(next) + 1, 0.0);
        for (std::size_t c = 0; c < wall.size(); ++c) {
            if (!comp[c]) continue;
            area_m2[std::size_t(comp[c])] += cell * cell;
            clearance_m[std::size_t(comp[c])] = std::max(clearance_m[std::size_t(comp[c])], std::sqrt(double(dist[c])) * cell);
        }
    }
    int at(const V2& q) const {
        const V2 g = (q - origin) / cell;
        const int x = int(std::floor(g.x())), y = int(std::floor(g.y()));
        if (x < 0 || y < 0 || x >= nx || y >= ny) return 0;
        return comp[std::size_t(y) * std::size_t(nx) + std::size_t(x)];
    }
};

}  // namespace

std::vector<char> doorways_parting_scanned_spaces(const std::vector<WallSegment>& walls, const std::vector<Doorway>& doorways,
                                                  const std::vector<V2>& stations, const std::vector<char>& fixed) {
    std::vector<char> keep(doorways.size(), 1);
    auto is_fixed = [&](std::size_t k) { return k < fixed.size() && fixed[k]; };
    // Until nothing changes: a doorway that parts nothing (one space on both sides) goes; a space nobody scanned
    // from (or too small to stand in) is part of a neighbour, and the widest of its doorways goes, which joins
    // it to that neighbour (a doorway across the middle of a room leaves one part without the room's station).
    for (int round = 0; round < 200; ++round) {
        std::vector<V2> from, to;
        for (std::size_t k = 0; k < doorways.size(); ++k)
            if (keep[k]) {
                from.push_back(doorways[k].from), to.push_back(doorways[k].to);
                if (const Doorway& c = doorways[k]; !c.in_line && c.other_end >= 0)  // the corner's wall run on
                    from.push_back(nearest_end(walls[c.other], c.to)), to.push_back(c.to);
            }
        const SpaceGrid grid(walls, from, to, stations);
        // Spaces that count: a station in them, and room to stand (a room's minimum area, as the faces', and
        // wider than a door leaf somewhere: not the strip between a stair's side walls).
        std::set<int> scanned;
        for (const V2& s : stations)
            if (const int c = grid.at(s); c > 0 && grid.area_m2[std::size_t(c)] >= min_room_m2 && grid.clearance_m[std::size_t(c)] >= min_room_clearance_m)
                scanned.insert(c);
        bool changed = false;
        std::map<int, std::size_t> widest;  // unscanned space -> its widest doorway
        for (std::size_t k = 0; k < doorways.size(); ++k) {
            if (!keep[k]) continue;
            const V2 E = doorways[k].from;
            const V2 M = (E + doorways[k].to) / 2, d = (doorways[k].to - E).normalized(), n(-d.y(), d.x());
            const int l = grid.at(M + n * 0.2), r = grid.at(M - n * 0.2);
            if ((l <= 0 || r <= 0 || l == r) && !is_fixed(k)) {
                keep[k] = 0;
                changed = true;
                continue;
            }
            for (int side : {l, r})
                if (!scanned.count(side) && !is_fixed(k)) {
                    auto [it, fresh] = widest.try_emplace(side, k);
                    if (!fresh && doorways[k].gap > doorways[it->second].gap) it->second = k;
                }
        }
        for (const auto& [space, k] : widest) changed = changed || keep[k], keep[k] = 0;
        if (!changed) break;
    }
    return keep;
}

void Extractor::close_doorways(std::vector<WallSegment>& walls, std::vector<WallOpening>& openings, const std::vector<V2>& stations) const {
    if (stations.empty() || !(p.max_doorway_m > 0)) return;
    const std::vector<Doorway> all = doorway_candidates(walls, p.max_doorway_m, &pts);
    // The doorways first, as without walls seen in pieces; then those walls on top of the doorways kept, which
    // stay (a wall in pieces that parts nothing must not take a doorway with it).
    std::vector<Doorway> first;
    for (const Doorway& c : all)
        if (!c.in_pieces) first.push_back(c);
    const std::vector<char> keep_first = doorways_parting_scanned_spaces(walls, first, stations);
    std::vector<Doorway> second;
    std::vector<char> fixed;
    std::vector<std::size_t> index;  // into all
    for (std::size_t k = 0, f = 0; k < all.size(); ++k) {
        const bool ordinary = !all[k].in_pieces;
        if (ordinary && !keep_first[f++]) continue;
        second.push_back(all[k]), fixed.push_back(ordinary), index.push_back(k);
    }
    const std::vector<char> keep_second = doorways_parting_scanned_spaces(walls, second, stations, fixed);
    std::vector<char> keep(all.size(), 0);
    for (std::size_t i = 0; i < second.size(); ++i) keep[index[i]] = keep_second[i];
    // The door opening over a gap from position g0 to g1 along wall i (from its start).
    auto opening = [&](std::size_t i, double g0, double g1) {
        const WallSegment& w = walls[i];
        const V2 d = (w.b - w.a).normalized();
        const double base = d.dot(w.a);
        // A gap between two walls' ends a person passes is a way through, whatever is seen of its floor.
        return WallOpening{int(i), g0, g1, g1 - g0 >= 0.5 || open_to_floor(Line::along(w.a, d), base + g0, base + g1, false, -w.thickness_m / 2, w.thickness_m / 2)};
    };
    // The openings of doorway c on wall i, whose gap runs from position pE (its free end) to pX along the wall,
    // within [o0, o1]: the whole, or a wall in pieces' empty stretches.
    auto open_gap = [&](std::size_t i, const Doorway& c, double pE, double pX, double o0, double o1) {
        if (!c.in_pieces) return openings.push_back(opening(i, o0, o1));
        for (const auto& [t0, t1] : c.empty) {
            const double a = pE + (pX - pE) * t0 / c.gap, b = pE + (pX - pE) * t1 / c.gap;
            const double s0 = std::max(o0, std::min(a, b)), s1 = std::min(o1, std::max(a, b));
            if (s1 - s0 >= 0.5) openings.push_back(opening(i, s0, s1));
        }
    };
    // Moving the start of wall i by `by` along it (negative: backwards) moves its openings' positions.
    auto shift = [&](std::size_t i, double by) {
        for (auto& op : openings)
            if (op.wall == int(i)) op.s0 -= by, op.s1 -= by;
    };
    // A wall joined into another (two in line) is found as that one; its ends are the joined wall's.
    std::vector<std::size_t> into(walls.size());
    for (std::size_t i = 0; i < walls.size(); ++i) into[i] = i;
    auto find = [&](std::size_t i) {
        while (into[i] != i) i = into[i];
        return i;
    };
    for (std::size_t k = 0; k < all.size(); ++k) {
        if (!keep[k]) continue;
        const Doorway& c = all[k];
        const std::size_t wi = find(c.wall), oi = find(c.other);
        if (wi == oi) continue;
        WallSegment& w = walls[wi];
        const V2 E = c.from;
        const bool end = (w.b - E).norm() < (w.a - E).norm();
        if (!c.in_line) {
            // On across the gap to the wall ahead; the opening stops at that wall's face.
            const double gap = (c.to - E).norm(), to_face = std::max(0.0, gap - walls[oi].thickness_m / 2);
            // The corner's wall runs on to meet this one, from its end nearer the meeting point (not by the
            // candidate's end index: joined in line since, the wall may run the other way).
            if (c.other_end >= 0) {
                WallSegment& o = walls[oi];
                if ((o.a - c.to).norm() < (o.b - c.to).norm()) {
                    shift(oi, -(o.a - c.to).norm());
                    o.a = c.to;
                } else {
                    o.b = c.to;
                }
            }
            if (end) {
                const double len = w.length();
                w.b = c.to;
                open_gap(wi, c, len, len + gap, len, len + to_face);
            } else {
                w.a = c.to;
                shift(wi, -gap);
                open_gap(wi, c, gap, 0, gap - to_face, gap);
            }
            continue;
        }
        // Two walls in line: wall `oi` joins wall `wi`, which now runs from its far end to the other's.
        const WallSegment o = walls[oi];
        const V2 far_o = (o.a - c.to).norm() > (o.b - c.to).norm() ? o.a : o.b;
        const double lw = w.length(), lo = o.length();
        const V2 old_a = w.a;
        if (end) w.b = far_o;
        else w.a = far_o;
        const V2 d = (w.b - w.a).normalized();
        shift(wi, d.dot(w.a - old_a));
        for (auto& op : openings)
            if (op.wall == int(oi)) {
                const V2 od = (o.b - o.a).normalized();
                const double s0 = d.dot(o.a + od * op.s0 - w.a), s1 = d.dot(o.a + od * op.s1 - w.a);
                op = {int(wi), std::min(s0, s1), std::max(s0, s1), op.door};
            }
        const double g0 = d.dot(E - w.a), g1 = d.dot(c.to - w.a);
        w.thickness_m = (w.thickness_m * lw + o.thickness_m * lo) / (lw + lo);
        w.rms_m = std::sqrt((w.rms_m * w.rms_m * double(w.inliers) + o.rms_m * o.rms_m * double(o.inliers)) /
                            double(std::max<std::size_t>(1, w.inliers + o.inliers)));
        w.coverage = (w.coverage * lw + o.coverage * lo) / w.length();
        w.inliers += o.inliers;
        w.faces = std::max(w.faces, o.faces);
        open_gap(wi, c, g0, g1, std::min(g0, g1), std::max(g0, g1));
        into[oi] = wi;
    }
    // Drop the walls joined into others; renumber the openings.
    std::vector<int> new_id(walls.size(), -1);
    std::vector<WallSegment> kept;
    for (std::size_t i = 0; i < walls.size(); ++i)
        if (into[i] == i) new_id[i] = int(kept.size()), kept.push_back(walls[i]);
    for (auto& op : openings) op.wall = new_id[std::size_t(op.wall)];
    walls = std::move(kept);
    std::sort(openings.begin(), openings.end(),
              [](const WallOpening& x, const WallOpening& y) { return std::tie(x.wall, x.s0) < std::tie(y.wall, y.s0); });
}

}  // namespace indoormap::walls::detail
