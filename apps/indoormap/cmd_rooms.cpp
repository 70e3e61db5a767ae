// indoormap rooms IN... --out DIR — 3D room segmentation (seed 001).
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/outputs/outputs.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct RoomOptions {
    ScanInput in;
    std::string out;
    bool overwrite = false, use_walls = true;
    RoomParams p;
};

int run_rooms(const RoomOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, o.in.paths(), outputs::kRoomFiles);
    const ScanSet scans = o.in.read(*ctx);
    const auto storeys = detect_storeys(scans, {}, *ctx);
    std::vector<FloorPlan> plans;
    if (o.use_walls) {
        // As indoormap run does: walls on the cleaned cloud (dynamic objects, voxel grid).
        PreprocessParams pp;
        pp.outliers = pp.mls = false;
        plans = extract_walls(preprocess(scans, pp, *ctx).cloud, storeys, WallParams{}, *ctx, scans.sensor_stations());
    }
    const RoomSegmentation seg = segment_rooms(scans, storeys, o.p, *ctx, o.use_walls ? &plans : nullptr);
    std::filesystem::create_directories(dir);
    outputs::write_rooms(dir, scans.points, storeys, seg);
    std::printf("%zu rooms, %zu doors (%zu spheres, %zu seeds); occupancy %.2f s, EDT %.2f s, packing %.2f s, growth %.2f s\n",
                seg.rooms.size(), seg.doors.size(), seg.spheres, seg.seeds, seg.times.occupancy, seg.times.edt, seg.times.packing,
                seg.times.growth);
    const RoomVolume& V = seg.volume;
    std::printf("voxel %g m: %zu of %zu voxels of the bounding box stored\n", V.voxel, V.label.size(),
                std::size_t(V.nx) * std::size_t(V.ny) * std::size_t(V.nz));
    for (const auto& r : seg.rooms)
        std::printf("room %2d: %6.1f m³, %5.1f m² floor, z %.2f..%.2f\n", r.id, r.volume_m3, r.floor_area_m2, r.z_min, r.z_max);
    return 0;
}

}  // namespace

void add_rooms(CLI::App& app, Runner* run) {
    auto o = std::make_shared<RoomOptions>();
    auto* cmd = app.add_subcommand("rooms", "3D room segmentation: occupancy, distance transform, sphere packing, growth");
    o->in.add_to(cmd);
    cmd->add_option("--out", o->out, "Output folder")->required();
    cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty --out folder");
    cmd->add_option("--voxel", o->p.voxel_m, "Voxel size [m]")->capture_default_str();
    cmd->add_option("--door-width", o->p.door_width_m, "Door width: spheres start half of it from obstacles [m]")->capture_default_str();
    cmd->add_option("--max-door-width", o->p.max_door_width_m, "Rooms are also split at passages up to this width; with the walls and a wider --door-width, rooms a seed at this width spans are joined [m]")->capture_default_str();
    cmd->add_option("--wall-door-max", o->p.wall_door_max_m, "With the walls: door openings up to this width, closed, cut rooms in two (0 = off) [m]")
        ->capture_default_str();
    cmd->add_option("--wall-wide-door-max", o->p.wall_wide_door_max_m,
                    "... and wider ones up to this width where they span no corridor and the space widens past them (a room's mouth onto a corridor) [m]")
        ->capture_default_str();
    cmd->add_option("--min-part", o->p.min_part_m2, "... into parts of at least this floor area [m2]")->capture_default_str();
    cmd->add_option("--merge-contact", o->p.merge_contact_m2,
                    "With the walls: rooms of one storey touching over more than this area are one room; 0 = no joining [m2]")
        ->capture_default_str();
    cmd->add_option("--face-join", o->p.face_join_m,
                    "With the walls: rooms of one closed face touching over wider than this are one (a corridor cut into pieces); "
                    "a narrower contact may be a doorway without a leaf [m]")
        ->capture_default_str();
    cmd->add_option("--passage-ratio", o->p.passage_ratio,
                    "A passage narrower than this share of the clearance of both spaces it joins is a doorway: rooms split there "
                    "whatever its width (0 = off)")
        ->capture_default_str();
    cmd->add_option("--passage-pinch-ratio", o->p.passage_pinch_ratio,
                    "... the same for a narrowing that is no gap in a wall (a corridor's pinch, a shelf beside a wall)")
        ->capture_default_str();
    cmd->add_option("--unseen-close", o->p.unseen_close_m,
                    "Walls seen in pieces close over gaps up to twice this; the unknown space they enclose beside free space is free (0 = off) [m]")
        ->capture_default_str();
    cmd->add_option("--unseen-pocket", o->p.unseen_pocket_m2,
                    "... when its pocket is no larger than this (the shadow of a room's corner) [m2]")
        ->capture_default_str();
    cmd->add_option("--unseen-span", o->p.unseen_span_m,
                    "... or where it lies in line between seen free space at most this far apart (a corridor between the fans of its doors) [m]")
        ->capture_default_str();
    cmd->add_option("--passage-min-peak", o->p.passage_min_peak_m, "A space of smaller clearance is no room of its own [m]")->capture_default_str();
    cmd->add_option("--min-room", o->p.min_room_m3, "A smaller room joins the room it touches most (0 = off) [m3]")->capture_default_str();
    cmd->add_option("--overlap", o->p.overlap, "Max overlap degree of two spheres")->capture_default_str();
    cmd->add_option("--min-sphere", o->p.min_sphere_m, "Packing stops at spheres this small, or a voxel if larger [m]")->capture_default_str();
    cmd->add_option("--min-volume", o->p.min_volume_m3, "Smaller seed rooms are dropped [m³]")->capture_default_str();
    cmd->add_flag("--use-walls,!--no-walls", o->use_walls,
                  "Refine the rooms by the walls stage's room faces and door openings, as indoormap run does (the default); "
                  "--no-walls: the seed's method alone");
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_rooms(*o, g); }; });
}

}  // namespace indoormap::cli
