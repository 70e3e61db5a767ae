// Step 1b of the rooms stage: the unseen space of a storey's interior is free.
//
// One station per room sees a long corridor only in fans through the doors and in what lies in its own line of
// sight; between the fans the corridor is unknown, and rooms grown over free voxels alone come out as a piece
// per fan (a ring corridor of 100 m in 20 pieces). The walls that bound it are seen, from the rooms behind them.
// So per storey, on the plan at shoulder height (1.0–1.8 m): the occupied columns widened by r = unseen_close_m
// are a barrier (a wall seen in pieces, with gaps up to 2r; the core of a wall between its two faces), and an
// unknown column is the storey's unseen interior when a flood from free columns over unknown columns outside
// the barrier reaches it and one from the volume's border or from space no ray crossed (the outside, a
// courtyard) does not, is a candidate. A candidate pocket (4-connected) of at most unseen_pocket_m2 is free
// whole (the shadow of a room's corner); in a larger one, only the columns that lie in line between two free
// columns at most unseen_span_m apart (in one of eight directions, over unknown columns outside the barrier):
// the corridor between two fans, not the core of a solid block that free space reaches through one unseen
// stretch of its face. Widened by r again (up to the walls), their unknown voxels between the storey's floor
// and ceiling become free. A pillar's or a thick wall's core touches no free column and stays unknown. Cost:
// three 2D distance transforms, two floods and sixteen sweeps per storey.
#pragma once

#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"

#include <vector>

namespace indoormap {

/// Sets the cells of a w × h mask that are not set and not joined (4-connected, over unset cells) to the
/// border: the holes of the set region. Step 1 stores the columns of such holes with the crossed columns.
void fill_enclosed_cells(std::vector<std::uint8_t>& mask, int w, int h);

/// Sets the unseen interior's unknown voxels of V.state free; returns how many. `freed` (optional) gets a mask
/// over V's voxels of those set free: no room is seeded in space no sensor saw (a seed there would be a room of
/// its own; growth from the rooms beside it covers it).
std::size_t free_unseen_interior(RoomVolume& V, const std::vector<StoreyInfo>& storeys, const RoomParams& params,
                                 std::vector<std::uint8_t>* freed = nullptr);

}  // namespace indoormap
