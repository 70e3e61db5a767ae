// Step 1c of the rooms stage: where the points of each stored column lie within it (RoomVolume::surface), so
// that a room's footprint reaches its walls' surfaces to a quarter of a voxel, not half a voxel on average.
#include "steps.hpp"

#include <algorithm>
#include <cmath>

namespace indoormap {

std::pair<double, double> footprint_band(const StoreyInfo& s) { return {s.floor_z + 0.2, std::min(s.z_max, s.floor_z + 2.0)}; }

namespace rooms::detail {

void column_surfaces(const PointCloud& c, const std::vector<StoreyInfo>& storeys, const Grid& g) {
    RoomVolume& V = g.V;
    std::array<std::uint8_t, 16> none{};
    std::fill(none.begin(), none.begin() + 4, 255);
    std::fill(none.begin() + 8, none.begin() + 12, 255);
    V.surface.assign(g.C, none);
    std::vector<std::pair<double, double>> bands;
    for (const auto& st : storeys) bands.push_back(footprint_band(st));
    for (std::size_t i = 0; i < c.size(); ++i) {
        const double z = c.z[i] + c.origin.z();
        if (std::none_of(bands.begin(), bands.end(), [&](const auto& b) { return z >= b.first && z <= b.second; })) continue;
        const double fx = (c.x[i] - g.lo.x()) / g.vox, fy = (c.y[i] - g.lo.y()) / g.vox;
        const int x = int(std::floor(fx)), y = int(std::floor(fy));
        if (x < 0 || y < 0 || x >= V.nx || y >= V.ny || !V.stored(x, y)) continue;
        const std::size_t col = V.column.empty() ? std::size_t(y) * std::size_t(V.nx) + std::size_t(x)
                                                 : std::size_t(V.column[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)]);
        const double ux = fx - x, uy = fy - y;
        const auto qx = std::uint8_t(std::min(255, int(ux * 256))), qy = std::uint8_t(std::min(255, int(uy * 256)));
        const int row = std::min(3, int(uy * 4)), quarter = std::min(3, int(ux * 4));
        auto& s = V.surface[col];
        s[std::size_t(row)] = std::min(s[std::size_t(row)], qx);
        s[std::size_t(4 + row)] = std::max(s[std::size_t(4 + row)], qx);
        s[std::size_t(8 + quarter)] = std::min(s[std::size_t(8 + quarter)], qy);
        s[std::size_t(12 + quarter)] = std::max(s[std::size_t(12 + quarter)], qy);
    }
}

}  // namespace rooms::detail
}  // namespace indoormap
