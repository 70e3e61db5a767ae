#include "binary.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <functional>

#include <cstdio>

namespace indoormap::io {

namespace detail {

std::size_t check_finite(PointCloud& cloud, const std::string& path, bool drop, std::size_t first_index, bool whole_file) {
    const std::size_t n = cloud.size();
    const float* x = cloud.x.data();
    const float* y = cloud.y.data();
    const float* z = cloud.z.data();
    // x*0 is NaN exactly when x is NaN or infinite: one branch-free test per point that vectorises.
    const std::size_t bad = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, 1 << 16), std::size_t(0),
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t acc) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) acc += (x[i] * 0.0f + y[i] * 0.0f + z[i] * 0.0f) != 0.0f;
            return acc;
        },
        std::plus<>());
    if (bad == 0) return 0;
    if (!drop) {
        for (std::size_t i = 0; i < n; ++i) {
            if (!(std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]) && std::isfinite(cloud.z[i]))) {
                throw InputError(path, fmt::format("point {} has a non-finite coordinate ({} {} {}); {} such points "
                                                   "in {} (--drop-invalid skips them)",
                                                   first_index + i, cloud.x[i], cloud.y[i], cloud.z[i], bad,
                                                   whole_file ? "all" : "its chunk"));
            }
        }
    }
    std::vector<bool> keep(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]) && std::isfinite(cloud.z[i]);
    cloud.filter(keep);
    return bad;
}

Eigen::Vector3d pick_origin(double x, double y, double z) { return local_origin_for({x, y, z}); }

}  // namespace detail

std::string_view to_string(CloudFormat f) {
    switch (f) {
        case CloudFormat::Ply: return "PLY";
        case CloudFormat::Pcd: return "PCD";
        case CloudFormat::Las: return "LAS";
        case CloudFormat::Xyz: return "XYZ";
        case CloudFormat::E57: return "E57";
    }
    return "?";
}

CloudFormat format_for_path(const std::filesystem::path& path) {
    const std::string ext = lower_extension(path);
    if (ext == "ply") return CloudFormat::Ply;
    if (ext == "pcd") return CloudFormat::Pcd;
    if (ext == "las" || ext == "laz") return CloudFormat::Las;  // LAZ is LAS with compressed points
    if (ext == "xyz" || ext == "txt" || ext == "csv" || ext == "pts" || ext == "asc") return CloudFormat::Xyz;
    if (ext == "e57") return CloudFormat::E57;
    throw InputError(path.string(), "unknown point-cloud format '." + ext +
                                        "' (expected .ply, .pcd, .las, .laz, .e57, .xyz, .txt, .csv or .pts)");
}

namespace detail {
// A file whose first bytes say it is another format than its extension claims is refused early.
void sniff(const std::filesystem::path& path, CloudFormat claimed) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return;  // the reader reports the real reason
    char head[16] = {};
    const std::size_t n = std::fread(head, 1, sizeof head, f);
    std::fclose(f);
    const std::string_view h(head, n);
    if (claimed != CloudFormat::E57 && h.starts_with("ASTM-E57"))
        throw InputError(path.string(), "content is E57 but the extension says " + std::string(to_string(claimed)) +
                                            "; rename it to .e57");
    if (claimed != CloudFormat::Las && h.starts_with("LASF"))
        throw InputError(path.string(), "content is LAS but the extension says " + std::string(to_string(claimed)) +
                                            "; rename it to .las");
    if (claimed != CloudFormat::Ply && h.starts_with("ply\n"))
        throw InputError(path.string(), "content is PLY but the extension says " + std::string(to_string(claimed)) +
                                            "; rename it to .ply");
}
}  // namespace detail

CloudFile read_cloud(const std::filesystem::path& path, const ReadOptions& options) {
    const CloudFormat f = format_for_path(path);
    detail::sniff(path, f);
    switch (f) {
        case CloudFormat::Ply: return read_ply(path, options);
        case CloudFormat::Pcd: return read_pcd(path, options);
        case CloudFormat::Las: return read_las(path, options);
        case CloudFormat::Xyz: return read_xyz(path, options);
        case CloudFormat::E57: return read_e57(path, options);
    }
    throw InputError(path.string(), "unsupported format");
}

void write_cloud(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
    cloud.check_consistent();
    switch (format_for_path(path)) {
        case CloudFormat::Ply: return write_ply(path, cloud, options);
        case CloudFormat::Pcd: return write_pcd(path, cloud, options);
        case CloudFormat::Las: return write_las(path, cloud, options);
        case CloudFormat::Xyz: return write_xyz(path, cloud, options);
        case CloudFormat::E57: return write_e57(path, cloud, options);
    }
}

}  // namespace indoormap::io
