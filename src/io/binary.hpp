// Internal: decoding fixed-size binary records column by column (PLY, PCD, LAS share this).
#pragma once

#include "indoormap/core/error.hpp"
#include "indoormap/core/point_cloud.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace indoormap::io::detail {

template <class T>
inline T load(const std::byte* p, bool swap) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    if (swap) {
        if constexpr (sizeof(T) == 2) {
            std::uint16_t u;
            std::memcpy(&u, &v, 2);
            u = std::uint16_t((u >> 8) | (u << 8));
            std::memcpy(&v, &u, 2);
        } else if constexpr (sizeof(T) == 4) {
            std::uint32_t u;
            std::memcpy(&u, &v, 4);
            u = __builtin_bswap32(u);
            std::memcpy(&v, &u, 4);
        } else if constexpr (sizeof(T) == 8) {
            std::uint64_t u;
            std::memcpy(&u, &v, 8);
            u = __builtin_bswap64(u);
            std::memcpy(&v, &u, 8);
        }
    }
    return v;
}

template <class T>
inline void store(std::byte* p, T v) {
    std::memcpy(p, &v, sizeof(T));
}

/// Calls f(tag) with a value of the C++ type matching `t` (as a null pointer of that type).
template <class F>
inline decltype(auto) dispatch(ScalarType t, F&& f) {
    switch (t) {
        case ScalarType::Int8: return f(static_cast<std::int8_t*>(nullptr));
        case ScalarType::UInt8: return f(static_cast<std::uint8_t*>(nullptr));
        case ScalarType::Int16: return f(static_cast<std::int16_t*>(nullptr));
        case ScalarType::UInt16: return f(static_cast<std::uint16_t*>(nullptr));
        case ScalarType::Int32: return f(static_cast<std::int32_t*>(nullptr));
        case ScalarType::UInt32: return f(static_cast<std::uint32_t*>(nullptr));
        case ScalarType::Float32: return f(static_cast<float*>(nullptr));
        case ScalarType::Float64: return f(static_cast<double*>(nullptr));
    }
    return f(static_cast<float*>(nullptr));
}

/// out[i] = convert(value of record i at `offset`), records `stride` bytes apart.
template <class Out, class Convert>
inline void gather(const std::byte* base, std::size_t stride, std::size_t n, std::size_t offset, ScalarType type,
                   bool swap, Out* out, Convert convert) {
    dispatch(type, [&](auto* tag) {
        using T = std::remove_pointer_t<decltype(tag)>;
        const std::byte* p = base + offset;
        if (swap) {
            for (std::size_t i = 0; i < n; ++i, p += stride) out[i] = convert(load<T>(p, true));
        } else {
            for (std::size_t i = 0; i < n; ++i, p += stride) out[i] = convert(load<T>(p, false));
        }
    });
}

inline double value_as_double(const std::byte* p, ScalarType type, bool swap) {
    return dispatch(type, [&](auto* tag) {
        using T = std::remove_pointer_t<decltype(tag)>;
        return double(load<T>(p, swap));
    });
}

/// Write `v` as the given type at p (little endian host order).
inline void store_as(std::byte* p, ScalarType type, double v) {
    dispatch(type, [&](auto* tag) {
        using T = std::remove_pointer_t<decltype(tag)>;
        if constexpr (std::is_integral_v<T>) {
            const double r = std::round(v);
            const double lo = double(std::numeric_limits<T>::min()), hi = double(std::numeric_limits<T>::max());
            store<T>(p, T(r < lo ? lo : (r > hi ? hi : r)));
        } else {
            store<T>(p, T(v));
        }
    });
}

/// Parse a decimal number token; false when the token is not a number.
inline bool parse_number(std::string_view tok, double& out) {
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (b != e && *b == '+') ++b;
    auto [ptr, ec] = std::from_chars(b, e, out);
    if (ec == std::errc::result_out_of_range) {
        out = (b != e && *b == '-') ? -HUGE_VAL : HUGE_VAL;
        return true;
    }
    if (ec == std::errc() && ptr == e) return true;
    // from_chars rejects "nan"/"inf" spelled in other cases, accept the common ones.
    if (tok == "nan" || tok == "NaN" || tok == "-nan") { out = NAN; return true; }
    if (tok == "inf" || tok == "Inf") { out = HUGE_VAL; return true; }
    if (tok == "-inf" || tok == "-Inf") { out = -HUGE_VAL; return true; }
    return false;
}

/// Split on whitespace.
inline std::vector<std::string_view> split_ws(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
        std::size_t j = i;
        while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
        if (j > i) out.push_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

/// Throws InputError for the first non-finite coordinate, or removes such points when `drop` is set.
/// Returns the number of points removed. A chunk of a file read chunk by chunk (CloudReader) passes the
/// file index of its first point, so that the message names the point as read_cloud would.
std::size_t check_finite(PointCloud& cloud, const std::string& path, bool drop, std::size_t first_index = 0,
                         bool whole_file = true);

/// Sets cloud.origin from the first finite world point (see local_origin_for).
Eigen::Vector3d pick_origin(double x, double y, double z);

/// Visit n records of `stride` bytes stored at `offset` of the file: chunks of ~8 MiB are read with pread
/// into one reused buffer (`buf`, which a caller reading chunk after chunk keeps), and fn(records,
/// first_index, count) runs in parallel on blocks of each chunk.
template <class File, class F>
void for_each_record_block(const File& file, std::size_t offset, std::size_t stride, std::size_t n, F&& fn,
                           Array<std::byte>& buf) {
    if (n == 0 || stride == 0) return;
    const std::size_t per_chunk = std::max<std::size_t>(1, (std::size_t(8) << 20) / stride);
    if (buf.size() < std::min(n, per_chunk) * stride) buf.resize(std::min(n, per_chunk) * stride);
    for (std::size_t first = 0; first < n; first += per_chunk) {
        const std::size_t count = std::min(per_chunk, n - first);
        file.read_at(offset + first * stride, count * stride, buf.data());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 8192), [&](const tbb::blocked_range<std::size_t>& r) {
            fn(buf.data() + r.begin() * stride, first + r.begin(), r.size());
        });
    }
}

template <class File, class F>
void for_each_record_block(const File& file, std::size_t offset, std::size_t stride, std::size_t n, F&& fn) {
    Array<std::byte> buf;
    for_each_record_block(file, offset, stride, n, fn, buf);
}

}  // namespace indoormap::io::detail
