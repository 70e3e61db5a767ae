// indoormap eval walls --truth truth.json DIR — wall metrics of a walls run against the truth.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/eval/nav_eval.hpp"
#include "indoormap/eval/rooms_eval.hpp"
#include "indoormap/eval/walls_eval.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/synth/plan.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct EvalOptions {
    std::string truth, dir;
    bool json = false;
    double buffer = 0.10, share = 0.80;  // rooms use share 0.85 (set below)
    double agent_radius = 0.3;           // navgraph
    std::size_t route_pairs = 100;
    std::uint64_t seed = 1;
    std::string rooms_file = "rooms.geojson";  // rooms: the file of DIR scored
    std::string plan;                          // navgraph: occupancy image the links must not cross
    double plan_resolution = 0.05;
};

std::vector<WallSegment> walls_from_geojson(const std::filesystem::path& path) {
    const auto j = io::read_json(path);
    std::vector<WallSegment> out;
    try {
        for (const auto& f : j.at("features")) {
            WallSegment w;
            const auto& c = f.at("geometry").at("coordinates");
            w.a = {c[0][0].get<double>(), c[0][1].get<double>()};
            w.b = {c[1][0].get<double>(), c[1][1].get<double>()};
            w.id = f.at("properties").value("id", 0);
            w.storey = f.at("properties").value("storey", 0);
            out.push_back(w);
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path.string(), std::string("not a walls GeoJSON: ") + e.what());
    }
    return out;
}

int run_eval_walls(const EvalOptions& o) {
    const auto truth = truth_walls_from_json(io::read_json(o.truth));
    const auto found = walls_from_geojson(std::filesystem::path(o.dir) / "walls.geojson");
    const WallMetrics m = evaluate_walls(found, truth, o.buffer, o.share);
    if (o.json) {
        nlohmann::json ends = nlohmann::json::array();
        for (const auto& e : m.endpoints)
            ends.push_back({{"tolerance_m", e.tolerance_m}, {"matched", e.matched}, {"precision", e.precision}, {"recall", e.recall}});
        std::printf("%s\n", nlohmann::json{{"truth_walls", m.truth}, {"found_walls", m.found}, {"detected", m.detected},
                                           {"correct", m.correct}, {"completeness", m.completeness},
                                           {"correctness", m.correctness}, {"rms_m", m.rms_m}, {"endpoints", ends}}.dump(2).c_str());
        return 0;
    }
    std::printf("%-14s %8s\n%-14s %8zu\n%-14s %8zu\n%-14s %7.1f%%  (%zu detected)\n%-14s %7.1f%%  (%zu correct)\n%-14s %8.4f m\n",
                "walls", "", "truth", m.truth, "found", m.found, "completeness", 100 * m.completeness, m.detected, "correctness",
                100 * m.correctness, m.correct, "accuracy RMS", m.rms_m);
    for (const auto& e : m.endpoints)
        std::printf("endpoints %2.0f cm  precision %5.1f%%  recall %5.1f%%  (%zu matched)\n", 100 * e.tolerance_m, 100 * e.precision,
                    100 * e.recall, e.matched);
    return 0;
}

int run_eval_rooms(const EvalOptions& o) {
    const auto truth = truth_rooms_from_json(io::read_json(o.truth));
    const auto path = std::filesystem::path(o.dir) / o.rooms_file;
    std::vector<Footprint> found;
    try {
        found = rooms_from_geojson(io::read_json(path));
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path.string(), std::string("not a rooms GeoJSON: ") + e.what());
    }
    const RoomMetrics m = evaluate_rooms(found, truth, o.share);
    if (o.json) {
        nlohmann::json rooms = nlohmann::json::array();
        for (const auto& r : m.per_truth)
            rooms.push_back({{"truth", r.truth_id}, {"found", r.found_id}, {"share_of_truth", r.share_of_truth},
                             {"share_of_found", r.share_of_found}, {"matched", r.matched}});
        std::printf("%s\n", nlohmann::json{{"truth_rooms", m.truth}, {"found_rooms", m.found}, {"matched", m.matched},
                                           {"precision", m.precision}, {"recall", m.recall}, {"mean_iou", m.mean_iou},
                                           {"pixel_precision", m.pixel_precision}, {"pixel_recall", m.pixel_recall},
                                           {"rooms", rooms}}.dump(2).c_str());
        return 0;
    }
    std::printf("%-16s %6zu\n%-16s %6zu\n%-16s %6zu\n%-16s %5.1f%%\n%-16s %5.1f%%\n%-16s %6.3f\n%-16s %5.1f%%\n%-16s %5.1f%%\n",
                "truth", m.truth, "found", m.found, "matched", m.matched, "precision", 100 * m.precision, "recall", 100 * m.recall,
                "mean IoU", m.mean_iou, "pixel precision", 100 * m.pixel_precision, "pixel recall", 100 * m.pixel_recall);
    std::printf("\ntruth room  found room  of truth  of found  matched\n");
    for (const auto& r : m.per_truth)
        std::printf("%10d  %10d  %7.1f%%  %7.1f%%  %s\n", r.truth_id, r.found_id, 100 * r.share_of_truth, 100 * r.share_of_found,
                    r.matched ? "yes" : "no");
    return 0;
}

int run_eval_navgraph(const EvalOptions& o) {
    const auto truth = io::read_json(o.truth);
    const auto path = std::filesystem::path(o.dir) / "navgraph.json";
    NavGraph g;
    try {
        g = navgraph_from_json(io::read_json(path));
    } catch (const std::exception& e) {
        throw InputError(path.string(), std::string("not a navgraph.json: ") + e.what());
    }
    NavMetrics m;
    try {
        m = evaluate_navgraph(g, truth, o.agent_radius, o.route_pairs, o.seed);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(o.truth, std::string("not a truth.json: ") + e.what());
    }
    nlohmann::json j{{"nodes", m.nodes},
                     {"links", m.links},
                     {"marked_links", m.marked_links},
                     {"truth_pairs", m.truth_pairs},
                     {"found_pairs", m.found_pairs},
                     {"matched_pairs", m.matched_pairs},
                     {"precision", m.precision},
                     {"recall", m.recall},
                     {"closed_pairs", m.closed_pairs},
                     {"closed_joined", m.closed_joined},
                     {"min_clearance_m", m.min_clearance_m},
                     {"links_below_radius", m.links_below_radius},
                     {"coverage", m.coverage},
                     {"route_pairs", m.route_pairs},
                     {"routed_pairs", m.routed_pairs},
                     {"median_route_ratio", m.median_route_ratio},
                     {"stairs", m.stairs},
                     {"stairs_joined", m.stairs_joined},
                     {"false_pairs", m.false_pairs},
                     {"missed_pairs", m.missed_pairs}};
    long crossing = -1;
    if (!o.plan.empty()) {
        const auto im = synth::read_png_grey(o.plan);
        crossing = long(links_crossing_plan(g, synth::occupied_cells(im), im.width, im.height, o.plan_resolution));
        j["links_crossing_plan"] = crossing;
    }
    if (o.json) {
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("%-20s %zu nodes, %zu links (%zu through doors or past clutter)\n", "graph", m.nodes, m.links, m.marked_links);
    std::printf("%-20s %zu truth (open doors), %zu found, %zu matched\n", "room pairs", m.truth_pairs, m.found_pairs, m.matched_pairs);
    std::printf("%-20s %5.1f%%\n%-20s %5.1f%%\n", "precision", 100 * m.precision, "recall", 100 * m.recall);
    auto pairs = [](const std::vector<std::pair<int, int>>& v) {
        std::string s;
        for (const auto& [a, b] : v) s += fmt::format("{}{}-{}", s.empty() ? "" : ", ", a, b);
        return s.empty() ? std::string("none") : s;
    };
    std::printf("%-20s %s\n%-20s %s\n", "false pairs", pairs(m.false_pairs).c_str(), "missed pairs", pairs(m.missed_pairs).c_str());
    std::printf("%-20s %zu of %zu joined\n", "closed-door pairs", m.closed_joined, m.closed_pairs);
    std::printf("%-20s %.3f m (%zu skeleton links below the %.2f m agent radius)\n", "min clearance", m.min_clearance_m,
                m.links_below_radius, o.agent_radius);
    std::printf("%-20s %5.1f%% of the truth walkable area within 1 m of the graph\n", "coverage", 100 * m.coverage);
    std::printf("%-20s median %.3f x the geodesic optimum over %zu random pairs (%zu routed)\n", "route length",
                m.median_route_ratio, m.route_pairs, m.routed_pairs);
    std::printf("%-20s %zu of %zu climbed\n", "stairs", m.stairs_joined, m.stairs);
    if (crossing >= 0) std::printf("%-20s %ld links pass an occupied pixel of %s\n", "plan crossings", crossing, o.plan.c_str());
    return 0;
}

}  // namespace

void add_eval(CLI::App& app, Runner* run) {
    auto* cmd = app.add_subcommand("eval", "Metrics of a run against a truth.json");
    cmd->require_subcommand(1);
    auto o = std::make_shared<EvalOptions>();
    auto* w = cmd->add_subcommand("walls", "Completeness, correctness and RMS of walls.geojson (10 cm buffer, 80 % of length)");
    w->add_option("--truth", o->truth, "truth.json written by indoormap synth")->required();
    w->add_option("dir", o->dir, "Output folder of indoormap walls")->required();
    w->add_option("--buffer", o->buffer, "Buffer around a truth wall [m]")->capture_default_str();
    w->add_option("--share", o->share, "Share of the length inside the buffer")->capture_default_str();
    w->add_flag("--json", o->json, "Print JSON");
    w->callback([run, o] { *run = [o](const GlobalOptions&) { return run_eval_walls(*o); }; });
    auto r = std::make_shared<EvalOptions>();
    r->share = 0.85;
    auto* rc = cmd->add_subcommand("rooms", "Precision, recall and mean IoU of rooms.geojson (> 85 % overlap, one-to-one), per-pixel recall and precision (ipa_room_segmentation), each truth room's best match");
    rc->add_option("--truth", r->truth, "truth.json written by indoormap synth")->required();
    rc->add_option("dir", r->dir, "Output folder of indoormap rooms")->required();
    rc->add_option("--file", r->rooms_file, "The file of DIR to score (rooms_from_walls.geojson: the walls stage's room faces)")->capture_default_str();
    rc->add_option("--share", r->share, "Overlap needed, of the truth room and of the found room")->capture_default_str();
    rc->add_flag("--json", r->json, "Print JSON");
    rc->callback([run, r] { *run = [r](const GlobalOptions&) { return run_eval_rooms(*r); }; });
    auto n = std::make_shared<EvalOptions>();
    auto* nc = cmd->add_subcommand("navgraph", "Room connectivity, clearance, coverage and route length of navgraph.json");
    nc->add_option("--truth", n->truth, "truth.json written by indoormap synth")->required();
    nc->add_option("dir", n->dir, "Output folder of indoormap navgraph or run")->required();
    nc->add_option("--agent-radius", n->agent_radius, "Agent radius the clearance and the truth walkable area use [m]")->capture_default_str();
    nc->add_option("--route-pairs", n->route_pairs, "Random start/goal pairs for the route length ratio")->capture_default_str();
    nc->add_option("--seed", n->seed, "Seed of the random pairs")->capture_default_str();
    nc->add_option("--plan", n->plan, "Occupancy image (synth --plan): count the links that pass an occupied pixel")->check(CLI::ExistingFile);
    nc->add_option("--plan-resolution", n->plan_resolution, "--plan's pixel size [m]")->check(CLI::PositiveNumber)->capture_default_str();
    nc->add_flag("--json", n->json, "Print JSON");
    nc->callback([run, n] { *run = [n](const GlobalOptions&) { return run_eval_navgraph(*n); }; });
}

}  // namespace indoormap::cli
