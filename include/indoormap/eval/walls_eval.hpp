// Wall metrics (docs/DESIGN.md §5, the ISPRS indoor benchmark's): a truth wall is detected when found walls
// lie within a 10 cm buffer of it over at least 80 % of its length; a found wall is correct when it lies
// within 10 cm of the truth over at least 80 % of its length; accuracy is the RMS distance of the correct
// walls' samples to the truth. "Within 10 cm of a truth wall" means near its centre line or one of its two
// faces, because a wall seen from one side only (exterior walls) is found at its face.
#pragma once

#include "indoormap/walls/walls.hpp"

#include <nlohmann/json_fwd.hpp>

#include <vector>

namespace indoormap {

struct TruthWall {
    int id = 0, storey = 0;
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
    double thickness = 0;
};

/// Walls of a truth.json (synth schema).
std::vector<TruthWall> truth_walls_from_json(const nlohmann::json& truth);

struct WallMetrics {
    std::size_t truth = 0, found = 0, detected = 0, correct = 0;
    double completeness = 0, correctness = 0, rms_m = 0;
};

WallMetrics evaluate_walls(const std::vector<WallSegment>& found, const std::vector<TruthWall>& truth,
                           double buffer_m = 0.10, double share = 0.80);

}  // namespace indoormap
