// PLY: ascii, binary_little_endian and binary_big_endian. The "vertex" element is read; every property
// other than the known ones (x y z, intensity, red green blue, time, scan_id, classification) is kept as an
// extra field, so labels written by other tools survive. Other elements (faces, ...) are skipped.
#include "binary.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"
#include "record_codec.hpp"
#include "record_stream.hpp"

#include <fmt/format.h>

#include <optional>

namespace indoormap::io {

using namespace detail;

namespace {

std::optional<ScalarType> ply_type(std::string_view t) {
    if (t == "char" || t == "int8") return ScalarType::Int8;
    if (t == "uchar" || t == "uint8") return ScalarType::UInt8;
    if (t == "short" || t == "int16") return ScalarType::Int16;
    if (t == "ushort" || t == "uint16") return ScalarType::UInt16;
    if (t == "int" || t == "int32") return ScalarType::Int32;
    if (t == "uint" || t == "uint32") return ScalarType::UInt32;
    if (t == "float" || t == "float32") return ScalarType::Float32;
    if (t == "double" || t == "float64") return ScalarType::Float64;
    return std::nullopt;
}

std::string_view ply_type_name(ScalarType t) {
    switch (t) {
        case ScalarType::Int8: return "char";
        case ScalarType::UInt8: return "uchar";
        case ScalarType::Int16: return "short";
        case ScalarType::UInt16: return "ushort";
        case ScalarType::Int32: return "int";
        case ScalarType::UInt32: return "uint";
        case ScalarType::Float32: return "float";
        case ScalarType::Float64: return "double";
    }
    return "float";
}

struct PlyProperty {
    std::string name;
    ScalarType type = ScalarType::Float32;
    bool is_list = false;
    ScalarType count_type = ScalarType::UInt8;
};

struct PlyElement {
    std::string name;
    std::size_t count = 0;
    std::vector<PlyProperty> properties;
    bool has_list() const {
        for (const auto& p : properties)
            if (p.is_list) return true;
        return false;
    }
    std::size_t fixed_size() const {
        std::size_t s = 0;
        for (const auto& p : properties) s += size_of(p.type);
        return s;
    }
};

enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

struct PlyHeader {
    PlyFormat format = PlyFormat::Ascii;
    std::vector<PlyElement> elements;
    std::optional<Viewpoint> viewpoint;
    std::size_t data_offset = 0;
};

PlyHeader parse_header(const MappedFile& file) {
    const std::string& path = file.path();
    const std::string_view text = file.text();
    if (!text.starts_with("ply\n") && !text.starts_with("ply\r\n"))
        throw InputError(path, "not a PLY file (it does not start with 'ply')");
    const std::size_t end = text.find("end_header");
    if (end == std::string_view::npos || end > (1u << 20)) throw InputError(path, "PLY header has no 'end_header' line");
    std::size_t data = text.find('\n', end);
    if (data == std::string_view::npos) throw InputError(path, "PLY file ends inside its header");
    PlyHeader h;
    h.data_offset = data + 1;
    bool have_format = false;
    std::size_t pos = text.find('\n') + 1;
    int line_no = 1;
    while (pos < end) {
        std::size_t nl = text.find('\n', pos);
        const std::string_view line = text.substr(pos, nl - pos);
        pos = nl + 1;
        ++line_no;
        const auto tok = split_ws(line);
        if (tok.empty()) continue;
        const auto bad = [&](const std::string& what) {
            return InputError(path, fmt::format("PLY header line {}: {}", line_no, what));
        };
        if (tok[0] == "format") {
            if (tok.size() < 2) throw bad("format line without a format");
            if (tok[1] == "ascii") h.format = PlyFormat::Ascii;
            else if (tok[1] == "binary_little_endian") h.format = PlyFormat::BinaryLE;
            else if (tok[1] == "binary_big_endian") h.format = PlyFormat::BinaryBE;
            else throw bad("unknown format '" + std::string(tok[1]) + "'");
            have_format = true;
        } else if (tok[0] == "comment" || tok[0] == "obj_info") {
            if (tok.size() >= 5 && tok[1] == "viewpoint") {
                double v[7] = {0, 0, 0, 1, 0, 0, 0};
                const std::size_t m = std::min<std::size_t>(tok.size() - 2, 7);
                for (std::size_t k = 0; k < m; ++k)
                    if (!parse_number(tok[k + 2], v[k])) throw bad("viewpoint comment with a non-number");
                Viewpoint vp;
                vp.position = {v[0], v[1], v[2]};
                if (m == 7) vp.orientation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized();
                h.viewpoint = vp;
            }
        } else if (tok[0] == "element") {
            if (tok.size() != 3) throw bad("expected 'element NAME COUNT'");
            PlyElement e;
            e.name = std::string(tok[1]);
            double count = -1;
            if (!parse_number(tok[2], count) || count < 0 || count != std::floor(count))
                throw bad("element count '" + std::string(tok[2]) + "' is not a count");
            e.count = std::size_t(count);
            h.elements.push_back(std::move(e));
        } else if (tok[0] == "property") {
            if (h.elements.empty()) throw bad("property before any element");
            PlyProperty p;
            if (tok.size() == 5 && tok[1] == "list") {
                auto ct = ply_type(tok[2]);
                auto it = ply_type(tok[3]);
                if (!ct || !it) throw bad("unknown list property type");
                p.is_list = true;
                p.count_type = *ct;
                p.type = *it;
                p.name = std::string(tok[4]);
            } else if (tok.size() == 3) {
                auto t = ply_type(tok[1]);
                if (!t) throw bad("unknown property type '" + std::string(tok[1]) + "'");
                p.type = *t;
                p.name = std::string(tok[2]);
            } else {
                throw bad("malformed property line");
            }
            h.elements.back().properties.push_back(std::move(p));
        } else {
            throw bad("unexpected keyword '" + std::string(tok[0]) + "'");
        }
    }
    if (!have_format) throw InputError(path, "PLY header has no 'format' line");
    return h;
}

// Size in bytes of element e's records starting at p (walking list properties); throws when they run past end.
std::size_t skip_binary_element(const PlyElement& e, const std::byte* p, const std::byte* end, bool swap,
                                const std::string& path) {
    if (!e.has_list()) {
        const std::size_t s = e.fixed_size() * e.count;
        if (s > std::size_t(end - p)) throw InputError(path, "truncated in element '" + e.name + "'");
        return s;
    }
    const std::byte* q = p;
    for (std::size_t i = 0; i < e.count; ++i) {
        for (const auto& prop : e.properties) {
            if (prop.is_list) {
                if (std::size_t(end - q) < size_of(prop.count_type)) throw InputError(path, "truncated in element '" + e.name + "'");
                const double n = value_as_double(q, prop.count_type, swap);
                q += size_of(prop.count_type);
                const std::size_t s = std::size_t(n) * size_of(prop.type);
                if (n < 0 || s > std::size_t(end - q)) throw InputError(path, "truncated in element '" + e.name + "'");
                q += s;
            } else {
                if (std::size_t(end - q) < size_of(prop.type)) throw InputError(path, "truncated in element '" + e.name + "'");
                q += size_of(prop.type);
            }
        }
    }
    return std::size_t(q - p);
}

// The vertex element: where it is among the elements, its records' columns, size and count.
struct PlyVertices {
    std::size_t element = 0;
    std::vector<Column> columns;
    std::size_t stride = 0, count = 0;
};

PlyVertices ply_vertices(const PlyHeader& h, const std::string& path) {
    PlyVertices v;
    v.element = h.elements.size();
    for (std::size_t k = 0; k < h.elements.size() && v.element == h.elements.size(); ++k)
        if (h.elements[k].name == "vertex") v.element = k;
    if (v.element == h.elements.size()) throw InputError(path, "PLY file has no 'vertex' element");
    const PlyElement& ve = h.elements[v.element];
    if (ve.has_list()) throw InputError(path, "PLY vertex element has a list property, which is not supported");
    bool has[3] = {false, false, false};
    for (const auto& p : ve.properties) {
        Column c{p.name, p.type, v.stride, target_for_name(p.name)};
        if (c.target == Target::RgbPacked) c.target = Target::Extra;  // PLY has separate channels
        if (c.target == Target::X) has[0] = true;
        if (c.target == Target::Y) has[1] = true;
        if (c.target == Target::Z) has[2] = true;
        v.columns.push_back(c);
        v.stride += size_of(p.type);
    }
    if (!has[0] || !has[1] || !has[2]) throw InputError(path, "PLY vertex element lacks an x, y or z property");
    v.count = ve.count;
    return v;
}

bool ply_swap(PlyFormat f) { return (f == PlyFormat::BinaryBE) != (std::endian::native == std::endian::big); }

std::string ply_encoding(PlyFormat f) {
    return f == PlyFormat::Ascii ? "ascii" : f == PlyFormat::BinaryLE ? "binary_little_endian" : "binary_big_endian";
}

// The file offset of the binary vertex records, after the elements before them; throws when the file holds
// fewer bytes than the header declares, or (vertices last) a whole record more.
std::size_t ply_binary_body(const MappedFile& file, const PlyHeader& h, const PlyVertices& v) {
    const std::string& path = file.path();
    const std::byte* end = file.data() + file.size();
    const std::byte* p = file.data() + h.data_offset;
    for (std::size_t k = 0; k < v.element; ++k) p += skip_binary_element(h.elements[k], p, end, ply_swap(h.format), path);
    const std::size_t available = std::size_t(end - p), n = v.count, stride = v.stride;
    if (n * stride > available)
        throw InputError(path, fmt::format("truncated: the header declares {} vertices ({} bytes) but only {} "
                                           "bytes of vertex data follow",
                                           n, n * stride, available));
    if (v.element + 1 == h.elements.size() && available - n * stride >= stride)
        throw InputError(path, fmt::format("the header declares {} vertices but the file holds {} bytes more "
                                           "than that ({} vertices)",
                                           n, available - n * stride, n + (available - n * stride) / stride));
    return std::size_t(p - file.data());
}

// The ascii body: the lines of the elements before the vertices, then one line per vertex.
void read_ply_ascii(const MappedFile& file, const PlyHeader& h, PlyVertices& v, PointCloud& cloud) {
    const std::string& path = file.path();
    const std::string_view text = file.text().substr(h.data_offset);
    std::size_t pos = 0;
    auto next_line = [&](std::string_view& line) {
        while (pos < text.size()) {
            std::size_t nl = text.find('\n', pos);
            if (nl == std::string_view::npos) nl = text.size();
            line = text.substr(pos, nl - pos);
            pos = nl + 1;
            if (line.find_first_not_of(" \t\r") != std::string_view::npos) return true;
        }
        return false;
    };
    std::string_view line;
    for (std::size_t k = 0; k < v.element; ++k)
        for (std::size_t i = 0; i < h.elements[k].count; ++i)
            if (!next_line(line)) throw InputError(path, "file ends inside element '" + h.elements[k].name + "'");
    const std::vector<Column>& cols = v.columns;
    const std::size_t n = v.count;
    prepare_cloud(cloud, v.columns, n);
    std::vector<double> vals(cols.size());
    for (std::size_t i = 0; i < n; ++i) {
        if (!next_line(line))
            throw InputError(path, fmt::format("the header declares {} vertices but the file ends after {}", n, i));
        const char* b = line.data();
        const char* e = b + line.size();
        for (std::size_t c = 0; c < cols.size(); ++c) {
            while (b < e && (*b == ' ' || *b == '\t')) ++b;
            const char* t = b;
            while (b < e && *b != ' ' && *b != '\t' && *b != '\r') ++b;
            if (t == b) throw InputError(path, fmt::format("vertex {}: expected {} values, found {}", i, cols.size(), c));
            if (!parse_number({t, std::size_t(b - t)}, vals[c]))
                throw InputError(path, fmt::format("vertex {}: cannot read '{}' as a number", i,
                                                   std::string_view(t, std::size_t(b - t))));
        }
        set_text_record(cloud, cols, i, vals);
    }
    if (v.element + 1 == h.elements.size() && next_line(line))
        throw InputError(path, fmt::format("the header declares {} vertices but more data lines follow", n));
}

}  // namespace

CloudFile read_ply(const std::filesystem::path& fspath, const ReadOptions& options) {
    MappedFile file(fspath);
    const PlyHeader h = parse_header(file);
    PlyVertices v = ply_vertices(h, file.path());
    CloudFile out;
    out.viewpoint = h.viewpoint;
    out.encoding = ply_encoding(h.format);
    if (h.format != PlyFormat::Ascii) {
        const std::size_t body = ply_binary_body(file, h, v);
        prepare_cloud(out.cloud, v.columns, v.count);
        decode_binary_body(file, body, v.stride, v.count, v.columns, ply_swap(h.format), out.cloud);
    } else {
        read_ply_ascii(file, h, v, out.cloud);
    }
    out.dropped_invalid = check_finite(out.cloud, file.path(), options.drop_invalid);
    return out;
}

namespace detail {

// Binary PLY streams its vertex records; ascii PLY is read whole (its lines have no fixed size to seek to).
std::unique_ptr<CloudReader::Impl> make_ply_reader(const std::filesystem::path& path, const ReadOptions& options) {
    auto file = std::make_unique<MappedFile>(path);
    const PlyHeader h = parse_header(*file);
    PlyVertices v = ply_vertices(h, file->path());
    if (h.format == PlyFormat::Ascii) return nullptr;
    CloudHeader header;
    header.viewpoint = h.viewpoint;
    header.encoding = ply_encoding(h.format);
    const std::size_t offset = ply_binary_body(*file, h, v);
    RecordBody body{std::move(file), offset, v.stride, v.count, std::move(v.columns), ply_swap(h.format)};
    return make_record_reader(std::move(body), std::move(header), options.drop_invalid);
}

}  // namespace detail

namespace {

std::string ply_header(const std::vector<Column>& cols, std::size_t count, const WriteOptions& options) {
    std::string header = "ply\n";
    header += options.encoding == Encoding::Ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
    header += "comment written by indoormap\n";
    if (options.viewpoint) {
        const auto& v = *options.viewpoint;
        header += fmt::format("comment viewpoint {:.6f} {:.6f} {:.6f} {} {} {} {}\n", v.position.x(), v.position.y(),
                              v.position.z(), v.orientation.w(), v.orientation.x(), v.orientation.y(),
                              v.orientation.z());
    }
    header += fmt::format("element vertex {}\n", count);
    for (const auto& c : cols) header += fmt::format("property {} {}\n", ply_type_name(c.type), c.name);
    header += "end_header\n";
    return header;
}

}  // namespace

namespace detail {

std::unique_ptr<CloudWriter::Impl> make_ply_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                   std::size_t count, const WriteOptions& options) {
    return make_record_writer(path, layout, count, options, {columns_for_cloud, ply_header});
}

}  // namespace detail

void write_ply(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
    write_as_one_chunk(make_ply_writer(path, cloud.slice(0, 0), cloud.size(), options), cloud);
}

}  // namespace indoormap::io
