// Internal: the implementations behind CloudReader and CloudWriter. A format that streams provides its own
// (make_*_reader / make_*_writer); the others use the whole-file ones (read everything, hand out slices;
// gather everything, write at commit).
#pragma once

#include "indoormap/io/cloud_stream.hpp"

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
    virtual ~Impl() = default;
    virtual void append(const PointCloud& chunk) = 0;
    virtual void commit() = 0;
};

namespace detail {

std::unique_ptr<CloudReader::Impl> make_whole_file_reader(const std::filesystem::path& path, const ReadOptions& options);
std::unique_ptr<CloudWriter::Impl> make_whole_file_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                          const WriteOptions& options);

}  // namespace detail
}  // namespace indoormap::io
