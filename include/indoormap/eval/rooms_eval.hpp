// Room metrics (seed 001's rule, docs/DESIGN.md §5): a found room is a true positive when it overlaps a
// truth room by more than 85 % — of the truth room's area and of its own — one-to-one; precision, recall
// and the mean IoU of the matched pairs; also the per-pixel recall and precision of the ipa_room_segmentation
// benchmark. Footprints are compared per storey on a 5 cm raster.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <vector>

namespace indoormap {

struct Footprint {
    int id = 0, storey = 0;
    std::vector<std::vector<std::vector<Eigen::Vector2d>>> polygons;  ///< polygons, each rings (outer first)
};

/// A ring of [x, y] positions (truth.json, GeoJSON).
std::vector<Eigen::Vector2d> ring_from_json(const nlohmann::json& ring);

/// Truth rooms of a truth.json (one footprint per room and storey, holes included).
std::vector<Footprint> truth_rooms_from_json(const nlohmann::json& truth);
/// Found rooms of a rooms.geojson (MultiPolygon per room and storey).
std::vector<Footprint> rooms_from_geojson(const nlohmann::json& geojson);

/// A truth room and the found room overlapping it most (the one matched to it, when matched).
struct RoomMatch {
    int truth_id = 0, found_id = 0;       ///< found_id 0: no found room overlaps it
    double share_of_truth = 0, share_of_found = 0;
    bool matched = false;
};

struct RoomMetrics {
    std::size_t truth = 0, found = 0, matched = 0;
    double precision = 0, recall = 0, mean_iou = 0;
    /// Per-pixel measures of the ipa_room_segmentation benchmark: the mean over truth rooms of the share of
    /// each covered by the found room overlapping it most, and the mean over found rooms of the share of each
    /// inside the truth room it overlaps most.
    double pixel_recall = 0, pixel_precision = 0;
    std::vector<RoomMatch> per_truth;
};

RoomMetrics evaluate_rooms(const std::vector<Footprint>& found, const std::vector<Footprint>& truth, double share = 0.85,
                           double cell_m = 0.05);

}  // namespace indoormap
