// Reading and writing point clouds, whatever the format: the format follows the file extension
// (.ply, .pcd, .las/.laz, .xyz/.txt/.csv/.pts, .e57). LAZ is LAS with LASzip-compressed points and goes through
// the LAS reader (our own LAZ decoder, src/io/laz*.cpp); E57 is our own reader too (src/io/e57*.cpp).
//
// Files of several scans (E57: one scan per /data3D entry) are read whole: CloudFile::cloud holds every scan,
// concatenated in file order (scan_id = the scan's index in the file when there are several), and
// CloudFile::scans says where each one's points are and its viewpoint (from its pose). CloudFile::viewpoint is
// then set only when the file holds exactly one scan: a merged cloud of several scans has no single viewpoint.
// read_scan_set (scan_set_io.hpp) turns each of them into a scan of its own.
#pragma once

#include "indoormap/core/point_cloud.hpp"
#include "indoormap/core/scan_set.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace indoormap::io {

enum class CloudFormat { Ply, Pcd, Las, Xyz, E57 };

std::string_view to_string(CloudFormat f);

/// Format from the extension (.laz is CloudFormat::Las). Throws InputError for unknown extensions.
CloudFormat format_for_path(const std::filesystem::path& path);

struct ReadOptions {
    /// Points with a NaN/Inf coordinate are an error by default; with this set they are skipped (and counted).
    /// Organised PCD files (HEIGHT > 1) mark missing returns with NaN by convention: those are always skipped.
    bool drop_invalid = false;
};

/// One scan of a file that holds several (an E57 /data3D entry): its points are [begin, end) of the cloud.
struct FileScan {
    std::string name;                    ///< the scan's name in the file (E57: its name, else its guid)
    std::optional<Viewpoint> viewpoint;  ///< E57: its pose (translation = scanner position), when it has one
    std::size_t begin = 0, end = 0;
};

struct CloudFile {
    PointCloud cloud;
    std::optional<Viewpoint> viewpoint;  ///< PCD VIEWPOINT header, a "comment viewpoint" line in PLY, a one-scan E57's pose
    std::string encoding;                ///< e.g. "binary_little_endian", "ascii", "LAS 1.4 format 6", "E57 1.0"
    std::size_t dropped_invalid = 0;     ///< points skipped for non-finite coordinates
    std::size_t dropped_flagged = 0;     ///< points the file marks invalid (E57 invalid state != 0), always skipped
    std::vector<FileScan> scans;         ///< E57: every scan of the file, in order (also when there is one); else empty
};

/// Read a whole file. Throws InputError naming the file and the problem.
CloudFile read_cloud(const std::filesystem::path& path, const ReadOptions& options = {});

enum class Encoding { Binary, Ascii };

struct WriteOptions {
    Encoding encoding = Encoding::Binary;  ///< PLY and PCD; LAS and E57 are always binary, XYZ always text
    std::optional<Viewpoint> viewpoint;    ///< written as PCD VIEWPOINT / PLY "comment viewpoint" / E57 pose
    double las_scale_m = 0.001;            ///< LAS coordinate resolution [m]
    /// E57: one data3D per entry (its points [begin, end) of the cloud, its name, its viewpoint as the pose);
    /// empty: the whole cloud as one scan with `viewpoint`.
    std::vector<FileScan> scans;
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
CloudFile read_e57(const std::filesystem::path& path, const ReadOptions& options = {});
void write_e57(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options = {});

}  // namespace indoormap::io
