// Internal: the implementations behind CloudReader and CloudWriter. A format that streams provides its own
// (make_*_reader / make_*_writer); the others use the whole-file ones (read everything, hand out slices;
// gather everything, write at commit). A streaming writer is also the format's write_cloud (write_as_one_chunk),
// so a format has one writer.
#pragma once

#include "indoormap/io/cloud_stream.hpp"

#include <memory>
#include <string>

namespace indoormap::io {

struct CloudReader::Impl {
    CloudHeader header;
    std::size_t dropped_invalid = 0, dropped_flagged = 0;
    bool streamed = false;
    virtual ~Impl() = default;
    virtual bool next(PointCloud& chunk, std::size_t max_points) = 0;
};

struct CloudWriter::Impl {
    std::size_t count = 0, appended = 0;
    bool streamed = false, committed = false;
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< the layout's: every chunk reaches append() in it
    std::string extras;                                ///< the layout's extra fields (fields_of's form)
    std::string fields;  ///< the layout's fields, or the first chunk with points' for a layout without points
    virtual ~Impl() = default;
    /// A chunk with points, expressed in `origin`, with the fields of the first one (checked by CloudWriter).
    virtual void append(const PointCloud& chunk) = 0;
    virtual void commit() = 0;
};

namespace detail {

/// A reader that decodes the file's records a chunk at a time. next() checks each chunk's coordinates as
/// read_cloud checks the whole cloud's (dropping or refusing non-finite points) and goes on past chunks that
/// dropping left empty, so that only the end of the file gives an empty chunk.
class StreamedReader : public CloudReader::Impl {
public:
    /// `drop`: skip non-finite points (ReadOptions::drop_invalid, or the format's convention) instead of refusing.
    StreamedReader(std::string path, bool drop);
    bool next(PointCloud& chunk, std::size_t max_points) final;

protected:
    /// Records [first, first + count) of the file into `chunk` (replaced), count > 0, first + count <=
    /// header.points, called with consecutive ranges in file order.
    virtual void decode(PointCloud& chunk, std::size_t first, std::size_t count) = 0;
    const std::string& path() const { return path_; }

private:
    std::string path_;
    bool drop_ = false;
    std::size_t at_ = 0;
};

/// The fields of a chunk (names and extra types), by which a reader knows the chunk a caller hands back to
/// next() is its own previous one, whose arrays it can fill again instead of allocating new ones: reading a
/// file chunk by chunk then allocates one chunk's memory, not one per chunk.
struct ChunkLayout {
    std::vector<std::string> names;
    std::vector<ScalarType> extra_types;
    bool operator==(const ChunkLayout&) const = default;
};
ChunkLayout layout_of(const PointCloud& chunk);
/// True when `chunk` is not empty and has exactly these fields.
bool is_layout(const PointCloud& chunk, const ChunkLayout& layout);

// The formats' streaming readers: null when the file's encoding is not read chunk by chunk (the whole-file
// reader then serves it). They throw InputError, as read_cloud does, for what the header already shows.
std::unique_ptr<CloudReader::Impl> make_ply_reader(const std::filesystem::path& path, const ReadOptions& options);
std::unique_ptr<CloudReader::Impl> make_pcd_reader(const std::filesystem::path& path, const ReadOptions& options);
std::unique_ptr<CloudReader::Impl> make_las_reader(const std::filesystem::path& path, const ReadOptions& options);
std::unique_ptr<CloudReader::Impl> make_e57_reader(const std::filesystem::path& path, const ReadOptions& options);
std::unique_ptr<CloudReader::Impl> make_xyz_reader(const std::filesystem::path& path, const ReadOptions& options);

/// Refuses a file whose first bytes say it is another format than its extension (as read_cloud does).
void sniff(const std::filesystem::path& path, CloudFormat claimed);

std::unique_ptr<CloudReader::Impl> make_whole_file_reader(const std::filesystem::path& path, const ReadOptions& options);
std::unique_ptr<CloudWriter::Impl> make_whole_file_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                          const WriteOptions& options);

// The streaming writers. Each one writes its header when the first chunk with points shows the fields (or at
// commit, from the layout, when no point comes), then every chunk as it is appended. Only the fields and the
// origin of `layout` are used.
std::unique_ptr<CloudWriter::Impl> make_ply_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                   std::size_t count, const WriteOptions& options);  // ply.cpp
std::unique_ptr<CloudWriter::Impl> make_pcd_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                   std::size_t count, const WriteOptions& options);  // pcd.cpp
/// LAS, or LAZ for a .laz path (las_write.cpp).
std::unique_ptr<CloudWriter::Impl> make_las_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                   std::size_t count, const Bounds& bounds, const WriteOptions& options);

/// write_cloud through a format's streaming writer: the whole cloud as one chunk, then commit.
void write_as_one_chunk(std::unique_ptr<CloudWriter::Impl> writer, const PointCloud& cloud);

}  // namespace detail
}  // namespace indoormap::io
