// Text point clouds (.xyz .txt .csv .pts .asc): one point per line, values separated by whitespace, commas or
// semicolons. An optional first line of names maps columns (x y z intensity red green blue time scan_id
// classification; others become extra fields). Without names: 3 columns = x y z, 4 = + intensity,
// 6 = + red green blue (when integers 0-255), 7 = + intensity red green blue (the PTS order);
// further columns become extras "column_<n>". Lines starting with '#' are comments. A PTS file's first
// line holding only the point count is skipped.
//
// Parsing runs in parallel over chunks of the memory-mapped file with std::from_chars; the result does not
// depend on the thread count. XyzReader (CloudReader) parses the same way a chunk of lines at a time.
#include "binary.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"
#include "record_codec.hpp"
#include "stream_impl.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <optional>
#include <tuple>

namespace indoormap::io {

using namespace detail;

namespace {

bool is_blank_or_comment(const char* b, const char* e) {
    while (b < e && (*b == ' ' || *b == '\t' || *b == '\r')) ++b;
    return b == e || *b == '#';
}

// Splits [b, e) into tokens at the delimiter (or whitespace when delim == 0). Returns false on too many tokens.
std::size_t tokenize(const char* b, const char* e, char delim, std::string_view* out, std::size_t max_tokens) {
    std::size_t n = 0;
    while (e > b && (e[-1] == '\r' || e[-1] == ' ' || e[-1] == '\t')) --e;
    while (b < e) {
        while (b < e && (*b == ' ' || *b == '\t')) ++b;
        const char* t = b;
        if (delim) {
            while (b < e && *b != delim) ++b;
            const char* te = b;
            while (te > t && (te[-1] == ' ' || te[-1] == '\t')) --te;
            if (n < max_tokens) out[n] = {t, std::size_t(te - t)};
            ++n;
            if (b < e) ++b;  // skip the delimiter
            if (b == e) break;  // a trailing delimiter does not open an empty token
        } else {
            while (b < e && *b != ' ' && *b != '\t') ++b;
            if (b > t) {
                if (n < max_tokens) out[n] = {t, std::size_t(b - t)};
                ++n;
            }
        }
    }
    return n;
}

struct Chunk {
    const char* begin = nullptr;
    const char* end = nullptr;
    std::size_t data_lines = 0;  // points in this chunk
    std::size_t raw_lines = 0;   // newlines before this chunk's end, for messages
    std::size_t first_point = 0;
    std::size_t first_line = 0;
    std::optional<std::string> error;
};

constexpr std::size_t kMaxCols = 64;

// The columns a header line of names (tok[0, nt)) gives.
std::vector<Column> named_columns(const std::string_view* tok, std::size_t nt) {
    std::vector<Column> cols;
    for (std::size_t k = 0; k < nt; ++k) {
        std::string name(tok[k]);
        if (k == 0 && name.starts_with("//")) name.erase(0, 2);
        Target t = target_for_name(name);
        if (t == Target::RgbPacked || t == Target::Skip) t = Target::Extra;
        ScalarType type = (t == Target::Red || t == Target::Green || t == Target::Blue) ? ScalarType::UInt8
                          : t == Target::Time ? ScalarType::Float64
                                              : ScalarType::Float32;
        cols.push_back({name, type, 0, t});
    }
    return cols;
}

// The columns of a file without names, from its first point's nt values v: x y z, then intensity, red green
// blue or intensity red green blue as the count and the values say, then extras.
std::vector<Column> unnamed_columns(const std::vector<double>& v, std::size_t nt) {
    const auto is_byte = [&](std::size_t k) { return v[k] >= 0 && v[k] <= 255 && v[k] == std::floor(v[k]); };
    std::vector<Column> cols = {{"x", ScalarType::Float32, 0, Target::X}, {"y", ScalarType::Float32, 0, Target::Y},
                                {"z", ScalarType::Float32, 0, Target::Z}};
    std::size_t k = 3;
    if (nt == 4) {
        cols.push_back({"intensity", ScalarType::Float32, 0, Target::Intensity});
        k = 4;
    } else if (nt == 6 && is_byte(3) && is_byte(4) && is_byte(5)) {
        cols.push_back({"red", ScalarType::UInt8, 0, Target::Red});
        cols.push_back({"green", ScalarType::UInt8, 0, Target::Green});
        cols.push_back({"blue", ScalarType::UInt8, 0, Target::Blue});
        k = 6;
    } else if (nt == 7 && is_byte(4) && is_byte(5) && is_byte(6)) {
        cols.push_back({"intensity", ScalarType::Float32, 0, Target::Intensity});
        cols.push_back({"red", ScalarType::UInt8, 0, Target::Red});
        cols.push_back({"green", ScalarType::UInt8, 0, Target::Green});
        cols.push_back({"blue", ScalarType::UInt8, 0, Target::Blue});
        k = 7;
    }
    for (; k < nt; ++k) cols.push_back({fmt::format("column_{}", k + 1), ScalarType::Float32, 0, Target::Extra});
    return cols;
}

// What the first lines of a text cloud say: its columns, their delimiter, where the data starts, and the
// first point's coordinates.
struct XyzLayout {
    std::vector<Column> cols;
    char delim = '\0';
    const char* data_begin = nullptr;
    double first_xyz[3] = {0, 0, 0};
};

// The layout of the text [b, e) of the file at path, from its first meaningful line: header names, a PTS
// count, or the first point.
XyzLayout xyz_layout(const char* b, const char* e, const std::string& path) {
    const char* p = b;
    std::size_t line_no = 0;
    auto next_line = [&](const char*& lb, const char*& le) {
        while (p < e) {
            lb = p;
            le = static_cast<const char*>(std::memchr(p, '\n', std::size_t(e - p)));
            if (!le) le = e;
            p = le < e ? le + 1 : e;
            ++line_no;
            if (!is_blank_or_comment(lb, le)) return true;
        }
        return false;
    };
    XyzLayout lay;
    const char *lb = nullptr, *le = nullptr;
    if (!next_line(lb, le)) throw InputError(path, "no points (only blank or comment lines)");
    const std::string_view first(lb, std::size_t(le - lb));
    const char delim = first.find(',') != std::string_view::npos   ? ','
                       : first.find(';') != std::string_view::npos ? ';'
                                                                   : '\0';
    lay.delim = delim;
    std::string_view tok[kMaxCols];
    std::size_t nt = tokenize(lb, le, delim, tok, kMaxCols);
    if (nt > kMaxCols) throw InputError(path, fmt::format("line {}: more than {} columns", line_no, kMaxCols));
    std::vector<double> v(kMaxCols);
    bool numeric = true;
    for (std::size_t k = 0; k < nt; ++k) numeric = numeric && parse_number(tok[k], v[k]);

    lay.data_begin = lb;
    if (!numeric) {  // header line
        lay.cols = named_columns(tok, nt);
        lay.data_begin = p;
        if (!next_line(lb, le)) throw InputError(path, "no points after the header line");
        nt = tokenize(lb, le, delim, tok, kMaxCols);
        for (std::size_t k = 0; k < std::min(nt, kMaxCols); ++k)
            if (!parse_number(tok[k], v[k]))
                throw InputError(path, fmt::format("line {}: cannot read '{}' as a number", line_no, tok[k]));
    } else {
        if (nt == 1) {  // PTS: a point count line first
            lay.data_begin = p;
            if (!next_line(lb, le)) throw InputError(path, "no points after the point-count line");
            nt = tokenize(lb, le, delim, tok, kMaxCols);
            for (std::size_t k = 0; k < std::min(nt, kMaxCols); ++k)
                if (!parse_number(tok[k], v[k]))
                    throw InputError(path, fmt::format("line {}: cannot read '{}' as a number", line_no, tok[k]));
        }
        if (nt < 3) throw InputError(path, fmt::format("line {}: expected at least x y z, found {} values", line_no, nt));
        lay.cols = unnamed_columns(v, nt);
    }
    bool has[3] = {false, false, false};
    for (std::size_t k = 0; k < lay.cols.size(); ++k) {
        const Target t = lay.cols[k].target;
        const int a = t == Target::X ? 0 : t == Target::Y ? 1 : t == Target::Z ? 2 : -1;
        if (a >= 0) {
            has[a] = true;
            if (k < nt) lay.first_xyz[a] = v[k];
        }
    }
    if (!has[0] || !has[1] || !has[2]) throw InputError(path, "the header line names no x, y and z columns");
    return lay;
}

// Lines [b, e) holds (a last one without its newline counted too): all of them, and those with a point.
std::pair<std::size_t, std::size_t> count_lines(const char* b, const char* e) {
    std::size_t raw = 0, data = 0;
    for (const char* q = b; q < e;) {
        const char* nl = static_cast<const char*>(std::memchr(q, '\n', std::size_t(e - q)));
        const char* qe = nl ? nl : e;
        ++raw;
        if (!is_blank_or_comment(q, qe)) ++data;
        q = nl ? nl + 1 : e;
    }
    return {raw, data};
}

// The text [data_begin, e) in chunks at line boundaries, ~4 MiB each, with their lines counted (in parallel)
// and numbered from `first_line` (the lines before data_begin); total becomes the number of points.
std::vector<Chunk> line_chunks(const char* data_begin, const char* e, std::size_t first_line, std::size_t& total) {
    std::vector<Chunk> chunks;
    constexpr std::size_t kChunk = 4u << 20;
    for (const char* c = data_begin; c < e;) {
        const char* ce = c + std::min<std::size_t>(kChunk, std::size_t(e - c));
        if (ce < e) {
            const char* nl = static_cast<const char*>(std::memchr(ce, '\n', std::size_t(e - ce)));
            ce = nl ? nl + 1 : e;
        }
        Chunk ch;
        ch.begin = c;
        ch.end = ce;
        chunks.push_back(std::move(ch));
        c = ce;
    }
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t ci) {
        std::tie(chunks[ci].raw_lines, chunks[ci].data_lines) = count_lines(chunks[ci].begin, chunks[ci].end);
    });
    total = 0;
    std::size_t lines = first_line;
    for (auto& ch : chunks) {
        ch.first_point = total;
        ch.first_line = lines;
        total += ch.data_lines;
        lines += ch.raw_lines;
    }
    return chunks;
}

// The points of every chunk into the (sized) cloud, in parallel; a chunk's first error is kept in it.
void parse_chunks(std::vector<Chunk>& chunks, char delim, const std::vector<Column>& cols, PointCloud& cloud) {
    const std::size_t ncols = cols.size();
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t ci) {
        Chunk& ch = chunks[ci];
        std::string_view t[kMaxCols];
        std::size_t i = ch.first_point, ln = ch.first_line;
        for (const char* q = ch.begin; q < ch.end;) {
            const char* nl = static_cast<const char*>(std::memchr(q, '\n', std::size_t(ch.end - q)));
            const char* qe = nl ? nl : ch.end;
            ++ln;
            if (!is_blank_or_comment(q, qe)) {
                const std::size_t m = tokenize(q, qe, delim, t, kMaxCols);
                if (m != ncols) {
                    ch.error = fmt::format("line {}: expected {} values, found {}", ln, ncols, m);
                    return;
                }
                for (std::size_t k = 0; k < ncols; ++k) {
                    double val;
                    if (!parse_number(t[k], val)) {
                        ch.error = fmt::format("line {}: cannot read '{}' as a number", ln, t[k]);
                        return;
                    }
                    set_value(cloud, cols[k], i, val);
                }
                ++i;
            }
            q = nl ? nl + 1 : ch.end;
        }
    });
}

std::string encoding_for(char delim) {
    return delim == ',' ? "text, comma separated" : delim == ';' ? "text, semicolon separated" : "text";
}

void refuse_binary(const MappedFile& file) {
    if (std::memchr(file.data(), '\0', std::min<std::size_t>(file.size(), 4096)))
        throw InputError(file.path(), "binary data in a text point-cloud file");
}

// Text read chunk by chunk with pread (never through the mapping, so the pages read do not stay resident):
// a chunk's lines are read a window of ~16 MiB at a time into a reused buffer, each window split, counted and
// parsed in parallel as read_xyz parses the whole file (the last window of a chunk cut after its last point),
// so the text held stays a window whatever the chunk size. The point count comes from a first pass over the
// text that counts its lines, also in parallel.
class XyzReader final : public StreamedReader {
public:
    XyzReader(std::unique_ptr<MappedFile> file, bool drop) : StreamedReader(file->path(), drop), file_(std::move(file)) {
        refuse_binary(*file_);
        const char* b = reinterpret_cast<const char*>(file_->data());
        lay_ = xyz_layout(b, b + file_->size(), path());
        pos_ = std::size_t(lay_.data_begin - b);
        line_ = std::size_t(std::count(b, lay_.data_begin, '\n'));
        header.encoding = encoding_for(lay_.delim);
        header.origin = pick_origin(lay_.first_xyz[0], lay_.first_xyz[1], lay_.first_xyz[2]);
        header.points = count_points();
        text_.reserve(kWindow + 2 * kBlock);
    }

protected:
    void decode(PointCloud& chunk, std::size_t, std::size_t count) override {
        prepare_chunk(chunk, lay_.cols, columns_, layout_, count);
        chunk.origin = header.origin;
        for (std::size_t done = 0; done < count;) done += parse_window(chunk, done, count - done);
    }

private:
    static constexpr std::size_t kBlock = std::size_t(4) << 20, kWindow = std::size_t(16) << 20;

    // The next at most `want` points, from the lines of one window, into chunk from point `at`; returns how many.
    std::size_t parse_window(PointCloud& chunk, std::size_t at, std::size_t want) {
        std::size_t end = fill_window(), total = 0;
        std::vector<Chunk> pieces = line_chunks(text_.data(), text_.data() + end, line_, total);
        if (total == 0 && pos_ == file_->size())
            throw InputError(path(), "the file changed while it was read (fewer lines than counted)");
        if (total > want) end = trim(pieces, want);
        for (auto& p : pieces) p.first_point += at;
        parse_chunks(pieces, lay_.delim, columns_, chunk);
        for (const auto& p : pieces) {
            if (p.error) throw InputError(path(), *p.error);
            line_ += p.raw_lines;
        }
        text_.erase(text_.begin(), text_.begin() + std::ptrdiff_t(end));
        return std::min(total, want);
    }

    // Reads on until text_ holds a window's bytes or the rest of the file; returns the length of its whole
    // lines (all of it at the end of the file).
    std::size_t fill_window() {
        while (text_.size() < kWindow && read_block()) {
        }
        for (;;) {
            const char* b = text_.data();
            const char* cut = pos_ < file_->size() ? lines_end(b, b + text_.size()) : b + text_.size();
            if (cut > b || !read_block()) return std::size_t(cut - b);  // else one line longer than the window
        }
    }

    // Cuts the window's pieces after their first `want` points (fewer than they hold); returns the new length.
    std::size_t trim(std::vector<Chunk>& pieces, std::size_t want) const {
        std::size_t k = 0;
        while (pieces[k].first_point + pieces[k].data_lines < want) ++k;
        Chunk& p = pieces[k];
        std::size_t need = want - p.first_point;
        const char* q = p.begin;
        while (need > 0) {
            const char* nl = static_cast<const char*>(std::memchr(q, '\n', std::size_t(p.end - q)));
            const char* qe = nl ? nl : p.end;
            need -= !is_blank_or_comment(q, qe);
            q = nl ? nl + 1 : p.end;
        }
        p.end = q;
        std::tie(p.raw_lines, p.data_lines) = count_lines(p.begin, p.end);
        pieces.resize(k + 1);
        return std::size_t(p.end - text_.data());
    }

    // Appends the file's next block to text_; false at the end of the file.
    bool read_block() {
        const std::size_t n = std::min(kBlock, file_->size() - pos_);
        if (n == 0) return false;
        const std::size_t at = text_.size();
        text_.resize(at + n);
        file_->read_at(pos_, n, reinterpret_cast<std::byte*>(text_.data() + at));
        pos_ += n;
        return true;
    }

    // The points (lines that are not blank or comments) from the data's start to the end of the file,
    // counted a window at a time in parallel.
    std::size_t count_points() const {
        Array<char> buf;
        std::size_t points = 0, carry = 0;
        for (std::size_t pos = pos_; pos < file_->size();) {
            const std::size_t n = std::min(kWindow, file_->size() - pos);
            buf.resize(carry + n);
            file_->read_at(pos, n, reinterpret_cast<std::byte*>(buf.data() + carry));
            pos += n;
            const char* b = buf.data();
            const char* e = b + buf.size();
            const char* cut = pos < file_->size() ? lines_end(b, e) : e;  // the whole lines of the buffer
            std::size_t found = 0;
            line_chunks(b, cut, 0, found);
            points += found;
            carry = std::size_t(e - cut);
            std::memmove(buf.data(), cut, carry);
        }
        return points;
    }

    // Just past the last newline of [b, e), or b when there is none.
    static const char* lines_end(const char* b, const char* e) {
        const void* nl = e > b ? ::memrchr(b, '\n', std::size_t(e - b)) : nullptr;
        return nl ? static_cast<const char*>(nl) + 1 : b;
    }

    std::unique_ptr<MappedFile> file_;
    XyzLayout lay_;
    std::vector<Column> columns_;
    ChunkLayout layout_;
    Array<char> text_;                // the file from pos_ - text_.size() on: lines not parsed yet
    std::size_t pos_ = 0, line_ = 0;  // file offset read up to; lines before text_
};

}  // namespace

namespace detail {
std::unique_ptr<CloudReader::Impl> make_xyz_reader(const std::filesystem::path& path, const ReadOptions& options) {
    return std::make_unique<XyzReader>(std::make_unique<MappedFile>(path), options.drop_invalid);
}
}  // namespace detail

CloudFile read_xyz(const std::filesystem::path& fspath, const ReadOptions& options) {
    MappedFile file(fspath);
    const std::string& path = file.path();
    const char* const b = reinterpret_cast<const char*>(file.data());
    const char* const e = b + file.size();
    refuse_binary(file);
    XyzLayout lay = xyz_layout(b, e, path);
    std::size_t total = 0;
    const auto lines_before = std::size_t(std::count(b, lay.data_begin, '\n'));
    std::vector<Chunk> chunks = line_chunks(lay.data_begin, e, lines_before, total);

    CloudFile out;
    const char delim = lay.delim;
    out.encoding = encoding_for(delim);
    PointCloud& cloud = out.cloud;
    prepare_cloud(cloud, lay.cols, total);
    cloud.origin = pick_origin(lay.first_xyz[0], lay.first_xyz[1], lay.first_xyz[2]);
    parse_chunks(chunks, delim, lay.cols, cloud);
    for (const auto& ch : chunks)
        if (ch.error) throw InputError(path, *ch.error);
    out.dropped_invalid = check_finite(cloud, path, options.drop_invalid);
    return out;
}

void write_xyz(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions&) {
    std::size_t record_size = 0;
    const auto cols = columns_for_cloud(cloud, record_size);
    std::string buf = "//";
    for (std::size_t c = 0; c < cols.size(); ++c) buf += (c ? " " : "") + cols[c].name;
    buf += '\n';
    AtomicFile f(path);
    write_text_rows(f, cloud, cols, buf);
    f.commit();
}

}  // namespace indoormap::io
