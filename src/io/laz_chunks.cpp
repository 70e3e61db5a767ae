// The LAZ chunk table: after a version word and the number of chunks, each chunk's byte size (and, for
// variable-size chunks, its point count) coded with the integer compressor, each predicted from the
// previous chunk's. Every size is checked against the file before anything is allocated or read, so a
// lying table is one InputError line, never a huge allocation or a read outside the file.
#include "laz_chunks.hpp"

#include "laz_integer.hpp"
#include "indoormap/core/error.hpp"

#include <fmt/format.h>

#include <cstring>

namespace indoormap::io::detail {

namespace {

template <class T>
T le(const std::byte* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// End of the point data region: the extended VLRs when they follow the points, else the end of the file.
std::uint64_t point_data_end(const MappedFile& file, const LasHeader& h) {
    if (h.evlr_start > h.point_offset && h.evlr_start <= file.size()) return h.evlr_start;
    return file.size();
}

std::uint64_t chunk_table_offset(const MappedFile& file, const LasHeader& h) {
    const std::string& path = file.path();
    if (std::uint64_t(h.point_offset) + 8 > file.size()) throw InputError(path, "truncated: no LAZ chunk table offset");
    auto offset = le<std::int64_t>(file.data() + h.point_offset);
    // A writer that could not seek back stores -1 here and the offset in the file's last 8 bytes.
    if (offset == -1) offset = le<std::int64_t>(file.data() + file.size() - 8);
    if (offset == std::int64_t(h.point_offset))
        throw InputError(path, "this LAZ file has no chunk table (its writer was interrupted); it is not read");
    const std::uint64_t chunks_start = std::uint64_t(h.point_offset) + 8;
    if (offset < std::int64_t(chunks_start) || std::uint64_t(offset) + 8 > file.size())
        throw InputError(path, fmt::format("the LAZ chunk table offset {} lies outside the file ({} bytes)", offset,
                                           file.size()));
    return std::uint64_t(offset);
}

// The coded (point count, byte size) pairs, bounded by what the file can hold.
void decode_entries(const MappedFile& file, std::uint64_t table, std::uint64_t n_chunks, bool variable,
                    std::vector<std::uint64_t>& counts, std::vector<std::uint64_t>& sizes) {
    laz::ArithDecoder dec;
    const std::byte* begin = file.data() + table + 8;
    dec.init(begin, file.data() + file.size());
    laz::IntegerCodec ic(32, 2);
    std::uint32_t last_count = 0, last_size = 0;
    for (std::uint64_t i = 0; i < n_chunks; ++i) {
        if (variable) {
            last_count = std::uint32_t(ic.decompress(dec, std::int32_t(last_count), 0));
            counts.push_back(last_count);
        }
        last_size = std::uint32_t(ic.decompress(dec, std::int32_t(last_size), 1));
        sizes.push_back(last_size);
    }
}

// Arithmetic coding can store a point in a fraction of a byte, but not in a thousandth: a chunk that claims
// more points than that is a lie, refused before the cloud is allocated for them.
void check_density(const std::string& path, const LazChunk& c, std::size_t i, std::size_t n) {
    if (c.points / 1000 > c.bytes)
        throw InputError(path, fmt::format("LAZ chunk {} of {} claims {} points in {} bytes", i, n, c.points, c.bytes));
}

}  // namespace

std::vector<LazChunk> laz_chunk_table(const MappedFile& file, const LasHeader& h, std::uint16_t compressor,
                                      std::uint32_t chunk_size) {
    const std::string& path = file.path();
    const std::uint64_t end = point_data_end(file, h);
    if (compressor == 1) {
        const LazChunk all{0, h.count, h.point_offset, end - h.point_offset};
        check_density(path, all, 0, 1);
        return {all};
    }
    const std::uint64_t table = chunk_table_offset(file, h);
    const std::uint64_t chunks_start = std::uint64_t(h.point_offset) + 8;
    const auto version = le<std::uint32_t>(file.data() + table);
    const auto n_chunks = le<std::uint32_t>(file.data() + table + 4);
    if (version != 0) throw InputError(path, fmt::format("LAZ chunk table version {} is unknown", version));
    const bool variable = chunk_size == kLazVariableChunks;
    // Each chunk holds at least one point, stored raw: more chunks than that are a lie (and would be a huge
    // allocation). With a fixed chunk size the number of chunks follows from the point count.
    const std::uint64_t max_chunks = std::min<std::uint64_t>(h.count, (table - chunks_start) / h.record_length);
    const bool count_fits = variable ? n_chunks <= max_chunks
                                     : n_chunks <= max_chunks && n_chunks == (h.count + chunk_size - 1) / chunk_size;
    if (!count_fits)
        throw InputError(path, fmt::format("the LAZ chunk table lists {} chunks for {} points in {} bytes", n_chunks,
                                           h.count, table - chunks_start));
    std::vector<std::uint64_t> counts, sizes;
    try {
        decode_entries(file, table, n_chunks, variable, counts, sizes);
    } catch (const laz::Corrupt& e) {
        throw InputError(path, fmt::format("corrupt LAZ chunk table: {}", e.what()));
    }
    std::vector<LazChunk> chunks(n_chunks);
    std::uint64_t offset = chunks_start, first = 0;
    for (std::size_t i = 0; i < n_chunks; ++i) {
        const std::uint64_t points = variable ? counts[i] : std::min<std::uint64_t>(chunk_size, h.count - first);
        chunks[i] = {first, points, offset, sizes[i]};
        if (points == 0 || sizes[i] < h.record_length || offset + sizes[i] > table)
            throw InputError(path, fmt::format("LAZ chunk {} of {} ({} points, {} bytes at {}) does not fit the point data",
                                               i, n_chunks, points, sizes[i], offset));
        check_density(path, chunks[i], i, n_chunks);
        offset += sizes[i];
        first += points;
        if (first > h.count) break;
    }
    if (first != h.count)
        throw InputError(path, fmt::format("the LAZ chunk table holds {} points but the header declares {}", first,
                                           h.count));
    return chunks;
}

}  // namespace indoormap::io::detail
