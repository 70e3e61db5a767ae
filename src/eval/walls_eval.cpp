#include "indoormap/eval/walls_eval.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/max_cardinality_matching.hpp>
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
// Where a truth wall's end at `e` (direction u pointing into the wall, unit normal n, thickness t) may be
// found: at the centre line, or at either face; and there moved along the wall by half the thickness of a
// wall it meets (`met`), because faces meet half a thickness before or beyond the centre lines' corner.
std::vector<V2> truth_end_positions(const V2& e, const V2& u, const V2& n, double t, const std::vector<double>& met) {
    std::vector<V2> out;
    for (double sn : {-1.0, 0.0, 1.0}) {
        out.push_back(e + sn * n * (t / 2));
        for (double tm : met)
            for (double su : {-1.0, 1.0}) out.push_back(e + sn * n * (t / 2) + su * u * (tm / 2));
    }
    return out;
}

// Straight runs: segments of one storey that continue each other (a shared end, directions within 2°) are
// one run, so a straight wall the plan (or the truth) splits at a T-junction has the run's two ends only.
struct Run {
    int storey;
    V2 a, b;
    double thickness;
};
std::vector<Run> straight_runs(std::vector<Run> v) {
    const double cos_tol = std::cos(2.0 * M_PI / 180.0);
    for (bool merged = true; merged;) {
        merged = false;
        for (std::size_t i = 0; i < v.size() && !merged; ++i)
            for (std::size_t j = i + 1; j < v.size() && !merged; ++j) {
                if (v[i].storey != v[j].storey) continue;
                const V2 ui = (v[i].b - v[i].a).normalized(), uj = (v[j].b - v[j].a).normalized();
                if (std::abs(ui.dot(uj)) < cos_tol) continue;
                for (const V2* pi : {&v[i].a, &v[i].b})
                    for (const V2* pj : {&v[j].a, &v[j].b}) {
                        if (merged || (*pi - *pj).norm() > 0.02) continue;
                        const V2 far_i = pi == &v[i].a ? v[i].b : v[i].a, far_j = pj == &v[j].a ? v[j].b : v[j].a;
                        v[i] = {v[i].storey, far_i, far_j, std::max(v[i].thickness, v[j].thickness)};
                        v.erase(v.begin() + std::ptrdiff_t(j));
                        merged = true;
                    }
            }
    }
    return v;
}

std::vector<EndpointMetrics> endpoint_metrics(const std::vector<WallSegment>& found_walls, const std::vector<TruthWall>& truth_walls,
                                              const std::vector<double>& tolerances) {
    std::vector<Run> found, truth;
    for (const auto& f : found_walls) found.push_back({f.storey, f.a, f.b, 0});
    for (const auto& t : truth_walls) truth.push_back({t.storey, t.a, t.b, t.thickness});
    found = straight_runs(std::move(found));
    truth = straight_runs(std::move(truth));
    std::vector<std::pair<int, V2>> f_ends;
    for (const auto& f : found) f_ends.push_back({f.storey, f.a}), f_ends.push_back({f.storey, f.b});
    struct TruthEnd {
        int storey;
        std::vector<V2> at;
    };
    std::vector<TruthEnd> t_ends;
    auto met_at = [&](const Run& self, const V2& e) {
        std::vector<double> met{self.thickness};
        for (const auto& o : truth)
            if (&o != &self && o.storey == self.storey && seg_dist(e, o.a, o.b) < 0.02) met.push_back(o.thickness);
        return met;
    };
    for (const auto& t : truth) {
        const V2 u = (t.b - t.a).normalized(), n(-u.y(), u.x());
        t_ends.push_back({t.storey, truth_end_positions(t.a, u, n, t.thickness, met_at(t, t.a))});
        t_ends.push_back({t.storey, truth_end_positions(t.b, -u, n, t.thickness, met_at(t, t.b))});
    }
    // Distance of every (found, truth) pair of the same storey, once.
    std::vector<std::vector<std::pair<std::size_t, double>>> near(f_ends.size());
    const double max_tol = tolerances.empty() ? 0 : *std::max_element(tolerances.begin(), tolerances.end());
    for (std::size_t i = 0; i < f_ends.size(); ++i)
        for (std::size_t j = 0; j < t_ends.size(); ++j) {
            if (t_ends[j].storey != f_ends[i].first) continue;
            double d = 1e300;
            for (const V2& q : t_ends[j].at) d = std::min(d, (q - f_ends[i].second).norm());
            if (d <= max_tol) near[i].push_back({j, d});
        }
    std::vector<EndpointMetrics> out;
    for (double tol : tolerances) {
        using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
        Graph g(f_ends.size() + t_ends.size());
        for (std::size_t i = 0; i < f_ends.size(); ++i)
            for (const auto& [j, d] : near[i])
                if (d <= tol) boost::add_edge(i, f_ends.size() + j, g);
        std::vector<Graph::vertex_descriptor> mate(boost::num_vertices(g));
        boost::edmonds_maximum_cardinality_matching(g, &mate[0]);
        EndpointMetrics e;
        e.tolerance_m = tol;
        e.matched = boost::matching_size(g, &mate[0]);
        e.precision = f_ends.empty() ? 0 : double(e.matched) / double(f_ends.size());
        e.recall = t_ends.empty() ? 0 : double(e.matched) / double(t_ends.size());
        out.push_back(e);
    }
    return out;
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
    m.endpoints = endpoint_metrics(found, truth, {0.05, 0.10, 0.20});
    return m;
}

}  // namespace indoormap
