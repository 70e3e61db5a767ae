// indoormap export-ifc RUN_DIR --out building.ifc — the IFC4 model of a finished run, rebuilt from its files
// (storeys.json, walls.geojson, openings.geojson, rooms.json, rooms.geojson, navgraph.json): the same bytes
// `indoormap run` writes as RUN_DIR/building.ifc when --out has that file name.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/outputs/ifc.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct ExportIfcOptions {
    std::string run_dir, out;
    bool overwrite = false;
};

int run_export_ifc(const ExportIfcOptions& o, const GlobalOptions&) {
    namespace fs = std::filesystem;
    const fs::path out(o.out), dir(o.run_dir);
    if (fs::is_directory(out)) throw UsageError("--out " + o.out + ": is a folder (give the IFC file's path)");
    if (!out.parent_path().empty() && !fs::is_directory(out.parent_path()))
        throw UsageError("--out " + o.out + ": the folder " + out.parent_path().string() + " does not exist");
    if (fs::exists(out)) {
        std::error_code ec;
        for (const char* f : {"storeys.json", "walls.geojson", "openings.geojson", "rooms.json", "rooms.geojson", "navgraph.json"})
            if (fs::equivalent(out, dir / f, ec)) throw UsageError("--out " + o.out + ": would overwrite the input " + (dir / f).string());
        if (!o.overwrite) throw UsageError("--out " + o.out + ": exists (use --overwrite to replace it)");
    }
    const outputs::BimInput in = outputs::read_bim_input(dir);
    const outputs::IfcCounts n = outputs::write_ifc(out, in);
    std::printf("%s: %zu storeys, %zu walls, %zu openings (%zu doors and %zu windows in them), %zu doors between rooms, %zu spaces, "
                "%zu space boundaries, %zu stairs\n",
                o.out.c_str(), n.storeys, n.walls, n.openings, n.doors - in.doors.size(), n.windows, in.doors.size(), n.spaces,
                n.boundaries, n.stairs);
    return 0;
}

}  // namespace

void add_export_ifc(CLI::App& app, Runner* run) {
    auto o = std::make_shared<ExportIfcOptions>();
    auto* cmd = app.add_subcommand("export-ifc", "IFC4 model (walls, openings, doors, windows, spaces, stairs) of a finished run, from its files");
    cmd->add_option("run_dir", o->run_dir, "Output folder of `indoormap run`")->required();
    cmd->add_option("--out", o->out, "IFC file to write (STEP, IFC4)")->required();
    cmd->add_flag("--overwrite", o->overwrite, "Replace --out when it exists");
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_export_ifc(*o, g); }; });
}

}  // namespace indoormap::cli
