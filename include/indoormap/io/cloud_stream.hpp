// Point clouds chunk by chunk: a reader that hands out a file's points in file order, a few million at a time,
// and a writer that takes them in the same way, so a run never holds more than one chunk of the raw points
// (docs/streaming.md).
//
// CloudReader gives exactly the points read_cloud would give, in the same order, with the same origin and
// fields, only split into chunks. CloudWriter writes exactly the bytes write_cloud would write for the
// concatenation of its chunks.
#pragma once

#include "indoormap/io/cloud_io.hpp"

#include <cstddef>
#include <filesystem>
#include <memory>

namespace indoormap::io {

/// What a file says before its points are read.
struct CloudHeader {
    std::size_t points = 0;              ///< records the file declares (points read may be fewer: dropped invalid ones)
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< the origin every chunk is expressed in (as read_cloud's)
    std::optional<Viewpoint> viewpoint;  ///< as CloudFile::viewpoint
    std::string encoding;                ///< as CloudFile::encoding
    std::vector<FileScan> scans;         ///< as CloudFile::scans (begin/end over the points as read)
};

class CloudReader {
public:
    /// Opens the file and reads its header. Throws InputError naming the file and the problem.
    explicit CloudReader(const std::filesystem::path& path, const ReadOptions& options = {});
    ~CloudReader();
    CloudReader(const CloudReader&) = delete;
    CloudReader& operator=(const CloudReader&) = delete;

    const CloudHeader& header() const;
    /// The next at most `max_points` points (max_points > 0) in file order into `chunk` (replaced: same origin
    /// and fields for every chunk, scan_id as read_cloud sets it). Returns false, with chunk empty, at the end.
    bool next(PointCloud& chunk, std::size_t max_points);
    /// Points skipped so far for non-finite coordinates (ReadOptions::drop_invalid) or flagged invalid by the file.
    std::size_t dropped_invalid() const;
    std::size_t dropped_flagged() const;
    /// True when the format is read chunk by chunk; false when the whole file is read first and handed out in
    /// slices (ascii PLY and PCD, binary_compressed PCD): memory then grows with the file.
    bool streamed() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

class CloudWriter {
public:
    /// Opens a temporary file beside `path` (nothing is at `path` until commit). `layout`: a cloud with the fields
    /// and the origin every chunk is written with, its points not written (give it a point: a cloud without points
    /// has no optional fields, only extra ones, and then the first chunk with points settles the optional fields);
    /// `count`: the points that will be appended; `bounds`: their world bounds, as cloud.bounds() gives them for
    /// their concatenation in the layout's origin (LAS and LAZ: the header's offsets come from them, its bounds
    /// from the points; other formats ignore them).
    /// Throws InputError when the file cannot be created.
    CloudWriter(const std::filesystem::path& path, const PointCloud& layout, std::size_t count, const Bounds& bounds,
                const WriteOptions& options = {});
    ~CloudWriter();  ///< removes the temporary file unless committed
    CloudWriter(const CloudWriter&) = delete;
    CloudWriter& operator=(const CloudWriter&) = delete;

    /// Append points, in any origin: coordinates are re-expressed in the layout's, as PointCloud::append does.
    /// Every chunk with points must have the layout's fields (a layout without points: its extra fields and the
    /// first chunk's optional ones), else std::logic_error; a chunk without points may have any. LAS/LAZ:
    /// std::logic_error for a point outside `bounds`.
    void append(const PointCloud& chunk);
    /// Finishes the file and renames it into place. Throws std::logic_error when fewer or more than `count`
    /// points were appended. The file then holds the bytes write_cloud writes for the chunks' concatenation.
    void commit();
    /// True when the format is written chunk by chunk (PLY, PCD, LAS, LAZ: memory stays within a few chunks);
    /// false when the chunks are gathered and written at commit (XYZ, E57).
    bool streamed() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace indoormap::io
