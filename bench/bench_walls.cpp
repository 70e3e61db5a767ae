// Wall extraction quality and time on synth scenes: presets x sensors x seeds, as the walls command runs
// (dynamic objects + 5 cm voxel grid, then walls). Prints one row per preset and sensor (mean over seeds):
// wall completeness, correctness and RMS, endpoint precision/recall, and the room faces the walls close
// (matched one to one with the truth rooms of their storey, a space over two storeys counting once on each, by seed 001's 85 % rule, against all truth rooms).
//   build/bin/bench_walls [--seeds N] [--points N] [--preset NAME] [--sensor NAME] [--per-seed]
//                         [--cluster-distance M] [--thick-wall M] [--max-doorway M]   (WallParams otherwise the defaults)
#include "indoormap/eval/rooms_eval.hpp"
#include "indoormap/eval/walls_eval.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/synth/dataset.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

using namespace indoormap;

int main(int argc, char** argv) {
    int seeds = 3;
    std::size_t points = 300000;
    std::string only_preset, only_sensor;
    bool per_seed = false;
    WallParams wp;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--points") && i + 1 < argc) points = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--preset") && i + 1 < argc) only_preset = argv[++i];
        else if (!std::strcmp(argv[i], "--sensor") && i + 1 < argc) only_sensor = argv[++i];
        else if (!std::strcmp(argv[i], "--per-seed")) per_seed = true;
        else if (!std::strcmp(argv[i], "--cluster-distance") && i + 1 < argc) wp.cluster_distance_m = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--thick-wall") && i + 1 < argc) wp.thick_wall_m = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--max-doorway") && i + 1 < argc) wp.max_doorway_m = std::stod(argv[++i]);
        else if (!std::strcmp(argv[i], "--min-length") && i + 1 < argc) wp.min_length_m = std::stod(argv[++i]);
    }
    Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    std::printf("%-13s %-7s %6s %8s %8s %8s %8s %15s %15s %13s %8s\n", "preset", "sensor", "walls", "found", "compl.", "corr.", "RMS [m]",
                "end P/R 10cm", "end P/R 20cm", "faces P/R", "time [s]");
    for (const char* preset : {"apartment", "office", "nonmanhattan", "hall", "house"})
        for (const char* sensor : {"tls", "mobile", "tablet"}) {
            if ((!only_preset.empty() && only_preset != preset) || (!only_sensor.empty() && only_sensor != sensor)) continue;
            double c = 0, k = 0, r = 0, t = 0, nt = 0, nf = 0, ep10 = 0, er10 = 0, ep20 = 0, er20 = 0, fm = 0, ff = 0, ft = 0;
            for (int s = 1; s <= seeds; ++s) {
                const synth::Building b = synth::generate_building({preset, std::uint64_t(s), -1});
                const synth::ScanParams sp{sensor, points, std::uint64_t(s)};
                const synth::Simulation sim = synth::simulate_scans(b, sp, ctx);
                const ScanSet set = synth::to_scan_set(sim);
                const auto t0 = std::chrono::steady_clock::now();
                PreprocessParams pp;
                pp.outliers = pp.mls = false;
                const auto pre = preprocess(set, pp, ctx);
                const auto plans = extract_walls(pre.cloud, pre.storeys, wp, ctx, set.sensor_stations());
                t += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                std::vector<WallSegment> found;
                for (const auto& fp : plans) found.insert(found.end(), fp.walls.begin(), fp.walls.end());
                std::vector<TruthWall> truth;
                for (const auto& w : b.walls) truth.push_back({w.id, w.storey, w.a, w.b, w.thickness});
                const auto m = evaluate_walls(found, truth);
                c += m.completeness;
                k += m.correctness;
                r += m.rms_m;
                nt += double(m.truth);
                nf += double(m.found);
                ep10 += m.endpoints[1].precision, er10 += m.endpoints[1].recall;
                ep20 += m.endpoints[2].precision, er20 += m.endpoints[2].recall;
                std::vector<Footprint> faces, rooms;
                for (const auto& fp : plans)
                    for (const auto& f : fp.faces) {
                        faces.push_back({int(faces.size()) + 1, fp.storey, {{f.ring}}});
                        for (const auto& h : f.holes) faces.back().polygons[0].push_back(h);
                    }
                for (const auto& room : b.rooms)
                    for (int st : room.storeys) {
                        Footprint f{room.id * 100 + st, st, {{room.polygon}}};  // a room per storey: faces are per storey
                        for (const auto& h : room.holes) f.polygons[0].push_back(h);
                        rooms.push_back(f);
                    }
                const RoomMetrics rm = evaluate_rooms(faces, rooms);
                fm += double(rm.matched), ff += double(rm.found), ft += double(rm.truth);
                if (per_seed)
                    std::printf("  seed %-3d walls %zu/%zu compl. %.1f%% corr. %.1f%%, faces %zu matched of %zu found, %zu truth rooms\n", s,
                                m.found, m.truth, 100 * m.completeness, 100 * m.correctness, rm.matched, rm.found, rm.truth);
            }
            std::printf("%-13s %-7s %6.1f %8.1f %7.1f%% %7.1f%% %8.4f %6.1f/%5.1f%% %6.1f/%5.1f%% %6.1f/%5.1f%% %8.3f\n", preset, sensor, nt / seeds,
                        nf / seeds, 100 * c / seeds, 100 * k / seeds, r / seeds, 100 * ep10 / seeds, 100 * er10 / seeds,
                        100 * ep20 / seeds, 100 * er20 / seeds, ff > 0 ? 100 * fm / ff : 0.0, 100 * fm / ft, t / seeds);
            std::fflush(stdout);
        }
    return 0;
}
