// Step 2 of the rooms stage: the exact Euclidean distance transform of free space to the nearest non-free
// voxel, separable along x, y and z over the stored columns. See steps.hpp.
#include "steps.hpp"

#include "indoormap/core/distance_transform.hpp"

#include <tbb/parallel_for.h>

namespace indoormap::rooms::detail {

Clearance distance_transform(const Grid& g) {
    const RoomVolume& V = g.V;
    const std::size_t C = g.C, N = g.N;
    Clearance dist(N);
    for (std::size_t i = 0; i < N; ++i) dist[i] = V.state[i] == 1 ? 1e20f : 0.0f;
    // Lines along x and y are gathered from the stored columns, a column not stored being 0 (unknown); a run of
    // them ends a line's lower envelope, so a line needs only its stored span and a 0 on each side.
    std::vector<std::size_t> row_begin(std::size_t(V.ny) + 1, 0);  // stored columns of row y: [row_begin[y], row_begin[y+1])
    for (std::size_t col = 0; col < C; ++col) ++row_begin[std::size_t(g.y_of(col)) + 1];
    for (int y = 0; y < V.ny; ++y) row_begin[std::size_t(y) + 1] += row_begin[std::size_t(y)];
    std::vector<std::pair<int, int>> y_span(std::size_t(V.nx), {V.ny, -1});  // stored rows of column x
    for (std::size_t col = 0; col < C; ++col) {
        auto& sp = y_span[std::size_t(g.x_of(col))];
        sp = {std::min(sp.first, g.y_of(col)), std::max(sp.second, g.y_of(col))};
    }
    tbb::parallel_for(0, V.nz, [&](int z) {
        EdtScratch scratch;
        std::vector<float> line;
        const std::size_t zc = std::size_t(z) * C;
        for (int y = 0; y < V.ny; ++y) {
            const std::size_t b0 = row_begin[std::size_t(y)], b1 = row_begin[std::size_t(y) + 1];
            if (b0 == b1) continue;
            const int x0 = std::max(0, g.x_of(b0) - 1), x1 = std::min(V.nx - 1, g.x_of(b1 - 1) + 1);
            line.assign(std::size_t(x1 - x0 + 1), 0.0f);
            for (std::size_t col = b0; col < b1; ++col) line[std::size_t(g.x_of(col) - x0)] = dist[zc + col];
            squared_edt_1d(line.data(), line.size(), 1, scratch);
            for (std::size_t col = b0; col < b1; ++col) dist[zc + col] = line[std::size_t(g.x_of(col) - x0)];
        }
        for (int x = 0; x < V.nx; ++x) {
            const auto [y0s, y1s] = y_span[std::size_t(x)];
            if (y1s < y0s) continue;
            const int y0 = std::max(0, y0s - 1), y1 = std::min(V.ny - 1, y1s + 1);
            line.assign(std::size_t(y1 - y0 + 1), 0.0f);
            for (int y = y0; y <= y1; ++y)
                if (const int col = V.column[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)]; col >= 0) line[std::size_t(y - y0)] = dist[zc + std::size_t(col)];
            squared_edt_1d(line.data(), line.size(), 1, scratch);
            for (int y = y0; y <= y1; ++y)
                if (const int col = V.column[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)]; col >= 0) dist[zc + std::size_t(col)] = line[std::size_t(y - y0)];
        }
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, C, 1024), [&](const auto& r) {
        EdtScratch scratch;
        for (std::size_t col = r.begin(); col < r.end(); ++col) squared_edt_1d(dist.data() + col, std::size_t(V.nz), C, scratch);
    });
    const double vox = g.vox;
    tbb::parallel_for(std::size_t(0), N, [&](std::size_t i) { dist[i] = std::sqrt(dist[i]) * float(vox); });
    return dist;
}

}  // namespace indoormap::rooms::detail
