// LAS 1.0–1.4, point data record formats 0–10, read natively (no LAS library is packaged for Debian 12).
// Kept: coordinates (scale/offset applied), intensity, classification, GPS time, RGB (16-bit scaled to 8),
// point source id (as scan_id when any is non-zero) and "extra bytes" fields (LAS 1.4 VLR 4) as extras.
// Written by las_write.cpp: LAS 1.4, format 6 (or 7 with colour), extras as documented extra bytes; to a .laz
// path the same records LAZ-compressed (laz_write.cpp).
// A file whose points are LAZ-compressed is handed to the LAZ decoder (laz.cpp) after its header is parsed.
#include "binary.hpp"
#include "las_internal.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <array>
#include <cstring>
#include <optional>

namespace indoormap::io {

using namespace detail;

namespace {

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

template <class T>
T at(const std::byte* base, std::size_t off) {
    return load<T>(base + off, std::endian::native == std::endian::big);
}

// The descriptors of LAS 1.4's extra-bytes VLR (user "LASF_Spec", record 4): one per field, 192 bytes each.
void parse_extra_bytes(const std::byte* body, std::size_t len, std::vector<LasExtraBytes>& extras) {
    static constexpr std::size_t sizes[11] = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
    std::size_t eoff = 0;
    for (std::size_t e = 0; e + 192 <= len; e += 192) {
        const std::byte* q = body + e;
        const int dtype = int(std::uint8_t(q[2]));
        const int opts = int(std::uint8_t(q[3]));
        std::string name(reinterpret_cast<const char*>(q + 4), strnlen(reinterpret_cast<const char*>(q + 4), 32));
        std::size_t bytes = 0;
        if (dtype == 0) bytes = std::size_t(opts);
        else if (dtype <= 10) bytes = sizes[dtype];
        else if (dtype <= 30) bytes = sizes[(dtype - 1) % 10 + 1] * std::size_t((dtype - 1) / 10 + 1);
        if (auto t = extra_bytes_type(dtype)) {
            LasExtraBytes eb{name, *t, eoff};
            if (opts & 8) eb.scale = at<double>(q, 112);
            if (opts & 16) eb.add = at<double>(q, 136);
            extras.push_back(eb);
        }
        eoff += bytes;
    }
}

// Walk the VLRs between the header and the points: extra-bytes descriptors and the laszip VLR.
void parse_vlrs(const MappedFile& file, LasHeader& h) {
    const std::string& path = file.path();
    const std::byte* d = file.data();
    std::size_t vpos = h.header_size;
    for (std::uint32_t k = 0; k < h.vlr_count; ++k) {
        if (vpos + 54 > h.point_offset) throw InputError(path, "variable length records run into the point data");
        const std::string user(reinterpret_cast<const char*>(d + vpos + 2),
                               strnlen(reinterpret_cast<const char*>(d + vpos + 2), 16));
        const auto rec_id = at<std::uint16_t>(d, vpos + 18);
        const auto len = at<std::uint16_t>(d, vpos + 20);
        const std::size_t body = vpos + 54;
        if (body + len > h.point_offset) throw InputError(path, "a variable length record runs into the point data");
        if (user == "laszip encoded" && rec_id == 22204) {
            h.compressed = true;
            h.laszip_vlr = d + body;
            h.laszip_vlr_size = len;
        }
        if (user == "LASF_Spec" && rec_id == 4) parse_extra_bytes(d + body, len, h.extras);
        vpos = body + len;
    }
}

}  // namespace

namespace detail {

// The points must fit between the point offset and the extended VLRs (or the end of the file); whatever
// follows them (LAS 1.3 waveform packets, LAS 1.4 extended VLRs, padding some writers add) is not points.
void check_point_data_fits(const MappedFile& file, const LasHeader& h) {
    std::uint64_t data_end = file.size();
    if (h.evlr_start > h.point_offset && h.evlr_start <= file.size()) data_end = h.evlr_start;
    const std::uint64_t available = data_end - h.point_offset;
    if (h.count > available / h.record_length)
        throw InputError(file.path(), fmt::format("truncated: the header declares {} points ({} bytes) but only {} "
                                                  "bytes of point data follow",
                                                  h.count, h.count * h.record_length, available));
}


LasHeader parse_las_header(const MappedFile& file) {
    const std::string& path = file.path();
    const std::byte* d = file.data();
    const std::size_t size = file.size();
    if (size < 4 || std::memcmp(d, "LASF", 4) != 0) throw InputError(path, "not a LAS file (no 'LASF' signature)");
    if (size < 227) throw InputError(path, fmt::format("truncated: {} bytes is shorter than a LAS header", size));
    LasHeader h;
    h.major = int(std::uint8_t(d[24]));
    h.minor = int(std::uint8_t(d[25]));
    h.header_size = at<std::uint16_t>(d, 94);
    h.point_offset = at<std::uint32_t>(d, 96);
    h.vlr_count = at<std::uint32_t>(d, 100);
    const int format_byte = int(std::uint8_t(d[104]));
    h.record_length = at<std::uint16_t>(d, 105);
    h.count = at<std::uint32_t>(d, 107);
    if (h.major != 1 || h.minor > 4)
        throw InputError(path, fmt::format("unsupported LAS version {}.{} (1.0 to 1.4 are read)", h.major, h.minor));
    // LASzip marks compressed points by setting the top bits of the point format.
    h.compressed = (format_byte & 0xC0) != 0;
    h.format = format_byte & 0x3F;
    if (h.format > 10) throw InputError(path, fmt::format("unknown LAS point data format {}", h.format));
    const std::size_t base = kLasBaseSize[std::size_t(h.format)];
    if (h.record_length < base)
        throw InputError(path, fmt::format("point record length {} is shorter than format {} needs ({})",
                                           h.record_length, h.format, base));
    if (h.minor >= 4) {
        if (h.header_size < 375 || size < 375) throw InputError(path, "truncated LAS 1.4 header");
        const auto count64 = at<std::uint64_t>(d, 247);
        if (h.count == 0 || count64 != 0) h.count = count64;
        h.evlr_start = at<std::uint64_t>(d, 235);
    }
    if (h.header_size > size || h.point_offset > size || h.point_offset < h.header_size)
        throw InputError(path, fmt::format("corrupt header: header size {} / point data offset {} for a {} byte file",
                                           h.header_size, h.point_offset, size));
    for (int k = 0; k < 3; ++k) {
        h.scale[k] = at<double>(d, std::size_t(131 + 8 * k));
        h.offset[k] = at<double>(d, std::size_t(155 + 8 * k));
    }
    for (double s : h.scale)
        if (!(s > 0) || !std::isfinite(s)) throw InputError(path, "header has a zero or invalid scale factor");
    parse_vlrs(file, h);
    return h;
}

Eigen::Vector3d las_origin(const LasHeader& h, const std::byte* first_record) {
    double first[3];
    for (int k = 0; k < 3; ++k) first[k] = at<std::int32_t>(first_record, std::size_t(4 * k)) * h.scale[k] + h.offset[k];
    return pick_origin(first[0], first[1], first[2]);
}

LasTraitScan::LasTraitScan(const LasHeader& h) : stride_(h.record_length) {
    const LasLayout L = layout_for(h.format);
    psid_ = L.psid;
    rgb_ = L.rgb;
}

void LasTraitScan::add(const std::byte* recs, std::size_t count) {
    const bool sw = std::endian::native == std::endian::big;
    bool ids = false, wide = false;
    for (std::size_t j = 0; j < count; ++j) {
        const std::byte* p = recs + j * stride_;
        ids |= load<std::uint16_t>(p + psid_, sw) != 0;
        if (rgb_ >= 0)
            for (int c = 0; c < 3; ++c) wide |= load<std::uint16_t>(p + rgb_ + 2 * c, sw) > 255;
    }
    traits.source_ids = traits.source_ids || ids;
    traits.eight_bit_rgb = traits.eight_bit_rgb && !wide;
}

LasCloudBuilder::LasCloudBuilder(const LasHeader& h, std::size_t n, const std::byte* first_record)
    : LasCloudBuilder(h, n, n > 0 ? las_origin(h, first_record) : Eigen::Vector3d::Zero()) {}

LasCloudBuilder::LasCloudBuilder(const LasHeader& h, std::size_t n, const Eigen::Vector3d& origin, LasChunkStorage storage)
    : h_(h) {
    const LasLayout L = layout_for(h.format);
    classification_ = L.classification;
    psid_ = L.psid;
    time_ = L.time;
    rgb_ = L.rgb;
    legacy_ = L.legacy;
    PointCloud& cloud = out_.cloud;
    cloud = std::move(storage.cloud);
    psid_values_ = std::move(cloud.scan_id.empty() ? storage.psid : cloud.scan_id);  // scan ids are set by take()
    cloud.scan_id = {};
    rgb16_ = std::move(storage.rgb16);
    cloud.resize_for_overwrite(n);
    cloud.origin = origin;
    cloud.intensity.resize(n);
    cloud.classification.resize(n);
    if (time_ >= 0) cloud.time.resize(n);
    if (rgb_ >= 0) {
        cloud.rgb.resize(n);
        rgb16_.resize(3 * n);
    }
    psid_values_.resize(n);
    for (const auto& e : h.extras) cloud.add_field(e.name, e.scale != 1.0 || e.add != 0.0 ? ScalarType::Float32 : e.type);
    for (int k = 0; k < 3; ++k) shift_[k] = h.offset[k] - cloud.origin[k];
}

void LasCloudBuilder::add(const std::byte* recs, std::size_t first, std::size_t count) {
    const bool sw = std::endian::native == std::endian::big;
    PointCloud& cloud = out_.cloud;
    const std::size_t stride = h_.record_length;
    const std::size_t extra_base = kLasBaseSize[std::size_t(h_.format)];
    const double* scale = h_.scale;
    for (std::size_t j = 0; j < count; ++j) {
        const std::size_t i = first + j;
        const std::byte* p = recs + j * stride;
        cloud.x[i] = float(load<std::int32_t>(p, sw) * scale[0] + shift_[0]);
        cloud.y[i] = float(load<std::int32_t>(p + 4, sw) * scale[1] + shift_[1]);
        cloud.z[i] = float(load<std::int32_t>(p + 8, sw) * scale[2] + shift_[2]);
        cloud.intensity[i] = float(load<std::uint16_t>(p + 12, sw));
        const auto cls = std::uint8_t(p[classification_]);
        cloud.classification[i] = legacy_ ? std::uint8_t(cls & 0x1F) : cls;
        psid_values_[i] = load<std::uint16_t>(p + psid_, sw);
        if (time_ >= 0) cloud.time[i] = load<double>(p + time_, sw);
        if (rgb_ >= 0)
            for (int c = 0; c < 3; ++c) rgb16_[3 * i + std::size_t(c)] = load<std::uint16_t>(p + rgb_ + 2 * c, sw);
        for (std::size_t k = 0; k < h_.extras.size(); ++k) {
            const auto& e = h_.extras[k];
            cloud.extra[k].values[i] = float(value_as_double(p + extra_base + e.offset, e.type, sw) * e.scale + e.add);
        }
    }
}

LasTraits LasCloudBuilder::traits() const {
    LasTraits t;
    // The specification asks for 16-bit colour, but many writers store 8-bit values unscaled: when no
    // channel in the file exceeds 255, take the values as they are.
    t.eight_bit_rgb = std::all_of(rgb16_.begin(), rgb16_.end(), [](std::uint16_t v) { return v <= 255; });
    t.source_ids = std::any_of(psid_values_.begin(), psid_values_.end(), [](std::uint16_t v) { return v != 0; });
    return t;
}

PointCloud LasCloudBuilder::take(const LasTraits& traits, LasChunkStorage* spare) {
    PointCloud& cloud = out_.cloud;
    const std::size_t n = cloud.size();
    if (rgb_ >= 0) {
        const int sh = traits.eight_bit_rgb ? 0 : 8;
        for (std::size_t i = 0; i < n; ++i)
            cloud.rgb[i] = Rgb{std::uint8_t(rgb16_[3 * i] >> sh), std::uint8_t(rgb16_[3 * i + 1] >> sh),
                               std::uint8_t(rgb16_[3 * i + 2] >> sh)};
    }
    if (traits.source_ids) cloud.scan_id = std::move(psid_values_);
    if (spare) {
        spare->psid = std::move(psid_values_);
        spare->rgb16 = std::move(rgb16_);
    }
    return std::move(cloud);
}

CloudFile LasCloudBuilder::finish(const std::string& path, const ReadOptions& options, std::string encoding) {
    CloudFile out;
    out.cloud = take(traits());
    out.encoding = std::move(encoding);
    out.dropped_invalid = check_finite(out.cloud, path, options.drop_invalid);
    return out;
}

}  // namespace detail

CloudFile read_las(const std::filesystem::path& fspath, const ReadOptions& options) {
    MappedFile file(fspath);
    const LasHeader h = parse_las_header(file);
    // A compressed body is decoded whatever the extension says: LAZ is LAS with compressed points.
    if (h.compressed) return read_laz_points(file, h, options);
    check_point_data_fits(file, h);
    const std::size_t n = std::size_t(h.count);
    LasCloudBuilder builder(h, n, n > 0 ? file.data() + h.point_offset : nullptr);
    // Each record is independent, so the parallel decode gives the same result for any thread count.
    for_each_record_block(file, h.point_offset, h.record_length, n,
                          [&](const std::byte* recs, std::size_t first, std::size_t count) { builder.add(recs, first, count); });
    return builder.finish(file.path(), options, fmt::format("LAS {}.{} format {}", h.major, h.minor, h.format));
}

}  // namespace indoormap::io
