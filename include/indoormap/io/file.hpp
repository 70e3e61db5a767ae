// File access shared by every reader and writer.
//  - MappedFile: a read-only memory map, with the checks every reader starts with (exists, regular, non-empty).
//  - AtomicFile: writes to a temporary file beside the target and renames it into place on commit(), so a
//    crash, an error or Ctrl-C never leaves a half-written output behind.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace indoormap::io {

class MappedFile {
public:
    /// Throws InputError naming the path when the file is missing, not a regular file, empty or unreadable.
    explicit MappedFile(const std::filesystem::path& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    const std::byte* data() const { return data_; }
    std::size_t size() const { return size_; }
    std::span<const std::byte> bytes() const { return {data_, size_}; }
    std::string_view text() const { return {reinterpret_cast<const char*>(data_), size_}; }
    const std::string& path() const { return path_; }

    /// Copy [offset, offset + n) into dst with pread: for bulk bodies, where copying into a reused buffer
    /// is cheaper than faulting in the mapping page by page. Throws InputError on a short read.
    void read_at(std::size_t offset, std::size_t n, std::byte* dst) const;

private:
    std::string path_;
    int fd_ = -1;
    const std::byte* data_ = nullptr;
    std::size_t size_ = 0;
};

class AtomicFile {
public:
    /// Opens "<target>.tmp-<pid>" for writing. Throws InputError if it cannot be created.
    explicit AtomicFile(const std::filesystem::path& target);
    ~AtomicFile();  ///< removes the temporary file unless commit() succeeded
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    void write(const void* data, std::size_t n);
    void write(std::string_view s) { write(s.data(), s.size()); }
    /// Overwrite n bytes at `offset` (already written) without moving the end the next write() appends at:
    /// for headers and offsets patched once the rest is written.
    void write_at(std::uint64_t offset, const void* data, std::size_t n);
    /// Bytes written so far (the offset the next write() appends at).
    std::uint64_t size() const { return size_; }
    /// Flush, close and rename onto the target. Throws InputError on any failure.
    void commit();

    const std::filesystem::path& target() const { return target_; }

private:
    std::filesystem::path target_, temp_;
    std::FILE* file_ = nullptr;
    std::uint64_t size_ = 0;
    bool committed_ = false;
};

/// Write a whole text file atomically.
void write_text_file(const std::filesystem::path& path, std::string_view content);

/// Lower-case extension without the dot ("ply", "las", ...).
std::string lower_extension(const std::filesystem::path& path);

}  // namespace indoormap::io
