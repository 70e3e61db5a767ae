// Simulated sensors over a synthetic building: the scene is a triangle mesh, rays are cast with Embree.
//   tls    — static scanner at 1.5 m, 1–3 positions per room, 0.1–30 m, σ = 2 mm, regular angular grid
//   mobile — a walk through every room at 0.8 m/s, sensor at 1.7 m, 0.1–30 m, σ = 2.5 cm, points timed
//   tablet — RGB-D at 1.3 m on a 2.5 m grid, 0.5–4 m, σ = 1 % of range, each scan mis-registered by up to
//            5 cm / 0.5° (the doubled walls of real tablet data)
// Every point carries its truth: classification (synth::Label), "room" (0 = none) and "instance" (wall id).
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"
#include "indoormap/synth/building.hpp"

#include <optional>
#include <string>
#include <vector>

namespace indoormap::synth {

struct ScanParams {
    std::string sensor = "tls";    ///< tls, mobile, tablet
    std::size_t points = 300'000;  ///< approximate total number of points
    std::uint64_t seed = 1;
};

const std::vector<std::string>& sensor_names();

struct SimulatedScan {
    std::string name;
    PointCloud cloud;                    ///< classification = Label; extra fields room, instance; mobile: time
    std::optional<Viewpoint> viewpoint;  ///< nominal scanner pose (tls, tablet)
};

struct Simulation {
    std::vector<SimulatedScan> scans;
    Trajectory trajectory;  ///< mobile only
};

/// The simulated scans as one scan set (scan ids, viewpoints, trajectory), as reading the written files
/// would give.
ScanSet to_scan_set(const Simulation& sim);

/// Cast the rays. Deterministic: the same building, parameters and seed give the same points, whatever
/// the thread count.
Simulation simulate_scans(const Building& building, const ScanParams& params, Context& ctx);

}  // namespace indoormap::synth
