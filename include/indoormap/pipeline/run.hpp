// `indoormap run` as functions: the stages wired as run wires them (preprocess → walls → rooms → navigation,
// sharing ids: graph nodes know their room, doors of the rooms stage become portal nodes) and the files of a
// run folder. The CLI's run and the Python module call these, so both compute the same building.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"
#include "indoormap/io/scan_set_stream.hpp"
#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/pipeline/run_config.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/rooms/rooms.hpp"
#include "indoormap/walls/walls.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace indoormap::pipeline {

/// Every stage's result of one run.
struct Building {
    PreprocessResult pre;          ///< the cleaned cloud and the storeys
    std::vector<FloorPlan> plans;  ///< walls, room faces and openings per storey
    RoomSegmentation rooms;
    NavGraph graph;                ///< with the rooms attached
};

/// Seconds per stage since the previous lap, as the CLI's table and summary.json give them. Each lap calls
/// `on_lap` (the CLI's progress bar, the Python module's callback), then checks for cancellation.
class StageClock {
public:
    explicit StageClock(Context& ctx);
    std::function<void(const std::string& stage)> on_lap;
    void lap(const std::string& stage);
    const std::vector<std::pair<std::string, double>>& laps() const { return laps_; }
    double total() const;
    Context& context() const { return ctx_; }

private:
    Context& ctx_;
    std::vector<std::pair<std::string, double>> laps_;
    std::chrono::steady_clock::time_point t0_;
};

/// The preprocessing of run; an InputError naming the first scan's file when no storey is found.
PreprocessResult run_preprocess(const ScanSet& scans, const RunConfig& cfg, Context& ctx);
/// The walls stage on the cleaned cloud, the scanner stations deciding doorways.
std::vector<FloorPlan> run_walls(const ScanSet& scans, const PreprocessResult& pre, const RunConfig& cfg, Context& ctx);
/// The rooms stage, refined by the walls when rooms.use_walls.
RoomSegmentation run_rooms(const ScanSet& scans, const PreprocessResult& pre, const std::vector<FloorPlan>& plans,
                           const RunConfig& cfg, Context& ctx);
/// The navigation graph (walls as barriers, the rooms' rays, as configured), the rooms attached to it.
NavGraph run_navigation(const PreprocessResult& pre, const std::vector<FloorPlan>& plans, const RoomSegmentation& rooms,
                        const RunConfig& cfg, Context& ctx);

enum class Stage { Preprocess, Walls, Rooms, Navigation };

/// Whether a build up to `last` runs the walls stage: always, but for rooms that do not use the walls.
bool builds_walls(const RunConfig& cfg, Stage last);
/// The laps of a build up to `last`.
std::size_t stage_count(const RunConfig& cfg, Stage last);

/// The stages up to `last` in turn, a lap of `clock` each ("preprocess", "walls", "rooms", "navigation"); the
/// members of the stages not run stay empty.
Building build(const ScanSet& scans, const RunConfig& cfg, Context& ctx, StageClock& clock, Stage last = Stage::Navigation);

/// An input larger than input.max_points: the stages ran on an even sample of it (io::read_sample), and the files
/// that carry every input point are written from a second pass over the files (docs/streaming.md).
struct StreamedInput {
    const io::ScanSetStream* stream = nullptr;
    std::size_t points = 0;     ///< every point read
    Bounds bounds;              ///< of every point
    PointCloud layout;          ///< the input's fields and origin
};

struct RunFolderOptions {
    std::string title = "indoormap";  ///< of report.html
    bool laz = false;                 ///< classes.laz instead of classes.las
    const StreamedInput* streamed = nullptr;  ///< set when the scans are a sample of the input
};

/// The files a run folder gets (per-storey pictures come on top), for the output-folder checks.
std::vector<std::string> run_files(bool laz);

/// Every file of `indoormap run` into `dir`: the walls, rooms and navgraph files, storeys.json, the labelled
/// points, building.dxf/.gml/.ifc ("exports" lap), report.html ("report" lap) and summary.json, whose
/// content it returns (counts, seconds per lap of `clock`, peak memory, the configuration).
nlohmann::json write_run_folder(const std::filesystem::path& dir, const ScanSet& scans, const Building& b, RunConfig& cfg,
                                const RunFolderOptions& options, StageClock& clock);

}  // namespace indoormap::pipeline
