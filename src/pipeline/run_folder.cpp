#include "indoormap/pipeline/run.hpp"

#include "indoormap/io/json_io.hpp"
#include "indoormap/outputs/ifc.hpp"
#include "indoormap/outputs/outputs.hpp"

#include <algorithm>

namespace indoormap::pipeline {

std::vector<std::string> run_files(bool laz) {
    std::vector<std::string> files;
    for (const auto* list : {&outputs::kWallFiles, &outputs::kRoomFiles, &outputs::kNavFiles, &outputs::kExportFiles})
        files.insert(files.end(), list->begin(), list->end());
    if (laz) std::replace(files.begin(), files.end(), std::string("classes.las"), std::string("classes.laz"));
    return files;
}

namespace {

nlohmann::json counts(const ScanSet& scans, const Building& b, const StreamedInput* streamed) {
    std::size_t n_walls = 0;
    for (const auto& fp : b.plans) n_walls += fp.walls.size();
    std::size_t door_links = 0;
    for (const auto& l : b.graph.links) door_links += l.via == "door";
    return {{"points", streamed ? streamed->points : scans.points.size()},
            {"stage_points", scans.points.size()},
            {"scans", scans.scans.size()},
            {"storeys", b.pre.storeys.size()},
            {"walls", n_walls},
            {"rooms", b.rooms.rooms.size()},
            {"doors", b.rooms.doors.size()},
            {"nodes", b.graph.nodes.size()},
            {"links", b.graph.links.size()},
            {"links_through_doors", door_links}};
}

// The files of every input point from a second pass over the input, each chunk labelled as the whole would be.
void write_streamed_points(const std::filesystem::path& dir, const ScanSet& scans, const Building& b, const RunConfig& cfg, bool laz,
                           const StreamedInput& in, Context& ctx) {
    outputs::PointExports out(dir, in.layout, in.points, in.bounds, laz);
    ScanSet chunk_set;  // the chunk with the scans' viewpoints and the trajectory, for its sensor positions
    chunk_set.scans = scans.scans;
    chunk_set.trajectory = scans.trajectory;
    Progress progress(ctx, "labelling every point", in.points);
    in.stream->for_each_chunk(cfg.chunk_points, ctx, [&](PointCloud& chunk) {
        std::swap(chunk_set.points, chunk);
        const std::vector<std::int32_t> room = rooms_of_points(chunk_set, b.rooms);
        out.append(chunk_set.points, outputs::label_points(chunk_set.points, b.pre.storeys, b.graph, &b.rooms, cfg.navigation, room));
        std::swap(chunk_set.points, chunk);
        progress.advance(chunk.size());
    });
    out.commit();
}

void write_exports(const std::filesystem::path& dir, const ScanSet& scans, const Building& b, const RunConfig& cfg, const RunFolderOptions& o,
                   outputs::PointLabels& labels, Context& ctx) {
    std::filesystem::create_directories(dir);
    outputs::write_walls(dir, b.plans);
    if (o.streamed) outputs::write_room_files(dir, scans.points, b.pre.storeys, b.rooms);
    else outputs::write_rooms(dir, scans.points, b.pre.storeys, b.rooms);
    outputs::write_navgraph(dir, b.graph);
    io::write_json(dir / "storeys.json", storeys_to_json(b.pre.storeys));
    labels = outputs::label_points(scans.points, b.pre.storeys, b.graph, &b.rooms, cfg.navigation);
    if (o.streamed) write_streamed_points(dir, scans, b, cfg, o.laz, *o.streamed, ctx);
    else outputs::write_labelled_points(dir, scans.points, labels, o.laz);
    outputs::write_dxf(dir / "building.dxf", b.pre.storeys, b.plans, &b.rooms, &b.graph);
    outputs::write_indoorgml(dir / "building.gml", b.pre.storeys, b.rooms, b.graph);
    // From the files just written, as export-ifc rebuilds it.
    outputs::write_ifc(dir / "building.ifc", outputs::read_bim_input(dir));
}

void write_report(const std::filesystem::path& dir, const ScanSet& scans, const Building& b, const RunConfig& cfg, const std::string& title,
                  const outputs::PointLabels& labels, const nlohmann::json& shown) {
    outputs::ReportInput ri;
    ri.title = title;
    ri.points = &scans.points;
    ri.labels = &labels;
    ri.storeys = &b.pre.storeys;
    ri.plans = &b.plans;
    ri.rooms = &b.rooms;
    ri.graph = &b.graph;
    ri.max_points = cfg.report_points;
    ri.summary = shown;
    // Every file of the folder so far, and the summary written after the report.
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename() != "report.html") ri.files.push_back(e.path().filename().string());
    ri.files.push_back("summary.json");
    std::sort(ri.files.begin(), ri.files.end());
    ri.files.erase(std::unique(ri.files.begin(), ri.files.end()), ri.files.end());
    outputs::write_report_html(dir / "report.html", ri);
}

}  // namespace

nlohmann::json write_run_folder(const std::filesystem::path& dir, const ScanSet& scans, const Building& b, RunConfig& cfg,
                                const RunFolderOptions& options, StageClock& clock) {
    outputs::PointLabels labels;
    write_exports(dir, scans, b, cfg, options, labels, clock.context());
    clock.lap("exports");
    nlohmann::json summary = counts(scans, b, options.streamed);
    // The report shows the summary as computed so far; its own writing time is added below.
    nlohmann::json shown = summary;
    shown["seconds_before_report"] = clock.total();
    write_report(dir, scans, b, cfg, options.title, labels, shown);
    clock.lap("report");
    nlohmann::json stage_json = nlohmann::json::array();
    for (const auto& [stage, seconds] : clock.laps()) stage_json.push_back({{"stage", stage}, {"seconds", seconds}});
    summary["stages"] = stage_json;
    summary["seconds"] = clock.total();
    summary["peak_rss_mb"] = double(peak_rss_bytes()) / (1 << 20);
    summary["config"] = config_to_json(cfg);
    summary["out"] = dir.string();
    io::write_json(dir / "summary.json", summary);
    return summary;
}

}  // namespace indoormap::pipeline
