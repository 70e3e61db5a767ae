// indoormap run IN... --out DIR — the whole building: preprocess → storeys → walls → rooms → navigation,
// the stages sharing ids (graph nodes know their room, doors of the rooms stage are portal nodes), then the
// exports (labelled points, DXF, IndoorGML, IFC) and report.html. indoormap config --defaults prints every parameter.
#include "commands.hpp"
#include "indoormap/pipeline/run.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_stream.hpp"
#include "indoormap/preprocess/storeys.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct RunOptions {
    ScanInput in;
    std::string out, config, title;
    std::vector<std::string> sets;
    bool overwrite = false, json = false, laz = false;
    double memory_limit_gb = 0;
};

// Peak memory of a run, measured (docs/benchmarks.md): about 90 bytes per point the stages hold (the scans, the
// cleaned cloud, labels and the export copies), the room volume (16 bytes per voxel of the bounding box: an upper
// bound, as only the columns rays cross are stored), a fixed 300 MB, and for a sampled input the chunks of the
// second pass (200 bytes per chunk point: the chunk, its labels and the three files' records).
constexpr double kPointBytes = 90, kVoxelBytes = 16, kFixedBytes = 300e6, kChunkBytes = 200;

// The points the stages may hold: input.max_points, fewer when --memory-limit leaves room for fewer.
std::size_t stage_points(const pipeline::RunConfig& cfg, double limit_gb) {
    if (cfg.chunk_points < 1) throw UsageError("input.chunk_points must be at least 1");
    if (cfg.max_points < 1000) throw UsageError(fmt::format("input.max_points must be at least 1000 (got {})", cfg.max_points));
    if (limit_gb <= 0) return cfg.max_points;
    const double room = limit_gb * double(1ull << 30) - kFixedBytes - kChunkBytes * double(cfg.chunk_points);
    return std::clamp<std::size_t>(std::size_t(std::max(0.0, room / kPointBytes)), 1000, cfg.max_points);
}

// Refuse up front rather than be killed half-way.
void check_memory(const ScanSet& scans, const Bounds& b, const pipeline::RunConfig& cfg, double limit_gb, Context& ctx) {
    const Eigen::Vector3d ext = b.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(b.max - b.min);
    const double voxels = (ext.x() / cfg.rooms.voxel_m + 3) * (ext.y() / cfg.rooms.voxel_m + 3) * (ext.z() / cfg.rooms.voxel_m + 3);
    const double need_gb = (kPointBytes * double(scans.points.size()) + kVoxelBytes * voxels + kFixedBytes + kChunkBytes * double(cfg.chunk_points)) /
                           double(1ull << 30);
    if (need_gb > limit_gb)
        throw UsageError(fmt::format("--memory-limit {:.1f} GB: this run needs about {:.1f} GB ({} points, a {:.0f} x {:.0f} x {:.0f} m volume at "
                                     "{} m); raise the limit, or coarsen rooms.voxel_m",
                                     limit_gb, need_gb, scans.points.size(), ext.x(), ext.y(), ext.z(), cfg.rooms.voxel_m));
    ctx.log().info("memory estimate {:.1f} GB of the {:.1f} GB limit", need_gb, limit_gb);
}

int run_run(const RunOptions& o, const GlobalOptions& g) {
    pipeline::RunConfig cfg;
    if (!o.config.empty()) pipeline::apply_config_file(cfg, o.config);
    pipeline::apply_overrides(cfg, o.sets);
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, o.in.paths(), pipeline::run_files(o.laz));
    pipeline::StageClock clock(*ctx);
    Progress bar(*ctx, "run", 7);
    clock.on_lap = [&bar](const std::string&) { bar.advance(); };
    const io::ScanSetStream stream(o.in.paths(), o.in.options());
    const std::size_t max_points = stage_points(cfg, o.memory_limit_gb);
    io::SampledScanSet input = io::read_sample(stream, max_points, cfg.chunk_points, *ctx);
    const ScanSet& scans = input.set;
    clock.lap("read");
    check_cloud_extent(scans);  // before the memory estimate, which a wrongly tall or wide cloud would fail
    const bool sampled = input.points > scans.points.size();
    if (sampled)
        ctx->log().info("{} points: the stages work on an even sample of {} (input.max_points), every point is labelled and exported",
                        input.points, scans.points.size());
    if (o.memory_limit_gb > 0) check_memory(scans, input.bounds, cfg, o.memory_limit_gb, *ctx);
    const pipeline::Building b = pipeline::build(scans, cfg, *ctx, clock);
    pipeline::StreamedInput streamed{&stream, input.points, input.bounds, std::move(input.layout)};
    pipeline::RunFolderOptions fo;
    fo.title = o.title.empty() ? std::filesystem::path(o.in.files.front()).parent_path().filename().string() : o.title;
    if (fo.title.empty()) fo.title = "indoormap";
    fo.laz = o.laz;
    if (sampled) fo.streamed = &streamed;
    const nlohmann::json summary = pipeline::write_run_folder(dir, scans, b, cfg, fo, clock);
    bar.finish();
    if (o.json) {
        std::printf("%s\n", summary.dump(2).c_str());
        return 0;
    }
    std::string t = fmt::format("{:<12} {:>9}\n", "stage", "seconds");
    for (const auto& [stage, seconds] : clock.laps()) t += fmt::format("{:<12} {:>9.2f}\n", stage, seconds);
    t += fmt::format("{:<12} {:>9.2f}\n\n", "total", clock.total());
    t += fmt::format("{} points, {} scans, {} storeys, {} walls, {} rooms, {} doors, {} nodes, {} links ({} through doors); peak memory {:.0f} MB\n",
                     summary["points"].get<std::size_t>(), scans.scans.size(), b.pre.storeys.size(), summary["walls"].get<std::size_t>(), b.rooms.rooms.size(),
                     b.rooms.doors.size(), b.graph.nodes.size(), b.graph.links.size(), summary["links_through_doors"].get<std::size_t>(),
                     double(peak_rss_bytes()) / (1 << 20));
    t += fmt::format("open {} in a browser\n", (dir / "report.html").string());
    std::fputs(t.c_str(), stdout);
    return 0;
}

}  // namespace

void add_run(CLI::App& app, Runner* run) {
    auto o = std::make_shared<RunOptions>();
    auto* cmd = app.add_subcommand("run", "The whole building: preprocess, storeys, walls, rooms, navigation, exports and report.html");
    o->in.add_to(cmd);
    cmd->add_option("--out", o->out, "Output folder (every stage's files, exports, report.html, summary.json)")->required();
    cmd->add_option("--config", o->config, "Parameters of every stage: JSON (// comments allowed) or YAML; see indoormap config --defaults")
        ->check(CLI::ExistingFile);
    cmd->add_option("--set", o->sets, "Override one parameter: section.key=value (repeatable), e.g. --set rooms.door_width_m=0.8");
    cmd->add_option("--title", o->title, "Title of report.html (default: the input folder's name)");
    cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty --out folder");
    cmd->add_flag("--json", o->json, "Print the summary as JSON");
    cmd->add_flag("--laz", o->laz, "Write the labelled points as classes.laz (LAZ-compressed, about a fifth of classes.las)");
    cmd->add_option("--memory-limit", o->memory_limit_gb, "Refuse (before the heavy stages) when the run would need more memory [GB]")
        ->check(CLI::NonNegativeNumber);
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_run(*o, g); }; });

    auto* cc = app.add_subcommand("config", "Print the configuration file of indoormap run");
    auto defaults = std::make_shared<bool>(false);
    cc->add_flag("--defaults", *defaults, "Every parameter with its default and a comment")->required();
    cc->callback([run] {
        *run = [](const GlobalOptions&) {
            std::fputs(pipeline::default_config_text().c_str(), stdout);
            return 0;
        };
    });
}

}  // namespace indoormap::cli
