// Navigation metrics (docs/DESIGN.md §5) of a graph against a synth truth.json:
//  - room connectivity: the pairs of truth rooms the graph joins (a link's polyline or a doorway node passes
//    from one truth room into the other) against the truth's pairs joined by open doors (precision, recall);
//    pairs behind closed doors are counted apart — the graph may join them only through a door of the rooms
//    stage;
//  - clearance: the smallest clearance of a skeleton link, and how many links fall below the agent radius
//    (links added through doors or past clutter are marked and reported apart);
//  - coverage: the share of the truth rooms' floor within 1 m of the graph;
//  - storeys: of the truth's stairs, how many the graph climbs (a path from a node on one storey to one on
//    the next).
#pragma once

#include "indoormap/navigation/navgraph.hpp"

#include <nlohmann/json_fwd.hpp>

#include <utility>
#include <vector>

namespace indoormap {

struct NavMetrics {
    std::size_t nodes = 0, links = 0, marked_links = 0;
    std::size_t truth_pairs = 0, found_pairs = 0, matched_pairs = 0;  ///< open-door pairs
    double precision = 0, recall = 0;
    std::size_t closed_pairs = 0, closed_joined = 0;  ///< truth pairs behind closed doors, and those the graph joins
    double min_clearance_m = 0;                       ///< over skeleton links
    std::size_t links_below_radius = 0;
    double coverage = 0;  ///< share of the truth floor within 1 m of the graph
    std::size_t stairs = 0, stairs_joined = 0;
    std::vector<std::pair<int, int>> false_pairs, missed_pairs;  ///< truth room ids
};

NavMetrics evaluate_navgraph(const NavGraph& graph, const nlohmann::json& truth, double agent_radius_m);

}  // namespace indoormap
