// building.ifc, step 1: the run's files it is made from, read back (so `run` and `export-ifc` agree).
#include "indoormap/outputs/ifc.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>

namespace indoormap::outputs {

namespace fs = std::filesystem;

namespace {

// One file of the run: its text (for the GlobalIds' key) and its JSON.
struct RunFile {
    std::string path, text;
    nlohmann::json json;
};

RunFile read_run_file(const fs::path& dir, const char* name) {
    const fs::path p = dir / name;
    if (!fs::exists(p)) throw InputError(p.string(), "missing: export-ifc needs the files of a finished `indoormap run`");
    RunFile f;
    f.path = p.string();
    io::MappedFile m(p);
    f.text.assign(m.text());
    try {
        f.json = nlohmann::json::parse(f.text);
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(f.path, std::string("invalid JSON: ") + e.what());
    }
    return f;
}

Eigen::Vector2d xy(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }
Eigen::Vector3d xyz(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

// A GeoJSON ring (closed: the first position repeated) as an open Ring.
Ring ring(const nlohmann::json& j) {
    Ring r;
    for (const auto& p : j) r.push_back(xy(p));
    if (r.size() > 1 && r.front() == r.back()) r.pop_back();
    return r;
}

void read_storeys(const RunFile& f, BimInput& in) {
    for (const auto& s : f.json.at("storeys"))
        in.storeys.push_back({s.at("index").get<int>(), s.at("floor_z").get<double>(), s.at("ceiling_z").get<double>()});
    if (in.storeys.empty()) throw InputError(f.path, "no storey");
    for (std::size_t i = 0; i < in.storeys.size(); ++i)
        if (in.storeys[i].index != int(i)) throw InputError(f.path, fmt::format("storey {} has index {}", i, in.storeys[i].index));
}

void read_walls(const RunFile& f, BimInput& in) {
    for (const auto& ft : f.json.at("features")) {
        const auto& p = ft.at("properties");
        const auto& c = ft.at("geometry").at("coordinates");
        BimWall w;
        w.id = p.at("id").get<int>();
        w.storey = p.at("storey").get<int>();
        w.faces = p.at("faces").get<int>();
        w.a = xy(c.at(0));
        w.b = xy(c.at(1));
        w.thickness_m = p.at("thickness_m").is_null() ? 0.0 : p.at("thickness_m").get<double>();
        w.lean_deg = p.at("lean_deg").get<double>();
        in.walls.push_back(w);
    }
}

void read_openings(const RunFile& f, BimInput& in) {
    for (const auto& ft : f.json.at("features")) {
        const auto& p = ft.at("properties");
        const auto& c = ft.at("geometry").at("coordinates");
        BimOpening o;
        o.wall = p.at("wall").get<int>();
        o.storey = p.at("storey").get<int>();
        o.door = p.at("kind").get<std::string>() == "door";
        const auto w = std::find_if(in.walls.begin(), in.walls.end(), [&](const BimWall& x) { return x.id == o.wall && x.storey == o.storey; });
        if (w == in.walls.end()) throw InputError(f.path, fmt::format("an opening of wall {} on storey {}, which walls.geojson lacks", o.wall, o.storey));
        // The opening's ends as distances along its wall (the file holds them as points on the axis).
        const Eigen::Vector2d d = (w->b - w->a).normalized();
        o.s0 = (xy(c.at(0)) - w->a).dot(d);
        o.s1 = (xy(c.at(1)) - w->a).dot(d);
        if (o.s1 < o.s0) std::swap(o.s0, o.s1);
        in.openings.push_back(o);
    }
}

void read_spaces(const RunFile& f, BimInput& in) {
    for (const auto& ft : f.json.at("features")) {
        const auto& p = ft.at("properties");
        BimSpace s;
        s.room = p.at("id").get<int>();
        s.storey = p.at("storey").get<int>();
        for (const auto& poly : ft.at("geometry").at("coordinates")) {
            Polygon pg;
            for (std::size_t k = 0; k < poly.size(); ++k) (k == 0 ? pg.outer : pg.holes.emplace_back()) = ring(poly[k]);
            s.footprint.push_back(std::move(pg));
        }
        in.spaces.push_back(std::move(s));
    }
}

void read_doors(const RunFile& f, BimInput& in) {
    for (const auto& d : f.json.at("doors"))
        in.doors.push_back({d.at("id").get<int>(), d.at("rooms").at(0).get<int>(), d.at("rooms").at(1).get<int>(), xyz(d.at("centre")),
                            d.at("width_m").get<double>(), d.at("height_m").get<double>()});
}

void read_stairs(const RunFile& f, BimInput& in) {
    const auto& nodes = f.json.at("nodes");
    for (const auto& l : f.json.at("links")) {
        if (l.at("via").get<std::string>() != "stair") continue;
        const auto& pl = l.at("polyline");
        if (pl.size() < 2) throw InputError(f.path, fmt::format("stair link {} has no polyline", l.at("id").get<int>()));
        BimStair s;
        s.link = l.at("id").get<int>();
        for (const auto& q : pl) s.polyline.push_back(xyz(q));
        if (s.polyline.back().z() < s.polyline.front().z()) std::reverse(s.polyline.begin(), s.polyline.end());
        s.width_m = 2 * l.at("clearance_m").get<double>();
        const int a = l.at("from").get<int>() - 1, b = l.at("to").get<int>() - 1;
        s.storey = std::min(nodes.at(std::size_t(a)).at("storey").get<int>(), nodes.at(std::size_t(b)).at("storey").get<int>());
        in.stairs.push_back(s);
    }
}

// Every storey index the files name must be one of storeys.json's.
void check_storeys(const BimInput& in, const fs::path& dir) {
    const int n = int(in.storeys.size());
    auto bad = [&](int s) { return s < 0 || s >= n; };
    for (const auto& w : in.walls)
        if (bad(w.storey)) throw InputError((dir / "walls.geojson").string(), fmt::format("wall {} is on storey {}, which storeys.json lacks", w.id, w.storey));
    for (const auto& s : in.spaces)
        if (bad(s.storey)) throw InputError((dir / "rooms.geojson").string(), fmt::format("room {} is on storey {}, which storeys.json lacks", s.room, s.storey));
    for (const auto& s : in.stairs)
        if (bad(s.storey)) throw InputError((dir / "navgraph.json").string(), fmt::format("stair link {} starts on storey {}, which storeys.json lacks", s.link, s.storey));
}

}  // namespace

BimInput read_bim_input(const fs::path& dir) {
    if (!fs::is_directory(dir)) throw InputError(dir.string(), fs::exists(dir) ? "not a folder" : "no such folder");
    BimInput in;
    using Reader = void (*)(const RunFile&, BimInput&);
    // In this order: openings are placed along the walls read before them.
    const std::pair<const char*, Reader> files[] = {{"storeys.json", read_storeys},   {"walls.geojson", read_walls},
                                                    {"openings.geojson", read_openings}, {"rooms.geojson", read_spaces},
                                                    {"rooms.json", read_doors},        {"navgraph.json", read_stairs}};
    std::string key;
    for (const auto& [name, read] : files) {
        const RunFile f = read_run_file(dir, name);
        try {
            read(f, in);
        } catch (const nlohmann::json::exception& e) {
            throw InputError(f.path, std::string("not as `indoormap run` writes it: ") + e.what());
        }
        key += f.text;
    }
    check_storeys(in, dir);
    const auto h = hash128(key);
    for (const auto byte : h) in.key += fmt::format("{:02x}", byte);
    return in;
}

}  // namespace indoormap::outputs
