#include "indoormap/core/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace indoormap {

std::string_view to_string(ScalarType t) {
    switch (t) {
        case ScalarType::Int8: return "int8";
        case ScalarType::UInt8: return "uint8";
        case ScalarType::Int16: return "int16";
        case ScalarType::UInt16: return "uint16";
        case ScalarType::Int32: return "int32";
        case ScalarType::UInt32: return "uint32";
        case ScalarType::Float32: return "float32";
        case ScalarType::Float64: return "float64";
    }
    return "?";
}

std::size_t size_of(ScalarType t) {
    switch (t) {
        case ScalarType::Int8:
        case ScalarType::UInt8: return 1;
        case ScalarType::Int16:
        case ScalarType::UInt16: return 2;
        case ScalarType::Int32:
        case ScalarType::UInt32:
        case ScalarType::Float32: return 4;
        case ScalarType::Float64: return 8;
    }
    return 0;
}

bool is_integer(ScalarType t) { return t != ScalarType::Float32 && t != ScalarType::Float64; }

namespace {
template <class V>
void resize_if_present(V& v, std::size_t n) {
    if (!v.empty()) v.resize(n, typename V::value_type{});
}
template <class V>
void resize_if_present_for_overwrite(V& v, std::size_t n) {
    if (!v.empty()) v.resize(n);
}
template <class V>
void reserve_if_present(V& v, std::size_t n) {
    if (!v.empty()) v.reserve(n);
}
}  // namespace

void PointCloud::resize(std::size_t n) {
    x.resize(n, 0.0f);
    y.resize(n, 0.0f);
    z.resize(n, 0.0f);
    resize_if_present(intensity, n);
    resize_if_present(rgb, n);
    resize_if_present(time, n);
    resize_if_present(scan_id, n);
    resize_if_present(classification, n);
    for (auto& f : extra) f.values.resize(n, 0.0f);
}

void PointCloud::resize_for_overwrite(std::size_t n) {
    x.resize(n);
    y.resize(n);
    z.resize(n);
    resize_if_present_for_overwrite(intensity, n);
    resize_if_present_for_overwrite(rgb, n);
    resize_if_present_for_overwrite(time, n);
    resize_if_present_for_overwrite(scan_id, n);
    resize_if_present_for_overwrite(classification, n);
    for (auto& f : extra) f.values.resize(n);
}

void PointCloud::reserve(std::size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
    reserve_if_present(intensity, n);
    reserve_if_present(rgb, n);
    reserve_if_present(time, n);
    reserve_if_present(scan_id, n);
    reserve_if_present(classification, n);
    for (auto& f : extra) f.values.reserve(n);
}

Bounds PointCloud::bounds() const {
    Bounds b;
    if (empty()) return b;
    float lo[3] = {x[0], y[0], z[0]}, hi[3] = {x[0], y[0], z[0]};
    const std::size_t n = size();
    for (std::size_t i = 1; i < n; ++i) {
        lo[0] = std::min(lo[0], x[i]);
        hi[0] = std::max(hi[0], x[i]);
        lo[1] = std::min(lo[1], y[i]);
        hi[1] = std::max(hi[1], y[i]);
        lo[2] = std::min(lo[2], z[i]);
        hi[2] = std::max(hi[2], z[i]);
    }
    b.min = origin + Eigen::Vector3d(lo[0], lo[1], lo[2]);
    b.max = origin + Eigen::Vector3d(hi[0], hi[1], hi[2]);
    return b;
}

const ScalarField* PointCloud::find_field(std::string_view name) const {
    for (const auto& f : extra)
        if (f.name == name) return &f;
    return nullptr;
}

ScalarField* PointCloud::find_field(std::string_view name) {
    for (auto& f : extra)
        if (f.name == name) return &f;
    return nullptr;
}

ScalarField& PointCloud::add_field(std::string_view name, ScalarType type, float fill) {
    if (auto* f = find_field(name)) return *f;
    extra.push_back(ScalarField{std::string(name), type, Array<float>(size(), fill)});
    return extra.back();
}

std::vector<std::string> PointCloud::field_names() const {
    std::vector<std::string> names{"x", "y", "z"};
    if (has_intensity()) names.emplace_back("intensity");
    if (has_rgb()) names.insert(names.end(), {"red", "green", "blue"});
    if (has_time()) names.emplace_back("time");
    if (has_scan_id()) names.emplace_back("scan_id");
    if (has_classification()) names.emplace_back("classification");
    for (const auto& f : extra) names.push_back(f.name);
    return names;
}

namespace {
// Append `src` (of length m, or empty meaning absent) to `dst` (of length n, or empty meaning absent).
template <class T>
void append_field(Array<T>& dst, std::size_t n, const Array<T>& src, std::size_t m) {
    if (dst.empty() && src.empty()) return;
    if (dst.empty()) dst.resize(n, T{});
    if (src.empty())
        dst.resize(n + m, T{});
    else
        dst.insert(dst.end(), src.begin(), src.end());
}
}  // namespace

void PointCloud::move_origin(const Eigen::Vector3d& to) {
    const Eigen::Vector3d shift = origin - to;
    origin = to;
    if (shift.isZero()) return;
    for (std::size_t i = 0; i < size(); ++i) {
        x[i] = float(shift.x() + x[i]);
        y[i] = float(shift.y() + y[i]);
        z[i] = float(shift.z() + z[i]);
    }
}

void PointCloud::append(const PointCloud& other) {
    const std::size_t n = size(), m = other.size();
    if (m == 0) return;
    if (n == 0 && extra.empty() && intensity.empty() && rgb.empty() && time.empty() && scan_id.empty() &&
        classification.empty()) {
        *this = other;
        return;
    }
    const Eigen::Vector3d shift = other.origin - origin;
    reserve(n + m);
    if (shift.isZero()) {
        x.insert(x.end(), other.x.begin(), other.x.end());
        y.insert(y.end(), other.y.begin(), other.y.end());
        z.insert(z.end(), other.z.begin(), other.z.end());
    } else {
        for (std::size_t i = 0; i < m; ++i) {
            x.push_back(float(shift.x() + other.x[i]));
            y.push_back(float(shift.y() + other.y[i]));
            z.push_back(float(shift.z() + other.z[i]));
        }
    }
    append_field(intensity, n, other.intensity, m);
    append_field(rgb, n, other.rgb, m);
    append_field(time, n, other.time, m);
    append_field(scan_id, n, other.scan_id, m);
    append_field(classification, n, other.classification, m);
    for (auto& f : extra) {
        const ScalarField* of = other.find_field(f.name);
        if (of)
            f.values.insert(f.values.end(), of->values.begin(), of->values.end());
        else
            f.values.resize(n + m, 0.0f);
    }
    for (const auto& of : other.extra) {
        if (find_field(of.name)) continue;
        ScalarField f{of.name, of.type, Array<float>(n, 0.0f)};
        f.values.insert(f.values.end(), of.values.begin(), of.values.end());
        extra.push_back(std::move(f));
    }
}

namespace {
template <class T>
void filter_field(Array<T>& v, const std::vector<bool>& keep) {
    if (v.empty()) return;
    std::size_t j = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
        if (keep[i]) v[j++] = v[i];
    v.resize(j);
}

template <class T>
Array<T> slice_field(const Array<T>& v, std::size_t begin, std::size_t end) {
    if (v.empty()) return {};
    return Array<T>(v.begin() + std::ptrdiff_t(begin), v.begin() + std::ptrdiff_t(end));
}
}  // namespace

PointCloud PointCloud::slice(std::size_t begin, std::size_t end) const {
    if (begin > end || end > size()) throw std::logic_error("PointCloud::slice: range outside the cloud");
    PointCloud c;
    c.origin = origin;
    c.x = slice_field(x, begin, end);
    c.y = slice_field(y, begin, end);
    c.z = slice_field(z, begin, end);
    c.intensity = slice_field(intensity, begin, end);
    c.rgb = slice_field(rgb, begin, end);
    c.time = slice_field(time, begin, end);
    c.scan_id = slice_field(scan_id, begin, end);
    c.classification = slice_field(classification, begin, end);
    for (const auto& f : extra) c.extra.push_back({f.name, f.type, slice_field(f.values, begin, end)});
    return c;
}

void PointCloud::filter(const std::vector<bool>& mask) {
    if (mask.size() != size()) throw std::logic_error("PointCloud::filter: mask size differs from point count");
    filter_field(x, mask);
    filter_field(y, mask);
    filter_field(z, mask);
    filter_field(intensity, mask);
    filter_field(rgb, mask);
    filter_field(time, mask);
    filter_field(scan_id, mask);
    filter_field(classification, mask);
    for (auto& f : extra) filter_field(f.values, mask);
}

void PointCloud::check_consistent() const {
    const std::size_t n = size();
    auto bad = [n](std::size_t m) { return m != 0 && m != n; };
    if (y.size() != n || z.size() != n) throw std::logic_error("PointCloud: x, y, z lengths differ");
    if (bad(intensity.size()) || bad(rgb.size()) || bad(time.size()) || bad(scan_id.size()) ||
        bad(classification.size()))
        throw std::logic_error("PointCloud: an optional field's length differs from the point count");
    for (const auto& f : extra)
        if (f.values.size() != n) throw std::logic_error("PointCloud: field '" + f.name + "' has the wrong length");
}

Eigen::Vector3d local_origin_for(const Eigen::Vector3d& p) {
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
        if (std::isfinite(p[k]) && std::abs(p[k]) > 100.0) o[k] = std::round(p[k] / 100.0) * 100.0;
    return o;
}

}  // namespace indoormap
