// Step 5 of the wall extraction: pieces clustered by orientation and distance, so that the two faces of a
// wall (and the doubled faces of mis-registered scans) become one wall; each cluster fitted (fitting.cpp);
// a wall seen again within a stronger wall's thickness dropped.
#include "steps.hpp"

#include <deque>
#include <functional>
#include <map>
#include <numeric>

namespace indoormap::walls::detail {

std::vector<std::tuple<double, std::size_t, std::size_t>> Extractor::candidate_pairs(const std::vector<Piece>& pieces) const {
    const std::size_t n = pieces.size();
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
            const double apart = std::abs(a.line.dist(mid));
            if (apart > std::max(p.cluster_distance_m, p.thick_wall_m + 0.05)) continue;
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
            // Further apart than the cluster distance: the two faces of a thick wall, when no floor is seen
            // between them over their common stretch (a narrow space between two walls shows its floor).
            if (apart > p.cluster_distance_m && (fragment || !side_by_side || floor_between(a.line, b.line, std::max(a.u0, v0), std::min(a.u1, v1))))
                continue;
            if (!side_by_side && gap > 0 && open_to_floor(a.line, v0 > a.u1 ? a.u1 : v1, v0 > a.u1 ? v0 : a.u0, true)) continue;
            pairs.emplace_back(std::sqrt(std::max(0.0, 1 - dot * dot)), i, j);
        }
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

bool Extractor::floor_between(const Line& a, const Line& b, double u0, double u1) const {
    // Cells 10 cm apart along the stretch, across from 15 cm inside one face to 15 cm inside the other (the floor
    // seen at a face's foot lies in the 10 cm cells next to it).
    const V2 dir = a.dir();
    std::size_t cells = 0, floor = 0;
    for (double u = u0 + 0.05; u < u1; u += 0.1) {
        const V2 on_a = dir * u + a.n * a.c;
        const double w = -b.dist(on_a) * (b.n.dot(a.n) > 0 ? 1 : -1);  // b's offset from a, along a.n
        for (double o = 0.15; o < std::abs(w) - 0.15 + 1e-9; o += 0.1) {
            ++cells;
            floor += floor_at(on_a + a.n * (w > 0 ? o : -o));
        }
    }
    return cells > 0 && double(floor) > 0.1 * double(cells);
}

namespace {

// The clusters: pairs joined in order where the two walls' directions stay within the angle; members in
// piece order, clusters in the order of their roots.
std::map<int, std::vector<std::size_t>> join_pairs(const std::vector<Piece>& pieces,
                                                   const std::vector<std::tuple<double, std::size_t, std::size_t>>& pairs,
                                                   double cluster_angle_deg) {
    const std::size_t n = pieces.size();
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    std::function<int(int)> find = [&](int x) { return parent[std::size_t(x)] == x ? x : parent[std::size_t(x)] = find(parent[std::size_t(x)]); };
    // Each wall's direction: its pieces' normals weighted by their points, on doubled angles (a normal and
    // its opposite are one direction). Two walls join when their directions lie within the angle: a noisy
    // short piece of one face does not keep the wall's two faces apart, and a curved wall's chords stay
    // chords (a third chord lies further from the mean of two than the angle).
    std::vector<Eigen::Vector2d> doubled(n);
    for (std::size_t i = 0; i < n; ++i) {
        const V2 nn = pieces[i].line.n;
        doubled[i] = Eigen::Vector2d(nn.x() * nn.x() - nn.y() * nn.y(), 2 * nn.x() * nn.y()) * double(pieces[i].points.size());
    }
    const double cos2_tol = std::cos(2 * cluster_angle_deg * M_PI / 180);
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
    return groups;
}

// A wall whose points lie within a stronger wall's thickness is that wall seen again: RANSAC can draw a
// line across a thick wall, through what its faces' lines left of one face at one end and of the
// other face at the other end, a few degrees off the wall (house mobile seed 3: 19 points over a
// metre beside a door, whose barrier then closed the door). Four fifths of its points within the
// stronger wall's faces (5 cm beyond them) and extent: it goes, with its openings.
std::vector<WallSegment> drop_seen_again(const std::vector<WallSegment>& walls, const std::vector<std::vector<V2>>& wall_points,
                                         std::vector<double>& shortest, std::vector<WallOpening>& openings) {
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
    std::vector<double> kept_shortest;
    for (std::size_t i = 0; i < walls.size(); ++i)
        if (!drop[i]) {
            renumber[i] = int(kept.size());
            kept.push_back(walls[i]);
            kept_shortest.push_back(shortest[i]);
        }
    shortest = std::move(kept_shortest);
    std::vector<WallOpening> kept_openings;  // every opening is one of this storey's walls'
    for (auto op : openings)
        if (renumber[std::size_t(op.wall)] >= 0) {
            op.wall = renumber[std::size_t(op.wall)];
            kept_openings.push_back(op);
        }
    openings = std::move(kept_openings);
    return kept;
}

}  // namespace

std::vector<WallSegment> Extractor::cluster(const std::vector<Piece>& pieces, std::vector<WallOpening>& openings) {
    shortest.clear();
    auto groups = join_pairs(pieces, candidate_pairs(pieces), p.cluster_angle_deg);
    // Groups to make walls of: the clusters, then what each left of its pieces as no face of its wall.
    std::deque<std::vector<std::size_t>> work;
    for (auto& [root, members] : groups) work.push_back(std::move(members));
    std::vector<WallSegment> walls;
    std::vector<std::vector<V2>> wall_points;  // per wall: its points (thinned slice)
    struct Short {
        WallFit fit;
        WallExtent ext;
        std::vector<std::size_t> members;
    };
    std::vector<Short> shorts;  // shorter than a wall: a jamb if in line with one across a doorway
    auto add = [&](const WallFit& fit, const WallExtent& ext, const std::vector<std::size_t>& members, WallSegment seg, double keeps) {
        const std::vector<WallOpening> ops = wall_openings(fit, ext, int(walls.size()));
        openings.insert(openings.end(), ops.begin(), ops.end());
        walls.push_back(std::move(seg));
        shortest.push_back(keeps);
        auto& wp = wall_points.emplace_back();
        for (auto m : members)
            if (fit.use[m])
                for (auto k : pieces[m].points) wp.push_back(pts[k]);
    };
    for (std::size_t group = 0; group < work.size(); ++group) {
        const std::vector<std::size_t> members = work[group];
        std::optional<WallFit> fit = fit_faces(pieces, members);  // a surface steeper than a wall leans: none
        if (!fit) continue;
        if (!fit->rest.empty()) work.push_back(std::move(fit->rest));
        const WallExtent ext = extent(pieces, members, *fit);
        // The minimum length holds for the wall, not for each of its pieces (facets of a bent wall: half).
        const double length = ext.u.back() + p.grid_m - ext.u.front(), keeps = fit->bent ? p.min_length_m / 2 : p.min_length_m;
        if (length < p.min_length_m / 2) continue;
        if (!sharp_band(*fit, ext) || !runs_up(*fit, ext)) continue;
        if (length < keeps) shorts.push_back({std::move(*fit), ext, members});
        else add(*fit, ext, members, segment(*fit, ext), keeps);
    }
    const std::size_t walls_found = walls.size();
    for (const Short& s : shorts)
        if (WallSegment seg = segment(s.fit, s.ext); in_line_across_a_doorway(walls, walls_found, seg, p.cluster_angle_deg, p.max_doorway_m))
            add(s.fit, s.ext, s.members, std::move(seg), p.min_length_m / 2);
    return drop_seen_again(walls, wall_points, shortest, openings);
}

}  // namespace indoormap::walls::detail
