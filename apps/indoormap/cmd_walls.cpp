// indoormap walls IN... --out DIR — wall segments, room faces and openings per storey (seed 000 §4.2).
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/outputs/outputs.hpp"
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

int run_walls(WallOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, o.in.paths(), outputs::kWallFiles);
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
    const auto plans = extract_walls(pre.cloud, pre.storeys, o.p, *ctx, scans.sensor_stations());
    std::filesystem::create_directories(dir);
    outputs::write_walls(dir, plans);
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
    cmd->add_option("--min-length", o->p.min_length_m, "Shorter walls are dropped; stretches of half of it are kept as fragments of longer walls [m]")->capture_default_str();
    cmd->add_option("--cluster-angle", o->p.cluster_angle_deg, "Segments within this angle [deg] ...")->capture_default_str();
    cmd->add_option("--cluster-distance", o->p.cluster_distance_m, "... and distance [m] are one wall")->capture_default_str();
    cmd->add_option("--thick-wall", o->p.thick_wall_m,
                    "Faces side by side up to this far apart are the two faces of one thick wall where no floor is seen between them [m]")
        ->capture_default_str();
    cmd->add_option("--collinear", o->p.collinear_m, "Pieces of one face continue each other: the shorter's ends this close to the longer's line [m]")
        ->capture_default_str();
    cmd->add_option("--bend", o->p.bend_m, "A run bending away from its line by this much ... [m]")->capture_default_str();
    cmd->add_option("--min-bend", o->p.min_bend_deg, "... and turning by at least this angle is two facets [deg]")->capture_default_str();
    cmd->add_option("--min-lean", o->p.min_lean_deg, "Walls leaning less than this from vertical are vertical [deg]")->capture_default_str();
    cmd->add_option("--max-lean", o->p.max_lean_deg, "Steeper leans are sloped ceilings met by the slice, not walls (dropped) [deg]")
        ->capture_default_str();
    cmd->add_option("--max-beside", o->p.max_beside_share,
                    "A wall's emptier side (0.1-0.3 m off its faces) holds at most this share of its faces' points per area; "
                    "stairs and shelves fill both sides")
        ->capture_default_str();
    cmd->add_option("--snap", o->p.snap_m, "Ends are extended or trimmed to junctions within this distance [m]")->capture_default_str();
    cmd->add_option("--extend", o->p.extend_m,
                    "... and extended this far onto a wall they point at where the wall is seen on the way "
                    "(sill, lintel, a stub beyond an opening); two ends that stop short of each other meet within it plus --snap [m]")
        ->capture_default_str();
    cmd->add_option("--max-door", o->p.max_door_m,
                    "An end this short of a corner (where the wall it points at meets a third wall) runs on to it whatever is "
                    "seen on the way: a door beside the corner whose lintel went unseen [m]")
        ->capture_default_str();
    cmd->add_option("--max-doorway", o->p.max_doorway_m,
                    "A free wall end this short of a wall ahead, or of another free end in line, is a doorway's jamb: the wall runs "
                    "on with a door opening where that parts two spaces that each hold a station (scan position, walk pose) and room to "
                    "stand; not at a corridor's mouth; no stations: none closes; 0 = off [m]")
        ->capture_default_str();
    cmd->add_option("--seed", o->p.seed, "RANSAC seed")->capture_default_str();
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_walls(*o, g); }; });
}

}  // namespace indoormap::cli
