// A synthetic dataset on disk: the scans, their viewpoints or trajectory, and the truth.
//   scan_001.ply ... (tls, tablet) + viewpoints.json, or scan.ply + trajectory.txt (mobile)
//   truth.json            the schema in docs/synth-truth.md
//   truth_walls.geojson   one LineString per wall centre line
//   truth_rooms.geojson   one Polygon (with holes) per room
#pragma once

#include "indoormap/synth/building.hpp"
#include "indoormap/synth/scanner.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace indoormap::synth {

nlohmann::json truth_json(const Building& b, const ScanParams& params, const Simulation& sim);
nlohmann::json walls_geojson(const Building& b);
nlohmann::json rooms_geojson(const Building& b);

/// Write everything into `dir` (which must exist). Returns the scan file paths.
std::vector<std::filesystem::path> write_dataset(const std::filesystem::path& dir, const Building& b,
                                                 const ScanParams& params, const Simulation& sim);

}  // namespace indoormap::synth
