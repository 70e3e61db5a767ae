// Internal: where a LAZ file's chunks of points are (laz_chunks.cpp).
#pragma once

#include "las_internal.hpp"
#include "laz_items.hpp"
#include "stream_impl.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace indoormap::io::detail {

struct LazChunk {
    std::uint64_t first_point = 0, points = 0;
    std::uint64_t offset = 0, bytes = 0;  // in the file
};

inline constexpr std::uint32_t kLazVariableChunks = 0xFFFFFFFFu;

/// What the laszip VLR says: the compressor, the chunk size and the items of a point record.
struct LazInfo {
    std::uint16_t compressor = 0;
    std::uint32_t chunk_size = 0;
    std::vector<laz::Item> items;
};

/// The laszip VLR, checked against the header's point format (laz.cpp). Throws InputError naming the file.
LazInfo laz_info(const std::string& path, const LasHeader& header);

/// Receives decoded LAS records: `count` records, `first` the index in its chunk of the first.
using LazRecordSink = std::function<void(const std::uint8_t* records, std::size_t first, std::size_t count)>;

/// Decodes chunk c of `chunks`, whose bytes are at `bytes` (chunks[c].bytes of them), a small batch of records
/// at a time into `emit` (laz.cpp). Throws InputError naming the file and the chunk when it is corrupt.
void decode_laz_chunk(const std::string& path, const LasHeader& header, const LazInfo& info,
                      const std::vector<LazChunk>& chunks, std::size_t c, const std::byte* bytes,
                      const LazRecordSink& emit);

/// The layered compressor's layer sizes of a chunk (the bytes of its raw first point and the layer sizes after
/// it, `available` of them), every item's in the order of the items. Throws InputError naming the chunk.
std::vector<std::size_t> laz_layer_sizes(const std::string& path, const LasHeader& header, const LazInfo& info,
                                         const std::vector<LazChunk>& chunks, std::size_t c, const std::byte* bytes,
                                         std::size_t available);

/// The chunks of the point data, checked against the file's size and the header's point count. Compressor 1
/// (pointwise, unchunked) is one chunk; the chunked compressors read the chunk table (at the offset stored in
/// the first 8 bytes of the point data, or at the end of the file when that offset is -1). Throws InputError.
std::vector<LazChunk> laz_chunk_table(const MappedFile& file, const LasHeader& h, std::uint16_t compressor,
                                      std::uint32_t chunk_size);

/// The streaming reader of a LAZ file whose header is parsed (laz_stream.cpp). Throws InputError naming the file.
std::unique_ptr<CloudReader::Impl> make_laz_reader(std::unique_ptr<MappedFile> file, LasHeader header,
                                                   const ReadOptions& options);

}  // namespace indoormap::io::detail
