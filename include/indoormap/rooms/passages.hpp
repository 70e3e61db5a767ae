// Step 8b of the rooms stage (with the walls stage's plans, like steps 6a, 7 and 8): rooms split at the doorways
// of their plan, whatever the doorways' width.
//
// A doorway is where free space narrows between two larger spaces: a saddle of the clearance. Per storey, the
// plan at shoulder height (1.0–1.8 m above the floor: above furniture, below lintels; src/rooms/band_plan.hpp)
// gets its 2D distance transform to what was seen occupied; each room's cells are flooded from their clearance
// maxima down (a watershed), each cell draining to its steepest flooded neighbour. Where two floods meet, the
// meeting cell is a gap in a wall when, stepping through it across its nearest obstacle's wall (or the wall at
// right angles to that), the walls beside the way end on both sides within 0.8 m. The floods stay apart when
// the meeting clearance is below `passage_ratio` × the lower of their two peaks at a gap, below
// `passage_pinch_ratio` × it elsewhere (a corridor's pinch, a shelf beside a wall); the decision at the saddle
// holds for later contacts. The rule compares the passage with the spaces it joins, not with a door width: a
// 2 m double door between two halls and a 0.8 m door between a closet and a corridor are both doorways.
// Regions whose peak is under passage_min_peak_m never stand alone; regions under min_part_m2 of floor, or
// that no sensor (station, trajectory pose) stood in, join the region they share the longest border with.
// Columns of the room outside the band's cells take the region of the nearest band cell. Rooms that span
// storeys are left alone. Cost: a sort of each room's band cells and a union-find over them.
#pragma once

#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"

#include <vector>

namespace indoormap {

/// Splits rooms of V.label (1 .. next−1) at doorways; new rooms get labels from `next` on. Returns the next
/// free label. `sensors`: where the scanner stood or walked (stations, trajectory poses; world): a part that
/// no sensor stood in joins its neighbour (without sensors nothing is split).
int split_at_passages(RoomVolume& V, const std::vector<StoreyInfo>& storeys, const RoomParams& params, int next,
                      const std::vector<Eigen::Vector3d>& sensors);

}  // namespace indoormap
