// E57 step 1: the paged file — the 48-byte header and the CRC-32C of every 1,024-byte page, verified as
// pages are first read, and reading in logical offsets (checksums cut out).
#include "e57_format.hpp"

#include "indoormap/core/error.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <limits>

namespace indoormap::io::e57 {

namespace {

constexpr std::uint32_t kCastagnoli = 0x82F63B78u;  // reflected polynomial

// Slicing-by-8 tables for CPUs without the SSE 4.2 crc32 instruction.
struct CrcTables {
    std::array<std::array<std::uint32_t, 256>, 8> t{};
    CrcTables() {
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ kCastagnoli : c >> 1;
            t[0][i] = c;
        }
        for (std::size_t s = 1; s < 8; ++s)
            for (std::size_t i = 0; i < 256; ++i) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
    }
};

std::uint32_t crc32c_table(std::uint32_t crc, const std::byte* p, std::size_t n) {
    static const CrcTables tables;
    const auto& t = tables.t;
    for (; n >= 8; n -= 8, p += 8) {
        std::uint64_t w;
        std::memcpy(&w, p, 8);
        if constexpr (std::endian::native == std::endian::big) w = __builtin_bswap64(w);
        w ^= crc;
        crc = t[7][w & 0xFF] ^ t[6][(w >> 8) & 0xFF] ^ t[5][(w >> 16) & 0xFF] ^ t[4][(w >> 24) & 0xFF] ^
              t[3][(w >> 32) & 0xFF] ^ t[2][(w >> 40) & 0xFF] ^ t[1][(w >> 48) & 0xFF] ^ t[0][w >> 56];
    }
    for (; n > 0; --n, ++p) crc = (crc >> 8) ^ t[0][(crc ^ std::uint32_t(*p)) & 0xFF];
    return crc;
}

// Appending n zero bytes to a message maps its CRC register through a linear function (over GF(2)): a
// table per byte of the register gives it, built from where each of the register's 32 bits goes.
struct ZeroShift {
    std::array<std::array<std::uint32_t, 256>, 4> t{};
    explicit ZeroShift(std::size_t zeros) {
        static const CrcTables tables;
        std::array<std::uint32_t, 32> bit{};
        for (unsigned b = 0; b < 32; ++b) {
            std::uint32_t c = std::uint32_t(1) << b;
            for (std::size_t k = 0; k < zeros; ++k) c = (c >> 8) ^ tables.t[0][c & 0xFF];
            bit[b] = c;
        }
        for (unsigned byte = 0; byte < 4; ++byte)
            for (unsigned v = 0; v < 256; ++v)
                for (unsigned b = 0; b < 8; ++b)
                    if (v >> b & 1) t[byte][v] ^= bit[8 * byte + b];
    }
    std::uint32_t operator()(std::uint32_t c) const {
        return t[0][c & 0xFF] ^ t[1][(c >> 8) & 0xFF] ^ t[2][(c >> 16) & 0xFF] ^ t[3][c >> 24];
    }
};

#if defined(__x86_64__)
__attribute__((target("sse4.2"))) std::uint32_t crc32c_sse42(std::uint32_t crc, const std::byte* p, std::size_t n) {
    std::uint64_t c = crc;
    for (; n >= 8; n -= 8, p += 8) {
        std::uint64_t w;
        std::memcpy(&w, p, 8);
        c = __builtin_ia32_crc32di(c, w);
    }
    auto c32 = std::uint32_t(c);
    for (; n > 0; --n, ++p) c32 = __builtin_ia32_crc32qi(c32, std::uint8_t(*p));
    return c32;
}

// A page's 1,020 bytes as three lanes of 340 whose crc32 instructions overlap (one lane waits on the
// instruction's latency; three keep it busy), joined as crc(A B C) = shift680(crc(A)) ^ shift340(crc0(B)) ^
// crc0(C), crc0 starting from a zero register.
constexpr std::size_t kLane = kPagePayload / 3;
static_assert(kLane * 3 == kPagePayload && kLane % 4 == 0);

__attribute__((target("sse4.2"))) std::uint32_t crc32c_page_sse42(std::uint32_t crc, const std::byte* p) {
    static const ZeroShift one_lane(kLane), two_lanes(2 * kLane);
    std::uint64_t a = crc, b = 0, c = 0;
    const std::byte *pb = p + kLane, *pc = p + 2 * kLane;
    for (std::size_t k = 0; k + 8 <= kLane; k += 8) {
        std::uint64_t wa, wb, wc;
        std::memcpy(&wa, p + k, 8);
        std::memcpy(&wb, pb + k, 8);
        std::memcpy(&wc, pc + k, 8);
        a = __builtin_ia32_crc32di(a, wa);
        b = __builtin_ia32_crc32di(b, wb);
        c = __builtin_ia32_crc32di(c, wc);
    }
    std::uint32_t ta, tb, tc;  // each lane's last 4 bytes (340 = 42 * 8 + 4)
    std::memcpy(&ta, p + kLane - 4, 4);
    std::memcpy(&tb, pb + kLane - 4, 4);
    std::memcpy(&tc, pc + kLane - 4, 4);
    const std::uint32_t ra = __builtin_ia32_crc32si(std::uint32_t(a), ta);
    const std::uint32_t rb = __builtin_ia32_crc32si(std::uint32_t(b), tb);
    const std::uint32_t rc = __builtin_ia32_crc32si(std::uint32_t(c), tc);
    return two_lanes(ra) ^ one_lane(rb) ^ rc;
}
#endif

std::uint64_t u64_at(const std::byte* p) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
    return v;
}

std::uint32_t u32_at(const std::byte* p) {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap32(v);
    return v;
}

}  // namespace

std::uint32_t crc32c(const std::byte* data, std::size_t n) {
#if defined(__x86_64__)
    static const bool hw = __builtin_cpu_supports("sse4.2");
    if (hw) return ~(n == kPagePayload ? crc32c_page_sse42(~0u, data) : crc32c_sse42(~0u, data, n));
#endif
    return ~crc32c_table(~0u, data, n);
}

PagedFile::PagedFile(const MappedFile& file) : file_(file) {
    check_header();
    const std::size_t pages = std::size_t(physical_size_ / kPageSize);
    page_state_ = std::make_unique<std::atomic<std::uint8_t>[]>(pages);
    for (std::size_t p = 0; p < pages; ++p) page_state_[p].store(0, std::memory_order_relaxed);
}

void PagedFile::check_header() {
    const std::string& path = file_.path();
    const std::byte* d = file_.data();
    const std::size_t size = file_.size();
    if (size < 8 || std::memcmp(d, "ASTM-E57", 8) != 0) throw InputError(path, "not an E57 file (no 'ASTM-E57' signature)");
    if (size < kFileHeaderSize) throw InputError(path, fmt::format("truncated: {} bytes is shorter than an E57 header", size));
    const std::uint32_t major = u32_at(d + 8), minor = u32_at(d + 12);
    physical_size_ = u64_at(d + 16);
    const std::uint64_t xml_physical = u64_at(d + 24);
    xml_length_ = u64_at(d + 32);
    const std::uint64_t page_size = u64_at(d + 40);
    if (major != 1) throw InputError(path, fmt::format("unsupported E57 version {}.{} (1.x is read)", major, minor));
    if (page_size != kPageSize)
        throw InputError(path, fmt::format("the header gives a page size of {} bytes; E57 pages are 1024", page_size));
    if (physical_size_ > size)
        throw InputError(path, fmt::format("truncated: the header declares {} bytes but the file has {}", physical_size_, size));
    if (physical_size_ == 0 || physical_size_ % kPageSize != 0)
        throw InputError(path, fmt::format("the header declares a length of {} bytes, not a whole number of 1024-byte "
                                           "pages",
                                           physical_size_));
    logical_size_ = physical_size_ / kPageSize * kPagePayload;
    xml_logical_offset_ = to_logical(xml_physical, "the XML section");
    if (xml_length_ == 0 || xml_length_ > logical_size_ - xml_logical_offset_)
        throw InputError(path, fmt::format("the XML section ({} bytes at offset {}) does not fit in the file", xml_length_,
                                           xml_physical));
}

void PagedFile::verify_page(std::size_t p, const std::byte* page) const {
    if (page_state_[p].load(std::memory_order_relaxed) != 0) return;
    const std::uint32_t stored = std::uint32_t(std::uint8_t(page[1020])) << 24 | std::uint32_t(std::uint8_t(page[1021])) << 16 |
                                 std::uint32_t(std::uint8_t(page[1022])) << 8 | std::uint32_t(std::uint8_t(page[1023]));
    const bool good = crc32c(page, kPagePayload) == stored;
    page_state_[p].store(good ? 1 : 2, std::memory_order_relaxed);
    if (!good) damage_seen_.store(true, std::memory_order_relaxed);
}

void PagedFile::check_all_pages() const {
    const std::size_t pages = std::size_t(physical_size_ / kPageSize);
    constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
    constexpr std::size_t kBlock = 256;
    // Pages are independent: the ones no read has touched are verified in parallel, a block at a time
    // through one pread (faulting the mapping in costs more than the copy); the lowest damaged page is
    // reported, whatever the order in which threads found them.
    const std::size_t bad = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, (pages + kBlock - 1) / kBlock, 1), none,
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t found) {
            std::vector<std::byte> buffer;
            for (std::size_t b = r.begin(); b < r.end(); ++b) {
                const std::size_t first = b * kBlock, last = std::min(pages, first + kBlock);
                if (first >= found) break;
                std::size_t p = first;
                while (p < last && page_state_[p].load(std::memory_order_relaxed) != 0) ++p;
                if (p < last) read_pages(p, last - p, buffer);
                for (p = first; p < last; ++p)
                    if (page_state_[p].load(std::memory_order_relaxed) == 2) return std::min(found, p);
            }
            return found;
        },
        [](std::size_t a, std::size_t b) { return std::min(a, b); });
    if (bad != none)
        throw InputError(file_.path(), fmt::format("page {} (bytes {}..{}) fails its CRC-32C checksum: the file is damaged",
                                                   bad, bad * kPageSize, bad * kPageSize + kPageSize - 1));
}

std::uint64_t PagedFile::to_logical(std::uint64_t physical, std::string_view what) const {
    if (physical >= physical_size_ || physical % kPageSize >= kPagePayload)
        throw InputError(file_.path(), fmt::format("{} is at offset {}, {} the file", what, physical,
                                                   physical >= physical_size_ ? "past the end of" : "inside a checksum of"));
    return physical_to_logical(physical);
}

void PagedFile::read(std::uint64_t logical, std::size_t n, std::byte* dst) const {
    if (logical > logical_size_ || n > logical_size_ - logical)
        throw InputError(file_.path(), fmt::format("truncated: {} bytes at logical offset {} run past the end of the file",
                                                   n, logical));
    if (n == 0) return;
    const std::size_t first = std::size_t(logical / kPagePayload), last = std::size_t((logical + n - 1) / kPagePayload);
    // Whole pages are copied with pread into a reused buffer and verified there, even for a packet header:
    // faulting the mapping in costs more than the copy (as the LAS reader found), most of all for reads
    // 64 KiB apart, one per packet, which fault a new stretch of the mapping each.
    thread_local std::vector<std::byte> buffer;
    read_pages(first, last - first + 1, buffer);
    std::size_t in_page = std::size_t(logical % kPagePayload);
    for (std::size_t p = first; p <= last; ++p) {
        const std::size_t take = std::min(n, kPagePayload - in_page);
        std::memcpy(dst, buffer.data() + (p - first) * kPageSize + in_page, take);
        dst += take;
        n -= take;
        in_page = 0;
    }
    // Batches reuse the buffer; a one-off large read (a big XML section) should not stay with the thread.
    if (buffer.capacity() > (std::size_t(4) << 20)) std::vector<std::byte>().swap(buffer);
}

void PagedFile::read_pages(std::size_t first, std::size_t count, std::vector<std::byte>& out) const {
    out.resize(count * kPageSize);
    file_.read_at(first * kPageSize, out.size(), out.data());
    for (std::size_t k = 0; k < count; ++k) verify_page(first + k, out.data() + k * kPageSize);
}

void PageWindow::load(const PagedFile& file, std::uint64_t begin, std::uint64_t end) {
    end = std::min(end, file.logical_size());
    begin_ = end_ = 0;
    if (begin >= end) return;
    first_page_ = std::size_t(begin / kPagePayload);
    const std::size_t last = std::size_t((end - 1) / kPagePayload);
    file.read_pages(first_page_, last - first_page_ + 1, pages_);
    begin_ = std::uint64_t(first_page_) * kPagePayload;
    end_ = std::uint64_t(last + 1) * kPagePayload;
}

void PageWindow::read(const PagedFile& file, std::uint64_t logical, std::size_t n, std::byte* dst) const {
    if (logical < begin_ || logical > end_ || n > end_ - logical) return file.read(logical, n, dst);
    std::size_t page = std::size_t(logical / kPagePayload) - first_page_, in_page = std::size_t(logical % kPagePayload);
    while (n > 0) {
        const std::size_t take = std::min(n, kPagePayload - in_page);
        std::memcpy(dst, pages_.data() + page * kPageSize + in_page, take);
        dst += take;
        n -= take;
        ++page;
        in_page = 0;
    }
}

}  // namespace indoormap::io::e57
