// The JSON of the stages' files, as values: what write_walls, write_rooms and write_navgraph write, and what
// `indoormap route` prints. The Python module's to_geojson() give the same.
#pragma once

#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"
#include "indoormap/walls/walls.hpp"

#include <nlohmann/json.hpp>

#include <vector>

namespace indoormap::outputs {

/// walls.geojson, rooms_from_walls.geojson and openings.geojson.
struct WallsJson {
    nlohmann::json walls, faces, openings;
};
WallsJson walls_json(const std::vector<FloorPlan>& plans);

/// rooms.json, rooms.geojson (footprints) and doors.geojson.
struct RoomsJson {
    nlohmann::json rooms, footprints, doors;
};
RoomsJson rooms_json(const std::vector<StoreyInfo>& storeys, const RoomSegmentation& seg);

/// navgraph.geojson and navgraph.json (what `route` reads).
struct NavGraphJson {
    nlohmann::json geojson, graph;
};
NavGraphJson navgraph_json(const NavGraph& graph);

/// What `indoormap route` prints: a FeatureCollection of one LineString per route (rank, length, nodes, links).
nlohmann::json routes_geojson(const std::vector<Route>& routes);

}  // namespace indoormap::outputs
