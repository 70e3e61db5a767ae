#include "indoormap/pipeline/run_config.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <fstream>
#include <sstream>

namespace indoormap::pipeline {

RunConfig::RunConfig() {
    // As the walls stage runs by default: dynamic objects and the voxel grid; statistical outlier removal
    // and MLS are opt-in (see `indoormap walls --help`).
    preprocess.outliers = false;
    preprocess.mls = false;
}

std::vector<ConfigEntry> config_entries(RunConfig& c) {
    auto& p = c.preprocess;
    auto& w = c.walls;
    auto& r = c.rooms;
    auto& n = c.navigation;
    return {
        {"preprocess", "dynamic_objects", "remove points that other scans saw through (pedestrians, moved objects)", &p.dynamic_objects},
        {"preprocess", "dynamic_voxel_m", "dynamic objects: traversal voxel of the rays [m]", &p.dynamic.voxel_m},
        {"preprocess", "dynamic_max_rays", "dynamic objects: rays traced at most (a uniform sample of the points)", &p.dynamic.max_rays},
        {"preprocess", "dynamic_max_tested", "dynamic objects: points given a surface and a decision at most (a uniform sample; the others take their nearest tested point's)", &p.dynamic.max_tested},
        {"preprocess", "dynamic_neighbours", "dynamic objects: points defining each point's local surface", &p.dynamic.neighbours},
        {"preprocess", "dynamic_same_time_s", "dynamic objects, trajectory: rays this close in time to a point say nothing of it [s]", &p.dynamic.same_time_s},
        {"preprocess", "dynamic_min_crossings", "dynamic objects: crossings of a point's neighbourhood needed at least", &p.dynamic.min_crossings},
        {"preprocess", "dynamic_min_crossed_share", "dynamic objects: and this share of its neighbours crossed at least once", &p.dynamic.min_crossed_share},
        {"preprocess", "dynamic_end_margin_m", "dynamic objects: a ray proves nothing within this distance of its own end [m]", &p.dynamic.end_margin_m},
        {"preprocess", "dynamic_object_link_m", "dynamic objects, object vote: points seen at one observation only, this close, are one object [m]", &p.dynamic.object_link_m},
        {"preprocess", "dynamic_object_time_s", "dynamic objects, object vote along a trajectory: one observation spans this long at most [s]", &p.dynamic.object_time_s},
        {"preprocess", "dynamic_object_share", "dynamic objects, object vote: an object with this share of its points seen through goes whole (1: no vote)", &p.dynamic.object_share},
        {"preprocess", "dynamic_compare_scans", "dynamic objects, static scans: compare with this many nearest other scans", &p.dynamic.compare_scans},
        {"preprocess", "dynamic_min_cell_rad", "dynamic objects, static scans: finest range-image cell [rad]", &p.dynamic.min_cell_rad},
        {"preprocess", "outliers", "statistical outlier removal (seed 000); off by default, it takes sparse far walls for outliers", &p.outliers},
        {"preprocess", "sor_k", "outliers: neighbours per point", &p.outlier.k},
        {"preprocess", "sor_alpha", "outliers: reject mean distances above mean + alpha * std", &p.outlier.alpha},
        {"preprocess", "voxel", "voxel-grid downsampling", &p.voxel},
        {"preprocess", "voxel_m", "voxel grid leaf [m]", &p.voxel_grid.leaf_m},
        {"preprocess", "voxel_average_time", "voxel grid: average the points' times (false: keep the first point's)", &p.voxel_grid.average_time},
        {"preprocess", "mls", "moving least squares smoothing", &p.mls},
        {"preprocess", "mls_radius_m", "MLS neighbourhood radius [m]", &p.mls_params.radius_m},
        {"preprocess", "mls_order", "MLS polynomial order (1 or 2)", &p.mls_params.order},
        {"preprocess", "mls_min_neighbours", "MLS: with fewer neighbours a point is kept as it is", &p.mls_params.min_neighbours},
        {"preprocess", "storey_analysis_voxel_m", "storeys: thinning before normals [m]", &p.storeys.analysis_voxel_m},
        {"preprocess", "storey_bin_m", "storeys: height histogram bin [m]", &p.storeys.bin_m},
        {"preprocess", "storey_horizontal_deg", "storeys: max angle between a horizontal surface's normal and vertical [deg]", &p.storeys.horizontal_deg},
        {"preprocess", "storey_min_floor_area_m2", "smallest floor that makes a storey [m2]", &p.storeys.min_floor_area_m2},
        {"preprocess", "storey_min_ceiling_height_m", "storeys: ceilings start this far above the floor [m]", &p.storeys.min_ceiling_height_m},
        {"preprocess", "storey_split_level_m", "storeys: floors closer than this are one storey [m]", &p.storeys.split_level_m},
        {"walls", "slice_from_m", "slice bottom above the storey floor [m]", &w.slice_from_m},
        {"walls", "slice_to_m", "slice top above the storey floor [m]", &w.slice_to_m},
        {"walls", "inlier_m", "RANSAC inlier distance [m]", &w.inlier_m},
        {"walls", "ransac_iterations", "RANSAC hypotheses per line", &w.ransac_iterations},
        {"walls", "min_inliers", "RANSAC stops below this many inliers", &w.min_inliers},
        {"walls", "grid_m", "clipping grid cell along a line [m]", &w.grid_m},
        {"walls", "max_gap_m", "gaps bridged when clipping [m]", &w.max_gap_m},
        {"walls", "min_length_m", "shorter walls are dropped; stretches of half of it are kept as fragments of longer walls [m]", &w.min_length_m},
        {"walls", "cluster_angle_deg", "segments within this angle [deg] ...", &w.cluster_angle_deg},
        {"walls", "cluster_distance_m", "... and this distance are one wall [m]", &w.cluster_distance_m},
        {"walls", "thick_wall_m", "faces side by side up to this far apart are one thick wall where no floor is seen between them [m]", &w.thick_wall_m},
        {"walls", "collinear_m", "pieces of one face continue each other: the shorter's ends this close to the longer's line [m]", &w.collinear_m},
        {"walls", "bend_m", "a run bending away from its line by this much ... [m]", &w.bend_m},
        {"walls", "min_bend_deg", "... and turning by at least this angle is two facets [deg]", &w.min_bend_deg},
        {"walls", "min_lean_deg", "walls leaning less than this from vertical are vertical [deg]", &w.min_lean_deg},
        {"walls", "max_lean_deg", "steeper leans are sloped ceilings met by the slice, not walls (dropped) [deg]", &w.max_lean_deg},
        {"walls", "max_beside_share", "a wall's emptier side (0.1-0.3 m off its faces) holds at most this share of its faces' points per area", &w.max_beside_share},
        {"walls", "snap_m", "ends are extended or trimmed to junctions within this distance [m]", &w.snap_m},
        {"walls", "extend_m", "... and extended this far onto a wall they point at where the wall is seen on the way [m]", &w.extend_m},
        {"walls", "max_door_m", "an end this short of a corner (the wall it points at meets a third there) runs on to it: a door beside the corner, its lintel unseen [m]", &w.max_door_m},
        {"walls", "max_doorway_m", "a free wall end this short of a wall ahead or a wall in line is a doorway where it parts two faces each holding a station; 0 = off [m]", &w.max_doorway_m},
        {"walls", "opening_band_from_m", "band that tells doors (open) from windows (sill), bottom [m above the floor]", &w.opening_band_from_m},
        {"walls", "opening_band_to_m", "... and top [m above the floor]", &w.opening_band_to_m},
        {"walls", "seed", "RANSAC seed", &w.seed},
        {"rooms", "use_walls", "refine the rooms by the walls stage's closed room faces (docs/rooms.md)", &c.rooms_use_walls},
        {"rooms", "voxel_m", "occupancy voxel [m]", &r.voxel_m},
        {"rooms", "door_width_m", "door width: spheres start half of it from obstacles [m]", &r.door_width_m},
        {"rooms", "max_door_width_m", "rooms are also split at passages up to this width [m]", &r.max_door_width_m},
        {"rooms", "merge_contact_m2", "with the walls, rooms of one storey touching over more than this area are one room; 0 = no joining [m2]", &r.merge_contact_m2},
        {"rooms", "face_join_m", "with the walls, rooms of one closed face touching over wider than this are one; a narrower contact may be a doorway [m]", &r.face_join_m},
        {"rooms", "min_room_m3", "a smaller room joins the room it touches most; 0 = off [m3]", &r.min_room_m3},
        {"rooms", "wall_door_max_m", "with the walls: door openings up to this width, closed, cut rooms in two (0 = off) [m]", &r.wall_door_max_m},
        {"rooms", "wall_wide_door_max_m", "... and wider ones up to this width where the free space widens past them on one side at least (a room's mouth onto a corridor, not the corridor's cross-section) [m]", &r.wall_wide_door_max_m},
        {"rooms", "min_part_m2", "... into parts of at least this floor area [m2]", &r.min_part_m2},
        {"rooms", "passage_ratio", "a passage narrower than this share of the clearance of both spaces it joins is a doorway; 0 = off [1]", &r.passage_ratio},
        {"rooms", "passage_pinch_ratio", "the same for a narrowing that is no gap in a wall (a corridor's pinch, a shelf beside a wall) [1]", &r.passage_pinch_ratio},
        {"rooms", "unseen_close_m", "walls seen in pieces close over gaps up to twice this; the unknown space they enclose beside free space is free; 0 = off [m]", &r.unseen_close_m},
        {"rooms", "unseen_pocket_m2", "... when its pocket is no larger than this (the shadow of a room's corner) [m2]", &r.unseen_pocket_m2},
        {"rooms", "unseen_span_m", "... or where it lies in line between seen free space at most this far apart (a corridor between the fans of its doors) [m]", &r.unseen_span_m},
        {"rooms", "passage_min_peak_m", "a space of smaller clearance is no room of its own [m]", &r.passage_min_peak_m},
        {"rooms", "overlap", "max overlap degree of two spheres", &r.overlap},
        {"rooms", "min_sphere_m", "packing stops at spheres this small, or a voxel if larger [m]", &r.min_sphere_m},
        {"rooms", "min_volume_m3", "smaller seed rooms are dropped [m3]", &r.min_volume_m3},
        {"rooms", "hit_log_odds", "occupancy evidence of a return", &r.hit_log_odds},
        {"rooms", "miss_log_odds", "free evidence of a ray passing", &r.miss_log_odds},
        {"rooms", "free_log_odds", "a voxel with returns is free only below this log-odds", &r.free_log_odds},
        {"navigation", "wall_barriers", "the walls stage's walls (without door openings) are barriers of the walkable raster, and its doors vouch for the rooms stage's doors narrower than a person", &c.navigation_wall_barriers},
        {"navigation", "rays", "the rooms stage's rays: unobserved cells they prove free above a floor are floor; cells no ray saw are not filled as floor", &c.navigation_rays},
        {"navigation", "cell_m", "raster cell [m]", &n.cell_m},
        {"navigation", "clip_from_m", "storey clip bottom above the floor [m]", &n.clip_from_m},
        {"navigation", "clip_to_m", "storey clip top above the floor [m]", &n.clip_to_m},
        {"navigation", "floor_max_m", "cells with points below this height and none in the body band are floor (seen only overhead: unobserved) [m]", &n.floor_max_m},
        {"navigation", "head_m", "pedestrian height: points above it do not block [m]", &n.head_m},
        {"navigation", "wall_extent_m", "cells whose body-band points span this much height are wall [m]", &n.wall_extent_m},
        {"navigation", "agent_radius_m", "pedestrian radius: walkable cells are this far from obstacles [m]", &n.agent_radius_m},
        {"navigation", "floor_gap_m", "unobserved cells this close to floor cells are floor [m]", &n.floor_gap_m},
        {"navigation", "floor_close_m", "unobserved cells in the floor's closing by a disk this wide are floor [m]", &n.floor_close_m},
        {"navigation", "min_spur_m", "dead-end links shorter than this are pruned [m]", &n.min_spur_m},
        {"navigation", "max_hole_m2", "enclosed empty regions up to this area are floor (shadows), larger ones voids [m2]", &n.max_hole_m2},
        {"navigation", "shortcut_max_m", "straight links between nodes up to this far apart that see each other (0: none) [m]", &n.shortcut_max_m},
        {"navigation", "shortcut_min_saving", "... when they shorten the graph's way between them by this share", &n.shortcut_min_saving},
        {"navigation", "lattice_m", "open floor: lattice nodes this far apart, linked to what they see within 2.3x (0: none) [m]", &n.lattice_m},
        {"input", "max_points", "the stages work on at most this many points, an even sample of a larger input; every point is still labelled and exported (docs/streaming.md)", &c.max_points},
        {"input", "chunk_points", "points read at a time (and labelled and written at a time when the input is sampled)", &c.chunk_points},
        {"report", "max_points", "points drawn in report.html at most, chosen evenly over the building", &c.report_points},
    };
}

namespace {

nlohmann::json value_json(const ConfigEntry& e) {
    return std::visit([](auto* p) { return nlohmann::json(*p); }, e.value);
}

void set_value(const ConfigEntry& e, const nlohmann::json& v, const std::string& where) {
    const std::string name = e.section + "." + e.key;
    auto bad = [&](const char* want) { throw UsageError(fmt::format("{}: {} must be {} (got {})", where, name, want, v.dump())); };
    std::visit(
        [&](auto* p) {
            using T = std::remove_pointer_t<decltype(p)>;
            if constexpr (std::is_same_v<T, bool>) {
                if (!v.is_boolean()) bad("true or false");
                *p = v.get<bool>();
            } else if constexpr (std::is_same_v<T, double>) {
                if (!v.is_number()) bad("a number");
                *p = v.get<double>();
            } else {
                if (!v.is_number_integer() || (std::is_unsigned_v<T> && v.get<long long>() < 0)) bad(std::is_unsigned_v<T> ? "a non-negative integer" : "an integer");
                *p = v.get<T>();
            }
        },
        e.value);
}

}  // namespace

void apply_config_json(RunConfig& c, const nlohmann::json& j, const std::string& where) {
    if (!j.is_object()) throw InputError(where, "a config file holds one object of sections");
    auto entries = config_entries(c);
    for (const auto& [section, keys] : j.items()) {
        if (!keys.is_object()) throw InputError(where, fmt::format("section '{}' must be an object", section));
        for (const auto& [key, v] : keys.items()) {
            auto it = std::find_if(entries.begin(), entries.end(), [&](const ConfigEntry& e) { return e.section == section && e.key == key; });
            if (it == entries.end()) throw InputError(where, fmt::format("unknown parameter {}.{} (see indoormap config --defaults)", section, key));
            set_value(*it, v, where);
        }
    }
}

nlohmann::json yaml_to_json(const YAML::Node& n) {
    switch (n.Type()) {
        case YAML::NodeType::Map: {
            nlohmann::json j = nlohmann::json::object();
            for (const auto& kv : n) j[kv.first.as<std::string>()] = yaml_to_json(kv.second);
            return j;
        }
        case YAML::NodeType::Sequence: {
            nlohmann::json j = nlohmann::json::array();
            for (const auto& e : n) j.push_back(yaml_to_json(e));
            return j;
        }
        case YAML::NodeType::Scalar: {
            const std::string s = n.Scalar();
            if (s == "true" || s == "false") return s == "true";
            long long i = 0;
            if (auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), i); ec == std::errc() && p == s.data() + s.size()) return i;
            double d = 0;
            if (auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), d); ec == std::errc() && p == s.data() + s.size()) return d;
            return s;
        }
        default: return nullptr;
    }
}

std::string default_config_text() {
    RunConfig c;
    auto entries = config_entries(c);
    std::string s = "// indoormap run --config FILE: every parameter of every stage, with its default.\n"
                    "// JSON with // comments (or the same keys as YAML). Leave out what you do not change;\n"
                    "// --set section.key=value on the command line overrides the file.\n{\n";
    std::string section;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const auto& e = entries[i];
        if (e.section != section) {
            if (!section.empty()) s += "  },\n";
            section = e.section;
            s += fmt::format("  \"{}\": {{\n", section);
        }
        const bool last = i + 1 == entries.size() || entries[i + 1].section != section;
        s += fmt::format("    // {}\n    \"{}\": {}{}\n", e.help, e.key, value_json(e).dump(), last ? "" : ",");
    }
    s += "  }\n}\n";
    return s;
}

void apply_config_file(RunConfig& c, const std::filesystem::path& path) {
    std::ifstream f(path);
    if (!f) throw InputError(path.string(), "cannot open the config file");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string ext = io::lower_extension(path);
    nlohmann::json j;
    if (ext == "yaml" || ext == "yml") {
        try {
            j = yaml_to_json(YAML::Load(ss.str()));
        } catch (const YAML::Exception& e) {
            throw InputError(path.string(), std::string("not valid YAML: ") + e.what());
        }
    } else {
        try {
            j = nlohmann::json::parse(ss.str(), nullptr, true, /*ignore_comments=*/true);
        } catch (const nlohmann::json::exception& e) {
            throw InputError(path.string(), std::string("not valid JSON: ") + e.what());
        }
    }
    apply_config_json(c, j, path.string());
}

void apply_overrides(RunConfig& c, const std::vector<std::string>& sets) {
    for (const auto& s : sets) {
        const auto eq = s.find('='), dot = s.find('.');
        if (eq == std::string::npos || dot == std::string::npos || dot > eq) throw UsageError("--set wants section.key=value (got '" + s + "')");
        nlohmann::json v;
        const std::string text = s.substr(eq + 1);
        try {
            v = nlohmann::json::parse(text);
        } catch (const nlohmann::json::exception&) {
            throw UsageError("--set " + s + ": the value must be a number, true or false");
        }
        const nlohmann::json j = {{s.substr(0, dot), {{s.substr(dot + 1, eq - dot - 1), v}}}};
        try {
            apply_config_json(c, j, "--set");
        } catch (const InputError& e) {
            throw UsageError(e.what());
        }
    }
}

nlohmann::json config_to_json(RunConfig& c) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& e : config_entries(c)) j[e.section][e.key] = value_json(e);
    return j;
}

}  // namespace indoormap::pipeline
