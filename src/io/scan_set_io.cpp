#include "indoormap/io/scan_set_io.hpp"

#include "binary.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace indoormap::io {

using detail::parse_number;
using detail::split_ws;

namespace {

template <class F>
void for_each_data_line(const MappedFile& file, F&& f) {
    const std::string_view text = file.text();
    std::size_t pos = 0, line_no = 0;
    while (pos < text.size()) {
        std::size_t nl = text.find('\n', pos);
        if (nl == std::string_view::npos) nl = text.size();
        std::string_view line = text.substr(pos, nl - pos);
        pos = nl + 1;
        ++line_no;
        if (auto h = line.find('#'); h != std::string_view::npos) line = line.substr(0, h);
        auto tok = split_ws(line);
        if (tok.empty()) continue;
        f(tok, line_no);
    }
}

std::vector<double> numbers(const std::vector<std::string_view>& tok, const std::string& path, std::size_t line_no) {
    std::vector<double> v(tok.size());
    for (std::size_t k = 0; k < tok.size(); ++k) {
        std::string_view t = tok[k];
        if (!t.empty() && t.back() == ',') t.remove_suffix(1);
        if (!parse_number(t, v[k]) || !std::isfinite(v[k]))
            throw InputError(path, fmt::format("line {}: '{}' is not a finite number", line_no, tok[k]));
    }
    return v;
}

Viewpoint viewpoint_from_json(const nlohmann::json& j, const std::string& path, std::size_t index) {
    const auto bad = [&](const std::string& what) {
        return InputError(path, fmt::format("viewpoint {}: {}", index, what));
    };
    Viewpoint vp;
    const nlohmann::json* pos = &j;
    if (j.is_object()) {
        if (!j.contains("position")) throw bad("has no \"position\"");
        pos = &j.at("position");
    }
    if (!pos->is_array() || pos->size() != 3) throw bad("position must be [x, y, z]");
    for (int k = 0; k < 3; ++k) {
        if (!(*pos)[std::size_t(k)].is_number()) throw bad("position must hold numbers");
        vp.position[k] = (*pos)[std::size_t(k)].get<double>();
    }
    if (j.is_object() && j.contains("orientation")) {
        const auto& q = j.at("orientation");
        if (!q.is_array() || q.size() != 4) throw bad("orientation must be [qw, qx, qy, qz]");
        for (const auto& e : q)
            if (!e.is_number()) throw bad("orientation must hold numbers");
        vp.orientation = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>()).normalized();
    }
    return vp;
}

}  // namespace

std::vector<Viewpoint> read_viewpoints(const std::filesystem::path& fspath) {
    MappedFile file(fspath);
    const std::string& path = file.path();
    const std::string_view text = file.text();
    const auto first = text.find_first_not_of(" \t\r\n");
    std::vector<Viewpoint> out;
    if (first != std::string_view::npos && (text[first] == '{' || text[first] == '[')) {
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(text.begin(), text.end());
        } catch (const nlohmann::json::parse_error& e) {
            throw InputError(path, std::string("invalid JSON: ") + e.what());
        }
        const nlohmann::json* arr = &j;
        if (j.is_object()) {
            if (!j.contains("viewpoints")) throw InputError(path, "JSON has no \"viewpoints\" array");
            arr = &j.at("viewpoints");
        }
        if (!arr->is_array()) throw InputError(path, "\"viewpoints\" is not an array");
        for (std::size_t k = 0; k < arr->size(); ++k) out.push_back(viewpoint_from_json((*arr)[k], path, k));
    } else {
        for_each_data_line(file, [&](const auto& tok, std::size_t line_no) {
            const auto v = numbers(tok, path, line_no);
            if (v.size() != 3 && v.size() != 7)
                throw InputError(path, fmt::format("line {}: expected 'x y z' or 'x y z qw qx qy qz', found {} values",
                                                   line_no, v.size()));
            Viewpoint vp;
            vp.position = {v[0], v[1], v[2]};
            if (v.size() == 7) vp.orientation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized();
            out.push_back(vp);
        });
    }
    if (out.empty()) throw InputError(path, "no viewpoints in the file");
    return out;
}

void write_viewpoints_json(const std::filesystem::path& path, const std::vector<Scan>& scans) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& s : scans) {
        if (!s.viewpoint) continue;
        const auto& v = *s.viewpoint;
        arr.push_back({{"scan", s.source},
                       {"position", {v.position.x(), v.position.y(), v.position.z()}},
                       {"orientation", {v.orientation.w(), v.orientation.x(), v.orientation.y(), v.orientation.z()}}});
    }
    write_text_file(path, nlohmann::json{{"viewpoints", arr}}.dump(2) + "\n");
}

Trajectory read_trajectory(const std::filesystem::path& fspath) {
    MappedFile file(fspath);
    const std::string& path = file.path();
    Trajectory t;
    bool any_orientation = false;
    for_each_data_line(file, [&](const auto& tok, std::size_t line_no) {
        const auto v = numbers(tok, path, line_no);
        if (v.size() != 4 && v.size() != 8)
            throw InputError(path, fmt::format("line {}: expected 'time x y z [qx qy qz qw]', found {} values", line_no,
                                               v.size()));
        TrajectoryPose p;
        p.time = v[0];
        p.position = {v[1], v[2], v[3]};
        if (v.size() == 8) {
            p.orientation = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized();
            any_orientation = true;
        }
        t.poses.push_back(p);
    });
    if (t.poses.empty()) throw InputError(path, "no poses in the trajectory file");
    std::stable_sort(t.poses.begin(), t.poses.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    for (std::size_t i = 1; i < t.poses.size(); ++i)
        if (t.poses[i].time == t.poses[i - 1].time)
            throw InputError(path, fmt::format("two poses share the time {}", t.poses[i].time));
    t.has_orientation = any_orientation;
    return t;
}

void write_trajectory(const std::filesystem::path& path, const Trajectory& trajectory) {
    std::string s = "# time x y z qx qy qz qw\n";
    for (const auto& p : trajectory.poses)
        s += fmt::format("{:.6f} {:.4f} {:.4f} {:.4f} {:.6f} {:.6f} {:.6f} {:.6f}\n", p.time, p.position.x(),
                         p.position.y(), p.position.z(), p.orientation.x(), p.orientation.y(), p.orientation.z(),
                         p.orientation.w());
    write_text_file(path, s);
}

std::vector<Scan> scans_of(const std::filesystem::path& file, const std::optional<Viewpoint>& viewpoint,
                           const std::vector<FileScan>& file_scans, std::size_t points) {
    std::vector<Scan> out;
    if (file_scans.empty()) {
        Scan s;
        s.source = file.string();
        s.viewpoint = viewpoint;
        s.end = points;
        out.push_back(std::move(s));
    }
    for (const FileScan& fs : file_scans) {
        Scan s;
        s.source = file.string();
        s.name = fs.name;
        s.viewpoint = fs.viewpoint;
        s.begin = fs.begin;
        s.end = fs.end;
        out.push_back(std::move(s));
    }
    return out;
}

void log_dropped(const std::filesystem::path& file, std::size_t invalid, std::size_t flagged, Context& ctx) {
    if (invalid) ctx.log().warn("{}: skipped {} points with non-finite coordinates", file.string(), invalid);
    if (flagged) ctx.log().info("{}: skipped {} points the file marks invalid", file.string(), flagged);
}

void check_trajectory_times(const Trajectory& trajectory, const std::filesystem::path& file, bool has_time, std::size_t outside,
                            std::size_t points, Context& ctx) {
    if (!has_time)
        throw InputError(file.string(), "a trajectory was given but the points carry no time field to associate them with it");
    if (outside * 2 > points)
        throw InputError(file.string(), fmt::format("{} of {} point times lie outside the trajectory's time span [{}, {}]", outside, points,
                                                    trajectory.poses.front().time, trajectory.poses.back().time));
    if (outside) ctx.log().warn("{} points lie outside the trajectory's time span", outside);
}

void apply_viewpoints(std::vector<Scan>& scans, const std::filesystem::path& viewpoints_file) {
    const auto vps = read_viewpoints(viewpoints_file);
    if (vps.size() != scans.size())
        throw InputError(viewpoints_file.string(), fmt::format("lists {} viewpoints for {} scans", vps.size(), scans.size()));
    for (std::size_t k = 0; k < vps.size(); ++k) scans[k].viewpoint = vps[k];
}

ScanSet read_scan_set(const std::vector<std::filesystem::path>& files, const ScanSetOptions& options, Context& ctx) {
    if (files.empty()) throw UsageError("no input files");
    std::vector<CloudFile> parts(files.size());
    {
        Progress progress(ctx, "reading", files.size());
        // Files are independent; each reader is itself parallel, so a plain parallel loop keeps both cores busy.
        tbb::parallel_for(std::size_t(0), files.size(), [&](std::size_t k) {
            ctx.check_cancelled();
            parts[k] = read_cloud(files[k], options.read);
            progress.advance();
        });
    }
    ScanSet set;
    std::size_t total = 0, scan_count = 0;
    for (const auto& p : parts) {
        total += p.cloud.size();
        scan_count += std::max<std::size_t>(1, p.scans.size());
    }
    if (scan_count > std::numeric_limits<std::uint16_t>::max())
        throw UsageError(fmt::format("{} scans in the input files; at most 65535 scans are supported", scan_count));
    set.points.reserve(total);
    for (std::size_t k = 0; k < parts.size(); ++k) {
        PointCloud& c = parts[k].cloud;
        log_dropped(files[k], parts[k].dropped_invalid, parts[k].dropped_flagged, ctx);
        const std::size_t base = set.points.size();
        c.scan_id.resize(c.size());
        for (Scan& s : scans_of(files[k], parts[k].viewpoint, parts[k].scans, c.size())) {
            std::fill(c.scan_id.begin() + std::ptrdiff_t(s.begin), c.scan_id.begin() + std::ptrdiff_t(s.end),
                      std::uint16_t(set.scans.size()));
            s.begin += base;
            s.end += base;
            set.scans.push_back(std::move(s));
        }
        set.points.append(c);
        c = PointCloud{};  // release as we go
    }
    if (!options.viewpoints_file.empty()) apply_viewpoints(set.scans, options.viewpoints_file);
    if (!options.trajectory_file.empty()) {
        set.trajectory = read_trajectory(options.trajectory_file);
        std::size_t outside = 0;
        if (set.points.has_time())
            for (std::size_t i = 0; i < set.points.size(); ++i) outside += !set.trajectory.position_at(set.points.time[i]).has_value();
        check_trajectory_times(set.trajectory, options.trajectory_file, set.points.has_time(), outside, set.points.size(), ctx);
    }
    return set;
}

}  // namespace indoormap::io
