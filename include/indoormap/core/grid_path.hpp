// Shortest way between two cells of a 2D grid over its allowed cells: A* over the 32 moves with |dx|, |dy| <= 3
// (coprime steps), a move allowed when every cell its segment passes is allowed. With these moves a way is
// within ~1 % of the straight-line (any-angle) optimum; the Euclidean heuristic keeps A* exact for the move
// set. Navigation refines its routes with it; the navigation metric measures the truth's optimum with it.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace indoormap {

/// allowed: row-major w x h (non-zero = may be crossed). Returns the way's length in cells (-1 when the two
/// cells are not joined); `way` (optional) receives its cells, start first.
double grid_shortest_path(const std::vector<std::uint8_t>& allowed, int w, int h, std::pair<int, int> start, std::pair<int, int> goal,
                          std::vector<std::pair<int, int>>* way = nullptr);

}  // namespace indoormap
