// Scan sets too large to hold: the files of a building read chunk by chunk, as read_scan_set would read them
// (same points, order, origin and scan_id), in passes (docs/streaming.md).
#pragma once

#include "indoormap/io/cloud_stream.hpp"
#include "indoormap/io/scan_set_io.hpp"

#include <functional>

namespace indoormap::io {

class ScanSetStream {
public:
    /// Reads every file's header, the viewpoints and the trajectory file; throws as read_scan_set does.
    ScanSetStream(std::vector<std::filesystem::path> files, ScanSetOptions options);

    /// Records the files declare, together (points read may be fewer: dropped invalid ones).
    std::size_t declared_points() const { return declared_; }
    /// The scans (viewpoints, sources, names; begin = end = 0) and the trajectory, without points.
    const ScanSet& skeleton() const { return skeleton_; }
    const std::vector<std::filesystem::path>& files() const { return files_; }
    const ScanSetOptions& options() const { return options_; }

    /// One pass: calls fn(chunk) for every chunk of at most max_points points, in order; chunk.scan_id is the
    /// point's scan in skeleton().scans and coordinates are relative to the first file's origin, as in
    /// read_scan_set's cloud. Returns each file's points dropped (non-finite, flagged invalid).
    std::vector<std::pair<std::size_t, std::size_t>> for_each_chunk(std::size_t max_points, Context& ctx,
                                                                    const std::function<void(PointCloud& chunk)>& fn) const;

private:
    std::vector<std::filesystem::path> files_;
    ScanSetOptions options_;
    ScanSet skeleton_;
    std::vector<std::size_t> first_scan_;           // per file: its first scan in skeleton_.scans
    std::vector<std::vector<FileScan>> file_scans_;  // per file: its scans (E57), empty for one-scan files
    // Readers of files read whole (CloudReader::streamed false) opened for their header, kept for the first pass
    // so such a file is not read twice.
    mutable std::vector<std::unique_ptr<CloudReader>> whole_;
    std::size_t declared_ = 0;
};

/// A uniform sample of a scan set, and what a pass over all of it learnt.
struct SampledScanSet {
    ScanSet set;                 ///< the sample: every scan's points in order, scans' [begin, end) over them
    std::size_t points = 0;      ///< points read (all of them, not only the sample's)
    std::vector<std::size_t> scan_points;  ///< points read of each scan (set.scans' order)
    Bounds bounds;               ///< world bounds of all points read
    PointCloud layout;           ///< the first point read: the fields and origin every chunk has (empty without points)
};

/// One pass over the stream keeping at most `max_points` points, evenly spread over the input order (point g of
/// the declared total N is kept when floor((g + 1) · max / N) > floor(g · max / N)); all points when there are
/// no more. Warns about dropped points and checks the trajectory as read_scan_set does.
SampledScanSet read_sample(const ScanSetStream& stream, std::size_t max_points, std::size_t chunk_points, Context& ctx);

}  // namespace indoormap::io
