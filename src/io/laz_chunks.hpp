// Internal: where a LAZ file's chunks of points are (laz_chunks.cpp).
#pragma once

#include "las_internal.hpp"

#include <cstdint>
#include <vector>

namespace indoormap::io::detail {

struct LazChunk {
    std::uint64_t first_point = 0, points = 0;
    std::uint64_t offset = 0, bytes = 0;  // in the file
};

inline constexpr std::uint32_t kLazVariableChunks = 0xFFFFFFFFu;

/// The chunks of the point data, checked against the file's size and the header's point count. Compressor 1
/// (pointwise, unchunked) is one chunk; the chunked compressors read the chunk table (at the offset stored in
/// the first 8 bytes of the point data, or at the end of the file when that offset is -1). Throws InputError.
std::vector<LazChunk> laz_chunk_table(const MappedFile& file, const LasHeader& h, std::uint16_t compressor,
                                      std::uint32_t chunk_size);

}  // namespace indoormap::io::detail
