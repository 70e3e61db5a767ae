// E57 writer: one /data3D per scan, its viewpoint as its pose and its points in its own frame (so that
// other programs see each scan where its scanner stood), cartesianX/Y/Z as double Floats, intensity as a
// single Float (exactly our float), colour as Integer 0..255, time as timeStamp. Classification and extra
// fields have no place in the standard's point record and are not written.
//
// The layout is computed first (every section's size follows from its point count), so the XML, which
// gives the sections' offsets, and the header, which gives the XML's, are known before the first byte is
// written; the file is then written front to back, page by page, each page with its CRC-32C.
#include "e57_format.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>

namespace indoormap::io {

namespace {

using e57::kPagePayload;
using e57::kPageSize;

// Logical bytes in, checksummed pages out.
class PageSink {
public:
    explicit PageSink(AtomicFile& file) : file_(file) { page_.reserve(kPageSize); }

    void write(const void* data, std::size_t n) {
        const auto* p = static_cast<const std::byte*>(data);
        while (n > 0) {
            const std::size_t take = std::min(n, kPagePayload - page_.size());
            page_.insert(page_.end(), p, p + take);
            p += take;
            n -= take;
            if (page_.size() == kPagePayload) flush();
        }
    }
    template <class T>
    void put(T v) {
        static_assert(std::endian::native == std::endian::little, "the E57 writer assumes a little-endian host");
        write(&v, sizeof v);
    }
    void finish() {
        if (!page_.empty()) {
            page_.resize(kPagePayload, std::byte{0});
            flush();
        }
    }

private:
    void flush() {
        const std::uint32_t c = e57::crc32c(page_.data(), kPagePayload);
        for (int k = 0; k < 4; ++k) page_.push_back(std::byte(std::uint8_t(c >> (24 - 8 * k))));  // big-endian
        file_.write(page_.data(), page_.size());
        page_.clear();
    }

    AtomicFile& file_;
    std::vector<std::byte> page_;
};

struct Stream {
    const char* name;
    unsigned bytes;
};

struct ScanLayout {
    FileScan scan;
    Eigen::Matrix3d to_scan = Eigen::Matrix3d::Identity();  // file frame -> scan frame (pose rotation inverse)
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();         // cloud origin - pose translation
    std::vector<Stream> streams;
    std::size_t record_bytes = 0, per_packet = 0, packets = 0;
    std::uint64_t section = 0, length = 0;  // logical offset and length of its CompressedVector section
    Bounds bounds;                          // in its own frame
};

std::size_t packet_length(const ScanLayout& s, std::size_t records) {
    return (6 + 2 * s.streams.size() + records * s.record_bytes + 3) / 4 * 4;
}

ScanLayout layout_scan(const PointCloud& cloud, const FileScan& scan, std::uint64_t at) {
    ScanLayout s;
    s.scan = scan;
    const Viewpoint vp = scan.viewpoint.value_or(Viewpoint{});
    s.to_scan = vp.orientation.normalized().toRotationMatrix().transpose();
    s.shift = cloud.origin - vp.position;
    s.streams = {{"cartesianX", 8}, {"cartesianY", 8}, {"cartesianZ", 8}};
    if (cloud.has_intensity()) s.streams.push_back({"intensity", 4});
    if (cloud.has_rgb()) s.streams.insert(s.streams.end(), {{"colorRed", 1}, {"colorGreen", 1}, {"colorBlue", 1}});
    if (cloud.has_time()) s.streams.push_back({"timeStamp", 8});
    for (const Stream& st : s.streams) s.record_bytes += st.bytes;
    s.per_packet = (e57::kMaxPacketSize - 6 - 2 * s.streams.size() - 3) / s.record_bytes;
    const std::size_t n = scan.end - scan.begin;
    // A scan without points still gets one (empty) data packet: the section's data offset must point somewhere.
    s.packets = std::max<std::size_t>(1, (n + s.per_packet - 1) / s.per_packet);
    s.section = at;
    s.length = e57::kSectionHeaderSize + (s.packets - 1) * packet_length(s, s.per_packet) +
               packet_length(s, n - (s.packets - 1) * s.per_packet);
    for (std::size_t i = scan.begin; i < scan.end; ++i) s.bounds.extend(s.to_scan * (cloud.local(i).cast<double>() + s.shift));
    return s;
}

std::string cdata(std::string_view text) {
    std::string s = "<![CDATA[";
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text.substr(i, 3) == "]]>") {
            s += "]]]]><![CDATA[>";  // "]]>" cannot appear inside one CDATA section
            i += 2;
        } else {
            s += text[i];
        }
    }
    return s + "]]>";
}

std::string float_element(const char* name, double v) { return fmt::format("<{0} type=\"Float\">{1:.17g}</{0}>", name, v); }

// A stable guid per scan, so that writing the same cloud twice gives the same bytes.
std::string guid_for(const std::string& name, std::size_t index, std::size_t n) {
    std::uint64_t h = 1469598103934665603ull;
    for (char c : name + "/" + std::to_string(index) + "/" + std::to_string(n)) h = (h ^ std::uint8_t(c)) * 1099511628211ull;
    return fmt::format("{:08x}-{:04x}-4{:03x}-8{:03x}-{:012x}", std::uint32_t(h >> 32), std::uint32_t(h >> 16) & 0xFFFF,
                       std::uint32_t(h >> 4) & 0xFFF, std::uint32_t(h) & 0xFFF, index);
}

std::string scan_xml(const ScanLayout& s, std::size_t index) {
    const std::size_t n = s.scan.end - s.scan.begin;
    std::string x = "  <vectorChild type=\"Structure\">\n";
    x += "    <guid type=\"String\">" + cdata(guid_for(s.scan.name, index, n)) + "</guid>\n";
    x += "    <name type=\"String\">" + cdata(s.scan.name) + "</name>\n";
    if (s.scan.viewpoint) {
        const Eigen::Quaterniond q = s.scan.viewpoint->orientation.normalized();
        const Eigen::Vector3d& t = s.scan.viewpoint->position;
        x += "    <pose type=\"Structure\"><rotation type=\"Structure\">" + float_element("w", q.w()) +
             float_element("x", q.x()) + float_element("y", q.y()) + float_element("z", q.z()) +
             "</rotation><translation type=\"Structure\">" + float_element("x", t.x()) + float_element("y", t.y()) +
             float_element("z", t.z()) + "</translation></pose>\n";
    }
    if (!s.bounds.empty()) {
        x += "    <cartesianBounds type=\"Structure\">";
        const char* names[3][2] = {{"xMinimum", "xMaximum"}, {"yMinimum", "yMaximum"}, {"zMinimum", "zMaximum"}};
        for (int k = 0; k < 3; ++k) x += float_element(names[k][0], s.bounds.min[k]) + float_element(names[k][1], s.bounds.max[k]);
        x += "</cartesianBounds>\n";
    }
    x += fmt::format("    <points type=\"CompressedVector\" fileOffset=\"{}\" recordCount=\"{}\">\n      <prototype "
                     "type=\"Structure\">\n",
                     e57::logical_to_physical(s.section), n);
    for (const Stream& st : s.streams) {
        if (st.bytes == 1) x += fmt::format("        <{} type=\"Integer\" minimum=\"0\" maximum=\"255\"/>\n", st.name);
        else x += fmt::format("        <{} type=\"Float\"{}/>\n", st.name, st.bytes == 4 ? " precision=\"single\"" : "");
    }
    x += "      </prototype>\n      <codecs type=\"Vector\" allowHeterogeneousChildren=\"1\"/>\n    </points>\n";
    if (std::any_of(s.streams.begin(), s.streams.end(), [](const Stream& st) { return st.bytes == 1; }))
        x += "    <colorLimits type=\"Structure\"><colorRedMinimum type=\"Integer\">0</colorRedMinimum><colorRedMaximum "
             "type=\"Integer\">255</colorRedMaximum><colorGreenMinimum type=\"Integer\">0</colorGreenMinimum>"
             "<colorGreenMaximum type=\"Integer\">255</colorGreenMaximum><colorBlueMinimum "
             "type=\"Integer\">0</colorBlueMinimum><colorBlueMaximum type=\"Integer\">255</colorBlueMaximum>"
             "</colorLimits>\n";
    return x + "  </vectorChild>\n";
}

std::string file_xml(const std::vector<ScanLayout>& scans) {
    std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<e57Root type=\"Structure\" "
                    "xmlns=\"http://www.astm.org/COMMIT/E57/2010-e57-v1.0\">\n";
    x += "  <formatName type=\"String\"><![CDATA[ASTM E57 3D Imaging Data File]]></formatName>\n";
    std::string all;
    for (const auto& s : scans) all += s.scan.name + ";";
    x += "  <guid type=\"String\">" + cdata(guid_for(all, scans.size(), 0)) + "</guid>\n";
    x += "  <versionMajor type=\"Integer\">1</versionMajor>\n  <versionMinor type=\"Integer\">0</versionMinor>\n";
    x += "  <e57LibraryVersion type=\"String\"><![CDATA[indoormap]]></e57LibraryVersion>\n";
    x += "  <coordinateMetadata type=\"String\"/>\n";
    x += "  <data3D type=\"Vector\" allowHeterogeneousChildren=\"1\">\n";
    for (std::size_t k = 0; k < scans.size(); ++k) x += scan_xml(scans[k], k);
    x += "  </data3D>\n  <images2D type=\"Vector\" allowHeterogeneousChildren=\"1\"/>\n</e57Root>\n";
    return x;
}

// One data packet: records [first, first + count) of the scan, one bytestream per field.
void write_packet(PageSink& out, const PointCloud& cloud, const ScanLayout& s, std::size_t first, std::size_t count,
                  std::vector<std::byte>& buf) {
    const std::size_t length = packet_length(s, count);
    buf.assign(length, std::byte{0});
    std::byte* p = buf.data();
    p[0] = std::byte{1};
    const auto u16 = [](std::byte* at, std::size_t v) { std::memcpy(at, &v, 2); };
    u16(p + 2, length - 1);
    u16(p + 4, s.streams.size());
    for (std::size_t k = 0; k < s.streams.size(); ++k) u16(p + 6 + 2 * k, count * s.streams[k].bytes);
    std::byte* x = p + 6 + 2 * s.streams.size();
    std::byte* y = x + 8 * count;
    std::byte* z = y + 8 * count;
    std::byte* next = z + 8 * count;
    for (std::size_t j = 0; j < count; ++j) {
        const Eigen::Vector3d v = s.to_scan * (cloud.local(first + j).cast<double>() + s.shift);
        std::memcpy(x + 8 * j, &v.x(), 8);
        std::memcpy(y + 8 * j, &v.y(), 8);
        std::memcpy(z + 8 * j, &v.z(), 8);
    }
    if (cloud.has_intensity()) {
        std::memcpy(next, cloud.intensity.data() + first, 4 * count);
        next += 4 * count;
    }
    if (cloud.has_rgb()) {
        for (std::size_t j = 0; j < count; ++j) {
            const Rgb& c = cloud.rgb[first + j];
            next[j] = std::byte(c.r);
            next[count + j] = std::byte(c.g);
            next[2 * count + j] = std::byte(c.b);
        }
        next += 3 * count;
    }
    if (cloud.has_time()) std::memcpy(next, cloud.time.data() + first, 8 * count);
    out.write(buf.data(), length);
}

void write_section(PageSink& out, const PointCloud& cloud, const ScanLayout& s) {
    out.put<std::uint8_t>(1);  // CompressedVector section
    for (int k = 0; k < 7; ++k) out.put<std::uint8_t>(0);
    out.put<std::uint64_t>(s.length);
    out.put<std::uint64_t>(e57::logical_to_physical(s.section + e57::kSectionHeaderSize));
    out.put<std::uint64_t>(0);  // no index packets
    std::vector<std::byte> buf;
    const std::size_t n = s.scan.end - s.scan.begin;
    for (std::size_t k = 0; k < s.packets; ++k) {
        const std::size_t first = k * s.per_packet;
        write_packet(out, cloud, s, s.scan.begin + first, std::min(s.per_packet, n - first), buf);
    }
}

}  // namespace

void write_e57(const std::filesystem::path& path, const PointCloud& cloud, const WriteOptions& options) {
    std::vector<FileScan> scans = options.scans;
    if (scans.empty()) scans.push_back(FileScan{"scan 0", options.viewpoint, 0, cloud.size()});
    if (scans.size() > 65535) throw UsageError(fmt::format("{} scans; an E57 file of ours holds at most 65535", scans.size()));
    std::vector<ScanLayout> layout;
    std::uint64_t at = e57::kFileHeaderSize;
    for (const FileScan& s : scans) {
        if (s.begin > s.end || s.end > cloud.size())
            throw UsageError(fmt::format("scan '{}' spans points [{}, {}) of a {}-point cloud", s.name, s.begin, s.end, cloud.size()));
        layout.push_back(layout_scan(cloud, s, at));
        at += layout.back().length;
    }
    const std::string xml = file_xml(layout);
    const std::uint64_t logical_size = at + xml.size();
    const std::uint64_t pages = (logical_size + kPagePayload - 1) / kPagePayload;

    AtomicFile file(path);
    PageSink out(file);
    out.write("ASTM-E57", 8);
    out.put<std::uint32_t>(1);  // version 1.0
    out.put<std::uint32_t>(0);
    out.put<std::uint64_t>(pages * kPageSize);
    out.put<std::uint64_t>(e57::logical_to_physical(at));
    out.put<std::uint64_t>(xml.size());
    out.put<std::uint64_t>(kPageSize);
    for (const ScanLayout& s : layout) write_section(out, cloud, s);
    out.write(xml.data(), xml.size());
    out.finish();
    file.commit();
}

}  // namespace indoormap::io
