// Room faces: the planar arrangement of the wall segments (CGAL 2D Arrangements, exact predicates and
// constructions), its bounded faces as polygons.
#include "indoormap/walls/walls.hpp"

#include "indoormap/core/geometry2d.hpp"

#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <array>

namespace indoormap {

namespace {
double ring_area(const std::vector<Eigen::Vector2d>& r) {
    double a = 0;
    for (std::size_t i = 0; i < r.size(); ++i) a += r[i].x() * r[(i + 1) % r.size()].y() - r[i].y() * r[(i + 1) % r.size()].x();
    return a / 2;
}
}  // namespace

bool RoomFace::contains(const Eigen::Vector2d& q) const {
    if (!point_in_ring(ring, q)) return false;
    return std::none_of(holes.begin(), holes.end(), [&](const auto& h) { return point_in_ring(h, q); });
}

double RoomFace::area() const {
    double a = std::abs(ring_area(ring));
    for (const auto& h : holes) a -= std::abs(ring_area(h));
    return a;
}

namespace {

// How far edge a-b of a face moves in: half the thickness of the wall seen with both faces that it lies along
// (both ends within 3 cm of the wall's axis, its middle within the wall's extent), else 0.
double inset_of(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::vector<WallSegment>& walls) {
    for (const auto& w : walls) {
        if (w.faces != 2 || !(w.thickness_m > 0)) continue;
        const double len = w.length();
        if (len < 1e-6) continue;
        const Eigen::Vector2d d = (w.b - w.a) / len, n(-d.y(), d.x());
        if (std::abs(n.dot(a - w.a)) > 0.03 || std::abs(n.dot(b - w.a)) > 0.03) continue;
        const double mid = d.dot((a + b) / 2 - w.a);
        if (mid >= -0.05 && mid <= len + 0.05) return w.thickness_m / 2;
    }
    return 0;
}

// A ring whose inside lies left of each edge, each edge moved left by its inset: a vertex where the two moved
// edges' lines meet, or two (the moved ends) where they are near parallel or meet far from the corner.
std::vector<Eigen::Vector2d> inset_ring(const std::vector<Eigen::Vector2d>& r, const std::vector<WallSegment>& walls) {
    const std::size_t n = r.size();
    if (n < 3) return r;
    std::vector<double> off(n);
    std::vector<Eigen::Vector2d> dir(n), left(n);
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d a = r[i], b = r[(i + 1) % n];
        dir[i] = (b - a).norm() > 1e-9 ? Eigen::Vector2d((b - a).normalized()) : Eigen::Vector2d(1, 0);
        left[i] = Eigen::Vector2d(-dir[i].y(), dir[i].x());
        off[i] = inset_of(a, b, walls);
        any = any || off[i] > 0;
    }
    if (!any) return r;
    std::vector<Eigen::Vector2d> out;
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t h = (i + n - 1) % n;  // the edge into vertex i
        const Eigen::Vector2d p = r[i] + left[h] * off[h], q = r[i] + left[i] * off[i];
        const double cross = dir[h].x() * dir[i].y() - dir[h].y() * dir[i].x();
        if (std::abs(cross) > std::sin(5 * M_PI / 180)) {
            const Eigen::Vector2d g = q - p;
            const double t = (g.x() * dir[i].y() - g.y() * dir[i].x()) / cross;
            const Eigen::Vector2d x = p + dir[h] * t;
            if ((x - r[i]).norm() <= 3 * std::max(off[h], off[i]) + 1e-9) {
                out.push_back(x);
                continue;
            }
        }
        out.push_back(p);
        if ((q - p).norm() > 1e-6) out.push_back(q);
    }
    return out;
}

}  // namespace

RoomFace at_wall_surfaces(const RoomFace& face, const std::vector<WallSegment>& walls) {
    RoomFace f;
    f.ring = inset_ring(face.ring, walls);
    for (const auto& h : face.holes) f.holes.push_back(inset_ring(h, walls));
    // Folded: the moved ring turned round or lost most of the face.
    const double before = ring_area(face.ring), after = ring_area(f.ring);
    if (!(after * before > 0) || std::abs(after) < 0.3 * std::abs(before)) return face;
    for (std::size_t k = 0; k < f.holes.size(); ++k)
        if (!(ring_area(f.holes[k]) * ring_area(face.holes[k]) > 0)) f.holes[k] = face.holes[k];
    return f;
}

std::vector<RoomFace> wall_faces(const std::vector<WallSegment>& walls, double min_area_m2) {
    using K = CGAL::Exact_predicates_exact_constructions_kernel;
    using Traits = CGAL::Arr_segment_traits_2<K>;
    using Arrangement = CGAL::Arrangement_2<Traits>;
    Arrangement arr;
    std::vector<Traits::X_monotone_curve_2> segs;
    // Junction ends were snapped onto their neighbours' lines in floating point: lengthen every wall by 2 cm
    // at both ends so that the junctions really cross in exact arithmetic and the faces close.
    std::vector<std::array<Eigen::Vector2d, 2>> ends;  // the lengthened ends, as inserted
    for (const auto& w : walls) {
        if ((w.b - w.a).norm() < 1e-6) continue;
        const Eigen::Vector2d d = (w.b - w.a).normalized() * 0.02;
        ends.push_back({w.a - d, w.b + d});
        segs.emplace_back(K::Point_2(ends.back()[0].x(), ends.back()[0].y()), K::Point_2(ends.back()[1].x(), ends.back()[1].y()));
    }
    // Where three walls meet at one point, each end moved onto one neighbour's line, and an end can be left a
    // few centimetres off the wall it met (the neighbour's end moved on to the third wall): an end within
    // `weld_m` of another wall is joined to it, for the faces only, from the end's inserted point (an exact
    // vertex) across the other wall.
    const double weld_m = 0.2;
    for (std::size_t i = 0; i < ends.size(); ++i)
        for (const Eigen::Vector2d& E : ends[i]) {
            double best = weld_m;
            Eigen::Vector2d to = E;
            for (std::size_t j = 0; j < ends.size(); ++j) {
                if (j == i) continue;
                const Eigen::Vector2d a = ends[j][0], d = ends[j][1] - ends[j][0];
                const double t = (E - a).dot(d) / d.squaredNorm();
                const Eigen::Vector2d q = a + std::clamp(t, 0.0, 1.0) * d;
                const double dist = (q - E).norm();
                if (dist >= best) continue;
                best = dist;
                // To the other wall's end vertex itself, or across its middle.
                to = t <= 0 ? ends[j][0] : t >= 1 ? ends[j][1] : Eigen::Vector2d(q + (q - E).normalized() * 0.02);
            }
            if (best <= 1e-6 || best >= weld_m) continue;
            segs.emplace_back(K::Point_2(E.x(), E.y()), K::Point_2(to.x(), to.y()));
        }
    CGAL::insert(arr, segs.begin(), segs.end());
    std::vector<RoomFace> out;
    const auto trace = [](auto e) {
        std::vector<Eigen::Vector2d> ring;
        const auto first = e;
        do {
            const auto& p = e->source()->point();
            ring.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()));
        } while (++e != first);
        return ring;
    };
    for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
        if (f->is_unbounded()) continue;
        RoomFace face;
        face.ring = trace(f->outer_ccb());
        // Walls inside the face that enclose an area (a nested room's); a wall standing free encloses none.
        for (auto h = f->inner_ccbs_begin(); h != f->inner_ccbs_end(); ++h)
            if (auto ring = trace(*h); std::abs(ring_area(ring)) >= 0.01) face.holes.push_back(std::move(ring));
        if (face.area() >= min_area_m2) out.push_back(std::move(face));
    }
    return out;
}

}  // namespace indoormap
