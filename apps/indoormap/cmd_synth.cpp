// indoormap synth --preset P --sensor S --seed N --out DIR — a synthetic building, scanned, with its truth.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/report/plan_canvas.hpp"
#include "indoormap/synth/dataset.hpp"
#include "indoormap/synth/plan.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

namespace indoormap::cli {

namespace {

struct SynthOptions {
    std::string preset = "apartment", sensor = "tls", out;
    std::uint64_t seed = 1;
    std::size_t points = 300'000;
    double rotation_deg = -1;
    bool overwrite = false;
    bool no_render = false;
    synth::PlanParams plan;  ///< --plan: a storey from an occupancy image instead of a preset
};

// The plan's extent: its walls, or its rooms where it has no walls (a plan given as an image).
std::pair<Eigen::Vector2d, Eigen::Vector2d> plan_bounds(const synth::Building& b) {
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& w : b.walls) {
        lo = lo.cwiseMin(w.a).cwiseMin(w.b);
        hi = hi.cwiseMax(w.a).cwiseMax(w.b);
    }
    if (b.walls.empty())
        for (const auto& r : b.rooms)
            for (const auto& p : r.polygon) {
                lo = lo.cwiseMin(p);
                hi = hi.cwiseMax(p);
            }
    return {lo - Eigen::Vector2d(1, 1), hi + Eigen::Vector2d(1, 1)};
}

void render(const synth::Building& b, const synth::Simulation& sim, const std::filesystem::path& dir) {
    for (const auto& st : b.storeys) {
        const auto [lo, hi] = plan_bounds(b);
        report::PlanCanvas canvas(lo, hi, b.walls.empty() ? 20 : 40, fmt::format("{} seed {} - storey {} (floor {:.2f} m) - points 1.0-2.0 m above the floor",
                                                          b.preset, b.seed, st.index, st.floor_z));
        for (const auto& r : b.rooms) {
            if (std::find(r.storeys.begin(), r.storeys.end(), st.index) == r.storeys.end()) continue;
            canvas.polygon(r.polygon, report::palette(r.id, 0.25), report::palette(r.id, 0.0), 0.0);
        }
        PointCloud slice;
        for (const auto& sc : sim.scans) slice.append(sc.cloud);
        canvas.points(slice, st.floor_z + 1.0, st.floor_z + 2.0);
        for (const auto& w : b.walls)
            if (w.storey == st.index) canvas.polyline({w.a, w.b}, {0.1, 0.1, 0.8, 0.35}, std::max(1.0, w.thickness * 40));
        for (const auto& d : b.doors)
            if (d.storey == st.index) canvas.circle(d.centre, 5, d.open ? report::Colour{0, 0.6, 0, 1} : report::Colour{0.85, 0, 0, 1});
        for (const auto& r : b.rooms)
            if (std::find(r.storeys.begin(), r.storeys.end(), st.index) != r.storeys.end()) {
                Eigen::Vector2d c(0, 0);
                for (const auto& p : r.polygon) c += p;
                canvas.text(c / double(r.polygon.size()), std::to_string(r.id), 14, {0, 0, 0, 1});
            }
        canvas.write_png(dir / fmt::format("plan_{}.png", st.index));
    }
}

int run_synth(const SynthOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, {}, {});
    synth::GeneratorParams gp;
    gp.preset = o.preset;
    gp.seed = o.seed;
    gp.rotation_deg = o.rotation_deg;
    synth::ScanParams sp;
    sp.sensor = o.sensor;
    sp.points = o.points;
    sp.seed = o.seed;
    synth::Building b = o.plan.plan.empty() ? synth::generate_building(gp) : synth::building_from_plan(o.plan);
    b.seed = o.seed;
    const synth::Simulation sim = synth::simulate_scans(b, sp, *ctx);
    std::filesystem::create_directories(dir);
    const auto files = synth::write_dataset(dir, b, sp, sim);
    if (!o.no_render) render(b, sim, dir);
    std::size_t points = 0;
    for (const auto& s : sim.scans) points += s.cloud.size();
    std::printf("%s: %zu storeys, %zu rooms, %zu walls, %zu doors; %s: %zu scans, %zu points -> %s\n", b.preset.c_str(),
                b.storeys.size(), b.rooms.size(), b.walls.size(), b.doors.size(), o.sensor.c_str(), files.size(), points,
                dir.string().c_str());
    return 0;
}

}  // namespace

void add_synth(CLI::App& app, Runner* run) {
    auto o = std::make_shared<SynthOptions>();
    auto* cmd = app.add_subcommand("synth", "Generate a synthetic building, simulate a scan of it, write the truth");
    cmd->add_option("--preset", o->preset, "apartment, office, house, hall, nonmanhattan, large")
        ->check(CLI::IsMember(synth::preset_names()))
        ->capture_default_str();
    cmd->add_option("--sensor", o->sensor, "tls, mobile, tablet")->check(CLI::IsMember(synth::sensor_names()))->capture_default_str();
    cmd->add_option("--seed", o->seed, "Varies the building and the scan; same seed, same bytes")->capture_default_str();
    cmd->add_option("--points", o->points, "Approximate total number of points")->check(CLI::Range(1000ul, 200'000'000ul))->capture_default_str();
    cmd->add_option("--rotation", o->rotation_deg, "Plan rotation [deg]; default: random from the seed")->check(CLI::Range(0.0, 360.0));
    cmd->add_option("--plan", o->plan.plan, "A storey from a 2D occupancy image (PNG; grey > 250 is free floor, darker is wall) instead of a preset")
        ->check(CLI::ExistingFile);
    cmd->add_option("--plan-truth", o->plan.truth, "--plan's rooms: the plan with strokes across the doorways (rooms: free components over 100 pixels)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--furniture", o->plan.furniture, "--plan furnished: pixels occupied here and free in the plan are low columns")
        ->check(CLI::ExistingFile);
    cmd->add_option("--resolution", o->plan.resolution_m, "--plan's pixel size [m]")->check(CLI::PositiveNumber)->capture_default_str();
    cmd->add_option("--storey-height", o->plan.storey_height_m, "--plan's floor-to-ceiling height [m]")->check(CLI::Range(0.6, 50.0))->capture_default_str();
    cmd->add_option("--lintel", o->plan.lintel_m, "--plan: a lintel over each door of --plan-truth from this height to the ceiling [m]; 0 = open doorways")
        ->check(CLI::NonNegativeNumber)->capture_default_str();
    cmd->add_option("--out", o->out, "Output folder (created; must be empty unless --overwrite)")->required();
    cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty --out folder");
    cmd->add_flag("--no-render", o->no_render, "Skip the plan_<storey>.png pictures");
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_synth(*o, g); }; });
}

}  // namespace indoormap::cli
