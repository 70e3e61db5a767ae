// Routes as `indoormap route` prints them.
#include "indoormap/outputs/stage_json.hpp"

#include "indoormap/io/json_io.hpp"

#include <cmath>

namespace indoormap::outputs {

namespace {

nlohmann::json xyz_mm(const Eigen::Vector3d& v) {
    return {std::round(v.x() * 1e3) / 1e3, std::round(v.y() * 1e3) / 1e3, std::round(v.z() * 1e3) / 1e3};
}

}  // namespace

nlohmann::json routes_geojson(const std::vector<Route>& routes) {
    nlohmann::json feats = nlohmann::json::array();
    for (std::size_t k = 0; k < routes.size(); ++k) {
        const Route& r = routes[k];
        nlohmann::json line = nlohmann::json::array();
        for (const auto& q : r.polyline) line.push_back(xyz_mm(q));
        feats.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", line}},
                                            {{"rank", k + 1}, {"length_m", r.length_m}, {"nodes", r.nodes}, {"links", r.links}}));
    }
    return io::geojson_collection(feats, "route");
}

}  // namespace indoormap::outputs
