// Navigation quality on synth scenes, as `indoormap run` builds the graph (dynamic objects + voxel grid,
// walls as barriers, rooms attached): presets x sensors x seeds, each scanned twice — as generated, with
// pedestrians and clutter, and with both taken out of the building — so the table shows whether they change
// what the graph connects (seed 002 Fig. 11 failed there without manual filtering). Per row, means over seeds:
// room-pair precision/recall, stairs joined, share of the truth walkable area within 1 m of the graph,
// median route length / geodesic optimum, routed share of the pairs; and the smallest clearance of a skeleton
// link over the seeds (the agent's radius is 0.3 m).
//   build/bin/bench_navquality [--seeds N] [--points N] [--preset P] [--sensor S] [--verbose: missed/false pairs]
//                              [--no-rays: without the rooms stage's occupancy, as before it was used]
#include "indoormap/eval/nav_eval.hpp"
#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/rooms/rooms.hpp"
#include "indoormap/synth/dataset.hpp"
#include "indoormap/synth/scanner.hpp"
#include "indoormap/walls/walls.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace indoormap;

int main(int argc, char** argv) {
    int seeds = 3;
    bool verbose = false, rays = true;
    std::size_t points = 300000;
    std::vector<std::string> presets{"apartment", "office", "house"}, sensors{"tls", "mobile"};
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--points") && i + 1 < argc) points = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--verbose")) verbose = true;
        else if (!std::strcmp(argv[i], "--no-rays")) rays = false;
        else if (!std::strcmp(argv[i], "--preset") && i + 1 < argc) presets = {argv[++i]};
        else if (!std::strcmp(argv[i], "--sensor") && i + 1 < argc) sensors = {argv[++i]};
        else {
            std::fprintf(stderr, "unknown argument %s\n", argv[i]);
            return 2;
        }
    }
    Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    PreprocessParams pp;
    pp.outliers = pp.mls = false;
    std::printf("%-10s %-7s %-16s %9s %9s %8s %9s %8s %8s %10s\n", "preset", "sensor", "scene", "pairs P", "pairs R", "stairs", "coverage",
                "route", "routed", "clearance");
    for (const auto& preset : presets)
        for (const auto& sensor : sensors)
            for (const bool crowded : {true, false}) {
                double prec = 0, rec = 0, cov = 0, ratio = 0, routed = 0, clearance = std::numeric_limits<double>::infinity();
                std::size_t stairs = 0, stairs_joined = 0;
                for (int s = 1; s <= seeds; ++s) {
                    synth::Building b = synth::generate_building({preset, std::uint64_t(s), -1});
                    if (!crowded)
                        b.objects.erase(std::remove_if(b.objects.begin(), b.objects.end(),
                                                       [](const synth::Box& o) {
                                                           return o.label == synth::Label::Pedestrian || o.label == synth::Label::Clutter;
                                                       }),
                                        b.objects.end());
                    const synth::ScanParams sp{sensor, points, std::uint64_t(s)};
                    const synth::Simulation sim = synth::simulate_scans(b, sp, ctx);
                    const ScanSet set = synth::to_scan_set(sim);
                    const auto pre = preprocess(set, pp, ctx);
                    const auto plans = extract_walls(pre.cloud, pre.storeys, WallParams{}, ctx, set.sensor_stations());
                    const RoomSegmentation seg = segment_rooms(set, pre.storeys, RoomParams{}, ctx, &plans);
                    NavGraph g = build_navgraph(pre.cloud, pre.storeys, NavParams{}, ctx, barriers_from_walls(plans, seg), rays ? &seg : nullptr);
                    attach_rooms(g, seg, &plans);
                    const NavMetrics m = evaluate_navgraph(g, synth::truth_json(b, sp, sim), NavParams{}.agent_radius_m);
                    prec += m.precision, rec += m.recall, cov += m.coverage, ratio += m.median_route_ratio;
                    clearance = std::min(clearance, m.min_clearance_m);
                    routed += m.route_pairs ? double(m.routed_pairs) / double(m.route_pairs) : 0.0;
                    stairs += m.stairs, stairs_joined += m.stairs_joined;
                    if (verbose) {
                        std::printf("  seed %d: missed", s);
                        for (const auto& [a, c] : m.missed_pairs) std::printf(" %d-%d", a, c);
                        std::printf("; false");
                        for (const auto& [a, c] : m.false_pairs) std::printf(" %d-%d", a, c);
                        std::printf("; route %.3f, coverage %.1f%%\n", m.median_route_ratio, 100 * m.coverage);
                    }
                }
                std::printf("%-10s %-7s %-16s %8.1f%% %8.1f%% %4zu/%-3zu %8.1f%% %8.3f %7.1f%% %8.3f m\n", preset.c_str(), sensor.c_str(),
                            crowded ? "as generated" : "no people/clutter", 100 * prec / seeds, 100 * rec / seeds, stairs_joined, stairs,
                            100 * cov / seeds, ratio / seeds, 100 * routed / seeds, clearance);
                std::fflush(stdout);
            }
    return 0;
}
