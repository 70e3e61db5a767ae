// Dynamic-object removal on synth scenes with pedestrians: presets x sensors x seeds. Prints, per preset and
// sensor, the share of pedestrian points removed and of wall and furniture (furniture, clutter, lamps)
// points removed (summed over seeds), and time.
//   build/bin/bench_dynamic [--seeds N] [--first-seed K] [--points N] [--preset P] [--sensor S]
//                           [--voxel V] [--same-time S] [--crossings N] [--share F]
//                           [--object-share F] [--object-link M] [--verbose]
#include "indoormap/preprocess/dynamic_objects.hpp"
#include "indoormap/synth/dataset.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

using namespace indoormap;

int main(int argc, char** argv) {
    int seeds = 3, first_seed = 1;
    std::size_t points = 300000;
    std::vector<std::string> presets{"apartment", "office", "house"}, sensors{"tls", "mobile", "tablet"};
    DynamicParams dp;
    bool verbose = false;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--first-seed") && i + 1 < argc) first_seed = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--points") && i + 1 < argc) points = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--preset") && i + 1 < argc) presets = {argv[++i]};
        else if (!std::strcmp(argv[i], "--sensor") && i + 1 < argc) sensors = {argv[++i]};
        else if (!std::strcmp(argv[i], "--same-time") && i + 1 < argc) dp.same_time_s = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--share") && i + 1 < argc) dp.min_crossed_share = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--crossings") && i + 1 < argc) dp.min_crossings = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--voxel") && i + 1 < argc) dp.voxel_m = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--object-share") && i + 1 < argc) dp.object_share = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--object-link") && i + 1 < argc) dp.object_link_m = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--verbose")) verbose = true;
        else {
            std::fprintf(stderr, "unknown argument %s\n", argv[i]);
            return 2;
        }
    }
    Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    std::printf("%-10s %-7s %10s %10s %10s %10s %10s %10s %9s\n", "preset", "sensor", "pedestr.", "removed", "walls", "removed",
                "furniture", "removed", "time [s]");
    for (const auto& preset : presets)
        for (const auto& sensor : sensors) {
            std::size_t ped = 0, ped_removed = 0, wall = 0, wall_removed = 0, other = 0, other_removed = 0;
            double t = 0;
            for (int s = first_seed; s < first_seed + seeds; ++s) {
                const synth::Building b = synth::generate_building({preset, std::uint64_t(s), -1});
                const synth::ScanParams sp{sensor, points, std::uint64_t(s)};
                const ScanSet set = synth::to_scan_set(synth::simulate_scans(b, sp, ctx));
                const auto t0 = std::chrono::steady_clock::now();
                const auto keep = dynamic_object_mask(set, dp, ctx);
                t += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                // Per pedestrian (--verbose; its points grouped by 2 m cells): its points and how many were removed.
                std::map<std::pair<int, int>, std::pair<std::size_t, std::size_t>> per_box;
                for (std::size_t i = 0; i < set.points.size(); ++i) {
                    const auto l = synth::Label(set.points.classification[i]);
                    if (verbose && l == synth::Label::Pedestrian) {
                        const Eigen::Vector3d q = set.points.world(i);
                        auto& c = per_box[{int(std::floor(q.x() / 2)), int(std::floor(q.y() / 2))}];
                        ++c.first;
                        c.second += !keep[i];
                    }
                    ped += l == synth::Label::Pedestrian;
                    ped_removed += l == synth::Label::Pedestrian && !keep[i];
                    wall += l == synth::Label::Wall;
                    wall_removed += l == synth::Label::Wall && !keep[i];
                    const bool furniture = l == synth::Label::Furniture || l == synth::Label::Clutter || l == synth::Label::Lamp;
                    other += furniture;
                    other_removed += furniture && !keep[i];
                }
                if (verbose) {
                    std::printf("  seed %d pedestrians (points removed/points):", s);
                    for (const auto& [id, c] : per_box) std::printf(" %zu/%zu", c.second, c.first);
                    std::printf("\n");
                }
            }
            std::printf("%-10s %-7s %10zu %9.1f%% %10zu %9.2f%% %10zu %9.2f%% %9.3f\n", preset.c_str(), sensor.c_str(), ped,
                        100.0 * double(ped_removed) / double(std::max<std::size_t>(1, ped)), wall,
                        100.0 * double(wall_removed) / double(std::max<std::size_t>(1, wall)), other,
                        100.0 * double(other_removed) / double(std::max<std::size_t>(1, other)), t / seeds);
            std::fflush(stdout);
        }
    return 0;
}
