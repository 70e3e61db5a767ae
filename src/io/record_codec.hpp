// Internal: one description of a binary or text point record, used by the PLY and PCD readers and writers.
// A reader fills a list of Column (where each property goes), then decodes all records column by column.
#pragma once

#include "binary.hpp"
#include "indoormap/io/file.hpp"
#include "stream_impl.hpp"

#include <charconv>
#include <string>
#include <vector>

namespace indoormap::io::detail {

enum class Target { X, Y, Z, Intensity, Red, Green, Blue, RgbPacked, Time, ScanId, Classification, Extra, Skip };

struct Column {
    std::string name;
    ScalarType type = ScalarType::Float32;
    std::size_t offset = 0;  ///< byte offset in the record (binary)
    Target target = Target::Skip;
    int extra_index = -1;    ///< index into PointCloud::extra for Target::Extra
};

/// Map a property name (PLY, PCD, text header) to its destination.
Target target_for_name(std::string_view name);

/// Creates the cloud's optional arrays and extra fields for these columns, sized n.
void prepare_cloud(PointCloud& cloud, std::vector<Column>& columns, std::size_t n);

/// The origin for a cloud whose first record is `record` (see local_origin_for).
Eigen::Vector3d origin_of_record(const std::byte* record, const std::vector<Column>& columns, bool swap);

/// Decode n fixed-size records starting at `base` into points [first, first + n) of the cloud (already sized).
/// Coordinates become local to cloud.origin; 16-bit and float colour channels are scaled to 8 bits.
void decode_records(const std::byte* base, std::size_t stride, std::size_t first, std::size_t n,
                    const std::vector<Column>& columns, bool swap, PointCloud& cloud);

/// Read n records of `stride` bytes from the file at `offset` into the (sized) cloud: the origin from the
/// first record, then chunks read with pread and decoded in parallel blocks.
void decode_binary_body(const MappedFile& file, std::size_t offset, std::size_t stride, std::size_t n,
                        const std::vector<Column>& columns, bool swap, PointCloud& cloud);

/// Readies `chunk` for `count` records of the `source` columns: the reader's previous chunk handed back (its
/// fields `layout`) is refilled in place — every column overwrites its array whole, colour channels the records
/// lack are cleared —, anything else is replaced by a fresh cloud (prepare_cloud numbering the extra fields of
/// `columns`, a copy of `source`; `layout` then becomes its fields). Chunk-by-chunk reading then allocates one
/// chunk's memory, not one per chunk.
void prepare_chunk(PointCloud& chunk, const std::vector<Column>& source, std::vector<Column>& columns, ChunkLayout& layout,
                   std::size_t count);

/// Store one value (already parsed from text) of record i.
void set_value(PointCloud& cloud, const Column& c, std::size_t i, double v);

/// Store the values (already parsed from text, one per column) of record i; record 0's coordinates first set
/// the cloud's origin.
void set_text_record(PointCloud& cloud, const std::vector<Column>& columns, std::size_t i, const std::vector<double>& values);

/// Columns a writer emits for this cloud, in order, with types (x/y/z float, or double when the origin is
/// far from zero so that world coordinates keep their precision). Offsets are filled for a packed record.
std::vector<Column> columns_for_cloud(const PointCloud& cloud, std::size_t& record_size);

/// Value of column c for point i, in world units for coordinates.
double get_value(const PointCloud& cloud, const Column& c, std::size_t i);

/// Encode n records starting at point `first` into `out` (record_size bytes each, host little endian).
void encode_records(const PointCloud& cloud, const std::vector<Column>& columns, std::size_t record_size,
                    std::size_t first, std::size_t n, std::byte* out);

/// Append the text form of v: integers plainly, coordinates with 0.1 mm resolution, others shortest; a
/// packed colour column of float type is written as the float with the colour's bits (PCL's convention).
void append_number(std::string& out, double v, const Column& c);

/// Write every point as one text line of the columns, space separated, after `prefix` (a header).
void write_text_rows(AtomicFile& f, const PointCloud& cloud, const std::vector<Column>& columns, std::string prefix = {});

/// Write every point as a binary record (host little endian) in chunks.
void write_binary_records(AtomicFile& f, const PointCloud& cloud, const std::vector<Column>& columns, std::size_t record_size);

/// A format whose file is a text header, then one record per point (PLY, PCD).
struct RecordFileFormat {
    /// The columns written for a cloud of these fields, offsets filled for a packed record of record_size bytes.
    std::vector<Column> (*columns)(const PointCloud& fields, std::size_t& record_size);
    /// The header for `count` points of these columns.
    std::string (*header)(const std::vector<Column>& columns, std::size_t count, const WriteOptions& options);
};

/// The format's streaming writer (record_write.cpp): binary records, or text rows for Encoding::Ascii.
std::unique_ptr<CloudWriter::Impl> make_record_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                      std::size_t count, const WriteOptions& options,
                                                      RecordFileFormat format);

}  // namespace indoormap::io::detail
