#include "indoormap/io/file.hpp"

#include "indoormap/core/error.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace indoormap::io {

MappedFile::MappedFile(const std::filesystem::path& path) : path_(path.string()) {
    const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT) throw InputError(path_, "no such file");
        throw InputError(path_, std::string("cannot open: ") + std::strerror(errno));
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        const int e = errno;
        ::close(fd);
        throw InputError(path_, std::string("cannot stat: ") + std::strerror(e));
    }
    if (S_ISDIR(st.st_mode)) {
        ::close(fd);
        throw InputError(path_, "is a directory, not a point-cloud file");
    }
    if (!S_ISREG(st.st_mode)) {
        ::close(fd);
        throw InputError(path_, "is not a regular file");
    }
    size_ = std::size_t(st.st_size);
    if (size_ == 0) {
        ::close(fd);
        throw InputError(path_, "file is empty");
    }
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    const int e = errno;
    if (p == MAP_FAILED) {
        ::close(fd);
        throw InputError(path_, std::string("cannot map file: ") + std::strerror(e));
    }
    ::madvise(p, size_, MADV_SEQUENTIAL);
    data_ = static_cast<const std::byte*>(p);
    fd_ = fd;
}

MappedFile::~MappedFile() {
    if (data_) ::munmap(const_cast<std::byte*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
}

void MappedFile::read_at(std::size_t offset, std::size_t n, std::byte* dst) const {
    if (offset > size_ || n > size_ - offset) throw InputError(path_, "truncated: read past the end of the file");
    while (n > 0) {
        const ssize_t got = ::pread(fd_, dst, n, off_t(offset));
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) throw InputError(path_, std::string("read failed: ") + (got < 0 ? std::strerror(errno) : "file shrank"));
        dst += got;
        offset += std::size_t(got);
        n -= std::size_t(got);
    }
}

AtomicFile::AtomicFile(const std::filesystem::path& target) : target_(target) {
    temp_ = target_;
    temp_ += ".tmp-" + std::to_string(::getpid());
    file_ = std::fopen(temp_.c_str(), "wb");
    if (!file_) throw InputError(target_.string(), std::string("cannot create: ") + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
    if (file_) std::fclose(file_);
    if (!committed_) {
        std::error_code ec;
        std::filesystem::remove(temp_, ec);
    }
}

void AtomicFile::write(const void* data, std::size_t n) {
    if (n == 0) return;
    if (std::fwrite(data, 1, n, file_) != n)
        throw InputError(target_.string(), std::string("write failed: ") + std::strerror(errno));
    size_ += n;
}

void AtomicFile::write_at(std::uint64_t offset, const void* data, std::size_t n) {
    if (offset > size_ || n > size_ - offset) throw std::logic_error("AtomicFile::write_at: past the bytes written");
    if (std::fflush(file_) != 0)
        throw InputError(target_.string(), std::string("write failed: ") + std::strerror(errno));
    const auto* p = static_cast<const char*>(data);
    while (n > 0) {
        const ssize_t put = ::pwrite(::fileno(file_), p, n, off_t(offset));
        if (put < 0 && errno == EINTR) continue;
        if (put <= 0) throw InputError(target_.string(), std::string("write failed: ") + std::strerror(errno));
        p += put;
        offset += std::uint64_t(put);
        n -= std::size_t(put);
    }
}

void AtomicFile::commit() {
    const bool ok = std::fflush(file_) == 0;
    const int e = errno;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok || !closed) throw InputError(target_.string(), std::string("write failed: ") + std::strerror(e));
    std::error_code ec;
    std::filesystem::rename(temp_, target_, ec);
    if (ec) throw InputError(target_.string(), "cannot move the finished file into place: " + ec.message());
    committed_ = true;
}

void write_text_file(const std::filesystem::path& path, std::string_view content) {
    AtomicFile f(path);
    f.write(content);
    f.commit();
}

std::string lower_extension(const std::filesystem::path& path) {
    std::string e = path.extension().string();
    if (!e.empty() && e[0] == '.') e.erase(0, 1);
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

}  // namespace indoormap::io
