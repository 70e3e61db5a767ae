// A storey's plan at shoulder height (src/rooms/band_plan.hpp).
#include "band_plan.hpp"

#include "indoormap/core/distance_transform.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace indoormap {

namespace {
constexpr double kBandFrom = 1.0, kBandTo = 1.8;  // the band's bottom and top above the floor [m]
}

bool band_layers(const RoomVolume& V, const StoreyInfo& st, int& z0, int& z1) {
    const double top = std::min(st.floor_z + kBandTo, st.ceiling_z - 0.1);
    z0 = std::max(0, int(std::floor((st.floor_z + kBandFrom - V.origin.z()) / V.voxel)));
    z1 = std::min(V.nz - 1, int(std::floor((top - V.origin.z()) / V.voxel)));
    return z1 >= z0;
}

BandPlan band_plan(const RoomVolume& V, int z0, int z1) {
    BandPlan B;
    B.nx = V.nx;
    B.ny = V.ny;
    B.cell = V.voxel;
    const std::size_t n = std::size_t(V.nx) * std::size_t(V.ny);
    B.state.assign(n, 0);
    B.room.assign(n, 0);
    for (int y = 0; y < V.ny; ++y)
        for (int x = 0; x < V.nx; ++x) {
            if (!V.stored(x, y)) continue;
            bool any_free = false, occupied = false;
            std::map<std::int32_t, int> votes;
            for (int z = z0; z <= z1; ++z) {
                const std::size_t k = V.index(x, y, z);
                occupied = occupied || V.state[k] == 2;
                if (V.state[k] == 1) {
                    any_free = true;
                    if (!V.label.empty() && V.label[k] > 0) ++votes[V.label[k]];
                }
            }
            const std::size_t c = std::size_t(y) * std::size_t(V.nx) + std::size_t(x);
            B.state[c] = occupied ? 2 : any_free ? 1 : 0;
            if (B.state[c] == 1 && !votes.empty())
                B.room[c] = std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first;
        }
    // Clearance to what the band saw occupied: unknown columns (a corridor seen from far away, the space
    // behind a wall) are no obstacle, or every patch a station did not see would be a narrowing.
    B.clearance.resize(n);
    for (std::size_t c = 0; c < n; ++c) B.clearance[c] = B.state[c] == 2 ? 0.0f : 1e20f;
    squared_edt_2d(B.clearance.data(), std::size_t(V.nx), std::size_t(V.ny));
    for (auto& d : B.clearance) d = std::sqrt(d) * float(V.voxel);
    return B;
}

}  // namespace indoormap
