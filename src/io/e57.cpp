// E57 (ASTM E2807) reader, written from the standard (no E57 library is packaged for Debian 12).
//
// Every /data3D entry is one scan. Read: cartesianX/Y/Z, or sphericalRange/Azimuth/Elevation (radians)
// converted to cartesian; the scan's pose (rotation quaternion, translation) applied, taking its points into
// the file's frame, the translation being the scan's viewpoint; intensity (as stored, ScaledInteger applied);
// colorRed/Green/Blue mapped from colorLimits (or the fields' own range) to 8 bits; timeStamp as time.
// Points whose cartesianInvalidState (sphericalInvalidState for spherical scans) is not 0 are dropped and
// counted. Other fields (row/column indices, returns, normals, extensions) and images2D are not read.
// Steps: e57_pages.cpp (header, page checksums), e57_xml.cpp (scans), e57_cv.cpp (packets, bit-packing);
// this file decodes the records of every scan in parallel batches and assembles the cloud.
#include "binary.hpp"
#include "e57_read.hpp"
#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

namespace indoormap::io {

namespace e57 {

namespace {

int field_index(const ScanHeader& h, std::string_view name) {
    for (std::size_t k = 0; k < h.fields.size(); ++k)
        if (h.fields[k].name == name) return int(k);
    return -1;
}

// Which prototype field plays which role, and where its bytestream lies.
ScanPlan plan_scan(const PagedFile& file, const ScanHeader& h, std::size_t index) {
    ScanPlan p;
    p.header = &h;
    p.label = fmt::format("scan {} ('{}')", index, h.name);
    p.field.fill(-1);
    const std::array<int, 3> cart = {field_index(h, "cartesianX"), field_index(h, "cartesianY"), field_index(h, "cartesianZ")};
    const std::array<int, 3> sph = {field_index(h, "sphericalRange"), field_index(h, "sphericalAzimuth"),
                                    field_index(h, "sphericalElevation")};
    const auto all = [](const std::array<int, 3>& a) { return a[0] >= 0 && a[1] >= 0 && a[2] >= 0; };
    if (all(cart)) {
        std::copy(cart.begin(), cart.end(), p.field.begin());
        p.field[kInvalid] = field_index(h, "cartesianInvalidState");
    } else if (all(sph)) {
        p.spherical = true;
        std::copy(sph.begin(), sph.end(), p.field.begin());
        p.field[kInvalid] = field_index(h, "sphericalInvalidState");
    } else {
        throw InputError(file.path(), p.label + ": its points have neither cartesianX/Y/Z nor "
                                                "sphericalRange/Azimuth/Elevation");
    }
    p.field[kIntensity] = field_index(h, "intensity");
    p.field[kRed] = field_index(h, "colorRed");
    p.field[kGreen] = field_index(h, "colorGreen");
    p.field[kBlue] = field_index(h, "colorBlue");
    if (!(p.has(kRed) && p.has(kGreen) && p.has(kBlue))) p.field[kRed] = p.field[kGreen] = p.field[kBlue] = -1;
    p.field[kTime] = field_index(h, "timeStamp");
    if (h.pose) {
        p.rotation = h.pose->orientation.toRotationMatrix();
        p.translation = h.pose->position;
    }
    p.streams = locate_bytestreams(file, h, p.label);
    return p;
}

}  // namespace

std::vector<ScanPlan> plan_scans(const PagedFile& file, const std::vector<ScanHeader>& headers) {
    std::vector<ScanPlan> plans;
    std::uint64_t records = 0, bytes = 0;
    for (std::size_t k = 0; k < headers.size(); ++k) {
        plans.push_back(plan_scan(file, headers[k], k));
        plans.back().begin = std::size_t(records);
        records += headers[k].record_count;
        for (const Field& f : headers[k].fields) bytes += (headers[k].record_count * f.bits + 7) / 8;
        // Each section was checked against its own length; scans that share one section must not
        // multiply the points a small file can make us allocate.
        if (records > 8 * file.logical_size() || bytes > file.logical_size())
            throw InputError(file.path(), fmt::format("its scans declare {} points, more than the file's {} bytes can hold",
                                                      records, file.logical_size()));
    }
    return plans;
}

namespace {

// Byte range of records [r0, r0 + n) in the bytestream of `f`.
std::pair<std::uint64_t, std::uint64_t> byte_range(const Field& f, std::uint64_t r0, std::size_t n) {
    const std::uint64_t bit0 = r0 * f.bits;
    return {bit0 / 8, (bit0 + n * f.bits + 7) / 8};
}

// Reads the file range that holds every used field's bytes of the batch at once (they lie in a few
// consecutive packets), unless the fields' bytes lie far apart.
const PageWindow* load_window(const PagedFile& file, const ScanPlan& p, std::uint64_t r0, std::size_t n, Scratch& s) {
    constexpr std::uint64_t kMaxWindow = std::uint64_t(8) << 20;
    std::uint64_t lo = ~std::uint64_t(0), hi = 0;
    for (int r = 0; r < kRoleCount; ++r) {
        if (!p.has(Role(r))) continue;
        const auto k = std::size_t(p.field[r]);
        const auto [b0, b1] = byte_range(p.header->fields[k], r0, n);
        if (b1 == b0) continue;
        const auto [l0, l1] = stream_span(p.streams.pieces[k], b0, std::size_t(b1 - b0));
        lo = std::min(lo, l0);
        hi = std::max(hi, l1);
    }
    if (hi <= lo || hi - lo > kMaxWindow) return nullptr;
    s.window.load(file, lo, hi);
    return &s.window;
}

// Decodes records [r0, r0 + n) of the field playing `role` into s.values[role]. Double Floats are the
// values' own bytes on a little-endian host: they are copied there straight from the pages.
void decode_role(const PagedFile& file, const ScanPlan& p, Role role, std::uint64_t r0, std::size_t n, Scratch& s,
                 const PageWindow* window = nullptr) {
    const Field& f = p.header->fields[std::size_t(p.field[role])];
    const auto& pieces = p.streams.pieces[std::size_t(p.field[role])];
    const auto [byte0, byte1] = byte_range(f, r0, n);
    const std::size_t len = std::size_t(byte1 - byte0);
    s.values[role].resize(n);
    if (std::endian::native == std::endian::little && f.kind == FieldKind::Float && f.bits == 64) {
        copy_stream(file, pieces, byte0, len, reinterpret_cast<std::byte*>(s.values[role].data()), window);
        return;
    }
    s.bytes.resize(len + 16);
    std::memset(s.bytes.data() + len, 0, 16);  // decode_values reads up to 8 bytes past the last value
    copy_stream(file, pieces, byte0, len, s.bytes.data(), window);
    decode_values(f, s.bytes.data(), unsigned(r0 * f.bits % 8), n, s.values[role].data());
}

// Colour from its limits to 8 bits. Integer ranges keep the top 8 bits (0..65535 -> v >> 8, as the LAS
// reader does; 0..255 as is); other ranges (0..1 floats) are scaled and rounded.
struct ColourScale {
    double lo = 0, factor = 1, bias = 0;
    ColourScale() = default;
    ColourScale(double min, double max) : lo(min) {
        if (!(max > min)) return;  // no range: the values as they are
        const bool integral = min == std::floor(min) && max == std::floor(max) && max - min < 1e15;
        factor = integral ? 256.0 / (max - min + 1.0) : 255.0 / (max - min);
        bias = integral ? 0.0 : 0.5;
    }
    std::uint8_t operator()(double v) const {
        const double t = (v - lo) * factor + bias;
        if (!(t > 0.0)) return 0;
        if (t >= 255.0) return 255;
        return std::uint8_t(t);  // truncation: the floor of a positive value
    }
};

Eigen::Vector3d scan_point(const ScanPlan& p, const Scratch& s, std::size_t i) {
    const double a = s.values[kX][i], b = s.values[kY][i], c = s.values[kZ][i];
    if (!p.spherical) return {a, b, c};
    // range a, azimuth b (from x towards y), elevation c (from the xy plane towards z)
    const double ce = std::cos(c);
    return {a * ce * std::cos(b), a * ce * std::sin(b), a * std::sin(c)};
}

// Coordinates of the batch's n points, from s.values into the cloud's local frame at `first`. The common
// case (cartesian, not rotated) is one plain loop per axis.
void place_points(const ScanPlan& p, const Scratch& s, std::size_t n, const Eigen::Vector3d& shift, std::size_t first,
                  PointCloud& cloud) {
    float* __restrict x = cloud.x.data() + first;
    float* __restrict y = cloud.y.data() + first;
    float* __restrict z = cloud.z.data() + first;
    // Most scans are stored in the file's frame or only moved: no rotation to pay for then.
    const bool rotated = p.rotation != Eigen::Matrix3d::Identity();
    if (!p.spherical && !rotated) {
        const double *a = s.values[kX].data(), *b = s.values[kY].data(), *c = s.values[kZ].data();
        const double sx = shift.x(), sy = shift.y(), sz = shift.z();
        for (std::size_t i = 0; i < n; ++i) x[i] = float(a[i] + sx);
        for (std::size_t i = 0; i < n; ++i) y[i] = float(b[i] + sy);
        for (std::size_t i = 0; i < n; ++i) z[i] = float(c[i] + sz);
        return;
    }
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d q = scan_point(p, s, i);
        const Eigen::Vector3d w = rotated ? Eigen::Vector3d(p.rotation * q + shift) : Eigen::Vector3d(q + shift);
        x[i] = float(w.x());
        y[i] = float(w.y());
        z[i] = float(w.z());
    }
}

// Whether each of the batch's points is kept: flagged by its invalid state, else kept when finite.
void mark_points(const ScanPlan& p, const Scratch& s, std::size_t n, std::size_t first, const PointCloud& cloud,
                 std::uint8_t* __restrict state) {
    const float *x = cloud.x.data() + first, *y = cloud.y.data() + first, *z = cloud.z.data() + first;
    // A float is not finite when its exponent bits are all set: tested on the bits, without a branch, so
    // that the loop vectorises.
    constexpr std::uint32_t kExponent = 0x7F800000u;
    const auto non_finite = [](float v) { return std::uint8_t((std::bit_cast<std::uint32_t>(v) & kExponent) == kExponent); };
    for (std::size_t i = 0; i < n; ++i)
        state[i] = std::uint8_t((non_finite(x[i]) | non_finite(y[i]) | non_finite(z[i])) * kNonFinite);
    if (!p.has(kInvalid)) return;
    const double* invalid = s.values[kInvalid].data();
    for (std::size_t i = 0; i < n; ++i)
        if (invalid[i] != 0.0) state[i] = kFlagged;
}

// Intensity, time and colour of the batch's points.
void copy_attributes(const ScanPlan& p, const Scratch& s, std::size_t n, std::size_t first, PointCloud& cloud) {
    if (p.has(kIntensity)) {
        const double* v = s.values[kIntensity].data();
        float* __restrict out = cloud.intensity.data() + first;
        for (std::size_t i = 0; i < n; ++i) out[i] = float(v[i]);
    }
    if (p.has(kTime)) std::copy_n(s.values[kTime].data(), n, cloud.time.data() + first);
    if (p.has(kRed)) {
        const ScanHeader& h = *p.header;
        const ColourScale red(h.color_min[0], h.color_max[0]), green(h.color_min[1], h.color_max[1]),
            blue(h.color_min[2], h.color_max[2]);
        const double *r = s.values[kRed].data(), *g = s.values[kGreen].data(), *b = s.values[kBlue].data();
        Rgb* __restrict out = cloud.rgb.data() + first;
        for (std::size_t i = 0; i < n; ++i) out[i] = Rgb{red(r[i]), green(g[i]), blue(b[i])};
    }
}

// Decodes records [r0, r0 + n) of one scan into points [at, at + n) of the cloud, in the cloud's local frame.
void decode_batch(const PagedFile& file, const ScanPlan& p, std::uint64_t r0, std::size_t n, std::size_t at, Scratch& s,
                  PointCloud& cloud, std::uint8_t* state) {
    const PageWindow* window = load_window(file, p, r0, n, s);
    for (int r = 0; r < kRoleCount; ++r)
        if (p.has(Role(r))) decode_role(file, p, Role(r), r0, n, s, window);
    place_points(p, s, n, p.translation - cloud.origin, at, cloud);
    mark_points(p, s, n, at, cloud, state + at);
    copy_attributes(p, s, n, at, cloud);
}

// The states of records [r0, r0 + n) of one scan: from its invalid-state field alone, or with `coordinates`
// placed as decode_batch places them (into the scratch's batch cloud) and tested as it tests them.
StateCounts batch_states(const PagedFile& file, const ScanPlan& p, std::uint64_t r0, std::size_t n,
                         const Eigen::Vector3d& origin, bool coordinates, Scratch& s) {
    std::uint8_t state[kBatch];
    if (coordinates) {
        const PageWindow* window = load_window(file, p, r0, n, s);
        for (Role r : {kX, kY, kZ, kInvalid})
            if (p.has(r)) decode_role(file, p, r, r0, n, s, window);
        s.batch.resize_for_overwrite(n);
        place_points(p, s, n, p.translation - origin, 0, s.batch);
        mark_points(p, s, n, 0, s.batch, state);
        return count_states(state, n);
    }
    if (!p.has(kInvalid)) return StateCounts{n, 0, 0};
    decode_role(file, p, kInvalid, r0, n, s);
    StateCounts c;
    for (std::size_t i = 0; i < n; ++i) c.flagged += s.values[kInvalid][i] != 0.0;
    c.kept = n - c.flagged;
    return c;
}

// False when the scan's coordinates are integers whose values, placed in the cloud's frame, are bounded far
// below float's range: none of its points can then be non-finite. Float coordinates may be anything.
bool may_be_non_finite(const ScanPlan& p, const Eigen::Vector3d& origin) {
    double bound = 0;
    for (Role r : {kX, kY, kZ}) {
        const Field& f = p.header->fields[std::size_t(p.field[r])];
        if (f.kind == FieldKind::Float) return true;
        const bool scaled = f.kind == FieldKind::ScaledInteger;
        const double scale = scaled ? f.scale : 1.0, offset = scaled ? f.offset : 0.0;
        bound = std::max({bound, std::abs(double(f.minimum) * scale + offset), std::abs(double(f.maximum) * scale + offset)});
    }
    // A spherical scan's range bounds its points' distance; a cartesian point is within sqrt(3) times the bound.
    const double reach = 2.0 * bound + (p.translation - origin).norm();
    return !(reach < 1e30);
}

}  // namespace

std::vector<ScanHeader> read_scan_headers(const PagedFile& file) {
    std::string xml(std::size_t(file.xml_length()), '\0');  // its length was checked against the file's
    file.read(file.xml_offset(), xml.size(), reinterpret_cast<std::byte*>(xml.data()));
    std::vector<ScanHeader> headers = parse_xml(xml, file.path());
    if (headers.size() > 65535)
        throw InputError(file.path(), fmt::format("{} scans; at most 65535 are read", headers.size()));
    return headers;
}

std::size_t total_records(const std::vector<ScanPlan>& plans) {
    std::size_t total = 0;
    for (const ScanPlan& p : plans) total += std::size_t(p.header->record_count);
    return total;
}

std::string encoding_of(const std::vector<ScanPlan>& plans) {
    return fmt::format("E57, {} scan{}", plans.size(), plans.size() == 1 ? "" : "s");
}

Eigen::Vector3d choose_origin(const PagedFile& file, const std::vector<ScanPlan>& plans) {
    for (const ScanPlan& p : plans) {
        if (p.header->record_count == 0) continue;
        Scratch s;
        for (Role r : {kX, kY, kZ}) decode_role(file, p, r, 0, 1, s);
        const Eigen::Vector3d w = p.rotation * scan_point(p, s, 0) + p.translation;
        return w.allFinite() ? detail::pick_origin(w.x(), w.y(), w.z()) : Eigen::Vector3d::Zero();
    }
    return Eigen::Vector3d::Zero();
}

void allocate(PointCloud& cloud, const std::vector<ScanPlan>& plans, std::size_t n) {
    cloud.resize_for_overwrite(n);
    const auto any = [&](Role r) { return std::any_of(plans.begin(), plans.end(), [r](const ScanPlan& p) { return p.has(r); }); };
    if (any(kIntensity)) cloud.intensity.resize(n);
    if (any(kRed)) cloud.rgb.resize(n);
    if (any(kTime)) cloud.time.resize(n);
    if (plans.size() > 1) cloud.scan_id.resize(n);
}

void fill_scan_fields(const std::vector<ScanPlan>& plans, std::size_t k, std::size_t at, std::size_t n, PointCloud& cloud) {
    const ScanPlan& p = plans[k];
    const auto from = [at](auto& field) { return field.begin() + std::ptrdiff_t(at); };
    if (cloud.has_scan_id()) std::fill_n(from(cloud.scan_id), n, std::uint16_t(k));
    if (cloud.has_intensity() && !p.has(kIntensity)) std::fill_n(from(cloud.intensity), n, 0.0f);
    if (cloud.has_rgb() && !p.has(kRed)) std::fill_n(from(cloud.rgb), n, Rgb{});
    if (cloud.has_time() && !p.has(kTime)) std::fill_n(from(cloud.time), n, 0.0);
}

void add_tasks(std::size_t k, std::uint64_t first, std::size_t count, std::size_t at, std::vector<Task>& tasks) {
    for (std::size_t d = 0; d < count; d += kBatch) tasks.push_back({k, first + d, std::min(kBatch, count - d), at + d});
}

void decode_tasks(const PagedFile& file, const std::vector<ScanPlan>& plans, const std::vector<Task>& tasks,
                  Scratches& scratch, PointCloud& cloud, std::uint8_t* state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tasks.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
        Scratch& s = scratch.local();
        for (std::size_t t = r.begin(); t < r.end(); ++t) {
            const Task& task = tasks[t];
            decode_batch(file, plans[task.scan], task.first, task.count, task.at, s, cloud, state);
        }
    });
}

StateCounts count_states(const std::uint8_t* state, std::size_t n) {
    StateCounts c;
    for (std::size_t i = 0; i < n; ++i) {
        c.kept += state[i] == kKeep;
        c.flagged += state[i] == kFlagged;
        c.non_finite += state[i] == kNonFinite;
    }
    return c;
}

StateCounts scan_states(const PagedFile& file, const ScanPlan& p, const Eigen::Vector3d& origin, bool coordinates,
                        Scratches& scratch) {
    const auto n = std::size_t(p.header->record_count);
    coordinates = coordinates && may_be_non_finite(p, origin);
    if (!coordinates && !p.has(kInvalid)) return StateCounts{n, 0, 0};
    const auto add = [](StateCounts a, const StateCounts& b) {
        return StateCounts{a.kept + b.kept, a.flagged + b.flagged, a.non_finite + b.non_finite};
    };
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, (n + kBatch - 1) / kBatch, 1), StateCounts{},
        [&](const tbb::blocked_range<std::size_t>& r, StateCounts c) {
            Scratch& s = scratch.local();
            for (std::size_t b = r.begin(); b < r.end(); ++b) {
                const std::size_t r0 = b * kBatch;
                c = add(c, batch_states(file, p, r0, std::min(kBatch, n - r0), origin, coordinates, s));
            }
            return c;
        },
        add);
}

void throw_non_finite(const std::string& path, const ScanPlan& p, std::size_t index, std::size_t count) {
    throw InputError(path, fmt::format("{}: point {} has a non-finite coordinate; {} such points in the scan "
                                       "(--drop-invalid skips them)",
                                       p.label, index, count));
}

FileScan file_scan(const ScanPlan& p, std::size_t begin, std::size_t end) {
    FileScan fs;
    fs.name = p.header->name;
    fs.viewpoint = p.header->pose;
    fs.begin = begin;
    fs.end = end;
    return fs;
}

void keep_points(PointCloud& cloud, const std::uint8_t* state) {
    std::vector<bool> mask(cloud.size());
    for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = state[i] == kKeep;
    cloud.filter(mask);
}

}  // namespace e57

namespace {

using namespace e57;

// Drops flagged (always) and non-finite (with drop_invalid, else an error) points; fills out.scans.
void drop_and_split(const std::string& path, const std::vector<ScanPlan>& plans, const Array<std::uint8_t>& state,
                    bool drop_invalid, CloudFile& out) {
    std::size_t kept_total = 0;
    for (const ScanPlan& p : plans) {
        const auto n = std::size_t(p.header->record_count);
        const StateCounts c = count_states(state.data() + p.begin, n);
        if (c.non_finite > 0 && !drop_invalid) {
            const auto* first = std::find(state.data() + p.begin, state.data() + p.begin + n, std::uint8_t(kNonFinite));
            throw_non_finite(path, p, std::size_t(first - (state.data() + p.begin)), c.non_finite);
        }
        out.dropped_flagged += c.flagged;
        out.dropped_invalid += c.non_finite;
        out.scans.push_back(file_scan(p, kept_total, kept_total + c.kept));
        kept_total += c.kept;
    }
    if (kept_total != out.cloud.size()) keep_points(out.cloud, state.data());
}

// Everything after the file header: the XML, every scan's packets, the decoded cloud.
CloudFile decode_file(const PagedFile& file, const ReadOptions& options) {
    const std::vector<ScanHeader> headers = read_scan_headers(file);
    const std::vector<ScanPlan> plans = plan_scans(file, headers);
    const std::size_t total = total_records(plans);

    CloudFile out;
    out.encoding = encoding_of(plans);
    out.cloud.origin = choose_origin(file, plans);
    allocate(out.cloud, plans, total);
    std::vector<Task> tasks;
    for (std::size_t k = 0; k < plans.size(); ++k) {
        const auto n = std::size_t(plans[k].header->record_count);
        fill_scan_fields(plans, k, plans[k].begin, n, out.cloud);
        add_tasks(k, 0, n, plans[k].begin, tasks);
    }
    Array<std::uint8_t> state;
    state.resize(total);  // every entry is written by the decoding
    Scratches scratch;
    decode_tasks(file, plans, tasks, scratch, out.cloud, state.data());
    drop_and_split(file.path(), plans, state, options.drop_invalid, out);
    if (out.scans.size() == 1) out.viewpoint = out.scans.front().viewpoint;
    return out;
}

}  // namespace

CloudFile read_e57(const std::filesystem::path& fspath, const ReadOptions& options) {
    const MappedFile mapped(fspath);
    const PagedFile file(mapped);
    CloudFile out;
    try {
        out = decode_file(file, options);
    } catch (const InputError&) {
        file.check_all_pages();  // a damaged page explains whatever went wrong after it
        throw;
    }
    file.check_all_pages();  // the pages no read touched (unused fields, index packets)
    return out;
}

}  // namespace indoormap::io
