#include "indoormap/io/json_io.hpp"

#include <cmath>

#include "indoormap/core/error.hpp"
#include "indoormap/io/file.hpp"

namespace indoormap::io {

void write_json(const std::filesystem::path& path, const nlohmann::json& j, int indent) {
    write_text_file(path, j.dump(indent) + "\n");
}

nlohmann::json read_json(const std::filesystem::path& path) {
    MappedFile f(path);
    try {
        return nlohmann::json::parse(f.text().begin(), f.text().end());
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(path.string(), std::string("invalid JSON: ") + e.what());
    }
}

nlohmann::json geojson_feature(nlohmann::json geometry, nlohmann::json properties) {
    return {{"type", "Feature"}, {"geometry", std::move(geometry)}, {"properties", std::move(properties)}};
}

nlohmann::json geojson_collection(nlohmann::json features, const std::string& name) {
    return {{"type", "FeatureCollection"}, {"name", name}, {"features", std::move(features)}};
}

nlohmann::json geojson_xy(const Eigen::Vector2d& p) { return {std::round(p.x() * 1e4) / 1e4, std::round(p.y() * 1e4) / 1e4}; }

nlohmann::json geojson_ring(const std::vector<Eigen::Vector2d>& ring) {
    nlohmann::json r = nlohmann::json::array();
    for (const auto& p : ring) r.push_back(geojson_xy(p));
    if (!ring.empty()) r.push_back(geojson_xy(ring.front()));
    return r;
}

}  // namespace indoormap::io
