// indoormap convert IN... --out OUT — any readable cloud format to any writable one, scans and viewpoints kept.
//
// OUT with a cloud extension is one file: an E57 holds every scan as a data3D of its own (its pose from the
// scan's viewpoint); a PLY, PCD, LAS, LAZ or XYZ file holds one cloud, so several scans need --merge (one
// cloud, each point's scan in its scan_id field). Otherwise OUT is a folder with a file per scan (--format,
// default ply; PLY, PCD and E57 carry the viewpoint in the file) and viewpoints.json when any scan has one.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"
#include "indoormap/io/scan_set_io.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <set>

namespace indoormap::cli {

namespace {

namespace fs = std::filesystem;

struct ConvertOptions {
    ScanInput in;
    std::string out, format = "ply";
    bool merge = false, ascii = false, overwrite = false;
};

/// OUT is one file when it names a cloud format and is no existing folder.
bool is_file_target(const fs::path& out) {
    if (fs::is_directory(out)) return false;
    try {
        io::format_for_path(out);
        return true;
    } catch (const InputError&) {
        return false;
    }
}

/// A file name for a scan: its name in its file (E57), else its source file's stem; characters other than
/// letters, digits, '-', '_' and '.' become '_', never a leading dot; unique among `taken`.
std::string scan_file_stem(const Scan& s, std::size_t index, std::set<std::string>& taken) {
    std::string base = s.name.empty() ? fs::path(s.source).stem().string() : s.name;
    for (char& c : base)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
    while (!base.empty() && base.front() == '.') base.erase(base.begin());
    if (base.empty()) base = fmt::format("scan_{:03d}", index + 1);
    std::string stem = base;
    for (int k = 2; !taken.insert(stem).second; ++k) stem = fmt::format("{}_{}", base, k);
    return stem;
}

void refuse_inputs(const fs::path& out, const std::vector<fs::path>& inputs) {
    std::error_code ec;
    for (const auto& in : inputs)
        if (fs::exists(out) && fs::equivalent(in, out, ec)) throw UsageError("--out " + out.string() + ": would overwrite the input " + in.string());
}

int convert_to_file(const ConvertOptions& o, const ScanSet& set) {
    const fs::path out(o.out);
    refuse_inputs(out, o.in.paths());
    if (fs::exists(out) && !o.overwrite) throw UsageError("--out " + out.string() + ": exists (use --overwrite to replace it)");
    io::WriteOptions w;
    w.encoding = o.ascii ? io::Encoding::Ascii : io::Encoding::Binary;
    if (io::format_for_path(out) == io::CloudFormat::E57) {
        for (const auto& s : set.scans) w.scans.push_back({s.name.empty() ? fs::path(s.source).stem().string() : s.name, s.viewpoint, s.begin, s.end});
    } else if (set.scans.size() > 1 && !o.merge) {
        throw UsageError(fmt::format("--out {}: a {} file holds one cloud and the input has {} scans; give a folder for a file per "
                                     "scan, --merge for one cloud with a scan_id field, or an .e57 file",
                                     out.string(), io::lower_extension(out), set.scans.size()));
    } else if (set.scans.size() == 1) {
        w.viewpoint = set.scans.front().viewpoint;
    }
    if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
    io::write_cloud(out, set.points, w);
    std::printf("wrote %zu points of %zu scans to %s\n", set.points.size(), set.scans.size(), out.string().c_str());
    return 0;
}

int convert_to_folder(const ConvertOptions& o, const ScanSet& set) {
    const fs::path dir(o.out);
    const std::string ext = "." + o.format;
    std::set<std::string> taken;
    std::vector<std::string> names;
    for (std::size_t k = 0; k < set.scans.size(); ++k) names.push_back(scan_file_stem(set.scans[k], k, taken) + ext);
    std::vector<std::string> outputs = names;
    outputs.push_back("viewpoints.json");
    prepare_output_dir(dir, o.overwrite, o.in.paths(), outputs);
    fs::create_directories(dir);
    io::WriteOptions w;
    w.encoding = o.ascii ? io::Encoding::Ascii : io::Encoding::Binary;
    std::vector<Scan> written;
    for (std::size_t k = 0; k < set.scans.size(); ++k) {
        w.viewpoint = set.scans[k].viewpoint;
        io::write_cloud(dir / names[k], set.points.slice(set.scans[k].begin, set.scans[k].end), w);
        written.push_back(set.scans[k]);
        written.back().source = names[k];  // viewpoints.json lists them in order, by name
    }
    if (set.viewpoint_count() > 0) io::write_viewpoints_json(dir / "viewpoints.json", written);
    std::printf("wrote %zu points as %zu %s files to %s\n", set.points.size(), set.scans.size(), o.format.c_str(), dir.string().c_str());
    return 0;
}

int run_convert(const ConvertOptions& o, const GlobalOptions& g) {
    auto ctx = make_context(g);
    const bool to_file = is_file_target(o.out);
    if (!to_file) io::format_for_path(fs::path("scan." + o.format));  // an unknown --format is refused before reading
    const ScanSet set = o.in.read(*ctx);
    return to_file ? convert_to_file(o, set) : convert_to_folder(o, set);
}

}  // namespace

void add_convert(CLI::App& app, Runner* run) {
    auto o = std::make_shared<ConvertOptions>();
    auto* cmd = app.add_subcommand("convert", "Convert point clouds between formats (PLY, PCD, LAS, LAZ, XYZ, E57), scans and viewpoints kept");
    o->in.add_to(cmd);
    cmd->add_option("--out", o->out,
                    "A file (its extension names the format: an .e57 holds every scan with its pose; other formats hold one "
                    "cloud) or a folder (a file per scan, and viewpoints.json)")
        ->required();
    cmd->add_flag("--merge", o->merge, "Several scans into one PLY/PCD/LAS/LAZ/XYZ file, each point's scan in its scan_id field");
    cmd->add_option("--format", o->format, "The files' format when --out is a folder")
        ->check(CLI::IsMember({"ply", "pcd", "las", "laz", "xyz", "e57"}))
        ->capture_default_str();
    cmd->add_flag("--ascii", o->ascii, "PLY and PCD as text (binary by default)");
    cmd->add_flag("--overwrite", o->overwrite, "Replace an existing --out file, or files in a non-empty --out folder");
    cmd->callback([o, run] { *run = [o](const GlobalOptions& g) { return run_convert(*o, g); }; });
}

}  // namespace indoormap::cli
