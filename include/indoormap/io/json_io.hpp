// JSON and GeoJSON output helpers (nlohmann::json), written atomically.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

namespace indoormap::io {

/// Write `j` to `path` atomically, pretty-printed with `indent` spaces (-1: compact).
void write_json(const std::filesystem::path& path, const nlohmann::json& j, int indent = 1);

/// Read a JSON file; throws InputError naming the file on a parse error.
nlohmann::json read_json(const std::filesystem::path& path);

/// GeoJSON pieces: coordinates in the building frame (metres); a "crs"-less FeatureCollection that QGIS
/// opens as a local (non-georeferenced) layer.
nlohmann::json geojson_feature(nlohmann::json geometry, nlohmann::json properties);
nlohmann::json geojson_collection(nlohmann::json features, const std::string& name);
/// A position rounded to 0.1 mm, and a closed linear ring of them (the first position repeated at the end).
nlohmann::json geojson_xy(const Eigen::Vector2d& p);
nlohmann::json geojson_ring(const std::vector<Eigen::Vector2d>& ring);

}  // namespace indoormap::io
