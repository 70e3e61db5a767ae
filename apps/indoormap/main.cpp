// indoormap — indoor point clouds to walls, rooms and navigation networks.
// Exit codes: 0 ok, 1 bad input, 2 bad usage, 3 internal error, 130 interrupted.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_io.hpp"

#include <cstdio>
#include <exception>

namespace indoormap::cli {

std::unique_ptr<Context> make_context(const GlobalOptions& g) {
    ContextOptions o;
    o.threads = g.threads;
    o.log_level = g.quiet ? spdlog::level::warn : g.verbose ? spdlog::level::debug : spdlog::level::info;
    if (g.quiet || g.progress == "none") o.progress = ProgressStyle::None;
    else if (g.progress == "bar") o.progress = ProgressStyle::Bar;
    else if (g.progress == "lines") o.progress = ProgressStyle::Lines;
    return std::make_unique<Context>(o);
}

void ScanInput::add_to(CLI::App* cmd) {
    cmd->add_option("files", files, "Point-cloud files (PLY, PCD, LAS, E57, XYZ/TXT/CSV/PTS), one scan each (E57: one per data3D)")->required();
    cmd->add_option("--viewpoints", viewpoints, "Viewpoints file: one 'x y z' line per scan, or JSON");
    cmd->add_option("--trajectory", trajectory, "Trajectory file: 'time x y z [qx qy qz qw]' per line");
    cmd->add_flag("--drop-invalid", drop_invalid, "Skip points with NaN/Inf coordinates instead of failing");
}

io::ScanSetOptions ScanInput::options() const {
    io::ScanSetOptions so;
    so.read.drop_invalid = drop_invalid;
    so.viewpoints_file = viewpoints;
    so.trajectory_file = trajectory;
    return so;
}

ScanSet ScanInput::read(Context& ctx) const { return io::read_scan_set(paths(), options(), ctx); }

}  // namespace indoormap::cli

int main(int argc, char** argv) {
    using namespace indoormap;
    CLI::App app{"indoormap: indoor point clouds to wall segments, floor plans, 3D rooms and navigation networks"};
    app.set_version_flag("--version", std::string("indoormap ") + INDOORMAP_VERSION);
    app.require_subcommand(1);
    app.fallthrough();
    cli::GlobalOptions g;
    app.add_option("--threads", g.threads, "Worker threads (0 = all cores); results do not depend on it")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("-q,--quiet", g.quiet, "Only warnings and errors; no progress");
    app.add_flag("-v,--verbose", g.verbose, "Debug messages");
    app.add_option("--progress", g.progress, "Progress display: auto (bar on a terminal), bar, lines, none")
        ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));

    cli::Runner run;
    cli::add_info(app, &run);
    cli::add_synth(app, &run);
    cli::add_preprocess(app, &run);
    cli::add_walls(app, &run);
    cli::add_eval(app, &run);
    cli::add_rooms(app, &run);
    cli::add_compare(app, &run);
    cli::add_navgraph(app, &run);
    cli::add_run(app, &run);
    cli::add_convert(app, &run);
    cli::add_export_ifc(app, &run);
    cli::add_batch(app, &run);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }
    install_interrupt_handler();
    try {
        return run(g);
    } catch (const InputError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    } catch (const UsageError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    } catch (const Cancelled&) {
        std::fprintf(stderr, "interrupted\n");
        return 130;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "error: out of memory\n");
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "internal error: %s\n", e.what());
        return 3;
    }
}
