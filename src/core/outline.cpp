#include "indoormap/core/outline.hpp"

#include "indoormap/core/geometry2d.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace indoormap {

double signed_area(const Ring& r) {
    double a = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
        const auto& p = r[i];
        const auto& q = r[(i + 1) % r.size()];
        a += p.x() * q.y() - p.y() * q.x();
    }
    return a / 2;
}


std::map<int, MultiPolygon> label_outlines(const std::vector<std::int32_t>& L, int w, int h, const Eigen::Vector2d& origin,
                                          double cell) {
    // Directed boundary edges between lattice vertices (vx, vy), region on the left; per label, the edges
    // leaving each vertex (at most two, in the corner-touching case).
    auto at = [&](int x, int y) { return x < 0 || y < 0 || x >= w || y >= h ? 0 : L[std::size_t(y) * std::size_t(w) + std::size_t(x)]; };
    const std::int64_t W = w + 1;
    struct Edge {
        std::int64_t from, to;
        int dir;  // 0 +x, 1 +y, 2 −x, 3 −y
    };
    std::map<int, std::vector<Edge>> edges;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int l = at(x, y);
            if (l <= 0) continue;
            auto v = [&](int vx, int vy) { return std::int64_t(vy) * W + vx; };
            auto& e = edges[l];
            if (at(x, y - 1) != l) e.push_back({v(x, y), v(x + 1, y), 0});
            if (at(x + 1, y) != l) e.push_back({v(x + 1, y), v(x + 1, y + 1), 1});
            if (at(x, y + 1) != l) e.push_back({v(x + 1, y + 1), v(x, y + 1), 2});
            if (at(x - 1, y) != l) e.push_back({v(x, y + 1), v(x, y), 3});
        }
    std::map<int, MultiPolygon> out;
    for (auto& [label, E] : edges) {
        std::unordered_multimap<std::int64_t, std::size_t> from;
        for (std::size_t i = 0; i < E.size(); ++i) from.emplace(E[i].from, i);
        std::vector<std::uint8_t> used(E.size(), 0);
        std::vector<Ring> outers, holes;
        for (std::size_t s = 0; s < E.size(); ++s) {
            if (used[s]) continue;
            Ring ring;
            std::size_t cur = s;
            int last_dir = -1;
            while (!used[cur]) {
                used[cur] = 1;
                const Edge& e = E[cur];
                if (e.dir != last_dir)
                    ring.emplace_back(origin.x() + double(e.from % W) * cell, origin.y() + double(e.from / W) * cell);
                last_dir = e.dir;
                // Next edge from e.to: with two candidates, the left turn (keeps corner-touching cells apart).
                std::size_t next = E.size();
                auto [b, en] = from.equal_range(e.to);
                for (auto it = b; it != en; ++it) {
                    if (used[it->second] && it->second != s) continue;
                    if (next == E.size() || E[it->second].dir == (e.dir + 1) % 4) next = it->second;
                }
                if (next == E.size()) break;
                cur = next;
            }
            // The start vertex is redundant when the ring closes on a straight run.
            if (ring.size() > 2 && E[s].dir == last_dir) ring.erase(ring.begin());
            if (ring.size() < 3) continue;
            (signed_area(ring) > 0 ? outers : holes).push_back(std::move(ring));
        }
        MultiPolygon mp;
        for (auto& r : outers) mp.push_back({std::move(r), {}});
        // A hole belongs to the smallest outer ring that holds a point just inside the region next to it.
        for (auto& hr : holes) {
            const Eigen::Vector2d a = hr[0], b = hr[1];
            const Eigen::Vector2d d = (b - a).normalized();
            const Eigen::Vector2d probe = (a + b) / 2 + Eigen::Vector2d(-d.y(), d.x()) * cell * 0.25;
            Polygon* best = nullptr;
            for (auto& p : mp)
                if (point_in_ring(p.outer, probe) && (!best || std::abs(signed_area(p.outer)) < std::abs(signed_area(best->outer)))) best = &p;
            if (best) best->holes.push_back(std::move(hr));
        }
        std::sort(mp.begin(), mp.end(), [](const Polygon& a, const Polygon& b) { return signed_area(a.outer) > signed_area(b.outer); });
        out[label] = std::move(mp);
    }
    return out;
}

}  // namespace indoormap
