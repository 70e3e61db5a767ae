// Internal: the streaming reader of a body of fixed-size binary records (PLY binary, PCD binary): the same
// columns and decode_records as the whole-file readers, a chunk of records at a time read with pread.
#pragma once

#include "record_codec.hpp"
#include "stream_impl.hpp"

#include <memory>
#include <vector>

namespace indoormap::io::detail {

struct RecordBody {
    std::unique_ptr<MappedFile> file;
    std::size_t offset = 0, stride = 0, count = 0;  ///< `count` records of `stride` bytes from `offset`
    std::vector<Column> columns;
    bool swap = false;
};

/// Reads the body chunk by chunk; `header` as the format's header says (its origin is set here, from the first
/// record, as decode_binary_body sets it). `drop`: skip non-finite points instead of refusing them.
std::unique_ptr<CloudReader::Impl> make_record_reader(RecordBody body, CloudHeader header, bool drop);

}  // namespace indoormap::io::detail
