// indoormap compare REFERENCE CLOUD --out DIR — cloud-to-cloud distances of CLOUD to REFERENCE.
#include "commands.hpp"

#include "indoormap/eval/cloud_compare.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/report/plan_canvas.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct CompareOptions {
    std::string reference, cloud, out;
    bool overwrite = false, drop_invalid = false;
    CompareParams p;
    double max_m = 0.3;
};

int run_compare(const CompareOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, {o.reference, o.cloud}, {"compared.ply", "c2c_summary.json", "c2c_histogram.png", "c2c_top.png"});
    io::ReadOptions ro;
    ro.drop_invalid = o.drop_invalid;
    const PointCloud ref = io::read_cloud(o.reference, ro).cloud;
    PointCloud cloud = io::read_cloud(o.cloud, ro).cloud;
    const auto d = cloud_to_cloud(ref, cloud, o.p, *ctx);
    const DistanceSummary s = summarise(d);
    std::filesystem::create_directories(dir);
    auto& field = cloud.add_field("c2c_m", ScalarType::Float32);
    std::copy(d.begin(), d.end(), field.values.begin());
    io::write_cloud(dir / "compared.ply", cloud);
    const nlohmann::json j{{"points", s.points}, {"mean_m", s.mean}, {"median_m", s.median}, {"rms_m", s.rms},
                           {"p95_m", s.p95},     {"max_m", s.max},   {"share_within_5cm", s.within_5cm},
                           {"local_plane", o.p.local_plane}};
    io::write_json(dir / "c2c_summary.json", j);
    const std::size_t bins = 60;
    std::vector<std::size_t> h(bins, 0);
    for (float x : d) ++h[std::min(bins - 1, std::size_t(double(x) / o.max_m * double(bins)))];
    report::write_histogram_png(dir / "c2c_histogram.png", h, 0, o.max_m,
                                fmt::format("cloud-to-cloud distance of {} points (last bin: >= {} m)", s.points, o.max_m), "m");
    const Bounds b = cloud.bounds();
    report::PlanCanvas canvas(b.min.head<2>(), b.max.head<2>(), 50,
                              fmt::format("c2c distance, blue 0 m -> red {} m; median {:.3f} m, 95 % {:.3f} m", o.max_m, s.median, s.p95));
    canvas.coloured_points(cloud, d, 0, o.max_m);
    canvas.write_png(dir / "c2c_top.png");
    std::printf("points %zu  mean %.4f m  median %.4f m  RMS %.4f m  95%% %.4f m  within 5 cm %.1f%%\n", s.points, s.mean, s.median,
                s.rms, s.p95, 100 * s.within_5cm);
    return 0;
}

}  // namespace

void add_compare(CLI::App& app, Runner* run) {
    auto o = std::make_shared<CompareOptions>();
    auto* cmd = app.add_subcommand("compare", "Cloud-to-cloud distances of CLOUD to REFERENCE (judging a scan against a reference)");
    cmd->add_option("reference", o->reference, "Reference point cloud (e.g. TLS)")->required();
    cmd->add_option("cloud", o->cloud, "Point cloud to judge (e.g. tablet)")->required();
    cmd->add_option("--out", o->out, "Output folder: compared.ply (c2c_m), c2c_summary.json, c2c_histogram.png, c2c_top.png")->required();
    cmd->add_flag("--local-plane", o->p.local_plane, "Distance to a plane fitted to the k nearest reference points");
    cmd->add_option("-k", o->p.k, "Neighbours of the local plane")->capture_default_str();
    cmd->add_option("--max", o->max_m, "Upper end of the colour scale and histogram [m]")->capture_default_str();
    cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty --out folder");
    cmd->add_flag("--drop-invalid", o->drop_invalid, "Skip points with NaN/Inf coordinates");
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_compare(*o, g); }; });
}

}  // namespace indoormap::cli
