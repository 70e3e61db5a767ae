// Internal: the pieces of the LAS reader and writer that the LAZ codec shares — the parsed header, the
// conversion of LAS point records into a PointCloud, and the encoding of a PointCloud into LAS records. LAZ
// compresses exactly these records, so going through the same code gives the same cloud for a LAS file and
// its LAZ twin.
#pragma once

#include "indoormap/core/point_cloud.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"
#include "stream_impl.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace indoormap::io::detail {

/// Size of the fixed part of each LAS point data record format 0-10.
inline constexpr std::array<std::size_t, 11> kLasBaseSize = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

struct LasExtraBytes {
    std::string name;
    ScalarType type;
    std::size_t offset;  // from the start of the extra bytes
    double scale = 1.0, add = 0.0;
};

struct LasHeader {
    int major = 1, minor = 0;
    int format = 0;           // point data record format, without the compression bits
    bool compressed = false;  // LAZ: the format's top bits are set or a "laszip encoded" VLR is present
    std::uint16_t header_size = 0, record_length = 0;
    std::uint32_t point_offset = 0, vlr_count = 0;
    std::uint64_t count = 0;       // points declared by the header
    std::uint64_t evlr_start = 0;  // LAS 1.4: extended VLRs, 0 when none
    double scale[3] = {1, 1, 1}, offset[3] = {0, 0, 0};
    std::vector<LasExtraBytes> extras;
    // The body of the "laszip encoded" VLR (record 22204) inside the mapped file, when there is one.
    const std::byte* laszip_vlr = nullptr;
    std::size_t laszip_vlr_size = 0;
};

/// Parse and check the header and the VLRs. Throws InputError naming the file.
LasHeader parse_las_header(const MappedFile& file);

/// The points are not past the end of the file (or the extended VLRs). Throws InputError ("truncated: ...").
void check_point_data_fits(const MappedFile& file, const LasHeader& h);

/// The cloud's local origin, picked from the file's first point record.
Eigen::Vector3d las_origin(const LasHeader& header, const std::byte* first_record);

/// What only all of a file's records tell: whether its colour is 8-bit (no channel above 255: taken as it is,
/// else the top byte of 16 bits), and whether any point source id is non-zero (they are then the scan_id).
struct LasTraits {
    bool eight_bit_rgb = true;
    bool source_ids = false;
    void merge(const LasTraits& o) {
        eight_bit_rgb = eight_bit_rgb && o.eight_bit_rgb;
        source_ids = source_ids || o.source_ids;
    }
};

/// LasTraits of point records, for a reader that needs them before it converts its first chunk.
class LasTraitScan {
public:
    explicit LasTraitScan(const LasHeader& header);
    /// `count` consecutive records, `header.record_length` bytes each.
    void add(const std::byte* records, std::size_t count);
    /// True when no more records can change the traits.
    bool settled() const { return traits.source_ids && (rgb_ < 0 || !traits.eight_bit_rgb); }
    LasTraits traits;

private:
    std::size_t stride_ = 0, psid_ = 0;
    int rgb_ = -1;
};

/// Arrays a chunk by chunk reader hands from one chunk's builder to the next, to fill again instead of
/// allocating: the previous chunk (when the caller handed it back, with the same fields) and the scratch arrays.
struct LasChunkStorage {
    PointCloud cloud;
    Array<std::uint16_t> psid, rgb16;
};

/// Fills a PointCloud from LAS point records. add() may run concurrently for disjoint index ranges.
class LasCloudBuilder {
public:
    /// `first_record` is the file's first point record (it picks the cloud's local origin); null when n = 0.
    LasCloudBuilder(const LasHeader& header, std::size_t n, const std::byte* first_record);
    /// n points (a chunk of a file) in the given origin, in the arrays of `storage` (an earlier chunk's).
    LasCloudBuilder(const LasHeader& header, std::size_t n, const Eigen::Vector3d& origin, LasChunkStorage storage = {});
    /// Records [first, first + count) of the cloud, `header.record_length` bytes each, little endian.
    void add(const std::byte* records, std::size_t first, std::size_t count);
    /// The traits of the records added (all of them, for a whole file).
    LasTraits traits() const;
    /// The cloud with its colour depth and scan ids settled by `traits` (the file's), coordinates unchecked;
    /// the scratch arrays go to `spare` when given.
    PointCloud take(const LasTraits& traits, LasChunkStorage* spare = nullptr);
    /// The whole file's cloud: take(traits()) with its coordinates checked.
    CloudFile finish(const std::string& path, const ReadOptions& options, std::string encoding);

private:
    const LasHeader& h_;
    std::size_t classification_ = 15, psid_ = 18;
    int time_ = -1, rgb_ = -1;
    bool legacy_ = true;
    double shift_[3] = {0, 0, 0};
    CloudFile out_;
    Array<std::uint16_t> psid_values_;
    Array<std::uint16_t> rgb16_;  // kept until the file's colour depth is known
};

/// What a LAS or LAZ chunk by chunk reader keeps from one chunk to the next (see ChunkLayout).
class LasStorage {
public:
    explicit LasStorage(const LasTraits& traits) : traits_(traits) {}
    /// The arrays for the next chunk's builder: `chunk`'s when it is the previous chunk handed back (else it is
    /// emptied now, not once the next chunk is built), and the scratch arrays.
    LasChunkStorage take(PointCloud& chunk) {
        LasChunkStorage s{{}, std::move(spare_.psid), std::move(spare_.rgb16)};
        if (is_layout(chunk, layout_)) s.cloud = std::move(chunk);
        chunk = PointCloud{};
        return s;
    }
    /// The builder's chunk, with the file's traits; its scratch arrays are kept for the next one.
    PointCloud keep(LasCloudBuilder& builder) {
        PointCloud c = builder.take(traits_, &spare_);
        layout_ = layout_of(c);
        return c;
    }

private:
    const LasTraits& traits_;
    LasChunkStorage spare_;
    ChunkLayout layout_;
};

/// Decode the compressed points of a LAZ file (laz.cpp). Throws InputError naming the file.
CloudFile read_laz_points(const MappedFile& file, const LasHeader& header, const ReadOptions& options);

/// What the LAS writer (las_write.cpp) puts in a file: a LAS 1.4 header of format 6 (7 with colour) with its
/// VLRs, and the points as records of that format.
struct LasLayoutOut {
    int format = 6;
    std::size_t record_length = 30;
    double scale = 0.001;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};
/// The layout for points of these fields (any cloud with them: rgb picks the format, extras the record length)
/// within `bounds`: the offsets are the bounds' floor, `fields.origin` when there are none.
LasLayoutOut las_layout_for(const std::filesystem::path& path, const PointCloud& fields, const Bounds& bounds,
                            const WriteOptions& options);
/// The header and VLRs for `count` points within `bounds`; `extra_vlr` (the laszip VLR for LAZ) is appended
/// after the extra-bytes VLR.
std::vector<std::byte> las_header_bytes(const PointCloud& fields, const LasLayoutOut& layout, std::size_t count,
                                        const Bounds& bounds, const std::vector<std::byte>& extra_vlr, bool compressed);
/// Records for points [first, first + n) into `out` (n * record_length bytes).
void las_encode_records(const PointCloud& cloud, const LasLayoutOut& layout, std::size_t first, std::size_t n,
                        std::byte* out);

/// Where the LAS writer's points go after the header: records straight to the file, or LAZ-compressed.
class LasPointSink {
public:
    virtual ~LasPointSink() = default;
    /// A chunk's points (in the writer's origin, the layout's fields).
    virtual void add(const PointCloud& chunk) = 0;
    /// Whatever is still held, and whatever follows the points.
    virtual void finish() = 0;
};

/// LAZ (laz_write.cpp): the "laszip encoded" VLR the header carries for this layout.
std::vector<std::byte> laszip_vlr_for(const LasLayoutOut& layout);
/// LAZ: the sink for `count` points, made once the header is written (it writes the chunk table's offset,
/// patched by finish()). The records are compressed in chunks of 50,000 points, a batch of chunks at a time.
std::unique_ptr<LasPointSink> make_laz_sink(const LasLayoutOut& layout, std::size_t count, AtomicFile& file);

}  // namespace indoormap::io::detail
