#include "indoormap/pipeline/run.hpp"

#include "indoormap/core/error.hpp"

namespace indoormap::pipeline {

StageClock::StageClock(Context& ctx) : ctx_(ctx), t0_(std::chrono::steady_clock::now()) {}

void StageClock::lap(const std::string& stage) {
    const auto t = std::chrono::steady_clock::now();
    laps_.push_back({stage, std::chrono::duration<double>(t - t0_).count()});
    t0_ = t;
    if (on_lap) on_lap(stage);
    ctx_.check_cancelled();
}

double StageClock::total() const {
    double s = 0;
    for (const auto& l : laps_) s += l.second;
    return s;
}

PreprocessResult run_preprocess(const ScanSet& scans, const RunConfig& cfg, Context& ctx) {
    check_params(cfg.preprocess, scans.points.bounds());
    PreprocessResult pre = preprocess(scans, cfg.preprocess, ctx);
    if (pre.storeys.empty()) throw InputError(scans.scans.empty() ? std::string() : scans.scans.front().source, "no storey found (no floor in the points)");
    return pre;
}

std::vector<FloorPlan> run_walls(const ScanSet& scans, const PreprocessResult& pre, const RunConfig& cfg, Context& ctx) {
    return extract_walls(pre.cloud, pre.storeys, cfg.walls, ctx, scans.sensor_stations());
}

RoomSegmentation run_rooms(const ScanSet& scans, const PreprocessResult& pre, const std::vector<FloorPlan>& plans,
                           const RunConfig& cfg, Context& ctx) {
    return segment_rooms(scans, pre.storeys, cfg.rooms, ctx, cfg.rooms_use_walls ? &plans : nullptr);
}

NavGraph run_navigation(const PreprocessResult& pre, const std::vector<FloorPlan>& plans, const RoomSegmentation& rooms,
                        const RunConfig& cfg, Context& ctx) {
    NavGraph graph = build_navgraph(pre.cloud, pre.storeys, cfg.navigation, ctx,
                                    cfg.navigation_wall_barriers ? barriers_from_walls(plans, rooms) : std::vector<Barrier>{},
                                    cfg.navigation_rays ? &rooms : nullptr);
    attach_rooms(graph, rooms, cfg.navigation_wall_barriers ? &plans : nullptr);
    return graph;
}

bool builds_walls(const RunConfig& cfg, Stage last) { return last != Stage::Preprocess && (last != Stage::Rooms || cfg.rooms_use_walls); }

std::size_t stage_count(const RunConfig& cfg, Stage last) {
    return 1 + std::size_t(builds_walls(cfg, last)) + std::size_t(last >= Stage::Rooms) + std::size_t(last >= Stage::Navigation);
}

Building build(const ScanSet& scans, const RunConfig& cfg, Context& ctx, StageClock& clock, Stage last) {
    Building b;
    b.pre = run_preprocess(scans, cfg, ctx);
    clock.lap("preprocess");
    if (builds_walls(cfg, last)) {
        b.plans = run_walls(scans, b.pre, cfg, ctx);
        clock.lap("walls");
    }
    if (last < Stage::Rooms) return b;
    b.rooms = run_rooms(scans, b.pre, b.plans, cfg, ctx);
    clock.lap("rooms");
    if (last < Stage::Navigation) return b;
    b.graph = run_navigation(b.pre, b.plans, b.rooms, cfg, ctx);
    clock.lap("navigation");
    return b;
}

}  // namespace indoormap::pipeline
