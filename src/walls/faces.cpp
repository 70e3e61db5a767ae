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
