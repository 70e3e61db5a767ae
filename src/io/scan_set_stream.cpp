// Scan sets chunk by chunk (scan_set_stream.hpp): the headers first, then passes over the files' chunks.
#include "indoormap/io/scan_set_stream.hpp"

#include "indoormap/core/error.hpp"

#include <fmt/format.h>

#include <limits>

namespace indoormap::io {

ScanSetStream::ScanSetStream(std::vector<std::filesystem::path> files, ScanSetOptions options)
    : files_(std::move(files)), options_(std::move(options)) {
    if (files_.empty()) throw UsageError("no input files");
    for (const auto& f : files_) {
        auto reader = std::make_unique<CloudReader>(f, options_.read);
        const CloudHeader& h = reader->header();
        declared_ += h.points;
        first_scan_.push_back(skeleton_.scans.size());
        file_scans_.push_back(h.scans);
        for (Scan& s : scans_of(f, h.viewpoint, h.scans, 0)) {
            s.begin = s.end = 0;  // over the points of a pass: read_sample sets them
            skeleton_.scans.push_back(std::move(s));
        }
        if (f == files_.front()) skeleton_.points.origin = h.origin;
        whole_.push_back(reader->streamed() ? nullptr : std::move(reader));
    }
    if (skeleton_.scans.size() > std::numeric_limits<std::uint16_t>::max())
        throw UsageError(fmt::format("{} scans in the input files; at most 65535 scans are supported", skeleton_.scans.size()));
    if (!options_.viewpoints_file.empty()) apply_viewpoints(skeleton_.scans, options_.viewpoints_file);
    if (!options_.trajectory_file.empty()) skeleton_.trajectory = read_trajectory(options_.trajectory_file);
}

std::vector<std::pair<std::size_t, std::size_t>> ScanSetStream::for_each_chunk(std::size_t max_points, Context& ctx,
                                                                               const std::function<void(PointCloud&)>& fn) const {
    std::vector<std::pair<std::size_t, std::size_t>> dropped;
    const Eigen::Vector3d origin = skeleton_.points.origin;
    PointCloud chunk;
    for (std::size_t k = 0; k < files_.size(); ++k) {
        std::unique_ptr<CloudReader> opened = std::move(whole_[k]);
        CloudReader& reader = opened ? *opened : *(opened = std::make_unique<CloudReader>(files_[k], options_.read));
        const std::vector<FileScan>& scans = file_scans_[k];
        std::size_t at = 0, scan = 0;  // the file's points handed out so far; the file scan of the next one
        while (reader.next(chunk, max_points)) {
            ctx.check_cancelled();
            chunk.move_origin(origin);  // the set's, as read_scan_set's concatenation (PointCloud::append) re-expresses
            chunk.scan_id.resize(chunk.size());
            for (std::size_t i = 0; i < chunk.size(); ++i, ++at) {
                while (scan + 1 < scans.size() && at >= scans[scan].end) ++scan;
                chunk.scan_id[i] = std::uint16_t(first_scan_[k] + (scans.empty() ? 0 : scan));
            }
            fn(chunk);
        }
        dropped.emplace_back(reader.dropped_invalid(), reader.dropped_flagged());
        opened.reset();  // a whole file's points go as soon as they are handed out
    }
    return dropped;
}


namespace {

// Which points of a chunk whose first point is g0 the even sample of `keep` of `total` takes.
std::vector<bool> sample_mask(std::size_t g0, std::size_t n, std::size_t keep, std::size_t total) {
    std::vector<bool> mask(n, true);
    if (total <= keep) return mask;
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned __int128 g = g0 + i;
        mask[i] = (g + 1) * keep / total > g * keep / total;
    }
    return mask;
}

// Each scan's [begin, end) over the points, whose scan_id runs in scan order.
void set_scan_ranges(ScanSet& set) {
    for (auto& s : set.scans) s.begin = s.end = 0;
    std::size_t i = 0;
    for (std::size_t k = 0; k < set.scans.size(); ++k) {
        set.scans[k].begin = i;
        while (i < set.points.size() && set.points.scan_id[i] == k) ++i;
        set.scans[k].end = i;
    }
}

}  // namespace

SampledScanSet read_sample(const ScanSetStream& stream, std::size_t max_points, std::size_t chunk_points, Context& ctx) {
    SampledScanSet out;
    out.set = stream.skeleton();
    const std::size_t total = stream.declared_points(), keep = std::min(total, max_points);
    out.set.points.reserve(keep);
    std::size_t outside = 0;
    bool has_time = true;
    out.scan_points.assign(out.set.scans.size(), 0);
    Progress progress(ctx, "reading", total);
    const auto dropped = stream.for_each_chunk(chunk_points, ctx, [&](PointCloud& chunk) {
        if (out.points == 0) out.layout = chunk.slice(0, 1);
        out.bounds.extend(chunk.bounds());
        has_time = has_time && chunk.has_time();
        if (!out.set.trajectory.empty() && chunk.has_time())
            for (std::size_t i = 0; i < chunk.size(); ++i) outside += !out.set.trajectory.position_at(chunk.time[i]).has_value();
        const std::size_t n = chunk.size();
        for (std::size_t i = 0; i < n; ++i) ++out.scan_points[chunk.scan_id[i]];
        chunk.filter(sample_mask(out.points, n, keep, total));
        out.set.points.append(chunk);
        out.points += n;
        progress.advance(n);
    });
    for (std::size_t k = 0; k < dropped.size(); ++k) log_dropped(stream.files()[k], dropped[k].first, dropped[k].second, ctx);
    set_scan_ranges(out.set);
    if (!stream.options().trajectory_file.empty())
        check_trajectory_times(out.set.trajectory, stream.options().trajectory_file, has_time, outside, out.points, ctx);
    return out;
}

}  // namespace indoormap::io
