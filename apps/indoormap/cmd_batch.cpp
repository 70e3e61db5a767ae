// indoormap batch MANIFEST --out DIR — many buildings, each `indoormap run` as its own job on Dask distributed.
// This command reads and checks the whole manifest before anything runs (every scan found, every option
// known, every name a folder of its own inside --out), writes the resolved jobs to DIR/.batch/jobs.json and
// hands over to the Python driver (batch/indoormap_batch.py), which runs them on a cluster (docs/batch.md).
#include "commands.hpp"
#include "indoormap/pipeline/run_config.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <glob.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace indoormap::cli {

namespace {

namespace fs = std::filesystem;
using pipeline::apply_config_file;
using pipeline::apply_overrides;
using pipeline::RunConfig;
using pipeline::yaml_to_json;
using nlohmann::json;

struct BatchOptions {
    std::string manifest, out, scheduler;
    int workers = 0;
    bool prepare = false;
};

/// One building of the manifest, resolved: absolute paths, its `run` options.
struct Building {
    std::string name, title, viewpoints, trajectory, config;
    std::vector<std::string> scans, sets;
    bool laz = false, drop_invalid = false;
    double memory_limit_gb = 0;
};

// Every problem of the manifest is bad input naming the manifest file (exit 1, one line).
[[noreturn]] void refuse(const fs::path& manifest, const std::string& problem) { throw InputError(manifest.string(), problem); }

json read_manifest(const fs::path& path) {
    std::ifstream f(path);
    if (!fs::is_regular_file(path) || !f) refuse(path, "cannot open the manifest");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string ext = io::lower_extension(path);
    if (ext == "yaml" || ext == "yml") {
        try {
            return yaml_to_json(YAML::Load(ss.str()));
        } catch (const YAML::Exception& e) {
            refuse(path, std::string("not valid YAML: ") + e.what());
        }
    }
    if (ext != "json") refuse(path, "a manifest is .yaml, .yml or .json");
    try {
        return json::parse(ss.str(), nullptr, true, /*ignore_comments=*/true);
    } catch (const json::exception& e) {
        refuse(path, std::string("not valid JSON: ") + e.what());
    }
}

// A building's name is its folder inside --out: one plain folder name, never a path out of it.
std::string name_problem(const std::string& name) {
    if (name.empty()) return "is empty";
    if (name.size() > 128) return "is longer than 128 characters";
    if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos)
        return "holds a path separator: it must be a folder name inside --out";
    if (name.front() == '.') return "starts with '.': it must be a folder name inside --out";
    if (std::any_of(name.begin(), name.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; })) return "holds a control character";
    if (std::isspace(static_cast<unsigned char>(name.front())) || std::isspace(static_cast<unsigned char>(name.back())))
        return "starts or ends with a space";
    if (name == "index.html") return "is the batch's own index.html";
    return {};
}

bool has_glob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

fs::path resolve(const fs::path& base, const std::string& p) { return fs::absolute(base / p).lexically_normal(); }

// The files a scan entry names: a path, or a glob (relative to the manifest's folder). None is an error.
std::vector<std::string> expand_scan(const fs::path& base, const std::string& entry, const std::string& where, const fs::path& manifest) {
    const fs::path p = resolve(base, entry);
    std::vector<std::string> found;
    if (has_glob(entry)) {
        glob_t g{};
        if (::glob(p.c_str(), 0, nullptr, &g) == 0)
            for (std::size_t i = 0; i < g.gl_pathc; ++i)
                if (fs::is_regular_file(g.gl_pathv[i])) found.emplace_back(g.gl_pathv[i]);
        ::globfree(&g);
        if (found.empty()) refuse(manifest, fmt::format("{}: scans '{}' matches no file", where, entry));
    } else {
        if (!fs::is_regular_file(p)) refuse(manifest, fmt::format("{}: scan '{}' not found ({})", where, entry, p.string()));
        found.push_back(p.string());
    }
    for (const auto& f : found) {
        try {
            io::format_for_path(f);
        } catch (const InputError& e) {
            refuse(manifest, fmt::format("{}: scan {}", where, e.what()));
        }
    }
    return found;
}

std::vector<std::string> strings_of(const json& v, const std::string& key, const std::string& where, const fs::path& manifest) {
    if (v.is_string()) return {v.get<std::string>()};
    if (!v.is_array() || v.empty()) refuse(manifest, fmt::format("{}: '{}' must be a path or a non-empty list of paths", where, key));
    std::vector<std::string> out;
    for (const auto& e : v) {
        if (!e.is_string()) refuse(manifest, fmt::format("{}: '{}' must be a list of paths (strings)", where, key));
        out.push_back(e.get<std::string>());
    }
    return out;
}

// `set`: {"rooms.door_width_m": 0.8}, {"rooms": {"door_width_m": 0.8}} or ["rooms.door_width_m=0.8"], as --set takes them.
std::vector<std::string> sets_of(const json& v, const std::string& where, const fs::path& manifest) {
    std::vector<std::string> out;
    if (v.is_array()) {
        for (const auto& e : v) {
            if (!e.is_string()) refuse(manifest, fmt::format("{}: 'set' entries are strings section.key=value", where));
            out.push_back(e.get<std::string>());
        }
        return out;
    }
    if (!v.is_object()) refuse(manifest, fmt::format("{}: 'set' must map section.key to a value, or be a list of section.key=value", where));
    for (const auto& [key, value] : v.items()) {
        if (value.is_object())
            for (const auto& [sub, x] : value.items()) out.push_back(key + "." + sub + "=" + x.dump());
        else
            out.push_back(key + "=" + value.dump());
    }
    return out;
}

const std::vector<std::string> kOptionKeys = {"config", "set", "laz", "drop_invalid", "memory_limit_gb"};
const std::vector<std::string> kBuildingKeys = {"name", "scans", "viewpoints", "trajectory", "title",
                                                "config", "set", "laz", "drop_invalid", "memory_limit_gb"};

void check_keys(const json& obj, const std::vector<std::string>& known, const std::string& where, const fs::path& manifest) {
    for (const auto& [key, v] : obj.items())
        if (std::find(known.begin(), known.end(), key) == known.end())
            refuse(manifest, fmt::format("{}: unknown key '{}' (known: {})", where, key, fmt::join(known, ", ")));
}

std::string existing_file(const json& v, const fs::path& base, const std::string& key, const std::string& where, const fs::path& manifest) {
    if (!v.is_string()) refuse(manifest, fmt::format("{}: '{}' must be a path", where, key));
    const fs::path p = resolve(base, v.get<std::string>());
    if (!fs::is_regular_file(p)) refuse(manifest, fmt::format("{}: {} '{}' not found ({})", where, key, v.get<std::string>(), p.string()));
    return p.string();
}

bool flag(const json& v, const std::string& key, const std::string& where, const fs::path& manifest) {
    if (!v.is_boolean()) refuse(manifest, fmt::format("{}: '{}' must be true or false", where, key));
    return v.get<bool>();
}

// The options a building may take, from the manifest's `defaults` or the building itself (later wins; sets add up).
void apply_options(Building& b, const json& obj, const fs::path& base, const std::string& where, const fs::path& manifest) {
    if (obj.contains("config")) b.config = existing_file(obj["config"], base, "config", where, manifest);
    if (obj.contains("set")) {
        const auto s = sets_of(obj["set"], where, manifest);
        b.sets.insert(b.sets.end(), s.begin(), s.end());
    }
    if (obj.contains("laz")) b.laz = flag(obj["laz"], "laz", where, manifest);
    if (obj.contains("drop_invalid")) b.drop_invalid = flag(obj["drop_invalid"], "drop_invalid", where, manifest);
    if (obj.contains("memory_limit_gb")) {
        const json& m = obj["memory_limit_gb"];
        if (!m.is_number() || m.get<double>() < 0) refuse(manifest, fmt::format("{}: 'memory_limit_gb' must be a number >= 0", where));
        b.memory_limit_gb = m.get<double>();
    }
}

// The config file and every --set as `run` would apply them: an unknown parameter or a wrong value is refused now.
void check_run_config(const Building& b, const std::string& where, const fs::path& manifest) {
    RunConfig cfg;
    try {
        if (!b.config.empty()) apply_config_file(cfg, b.config);
        apply_overrides(cfg, b.sets);
    } catch (const InputError& e) {
        refuse(manifest, fmt::format("{}: config {}", where, e.what()));
    } catch (const UsageError& e) {
        std::string what = e.what();
        if (what.starts_with("--set: ")) what = what.substr(7);
        refuse(manifest, fmt::format("{}: set: {}", where, what));
    }
}

Building parse_building(const json& entry, const json& defaults, std::size_t index, const fs::path& manifest) {
    const fs::path base = fs::absolute(manifest).parent_path();
    std::string where = fmt::format("building {}", index + 1);
    if (!entry.is_object()) refuse(manifest, where + ": must be a mapping with name and scans");
    if (!entry.contains("name") || !entry["name"].is_string()) refuse(manifest, where + ": needs a 'name' (a string)");
    Building b;
    b.name = entry["name"].get<std::string>();
    where = fmt::format("building {} '{}'", index + 1, b.name);
    if (const auto p = name_problem(b.name); !p.empty()) refuse(manifest, fmt::format("{}: the name {}", where, p));
    check_keys(entry, kBuildingKeys, where, manifest);
    if (!entry.contains("scans")) refuse(manifest, where + ": needs 'scans' (paths or globs)");
    for (const auto& s : strings_of(entry["scans"], "scans", where, manifest))
        for (auto& f : expand_scan(base, s, where, manifest))
            if (std::find(b.scans.begin(), b.scans.end(), f) == b.scans.end()) b.scans.push_back(std::move(f));
    if (entry.contains("viewpoints")) b.viewpoints = existing_file(entry["viewpoints"], base, "viewpoints", where, manifest);
    if (entry.contains("trajectory")) b.trajectory = existing_file(entry["trajectory"], base, "trajectory", where, manifest);
    if (entry.contains("title")) {
        if (!entry["title"].is_string()) refuse(manifest, where + ": 'title' must be a string");
        b.title = entry["title"].get<std::string>();
    }
    apply_options(b, defaults, base, "defaults", manifest);
    apply_options(b, entry, base, where, manifest);
    check_run_config(b, where, manifest);
    return b;
}

std::vector<Building> parse_manifest(const fs::path& manifest) {
    const json m = read_manifest(manifest);
    if (!m.is_object()) refuse(manifest, "a manifest is a mapping with 'buildings' (and optional 'defaults')");
    check_keys(m, {"buildings", "defaults"}, "manifest", manifest);
    const json defaults = m.value("defaults", json::object());
    if (!defaults.is_object()) refuse(manifest, "defaults: must be a mapping of options");
    check_keys(defaults, kOptionKeys, "defaults", manifest);
    if (!m.contains("buildings") || !m["buildings"].is_array() || m["buildings"].empty())
        refuse(manifest, "'buildings' must be a non-empty list");
    std::vector<Building> out;
    std::map<std::string, std::size_t> seen;  // lower-cased: folders that differ only in case collide on some file systems
    for (std::size_t i = 0; i < m["buildings"].size(); ++i) {
        Building b = parse_building(m["buildings"][i], defaults, i, manifest);
        std::string key = b.name;
        std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        if (auto it = seen.find(key); it != seen.end())
            refuse(manifest, fmt::format("building {} '{}': duplicate name (building {} is '{}')", i + 1, b.name, it->second + 1,
                                         m["buildings"][it->second]["name"].get<std::string>()));
        seen[key] = i;
        out.push_back(std::move(b));
    }
    return out;
}

// The arguments of `indoormap run` for a building, but --out (each attempt has its own folder).
std::vector<std::string> run_args(const Building& b) {
    std::vector<std::string> a = b.scans;
    auto add = [&](const char* opt, const std::string& v) {
        if (!v.empty()) a.insert(a.end(), {opt, v});
    };
    add("--viewpoints", b.viewpoints);
    add("--trajectory", b.trajectory);
    add("--config", b.config);
    for (const auto& s : b.sets) add("--set", s);
    add("--title", b.title.empty() ? b.name : b.title);
    if (b.laz) a.push_back("--laz");
    if (b.drop_invalid) a.push_back("--drop-invalid");
    if (b.memory_limit_gb > 0) add("--memory-limit", fmt::format("{}", b.memory_limit_gb));
    return a;
}

fs::path self_exe() {
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot find the indoormap binary's own path (/proc/self/exe)");
    return p;
}

// The driver: $INDOORMAP_BATCH_DRIVER, beside the binary (the build copies it there), an installed share/
// folder, or the source tree this binary was built from.
fs::path find_driver() {
    if (const char* e = std::getenv("INDOORMAP_BATCH_DRIVER"); e && *e) {
        if (!fs::is_regular_file(e)) throw UsageError(std::string("INDOORMAP_BATCH_DRIVER=") + e + ": no such file");
        return e;
    }
    const fs::path bin = self_exe().parent_path();
    for (const fs::path& p : {bin / "indoormap_batch.py", bin / ".." / "share" / "indoormap" / "indoormap_batch.py",
                              fs::path(INDOORMAP_SOURCE_DIR) / "batch" / "indoormap_batch.py"})
        if (fs::is_regular_file(p)) return p.lexically_normal();
    throw UsageError("batch: the driver indoormap_batch.py is neither beside " + bin.string() +
                     " nor in the source tree; set INDOORMAP_BATCH_DRIVER");
}

// Debian's python3 is where python3-distributed installs; $INDOORMAP_PYTHON picks another (a venv's).
std::string find_python() {
    if (const char* e = std::getenv("INDOORMAP_PYTHON"); e && *e) return e;
    if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
    return "python3";
}

// --out may be new, empty, or a batch's folder (a rerun resumes); never a file or someone else's folder.
void check_out_dir(const fs::path& dir) {
    if (fs::exists(dir) && !fs::is_directory(dir)) throw UsageError("--out " + dir.string() + ": exists and is not a folder");
    if (fs::exists(dir) && !fs::is_empty(dir) && !fs::exists(dir / ".batch"))
        throw UsageError("--out " + dir.string() + ": folder is not empty and holds no batch (give a new or empty folder)");
}

json jobs_json(const std::vector<Building>& buildings, const fs::path& manifest, const fs::path& out) {
    json j{{"manifest", fs::absolute(manifest).lexically_normal().string()},
           {"out", fs::absolute(out).lexically_normal().string()},
           {"indoormap", self_exe().string()},
           {"buildings", json::array()}};
    for (const auto& b : buildings) j["buildings"].push_back({{"name", b.name}, {"args", run_args(b)}});
    return j;
}

// Global options each run gets: its share of the cores (a local cluster's workers run side by side), quiet.
std::vector<std::string> run_global_args(const GlobalOptions& g, int workers, bool local) {
    int threads = g.threads;
    if (threads == 0 && local) threads = std::max(1, int(std::thread::hardware_concurrency()) / std::max(1, workers));
    std::vector<std::string> a{"--progress", "none"};
    if (threads > 0) a.insert(a.end(), {"--threads", std::to_string(threads)});
    if (g.verbose) a.push_back("-v");
    return a;
}

[[noreturn]] void exec_driver(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::fflush(stdout);
    std::fflush(stderr);
    ::execvp(argv[0], argv.data());
    throw UsageError(fmt::format("batch: cannot start {} ({}); set INDOORMAP_PYTHON to a python3 with the distributed module",
                                 args[0], std::strerror(errno)));
}

int run_batch(const BatchOptions& o, const GlobalOptions& g) {
    const fs::path manifest(o.manifest), out(o.out);
    if (!o.scheduler.empty() && o.workers > 0) throw UsageError("batch: --workers is for the local cluster; not with --scheduler");
    if (!o.scheduler.empty() && !o.scheduler.starts_with("tcp://")) throw UsageError("--scheduler wants tcp://host:port (got '" + o.scheduler + "')");
    const std::vector<Building> buildings = parse_manifest(manifest);
    check_out_dir(out);
    const int workers = o.workers > 0 ? o.workers : std::max(1, int(std::thread::hardware_concurrency()));
    json jobs = jobs_json(buildings, manifest, out);
    jobs["run_global_args"] = run_global_args(g, workers, o.scheduler.empty());
    const fs::path driver = find_driver();
    jobs["driver"] = driver.string();
    jobs["python"] = find_python();
    fs::create_directories(out / ".batch");
    io::write_text_file(out / ".batch" / "jobs.json", jobs.dump(2) + "\n");
    if (o.prepare) {
        std::printf("%zu buildings checked; jobs in %s\n", buildings.size(), (out / ".batch" / "jobs.json").string().c_str());
        return 0;
    }
    std::vector<std::string> args{find_python(), driver.string(), "run", out.string()};
    if (o.scheduler.empty()) args.insert(args.end(), {"--workers", std::to_string(workers)});
    else args.insert(args.end(), {"--scheduler", o.scheduler});
    if (g.quiet) args.push_back("--quiet");
    exec_driver(args);
}

}  // namespace

void add_batch(CLI::App& app, Runner* run) {
    auto o = std::make_shared<BatchOptions>();
    auto* cmd = app.add_subcommand("batch", "Many buildings from a manifest, each `run` a job on Dask distributed; DIR/index.html lists them");
    cmd->add_option("manifest", o->manifest, "Manifest (.yaml or .json): buildings, each with name, scans and run options")->required();
    cmd->add_option("--out", o->out, "Output folder: a folder per building, index.html; a rerun resumes")->required();
    cmd->add_option("--workers", o->workers, "Worker processes of the local cluster (default: one per core)")->check(CLI::Range(1, 1024));
    cmd->add_option("--scheduler", o->scheduler, "An existing Dask scheduler, tcp://host:port, instead of a local cluster");
    cmd->add_flag("--prepare", o->prepare, "Check the manifest and write DIR/.batch/jobs.json, run nothing (for batch/slurm_array.sh)");
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_batch(*o, g); }; });
}

}  // namespace indoormap::cli
