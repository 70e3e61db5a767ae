#include "indoormap/synth/dataset.hpp"

#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/io/scan_set_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

namespace indoormap::synth {

namespace {

nlohmann::json xy(const Vec2& p) { return io::geojson_xy(p); }
nlohmann::json ring(const Polygon2& poly) { return io::geojson_ring(poly); }

nlohmann::json wall_json(const Wall& w) {
    nlohmann::json ops = nlohmann::json::array();
    bool has_door = false, has_window = false;
    for (const auto& o : w.openings) {
        const bool door = o.kind == Opening::Kind::Door;
        has_door = has_door || door;
        has_window = has_window || !door;
        nlohmann::json j{{"kind", door ? "door" : "window"}, {"s0", o.s0}, {"s1", o.s1}, {"z0", o.z0}, {"z1", o.z1}};
        if (door) {
            j["closed"] = o.closed;
            j["door"] = o.door_id;
        }
        ops.push_back(j);
    }
    return {{"id", w.id},           {"storey", w.storey},       {"a", xy(w.a)},           {"b", xy(w.b)},
            {"length_m", w.length()}, {"thickness_m", w.thickness}, {"z_min", w.z0},         {"z_max", w.z1},
            {"tilt_deg", w.tilt_rad * 180 / M_PI}, {"exterior", w.exterior}, {"curve_id", w.curve_id},
            {"has_door", has_door}, {"has_window", has_window}, {"openings", ops}};
}

nlohmann::json room_json(const Room& r) {
    nlohmann::json holes = nlohmann::json::array();
    for (const auto& h : r.holes) holes.push_back(ring(h));
    return {{"id", r.id},         {"name", r.name},   {"kind", r.kind},     {"storeys", r.storeys},
            {"polygon", ring(r.polygon)}, {"holes", holes}, {"z_min", r.z0}, {"z_max", r.z1},
            {"parent", r.parent}, {"area_m2", r.area()}};
}

}  // namespace

nlohmann::json truth_json(const Building& b, const ScanParams& params, const Simulation& sim) {
    nlohmann::json j;
    j["schema"] = "indoormap-synth-truth/1";
    j["preset"] = b.preset;
    j["seed"] = b.seed;
    j["sensor"] = params.sensor;
    j["rotation_deg"] = b.rotation_rad * 180 / M_PI;
    j["storeys"] = nlohmann::json::array();
    for (const auto& s : b.storeys) j["storeys"].push_back({{"index", s.index}, {"floor_z", s.floor_z}, {"ceiling_z", s.ceiling_z}});
    j["walls"] = nlohmann::json::array();
    for (const auto& w : b.walls) j["walls"].push_back(wall_json(w));
    j["rooms"] = nlohmann::json::array();
    for (const auto& r : b.rooms) j["rooms"].push_back(room_json(r));
    j["doors"] = nlohmann::json::array();
    j["connectivity"] = nlohmann::json::array();
    for (const auto& d : b.doors) {
        j["doors"].push_back({{"id", d.id},
                              {"storey", d.storey},
                              {"centre", {d.centre.x(), d.centre.y(), d.z0}},
                              {"width", d.width},
                              {"height", d.height},
                              {"open", d.open},
                              {"rooms", {d.room_a, d.room_b}},
                              {"wall", d.wall_id}});
        if (d.room_a && d.room_b)
            j["connectivity"].push_back({{"rooms", {std::min(d.room_a, d.room_b), std::max(d.room_a, d.room_b)}}, {"via", "door"}, {"door", d.id}, {"open", d.open}});
    }
    j["stairs"] = nlohmann::json::array();
    for (const auto& s : b.stairs)
        j["stairs"].push_back({{"id", s.id}, {"room", s.room}, {"storeys", {s.storey_from, s.storey_to}}, {"footprint", ring(s.footprint)},
                               {"z_min", s.z0}, {"z_max", s.z1}});
    // Walkable floor per storey: room floors minus the footprints of what stands on them (the obstacles,
    // listed too: a footprint polygon each; pedestrians and lamps are not obstacles of the building).
    j["walkable"] = nlohmann::json::array();
    j["obstacles"] = nlohmann::json::array();
    for (const auto& s : b.storeys) {
        double floor = 0, blocked = 0;
        for (const auto& r : b.rooms)
            if (!r.storeys.empty() && r.storeys.front() == s.index) floor += r.area();
        for (const auto& o : b.objects) {
            if (o.label == Label::Lamp || o.label == Label::Pedestrian) continue;
            if (std::abs(o.centre.z() - o.half.z() - s.floor_z) > 0.05) continue;
            blocked += 4 * o.half.x() * o.half.y();
            const Vec2 u(std::cos(o.yaw), std::sin(o.yaw)), v(-u.y(), u.x()), c = o.centre.head<2>();
            Polygon2 fp;
            for (const auto& [su, sv] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
                fp.push_back(c + double(su) * o.half.x() * u + double(sv) * o.half.y() * v);
            j["obstacles"].push_back({{"storey", s.index}, {"kind", o.kind}, {"room", o.room}, {"polygon", ring(fp)},
                                      {"z_min", o.centre.z() - o.half.z()}, {"z_max", o.centre.z() + o.half.z()}});
        }
        j["walkable"].push_back({{"storey", s.index}, {"floor_area_m2", floor}, {"walkable_area_m2", floor - blocked}});
    }
    j["labels"] = nlohmann::json::object();
    for (int l = 0; l <= int(Label::Lamp); ++l) j["labels"][std::to_string(l)] = to_string(Label(l));
    j["scans"] = nlohmann::json::array();
    for (const auto& sc : sim.scans) {
        nlohmann::json e{{"file", sc.name + ".ply"}, {"points", sc.cloud.size()}};
        if (sc.viewpoint) e["viewpoint"] = {sc.viewpoint->position.x(), sc.viewpoint->position.y(), sc.viewpoint->position.z()};
        j["scans"].push_back(e);
    }
    return j;
}

nlohmann::json walls_geojson(const Building& b) {
    nlohmann::json f = nlohmann::json::array();
    for (const auto& w : b.walls) {
        nlohmann::json props = wall_json(w);
        props.erase("a");
        props.erase("b");
        props["openings"] = props["openings"].dump();  // QGIS shows nested arrays poorly
        f.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", {xy(w.a), xy(w.b)}}}, props));
    }
    return io::geojson_collection(f, "truth_walls");
}

nlohmann::json rooms_geojson(const Building& b) {
    nlohmann::json f = nlohmann::json::array();
    for (const auto& r : b.rooms) {
        nlohmann::json rings = nlohmann::json::array({ring(r.polygon)});
        for (const auto& h : r.holes) {
            Polygon2 hh(h.rbegin(), h.rend());  // holes run clockwise
            rings.push_back(ring(hh));
        }
        nlohmann::json props = room_json(r);
        props.erase("polygon");
        props.erase("holes");
        props["storeys"] = props["storeys"].dump();
        f.push_back(io::geojson_feature({{"type", "Polygon"}, {"coordinates", rings}}, props));
    }
    return io::geojson_collection(f, "truth_rooms");
}

std::vector<std::filesystem::path> write_dataset(const std::filesystem::path& dir, const Building& b,
                                                 const ScanParams& params, const Simulation& sim) {
    std::vector<std::filesystem::path> files;
    std::vector<Scan> scans;
    for (const auto& sc : sim.scans) {
        const auto path = dir / (sc.name + ".ply");
        io::WriteOptions w;
        w.viewpoint = sc.viewpoint;
        io::write_cloud(path, sc.cloud, w);
        files.push_back(path);
        Scan s;
        s.source = path.filename().string();
        s.viewpoint = sc.viewpoint;
        scans.push_back(s);
    }
    if (!sim.trajectory.empty()) io::write_trajectory(dir / "trajectory.txt", sim.trajectory);
    else io::write_viewpoints_json(dir / "viewpoints.json", scans);
    io::write_json(dir / "truth.json", truth_json(b, params, sim));
    io::write_json(dir / "truth_walls.geojson", walls_geojson(b));
    io::write_json(dir / "truth_rooms.geojson", rooms_geojson(b));
    return files;
}

}  // namespace indoormap::synth
