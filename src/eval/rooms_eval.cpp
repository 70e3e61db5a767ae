#include "indoormap/eval/rooms_eval.hpp"

#include "indoormap/core/geometry2d.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace indoormap {

namespace {
using V2 = Eigen::Vector2d;
using Ring = std::vector<V2>;

// Raster cells covered by a footprint (cell centres inside an outer ring and outside its holes).
std::set<std::pair<long, long>> cells_of(const Footprint& f, double cell) {
    std::set<std::pair<long, long>> out;
    for (const auto& poly : f.polygons) {
        if (poly.empty() || poly[0].empty()) continue;
        V2 lo = poly[0][0], hi = lo;
        for (const auto& p : poly[0]) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
        for (long x = long(std::floor(lo.x() / cell)); x <= long(std::ceil(hi.x() / cell)); ++x)
            for (long y = long(std::floor(lo.y() / cell)); y <= long(std::ceil(hi.y() / cell)); ++y) {
                const V2 q((double(x) + 0.5) * cell, (double(y) + 0.5) * cell);
                if (!point_in_ring(poly[0], q)) continue;
                bool hole = false;
                for (std::size_t h = 1; h < poly.size() && !hole; ++h) hole = point_in_ring(poly[h], q);
                if (!hole) out.insert({x, y});
            }
    }
    return out;
}
}  // namespace

std::vector<Eigen::Vector2d> ring_from_json(const nlohmann::json& r) {
    std::vector<Eigen::Vector2d> out;
    for (const auto& p : r) out.emplace_back(p[0].get<double>(), p[1].get<double>());
    return out;
}

std::vector<Footprint> truth_rooms_from_json(const nlohmann::json& t) {
    std::vector<Footprint> out;
    for (const auto& r : t.at("rooms")) {
        std::vector<Ring> rings{ring_from_json(r.at("polygon"))};
        for (const auto& h : r.at("holes")) rings.push_back(ring_from_json(h));
        for (const auto& s : r.at("storeys")) {
            Footprint f;
            f.id = r.at("id").get<int>();
            f.storey = s.get<int>();
            f.polygons.push_back(rings);
            out.push_back(f);
        }
    }
    return out;
}

std::vector<Footprint> rooms_from_geojson(const nlohmann::json& g) {
    std::map<std::pair<int, int>, Footprint> by;
    for (const auto& feat : g.at("features")) {
        const int id = feat.at("properties").at("id").get<int>(), storey = feat.at("properties").at("storey").get<int>();
        Footprint& f = by[{id, storey}];
        f.id = id;
        f.storey = storey;
        const auto& geom = feat.at("geometry");
        const auto add = [&](const nlohmann::json& poly) {
            std::vector<Ring> rings;
            for (const auto& r : poly) rings.push_back(ring_from_json(r));
            f.polygons.push_back(rings);
        };
        if (geom.at("type") == "Polygon") add(geom.at("coordinates"));
        else
            for (const auto& poly : geom.at("coordinates")) add(poly);
    }
    std::vector<Footprint> out;
    for (auto& [k, f] : by) out.push_back(std::move(f));
    return out;
}

RoomMetrics evaluate_rooms(const std::vector<Footprint>& found, const std::vector<Footprint>& truth, double share, double cell) {
    RoomMetrics m;
    std::set<int> truth_ids, found_ids;
    for (const auto& t : truth) truth_ids.insert(t.id);
    for (const auto& f : found) found_ids.insert(f.id);
    m.truth = truth_ids.size();
    m.found = found_ids.size();
    // Cells per room over all its storeys, and the intersections of every found room with every truth room.
    std::map<std::tuple<int, long, long>, int> truth_at;
    std::map<int, std::size_t> tarea, farea;
    for (const auto& t : truth)
        for (const auto& [x, y] : cells_of(t, cell))
            if (truth_at.emplace(std::tuple{t.storey, x, y}, t.id).second) ++tarea[t.id];
    std::map<int, std::map<int, std::size_t>> inter;  // found id -> truth id -> cells
    for (const auto& f : found) {
        auto& row = inter[f.id];
        for (const auto& [x, y] : cells_of(f, cell)) {
            ++farea[f.id];
            if (auto it = truth_at.find({f.storey, x, y}); it != truth_at.end()) ++row[it->second];
        }
    }
    auto overlap = [&](int fid, int tid) -> std::size_t {
        auto r = inter.find(fid);
        if (r == inter.end()) return 0;
        auto c = r->second.find(tid);
        return c == r->second.end() ? 0 : c->second;
    };
    // Seed 001's rule: each truth room in turn takes the unused found room overlapping it most.
    std::set<int> used;
    double iou = 0, pixel_recall = 0, pixel_precision = 0;
    for (const auto& [tid, ta] : tarea) {
        int best = 0, best_any = 0;
        std::size_t best_inter = 0, any_inter = 0;
        for (const auto& [fid, fa] : farea) {
            const std::size_t n = overlap(fid, tid);
            if (n > any_inter) any_inter = n, best_any = fid;
            if (!used.count(fid) && n > best_inter) best_inter = n, best = fid;
        }
        pixel_recall += double(any_inter) / double(ta);
        RoomMatch rm{tid, best_any, double(any_inter) / double(ta), best_any ? double(any_inter) / double(farea[best_any]) : 0.0, false};
        if (best) {
            const double ft = double(best_inter) / double(ta), ff = double(best_inter) / double(farea[best]);
            if (ft > share && ff > share) {
                used.insert(best);
                ++m.matched;
                iou += double(best_inter) / double(ta + farea[best] - best_inter);
                rm = {tid, best, ft, ff, true};
            }
        }
        m.per_truth.push_back(rm);
    }
    for (const auto& [fid, fa] : farea) {
        std::size_t most = 0;
        for (const auto& [tid, n] : inter[fid]) most = std::max(most, n);
        pixel_precision += double(most) / double(fa);
    }
    m.precision = m.found ? double(m.matched) / double(m.found) : 0;
    m.recall = m.truth ? double(m.matched) / double(m.truth) : 0;
    m.mean_iou = m.matched ? iou / double(m.matched) : 0;
    m.pixel_recall = tarea.empty() ? 0 : pixel_recall / double(tarea.size());
    m.pixel_precision = farea.empty() ? 0 : pixel_precision / double(farea.size());
    return m;
}

}  // namespace indoormap
