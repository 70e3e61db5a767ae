#include "record_codec.hpp"

#include <algorithm>
#include <cctype>

namespace indoormap::io::detail {

namespace {
std::string lower(std::string_view s) {
    std::string r(s);
    std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return r;
}

std::uint8_t to_u8_colour(double v, ScalarType t) {
    if (t == ScalarType::Float32 || t == ScalarType::Float64) v = v * 255.0;
    else if (t == ScalarType::UInt16 || t == ScalarType::Int16) v = v / 257.0;
    return std::uint8_t(std::clamp(std::lround(v), 0L, 255L));
}
}  // namespace

Target target_for_name(std::string_view raw) {
    std::string n = lower(raw);
    if (n.starts_with("scalar_")) n.erase(0, 7);
    if (n.starts_with("//")) n.erase(0, 2);
    if (n == "x") return Target::X;
    if (n == "y") return Target::Y;
    if (n == "z") return Target::Z;
    if (n == "intensity" || n == "i" || n == "reflectance") return Target::Intensity;
    if (n == "red" || n == "r" || n == "diffuse_red") return Target::Red;
    if (n == "green" || n == "g" || n == "diffuse_green") return Target::Green;
    if (n == "blue" || n == "b" || n == "diffuse_blue") return Target::Blue;
    if (n == "rgb" || n == "rgba") return Target::RgbPacked;
    if (n == "time" || n == "gps_time" || n == "gpstime" || n == "timestamp" || n == "t") return Target::Time;
    if (n == "scan_id" || n == "scanid") return Target::ScanId;
    if (n == "classification" || n == "class") return Target::Classification;
    if (n == "_") return Target::Skip;
    return Target::Extra;
}

void prepare_cloud(PointCloud& cloud, std::vector<Column>& columns, std::size_t n) {
    cloud.resize_for_overwrite(n);
    for (auto& c : columns) {
        switch (c.target) {
            case Target::Intensity: cloud.intensity.resize(n); break;
            case Target::Red:
            case Target::Green:
            case Target::Blue:
            case Target::RgbPacked: cloud.rgb.resize(n); break;
            case Target::Time: cloud.time.resize(n); break;
            case Target::ScanId: cloud.scan_id.resize(n); break;
            case Target::Classification: cloud.classification.resize(n); break;
            case Target::Extra: {
                std::string name = c.name;
                if (name.starts_with("scalar_")) name.erase(0, 7);
                if (cloud.find_field(name)) {
                    name += '_';
                    name += std::to_string(&c - columns.data());
                }
                cloud.add_field(name, c.type);
                c.extra_index = int(cloud.extra.size() - 1);
                break;
            }
            default: break;
        }
    }
}

Eigen::Vector3d origin_of_record(const std::byte* record, const std::vector<Column>& columns, bool swap) {
    double first[3] = {0, 0, 0};
    for (const auto& c : columns) {
        const int k = c.target == Target::X ? 0 : c.target == Target::Y ? 1 : c.target == Target::Z ? 2 : -1;
        if (k >= 0) first[k] = value_as_double(record + c.offset, c.type, swap);
    }
    return pick_origin(first[0], first[1], first[2]);
}

void decode_records(const std::byte* base, std::size_t stride, std::size_t first, std::size_t n,
                    const std::vector<Column>& columns, bool swap, PointCloud& cloud) {
    if (n == 0) return;
    for (const auto& c : columns) {
        switch (c.target) {
            case Target::X:
            case Target::Y:
            case Target::Z: {
                const int k = c.target == Target::X ? 0 : c.target == Target::Y ? 1 : 2;
                float* out = (k == 0 ? cloud.x : k == 1 ? cloud.y : cloud.z).data() + first;
                const double o = cloud.origin[k];
                if (o == 0.0)
                    gather(base, stride, n, c.offset, c.type, swap, out, [](auto v) { return float(v); });
                else
                    gather(base, stride, n, c.offset, c.type, swap, out, [o](auto v) { return float(double(v) - o); });
                break;
            }
            case Target::Intensity:
                gather(base, stride, n, c.offset, c.type, swap, cloud.intensity.data() + first,
                       [](auto v) { return float(v); });
                break;
            case Target::Red:
            case Target::Green:
            case Target::Blue: {
                const std::size_t ch = c.target == Target::Red ? 0 : c.target == Target::Green ? 1 : 2;
                auto* out = reinterpret_cast<std::uint8_t*>(cloud.rgb.data() + first) + ch;
                const std::byte* p = base + c.offset;
                if (c.type == ScalarType::UInt8) {
                    for (std::size_t i = 0; i < n; ++i, p += stride) out[3 * i] = std::uint8_t(*p);
                } else {
                    for (std::size_t i = 0; i < n; ++i, p += stride)
                        out[3 * i] = to_u8_colour(value_as_double(p, c.type, swap), c.type);
                }
                break;
            }
            case Target::RgbPacked: {  // PCL packs 0x00RRGGBB into a float or uint32
                const std::byte* p = base + c.offset;
                Rgb* out = cloud.rgb.data() + first;
                for (std::size_t i = 0; i < n; ++i, p += stride) {
                    const std::uint32_t v = load<std::uint32_t>(p, swap);
                    out[i] = Rgb{std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
                }
                break;
            }
            case Target::Time:
                gather(base, stride, n, c.offset, c.type, swap, cloud.time.data() + first,
                       [](auto v) { return double(v); });
                break;
            case Target::ScanId:
                gather(base, stride, n, c.offset, c.type, swap, cloud.scan_id.data() + first,
                       [](auto v) { return std::uint16_t(v); });
                break;
            case Target::Classification:
                gather(base, stride, n, c.offset, c.type, swap, cloud.classification.data() + first,
                       [](auto v) { return std::uint8_t(v); });
                break;
            case Target::Extra:
                gather(base, stride, n, c.offset, c.type, swap,
                       cloud.extra[std::size_t(c.extra_index)].values.data() + first, [](auto v) { return float(v); });
                break;
            case Target::Skip: break;
        }
    }
}

void decode_binary_body(const MappedFile& file, std::size_t offset, std::size_t stride, std::size_t n,
                        const std::vector<Column>& columns, bool swap, PointCloud& cloud) {
    if (n == 0) return;
    cloud.origin = origin_of_record(file.data() + offset, columns, swap);
    for_each_record_block(file, offset, stride, n, [&](const std::byte* recs, std::size_t first, std::size_t count) {
        decode_records(recs, stride, first, count, columns, swap, cloud);
    });
}

void prepare_chunk(PointCloud& chunk, const std::vector<Column>& source, std::vector<Column>& columns, ChunkLayout& layout,
                   std::size_t count) {
    if (!is_layout(chunk, layout)) {
        chunk = PointCloud{};
        columns = source;
        prepare_cloud(chunk, columns, count);
        layout = layout_of(chunk);
        return;
    }
    chunk.resize_for_overwrite(count);
    if (!chunk.rgb.empty()) std::fill(chunk.rgb.begin(), chunk.rgb.end(), Rgb{});
}

void set_value(PointCloud& cloud, const Column& c, std::size_t i, double v) {
    switch (c.target) {
        case Target::X: cloud.x[i] = float(v - cloud.origin.x()); break;
        case Target::Y: cloud.y[i] = float(v - cloud.origin.y()); break;
        case Target::Z: cloud.z[i] = float(v - cloud.origin.z()); break;
        case Target::Intensity: cloud.intensity[i] = float(v); break;
        case Target::Red: cloud.rgb[i].r = to_u8_colour(v, c.type); break;
        case Target::Green: cloud.rgb[i].g = to_u8_colour(v, c.type); break;
        case Target::Blue: cloud.rgb[i].b = to_u8_colour(v, c.type); break;
        case Target::RgbPacked: {
            std::uint32_t u;
            if (c.type == ScalarType::Float32) {
                const float f = float(v);
                std::memcpy(&u, &f, 4);
            } else {
                u = std::uint32_t(v);
            }
            cloud.rgb[i] = Rgb{std::uint8_t(u >> 16), std::uint8_t(u >> 8), std::uint8_t(u)};
            break;
        }
        case Target::Time: cloud.time[i] = v; break;
        case Target::ScanId: cloud.scan_id[i] = std::uint16_t(v); break;
        case Target::Classification: cloud.classification[i] = std::uint8_t(v); break;
        case Target::Extra: cloud.extra[std::size_t(c.extra_index)].values[i] = float(v); break;
        case Target::Skip: break;
    }
}

void set_text_record(PointCloud& cloud, const std::vector<Column>& columns, std::size_t i, const std::vector<double>& values) {
    if (i == 0) {
        double f[3] = {0, 0, 0};
        for (std::size_t c = 0; c < columns.size(); ++c)
            if (columns[c].target == Target::X) f[0] = values[c];
            else if (columns[c].target == Target::Y) f[1] = values[c];
            else if (columns[c].target == Target::Z) f[2] = values[c];
        cloud.origin = pick_origin(f[0], f[1], f[2]);
    }
    for (std::size_t c = 0; c < columns.size(); ++c) set_value(cloud, columns[c], i, values[c]);
}

std::vector<Column> columns_for_cloud(const PointCloud& cloud, std::size_t& record_size) {
    std::vector<Column> cols;
    const ScalarType coord = cloud.origin.isZero() ? ScalarType::Float32 : ScalarType::Float64;
    cols.push_back({"x", coord, 0, Target::X});
    cols.push_back({"y", coord, 0, Target::Y});
    cols.push_back({"z", coord, 0, Target::Z});
    if (cloud.has_intensity()) cols.push_back({"intensity", ScalarType::Float32, 0, Target::Intensity});
    if (cloud.has_rgb()) {
        cols.push_back({"red", ScalarType::UInt8, 0, Target::Red});
        cols.push_back({"green", ScalarType::UInt8, 0, Target::Green});
        cols.push_back({"blue", ScalarType::UInt8, 0, Target::Blue});
    }
    if (cloud.has_time()) cols.push_back({"time", ScalarType::Float64, 0, Target::Time});
    if (cloud.has_scan_id()) cols.push_back({"scan_id", ScalarType::UInt16, 0, Target::ScanId});
    if (cloud.has_classification()) cols.push_back({"classification", ScalarType::UInt8, 0, Target::Classification});
    for (std::size_t k = 0; k < cloud.extra.size(); ++k) {
        std::string name = cloud.extra[k].name;
        for (char& ch : name)
            if (std::isspace(static_cast<unsigned char>(ch))) ch = '_';
        cols.push_back({name, cloud.extra[k].type, 0, Target::Extra, int(k)});
    }
    record_size = 0;
    for (auto& c : cols) {
        c.offset = record_size;
        record_size += size_of(c.type);
    }
    return cols;
}

double get_value(const PointCloud& cloud, const Column& c, std::size_t i) {
    switch (c.target) {
        case Target::X: return cloud.origin.x() + double(cloud.x[i]);
        case Target::Y: return cloud.origin.y() + double(cloud.y[i]);
        case Target::Z: return cloud.origin.z() + double(cloud.z[i]);
        case Target::Intensity: return cloud.intensity[i];
        case Target::Red: return cloud.rgb[i].r;
        case Target::Green: return cloud.rgb[i].g;
        case Target::Blue: return cloud.rgb[i].b;
        case Target::RgbPacked:
            return double((std::uint32_t(cloud.rgb[i].r) << 16) | (std::uint32_t(cloud.rgb[i].g) << 8) | cloud.rgb[i].b);
        case Target::Time: return cloud.time[i];
        case Target::ScanId: return cloud.scan_id[i];
        case Target::Classification: return cloud.classification[i];
        case Target::Extra: return cloud.extra[std::size_t(c.extra_index)].values[i];
        case Target::Skip: return 0.0;
    }
    return 0.0;
}

void encode_records(const PointCloud& cloud, const std::vector<Column>& columns, std::size_t record_size,
                    std::size_t first, std::size_t n, std::byte* out) {
    for (const auto& c : columns) {
        std::byte* p = out + c.offset;
        if (c.type == ScalarType::Float32 && (c.target == Target::X || c.target == Target::Y || c.target == Target::Z)) {
            const float* src = (c.target == Target::X ? cloud.x : c.target == Target::Y ? cloud.y : cloud.z).data() + first;
            for (std::size_t i = 0; i < n; ++i, p += record_size) store<float>(p, src[i]);
        } else if (c.target == Target::RgbPacked) {
            for (std::size_t i = 0; i < n; ++i, p += record_size) {
                const Rgb& q = cloud.rgb[first + i];
                store<std::uint32_t>(p, (std::uint32_t(q.r) << 16) | (std::uint32_t(q.g) << 8) | q.b);
            }
        } else {
            for (std::size_t i = 0; i < n; ++i, p += record_size) store_as(p, c.type, get_value(cloud, c, first + i));
        }
    }
}

void append_number(std::string& out, double v, const Column& c) {
    char buf[64];
    std::to_chars_result r;
    if (c.target == Target::RgbPacked && c.type == ScalarType::Float32) {
        const std::uint32_t u = std::uint32_t(v);
        float fv;
        std::memcpy(&fv, &u, 4);
        r = std::to_chars(buf, buf + sizeof buf, fv);
    } else if (c.target == Target::X || c.target == Target::Y || c.target == Target::Z)
        r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 4);
    else if (is_integer(c.type) || c.target == Target::Red || c.target == Target::Green || c.target == Target::Blue)
        r = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(std::llround(v)));
    else if (c.type == ScalarType::Float32)
        r = std::to_chars(buf, buf + sizeof buf, float(v));
    else
        r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
}

}  // namespace indoormap::io::detail

namespace indoormap::io::detail {

void write_text_rows(AtomicFile& f, const PointCloud& cloud, const std::vector<Column>& columns, std::string buf) {
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        for (std::size_t c = 0; c < columns.size(); ++c) {
            if (c) buf += ' ';
            append_number(buf, get_value(cloud, columns[c], i), columns[c]);
        }
        buf += '\n';
        if (buf.size() > (1u << 20)) {
            f.write(buf);
            buf.clear();
        }
    }
    f.write(buf);
}

void write_binary_records(AtomicFile& f, const PointCloud& cloud, const std::vector<Column>& columns, std::size_t record_size) {
    constexpr std::size_t chunk = 1 << 16;
    std::vector<std::byte> buf(std::min(chunk, cloud.size()) * record_size);
    for (std::size_t first = 0; first < cloud.size(); first += chunk) {
        const std::size_t n = std::min(chunk, cloud.size() - first);
        encode_records(cloud, columns, record_size, first, n, buf.data());
        f.write(buf.data(), n * record_size);
    }
}

}  // namespace indoormap::io::detail
