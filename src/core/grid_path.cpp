#include "indoormap/core/grid_path.hpp"

#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <set>

namespace indoormap {

namespace {
struct Move {
    int dx, dy;
    double len;
    std::vector<std::pair<int, int>> cells;  // cells the step's segment passes, besides its two ends
};

const std::vector<Move>& moves() {
    static const std::vector<Move> m = [] {
        std::vector<Move> out;
        for (int dy = -3; dy <= 3; ++dy)
            for (int dx = -3; dx <= 3; ++dx) {
                if ((dx == 0 && dy == 0) || std::gcd(std::abs(dx), std::abs(dy)) != 1) continue;
                Move mv{dx, dy, std::hypot(dx, dy), {}};
                std::set<std::pair<int, int>> cs;
                for (int k = 1; k < 64; ++k) {
                    const double t = k / 64.0;
                    cs.insert({int(std::floor(0.5 + t * dx)), int(std::floor(0.5 + t * dy))});
                }
                cs.erase({0, 0});
                cs.erase({dx, dy});
                mv.cells.assign(cs.begin(), cs.end());
                out.push_back(mv);
            }
        return out;
    }();
    return m;
}
}  // namespace

double grid_shortest_path(const std::vector<std::uint8_t>& allowed, int w, int h, std::pair<int, int> start, std::pair<int, int> goal,
                          std::vector<std::pair<int, int>>* way) {
    if (way) way->clear();
    auto ok = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && allowed[std::size_t(y) * std::size_t(w) + std::size_t(x)]; };
    if (!ok(start.first, start.second) || !ok(goal.first, goal.second)) return -1;
    const std::size_t n = std::size_t(w) * std::size_t(h);
    auto id = [&](int x, int y) { return std::size_t(y) * std::size_t(w) + std::size_t(x); };
    std::vector<double> g(n, std::numeric_limits<double>::infinity());
    std::vector<std::uint8_t> done(n, 0);
    std::vector<std::uint8_t> from(way ? n : 0, 0xff);  // index of the move that reached a cell
    auto hcost = [&](int x, int y) { return std::hypot(double(x - goal.first), double(y - goal.second)); };
    using Item = std::pair<double, std::size_t>;  // (f, cell): ties broken by the cell's index
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    g[id(start.first, start.second)] = 0;
    open.push({hcost(start.first, start.second), id(start.first, start.second)});
    const std::size_t target = id(goal.first, goal.second);
    const auto& mv = moves();
    while (!open.empty()) {
        const std::size_t v = open.top().second;
        open.pop();
        if (done[v]) continue;
        done[v] = 1;
        const int x = int(v % std::size_t(w)), y = int(v / std::size_t(w));
        if (v == target) {
            if (way) {
                for (std::size_t c = v; c != id(start.first, start.second);) {
                    const int cx = int(c % std::size_t(w)), cy = int(c / std::size_t(w));
                    way->push_back({cx, cy});
                    const Move& m = mv[from[c]];
                    c = id(cx - m.dx, cy - m.dy);
                }
                way->push_back(start);
                std::reverse(way->begin(), way->end());
            }
            return g[v];
        }
        for (std::size_t k = 0; k < mv.size(); ++k) {
            const Move& m = mv[k];
            const int nx = x + m.dx, ny = y + m.dy;
            if (!ok(nx, ny) || done[id(nx, ny)]) continue;
            bool clear = true;
            for (const auto& [cx, cy] : m.cells) clear = clear && ok(x + cx, y + cy);
            if (!clear) continue;
            const double ng = g[v] + m.len;
            if (ng < g[id(nx, ny)]) {
                g[id(nx, ny)] = ng;
                if (way) from[id(nx, ny)] = std::uint8_t(k);
                open.push({ng + hcost(nx, ny), id(nx, ny)});
            }
        }
    }
    return -1;
}

}  // namespace indoormap
