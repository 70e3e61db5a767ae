// Test helper: builds E57 files byte by byte, independently of the library's writer, so the reader can be
// tested on layouts the writer never makes: any bit width, several data packets per scan whose bytestreams
// split at different records, empty and index packets, spherical coordinates, invalid states.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

namespace indoormap::test::e57 {

/// CRC-32C from its definition, one table of 256 (the reader has its own, slicing-by-8 or SSE 4.2).
inline std::uint32_t crc32c(const char* p, std::size_t n) {
    static const auto table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) c = (c >> 8) ^ table[(c ^ std::uint8_t(p[i])) & 0xFF];
    return ~c;
}

/// Rewrites the checksum of every whole page (after a test changed bytes on purpose).
inline void fix_checksums(std::string& file) {
    for (std::size_t p = 0; p + 1024 <= file.size(); p += 1024) {
        const std::uint32_t c = crc32c(file.data() + p, 1020);
        for (int k = 0; k < 4; ++k) file[p + 1020 + std::size_t(k)] = char(std::uint8_t(c >> (24 - 8 * k)));
    }
}

inline std::uint64_t physical(std::uint64_t logical) { return logical / 1020 * 1024 + logical % 1020; }

/// One prototype field: its XML element and the packed value of each record (value - minimum for
/// integers, the IEEE bits for floats), `bits` wide.
struct Field {
    std::string xml;
    unsigned bits = 64;
    std::vector<std::uint64_t> values;
};

inline Field float_field(const std::string& name, const std::vector<double>& v) {
    Field f{"<" + name + " type=\"Float\"/>", 64, {}};
    for (double d : v) f.values.push_back(std::bit_cast<std::uint64_t>(d));
    return f;
}

inline Field single_field(const std::string& name, const std::vector<float>& v) {
    Field f{"<" + name + " type=\"Float\" precision=\"single\"/>", 32, {}};
    for (float d : v) f.values.push_back(std::bit_cast<std::uint32_t>(d));
    return f;
}

/// An Integer (scale empty) or ScaledInteger field over [minimum, maximum].
inline Field integer_field(const std::string& name, std::int64_t minimum, std::int64_t maximum,
                           const std::vector<std::int64_t>& raw, const std::string& scale = "") {
    Field f;
    f.xml = "<" + name + " type=\"" + (scale.empty() ? "Integer" : "ScaledInteger") + "\" minimum=\"" +
            std::to_string(minimum) + "\" maximum=\"" + std::to_string(maximum) + "\"" +
            (scale.empty() ? "" : " scale=\"" + scale + "\"") + "/>";
    const std::uint64_t range = std::uint64_t(maximum) - std::uint64_t(minimum);
    f.bits = range == 0 ? 0 : unsigned(64 - std::countl_zero(range));
    for (std::int64_t r : raw) f.values.push_back(std::uint64_t(r) - std::uint64_t(minimum));
    return f;
}

struct Scan {
    std::string header_xml;  ///< e.g. <name type="String">a</name><pose ...>
    std::vector<Field> fields;
    std::size_t records = 0;
    std::size_t packet_bytes = 4000;  ///< bytes of the first stream per data packet (others a little more)
    bool empty_and_index_packets = true;
};

// Values packed least significant bit first, back to back.
inline std::string pack(const Field& f, std::size_t records) {
    std::string s((records * f.bits + 7) / 8, '\0');
    std::uint64_t bit = 0;
    for (std::size_t i = 0; i < records; ++i)
        for (unsigned b = 0; b < f.bits; ++b, ++bit)
            if ((f.values[i] >> b) & 1) s[bit / 8] = char(std::uint8_t(s[bit / 8]) | (1u << (bit % 8)));
    return s;
}

template <class T>
void put(std::string& s, std::size_t at, T v) {
    std::memcpy(s.data() + at, &v, sizeof v);
}

// One CompressedVector section at logical offset `at` of `out`; returns the section's XML attributes.
inline std::string add_section(std::string& out, const Scan& scan) {
    const std::size_t begin = out.size();
    out.append(32, '\0');
    std::vector<std::string> streams;
    for (const Field& f : scan.fields) streams.push_back(pack(f, scan.records));
    if (scan.empty_and_index_packets) {
        std::string e(8, '\0');
        e[0] = 2;
        put<std::uint16_t>(e, 2, 7);
        out += e;
    }
    const std::size_t data = out.size();
    std::vector<std::size_t> pos(streams.size(), 0);
    const auto done = [&] {
        for (std::size_t k = 0; k < streams.size(); ++k)
            if (pos[k] < streams[k].size()) return false;
        return true;
    };
    do {
        // Streams advance by different amounts, so records straddle packets at different places.
        std::string p(6 + 2 * streams.size(), '\0');
        p[0] = 1;
        put<std::uint16_t>(p, 4, std::uint16_t(streams.size()));
        for (std::size_t k = 0; k < streams.size(); ++k) {
            const std::size_t n = std::min(scan.packet_bytes + 3 * k, streams[k].size() - pos[k]);
            put<std::uint16_t>(p, 6 + 2 * k, std::uint16_t(n));
            p += streams[k].substr(pos[k], n);
            pos[k] += n;
        }
        while (p.size() % 4) p += '\0';
        put<std::uint16_t>(p, 2, std::uint16_t(p.size() - 1));
        out += p;
    } while (!done());
    if (scan.empty_and_index_packets) {
        std::string ix(32, '\0');  // one entry: chunk 0 at the first data packet
        put<std::uint16_t>(ix, 2, 31);
        put<std::uint16_t>(ix, 4, 1);
        put<std::uint64_t>(ix, 24, physical(data));
        out += ix;
    }
    put<std::uint8_t>(out, begin, 1);
    put<std::uint64_t>(out, begin + 8, out.size() - begin);
    put<std::uint64_t>(out, begin + 16, physical(data));
    return "fileOffset=\"" + std::to_string(physical(begin)) + "\" recordCount=\"" + std::to_string(scan.records) + "\"";
}

/// The whole file, checksums included.
inline std::string make_file(const std::vector<Scan>& scans) {
    std::string logical(48, '\0');
    std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<e57Root type=\"Structure\" "
                      "xmlns=\"http://www.astm.org/COMMIT/E57/2010-e57-v1.0\">\n"
                      "<formatName type=\"String\"><![CDATA[ASTM E57 3D Imaging Data File]]></formatName>\n"
                      "<data3D type=\"Vector\" allowHeterogeneousChildren=\"1\">\n";
    for (const Scan& s : scans) {
        const std::string attrs = add_section(logical, s);
        xml += "<vectorChild type=\"Structure\">" + s.header_xml + "<points type=\"CompressedVector\" " + attrs +
               "><prototype type=\"Structure\">";
        for (const Field& f : s.fields) xml += f.xml;
        xml += "</prototype><codecs type=\"Vector\" allowHeterogeneousChildren=\"1\"/></points></vectorChild>\n";
    }
    xml += "</data3D>\n</e57Root>\n";
    const std::size_t xml_at = logical.size();
    logical += xml;
    std::string file;
    for (std::size_t p = 0; p < logical.size(); p += 1020) {
        std::string page = logical.substr(p, 1020);
        page.resize(1024, '\0');
        file += page;
    }
    std::memcpy(file.data(), "ASTM-E57", 8);
    put<std::uint32_t>(file, 8, 1);
    put<std::uint64_t>(file, 16, file.size());
    put<std::uint64_t>(file, 24, physical(xml_at));
    put<std::uint64_t>(file, 32, xml.size());
    put<std::uint64_t>(file, 40, 1024);
    fix_checksums(file);
    return file;
}

/// The XML of a pose: rotation quaternion (w, x, y, z) and translation.
inline std::string pose_xml(double w, double x, double y, double z, double tx, double ty, double tz) {
    const auto f = [](const char* n, double v) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "<%s type=\"Float\">%.17g</%s>", n, v, n);
        return std::string(buf);
    };
    return "<pose type=\"Structure\"><rotation type=\"Structure\">" + f("w", w) + f("x", x) + f("y", y) + f("z", z) +
           "</rotation><translation type=\"Structure\">" + f("x", tx) + f("y", ty) + f("z", tz) +
           "</translation></pose>";
}

/// The file with its XML section passed through `edit`, the XML being last in the file (as make_file puts
/// it): pages, header lengths and checksums are made to agree with the edited XML.
inline std::string edit_xml(const std::string& file, const std::function<void(std::string&)>& edit) {
    std::string logical;
    for (std::size_t p = 0; p < file.size(); p += 1024) logical += file.substr(p, 1020);
    std::uint64_t xml_physical = 0, xml_length = 0;
    std::memcpy(&xml_physical, file.data() + 24, 8);
    std::memcpy(&xml_length, file.data() + 32, 8);
    const std::size_t at = std::size_t(xml_physical / 1024 * 1020 + xml_physical % 1024);
    std::string xml = logical.substr(at, std::size_t(xml_length));
    edit(xml);
    logical = logical.substr(0, at) + xml;
    std::string out;
    for (std::size_t p = 0; p < logical.size(); p += 1020) {
        std::string page = logical.substr(p, 1020);
        page.resize(1024, '\0');
        out += page;
    }
    put<std::uint64_t>(out, 16, out.size());
    put<std::uint64_t>(out, 32, xml.size());
    fix_checksums(out);
    return out;
}

}  // namespace indoormap::test::e57
