// Scan sets: several files as the scans of one building, with their viewpoints or a trajectory.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/scan_set.hpp"
#include "indoormap/io/cloud_io.hpp"

#include <filesystem>
#include <vector>

namespace indoormap::io {

/// Viewpoints file, one scan per entry, in scan order. Two forms:
///  - text: one "x y z" line per scan (optionally "x y z qw qx qy qz"); '#' starts a comment;
///  - JSON: {"viewpoints": [{"scan": "name", "position": [x, y, z], "orientation": [qw, qx, qy, qz]}, ...]}
///    or a bare array of such objects or of [x, y, z] triples.
std::vector<Viewpoint> read_viewpoints(const std::filesystem::path& path);
void write_viewpoints_json(const std::filesystem::path& path, const std::vector<Scan>& scans);

/// Trajectory text file: "time x y z [qx qy qz qw]" per line, '#' comments, sorted by time on reading.
Trajectory read_trajectory(const std::filesystem::path& path);
void write_trajectory(const std::filesystem::path& path, const Trajectory& trajectory);

/// The viewpoints file's viewpoints, one per scan, in place of the scans' own; an InputError naming the file
/// when it does not list exactly one per scan.
void apply_viewpoints(std::vector<Scan>& scans, const std::filesystem::path& viewpoints_file);

/// The scans one file contributes: itself (its `points` points, its viewpoint), or each scan it holds (E57
/// /data3D), with their viewpoints and [begin, end) over the file's points.
std::vector<Scan> scans_of(const std::filesystem::path& file, const std::optional<Viewpoint>& viewpoint,
                           const std::vector<FileScan>& file_scans, std::size_t points);
/// Logs a file's points skipped for non-finite coordinates (a warning) and flagged invalid by the file.
void log_dropped(const std::filesystem::path& file, std::size_t invalid, std::size_t flagged, Context& ctx);
/// A trajectory file's check of the points' times: an InputError naming it when the points carry no time or
/// more than half of them (`outside` of `points`) lie outside its span, a warning when some do.
void check_trajectory_times(const Trajectory& trajectory, const std::filesystem::path& file, bool has_time, std::size_t outside,
                            std::size_t points, Context& ctx);

struct ScanSetOptions {
    ReadOptions read;
    std::filesystem::path viewpoints_file;  ///< overrides viewpoints found in the files
    std::filesystem::path trajectory_file;  ///< mobile mapping poses; points need a time field
};

/// Read each file as one scan, or as each of the scans it holds (an E57 file gives one scan per /data3D entry,
/// its viewpoint from the entry's pose); files are read in parallel and concatenated in the given order, and
/// points get scan_id = their scan's index in the set. A viewpoints file must list exactly one viewpoint per
/// scan and overrides what the files say.
ScanSet read_scan_set(const std::vector<std::filesystem::path>& files, const ScanSetOptions& options, Context& ctx);

}  // namespace indoormap::io
