// Storeys (seed 000 §4.1, seed 002 §2.1): floors and ceilings from the heights of horizontal surfaces.
//
// The cloud is thinned to 10 cm voxels; a surface element is horizontal when its normal (PCA of its 12
// nearest neighbours) is within 18° of vertical. Where the sensor position is known (viewpoints or a
// trajectory), an element seen from above faces up (floor, table top) and one seen from below faces down
// (ceiling). Floors are the heights where up-facing area peaks and which have no up-facing surface
// 0.3–1.8 m below them (that rules out table tops); ceilings are down-facing peaks at least 1.8 m above a
// floor. Floor peaks closer than `split_level_m` form one storey (split levels, sloped patches). A room
// spanning two storeys (double height) leaves the upper storey's floor elsewhere intact, so it does not
// hide the storey. Without sensor positions, orientation is inferred in every 0.5 m column from the bottom
// up: floor, furniture tops within 1.8 m, ceiling, the next floor less than 1.2 m above a ceiling, ...
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace indoormap {

struct StoreyParams {
    double analysis_voxel_m = 0.10;   ///< thinning before normals [m]
    double bin_m = 0.05;              ///< height histogram bin [m]
    double horizontal_deg = 18.0;     ///< max angle between a horizontal surface's normal and vertical [deg]
    double min_floor_area_m2 = 4.0;   ///< smallest floor of a storey [m²]
    double min_ceiling_height_m = 1.8;///< ceilings start this far above the floor [m]
    double split_level_m = 0.6;       ///< floors closer than this are one storey [m]
};

struct StoreyInfo {
    int index = 0;
    double floor_z = 0;               ///< main floor height [m]
    double ceiling_z = 0;             ///< main (largest) ceiling height [m]
    std::vector<double> floors;       ///< all floor levels of the storey (split levels)
    std::vector<double> ceilings;     ///< all ceiling heights, low to high
    double floor_area_m2 = 0;         ///< horizontal up-facing area at the floor levels
    double z_min = 0, z_max = 0;      ///< the storey's slice of the building: [floor - 0.3, next floor - 0.3)
};

/// The tallest cloud the storey detector takes [m]. The tallest building stands 828 m; a cloud taller than
/// this is not one building's, but a file whose z scale or offset is wrong (its points kilometres apart).
inline constexpr double kMaxStoreyCloudHeightM = 2000.0;
/// The widest cloud taken [m]: 10,000 km, most of the Earth's diameter (and within what the voxel grids at
/// 0.1 m hold). A cloud wider than this is a file whose x or y scale or offset is wrong.
inline constexpr double kMaxCloudWidthM = 1e7;

/// Why a cloud cannot hold storeys: the files whose points make it so tall (or wide) -- those whose range
/// lies outside the other scans' range; every file when there is one -- and the problem in user terms.
struct TooTall {
    std::vector<std::string> files;
    std::string problem;
    std::string files_text() const;  ///< "a.las", "a.las, b.las" or "a.las, b.las, c.las and 2 more"
    std::string what() const;        ///< "<files>: <problem>", one line
};

/// std::nullopt when the points span less than kMaxStoreyCloudHeightM in height.
std::optional<TooTall> find_too_tall(const ScanSet& scans);
/// std::nullopt when the points span less than kMaxCloudWidthM in x and in y.
std::optional<TooTall> find_too_wide(const ScanSet& scans);

/// Throws InputError naming the file(s) when the cloud is too tall or too wide (find_too_tall, find_too_wide).
void check_cloud_extent(const ScanSet& scans);

/// Throws InputError (check_cloud_extent) for a cloud too tall or too wide to hold storeys.
std::vector<StoreyInfo> detect_storeys(const ScanSet& scans, const StoreyParams& params, Context& ctx);

/// Index of the storey whose [z_min, z_max) holds z (the nearest at the ends).
int storey_of(const std::vector<StoreyInfo>& storeys, double z);

nlohmann::json storeys_to_json(const std::vector<StoreyInfo>& storeys);

}  // namespace indoormap
