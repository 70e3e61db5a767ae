// LAS 1.0–1.4, point data record formats 0–10, read natively (no LAS library is packaged for Debian 12).
// Kept: coordinates (scale/offset applied), intensity, classification, GPS time, RGB (16-bit scaled to 8),
// point source id (as scan_id when any is non-zero) and "extra bytes" fields (LAS 1.4 VLR 4) as extras.
// Written: LAS 1.4, format 6 (or 7 with colour), extras as documented extra bytes.
#include "binary.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <array>
#include <cstring>

namespace indoormap::io {

using namespace detail;

namespace {

constexpr std::array<std::size_t, 11> kBaseSize = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

struct LasLayout {
    std::size_t classification = 15, psid = 18;  // intensity is at 12 in every format
    int time = -1, rgb = -1;
    bool legacy = true;
};

LasLayout layout_for(int format) {
    LasLayout l;
    if (format <= 5) {
        l.legacy = true;
        l.classification = 15;
        l.psid = 18;
        if (format == 1 || format >= 3) l.time = 20;
        if (format == 2) l.rgb = 20;
        if (format == 3 || format == 5) l.rgb = 28;
    } else {
        l.legacy = false;
        l.classification = 16;
        l.psid = 20;
        l.time = 22;
        if (format == 7 || format == 8 || format == 10) l.rgb = 30;
    }
    return l;
}

std::optional<ScalarType> extra_bytes_type(int data_type) {
    switch (data_type) {
        case 1: return ScalarType::UInt8;
        case 2: return ScalarType::Int8;
        case 3: return ScalarType::UInt16;
        case 4: return ScalarType::Int16;
        case 5: return ScalarType::UInt32;
        case 6: return ScalarType::Int32;
        case 9: return ScalarType::Float32;
        case 10: return ScalarType::Float64;
        default: return std::nullopt;  // 64-bit integers and deprecated arrays are skipped
    }
}

int extra_bytes_code(ScalarType t) {
    switch (t) {
        case ScalarType::UInt8: return 1;
        case ScalarType::Int8: return 2;
        case ScalarType::UInt16: return 3;
        case ScalarType::Int16: return 4;
        case ScalarType::UInt32: return 5;
        case ScalarType::Int32: return 6;
        case ScalarType::Float32: return 9;
        case ScalarType::Float64: return 10;
    }
    return 9;
}

struct ExtraBytes {
    std::string name;
    ScalarType type;
    std::size_t offset;  // from the start of the extra bytes
    double scale = 1.0, add = 0.0;
};

template <class T>
T at(const std::byte* base, std::size_t off) {
    return load<T>(base + off, std::endian::native == std::endian::big);
}

}  // namespace

CloudFile read_las(const std::filesystem::path& fspath, const ReadOptions& options) {
    MappedFile file(fspath);
    const std::string& path = file.path();
    const std::byte* d = file.data();
    const std::size_t size = file.size();
    if (size < 4 || std::memcmp(d, "LASF", 4) != 0) throw InputError(path, "not a LAS file (no 'LASF' signature)");
    if (size < 227) throw InputError(path, fmt::format("truncated: {} bytes is shorter than a LAS header", size));
    const int major = int(std::uint8_t(d[24])), minor = int(std::uint8_t(d[25]));
    const auto header_size = at<std::uint16_t>(d, 94);
    const auto point_offset = at<std::uint32_t>(d, 96);
    const auto vlr_count = at<std::uint32_t>(d, 100);
    const int format_byte = int(std::uint8_t(d[104]));
    const auto record_length = at<std::uint16_t>(d, 105);
    std::uint64_t count = at<std::uint32_t>(d, 107);
    if (major != 1 || minor > 4)
        throw InputError(path, fmt::format("unsupported LAS version {}.{} (1.0 to 1.4 are read)", major, minor));
    if (format_byte & 0xC0)
        throw InputError(path, "this is a LAZ (compressed) file; decompress it first, e.g. "
                               "'laszip -i in.laz -o out.las' or 'pdal translate in.laz out.las'");
    const int format = format_byte & 0x3F;
    if (format > 10) throw InputError(path, fmt::format("unknown LAS point data format {}", format));
    if (record_length < kBaseSize[std::size_t(format)])
        throw InputError(path, fmt::format("point record length {} is shorter than format {} needs ({})", record_length,
                                           format, kBaseSize[std::size_t(format)]));
    std::uint64_t evlr_start = 0;
    if (minor >= 4) {
        if (header_size < 375 || size < 375) throw InputError(path, "truncated LAS 1.4 header");
        const auto count64 = at<std::uint64_t>(d, 247);
        if (count == 0 || count64 != 0) count = count64;
        evlr_start = at<std::uint64_t>(d, 235);
    }
    if (header_size > size || point_offset > size || point_offset < header_size)
        throw InputError(path, fmt::format("corrupt header: header size {} / point data offset {} for a {} byte file",
                                           header_size, point_offset, size));
    const double scale[3] = {at<double>(d, 131), at<double>(d, 139), at<double>(d, 147)};
    const double offset[3] = {at<double>(d, 155), at<double>(d, 163), at<double>(d, 171)};
    for (double s : scale)
        if (!(s > 0) || !std::isfinite(s)) throw InputError(path, "header has a zero or invalid scale factor");

    // Variable length records: LAZ marker and extra bytes descriptors.
    std::vector<ExtraBytes> extras;
    std::size_t vpos = header_size;
    for (std::uint32_t k = 0; k < vlr_count; ++k) {
        if (vpos + 54 > point_offset) throw InputError(path, "variable length records run into the point data");
        const std::string user(reinterpret_cast<const char*>(d + vpos + 2), strnlen(reinterpret_cast<const char*>(d + vpos + 2), 16));
        const auto rec_id = at<std::uint16_t>(d, vpos + 18);
        const auto len = at<std::uint16_t>(d, vpos + 20);
        const std::size_t body = vpos + 54;
        if (body + len > point_offset) throw InputError(path, "a variable length record runs into the point data");
        if (user == "laszip encoded")
            throw InputError(path, "this is a LAZ (compressed) file; decompress it first, e.g. "
                                   "'laszip -i in.laz -o out.las' or 'pdal translate in.laz out.las'");
        if (user == "LASF_Spec" && rec_id == 4) {
            std::size_t eoff = 0;
            for (std::size_t e = 0; e + 192 <= len; e += 192) {
                const std::byte* q = d + body + e;
                const int dtype = int(std::uint8_t(q[2]));
                const int opts = int(std::uint8_t(q[3]));
                std::string name(reinterpret_cast<const char*>(q + 4), strnlen(reinterpret_cast<const char*>(q + 4), 32));
                std::size_t bytes = 0;
                static constexpr std::size_t sizes[11] = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
                if (dtype == 0) bytes = std::size_t(opts);
                else if (dtype <= 10) bytes = sizes[dtype];
                else if (dtype <= 30) bytes = sizes[(dtype - 1) % 10 + 1] * std::size_t((dtype - 1) / 10 + 1);
                if (auto t = extra_bytes_type(dtype)) {
                    ExtraBytes eb{name, *t, eoff};
                    if (opts & 8) eb.scale = at<double>(q, 112);
                    if (opts & 16) eb.add = at<double>(q, 136);
                    extras.push_back(eb);
                }
                eoff += bytes;
            }
        }
        vpos = body + len;
    }

    // The header's count is the truth: what follows the points (LAS 1.3 waveform packets, LAS 1.4 extended
    // VLRs, padding some writers add) is not points. Only a file too short for its declared points is refused.
    std::uint64_t data_end = size;
    if (evlr_start > point_offset && evlr_start <= size) data_end = evlr_start;
    const std::uint64_t available = data_end - point_offset;
    if (count > available / record_length)
        throw InputError(path, fmt::format("truncated: the header declares {} points ({} bytes) but only {} bytes of "
                                           "point data follow",
                                           count, count * record_length, available));

    CloudFile out;
    out.encoding = fmt::format("LAS {}.{} format {}", major, minor, format);
    PointCloud& cloud = out.cloud;
    const std::size_t n = std::size_t(count);
    const std::size_t stride = record_length;
    const LasLayout L = layout_for(format);
    cloud.resize_for_overwrite(n);
    if (n > 0) {
        const std::byte* r0 = d + point_offset;
        double first[3];
        for (int k = 0; k < 3; ++k) first[k] = at<std::int32_t>(r0, std::size_t(4 * k)) * scale[k] + offset[k];
        cloud.origin = pick_origin(first[0], first[1], first[2]);
    }
    cloud.intensity.resize(n);
    cloud.classification.resize(n);
    if (L.time >= 0) cloud.time.resize(n);
    if (L.rgb >= 0) cloud.rgb.resize(n);
    Array<std::uint16_t> psid;
    psid.resize(n);
    Array<std::uint16_t> rgb16;  // kept until the file's colour depth is known
    if (L.rgb >= 0) rgb16.resize(3 * n);
    const std::size_t extra_base = kBaseSize[std::size_t(format)];
    for (const auto& e : extras) cloud.add_field(e.name, e.scale != 1.0 || e.add != 0.0 ? ScalarType::Float32 : e.type);
    const bool sw = std::endian::native == std::endian::big;
    const Eigen::Vector3d o = cloud.origin;
    const double shift[3] = {offset[0] - o.x(), offset[1] - o.y(), offset[2] - o.z()};
    // Each record is independent, so the parallel decode gives the same result for any thread count.
    for_each_record_block(file, point_offset, stride, n, [&](const std::byte* recs, std::size_t first, std::size_t count) {
        for (std::size_t j = 0; j < count; ++j) {
            const std::size_t i = first + j;
            const std::byte* p = recs + j * stride;
            cloud.x[i] = float(load<std::int32_t>(p, sw) * scale[0] + shift[0]);
            cloud.y[i] = float(load<std::int32_t>(p + 4, sw) * scale[1] + shift[1]);
            cloud.z[i] = float(load<std::int32_t>(p + 8, sw) * scale[2] + shift[2]);
            cloud.intensity[i] = float(load<std::uint16_t>(p + 12, sw));
            const auto cls = std::uint8_t(p[L.classification]);
            cloud.classification[i] = L.legacy ? std::uint8_t(cls & 0x1F) : cls;
            psid[i] = load<std::uint16_t>(p + L.psid, sw);
            if (L.time >= 0) cloud.time[i] = load<double>(p + L.time, sw);
            if (L.rgb >= 0)
                for (int c = 0; c < 3; ++c) rgb16[3 * i + std::size_t(c)] = load<std::uint16_t>(p + L.rgb + 2 * c, sw);
            for (std::size_t k = 0; k < extras.size(); ++k) {
                const auto& e = extras[k];
                cloud.extra[k].values[i] = float(value_as_double(p + extra_base + e.offset, e.type, sw) * e.scale + e.add);
            }
        }
    });
    if (L.rgb >= 0) {
        // The specification asks for 16-bit colour, but many writers store 8-bit values unscaled: when no
        // channel in the file exceeds 255, take the values as they are.
        const bool eight_bit = std::all_of(rgb16.begin(), rgb16.end(), [](std::uint16_t v) { return v <= 255; });
        const int sh = eight_bit ? 0 : 8;
        for (std::size_t i = 0; i < n; ++i)
            cloud.rgb[i] = Rgb{std::uint8_t(rgb16[3 * i] >> sh), std::uint8_t(rgb16[3 * i + 1] >> sh),
                               std::uint8_t(rgb16[3 * i + 2] >> sh)};
    }
    if (std::any_of(psid.begin(), psid.end(), [](std::uint16_t v) { return v != 0; })) cloud.scan_id = std::move(psid);
    out.dropped_invalid = check_finite(cloud, path, options.drop_invalid);
    return out;
}

void write_las(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
    const int format = cloud.has_rgb() ? 7 : 6;
    const std::size_t base_size = kBaseSize[std::size_t(format)];
    std::size_t extra_size = 0;
    for (const auto& f : cloud.extra) extra_size += size_of(f.type);
    const std::size_t record = base_size + extra_size;
    if (record > 65535) throw InputError(path.string(), "too many extra fields for one LAS point record");
    const double s = options.las_scale_m;
    if (!(s > 0)) throw UsageError("LAS scale must be positive");

    const Bounds b = cloud.bounds();
    Eigen::Vector3d off = cloud.origin;
    if (!b.empty())
        for (int k = 0; k < 3; ++k) off[k] = std::floor(b.min[k]);
    if (!b.empty())
        for (int k = 0; k < 3; ++k)
            if ((b.max[k] - off[k]) / s > 2147483647.0)
                throw InputError(path.string(), fmt::format("extent {:.1f} m does not fit LAS integers at scale {} m",
                                                            b.max[k] - off[k], s));

    const std::size_t vlr_size = cloud.extra.empty() ? 0 : 54 + 192 * cloud.extra.size();
    const std::size_t point_offset = 375 + vlr_size;
    std::vector<std::byte> header(point_offset, std::byte{0});
    std::byte* h = header.data();
    std::memcpy(h, "LASF", 4);
    store<std::uint16_t>(h + 6, 16);  // global encoding: WKT bit, required for formats 6-10
    h[24] = std::byte{1};
    h[25] = std::byte{4};
    std::memcpy(h + 26, "indoormap", 9);
    std::memcpy(h + 58, "indoormap", 9);
    store<std::uint16_t>(h + 94, 375);
    store<std::uint32_t>(h + 96, std::uint32_t(point_offset));
    store<std::uint32_t>(h + 100, cloud.extra.empty() ? 0u : 1u);
    h[104] = std::byte(format);
    store<std::uint16_t>(h + 105, std::uint16_t(record));
    store<std::uint32_t>(h + 107, 0);  // legacy count must be 0 for formats 6-10
    for (int k = 0; k < 3; ++k) {
        store<double>(h + 131 + 8 * k, s);
        store<double>(h + 155 + 8 * k, off[k]);
    }
    const double mx[3] = {b.empty() ? 0 : b.max.x(), b.empty() ? 0 : b.max.y(), b.empty() ? 0 : b.max.z()};
    const double mn[3] = {b.empty() ? 0 : b.min.x(), b.empty() ? 0 : b.min.y(), b.empty() ? 0 : b.min.z()};
    for (int k = 0; k < 3; ++k) {
        store<double>(h + 179 + 16 * k, mx[k]);
        store<double>(h + 187 + 16 * k, mn[k]);
    }
    store<std::uint64_t>(h + 247, cloud.size());
    store<std::uint64_t>(h + 255, cloud.size());  // all points are first returns
    if (!cloud.extra.empty()) {
        std::byte* v = h + 375;
        std::memcpy(v + 2, "LASF_Spec", 9);
        store<std::uint16_t>(v + 18, 4);
        store<std::uint16_t>(v + 20, std::uint16_t(192 * cloud.extra.size()));
        std::memcpy(v + 22, "extra bytes", 11);
        for (std::size_t k = 0; k < cloud.extra.size(); ++k) {
            std::byte* q = v + 54 + 192 * k;
            q[2] = std::byte(extra_bytes_code(cloud.extra[k].type));
            const std::string& name = cloud.extra[k].name;
            std::memcpy(q + 4, name.data(), std::min<std::size_t>(name.size(), 31));
        }
    }

    AtomicFile f(path);
    f.write(header.data(), header.size());
    constexpr std::size_t chunk = 1 << 16;
    std::vector<std::byte> buf(chunk * record);
    const Eigen::Vector3d rel = (cloud.origin - off) / s;
    for (std::size_t first = 0; first < cloud.size(); first += chunk) {
        const std::size_t n = std::min(chunk, cloud.size() - first);
        std::fill(buf.begin(), buf.begin() + std::ptrdiff_t(n * record), std::byte{0});
        for (std::size_t j = 0; j < n; ++j) {
            const std::size_t i = first + j;
            std::byte* p = buf.data() + j * record;
            store<std::int32_t>(p, std::int32_t(std::llround(rel.x() + double(cloud.x[i]) / s)));
            store<std::int32_t>(p + 4, std::int32_t(std::llround(rel.y() + double(cloud.y[i]) / s)));
            store<std::int32_t>(p + 8, std::int32_t(std::llround(rel.z() + double(cloud.z[i]) / s)));
            if (cloud.has_intensity()) store_as(p + 12, ScalarType::UInt16, cloud.intensity[i]);
            p[14] = std::byte{0x11};  // return 1 of 1
            if (cloud.has_classification()) p[16] = std::byte(cloud.classification[i]);
            if (cloud.has_scan_id()) store<std::uint16_t>(p + 20, cloud.scan_id[i]);
            if (cloud.has_time()) store<double>(p + 22, cloud.time[i]);
            if (cloud.has_rgb()) {
                store<std::uint16_t>(p + 30, std::uint16_t(cloud.rgb[i].r * 257));
                store<std::uint16_t>(p + 32, std::uint16_t(cloud.rgb[i].g * 257));
                store<std::uint16_t>(p + 34, std::uint16_t(cloud.rgb[i].b * 257));
            }
            std::size_t eo = base_size;
            for (const auto& e : cloud.extra) {
                store_as(p + eo, e.type, e.values[i]);
                eo += size_of(e.type);
            }
        }
        f.write(buf.data(), n * record);
    }
    f.commit();
}

}  // namespace indoormap::io
