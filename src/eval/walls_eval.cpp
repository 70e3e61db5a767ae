#include "indoormap/eval/walls_eval.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace indoormap {

namespace {
using V2 = Eigen::Vector2d;
double seg_dist(const V2& q, const V2& a, const V2& b) {
    const V2 ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
    return (a + t * ab - q).norm();
}
// Distance to a truth wall: its centre line or either face.
double truth_dist(const V2& q, const TruthWall& t) {
    const V2 n = V2(-(t.b - t.a).y(), (t.b - t.a).x()).normalized() * (t.thickness / 2);
    return std::min({seg_dist(q, t.a, t.b), seg_dist(q, t.a + n, t.b + n), seg_dist(q, t.a - n, t.b - n)});
}
}  // namespace

std::vector<TruthWall> truth_walls_from_json(const nlohmann::json& truth) {
    std::vector<TruthWall> out;
    for (const auto& w : truth.at("walls"))
        out.push_back({w.at("id").get<int>(), w.at("storey").get<int>(), V2(w.at("a")[0].get<double>(), w.at("a")[1].get<double>()),
                       V2(w.at("b")[0].get<double>(), w.at("b")[1].get<double>()), w.at("thickness_m").get<double>()});
    return out;
}

WallMetrics evaluate_walls(const std::vector<WallSegment>& found, const std::vector<TruthWall>& truth, double buffer, double share) {
    WallMetrics m;
    m.truth = truth.size();
    m.found = found.size();
    constexpr double step = 0.01;
    for (const auto& t : truth) {
        const double len = (t.b - t.a).norm();
        const int n = std::max(1, int(len / step));
        int in = 0;
        const V2 off = V2(-(t.b - t.a).y(), (t.b - t.a).x()).normalized() * (t.thickness / 2);
        for (int k = 0; k <= n; ++k) {
            const V2 q = t.a + (t.b - t.a) * (double(k) / n);
            double d = 1e300;
            for (const auto& f : found)
                if (f.storey == t.storey)
                    d = std::min({d, seg_dist(q, f.a, f.b), seg_dist(q + off, f.a, f.b), seg_dist(q - off, f.a, f.b)});
            in += d <= buffer;  // a found wall near the centre line or near one of the faces
        }
        m.detected += double(in) / double(n + 1) >= share;
    }
    double ss = 0;
    std::size_t samples = 0;
    for (const auto& f : found) {
        const double len = f.length();
        const int n = std::max(1, int(len / step));
        int in = 0;
        std::vector<double> ds;
        for (int k = 0; k <= n; ++k) {
            const V2 q = f.a + (f.b - f.a) * (double(k) / n);
            double d = 1e300;
            for (const auto& t : truth)
                if (t.storey == f.storey) d = std::min(d, truth_dist(q, t));
            ds.push_back(d);
            in += d <= buffer;
        }
        if (double(in) / double(n + 1) >= share) {
            ++m.correct;
            for (double d : ds)
                if (d <= buffer) {
                    ss += d * d;
                    ++samples;
                }
        }
    }
    m.completeness = m.truth ? double(m.detected) / double(m.truth) : 0;
    m.correctness = m.found ? double(m.correct) / double(m.found) : 0;
    m.rms_m = samples ? std::sqrt(ss / double(samples)) : 0;
    return m;
}

}  // namespace indoormap
