// E57 step 3: CompressedVector binary sections — the section header, the walk over data / index / empty
// packets that finds where each bytestream's bytes lie, and the bit-pack decoding of the values.
#include "e57_format.hpp"

#include "indoormap/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>

namespace indoormap::io::e57 {

namespace {

enum PacketType : std::uint8_t { kIndexPacket = 0, kDataPacket = 1, kEmptyPacket = 2 };

std::uint64_t le64(const std::byte* p) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
    return v;
}

std::uint16_t le16(const std::byte* p) { return std::uint16_t(std::uint8_t(p[0]) | std::uint8_t(p[1]) << 8); }

struct Section {
    std::uint64_t begin = 0, end = 0;  // logical
    std::uint64_t data = 0;            // logical offset of the first data packet
};

Section read_section_header(const PagedFile& file, const ScanHeader& scan, std::string_view label) {
    const std::uint64_t begin = file.to_logical(scan.section_offset, fmt::format("{}: its points' section", label));
    std::byte h[kSectionHeaderSize];
    if (file.logical_size() - begin < kSectionHeaderSize)
        throw InputError(file.path(), fmt::format("{}: its CompressedVector section header runs past the end of the file", label));
    file.read(begin, kSectionHeaderSize, h);
    const int id = int(std::uint8_t(h[0]));
    if (id != 1)
        throw InputError(file.path(), fmt::format("{}: invalid CompressedVector header at offset {} (section id {}, 1 "
                                                  "expected)",
                                                  label, scan.section_offset, id));
    const std::uint64_t length = le64(h + 8), data_physical = le64(h + 16);
    if (length < kSectionHeaderSize || length > file.logical_size() - begin)
        throw InputError(file.path(), fmt::format("{}: invalid CompressedVector header (section length {} for {} bytes "
                                                  "left in the file)",
                                                  label, length, file.logical_size() - begin));
    Section s{begin, begin + length, 0};
    s.data = file.to_logical(data_physical, fmt::format("{}: its first data packet", label));
    if (s.data < begin + kSectionHeaderSize || s.data >= s.end)
        throw InputError(file.path(), fmt::format("{}: invalid CompressedVector header (data offset {} outside its "
                                                  "section)",
                                                  label, data_physical));
    return s;
}

// Bytes each bytestream must hold for all records; a file that declares more records than its section can
// hold is refused here, before anything is allocated for them.
std::vector<std::uint64_t> needed_bytes(const PagedFile& file, const ScanHeader& scan, const Section& s,
                                        std::string_view label) {
    const std::uint64_t room = s.end - s.data;
    // Even zero-bit fields cost the decoder time and memory: at most 8 records per section byte.
    if (scan.record_count > room * 8)
        throw InputError(file.path(), fmt::format("{}: declares {} points, more than its {}-byte section can hold", label,
                                                  scan.record_count, room));
    std::vector<std::uint64_t> need;
    std::uint64_t total = 0;
    for (const Field& f : scan.fields) {
        need.push_back((scan.record_count * f.bits + 7) / 8);
        total += need.back();
    }
    if (total > room)
        throw InputError(file.path(), fmt::format("{}: declares {} points ({} bytes of values) but its section holds {} bytes",
                                                  label, scan.record_count, total, room));
    return need;
}

// One data packet: the lengths of its bytestream buffers, then the buffers, back to back. `head` holds the
// packet's first bytes: its header and, when the packet is long enough, the table of buffer lengths.
void add_data_packet(const PagedFile& file, const ScanHeader& scan, std::uint64_t pos, std::size_t length,
                     const std::vector<std::byte>& head, ByteStreams& out, std::string_view label) {
    if (length < 6) throw InputError(file.path(), fmt::format("{}: data packet at offset {} is shorter than its header", label, pos));
    const std::size_t streams = le16(head.data() + 4);
    if (streams != scan.fields.size())
        throw InputError(file.path(), fmt::format("{}: data packet at offset {} holds {} bytestreams for {} fields", label,
                                                  pos, streams, scan.fields.size()));
    if (6 + 2 * streams > length)
        throw InputError(file.path(), fmt::format("{}: data packet at offset {} is too short for its bytestream table", label, pos));
    std::uint64_t at = pos + 6 + 2 * streams;
    for (std::size_t k = 0; k < streams; ++k) {
        const std::uint32_t n = le16(head.data() + 6 + 2 * k);
        if (at + n > pos + length)
            throw InputError(file.path(), fmt::format("{}: data packet at offset {}: its bytestream buffers overrun the "
                                                      "packet",
                                                      label, pos));
        if (n > 0) out.pieces[k].push_back(StreamPiece{out.size[k], at, n});
        out.size[k] += n;
        at += n;
    }
}

}  // namespace

ByteStreams locate_bytestreams(const PagedFile& file, const ScanHeader& scan, std::string_view label) {
    const Section s = read_section_header(file, scan, label);
    const std::vector<std::uint64_t> need = needed_bytes(file, scan, s, label);
    ByteStreams out;
    out.pieces.resize(scan.fields.size());
    out.size.assign(scan.fields.size(), 0);
    const auto complete = [&] {
        for (std::size_t k = 0; k < need.size(); ++k)
            if (out.size[k] < need[k]) return false;
        return true;
    };
    std::uint64_t pos = s.data;
    // A data packet's header and table of buffer lengths are read at once (one read per packet).
    const std::size_t head_size = 6 + 2 * scan.fields.size();
    std::vector<std::byte> head;
    while (!complete()) {
        if (s.end - pos < 4) {
            std::size_t k = 0;
            while (out.size[k] >= need[k]) ++k;
            throw InputError(file.path(), fmt::format("{}: its section ends before field {} has its {} bytes ({} found)",
                                                      label, scan.fields[k].name, need[k], out.size[k]));
        }
        head.resize(std::size_t(std::min<std::uint64_t>(head_size, s.end - pos)));
        file.read(pos, head.size(), head.data());
        const auto type = std::uint8_t(head[0]);
        const std::size_t length = std::size_t(le16(head.data() + 2)) + 1;
        if (length > s.end - pos)
            throw InputError(file.path(), fmt::format("{}: packet at offset {} ({} bytes) runs past the end of its section",
                                                      label, pos, length));
        if (type == kDataPacket) add_data_packet(file, scan, pos, length, head, out, label);
        else if ((type == kIndexPacket && length < 16) || (type == kEmptyPacket && length < 4))
            throw InputError(file.path(), fmt::format("{}: packet at offset {} is shorter than its header", label, pos));
        else if (type != kIndexPacket && type != kEmptyPacket)
            throw InputError(file.path(), fmt::format("{}: unknown packet type {} at offset {}", label, int(type), pos));
        pos += length;
    }
    return out;
}

namespace {
// The last piece that starts at or before stream byte `at`.
std::vector<StreamPiece>::const_iterator piece_at(const std::vector<StreamPiece>& pieces, std::uint64_t at) {
    auto it = std::upper_bound(pieces.begin(), pieces.end(), at,
                               [](std::uint64_t b, const StreamPiece& p) { return b < p.stream_begin; });
    return it == pieces.begin() ? it : it - 1;
}
}  // namespace

void copy_stream(const PagedFile& file, const std::vector<StreamPiece>& pieces, std::uint64_t begin, std::size_t n,
                 std::byte* dst, const PageWindow* window) {
    for (auto it = piece_at(pieces, begin); n > 0 && it != pieces.end(); ++it) {
        const std::uint64_t skip = begin - it->stream_begin;
        const std::size_t take = std::min<std::size_t>(n, std::size_t(it->size - skip));
        if (window) window->read(file, it->logical + skip, take, dst);
        else file.read(it->logical + skip, take, dst);
        dst += take;
        begin += take;
        n -= take;
    }
}

std::pair<std::uint64_t, std::uint64_t> stream_span(const std::vector<StreamPiece>& pieces, std::uint64_t begin, std::size_t n) {
    const auto a = piece_at(pieces, begin), b = piece_at(pieces, begin + n - 1);
    return {a->logical + (begin - a->stream_begin), b->logical + (begin + n - b->stream_begin)};
}

namespace {
// Integers 8 or 16 bits wide that start on a byte, whose values minimum + raw all fit in 32 bits: read as
// such, converted through int32 (exact, as through int64, and a loop the compiler vectorises).
template <class U>
void decode_small_integers(const std::byte* bytes, std::size_t n, std::int64_t minimum, double scale, double offset,
                           double* __restrict out) {
    const auto min = std::int32_t(minimum);
    for (std::size_t i = 0; i < n; ++i) {
        U u;
        std::memcpy(&u, bytes + sizeof(U) * i, sizeof(U));
        if constexpr (sizeof(U) == 2 && std::endian::native == std::endian::big) u = U(__builtin_bswap16(u));
        out[i] = double(min + std::int32_t(u)) * scale + offset;
    }
}

bool small_integers(const Field& f, unsigned first_bit) {
    constexpr std::int64_t lo = -(std::int64_t(1) << 31), hi = (std::int64_t(1) << 31) - (std::int64_t(1) << 16);
    return (f.bits == 8 || f.bits == 16) && first_bit == 0 && f.minimum >= lo && f.minimum <= hi;
}
}  // namespace

void decode_values(const Field& f, const std::byte* bytes, unsigned first_bit, std::size_t n, double* out) {
    if (f.kind == FieldKind::Float) {
        // Float values are whole bytes: IEEE little endian, 4 or 8 bytes each.
        if (f.bits == 64) {
            for (std::size_t i = 0; i < n; ++i) out[i] = std::bit_cast<double>(le64(bytes + 8 * i));
        } else {
            for (std::size_t i = 0; i < n; ++i) {
                std::uint32_t u;
                std::memcpy(&u, bytes + 4 * i, 4);
                if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
                out[i] = double(std::bit_cast<float>(u));
            }
        }
        return;
    }
    const double scale = f.kind == FieldKind::ScaledInteger ? f.scale : 1.0;
    const double offset = f.kind == FieldKind::ScaledInteger ? f.offset : 0.0;
    const unsigned w = f.bits;
    if (w == 0) {
        std::fill(out, out + n, double(f.minimum) * scale + offset);
        return;
    }
    if (small_integers(f, first_bit)) {
        if (w == 8) decode_small_integers<std::uint8_t>(bytes, n, f.minimum, scale, offset, out);
        else decode_small_integers<std::uint16_t>(bytes, n, f.minimum, scale, offset, out);
        return;
    }
    const std::uint64_t mask = w == 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << w) - 1;
    const auto min = std::uint64_t(f.minimum);
    // Values are packed least significant bit first, each starting where the previous one ended.
    std::uint64_t bit = first_bit;
    for (std::size_t i = 0; i < n; ++i, bit += w) {
        const std::byte* p = bytes + (bit >> 3);
        const unsigned sh = unsigned(bit & 7);
        std::uint64_t v = le64(p) >> sh;
        if (sh + w > 64) v |= std::uint64_t(std::uint8_t(p[8])) << (64 - sh);
        const auto raw = std::int64_t(min + (v & mask));  // wraps to the signed value as E57 defines it
        out[i] = double(raw) * scale + offset;
    }
}

}  // namespace indoormap::io::e57
