// Room faces: the planar arrangement of the wall segments (CGAL 2D Arrangements, exact predicates and
// constructions), its bounded faces as polygons.
#include "indoormap/walls/walls.hpp"

#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <cmath>

namespace indoormap {

std::vector<std::vector<Eigen::Vector2d>> wall_faces(const std::vector<WallSegment>& walls, double min_area_m2) {
    using K = CGAL::Exact_predicates_exact_constructions_kernel;
    using Traits = CGAL::Arr_segment_traits_2<K>;
    using Arrangement = CGAL::Arrangement_2<Traits>;
    Arrangement arr;
    std::vector<Traits::X_monotone_curve_2> segs;
    // Junction ends were snapped onto their neighbours' lines in floating point: lengthen every wall by 2 cm
    // at both ends so that the junctions really cross in exact arithmetic and the faces close.
    for (const auto& w : walls) {
        if ((w.b - w.a).norm() < 1e-6) continue;
        const Eigen::Vector2d d = (w.b - w.a).normalized() * 0.02;
        const Eigen::Vector2d a = w.a - d, b = w.b + d;
        segs.emplace_back(K::Point_2(a.x(), a.y()), K::Point_2(b.x(), b.y()));
    }
    CGAL::insert(arr, segs.begin(), segs.end());
    std::vector<std::vector<Eigen::Vector2d>> out;
    for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
        if (f->is_unbounded()) continue;
        std::vector<Eigen::Vector2d> ring;
        auto e = f->outer_ccb();
        const auto first = e;
        do {
            const auto& p = e->source()->point();
            ring.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()));
        } while (++e != first);
        double a = 0;
        for (std::size_t i = 0; i < ring.size(); ++i) {
            const auto& p = ring[i];
            const auto& q = ring[(i + 1) % ring.size()];
            a += p.x() * q.y() - p.y() * q.x();
        }
        if (std::abs(a) / 2 >= min_area_m2) out.push_back(ring);
    }
    return out;
}

}  // namespace indoormap
