#include "geometry2d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace indoormap::synth {

double polygon_area(const Polygon2& p) {
    double a = 0;
    for (std::size_t i = 0; i < p.size(); ++i) a += detail::cross(p[i], p[(i + 1) % p.size()]);
    return 0.5 * a;
}

namespace detail {

std::pair<Polygon2, Polygon2> split_convex(const Polygon2& poly, const Vec2& p, const Vec2& n) {
    Polygon2 neg, pos;
    const std::size_t m = poly.size();
    for (std::size_t i = 0; i < m; ++i) {
        const Vec2& a = poly[i];
        const Vec2& b = poly[(i + 1) % m];
        const double da = n.dot(a - p), db = n.dot(b - p);
        if (da <= 0) neg.push_back(a);
        if (da >= 0) pos.push_back(a);
        if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
            const Vec2 x = a + (b - a) * (da / (da - db));
            neg.push_back(x);
            pos.push_back(x);
        }
    }
    return {neg, pos};
}

double min_width(const Polygon2& poly) {
    double best = std::numeric_limits<double>::max();
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 d = (poly[(i + 1) % poly.size()] - poly[i]).normalized();
        const Vec2 n = perp(d);
        double lo = 1e300, hi = -1e300;
        for (const auto& q : poly) {
            lo = std::min(lo, n.dot(q));
            hi = std::max(hi, n.dot(q));
        }
        best = std::min(best, hi - lo);
    }
    return best;
}

Vec2 centroid(const Polygon2& poly) {
    double a = 0;
    Vec2 c(0, 0);
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2& p = poly[i];
        const Vec2& q = poly[(i + 1) % poly.size()];
        const double w = cross(p, q);
        a += w;
        c += (p + q) * w;
    }
    return std::abs(a) > 1e-12 ? Vec2(c / (3.0 * a)) : poly.front();
}

std::optional<Vec2> intersect_lines(const Vec2& p, const Vec2& d, const Vec2& q, const Vec2& e) {
    const double den = cross(d, e);
    if (std::abs(den) < 1e-12) return std::nullopt;
    const double t = cross(q - p, e) / den;
    return Vec2(p + t * d);
}

Polygon2 inset_convex(const Polygon2& poly, const std::vector<double>& inset) {
    const std::size_t m = poly.size();
    std::vector<Vec2> p(m), d(m);
    for (std::size_t i = 0; i < m; ++i) {
        d[i] = (poly[(i + 1) % m] - poly[i]).normalized();
        p[i] = poly[i] + perp(d[i]) * inset[i];  // CCW: the left normal points inside
    }
    Polygon2 out;
    for (std::size_t i = 0; i < m; ++i) {
        const std::size_t h = (i + m - 1) % m;
        auto x = intersect_lines(p[h], d[h], p[i], d[i]);
        out.push_back(x ? *x : p[i]);
    }
    return out;
}

Polygon2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

}  // namespace detail
}  // namespace indoormap::synth
