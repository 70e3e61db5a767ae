// Navigation metrics (docs/DESIGN.md §5) of a graph against a synth truth.json:
//  - room connectivity: the pairs of truth rooms the graph joins (a link's polyline or a doorway node passes
//    from one truth room into the other) against the truth's pairs joined by open doors (precision, recall);
//    pairs behind closed doors are counted apart — the graph may join them only through a door of the rooms
//    stage;
//  - clearance: the smallest clearance of a skeleton link, and how many links fall below the agent radius
//    (links added through doors or past clutter are marked and reported apart);
//  - the truth walkable raster (5 cm): the rooms' floors and the open doors' passages, less what stands on the
//    floor (the truth's obstacles) and the stairs, where the agent's circle fits;
//  - coverage: the share of that walkable area within 1 m of the graph;
//  - route length: for random start/goal pairs of that area (same storey, ≥ 2 m apart, joined in the truth),
//    the graph's route (`shortest_route`, plus the straight stubs from the points to where they join it)
//    against the geodesic optimum on the raster (A*, 32-neighbour moves with line of sight: within 1 % of
//    the Euclidean optimum); the median ratio, and the pairs the graph does not join;
//  - storeys: of the truth's stairs, how many the graph climbs (a link from a node on one storey to one on
//    the next, both within 1.5 m of the stair's footprint in plan).
#pragma once

#include "indoormap/navigation/navgraph.hpp"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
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
    double coverage = 0;  ///< share of the truth walkable area within 1 m of the graph
    std::size_t route_pairs = 0, routed_pairs = 0;
    double median_route_ratio = 0;  ///< graph route / geodesic optimum (unrouted pairs count as infinite)
    std::size_t stairs = 0, stairs_joined = 0;
    std::vector<std::pair<int, int>> false_pairs, missed_pairs;  ///< truth room ids
};

/// Links of storey 0 whose polyline passes an occupied cell of a plan (row-major w × h, y up, cell (0, 0)'s
/// corner at the origin): a way through a wall. Sampled every quarter cell.
std::size_t links_crossing_plan(const NavGraph& graph, const std::vector<std::uint8_t>& occupied, int w, int h, double cell_m);

NavMetrics evaluate_navgraph(const NavGraph& graph, const nlohmann::json& truth, double agent_radius_m, std::size_t route_pairs = 100,
                             std::uint64_t seed = 1);

}  // namespace indoormap
