// indoormap rooms IN... --out DIR — 3D room segmentation (seed 001).
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/report/plan_canvas.hpp"
#include "indoormap/rooms/rooms.hpp"

#include <fmt/format.h>
#include <openvdb/openvdb.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct RoomOptions {
    ScanInput in;
    std::string out;
    bool overwrite = false;
    RoomParams p;
};

// Footprint of a room on a storey: the columns of its voxels, as one rectangle per run of a grid row.
nlohmann::json footprint(const RoomVolume& V, int label, double z0, double z1) {
    nlohmann::json polys = nlohmann::json::array();
    const int k0 = std::max(0, int((z0 - V.origin.z()) / V.voxel)), k1 = std::min(V.nz - 1, int((z1 - V.origin.z()) / V.voxel));
    for (int y = 0; y < V.ny; ++y) {
        int start = -1;
        for (int x = 0; x <= V.nx; ++x) {
            bool in = false;
            if (x < V.nx)
                for (int z = k0; z <= k1 && !in; ++z) in = V.label[V.index(x, y, z)] == label;
            if (in && start < 0) start = x;
            if (!in && start >= 0) {
                const double x0 = V.origin.x() + start * V.voxel, x1 = V.origin.x() + x * V.voxel;
                const double y0 = V.origin.y() + y * V.voxel, y1 = y0 + V.voxel;
                polys.push_back({{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}}});
                start = -1;
            }
        }
    }
    return {{"type", "MultiPolygon"}, {"coordinates", polys}};
}

void write_outputs(const std::filesystem::path& dir, const ScanSet& scans, const std::vector<StoreyInfo>& storeys,
                   const RoomSegmentation& seg) {
    const RoomVolume& V = seg.volume;
    nlohmann::json rooms = nlohmann::json::array(), feats = nlohmann::json::array(), doors = nlohmann::json::array();
    for (const auto& r : seg.rooms) {
        nlohmann::json j{{"id", r.id},
                         {"storeys", r.storeys},
                         {"volume_m3", r.volume_m3},
                         {"floor_area_m2", r.floor_area_m2},
                         {"z_min", r.z_min},
                         {"z_max", r.z_max},
                         {"centroid", {r.centroid.x(), r.centroid.y(), r.centroid.z()}},
                         {"neighbours", r.neighbours},
                         {"doors", r.doors}};
        rooms.push_back(j);
        for (int s : r.storeys) {
            const auto& st = storeys[std::size_t(s)];
            nlohmann::json props = j;
            props["storey"] = s;
            props.erase("centroid");
            props["storeys"] = j["storeys"].dump();
            props["neighbours"] = j["neighbours"].dump();
            props["doors"] = j["doors"].dump();
            feats.push_back(io::geojson_feature(footprint(V, r.id, st.floor_z + 0.2, std::min(st.z_max, st.floor_z + 2.0)), props));
        }
    }
    for (const auto& d : seg.doors)
        doors.push_back(io::geojson_feature({{"type", "Point"}, {"coordinates", {d.centre.x(), d.centre.y(), d.centre.z()}}},
                                            {{"id", d.id}, {"rooms", nlohmann::json{d.room_a, d.room_b}.dump()}, {"room_a", d.room_a},
                                             {"room_b", d.room_b}, {"width_m", d.width_m}, {"height_m", d.height_m}}));
    nlohmann::json dj = nlohmann::json::array();
    for (const auto& d : seg.doors)
        dj.push_back({{"id", d.id}, {"rooms", {d.room_a, d.room_b}}, {"centre", {d.centre.x(), d.centre.y(), d.centre.z()}},
                      {"width_m", d.width_m}, {"height_m", d.height_m}});
    io::write_json(dir / "rooms.json", {{"voxel_m", V.voxel}, {"rooms", rooms}, {"doors", dj}});
    io::write_json(dir / "rooms.geojson", io::geojson_collection(feats, "rooms"));
    io::write_json(dir / "doors.geojson", io::geojson_collection(doors, "doors"));
    // Points with their room, for CloudCompare.
    PointCloud pts = scans.points;
    auto& room = pts.add_field("room", ScalarType::Int32);
    for (std::size_t i = 0; i < pts.size(); ++i) room.values[i] = float(seg.point_room[i]);
    io::write_cloud(dir / "rooms.ply", pts);
    // The label grid as an OpenVDB Int32 grid (index space = the dense volume, transform = voxel size).
    openvdb::initialize();
    auto grid = openvdb::Int32Grid::create(0);
    grid->setName("rooms");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(V.voxel));
    grid->transform().postTranslate(openvdb::Vec3d(V.origin.x(), V.origin.y(), V.origin.z()));
    auto acc = grid->getAccessor();
    for (int z = 0; z < V.nz; ++z)
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x)
                if (const int l = V.label[V.index(x, y, z)]; l > 0) acc.setValue(openvdb::Coord(x, y, z), l);
    const auto tmp = dir / "rooms.vdb.tmp";
    {
        openvdb::io::File f(tmp.string());
        f.write({grid});
        f.close();
    }
    std::filesystem::rename(tmp, dir / "rooms.vdb");
    // Top views: the label at 1 m above each storey's floor, points of that storey over it.
    for (const auto& st : storeys) {
        const Eigen::Vector2d lo = V.origin.head<2>(), hi = lo + Eigen::Vector2d(V.nx, V.ny) * V.voxel;
        report::PlanCanvas canvas(lo, hi, 40, fmt::format("storey {}: {} rooms, {} doors (voxel {} m)", st.index, seg.rooms.size(),
                                                          seg.doors.size(), V.voxel));
        const int kz = std::clamp(int((st.floor_z + 1.0 - V.origin.z()) / V.voxel), 0, V.nz - 1);
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x) {
                const int l = V.label[V.index(x, y, kz)];
                if (l <= 0) continue;
                const Eigen::Vector2d a = V.origin.head<2>() + Eigen::Vector2d(x, y) * V.voxel;
                canvas.polygon({a, a + Eigen::Vector2d(V.voxel, 0), a + Eigen::Vector2d(V.voxel, V.voxel), a + Eigen::Vector2d(0, V.voxel)},
                               report::palette(l, 0.55), {0, 0, 0, 0}, 0);
            }
        canvas.points(scans.points, st.floor_z + 0.3, std::min(st.z_max, st.floor_z + 2.0));
        for (const auto& r : seg.rooms)
            if (std::find(r.storeys.begin(), r.storeys.end(), st.index) != r.storeys.end())
                canvas.text(r.centroid.head<2>(), fmt::format("{} ({:.0f} m²)", r.id, r.floor_area_m2), 14, {0, 0, 0, 1});
        for (const auto& d : seg.doors) canvas.circle(d.centre.head<2>(), 5, {0.8, 0, 0, 1});
        canvas.write_png(dir / fmt::format("rooms_{}.png", st.index));
    }
}

int run_rooms(const RoomOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, o.in.paths(), {"rooms.json", "rooms.geojson", "doors.geojson", "rooms.ply", "rooms.vdb"});
    const ScanSet scans = o.in.read(*ctx);
    const auto storeys = detect_storeys(scans, {}, *ctx);
    const RoomSegmentation seg = segment_rooms(scans, storeys, o.p, *ctx);
    std::filesystem::create_directories(dir);
    write_outputs(dir, scans, storeys, seg);
    std::printf("%zu rooms, %zu doors (%zu spheres, %zu seeds); occupancy %.2f s, EDT %.2f s, packing %.2f s, growth %.2f s\n",
                seg.rooms.size(), seg.doors.size(), seg.spheres, seg.seeds, seg.times.occupancy, seg.times.edt, seg.times.packing,
                seg.times.growth);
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
    cmd->add_option("--max-door-width", o->p.max_door_width_m, "Rooms are also split at passages up to this width [m]")->capture_default_str();
    cmd->add_option("--overlap", o->p.overlap, "Max overlap degree of two spheres")->capture_default_str();
    cmd->add_option("--min-volume", o->p.min_volume_m3, "Smaller seed rooms are dropped [m³]")->capture_default_str();
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_rooms(*o, g); }; });
}

}  // namespace indoormap::cli
