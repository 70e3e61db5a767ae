// Flood fill over a 2D grid: the cells of a row-major w × h grid that a set of seeds reaches, 4-connected
// (no diagonal step), through the cells a predicate accepts. The stages' floods (the rooms stage's unseen
// interior, the navigation raster's holes, the plan truth's doors) all go through it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace indoormap {

/// Floods from `seeds` (taken as they are; those already set in `mark` are skipped) over the 4-neighbours
/// that `take(cell)` accepts and `mark` does not hold yet. Every cell reached is set in `mark` (w · h
/// entries) and returned, in the order reached (breadth-first, the seeds first).
template <class Take>
std::vector<std::size_t> flood4(int w, int h, const std::vector<std::size_t>& seeds, std::vector<std::uint8_t>& mark, Take&& take) {
    std::vector<std::size_t> out;
    for (const std::size_t s : seeds)
        if (!mark[s]) {
            mark[s] = 1;
            out.push_back(s);
        }
    for (std::size_t at = 0; at < out.size(); ++at) {
        const std::size_t k = out[at];
        const int x = int(k % std::size_t(w)), y = int(k / std::size_t(w));
        const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (const auto& d : nb) {
            const int X = x + d[0], Y = y + d[1];
            if (X < 0 || Y < 0 || X >= w || Y >= h) continue;
            const std::size_t m = std::size_t(Y) * std::size_t(w) + std::size_t(X);
            if (!mark[m] && take(m)) {
                mark[m] = 1;
                out.push_back(m);
            }
        }
    }
    return out;
}

}  // namespace indoormap
