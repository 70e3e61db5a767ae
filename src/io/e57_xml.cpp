// E57 step 2: the XML section — every /data3D entry's name, pose, point record prototype and colour limits.
#include "e57_format.hpp"

#include "indoormap/core/error.hpp"

#include <fmt/format.h>
#include <pugixml.hpp>

#include <charconv>
#include <cmath>
#include <limits>

namespace indoormap::io::e57 {

namespace {

// Prototypes nest Structures rarely and shallowly; the limit keeps a hostile file from exhausting the stack.
constexpr int kMaxPrototypeDepth = 16;

std::string_view trimmed(const char* s) {
    std::string_view v(s);
    const auto b = v.find_first_not_of(" \t\r\n");
    if (b == std::string_view::npos) return {};
    const auto e = v.find_last_not_of(" \t\r\n");
    return v.substr(b, e - b + 1);
}

class XmlReader {
public:
    explicit XmlReader(const std::string& path) : path_(path) {}

    [[noreturn]] void fail(const std::string& what) const { throw InputError(path_, "XML section: " + what); }

    double number(std::string_view text, double fallback, std::string_view what) const {
        if (text.empty()) return fallback;
        if (text.front() == '+') text.remove_prefix(1);
        double v = 0;
        const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || p != text.data() + text.size() || !std::isfinite(v))
            fail(fmt::format("{} '{}' is not a finite number", what, text));
        return v;
    }

    std::int64_t integer(std::string_view text, std::int64_t fallback, std::string_view what) const {
        if (text.empty()) return fallback;
        if (text.front() == '+') text.remove_prefix(1);
        std::int64_t v = 0;
        const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || p != text.data() + text.size()) fail(fmt::format("{} '{}' is not a 64-bit integer", what, text));
        return v;
    }

    std::uint64_t count(std::string_view text, std::string_view what) const {
        std::uint64_t v = 0;
        const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (text.empty() || ec != std::errc() || p != text.data() + text.size())
            fail(fmt::format("{} '{}' is not a non-negative integer", what, text));
        return v;
    }

    /// The value of a Float or Integer element (empty element = 0, as E57 defines).
    double element_value(const pugi::xml_node& n, std::string_view what) const {
        return number(trimmed(n.child_value()), 0.0, what);
    }

    std::optional<Viewpoint> pose(const pugi::xml_node& scan, std::string_view label) const;
    void prototype(const pugi::xml_node& node, const std::string& prefix, int depth, std::vector<Field>& out) const;
    Field field(const pugi::xml_node& node, const std::string& name) const;
    void codecs(const pugi::xml_node& points, std::string_view label) const;
    void colour_limits(const pugi::xml_node& scan, ScanHeader& h) const;
    ScanHeader scan(const pugi::xml_node& node, std::size_t index) const;

private:
    const std::string& path_;
};

std::optional<Viewpoint> XmlReader::pose(const pugi::xml_node& scan, std::string_view label) const {
    const pugi::xml_node pose = scan.child("pose");
    if (!pose) return std::nullopt;
    const pugi::xml_node r = pose.child("rotation"), t = pose.child("translation");
    Viewpoint vp;
    if (r) {
        // An absent rotation is the identity; a present one defaults each missing component to 0.
        const double w = element_value(r.child("w"), "pose rotation w"), x = element_value(r.child("x"), "pose rotation x"),
                     y = element_value(r.child("y"), "pose rotation y"), z = element_value(r.child("z"), "pose rotation z");
        const double norm = std::sqrt(w * w + x * x + y * y + z * z);
        if (!(norm > 1e-9) || !std::isfinite(norm)) fail(fmt::format("{}: its pose rotation is not a unit quaternion", label));
        vp.orientation = Eigen::Quaterniond(w / norm, x / norm, y / norm, z / norm);
    }
    if (t)
        vp.position = {element_value(t.child("x"), "pose translation x"), element_value(t.child("y"), "pose translation y"),
                       element_value(t.child("z"), "pose translation z")};
    return vp;
}

Field XmlReader::field(const pugi::xml_node& node, const std::string& name) const {
    const std::string_view type = node.attribute("type").value();
    Field f;
    f.name = name;
    if (type == "Float") {
        const std::string_view precision = node.attribute("precision").value();
        if (!precision.empty() && precision != "single" && precision != "double")
            fail(fmt::format("field {} has precision '{}' (single or double expected)", name, precision));
        f.kind = FieldKind::Float;
        f.bits = precision == "single" ? 32 : 64;
        return f;
    }
    if (type != "Integer" && type != "ScaledInteger")
        fail(fmt::format("field {} has type '{}', which a point record cannot hold", name, type));
    f.kind = type == "Integer" ? FieldKind::Integer : FieldKind::ScaledInteger;
    f.minimum = integer(trimmed(node.attribute("minimum").value()), std::numeric_limits<std::int64_t>::min(), name + " minimum");
    f.maximum = integer(trimmed(node.attribute("maximum").value()), std::numeric_limits<std::int64_t>::max(), name + " maximum");
    if (f.minimum > f.maximum) fail(fmt::format("field {} has minimum {} above its maximum {}", name, f.minimum, f.maximum));
    const std::uint64_t range = std::uint64_t(f.maximum) - std::uint64_t(f.minimum);
    f.bits = range == 0 ? 0u : unsigned(64 - std::countl_zero(range));
    if (f.kind == FieldKind::ScaledInteger) {
        f.scale = number(trimmed(node.attribute("scale").value()), 1.0, name + " scale");
        f.offset = number(trimmed(node.attribute("offset").value()), 0.0, name + " offset");
        if (f.scale == 0.0) fail(fmt::format("field {} has a scale of 0", name));
    }
    return f;
}

void XmlReader::prototype(const pugi::xml_node& node, const std::string& prefix, int depth, std::vector<Field>& out) const {
    if (depth > kMaxPrototypeDepth) fail("the point prototype nests structures too deeply");
    for (const pugi::xml_node& c : node.children()) {
        if (c.type() != pugi::node_element) continue;
        const std::string name = prefix + c.name();
        // A nested Structure's leaves are bytestreams too, in document order.
        if (std::string_view(c.attribute("type").value()) == "Structure") prototype(c, name + "/", depth + 1, out);
        else out.push_back(field(c, name));
    }
}

void XmlReader::codecs(const pugi::xml_node& points, std::string_view label) const {
    // Fields without a codec entry use the bit-pack codec; it is the only one E57 defines.
    for (const pugi::xml_node& c : points.child("codecs").children()) {
        if (c.type() != pugi::node_element) continue;
        if (!c.child("bitPackCodec")) fail(fmt::format("{}: its points use a codec other than bitPackCodec", label));
    }
}

void XmlReader::colour_limits(const pugi::xml_node& scan, ScanHeader& h) const {
    static constexpr const char* kNames[3] = {"colorRed", "colorGreen", "colorBlue"};
    const pugi::xml_node limits = scan.child("colorLimits");
    for (int c = 0; c < 3; ++c) {
        // Without colorLimits the prototype field's own range is the colour range.
        for (const Field& f : h.fields)
            if (f.name == kNames[c] && f.kind != FieldKind::Float) {
                h.color_min[c] = double(f.minimum) * f.scale + f.offset;
                h.color_max[c] = double(f.maximum) * f.scale + f.offset;
            }
        if (limits) {
            const pugi::xml_node lo = limits.child((std::string(kNames[c]) + "Minimum").c_str());
            const pugi::xml_node hi = limits.child((std::string(kNames[c]) + "Maximum").c_str());
            if (lo) h.color_min[c] = element_value(lo, "colorLimits");
            if (hi) h.color_max[c] = element_value(hi, "colorLimits");
        }
    }
}

ScanHeader XmlReader::scan(const pugi::xml_node& node, std::size_t index) const {
    ScanHeader h;
    h.name = trimmed(node.child("name").child_value());
    if (h.name.empty()) h.name = trimmed(node.child("guid").child_value());
    if (h.name.empty()) h.name = fmt::format("data3D {}", index);
    const std::string label = fmt::format("scan {} ('{}')", index, h.name);
    h.pose = pose(node, label);
    const pugi::xml_node points = node.child("points");
    if (!points || std::string_view(points.attribute("type").value()) != "CompressedVector")
        fail(fmt::format("{} has no 'points' CompressedVector", label));
    h.section_offset = count(trimmed(points.attribute("fileOffset").value()), label + " points fileOffset");
    h.record_count = count(trimmed(points.attribute("recordCount").value()), label + " points recordCount");
    const pugi::xml_node proto = points.child("prototype");
    if (!proto) fail(fmt::format("{} has no point prototype", label));
    prototype(proto, "", 0, h.fields);
    codecs(points, label);
    colour_limits(node, h);
    return h;
}

}  // namespace

std::vector<ScanHeader> parse_xml(std::string_view xml, const std::string& path) {
    pugi::xml_document doc;
    const pugi::xml_parse_result r = doc.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!r) throw InputError(path, fmt::format("XML section: {} at byte {}", r.description(), r.offset));
    const pugi::xml_node root = doc.child("e57Root");
    if (!root) throw InputError(path, "XML section: no e57Root element");
    XmlReader reader(path);
    std::vector<ScanHeader> scans;
    std::size_t index = 0;
    for (const pugi::xml_node& c : root.child("data3D").children()) {
        if (c.type() != pugi::node_element) continue;
        scans.push_back(reader.scan(c, index++));
    }
    if (scans.empty()) throw InputError(path, "the file holds no 3D scans (its /data3D is empty)");
    return scans;
}

}  // namespace indoormap::io::e57
