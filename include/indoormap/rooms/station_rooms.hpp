// Step 8c of the rooms stage: a room for every scanner station that stands in free space no room holds.
//
// A surveyor sets a station up in a room, so free space around a station is a room even when it is too small
// or too narrow for seed 001's spheres (a WC, a closet, a 2 m² triangle behind a stair: the spheres start half
// a door width from every obstacle and miss it, and no growth from elsewhere reaches it through a closed door).
// The free voxels joined to the station's voxel (6-connected, none of them labelled) become a room when they
// hold at least min_volume_m3. Cost: one flood per such station.
#pragma once

#include "indoormap/core/scan_set.hpp"
#include "indoormap/rooms/rooms.hpp"

namespace indoormap {

/// New rooms get labels from `next` on; returns the next free label.
int station_rooms(RoomVolume& V, const ScanSet& scans, const RoomParams& params, int next);

}  // namespace indoormap
