// Internal to the rooms stage: a storey's plan at shoulder height, read from the occupancy volume. Steps 1b
// (unseen space) and 8b (passages) work on it.
#pragma once

#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"

#include <cmath>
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
    /// Whether the cell at (x, y) [cells, a cell's corner at integers] is occupied; outside the plan is.
    bool occupied_at(double x, double y) const {
        const int X = int(std::floor(x)), Y = int(std::floor(y));
        return X < 0 || Y < 0 || X >= nx || Y >= ny || state[std::size_t(Y) * std::size_t(nx) + std::size_t(X)] == 2;
    }
    /// Free run from cell (x, y)'s centre along (ux, uy) to the first occupied cell, up to `max` [cells].
    double free_run(double x, double y, double ux, double uy, double max) const {
        double t = 0;
        while (t < max && !occupied_at(x + 0.5 + ux * t, y + 0.5 + uy * t)) t += 0.5;
        return t;
    }
    /// fn(n) for each of cell c's four side neighbours within the plan (+x, -x, +y, -y).
    template <class F>
    void for_each_side(std::size_t c, F&& fn) const {
        const int x = int(c % std::size_t(nx)), y = int(c / std::size_t(nx));
        if (x + 1 < nx) fn(c + 1);
        if (x > 0) fn(c - 1);
        if (y + 1 < ny) fn(c + std::size_t(nx));
        if (y > 0) fn(c - std::size_t(nx));
    }
};

/// The layers of a storey's band, 1.0–1.8 m above its floor (above furniture, below lintels) and below its
/// ceiling; false when the storey has none.
bool band_layers(const RoomVolume& V, const StoreyInfo& storey, int& z0, int& z1);

BandPlan band_plan(const RoomVolume& V, int z0, int z1);

}  // namespace indoormap
