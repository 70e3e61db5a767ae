// A storey from a 2D occupancy plan (`indoormap synth --plan`): real floor plans, such as the maps of the
// ipa_room_segmentation benchmark, extruded into a building the simulated sensors can scan.
//   - plan image: a pixel whose grey value is above 250 is free floor; anything darker (walls, unknown,
//     outside) is occupied from the floor to the ceiling;
//   - truth image (optional): the same plan with strokes drawn across the doorways; the rooms are the
//     8-connected components of its free pixels over 100 pixels (ipa's rule), the doors the components of
//     free plan pixels outside every room that touch two or more rooms (without it: the plan's own free
//     components, no doors);
//   - furniture image (optional): pixels occupied there and free in the plan stand on the floor as low
//     columns (table and chair legs, bins, as a 2D laser at leg height sees them);
//   - a lintel (optional) spans each door of the truth from `lintel_m` to the ceiling.
// Row 0 of an image is its top (largest y); pixel (column c, row r) covers x in [c, c+1]·res and y in
// [h−1−r, h−r]·res. One static scanner stands in every room at the free pixel farthest from any obstacle; the
// mobile walk goes depth-first from room to room through the doors.
#pragma once

#include "indoormap/synth/building.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace indoormap::synth {

struct PlanParams {
    std::filesystem::path plan;        ///< occupancy image (PNG)
    std::filesystem::path truth;       ///< truth image with door strokes (PNG); empty = none
    std::filesystem::path furniture;   ///< furnished variant of the plan (PNG); empty = none
    double resolution_m = 0.05;        ///< pixel edge [m]
    double storey_height_m = 2.6;      ///< floor to ceiling [m]
    double lintel_m = 0;               ///< height of the lintel over each truth door [m]; 0 = none (open to the ceiling)
    double furniture_height_m = 0.7;   ///< height of the furniture columns [m]
    int min_room_pixels = 101;         ///< smaller free components of the truth are not rooms (ipa: > 100)
};

/// A grey image, row 0 at the top.
struct GreyImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> grey;  ///< row-major, width × height
    std::uint8_t at(int c, int r) const { return grey[std::size_t(r) * std::size_t(width) + std::size_t(c)]; }
};

/// Read a PNG (grey, grey + alpha, palette, RGB or RGBA; 8 or 16 bit) as grey values (luminance, alpha
/// ignored). Throws InputError naming the file when it is not a readable PNG.
GreyImage read_png_grey(const std::filesystem::path& path);

/// A plan image's occupied pixels (grey 250 or darker), row-major with y up: cell (c, j) is pixel (c, h − 1 − j).
std::vector<std::uint8_t> occupied_cells(const GreyImage& plan);

/// Write an 8-bit grey PNG (tests, hand-made plans).
void write_png_grey(const std::filesystem::path& path, const GreyImage& image);

/// The building of a plan. Throws InputError for unreadable images or images of different sizes, UsageError
/// for parameters out of range or a plan without a room.
Building building_from_plan(const PlanParams& params);

}  // namespace indoormap::synth
