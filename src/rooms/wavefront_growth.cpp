// Step 5 of the rooms stage: wavefront growth from the seeds over the free voxels, by decreasing clearance.
// See steps.hpp.
#include "steps.hpp"

#include <tbb/parallel_for.h>

namespace indoormap::rooms::detail {

void Grid::link_columns() {
    nb.assign(9 * C, -1);
    tbb::parallel_for(std::size_t(0), C, [&](std::size_t col) {
        const int x = x_of(col), y = y_of(col);
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (x + dx >= 0 && y + dy >= 0 && x + dx < V.nx && y + dy < V.ny)
                    nb[9 * col + std::size_t(3 * (dy + 1) + dx + 1)] = V.column[std::size_t(y + dy) * std::size_t(V.nx) + std::size_t(x + dx)];
    });
}

namespace {

// One of the 26 moves to a neighbouring voxel, and how many axes it moves along.
struct Move {
    int d[3];
    int axes;
};

std::vector<Move> moves_26() {
    std::vector<Move> moves;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (dx | dy | dz) moves.push_back({{dx, dy, dz}, (dx != 0) + (dy != 0) + (dz != 0)});
    return moves;
}

// No corner cutting: a diagonal step needs a path of face steps through free voxels within its cube, or a
// wall seen as a staircase of voxels (a thin wall at an angle to the grid) would let the front through its
// corners. `around`: the 3 × 3 × 3 voxels around the step's start, −1 where not stored.
bool passes_corners(const RoomVolume& V, const Move& mv, const std::ptrdiff_t (&around)[27]) {
    auto at = [&](int dx, int dy, int dz) { return around[9 * (dz + 1) + 3 * (dy + 1) + dx + 1]; };
    auto is_free = [&](std::ptrdiff_t q) { return q >= 0 && V.state[std::size_t(q)] == 1; };
    auto part = [&](int a, int a2) {  // the step's components along axes a and a2 (a2 = a: one)
        return at(a == 0 || a2 == 0 ? mv.d[0] : 0, a == 1 || a2 == 1 ? mv.d[1] : 0, a == 2 || a2 == 2 ? mv.d[2] : 0);
    };
    bool through = false;
    for (int a = 0; a < 3 && !through; ++a) {
        if (mv.d[a] == 0 || !is_free(part(a, a))) continue;
        if (mv.axes == 2) through = true;
        for (int c2 = 0; c2 < 3 && !through; ++c2) through = c2 != a && mv.d[c2] != 0 && is_free(part(a, c2));
    }
    return through;
}

}  // namespace

// Growth from the labelled voxels over free voxels (26-neighbourhood), by decreasing clearance: a priority
// flood over the distance transform (buckets of a quarter voxel, first in first out within one), each voxel
// entering at the lower of its own clearance and its finder's. Fronts then meet at the narrowest places
// between seeds — a door — not wherever breadth-first fronts happen to collide: a room's seed near its door
// no longer spills through it into a corridor whose own seeds lie far away.
void grow(const Grid& g, const Clearance& dist, Labels& label, int only_room, const std::vector<std::uint32_t>* within) {
    const RoomVolume& V = g.V;
    const double level_scale = 4.0 / g.vox;
    auto open = [&](std::size_t k) { return only_room == 0 || V.label[k] == only_room; };
    std::vector<std::vector<std::uint32_t>> bucket;
    auto level = [&](std::size_t k) { return std::size_t(double(dist[k]) * level_scale); };
    auto push = [&](std::size_t lv, std::size_t k) {
        if (lv >= bucket.size()) bucket.resize(lv + 1);
        bucket[lv].push_back(std::uint32_t(k));
    };
    if (within) {
        for (const std::uint32_t k : *within)
            if (label[k] > 0) push(level(k), k);
    } else {
        for (std::size_t k = 0; k < g.N; ++k)
            if (label[k] > 0) push(level(k), k);
    }
    const std::vector<Move> moves = moves_26();
    for (std::size_t b = bucket.size(); b-- > 0;) {
        for (std::size_t i = 0; i < bucket[b].size(); ++i) {
            const std::uint32_t k = bucket[b][i];
            const std::size_t col = k % g.C;
            const int z = int(k / g.C);
            std::ptrdiff_t around[27];  // the 3 × 3 × 3 voxels around k, −1 where not stored
            for (int dz = -1; dz <= 1; ++dz)
                for (int j = 0; j < 9; ++j) around[9 * (dz + 1) + j] = g.step_at(col, z, j % 3 - 1, j / 3 - 1, dz);
            for (const Move& mv : moves) {
                const std::ptrdiff_t n = around[9 * (mv.d[2] + 1) + 3 * (mv.d[1] + 1) + mv.d[0] + 1];
                if (n < 0 || V.state[std::size_t(n)] != 1 || label[std::size_t(n)] != 0 || !open(std::size_t(n))) continue;
                if (mv.axes >= 2 && !passes_corners(V, mv, around)) continue;
                label[std::size_t(n)] = label[k];
                push(std::min(b, level(std::size_t(n))), std::size_t(n));
            }
        }
        std::vector<std::uint32_t>().swap(bucket[b]);
    }
}

}  // namespace indoormap::rooms::detail
