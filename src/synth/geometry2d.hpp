// Internal: small 2D geometry for plan generation (convex cells, lines, offsets).
#pragma once

#include "indoormap/synth/building.hpp"

#include <optional>
#include <utility>

namespace indoormap::synth::detail {

inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
inline Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }  // left normal

/// Split a convex polygon by the line through p with normal n: {part with n·(x-p) <= 0, part with >= 0}.
std::pair<Polygon2, Polygon2> split_convex(const Polygon2& poly, const Vec2& p, const Vec2& n);

/// Smallest width of a convex polygon over its edge directions.
double min_width(const Polygon2& poly);

Vec2 centroid(const Polygon2& poly);

/// Intersection of lines p + t·d and q + s·e; nullopt when parallel.
std::optional<Vec2> intersect_lines(const Vec2& p, const Vec2& d, const Vec2& q, const Vec2& e);

/// Shrink a convex CCW polygon: edge i moves inward by inset[i].
Polygon2 inset_convex(const Polygon2& poly, const std::vector<double>& inset);

/// Rectangle [x0,x1]×[y0,y1], CCW.
Polygon2 rect(double x0, double y0, double x1, double y1);

}  // namespace indoormap::synth::detail
