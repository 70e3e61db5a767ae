// indoormap preprocess IN... --out DIR — storeys, dynamic objects, outliers, voxel grid, MLS.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/pipeline.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct PreOptions {
    ScanInput in;
    std::string out;
    bool overwrite = false, json = false;
    bool no_dynamic = false, no_sor = false, no_voxel = false, no_mls = false, remove_floor_ceiling = false;
    PreprocessParams p;
};

int run_preprocess(PreOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, o.in.paths(), {"cleaned.ply", "storeys.json"});
    o.p.dynamic_objects = !o.no_dynamic;
    o.p.outliers = !o.no_sor;
    o.p.voxel = !o.no_voxel;
    o.p.mls = !o.no_mls;
    o.p.floor_ceiling = o.remove_floor_ceiling;
    const ScanSet scans = o.in.read(*ctx);
    const PreprocessResult r = preprocess(scans, o.p, *ctx);
    std::filesystem::create_directories(dir);
    io::write_cloud(dir / "cleaned.ply", r.cloud);
    io::write_json(dir / "storeys.json", storeys_to_json(r.storeys));
    if (o.json) {
        nlohmann::json j = storeys_to_json(r.storeys);
        j["steps"] = nlohmann::json::array();
        for (const auto& s : r.steps) j["steps"].push_back({{"step", s.step}, {"points_in", s.points_in}, {"points_out", s.points_out}, {"seconds", s.seconds}});
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::string t = fmt::format("{:<18} {:>12} {:>12} {:>9}\n", "step", "points in", "points out", "seconds");
    for (const auto& s : r.steps) t += fmt::format("{:<18} {:>12} {:>12} {:>9.3f}\n", s.step, s.points_in, s.points_out, s.seconds);
    for (const auto& s : r.storeys)
        t += fmt::format("storey {}: floor {:.3f} m, ceiling {:.3f} m, {:.1f} m² of floor\n", s.index, s.floor_z, s.ceiling_z, s.floor_area_m2);
    t += fmt::format("wrote {} and {}\n", (dir / "cleaned.ply").string(), (dir / "storeys.json").string());
    std::fputs(t.c_str(), stdout);
    return 0;
}

}  // namespace

void add_preprocess(CLI::App& app, Runner* run) {
    auto o = std::make_shared<PreOptions>();
    auto* cmd = app.add_subcommand("preprocess", "Storeys, dynamic-object and outlier removal, voxel grid, MLS smoothing");
    o->in.add_to(cmd);
    cmd->add_option("--out", o->out, "Output folder: cleaned.ply, storeys.json")->required();
    cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty --out folder");
    cmd->add_flag("--json", o->json, "Print the step table and storeys as JSON");
    cmd->add_option("--sor-k", o->p.outlier.k, "Outliers: neighbours per point")->capture_default_str();
    cmd->add_option("--sor-alpha", o->p.outlier.alpha, "Outliers: reject mean distances above mean + alpha * std")->capture_default_str();
    cmd->add_option("--voxel", o->p.voxel_grid.leaf_m, "Voxel grid leaf [m]")->capture_default_str();
    cmd->add_option("--mls-radius", o->p.mls_params.radius_m, "MLS neighbourhood radius [m]")->capture_default_str();
    cmd->add_option("--mls-order", o->p.mls_params.order, "MLS polynomial order (1 or 2)")->capture_default_str();
    cmd->add_option("--dynamic-voxel", o->p.dynamic.voxel_m, "Dynamic objects: traversal voxel of the rays [m]")->capture_default_str();
    cmd->add_flag("--no-dynamic", o->no_dynamic, "Keep points seen through by other scans (pedestrians)");
    cmd->add_flag("--no-sor", o->no_sor, "Skip statistical outlier removal");
    cmd->add_flag("--no-voxel", o->no_voxel, "Skip the voxel grid");
    cmd->add_flag("--no-mls", o->no_mls, "Skip MLS smoothing");
    cmd->add_flag("--remove-floor-ceiling", o->remove_floor_ceiling, "Drop floor and ceiling bands of every storey");
    cmd->add_option("--floor-margin", o->p.floor_ceiling_params.floor_margin_m, "Floor band above each floor [m]")->capture_default_str();
    cmd->add_option("--ceiling-margin", o->p.floor_ceiling_params.ceiling_margin_m, "Ceiling band below each ceiling [m]")->capture_default_str();
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_preprocess(*o, g); }; });
}

}  // namespace indoormap::cli
