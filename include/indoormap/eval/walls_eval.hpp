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

/// Endpoint precision/recall at one tolerance (CV4AEC Scan-to-BIM): found and truth wall ends matched one to
/// one (a maximum-cardinality matching of the pairs closer than the tolerance, same storey); precision =
/// matched / found ends, recall = matched / truth ends. A truth end is at its centre line, or — for a wall
/// found at one face — at that face's end; either moved along the wall by half the thickness of a wall that
/// meets it there (faces meet half a thickness before or beyond the centre lines' corner).
/// Ends are those of straight runs: segments continuing each other (a shared end, within 2°) are one run,
/// in the truth and in the plan alike, so a wall split at a T-junction is not counted as two walls' ends.
struct EndpointMetrics {
    double tolerance_m = 0;
    std::size_t matched = 0;
    double precision = 0, recall = 0;
};

struct WallMetrics {
    std::size_t truth = 0, found = 0, detected = 0, correct = 0;
    double completeness = 0, correctness = 0, rms_m = 0;
    std::vector<EndpointMetrics> endpoints;  // at 5, 10 and 20 cm
};

WallMetrics evaluate_walls(const std::vector<WallSegment>& found, const std::vector<TruthWall>& truth,
                           double buffer_m = 0.10, double share = 0.80);

}  // namespace indoormap
