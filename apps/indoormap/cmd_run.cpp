// indoormap run IN... --out DIR — the whole building: preprocess → storeys → walls → rooms → navigation,
// the stages sharing ids (graph nodes know their room, doors of the rooms stage are portal nodes), then the
// exports (labelled points, DXF, IndoorGML, IFC) and report.html. indoormap config --defaults prints every parameter.
#include "commands.hpp"
#include "run_config.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/outputs/ifc.hpp"
#include "indoormap/outputs/outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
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

struct StageTime {
    std::string stage;
    double seconds = 0;
};

int run_run(const RunOptions& o, const GlobalOptions& g) {
    RunConfig cfg;
    if (!o.config.empty()) apply_config_file(cfg, o.config);
    apply_overrides(cfg, o.sets);
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    std::vector<std::string> files;
    for (const auto* list : {&outputs::kWallFiles, &outputs::kRoomFiles, &outputs::kNavFiles, &outputs::kExportFiles})
        files.insert(files.end(), list->begin(), list->end());
    if (o.laz) std::replace(files.begin(), files.end(), std::string("classes.las"), std::string("classes.laz"));
    prepare_output_dir(dir, o.overwrite, o.in.paths(), files);
    std::vector<StageTime> times;
    auto t0 = std::chrono::steady_clock::now();
    auto lap = [&](const char* stage) {
        const auto t = std::chrono::steady_clock::now();
        times.push_back({stage, std::chrono::duration<double>(t - t0).count()});
        t0 = t;
        ctx->check_cancelled();
    };
    Progress bar(*ctx, "run", 7);
    const ScanSet scans = o.in.read(*ctx);
    lap("read");
    check_cloud_extent(scans);  // before the memory estimate, which a wrongly tall or wide cloud would fail
    if (o.memory_limit_gb > 0) {
        // Peak memory of a run, measured (docs/benchmarks.md): about 90 bytes per point (the scans, the
        // cleaned cloud, labels and the export copies) plus the room volume (16 bytes per voxel of the bounding
        // box: an upper bound, as only the columns rays cross are stored) and a fixed 300 MB. Refuse up front
        // rather than be killed half-way.
        const Bounds b = scans.points.bounds();
        const Eigen::Vector3d ext = b.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(b.max - b.min);
        const double voxels = (ext.x() / cfg.rooms.voxel_m + 3) * (ext.y() / cfg.rooms.voxel_m + 3) * (ext.z() / cfg.rooms.voxel_m + 3);
        const double need_gb = (90.0 * double(scans.points.size()) + 16.0 * voxels + 300e6) / double(1ull << 30);
        if (need_gb > o.memory_limit_gb)
            throw UsageError(fmt::format("--memory-limit {:.1f} GB: this run needs about {:.1f} GB ({} points, a {:.0f} x {:.0f} x {:.0f} m volume at "
                                         "{} m); raise the limit, or coarsen rooms.voxel_m",
                                         o.memory_limit_gb, need_gb, scans.points.size(), ext.x(), ext.y(), ext.z(), cfg.rooms.voxel_m));
        ctx->log().info("memory estimate {:.1f} GB of the {:.1f} GB limit", need_gb, o.memory_limit_gb);
    }
    bar.advance();
    check_params(cfg.preprocess, scans.points.bounds());
    const PreprocessResult pre = preprocess(scans, cfg.preprocess, *ctx);
    if (pre.storeys.empty()) throw InputError(o.in.files.front(), "no storey found (no floor in the points)");
    lap("preprocess");
    bar.advance();
    const auto plans = extract_walls(pre.cloud, pre.storeys, cfg.walls, *ctx, scans.sensor_stations());
    lap("walls");
    bar.advance();
    const RoomSegmentation seg = segment_rooms(scans, pre.storeys, cfg.rooms, *ctx, cfg.rooms_use_walls ? &plans : nullptr);
    lap("rooms");
    bar.advance();
    NavGraph graph = build_navgraph(pre.cloud, pre.storeys, cfg.navigation, *ctx,
                                    cfg.navigation_wall_barriers ? barriers_from_walls(plans, seg) : std::vector<Barrier>{},
                                    cfg.navigation_rays ? &seg : nullptr);
    attach_rooms(graph, seg);
    lap("navigation");
    bar.advance();
    std::filesystem::create_directories(dir);
    outputs::write_walls(dir, plans);
    outputs::write_rooms(dir, scans.points, pre.storeys, seg);
    outputs::write_navgraph(dir, graph);
    io::write_json(dir / "storeys.json", storeys_to_json(pre.storeys));
    const outputs::PointLabels labels = outputs::label_points(scans.points, pre.storeys, graph, &seg, cfg.navigation);
    outputs::write_labelled_points(dir, scans.points, labels, o.laz);
    outputs::write_dxf(dir / "building.dxf", pre.storeys, plans, &seg, &graph);
    outputs::write_indoorgml(dir / "building.gml", pre.storeys, seg, graph);
    // From the files just written, as export-ifc rebuilds it.
    outputs::write_ifc(dir / "building.ifc", outputs::read_bim_input(dir));
    lap("exports");
    bar.advance();

    std::size_t n_walls = 0, n_doors_walls = 0;
    for (const auto& fp : plans) {
        n_walls += fp.walls.size();
        for (const auto& op : fp.openings) n_doors_walls += op.door;
    }
    std::size_t door_links = 0;
    for (const auto& l : graph.links) door_links += l.via == "door";
    nlohmann::json summary{{"points", scans.points.size()},
                           {"scans", scans.scans.size()},
                           {"storeys", pre.storeys.size()},
                           {"walls", n_walls},
                           {"rooms", seg.rooms.size()},
                           {"doors", seg.doors.size()},
                           {"nodes", graph.nodes.size()},
                           {"links", graph.links.size()},
                           {"links_through_doors", door_links}};
    nlohmann::json stage_json = nlohmann::json::array();
    double total = 0;
    for (const auto& t : times) total += t.seconds;
    // The report shows the summary as computed so far; its own writing time is added below.
    nlohmann::json shown = summary;
    shown["seconds_before_report"] = total;
    outputs::ReportInput ri;
    ri.title = o.title.empty() ? std::filesystem::path(o.in.files.front()).parent_path().filename().string() : o.title;
    if (ri.title.empty()) ri.title = "indoormap";
    ri.points = &scans.points;
    ri.labels = &labels;
    ri.storeys = &pre.storeys;
    ri.plans = &plans;
    ri.rooms = &seg;
    ri.graph = &graph;
    ri.max_points = cfg.report_points;
    ri.summary = shown;
    // Every file of the folder so far, and the summary written after the report.
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename() != "report.html") ri.files.push_back(e.path().filename().string());
    ri.files.push_back("summary.json");
    std::sort(ri.files.begin(), ri.files.end());
    ri.files.erase(std::unique(ri.files.begin(), ri.files.end()), ri.files.end());
    outputs::write_report_html(dir / "report.html", ri);
    lap("report");
    bar.advance();
    bar.finish();
    total = 0;
    for (const auto& t : times) {
        total += t.seconds;
        stage_json.push_back({{"stage", t.stage}, {"seconds", t.seconds}});
    }
    summary["stages"] = stage_json;
    summary["seconds"] = total;
    summary["peak_rss_mb"] = double(peak_rss_bytes()) / (1 << 20);
    summary["config"] = config_to_json(cfg);
    summary["out"] = dir.string();
    io::write_json(dir / "summary.json", summary);
    if (o.json) {
        std::printf("%s\n", summary.dump(2).c_str());
        return 0;
    }
    std::string t = fmt::format("{:<12} {:>9}\n", "stage", "seconds");
    for (const auto& s : times) t += fmt::format("{:<12} {:>9.2f}\n", s.stage, s.seconds);
    t += fmt::format("{:<12} {:>9.2f}\n\n", "total", total);
    t += fmt::format("{} points, {} scans, {} storeys, {} walls, {} rooms, {} doors, {} nodes, {} links ({} through doors); peak memory {:.0f} MB\n",
                     scans.points.size(), scans.scans.size(), pre.storeys.size(), n_walls, seg.rooms.size(), seg.doors.size(),
                     graph.nodes.size(), graph.links.size(), door_links, double(peak_rss_bytes()) / (1 << 20));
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
            std::fputs(default_config_text().c_str(), stdout);
            return 0;
        };
    });
}

}  // namespace indoormap::cli
