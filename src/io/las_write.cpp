// LAS writer: LAS 1.4, point format 6 (7 with colour), extra fields as documented extra bytes; to a .laz path
// the same records LAZ-compressed (laz_write.cpp). One streaming writer, chunk by chunk: the header (its offsets
// from the bounds announced up front) when the first chunk shows the fields, each chunk's records as it comes,
// the points' own bounds patched into the header at commit. write_las is that writer with the whole cloud.
#include "binary.hpp"
#include "las_internal.hpp"
#include "stream_impl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace indoormap::io {

using namespace detail;

namespace {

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

constexpr std::size_t kBoundsAt = 179;  // max x, min x, max y, min y, max z, min z: six doubles

void store_bounds(std::byte* at, const Bounds& b) {
    for (int k = 0; k < 3; ++k) {
        store<double>(at + 16 * k, b.empty() ? 0.0 : b.max[k]);
        store<double>(at + 16 * k + 8, b.empty() ? 0.0 : b.min[k]);
    }
}

// The extra-bytes VLR (user "LASF_Spec", record 4): one 192-byte descriptor per extra field.
void store_extra_bytes_vlr(std::byte* v, const std::vector<ScalarField>& extra) {
    std::memcpy(v + 2, "LASF_Spec", 9);
    store<std::uint16_t>(v + 18, 4);
    store<std::uint16_t>(v + 20, std::uint16_t(192 * extra.size()));
    std::memcpy(v + 22, "extra bytes", 11);
    for (std::size_t k = 0; k < extra.size(); ++k) {
        std::byte* q = v + 54 + 192 * k;
        q[2] = std::byte(extra_bytes_code(extra[k].type));
        const std::string& name = extra[k].name;
        std::memcpy(q + 4, name.data(), std::min<std::size_t>(name.size(), 31));
    }
}

bool within(const Bounds& inner, const Bounds& outer) {
    return inner.empty() || (!outer.empty() && (inner.min.array() >= outer.min.array()).all() &&
                             (inner.max.array() <= outer.max.array()).all());
}

}  // namespace

namespace detail {

LasLayoutOut las_layout_for(const std::filesystem::path& path, const PointCloud& fields, const Bounds& b,
                            const WriteOptions& options) {
    LasLayoutOut l;
    l.format = fields.has_rgb() ? 7 : 6;
    std::size_t extra_size = 0;
    for (const auto& f : fields.extra) extra_size += size_of(f.type);
    l.record_length = kLasBaseSize[std::size_t(l.format)] + extra_size;
    if (l.record_length > 65535) throw InputError(path.string(), "too many extra fields for one LAS point record");
    l.scale = options.las_scale_m;
    if (!(l.scale > 0)) throw UsageError("LAS scale must be positive");
    l.offset = fields.origin;
    if (b.empty()) return l;
    for (int k = 0; k < 3; ++k) l.offset[k] = std::floor(b.min[k]);
    for (int k = 0; k < 3; ++k)
        if ((b.max[k] - l.offset[k]) / l.scale > 2147483647.0)
            throw InputError(path.string(), fmt::format("extent {:.1f} m does not fit LAS integers at scale {} m",
                                                        b.max[k] - l.offset[k], l.scale));
    return l;
}

std::vector<std::byte> las_header_bytes(const PointCloud& fields, const LasLayoutOut& l, std::size_t count,
                                        const Bounds& bounds, const std::vector<std::byte>& extra_vlr, bool compressed) {
    const std::size_t eb_vlr_size = fields.extra.empty() ? 0 : 54 + 192 * fields.extra.size();
    const std::size_t point_offset = 375 + eb_vlr_size + extra_vlr.size();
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
    store<std::uint32_t>(h + 100, std::uint32_t((fields.extra.empty() ? 0 : 1) + (extra_vlr.empty() ? 0 : 1)));
    h[104] = std::byte(l.format | (compressed ? 0x80 : 0));
    store<std::uint16_t>(h + 105, std::uint16_t(l.record_length));
    store<std::uint32_t>(h + 107, 0);  // legacy count must be 0 for formats 6-10
    for (int k = 0; k < 3; ++k) {
        store<double>(h + 131 + 8 * k, l.scale);
        store<double>(h + 155 + 8 * k, l.offset[k]);
    }
    store_bounds(h + kBoundsAt, bounds);
    store<std::uint64_t>(h + 247, count);
    store<std::uint64_t>(h + 255, count);  // all points are first returns
    if (!fields.extra.empty()) store_extra_bytes_vlr(h + 375, fields.extra);
    if (!extra_vlr.empty()) std::memcpy(h + 375 + eb_vlr_size, extra_vlr.data(), extra_vlr.size());
    return header;
}

void las_encode_records(const PointCloud& cloud, const LasLayoutOut& l, std::size_t first, std::size_t n,
                        std::byte* out) {
    const double s = l.scale;
    const std::size_t record = l.record_length;
    const Eigen::Vector3d rel = (cloud.origin - l.offset) / s;
    std::fill(out, out + n * record, std::byte{0});
    for (std::size_t j = 0; j < n; ++j) {
        const std::size_t i = first + j;
        std::byte* p = out + j * record;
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
        std::size_t eo = kLasBaseSize[std::size_t(l.format)];
        for (const auto& e : cloud.extra) {
            store_as(p + eo, e.type, e.values[i]);
            eo += size_of(e.type);
        }
    }
}

}  // namespace detail

namespace {

// Uncompressed LAS: each chunk's records, encoded a block at a time.
class LasRecords final : public LasPointSink {
public:
    LasRecords(const LasLayoutOut& layout, AtomicFile& file) : layout_(layout), file_(file) {}
    void add(const PointCloud& chunk) override {
        constexpr std::size_t block = 1 << 16;
        buf_.resize(std::min(block, chunk.size()) * layout_.record_length);
        for (std::size_t first = 0; first < chunk.size(); first += block) {
            const std::size_t n = std::min(block, chunk.size() - first);
            las_encode_records(chunk, layout_, first, n, buf_.data());
            file_.write(buf_.data(), n * layout_.record_length);
        }
    }
    void finish() override {}

private:
    LasLayoutOut layout_;
    AtomicFile& file_;
    std::vector<std::byte> buf_;
};

class LasWriter final : public CloudWriter::Impl {
public:
    LasWriter(const std::filesystem::path& path, const PointCloud& layout, std::size_t points, const Bounds& bounds,
              const WriteOptions& options)
        : path_(path), file_(path), layout_(layout.slice(0, std::min<std::size_t>(1, layout.size()))),
          bounds_(bounds), options_(options), points_(points) {
        streamed = true;
    }
    void append(const PointCloud& chunk) override {
        if (!sink_) start(chunk);
        const Bounds b = chunk.bounds();
        if (!within(b, bounds_))
            throw std::logic_error(fmt::format("LAS writer: points outside the bounds announced for {}", path_.string()));
        seen_.extend(b);
        sink_->add(chunk);
    }
    void commit() override {
        if (!sink_) start(layout_);
        sink_->finish();
        std::byte b[48];
        store_bounds(b, seen_);
        file_.write_at(kBoundsAt, b, sizeof b);
        file_.commit();
    }

private:
    void start(const PointCloud& fields) {
        const bool laz = lower_extension(path_) == "laz";
        const LasLayoutOut l = las_layout_for(path_, fields, bounds_, options_);
        const std::vector<std::byte> vlr = laz ? laszip_vlr_for(l) : std::vector<std::byte>{};
        const auto header = las_header_bytes(fields, l, points_, bounds_, vlr, laz);
        file_.write(header.data(), header.size());
        if (laz) sink_ = make_laz_sink(l, points_, file_);
        else sink_ = std::make_unique<LasRecords>(l, file_);
    }

    std::filesystem::path path_;
    AtomicFile file_;
    PointCloud layout_;
    Bounds bounds_, seen_;
    WriteOptions options_;
    std::size_t points_ = 0;
    std::unique_ptr<LasPointSink> sink_;
};

}  // namespace

namespace detail {

std::unique_ptr<CloudWriter::Impl> make_las_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                   std::size_t count, const Bounds& bounds, const WriteOptions& options) {
    return std::make_unique<LasWriter>(path, layout, count, bounds, options);
}

}  // namespace detail

void write_las(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
    write_as_one_chunk(make_las_writer(path, cloud.slice(0, 0), cloud.size(), cloud.bounds(), options), cloud);
}

}  // namespace indoormap::io
