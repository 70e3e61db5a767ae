// indoormap walls IN... --out DIR — wall segments, room faces and openings per storey (seed 000 §4.2).
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/report/plan_canvas.hpp"
#include "indoormap/walls/walls.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct WallOptions {
    ScanInput in;
    std::string out;
    bool overwrite = false, raw = false, sor = false;
    WallParams p;
};

nlohmann::json xy(const Eigen::Vector2d& v) { return {std::round(v.x() * 1e4) / 1e4, std::round(v.y() * 1e4) / 1e4}; }

void write_outputs(const std::filesystem::path& dir, const std::vector<FloorPlan>& plans) {
    nlohmann::json walls = nlohmann::json::array(), faces = nlohmann::json::array(), ops = nlohmann::json::array();
    for (const auto& fp : plans) {
        for (const auto& w : fp.walls) {
            nlohmann::json props{{"id", w.id},           {"storey", w.storey},     {"length_m", w.length()},
                                 {"faces", w.faces},     {"z_min", w.z_min},       {"z_max", w.z_max},
                                 {"inliers", w.inliers}, {"rms_m", w.rms_m},       {"coverage", w.coverage}};
            props["thickness_m"] = w.faces == 2 ? nlohmann::json(w.thickness_m) : nlohmann::json(nullptr);
            walls.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", {xy(w.a), xy(w.b)}}}, props));
        }
        int fid = 1;
        for (const auto& f : fp.faces) {
            nlohmann::json ring = nlohmann::json::array();
            double area = 0;
            for (std::size_t i = 0; i < f.size(); ++i) {
                ring.push_back(xy(f[i]));
                const auto& q = f[(i + 1) % f.size()];
                area += f[i].x() * q.y() - f[i].y() * q.x();
            }
            ring.push_back(xy(f.front()));
            faces.push_back(io::geojson_feature({{"type", "Polygon"}, {"coordinates", {ring}}},
                                                {{"id", fid++}, {"storey", fp.storey}, {"area_m2", std::abs(area) / 2}}));
        }
        for (const auto& o : fp.openings) {
            const auto& w = fp.walls[std::size_t(o.wall - 1)];
            const Eigen::Vector2d d = (w.b - w.a).normalized();
            ops.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", {xy(w.a + d * o.s0), xy(w.a + d * o.s1)}}},
                                              {{"wall", o.wall}, {"storey", fp.storey}, {"kind", o.door ? "door" : "window"},
                                               {"width_m", o.s1 - o.s0}}));
        }
        // Picture: slice points in grey, walls in colour with ids, openings, a scale bar.
        Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
        const Bounds b = fp.slice.bounds();
        if (b.empty()) continue;
        lo = b.min.head<2>() - Eigen::Vector2d(0.5, 0.5);
        hi = b.max.head<2>() + Eigen::Vector2d(0.5, 0.5);
        report::PlanCanvas canvas(lo, hi, 50, fmt::format("storey {} - floor {:.2f} m - {} walls, {} room faces - slice {:.1f}-{:.1f} m",
                                                           fp.storey, fp.floor_z, fp.walls.size(), fp.faces.size(),
                                                           fp.walls.empty() ? 0.0 : fp.walls[0].z_min - fp.floor_z,
                                                           fp.walls.empty() ? 0.0 : fp.walls[0].z_max - fp.floor_z));
        for (std::size_t i = 0; i < fp.faces.size(); ++i) canvas.polygon(fp.faces[i], report::palette(int(i) + 1, 0.15), {0, 0, 0, 0}, 0);
        canvas.points(fp.slice);
        for (const auto& w : fp.walls) {
            canvas.polyline({w.a, w.b}, report::palette(w.id), 3);
            canvas.text((w.a + w.b) / 2, std::to_string(w.id), 11, {0, 0, 0, 1});
        }
        for (const auto& o : fp.openings) {
            const auto& w = fp.walls[std::size_t(o.wall - 1)];
            const Eigen::Vector2d d = (w.b - w.a).normalized();
            canvas.polyline({w.a + d * o.s0, w.a + d * o.s1}, o.door ? report::Colour{0, 0.7, 0, 1} : report::Colour{0, 0.6, 1, 1}, 6);
        }
        canvas.write_png(dir / fmt::format("floorplan_{}.png", fp.storey));
        if (fp.storey == plans.front().storey) {
            canvas.write_png(dir / "floorplan.png");
            canvas.write_svg(dir / "floorplan.svg");
        }
    }
    io::write_json(dir / "walls.geojson", io::geojson_collection(walls, "walls"));
    io::write_json(dir / "rooms_from_walls.geojson", io::geojson_collection(faces, "rooms_from_walls"));
    io::write_json(dir / "openings.geojson", io::geojson_collection(ops, "openings"));
}

int run_walls(WallOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, o.in.paths(), {"walls.geojson", "rooms_from_walls.geojson", "openings.geojson", "floorplan.png", "floorplan.svg"});
    const ScanSet scans = o.in.read(*ctx);
    // Dynamic objects and the voxel grid by default; statistical outlier removal only on request, because on
    // static scans it takes the sparse far walls for outliers (RANSAC and clipping ignore isolated points
    // anyway); MLS would only cost time before a least-squares fit.
    PreprocessParams pp;
    pp.outliers = o.sor;
    pp.mls = false;
    if (o.raw) pp.dynamic_objects = pp.outliers = pp.voxel = false;
    const PreprocessResult pre = preprocess(scans, pp, *ctx);
    if (pre.storeys.empty()) throw InputError(o.in.files.front(), "no storey found (no floor in the points)");
    const auto plans = extract_walls(pre.cloud, pre.storeys, o.p, *ctx);
    std::filesystem::create_directories(dir);
    write_outputs(dir, plans);
    std::string t;
    for (const auto& fp : plans) {
        std::size_t doors = 0;
        for (const auto& op : fp.openings) doors += op.door;
        t += fmt::format("storey {} (floor {:.2f} m): {} walls, {} room faces, {} openings ({} doors)\n", fp.storey, fp.floor_z,
                         fp.walls.size(), fp.faces.size(), fp.openings.size(), doors);
    }
    t += fmt::format("wrote walls.geojson, rooms_from_walls.geojson, openings.geojson, floorplan.svg/png in {}\n", dir.string());
    std::fputs(t.c_str(), stdout);
    return 0;
}

}  // namespace

void add_walls(CLI::App& app, Runner* run) {
    auto o = std::make_shared<WallOptions>();
    auto* cmd = app.add_subcommand("walls", "Wall segments, room faces and openings per storey");
    o->in.add_to(cmd);
    cmd->add_option("--out", o->out, "Output folder")->required();
    cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty --out folder");
    cmd->add_flag("--raw", o->raw, "Skip preprocessing (the input is already cleaned)");
    cmd->add_flag("--sor", o->sor, "Run statistical outlier removal first (seed 000's chain; noisy tablet data)");
    cmd->add_option("--slice-from", o->p.slice_from_m, "Slice bottom above the floor [m]")->capture_default_str();
    cmd->add_option("--slice-to", o->p.slice_to_m, "Slice top above the floor [m]")->capture_default_str();
    cmd->add_option("--inlier", o->p.inlier_m, "RANSAC inlier distance [m]")->capture_default_str();
    cmd->add_option("--iterations", o->p.ransac_iterations, "RANSAC hypotheses per line")->capture_default_str();
    cmd->add_option("--min-inliers", o->p.min_inliers, "RANSAC stops below this many inliers")->capture_default_str();
    cmd->add_option("--max-gap", o->p.max_gap_m, "Gaps bridged when clipping [m]")->capture_default_str();
    cmd->add_option("--min-length", o->p.min_length_m, "Shorter segments are dropped [m]")->capture_default_str();
    cmd->add_option("--cluster-angle", o->p.cluster_angle_deg, "Segments within this angle [deg] ...")->capture_default_str();
    cmd->add_option("--cluster-distance", o->p.cluster_distance_m, "... and distance [m] are one wall")->capture_default_str();
    cmd->add_option("--snap", o->p.snap_m, "Ends are extended or trimmed to junctions within this distance [m]")->capture_default_str();
    cmd->add_option("--seed", o->p.seed, "RANSAC seed")->capture_default_str();
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_walls(*o, g); }; });
}

}  // namespace indoormap::cli
