// The parameters of every stage of `indoormap run` (and of the Python module's stages) in one table: the config file (JSON with // comments, or
// YAML), `indoormap config --defaults` and `--set key=value` all read and write them through it, so a
// parameter is declared once, with its help text.
#pragma once

#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/rooms/rooms.hpp"
#include "indoormap/walls/walls.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

namespace indoormap::pipeline {

struct RunConfig {
    PreprocessParams preprocess;
    WallParams walls;
    RoomParams rooms;
    NavParams navigation;
    std::size_t max_points = 30000000;    ///< the stages work on at most this many points: an even sample of a larger input
    std::size_t chunk_points = 2000000;   ///< points read (and their labels written) at a time
    std::size_t report_points = 2000000;  ///< points drawn in report.html at most, evenly over the building
    bool rooms_use_walls = true;          ///< refine rooms by the walls stage's room faces
    bool navigation_wall_barriers = true; ///< the walls stage's walls are barriers of the walkable raster
    bool navigation_rays = true;          ///< the rooms stage's rays: unobserved cells they prove free are floor, cells no ray saw are not filled
    RunConfig();                          ///< the defaults `run` uses (preprocessing as the walls stage wants it)
};

struct ConfigEntry {
    std::string section, key, help;
    std::variant<double*, int*, bool*, std::size_t*> value;  // std::uint64_t is std::size_t here
    static_assert(std::is_same_v<std::uint64_t, std::size_t>);
};

std::vector<ConfigEntry> config_entries(RunConfig& c);

/// The defaults as a commented JSON file (what `indoormap config --defaults` prints).
std::string default_config_text();

/// Apply {"section": {"key": value}}; an unknown section or key, or a value of the wrong type, is an
/// InputError naming `where` (a file, "--set").
void apply_config_json(RunConfig& c, const nlohmann::json& j, const std::string& where);
/// Apply a config file (.json, or .yaml/.yml); unknown sections or keys and wrong types are errors naming the file.
void apply_config_file(RunConfig& c, const std::filesystem::path& path);
/// Apply "section.key=value" overrides (`--set`).
void apply_overrides(RunConfig& c, const std::vector<std::string>& sets);

nlohmann::json config_to_json(RunConfig& c);

/// A YAML document as JSON: maps, sequences, and scalars typed as JSON would type them (true/false, integers,
/// numbers, else strings). The config file and the batch manifest read YAML through it.
nlohmann::json yaml_to_json(const YAML::Node& n);

}  // namespace indoormap::pipeline
