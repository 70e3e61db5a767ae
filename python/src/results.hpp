// The stages' results as Python sees them: small objects over the C++ results, with numpy arrays and dicts.
#pragma once

#include "bind.hpp"

#include "indoormap/outputs/outputs.hpp"
#include "indoormap/outputs/stage_json.hpp"

#include <optional>

namespace indoormap::py {

struct Preprocessed {
    PreprocessResult pre;
};

struct Walls {
    std::vector<FloorPlan> plans;
    std::optional<outputs::WallsJson> json;  ///< made on first use
    const outputs::WallsJson& geojson();
};

struct Rooms {
    std::vector<StoreyInfo> storeys;
    RoomSegmentation seg;
    std::optional<outputs::RoomsJson> json;  ///< made on first use
    const outputs::RoomsJson& files();
};

struct Graph {
    NavGraph graph;
    std::optional<outputs::NavGraphJson> json;  ///< made on first use
    const outputs::NavGraphJson& files();
};

struct Routes {
    std::vector<Route> routes;
};

}  // namespace indoormap::py
