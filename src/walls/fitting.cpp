// Step 6 of the wall extraction: one segment per cluster. The wall's lean (a wall that leans gets it, and
// its line is where it stands on the floor), its faces (the seen one, its other side: the thickness), its
// extent and quality, and the tests that tell a wall from furniture and stairs.
#include "steps.hpp"

#include <limits>
#include <set>

namespace indoormap::walls::detail {

// Offsets from `L` grow by `slope` per metre of height. Fitted to the members' slice points (each with its
// height) by least squares, starting from the largest piece and taking in the points that the fitted plane
// explains. Returns the slope and the plane's offset at the floor (the face); {0, 0} for an upright wall, i.e.
// unless the lean is clearly seen over the slice's height and explains a fifth more points than an upright
// wall does; nothing for a surface steeper than a wall leans (a sloped ceiling or roof met by the slice: not
// a wall).
std::optional<V2> Extractor::lean(const Line& L, const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, std::size_t ref) const {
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


std::vector<Face> Extractor::offset_faces(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, const WallFit& w,
                                          std::size_t& total) const {
    // Faces: offsets of the members' points from L, clustered within 7 cm (doubled faces of
    // mis-registered scans stay one face).
    std::vector<std::pair<double, std::size_t>> offs;  // mean offset, member piece
    total = 0;
    for (auto m : members) {
        double o = 0;
        for (auto k : pieces[m].points) o += w.off(pts[k], hs[k]);
        offs.push_back({o / double(pieces[m].points.size()), m});
        total += pieces[m].points.size();
    }
    std::sort(offs.begin(), offs.end());
    std::vector<Face> faces;
    for (const auto& [o, m] : offs) {
        const std::size_t wt = pieces[m].points.size();
        if (faces.empty() || std::abs(o - faces.back().offset / double(faces.back().weight)) >= 0.07) faces.emplace_back();
        faces.back().offset += o * double(wt);
        faces.back().weight += wt;
        faces.back().pieces.push_back(m);
    }
    for (auto& f : faces) f.offset /= double(f.weight);
    // A leaning wall's face is where its fitted plane meets the floor: its pieces are 3 cm bands cut
    // across the lean, whose means lean towards each band's line.
    if (w.slope != 0) {
        auto& nearest = *std::min_element(faces.begin(), faces.end(), [&](const Face& x, const Face& y) {
            return std::abs(x.offset - w.leaning.y()) < std::abs(y.offset - w.leaning.y());
        });
        nearest.offset = w.leaning.y();
    }
    return faces;
}

std::vector<char> Extractor::reach_top(const std::vector<Piece>& pieces, const std::vector<Face>& faces) const {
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
    std::vector<char> reaches(faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) reaches[f] = top_share[f] >= 0.4 * even_top;
    return reaches;
}

namespace {

// The first and last 0.2 m cell along the wall (cell_of) that a face's points lie in.
template <class CellOf>
std::pair<std::int64_t, std::int64_t> face_stretch(const std::vector<Piece>& pieces, const Face& face, const std::vector<V2>& pts, CellOf&& cell_of) {
    std::int64_t c0 = std::numeric_limits<std::int64_t>::max(), c1 = std::numeric_limits<std::int64_t>::min();
    for (auto m : face.pieces)
        for (auto k : pieces[m].points) {
            const std::int64_t c = cell_of(pts[k]);
            c0 = std::min(c0, c), c1 = std::max(c1, c);
        }
    return {c0, c1};
}

}  // namespace

void Extractor::choose_faces(const std::vector<Piece>& pieces, const std::vector<Face>& faces, const std::vector<char>& reaches_top,
                             std::size_t total, WallFit& w) const {
    // The face with most points is seen; another face is the wall's other side when it holds at least
    // 10 % of the points and runs alongside the first: at least half of it in 0.2 m cells along the wall
    // where the first face is also seen 1.0-1.6 m above the floor. What is seen through an opening of
    // the first face — a window's frame in its reveal, a door's leaf — is not a face and not the wall. Or
    // the wall's two faces were seen over staggered stretches (each from its own room, the rest hidden, so
    // that less than half of either lies beside the other): a quarter of it or more lies within the first
    // face's stretch, over two minimum wall lengths, and half or more of that in such cells. Kept apart, the
    // two would be two walls a wall's thickness apart, and the sliver between them leaks each room's face.
    std::size_t primary = 0;
    for (std::size_t f = 0; f < faces.size(); ++f)
        if (reaches_top[f] && (!reaches_top[primary] || faces[f].weight > faces[primary].weight)) primary = f;
    auto cell_of = [&](const V2& q) { return std::int64_t(std::floor(w.dir.dot(q) / 0.2)); };
    std::set<std::int64_t> seen_cells;
    for (const auto& q : mid)
        if (std::abs(w.off3(q) - faces[primary].offset) < 0.05) seen_cells.insert(cell_of(q.head<2>()));
    const auto [c0, c1] = face_stretch(pieces, faces[primary], pts, cell_of);
    w.use.assign(pieces.size(), 0);
    w.lo = faces[primary].offset, w.hi = w.lo;
    for (std::size_t f = 0; f < faces.size(); ++f) {
        bool keep = f == primary;
        if (!keep && double(faces[f].weight) >= 0.1 * double(total) && reaches_top[f]) {
            std::size_t along = 0, within = 0, along_within = 0;
            double q0 = 1e300, q1 = -1e300;  // its extent within the first face's stretch
            for (auto m : faces[f].pieces)
                for (auto k : pieces[m].points) {
                    const std::int64_t c = cell_of(pts[k]);
                    const std::size_t seen = seen_cells.count(c);
                    along += seen;
                    if (c < c0 || c > c1) continue;
                    ++within, along_within += seen;
                    q0 = std::min(q0, w.dir.dot(pts[k])), q1 = std::max(q1, w.dir.dot(pts[k]));
                }
            const bool staggered = 4 * within >= faces[f].weight && q1 - q0 >= 2 * p.min_length_m && 2 * along_within >= within;
            if (2 * along >= faces[f].weight || staggered) {
                keep = true;
                w.lo = std::min(w.lo, faces[f].offset);
                w.hi = std::max(w.hi, faces[f].offset);
            }
        } else if (!keep) {
            keep = std::abs(faces[f].offset - faces[primary].offset) < 0.07;
        }
        if (keep)
            for (auto m : faces[f].pieces) w.use[m] = 1;
    }
}

void Extractor::small_faces(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, const std::vector<Face>& faces,
                            const std::vector<char>& reaches_top, std::size_t total, WallFit& w) const {
    // Extent of pieces along the wall; the faces' so far.
    auto extent = [&](std::size_t m) {
        double a = 1e300, b = -1e300;
        for (auto k : pieces[m].points) a = std::min(a, w.dir.dot(pts[k])), b = std::max(b, w.dir.dot(pts[k]));
        return std::pair{a, b};
    };
    double u0 = 1e300, u1 = -1e300;
    for (auto m : members)
        if (w.use[m]) {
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
    const double lo = w.lo, hi = w.hi;
    for (std::size_t f = 0; f < faces.size(); ++f)
        if (double(faces[f].weight) < 0.1 * double(total) && reaches_top[f] && faces[f].offset > lo - 0.1 && faces[f].offset < hi + 0.1)
            for (auto m : faces[f].pieces)
                if ((faces[f].offset > lo - 0.05 && faces[f].offset < hi + 0.05) || !beyond(m)) w.use[m] = 1;
    // Pieces that are no face of this wall and lie beyond its ends are another wall's: a partition that
    // meets a cross wall staggered by its thickness, one face in line with a face of the partition
    // beyond the cross wall, by which the clustering chained the two. They are grouped again on their
    // own. What lies along the wall (a window's frame seen through it, a door's leaf, a cupboard's
    // front) is not.
    for (auto m : members)
        if (!w.use[m] && beyond(m)) w.rest.push_back(m);
}

std::optional<WallFit> Extractor::fit_faces(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members) const {
    // Reference direction: the piece with most points; normals oriented alike.
    std::size_t ref = members[0];
    for (auto m : members)
        if (pieces[m].points.size() > pieces[ref].points.size()) ref = m;
    WallFit w;
    w.L = pieces[ref].line;
    w.dir = w.L.dir();
    const std::optional<V2> fitted = lean(w.L, pieces, members, ref);
    if (!fitted) return std::nullopt;
    w.leaning = *fitted;
    w.slope = w.leaning.x();
    std::size_t total = 0;
    const std::vector<Face> faces = offset_faces(pieces, members, w, total);
    const std::vector<char> reaches = reach_top(pieces, faces);
    choose_faces(pieces, faces, reaches, total, w);
    small_faces(pieces, members, faces, reaches, total, w);
    w.bent = std::any_of(members.begin(), members.end(), [&](std::size_t m) { return pieces[m].facet; });
    return w;
}

WallExtent Extractor::extent(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, const WallFit& w) const {
    // Extent and occupancy along the wall.
    WallExtent e;
    const bool two = w.two();
    for (auto m : members) {
        if (!w.use[m]) continue;
        for (auto k : pieces[m].points) {
            e.u.push_back(w.dir.dot(pts[k]));
            const double o = w.off(pts[k], hs[k]);
            const double face = two ? (std::abs(o - w.lo) < std::abs(o - w.hi) ? w.lo : w.hi) : w.lo;
            e.ss += (o - face) * (o - face);
            ++e.cnt;
        }
    }
    std::sort(e.u.begin(), e.u.end());
    return e;
}

bool Extractor::sharp_band(const WallFit& w, const WallExtent& e) const {
    // A wall is a sharp band of points: beside at least one of its sides (inside the wall, outside the
    // building, or the room) the slice holds clearly less per area than on its faces. The steps of a
    // stair, a railing's balusters or a shelf's contents fill the slice evenly on both sides of any line
    // drawn through them. Counted on the thinned slice (one point per 5 cm cube): area seen, not the
    // density near a scanner.
    const bool two = w.two();
    const double lo = w.lo, hi = w.hi;
    std::size_t on_faces = 0, before = 0, after = 0;
    for (std::size_t k = 0; k < pts.size(); ++k) {
        const double v = w.dir.dot(pts[k]);
        if (v < e.u.front() || v > e.u.back()) continue;
        const double o = w.off(pts[k], hs[k]);
        if (std::abs(o - lo) < 0.05 || (two && std::abs(o - hi) < 0.05)) ++on_faces;
        else if (o < lo - 0.1 && o > lo - 0.3) ++before;
        else if (o > hi + 0.1 && o < hi + 0.3) ++after;
    }
    const double face_density = double(on_faces) / (two ? 0.2 : 0.1);  // per metre of offset
    return !(double(std::min(before, after)) / 0.2 > p.max_beside_share * face_density);
}

bool Extractor::runs_up(const WallFit& w, const WallExtent& e) const {
    // Tall furniture fills the slice but ends below its top; a wall runs on up. The top 10 cm band is
    // compared with the bottom 10 cm band of the slice, so the test does not depend on the density
    // (sparse mobile or far returns leave most 5 cm cells of a thin band empty on a wall too): on
    // cells coarse enough for the bottom band to be mostly covered, the top must be half as covered.
    const std::vector<double>& u = e.u;
    std::vector<double> ut, ub;
    for (const auto& q : top)
        if (w.on_wall(q)) ut.push_back(w.dir.dot(q.head<2>()));
    for (const auto& q : bottom)
        if (w.on_wall(q)) ub.push_back(w.dir.dot(q.head<2>()));
    std::sort(ut.begin(), ut.end());
    std::sort(ub.begin(), ub.end());
    double cmp_cell = p.grid_m, bottom_cover = covered(ub, u.front(), u.back() + cmp_cell, cmp_cell);
    for (int k = 0; k < 3 && bottom_cover < 0.6; ++k) {
        cmp_cell *= 2;
        bottom_cover = covered(ub, u.front(), u.back() + cmp_cell, cmp_cell);
    }
    const double top_cover = covered(ut, u.front(), u.back() + cmp_cell, cmp_cell);
    return !(top_cover < 0.5 * bottom_cover);
}

WallSegment Extractor::segment(const WallFit& w, const WallExtent& e) const {
    const bool two = w.two();
    const double centre = two ? (w.lo + w.hi) / 2 : w.lo;
    WallSegment s;
    s.faces = two ? 2 : 1;
    s.thickness_m = two ? w.hi - w.lo : 0.0;
    s.lean_deg = std::atan(w.slope) * 180 / M_PI;
    const V2 base = w.L.n * (w.L.c + centre);
    s.a = base + w.dir * e.u.front();
    s.b = base + w.dir * (e.u.back() + p.grid_m);
    s.inliers = e.cnt;
    s.rms_m = std::sqrt(e.ss / double(std::max<std::size_t>(1, e.cnt)));
    s.coverage = covered(e.u, e.u.front(), e.u.back() + p.grid_m, p.grid_m);
    return s;
}

}  // namespace indoormap::walls::detail
