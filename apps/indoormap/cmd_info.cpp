// indoormap info FILE... — what is in a set of scans: points, fields, bounds, viewpoints, a storey guess.
#include "commands.hpp"

#include "indoormap/io/scan_set_stream.hpp"
#include "indoormap/pipeline/run_config.hpp"
#include "indoormap/preprocess/height_histogram.hpp"
#include "indoormap/preprocess/storeys.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace indoormap::cli {

namespace {

struct InfoOptions {
    ScanInput in;
    bool json = false;
};

std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& e : v) s += (s.empty() ? "" : " ") + e;
    return s;
}

int run_info(const InfoOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    // As run reads: an input larger than input.max_points is described from one pass over its chunks (counts,
    // bounds) and an even sample of it (fields, height peaks), without holding it (docs/streaming.md).
    const pipeline::RunConfig cfg;
    const io::ScanSetStream stream(o.in.paths(), o.in.options());
    const io::SampledScanSet input = io::read_sample(stream, cfg.max_points, cfg.chunk_points, *ctx);
    const ScanSet& set = input.set;
    const PointCloud& pc = set.points;
    const Bounds b = input.bounds;
    // A cloud too tall to hold storeys (a file whose z scale or offset is wrong) is still described; it just
    // has no storey guess, and says why.
    const auto too_tall = find_too_tall(set);
    const auto peaks = too_tall ? std::vector<HeightPeak>{} : height_peaks(pc);
    const auto storeys = guess_storeys(peaks);
    std::vector<std::string> fields = pc.field_names();
    fields.erase(std::remove(fields.begin(), fields.end(), "scan_id"), fields.end());

    if (o.json) {
        nlohmann::json j;
        j["points"] = input.points;
        j["fields"] = fields;
        j["scans"] = nlohmann::json::array();
        for (std::size_t k = 0; k < set.scans.size(); ++k) {
            const Scan& s = set.scans[k];
            nlohmann::json e{{"file", s.source}, {"points", input.scan_points[k]}};
            if (!s.name.empty()) e["name"] = s.name;
            if (s.viewpoint) e["viewpoint"] = {s.viewpoint->position.x(), s.viewpoint->position.y(), s.viewpoint->position.z()};
            else e["viewpoint"] = nullptr;
            j["scans"].push_back(e);
        }
        j["viewpoints"] = set.viewpoint_count();
        j["trajectory_poses"] = set.trajectory.size();
        j["origin"] = {pc.origin.x(), pc.origin.y(), pc.origin.z()};
        if (!b.empty()) j["bounds"] = {{"min", {b.min.x(), b.min.y(), b.min.z()}}, {"max", {b.max.x(), b.max.y(), b.max.z()}}};
        j["height_peaks"] = nlohmann::json::array();
        for (const auto& p : peaks) j["height_peaks"].push_back({{"z", p.z}, {"share", p.share}});
        j["storeys_guess"] = nlohmann::json::array();
        for (const auto& s : storeys) j["storeys_guess"].push_back({{"floor_z", s.floor_z}, {"ceiling_z", s.ceiling_z}});
        if (too_tall) j["no_storey_guess"] = too_tall->what();
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::string out;
    const bool named = std::any_of(set.scans.begin(), set.scans.end(), [](const Scan& s) { return !s.name.empty(); });
    if (set.scans.size() > 1 || named) {
        out += fmt::format("{:<40} {:>12}  {}\n", "scan", "points", "viewpoint");
        for (std::size_t k = 0; k < set.scans.size(); ++k) {
            const Scan& s = set.scans[k];
            std::string name = std::filesystem::path(s.source).filename().string();
            if (!s.name.empty()) name += ": " + s.name;  // a scan within the file (E57 data3D)
            out += fmt::format("{:<40} {:>12}  {}\n", name, input.scan_points[k],
                               s.viewpoint ? fmt::format("{:.3f} {:.3f} {:.3f}", s.viewpoint->position.x(),
                                                         s.viewpoint->position.y(), s.viewpoint->position.z())
                                           : std::string("-"));
        }
        out += "\n";
    }
    out += fmt::format("points:      {}\n", input.points);
    out += fmt::format("scans:       {} ({} with a viewpoint)\n", set.scans.size(), set.viewpoint_count());
    if (!set.trajectory.empty()) out += fmt::format("trajectory:  {} poses\n", set.trajectory.size());
    out += fmt::format("fields:      {}\n", join(fields));
    if (!b.empty()) {
        const auto sz = b.size();
        out += fmt::format("bounds:      x {:.3f} .. {:.3f}   y {:.3f} .. {:.3f}   z {:.3f} .. {:.3f}\n", b.min.x(),
                           b.max.x(), b.min.y(), b.max.y(), b.min.z(), b.max.z());
        out += fmt::format("size:        {:.2f} x {:.2f} x {:.2f} m\n", sz.x(), sz.y(), sz.z());
    }
    std::string pk;
    for (const auto& p : peaks) pk += fmt::format("{}{:.2f} ({:.0f}%)", pk.empty() ? "" : ", ", p.z, 100 * p.share);
    out += fmt::format("z peaks:     {}\n", pk.empty() ? "-" : pk);
    if (too_tall) out += fmt::format("storeys:     no guess: {}\n", too_tall->what());
    else if (storeys.empty()) out += "storeys:     no floor/ceiling pair found\n";
    for (const auto& s : storeys)
        out += fmt::format("storey:      floor {:.2f} m, ceiling {:.2f} m (height {:.2f} m)\n", s.floor_z, s.ceiling_z,
                           s.ceiling_z - s.floor_z);
    std::fputs(out.c_str(), stdout);
    return 0;
}

}  // namespace

void add_info(CLI::App& app, Runner* run) {
    auto o = std::make_shared<InfoOptions>();
    auto* cmd = app.add_subcommand("info", "Points, fields, bounds, scans/viewpoints and a storey guess of scans");
    o->in.add_to(cmd);
    cmd->add_flag("--json", o->json, "Print JSON instead of a table");
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_info(*o, g); }; });
}

}  // namespace indoormap::cli
