// Reading and writing point clouds, whatever the format: the format follows the file extension
// (.ply, .pcd, .las/.laz, .xyz/.txt/.csv/.pts). LAZ is LAS with LASzip-compressed points and goes through the
// LAS reader (our own LAZ decoder, src/io/laz*.cpp). E57 is recognised and refused with a message that says
// how to convert it.
#pragma once

#include "indoormap/core/point_cloud.hpp"
#include "indoormap/core/scan_set.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace indoormap::io {

enum class CloudFormat { Ply, Pcd, Las, Xyz };

std::string_view to_string(CloudFormat f);

/// Format from the extension (.laz is CloudFormat::Las). Throws InputError for unknown extensions and for E57
/// (with the hint).
CloudFormat format_for_path(const std::filesystem::path& path);

struct ReadOptions {
    /// Points with a NaN/Inf coordinate are an error by default; with this set they are skipped (and counted).
    /// Organised PCD files (HEIGHT > 1) mark missing returns with NaN by convention: those are always skipped.
    bool drop_invalid = false;
};

struct CloudFile {
    PointCloud cloud;
    std::optional<Viewpoint> viewpoint;  ///< PCD VIEWPOINT header, or a "comment viewpoint" line in PLY
    std::string encoding;                ///< e.g. "binary_little_endian", "ascii", "LAS 1.4 format 6"
    std::size_t dropped_invalid = 0;     ///< points skipped for non-finite coordinates
};

/// Read a whole file. Throws InputError naming the file and the problem.
CloudFile read_cloud(const std::filesystem::path& path, const ReadOptions& options = {});

enum class Encoding { Binary, Ascii };

struct WriteOptions {
    Encoding encoding = Encoding::Binary;  ///< PLY and PCD; LAS is always binary, XYZ always text
    std::optional<Viewpoint> viewpoint;    ///< written as PCD VIEWPOINT / PLY "comment viewpoint"
    double las_scale_m = 0.001;            ///< LAS coordinate resolution [m]
};

/// Write atomically (temporary file, then rename). Throws InputError if the file cannot be written.
void write_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});

// Format-specific entry points (read_cloud / write_cloud dispatch to these).
CloudFile read_ply(const std::filesystem::path& path, const ReadOptions& options = {});
void write_ply(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});
CloudFile read_pcd(const std::filesystem::path& path, const ReadOptions& options = {});
void write_pcd(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});
CloudFile read_las(const std::filesystem::path& path, const ReadOptions& options = {});
void write_las(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});
CloudFile read_xyz(const std::filesystem::path& path, const ReadOptions& options = {});
void write_xyz(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});

}  // namespace indoormap::io
