// The CLI is a thin layer: each subcommand lives in cmd_<name>.cpp, registers its options on the app and
// returns the function that runs it.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/pipeline/output_dir.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>
#include <memory>

namespace indoormap::cli {

/// Options every subcommand shares (set on the top-level app).
struct GlobalOptions {
    int threads = 0;
    bool quiet = false;
    bool verbose = false;
    std::string progress = "auto";
};

std::unique_ptr<Context> make_context(const GlobalOptions& g);

using pipeline::prepare_output_dir;

/// The inputs of every command that reads scans: files, their viewpoints or trajectory.
struct ScanInput {
    std::vector<std::string> files;
    std::string viewpoints, trajectory;
    bool drop_invalid = false;
    void add_to(CLI::App* cmd);
    std::vector<std::filesystem::path> paths() const { return {files.begin(), files.end()}; }
    io::ScanSetOptions options() const;
    ScanSet read(Context& ctx) const;
};

using Runner = std::function<int(const GlobalOptions&)>;

/// Each add_* registers a subcommand on `app` and sets *run to its action when it is selected.
void add_info(CLI::App& app, Runner* run);
void add_synth(CLI::App& app, Runner* run);
void add_preprocess(CLI::App& app, Runner* run);
void add_walls(CLI::App& app, Runner* run);
void add_eval(CLI::App& app, Runner* run);
void add_rooms(CLI::App& app, Runner* run);
void add_compare(CLI::App& app, Runner* run);
void add_navgraph(CLI::App& app, Runner* run);
void add_run(CLI::App& app, Runner* run);
void add_convert(CLI::App& app, Runner* run);
void add_export_ifc(CLI::App& app, Runner* run);
void add_batch(CLI::App& app, Runner* run);

}  // namespace indoormap::cli
