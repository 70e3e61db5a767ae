// PCD v0.7 (PCL's format): DATA ascii, binary and binary_compressed (LZF, column-major), with the VIEWPOINT
// header. Fields named "_" are padding; fields with COUNT > 1 become name_0, name_1, ... extras.
#include "binary.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"
#include "record_codec.hpp"
#include "record_stream.hpp"

#include <fmt/format.h>

extern "C" {
#include <liblzf/lzf.h>
}

namespace indoormap::io {

using namespace detail;

namespace {

struct PcdField {
    std::string name;
    std::size_t size = 4;
    char type = 'F';
    std::size_t count = 1;
};

std::optional<ScalarType> pcd_scalar(char type, std::size_t size) {
    if (type == 'F' && size == 4) return ScalarType::Float32;
    if (type == 'F' && size == 8) return ScalarType::Float64;
    if (type == 'I' && size == 1) return ScalarType::Int8;
    if (type == 'I' && size == 2) return ScalarType::Int16;
    if (type == 'I' && size == 4) return ScalarType::Int32;
    if (type == 'U' && size == 1) return ScalarType::UInt8;
    if (type == 'U' && size == 2) return ScalarType::UInt16;
    if (type == 'U' && size == 4) return ScalarType::UInt32;
    return std::nullopt;
}

// What a PCD header says.
struct PcdHeader {
    std::vector<PcdField> fields;
    std::size_t width = 0, height = 1, points = 0;
    std::string data_kind;
    std::optional<Viewpoint> viewpoint;
    std::size_t data_offset = 0;  // just past the DATA line
};

// The header at the start of text (the file at path), up to its DATA line, checked for consistency.
PcdHeader read_pcd_header(std::string_view text, const std::string& path) {
    PcdHeader hd;
    std::vector<PcdField>& fields = hd.fields;
    bool have_points = false, have_width = false;
    std::size_t pos = 0;
    int line_no = 0;
    while (hd.data_kind.empty()) {
        if (pos >= text.size() || pos > (1u << 20)) throw InputError(path, "PCD header has no DATA line");
        std::size_t nl = text.find('\n', pos);
        if (nl == std::string_view::npos) nl = text.size();
        const std::string_view line = text.substr(pos, nl - pos);
        pos = nl + 1;
        ++line_no;
        const auto tok = split_ws(line);
        if (tok.empty() || tok[0].starts_with("#")) continue;
        const auto bad = [&](const std::string& what) {
            return InputError(path, fmt::format("PCD header line {}: {}", line_no, what));
        };
        const auto count_of = [&](std::string_view t) {
            double v = -1;
            if (!parse_number(t, v) || v < 0 || v != std::floor(v)) throw bad("'" + std::string(t) + "' is not a count");
            return std::size_t(v);
        };
        const std::string_view key = tok[0];
        if (key == "VERSION") {
        } else if (key == "FIELDS") {
            for (std::size_t k = 1; k < tok.size(); ++k) fields.push_back({std::string(tok[k])});
        } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
            if (tok.size() != fields.size() + 1) throw bad(std::string(key) + " does not list one entry per field");
            for (std::size_t k = 1; k < tok.size(); ++k) {
                if (key == "SIZE") fields[k - 1].size = count_of(tok[k]);
                else if (key == "COUNT") fields[k - 1].count = count_of(tok[k]);
                else fields[k - 1].type = tok[k].empty() ? '?' : tok[k][0];
            }
        } else if (key == "WIDTH") {
            if (tok.size() != 2) throw bad("malformed WIDTH");
            hd.width = count_of(tok[1]);
            have_width = true;
        } else if (key == "HEIGHT") {
            if (tok.size() != 2) throw bad("malformed HEIGHT");
            hd.height = count_of(tok[1]);
        } else if (key == "POINTS") {
            if (tok.size() != 2) throw bad("malformed POINTS");
            hd.points = count_of(tok[1]);
            have_points = true;
        } else if (key == "VIEWPOINT") {
            if (tok.size() != 8) throw bad("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
            double v[7];
            for (int k = 0; k < 7; ++k)
                if (!parse_number(tok[std::size_t(k) + 1], v[k])) throw bad("VIEWPOINT value is not a number");
            Viewpoint vp;
            vp.position = {v[0], v[1], v[2]};
            Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
            vp.orientation = q.norm() > 0 ? q.normalized() : Eigen::Quaterniond::Identity();
            hd.viewpoint = vp;
        } else if (key == "DATA") {
            if (tok.size() != 2) throw bad("malformed DATA");
            hd.data_kind = std::string(tok[1]);
            if (hd.data_kind != "ascii" && hd.data_kind != "binary" && hd.data_kind != "binary_compressed")
                throw bad("unknown DATA kind '" + hd.data_kind + "'");
        } else {
            if (line_no == 1) throw InputError(path, "not a PCD file (no PCD header)");
            throw bad("unexpected keyword '" + std::string(key) + "'");
        }
    }
    if (fields.empty()) throw InputError(path, "PCD header has no FIELDS line");
    if (!have_width) hd.width = hd.points;
    if (!have_points) hd.points = hd.width * hd.height;
    if (hd.points != hd.width * hd.height)
        throw InputError(path, fmt::format("the header is inconsistent: POINTS {} but WIDTH x HEIGHT = {} x {} = {}",
                                           hd.points, hd.width, hd.height, hd.width * hd.height));
    hd.data_offset = pos;
    return hd;
}

// The columns of a record of these fields (name_0, name_1, ... for a COUNT > 1), and in stride its size.
std::vector<Column> pcd_columns(const std::vector<PcdField>& fields, const std::string& path, std::size_t& stride) {
    std::vector<Column> cols;
    stride = 0;
    bool has[3] = {false, false, false};
    for (const auto& f : fields) {
        auto t = pcd_scalar(f.type, f.size);
        if (!t) throw InputError(path, fmt::format("field '{}' has unsupported TYPE {} SIZE {}", f.name, f.type, f.size));
        for (std::size_t k = 0; k < f.count; ++k) {
            Column c{f.count > 1 && f.name != "_" ? fmt::format("{}_{}", f.name, k) : f.name, *t, stride,
                     target_for_name(f.name)};
            if (f.count > 1 && c.target != Target::Skip) c.target = Target::Extra;
            if (c.target == Target::RgbPacked && f.size != 4) c.target = Target::Extra;
            if (c.target == Target::X) has[0] = true;
            if (c.target == Target::Y) has[1] = true;
            if (c.target == Target::Z) has[2] = true;
            cols.push_back(c);
            stride += f.size;
        }
    }
    if (!has[0] || !has[1] || !has[2]) throw InputError(path, "PCD file lacks an x, y or z field");
    return cols;
}

// DATA binary: n records of stride bytes, with `available` bytes from their start to the file's end; throws
// when they are fewer than the header declares, or a whole record more.
void check_pcd_binary_size(const std::string& path, std::size_t available, std::size_t n, std::size_t stride) {
    if (n * stride > available)
        throw InputError(path, fmt::format("truncated: the header declares {} points ({} bytes) but only {} bytes "
                                           "of point data follow",
                                           n, n * stride, available));
    if (available - n * stride >= stride)
        throw InputError(path, fmt::format("the header declares {} points but the file holds {} bytes more "
                                           "than that ({} points)",
                                           n, available - n * stride, n + (available - n * stride) / stride));
}

void decode_pcd_binary(const MappedFile& file, const std::byte* data, std::size_t available, std::size_t n, std::size_t stride,
                       std::vector<Column>& cols, PointCloud& cloud) {
    check_pcd_binary_size(file.path(), available, n, stride);
    prepare_cloud(cloud, cols, n);
    decode_binary_body(file, std::size_t(data - file.data()), stride, n, cols, false, cloud);
}

// DATA binary_compressed: an LZF block (after its compressed and uncompressed sizes) holding the n points.
void decode_pcd_compressed(const std::string& path, const std::byte* data, std::size_t available, std::size_t n, std::size_t stride,
                           std::vector<Column>& cols, PointCloud& cloud) {
    if (available < 8) throw InputError(path, "truncated: no compressed block follows the header");
    const auto csize = load<std::uint32_t>(data, false);
    const auto usize = load<std::uint32_t>(data + 4, false);
    if (std::size_t(usize) != n * stride)
        throw InputError(path, fmt::format("compressed block holds {} bytes but {} points of {} bytes need {}",
                                           usize, n, stride, n * stride));
    if (std::size_t(csize) > available - 8)
        throw InputError(path, fmt::format("truncated: compressed block of {} bytes, only {} follow", csize,
                                           available - 8));
    std::vector<std::byte> columns(usize);
    if (usize > 0) {
        const unsigned got = lzf_decompress(data + 8, csize, columns.data(), usize);
        if (got != usize) throw InputError(path, "corrupt compressed point data (LZF decompression failed)");
    }
    // Column-major: all values of field 0, then field 1, ...: each column is a run of records of one value.
    prepare_cloud(cloud, cols, n);
    std::vector<std::size_t> col_start(cols.size(), 0);
    for (std::size_t k = 1; k < cols.size(); ++k) col_start[k] = col_start[k - 1] + size_of(cols[k - 1].type) * n;
    if (n > 0) {
        double first[3] = {0, 0, 0};
        for (std::size_t k = 0; k < cols.size(); ++k) {
            const int a = cols[k].target == Target::X ? 0 : cols[k].target == Target::Y ? 1 : cols[k].target == Target::Z ? 2 : -1;
            if (a >= 0) first[a] = value_as_double(columns.data() + col_start[k], cols[k].type, false);
        }
        cloud.origin = pick_origin(first[0], first[1], first[2]);
    }
    for (std::size_t k = 0; k < cols.size(); ++k) {
        std::vector<Column> one{cols[k]};
        one[0].offset = 0;
        decode_records(columns.data() + col_start[k], size_of(cols[k].type), 0, n, one, false, cloud);
    }
}

// DATA ascii: n lines of one value per column in body (blank lines skipped), and nothing after them.
void decode_pcd_ascii(const std::string& path, std::string_view body, std::size_t n, std::vector<Column>& cols, PointCloud& cloud) {
    std::size_t p = 0, i = 0;
    prepare_cloud(cloud, cols, n);
    std::vector<double> vals(cols.size());
    while (i < n) {
        if (p >= body.size())
            throw InputError(path, fmt::format("the header declares {} points but the file ends after {}", n, i));
        std::size_t nl = body.find('\n', p);
        if (nl == std::string_view::npos) nl = body.size();
        const std::string_view line = body.substr(p, nl - p);
        p = nl + 1;
        const auto tok = split_ws(line);
        if (tok.empty()) continue;
        if (tok.size() != cols.size())
            throw InputError(path, fmt::format("point {}: expected {} values, found {}", i, cols.size(), tok.size()));
        for (std::size_t c = 0; c < cols.size(); ++c)
            if (!parse_number(tok[c], vals[c]))
                throw InputError(path, fmt::format("point {}: cannot read '{}' as a number", i, tok[c]));
        set_text_record(cloud, cols, i, vals);
        ++i;
    }
    if (body.substr(std::min(p, body.size())).find_first_not_of(" \t\r\n") != std::string_view::npos)
        throw InputError(path, fmt::format("the header declares {} points but more data lines follow", n));
}

}  // namespace

CloudFile read_pcd(const std::filesystem::path& fspath, const ReadOptions& options) {
    MappedFile file(fspath);
    const std::string& path = file.path();
    const PcdHeader hd = read_pcd_header(file.text(), path);
    std::size_t stride = 0;
    std::vector<Column> cols = pcd_columns(hd.fields, path, stride);

    CloudFile out;
    out.viewpoint = hd.viewpoint;
    out.encoding = hd.data_kind;
    PointCloud& cloud = out.cloud;
    const std::byte* data = file.data() + std::min(hd.data_offset, file.size());
    const std::size_t available = file.size() - std::min(hd.data_offset, file.size());
    const std::size_t n = hd.points;
    if (hd.data_kind == "binary") decode_pcd_binary(file, data, available, n, stride, cols, cloud);
    else if (hd.data_kind == "binary_compressed") decode_pcd_compressed(path, data, available, n, stride, cols, cloud);
    else decode_pcd_ascii(path, std::string_view(reinterpret_cast<const char*>(data), available), n, cols, cloud);
    // Organised clouds mark pixels without a return by NaN: that is the format's convention, not an error.
    out.dropped_invalid = check_finite(cloud, path, options.drop_invalid || hd.height > 1);
    return out;
}

namespace detail {

// DATA binary streams its records; ascii and binary_compressed (one LZF block of column-major values, which
// has to be inflated whole) are read whole.
std::unique_ptr<CloudReader::Impl> make_pcd_reader(const std::filesystem::path& path, const ReadOptions& options) {
    auto file = std::make_unique<MappedFile>(path);
    const PcdHeader hd = read_pcd_header(file->text(), file->path());
    std::size_t stride = 0;
    std::vector<Column> cols = pcd_columns(hd.fields, file->path(), stride);
    if (hd.data_kind != "binary") return nullptr;
    const std::size_t offset = std::min(hd.data_offset, file->size());
    check_pcd_binary_size(file->path(), file->size() - offset, hd.points, stride);
    CloudHeader header;
    header.viewpoint = hd.viewpoint;
    header.encoding = hd.data_kind;
    RecordBody body{std::move(file), offset, stride, hd.points, std::move(cols), false};
    // Organised clouds mark pixels without a return by NaN: skipped, as read_pcd skips them.
    return make_record_reader(std::move(body), std::move(header), options.drop_invalid || hd.height > 1);
}

}  // namespace detail

namespace {

// PCL stores colour as one packed field "rgb" (0x00RRGGBB in a float's bits).
std::vector<Column> pcd_columns_for(const PointCloud& fields, std::size_t& record_size) {
    std::vector<Column> pcd_cols;
    for (const auto& c : columns_for_cloud(fields, record_size)) {
        if (c.target == Target::Green || c.target == Target::Blue) continue;
        if (c.target == Target::Red) pcd_cols.push_back({"rgb", ScalarType::Float32, 0, Target::RgbPacked});
        else pcd_cols.push_back(c);
    }
    record_size = 0;
    for (auto& c : pcd_cols) {
        c.offset = record_size;
        record_size += size_of(c.type);
    }
    return pcd_cols;
}

std::string pcd_header(const std::vector<Column>& pcd_cols, std::size_t count, const WriteOptions& options) {
    std::string names, sizes, types, counts;
    for (const auto& c : pcd_cols) {
        names += " " + c.name;
        sizes += fmt::format(" {}", size_of(c.type));
        types += (c.type == ScalarType::Float32 || c.type == ScalarType::Float64) ? " F"
                 : (c.type == ScalarType::Int8 || c.type == ScalarType::Int16 || c.type == ScalarType::Int32) ? " I"
                                                                                                              : " U";
        counts += " 1";
    }
    const Viewpoint vp = options.viewpoint.value_or(Viewpoint{});
    std::string header = "# .PCD v0.7 - Point Cloud Data file format (written by indoormap)\nVERSION 0.7\n";
    header += "FIELDS" + names + "\nSIZE" + sizes + "\nTYPE" + types + "\nCOUNT" + counts + "\n";
    header += fmt::format("WIDTH {}\nHEIGHT 1\nVIEWPOINT {} {} {} {} {} {} {}\nPOINTS {}\nDATA {}\n", count,
                          vp.position.x(), vp.position.y(), vp.position.z(), vp.orientation.w(), vp.orientation.x(),
                          vp.orientation.y(), vp.orientation.z(), count,
                          options.encoding == Encoding::Ascii ? "ascii" : "binary");
    return header;
}

}  // namespace

namespace detail {

std::unique_ptr<CloudWriter::Impl> make_pcd_writer(const std::filesystem::path& path, const PointCloud& layout,
                                                   std::size_t count, const WriteOptions& options) {
    return make_record_writer(path, layout, count, options, {pcd_columns_for, pcd_header});
}

}  // namespace detail

void write_pcd(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
    write_as_one_chunk(make_pcd_writer(path, cloud.slice(0, 0), cloud.size(), options), cloud);
}

}  // namespace indoormap::io
