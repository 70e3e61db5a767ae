// The rooms stage's occupancy as its rays left it, for the navigation stage's ray evidence and barriers.
#pragma once

#include "indoormap/rooms/rooms.hpp"

#include <cstdint>

namespace indoormap::nav_detail {

/// Voxel (x, y, z)'s state by the rays alone (0 unknown, 1 free, 2 occupied): what the rooms stage's step 1b
/// set free as the storey's unseen interior is unknown; a column no ray crossed is unknown.
inline std::uint8_t ray_state(const RoomSegmentation& seg, int x, int y, int z) {
    const RoomVolume& V = seg.volume;
    if (!V.stored(x, y)) return 0;
    const std::size_t i = V.index(x, y, z);
    return seg.unseen_free.size() == V.state.size() && seg.unseen_free[i] ? 0 : V.state[i];
}

}  // namespace indoormap::nav_detail
