// report.html: the page template and the bundled viewer (compiled in, see src/CMakeLists.txt) with the
// building's data as one JSON block; binary per-point arrays are base64 so the page stays compact.
#include "indoormap/outputs/outputs.hpp"

#include "indoormap/io/file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string_view>

namespace indoormap::outputs {

extern const std::string_view kReportScript;
extern const std::string_view kReportTemplate;

namespace {

std::string base64(const void* data, std::size_t n) {
    static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const auto* p = static_cast<const unsigned char*>(data);
    std::string out;
    out.reserve((n + 2) / 3 * 4);
    for (std::size_t i = 0; i < n; i += 3) {
        const unsigned v = unsigned(p[i]) << 16 | (i + 1 < n ? unsigned(p[i + 1]) << 8 : 0u) | (i + 2 < n ? unsigned(p[i + 2]) : 0u);
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=';
        out += i + 2 < n ? kAlphabet[v & 63] : '=';
    }
    return out;
}

template <class T>
std::string base64(const std::vector<T>& v) {
    return base64(v.data(), v.size() * sizeof(T));
}

double r3(double v) { return std::round(v * 1e3) / 1e3; }
nlohmann::json p3(const Eigen::Vector3d& v) { return {r3(v.x()), r3(v.y()), r3(v.z())}; }

nlohmann::json ring(const Ring& r) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& p : r) j.push_back({r3(p.x()), r3(p.y())});
    return j;
}

// Text inside a <script> element must not hold "</script": in the JSON block every "</" becomes the
// equivalent escape "<\\/"; in the bundled code (which has none today) only "</script" is rewritten, which
// can only occur inside a string there. Markup characters of a user's title are escaped.
std::string script_safe(std::string s, std::string_view what = "</") {
    for (std::size_t at = 0; (at = s.find(what, at)) != std::string::npos; at += 3) s.replace(at, 2, "<\\/");
    return s;
}
std::string html_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '<') o += "&lt;";
        else if (c == '>') o += "&gt;";
        else if (c == '&') o += "&amp;";
        else if (c == '"') o += "&quot;";
        else o += c;
    }
    return o;
}

}  // namespace

void write_report_html(const fs::path& path, const ReportInput& in) {
    static const std::vector<StoreyInfo> kNone;
    const auto& storeys = in.storeys ? *in.storeys : kNone;
    nlohmann::json d;
    d["title"] = in.title;
    d["summary"] = in.summary.is_object() ? in.summary : nlohmann::json::object();
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    if (in.points && in.points->size()) {
        const Bounds b = in.points->bounds();
        origin = (b.min + b.max) / 2;
        origin.z() = b.min.z();
    }
    d["origin"] = p3(origin);
    d["storeys"] = nlohmann::json::array();
    for (const auto& s : storeys) d["storeys"].push_back({{"index", s.index}, {"floor_z", r3(s.floor_z)}, {"ceiling_z", r3(s.ceiling_z)}});
    // Points, decimated by a fixed stride (the same input gives the same page).
    std::vector<float> xyz;
    std::vector<std::int32_t> room;
    std::vector<std::uint8_t> cls, storey;
    if (in.points && !storeys.empty()) {
        const PointCloud& c = *in.points;
        const std::size_t stride = std::max<std::size_t>(1, (c.size() + in.max_points - 1) / std::max<std::size_t>(1, in.max_points));
        for (std::size_t i = 0; i < c.size(); i += stride) {
            const Eigen::Vector3d q = c.world(i) - origin;
            xyz.insert(xyz.end(), {float(q.x()), float(q.y()), float(q.z())});
            room.push_back(in.labels ? in.labels->room[i] : 0);
            cls.push_back(in.labels ? in.labels->cls[i] : std::uint8_t(PointClass::Unclassified));
            storey.push_back(std::uint8_t(storey_of(storeys, c.world(i).z())));
        }
    }
    d["points"] = {{"count", room.size()}, {"xyz", base64(xyz)}, {"room", base64(room)}, {"cls", base64(cls)}, {"storey", base64(storey)}};
    d["walls"] = nlohmann::json::array();
    if (in.plans)
        for (const auto& fp : *in.plans) {
            const StoreyInfo& st = storeys.at(std::size_t(fp.storey));
            const double top = st.ceiling_z > st.floor_z ? st.ceiling_z : st.floor_z + 2.5;
            for (const auto& w : fp.walls)
                d["walls"].push_back({{"id", w.id}, {"storey", fp.storey}, {"a", {r3(w.a.x()), r3(w.a.y())}}, {"b", {r3(w.b.x()), r3(w.b.y())}},
                                      {"z0", r3(st.floor_z)}, {"z1", r3(top)}});
        }
    d["rooms"] = nlohmann::json::array();
    d["doors"] = nlohmann::json::array();
    if (in.rooms) {
        std::vector<std::map<int, MultiPolygon>> prints;
        for (const auto& st : storeys) {
            const auto [z0, z1] = footprint_band(st);
            prints.push_back(room_footprints(in.rooms->volume, z0, z1));
        }
        for (const auto& r : in.rooms->rooms) {
            nlohmann::json fps = nlohmann::json::object();
            for (int s : r.storeys) {
                const auto it = prints[std::size_t(s)].find(r.id);
                if (it == prints[std::size_t(s)].end()) continue;
                nlohmann::json polys = nlohmann::json::array();
                for (const auto& p : it->second) {
                    nlohmann::json rings = nlohmann::json::array({ring(p.outer)});
                    for (const auto& h : p.holes) rings.push_back(ring(h));
                    polys.push_back(rings);
                }
                fps[std::to_string(s)] = polys;
            }
            d["rooms"].push_back({{"id", r.id}, {"name", fmt::format("Room {}", r.id)}, {"area", r.floor_area_m2}, {"volume", r.volume_m3},
                                  {"centroid", p3(r.centroid)}, {"storeys", r.storeys}, {"footprints", fps}});
        }
        for (const auto& door : in.rooms->doors)
            d["doors"].push_back({{"id", door.id}, {"centre", p3(door.centre)}, {"width", r3(door.width_m)}, {"rooms", {door.room_a, door.room_b}}});
    }
    d["nodes"] = nlohmann::json::array();
    d["links"] = nlohmann::json::array();
    if (in.graph) {
        for (const auto& n : in.graph->nodes)
            d["nodes"].push_back({{"id", n.id}, {"p", p3(n.position)}, {"storey", n.storey}, {"room", n.room}, {"kind", n.kind}});
        for (const auto& l : in.graph->links) {
            nlohmann::json pl = nlohmann::json::array();
            for (const auto& q : l.polyline) pl.push_back(p3(q));
            d["links"].push_back({{"a", l.a}, {"b", l.b}, {"len", r3(l.length_m)}, {"via", l.via}, {"pl", pl}});
        }
    }
    // Fill the template's three slots, each found in the template itself (never in inserted text).
    const std::string_view t = kReportTemplate;
    std::string page;
    page.reserve(t.size() + kReportScript.size() + 1024);
    std::size_t at = 0;
    for (;;) {
        const std::size_t next = t.find('@', at);
        if (next == std::string_view::npos) break;
        const std::string_view rest = t.substr(next);
        std::string insert;
        std::size_t skip = 0;
        if (rest.starts_with("@TITLE@")) insert = html_escape(in.title), skip = 7;
        else if (rest.starts_with("@DATA@")) insert = script_safe(d.dump()), skip = 6;
        else if (rest.starts_with("@SCRIPT@")) insert = script_safe(std::string(kReportScript), "</script"), skip = 8;
        page.append(t.substr(at, next - at));
        if (skip) {
            page += insert;
            at = next + skip;
        } else {
            page += '@';
            at = next + 1;
        }
    }
    page.append(t.substr(at));
    io::write_text_file(path, page);
}

}  // namespace indoormap::outputs
