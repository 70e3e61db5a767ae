// Internal: the pieces of an E57 file (ASTM E2807) that the reader and the writer share.
//
// An E57 file is a sequence of 1,024-byte pages, each ending in the CRC-32C of its first 1,020 bytes (stored
// big-endian). Offsets in the file are either physical (counting the checksums) or logical (as if the
// checksums were cut out). The 48-byte file header points at the XML section, which describes the scans
// (/data3D); each scan's points live in a binary CompressedVector section of packets that carry one
// bytestream per prototype field, its values bit-packed back to back.
#pragma once

#include "indoormap/core/scan_set.hpp"
#include "indoormap/io/file.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace indoormap::io::e57 {

constexpr std::size_t kPageSize = 1024;
constexpr std::size_t kPagePayload = 1020;  // bytes of a page before its checksum
constexpr std::size_t kFileHeaderSize = 48;
constexpr std::size_t kSectionHeaderSize = 32;
constexpr std::size_t kMaxPacketSize = 65536;

/// CRC-32C (Castagnoli) as E57 stores it per page; uses the SSE 4.2 instruction when the CPU has it.
std::uint32_t crc32c(const std::byte* data, std::size_t n);

inline std::uint64_t physical_to_logical(std::uint64_t physical) {
    return physical / kPageSize * kPagePayload + physical % kPageSize;
}
inline std::uint64_t logical_to_physical(std::uint64_t logical) {
    return logical / kPagePayload * kPageSize + logical % kPagePayload;
}

/// The pages of a mapped E57 file, read in logical offsets. Each page's checksum is verified when a read
/// first touches it (so that the checksums cost no pass of their own over a large file), and
/// check_all_pages() verifies the rest: call it before trusting a result, and when decoding failed, since a
/// damaged page is the better explanation of whatever went wrong after it.
class PagedFile {
public:
    /// Checks the file header (signature, version, length, page size). Throws InputError naming the file.
    explicit PagedFile(const MappedFile& file);

    const std::string& path() const { return file_.path(); }
    std::uint64_t logical_size() const { return logical_size_; }
    std::uint64_t xml_offset() const { return xml_logical_offset_; }
    std::uint64_t xml_length() const { return xml_length_; }

    /// Logical offset of a physical one the file gives for `what`; throws when it points into a checksum
    /// or past the end of the file.
    std::uint64_t to_logical(std::uint64_t physical, std::string_view what) const;

    /// Copies logical bytes [logical, logical + n); throws InputError when they run past the end. Safe to
    /// call from several threads.
    void read(std::uint64_t logical, std::size_t n, std::byte* dst) const;

    /// Whole pages [first, first + count) copied to `out` (count * 1,024 bytes), their checksums verified.
    void read_pages(std::size_t first, std::size_t count, std::vector<std::byte>& out) const;

    /// Throws InputError naming the lowest page whose CRC-32C does not match, if any.
    void check_all_pages() const;
    /// True once a read has met a page whose checksum does not match (check_all_pages then names the lowest).
    bool damage_seen() const { return damage_seen_.load(std::memory_order_relaxed); }

private:
    void check_header();
    void verify_page(std::size_t page, const std::byte* bytes) const;  // bytes: the page's 1,024

    const MappedFile& file_;
    std::uint64_t physical_size_ = 0, logical_size_ = 0;
    std::uint64_t xml_logical_offset_ = 0, xml_length_ = 0;
    // Per page: 0 not verified yet, 1 good, 2 damaged. Written by whichever thread verifies it first.
    std::unique_ptr<std::atomic<std::uint8_t>[]> page_state_;
    mutable std::atomic<bool> damage_seen_{false};
};

/// Many nearby reads served by one: the pages holding logical [begin, end) read at once (a batch of records
/// finds all its bytestreams in a few consecutive packets, so one read replaces one per field).
class PageWindow {
public:
    void load(const PagedFile& file, std::uint64_t begin, std::uint64_t end);
    /// As PagedFile::read: from the window when the bytes lie in it, else from the file.
    void read(const PagedFile& file, std::uint64_t logical, std::size_t n, std::byte* dst) const;

private:
    std::vector<std::byte> pages_;
    std::uint64_t begin_ = 0, end_ = 0;  // logical bytes the window holds
    std::size_t first_page_ = 0;
};

enum class FieldKind { Float, Integer, ScaledInteger };

/// One leaf of a CompressedVector's prototype: one bytestream of bit-packed values.
struct Field {
    std::string name;  ///< as in the XML, with a namespace prefix if any ("cartesianX", "nor:normalX")
    FieldKind kind = FieldKind::Float;
    unsigned bits = 64;  ///< bits per value: 32 or 64 for Float, ceil(log2(max - min + 1)) for integers
    std::int64_t minimum = 0, maximum = 0;  ///< integers: the raw value is minimum + the packed bits
    double scale = 1.0, offset = 0.0;       ///< ScaledInteger: value = raw * scale + offset
};

/// What the XML says about one /data3D entry.
struct ScanHeader {
    std::string name;                    ///< its "name" (or guid when unnamed)
    std::optional<Viewpoint> pose;       ///< its pose: file frame = rotation * scan frame + translation
    std::uint64_t section_offset = 0;    ///< physical offset of its points' CompressedVector section
    std::uint64_t record_count = 0;
    std::vector<Field> fields;           ///< prototype leaves in bytestream order
    double color_min[3] = {0, 0, 0}, color_max[3] = {255, 255, 255};  ///< colorLimits, else the fields' range
};

/// Parses the XML section; throws InputError (naming `path`) for malformed XML or a scan it cannot read.
std::vector<ScanHeader> parse_xml(std::string_view xml, const std::string& path);

/// Where bytes [stream_begin, stream_begin + size) of one bytestream sit in the file (logical offset).
struct StreamPiece {
    std::uint64_t stream_begin = 0;
    std::uint64_t logical = 0;
    std::uint32_t size = 0;
};

/// The bytestreams of one CompressedVector: per field the file pieces that concatenate to its stream.
struct ByteStreams {
    std::vector<std::vector<StreamPiece>> pieces;
    std::vector<std::uint64_t> size;  ///< bytes per stream
};

/// Walks the section's data packets (skipping index and empty packets) until every bytestream holds the
/// bytes of `scan.record_count` records. Throws InputError for a bad section header, a packet that lies
/// about its length or runs out of the section, and streams that end early.
ByteStreams locate_bytestreams(const PagedFile& file, const ScanHeader& scan, std::string_view label);

/// Copies bytes [begin, begin + n) of a bytestream (already known to lie within it) to dst, through `window`
/// when given.
void copy_stream(const PagedFile& file, const std::vector<StreamPiece>& pieces, std::uint64_t begin, std::size_t n,
                 std::byte* dst, const PageWindow* window = nullptr);

/// The logical range of the file that holds bytes [begin, begin + n) (n > 0) of a bytestream.
std::pair<std::uint64_t, std::uint64_t> stream_span(const std::vector<StreamPiece>& pieces, std::uint64_t begin, std::size_t n);

/// Decodes n values of `field` whose bits start `first_bit` (0..7) into `bytes` (which must hold 8 readable
/// bytes past the last value's) as doubles, with integer minimum and ScaledInteger scale/offset applied.
void decode_values(const Field& field, const std::byte* bytes, unsigned first_bit, std::size_t n, double* out);

}  // namespace indoormap::io::e57
