// The CLI is a thin layer: each subcommand lives in cmd_<name>.cpp, registers its options on the app and
// returns the function that runs it.
#pragma once

#include "indoormap/core/context.hpp"

#include <CLI/CLI.hpp>

#include <functional>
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

using Runner = std::function<int(const GlobalOptions&)>;

/// Each add_* registers a subcommand on `app` and sets *run to its action when it is selected.
void add_info(CLI::App& app, Runner* run);
void add_synth(CLI::App& app, Runner* run);

}  // namespace indoormap::cli
