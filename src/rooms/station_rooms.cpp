// Step 8c of the rooms stage: rooms around stations no room holds (include/indoormap/rooms/station_rooms.hpp).
#include "indoormap/rooms/station_rooms.hpp"

#include <cmath>

namespace indoormap {

int station_rooms(RoomVolume& V, const ScanSet& scans, const RoomParams& p, int next) {
    const double vox = V.voxel;
    const std::size_t min_voxels = std::size_t(std::ceil(p.min_volume_m3 / (vox * vox * vox)));
    for (const auto& s : scans.scans) {
        if (!s.viewpoint) continue;
        const Eigen::Vector3d q = (s.viewpoint->position - V.origin) / vox;
        const int x = int(std::floor(q.x())), y = int(std::floor(q.y())), z = int(std::floor(q.z()));
        if (x < 0 || y < 0 || z < 0 || x >= V.nx || y >= V.ny || z >= V.nz || !V.stored(x, y)) continue;
        const std::size_t start = V.index(x, y, z);
        if (V.state[start] != 1 || V.label[start] != 0) continue;
        // Flood the unlabelled free voxels joined to the station; label them when they are enough.
        std::vector<std::size_t> part{start};
        V.label[start] = -1;
        for (std::size_t i = 0; i < part.size(); ++i) {
            const std::size_t L = V.layer();
            const int z0 = int(part[i] / L);
            const std::size_t col = part[i] % L;
            const std::size_t xy = V.column.empty() ? col : std::size_t(V.xy[col]);
            const int x0 = int(xy % std::size_t(V.nx)), y0 = int(xy / std::size_t(V.nx));
            const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
            for (const auto& m : d) {
                const int X = x0 + m[0], Y = y0 + m[1], Z = z0 + m[2];
                if (X < 0 || Y < 0 || Z < 0 || X >= V.nx || Y >= V.ny || Z >= V.nz || !V.stored(X, Y)) continue;
                const std::size_t k = V.index(X, Y, Z);
                if (V.state[k] != 1 || V.label[k] != 0) continue;
                V.label[k] = -1;
                part.push_back(k);
            }
        }
        const std::int32_t id = part.size() >= min_voxels ? next++ : 0;
        for (const std::size_t k : part) V.label[k] = id;
    }
    return next;
}

}  // namespace indoormap
