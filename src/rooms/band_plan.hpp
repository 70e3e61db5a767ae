// Internal to the rooms stage: a storey's plan at shoulder height, read from the occupancy volume. Steps 1b
// (unseen space) and 8b (passages) work on it.
#pragma once

#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"

#include <cstdint>
#include <vector>

namespace indoormap {

/// Per column (x, y) of the volume, over the layers [z0, z1] of a storey's band: its state (0 unknown or not
/// stored, 1 free: a free voxel and no occupied one, 2 occupied: an occupied voxel), the room most of its free
/// voxels belong to, and its clearance to the nearest occupied column [m].
struct BandPlan {
    int nx = 0, ny = 0;
    double cell = 0.08;  ///< the volume's voxel [m]
    std::vector<std::uint8_t> state;
    std::vector<std::int32_t> room;
    std::vector<float> clearance;
    bool free(std::size_t c) const { return state[c] == 1; }
};

/// The layers of a storey's band, 1.0–1.8 m above its floor (above furniture, below lintels) and below its
/// ceiling; false when the storey has none.
bool band_layers(const RoomVolume& V, const StoreyInfo& storey, int& z0, int& z1);

BandPlan band_plan(const RoomVolume& V, int z0, int z1);

}  // namespace indoormap
