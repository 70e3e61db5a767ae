// report.html: the page template and the bundled viewer (compiled in, see src/CMakeLists.txt) with the
// building's data as one JSON block; binary per-point arrays are base64 so the page stays compact.
#include "indoormap/outputs/outputs.hpp"

#include "indoormap/io/file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <tuple>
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

// Points drawn, at most `budget`, evenly over the building: the bounding box is cut into cells (0.25 m,
// coarser when that needs more than 2^23 cells or leaves more occupied cells than the budget) and each cell
// keeps at most T of its points, T the largest cap within the budget; a cell's kept points are spread over
// its points in input order (every n/q-th). The dense floor under a scanner loses most, a far wall little.
std::vector<std::size_t> display_sample(const PointCloud& c, std::size_t budget) {
    std::vector<std::size_t> keep;
    if (c.size() <= budget) {
        keep.resize(c.size());
        for (std::size_t i = 0; i < c.size(); ++i) keep[i] = i;
        return keep;
    }
    const Bounds b = c.bounds();
    const Eigen::Vector3d lo = b.min - c.origin, ext = b.size();
    double cell = 0.25;
    std::vector<std::uint32_t> count, seen;
    std::array<std::size_t, 3> n{};
    auto cell_of = [&](std::size_t i) {
        const auto q = [&](float v, int k) { return std::min(n[k] - 1, std::size_t(std::max(0.0, (double(v) - lo[k]) / cell))); };
        return (q(c.z[i], 2) * n[1] + q(c.y[i], 1)) * n[0] + q(c.x[i], 0);
    };
    std::vector<std::uint32_t> occupied;
    for (;; cell *= 1.5) {
        for (int k = 0; k < 3; ++k) n[std::size_t(k)] = std::size_t(ext[k] / cell) + 1;
        if (double(n[0]) * double(n[1]) * double(n[2]) > double(1u << 23)) continue;
        count.assign(n[0] * n[1] * n[2], 0);
        for (std::size_t i = 0; i < c.size(); ++i) ++count[cell_of(i)];
        occupied.clear();
        for (const auto v : count)
            if (v) occupied.push_back(v);
        if (occupied.size() <= budget) break;
    }
    // The cap: sum of min(count, T) over the cells is at most the budget.
    std::sort(occupied.begin(), occupied.end());
    std::uint64_t below = 0;
    std::uint32_t cap = 1;
    for (std::size_t k = 0; k < occupied.size(); ++k) {
        const std::uint64_t rest = occupied.size() - k;  // cells with a count of occupied[k] or more
        const std::uint64_t t = (budget - below) / rest;  // the cap all of them could have
        if (t < occupied[k]) {
            cap = std::uint32_t(std::max<std::uint64_t>(1, t));
            break;
        }
        below += occupied[k];
        cap = occupied[k];
    }
    seen.assign(count.size(), 0);
    keep.reserve(budget);
    for (std::size_t i = 0; i < c.size(); ++i) {
        const std::size_t k = cell_of(i);
        const std::uint64_t m = count[k], q = std::min<std::uint64_t>(m, cap), s = seen[k]++;
        if ((s + 1) * q / m > s * q / m) keep.push_back(i);
    }
    return keep;
}

// The drawn points relative to the page's origin, each coordinate as 16 bits over the drawn points' extent
// (a millimetre over 65 m), rooms as 16 bits (ids past 65535 share the last value): 10 bytes a point.
nlohmann::json points_json(const ReportInput& in, const std::vector<StoreyInfo>& storeys, const Eigen::Vector3d& origin) {
    std::vector<std::size_t> keep;
    if (in.points && !storeys.empty()) keep = display_sample(*in.points, std::max<std::size_t>(1, in.max_points));
    Bounds b;
    for (const std::size_t i : keep) b.extend(in.points->world(i) - origin);
    const Eigen::Vector3d lo = b.empty() ? Eigen::Vector3d::Zero() : b.min;
    const Eigen::Vector3d step = b.empty() ? Eigen::Vector3d::Ones() : Eigen::Vector3d((b.size().array().max(1e-3) / 65535.0).matrix());
    std::vector<std::uint16_t> xyz, room;
    std::vector<std::uint8_t> cls, storey;
    for (const std::size_t i : keep) {
        const Eigen::Vector3d w = in.points->world(i), q = ((w - origin - lo).array() / step.array()).round().max(0).min(65535);
        xyz.insert(xyz.end(), {std::uint16_t(q.x()), std::uint16_t(q.y()), std::uint16_t(q.z())});
        room.push_back(std::uint16_t(std::clamp(in.labels ? in.labels->room[i] : 0, 0, 65535)));
        cls.push_back(in.labels ? in.labels->cls[i] : std::uint8_t(PointClass::Unclassified));
        storey.push_back(std::uint8_t(storey_of(storeys, w.z())));
    }
    return {{"count", room.size()}, {"total", in.points ? in.points->size() : 0}, {"xyz_offset", {lo.x(), lo.y(), lo.z()}},
            {"xyz_step", {step.x(), step.y(), step.z()}}, {"xyz", base64(xyz)}, {"room", base64(room)}, {"cls", base64(cls)},
            {"storey", base64(storey)}};
}

nlohmann::json storeys_json(const std::vector<StoreyInfo>& storeys) {
    nlohmann::json j = nlohmann::json::array();
    // Points from the main ceiling's band (0.15 m below it, as the ceiling class) up are hidden in the plan.
    for (const auto& s : storeys)
        j.push_back({{"index", s.index}, {"floor_z", r3(s.floor_z)}, {"ceiling_z", r3(s.ceiling_z)},
                     {"plan_cut_z", r3(s.ceiling_z > s.floor_z + 0.3 ? s.ceiling_z - 0.15 : s.z_max)}});
    return j;
}

nlohmann::json walls_json(const ReportInput& in, const std::vector<StoreyInfo>& storeys) {
    nlohmann::json j = nlohmann::json::array();
    if (!in.plans) return j;
    for (const auto& fp : *in.plans) {
        const StoreyInfo& st = storeys.at(std::size_t(fp.storey));
        const double top = st.ceiling_z > st.floor_z ? st.ceiling_z : st.floor_z + 2.5;
        for (const auto& w : fp.walls)
            j.push_back({{"id", w.id},          {"storey", fp.storey},  {"a", {r3(w.a.x()), r3(w.a.y())}}, {"b", {r3(w.b.x()), r3(w.b.y())}},
                         {"z0", r3(st.floor_z)}, {"z1", r3(top)}, {"thickness", r3(w.thickness_m)}, {"length", r3(w.length())}});
    }
    return j;
}

nlohmann::json multipolygon_json(const MultiPolygon& mp) {
    nlohmann::json polys = nlohmann::json::array();
    for (const auto& p : mp) {
        nlohmann::json rings = nlohmann::json::array({ring(p.outer)});
        for (const auto& h : p.holes) rings.push_back(ring(h));
        polys.push_back(rings);
    }
    return polys;
}

nlohmann::json rooms_json(const ReportInput& in, const std::vector<StoreyInfo>& storeys) {
    nlohmann::json j = nlohmann::json::array();
    if (!in.rooms) return j;
    std::vector<std::map<int, MultiPolygon>> prints;
    for (const auto& st : storeys) {
        const auto [z0, z1] = footprint_band(st);
        prints.push_back(room_footprints(in.rooms->volume, z0, z1));
    }
    for (const auto& r : in.rooms->rooms) {
        nlohmann::json fps = nlohmann::json::object();
        for (int s : r.storeys) {
            const auto it = prints[std::size_t(s)].find(r.id);
            if (it != prints[std::size_t(s)].end()) fps[std::to_string(s)] = multipolygon_json(it->second);
        }
        j.push_back({{"id", r.id}, {"name", fmt::format("Room {}", r.id)}, {"area", r.floor_area_m2}, {"volume", r.volume_m3},
                     {"centroid", p3(r.centroid)}, {"storeys", r.storeys}, {"doors", r.doors.size()}, {"footprints", fps}});
    }
    return j;
}

nlohmann::json graph_json(const NavGraph& g) {
    nlohmann::json nodes = nlohmann::json::array(), links = nlohmann::json::array();
    for (const auto& n : g.nodes) nodes.push_back({{"id", n.id}, {"p", p3(n.position)}, {"storey", n.storey}, {"room", n.room}, {"kind", n.kind}});
    for (const auto& l : g.links) {
        nlohmann::json pl = nlohmann::json::array();
        for (const auto& q : l.polyline) pl.push_back(p3(q));
        links.push_back({{"a", l.a}, {"b", l.b}, {"len", r3(l.length_m)}, {"via", l.via}, {"pl", pl}});
    }
    return {{"nodes", nodes}, {"links", links}};
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + t * d - p).norm();
}

// Wall ends that meet no other wall of their storey (within 0.15 m): where the walls leave a room's face open.
nlohmann::json open_wall_ends(const std::vector<FloorPlan>& plans) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& fp : plans)
        for (const auto& w : fp.walls)
            for (const Eigen::Vector2d& e : {w.a, w.b}) {
                bool met = false;
                for (const auto& o : fp.walls) met = met || (o.id != w.id && segment_distance(e, o.a, o.b) <= 0.15);
                if (!met) j.push_back({{"storey", fp.storey}, {"wall", w.id}, {"p", {r3(e.x()), r3(e.y())}}});
            }
    return j;
}

// Per storey, the room columns (footprint band) of which most room voxels were set free by the unseen-space
// step (1b) with no ray crossing them: floor area the rooms stage assumed, not saw.
nlohmann::json unseen_floor(const RoomSegmentation& seg, const std::vector<StoreyInfo>& storeys) {
    nlohmann::json j = nlohmann::json::array();
    const RoomVolume& V = seg.volume;
    if (seg.unseen_free.size() != V.label.size()) return j;
    for (const auto& st : storeys) {
        const auto [z0, z1] = footprint_band(st);
        const int k0 = std::max(0, int((z0 - V.origin.z()) / V.voxel)), k1 = std::min(V.nz - 1, int((z1 - V.origin.z()) / V.voxel));
        std::vector<std::int32_t> mask(std::size_t(V.nx) * std::size_t(V.ny), 0);
        std::size_t cells = 0;
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x) {
                if (!V.stored(x, y)) continue;
                int in_room = 0, unseen = 0;
                for (int z = k0; z <= k1; ++z) {
                    const std::size_t v = V.index(x, y, z);
                    in_room += V.label[v] > 0;
                    unseen += V.label[v] > 0 && seg.unseen_free[v];
                }
                if (in_room > 0 && 2 * unseen > in_room) mask[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)] = 1, ++cells;
            }
        if (!cells) continue;
        const auto outlines = label_outlines(mask, V.nx, V.ny, V.origin.head<2>(), V.voxel);
        j.push_back({{"storey", st.index}, {"area", r3(double(cells) * V.voxel * V.voxel)}, {"polys", multipolygon_json(outlines.at(1))}});
    }
    return j;
}

// The walls' closed faces against the rooms of the volume, per storey with walls: a face and a room agree
// when the room holds at least half of the smaller of the two (in footprint-band columns). A face no room
// agrees with was found only by the walls; a room no face of any storey agrees with, only by the volume.
void walls_vs_volume(const ReportInput& in, const std::vector<StoreyInfo>& storeys, nlohmann::json& faces_only, nlohmann::json& rooms_only) {
    const RoomVolume& V = in.rooms->volume;
    std::map<int, std::pair<std::size_t, int>> largest;  // room: its most columns on a storey with walls, and that storey
    std::set<int> agreed;
    for (const auto& fp : *in.plans) {
        const auto [z0, z1] = footprint_band(storeys.at(std::size_t(fp.storey)));
        const std::vector<std::int32_t> col = column_rooms(V, z0, z1);
        std::map<int, std::size_t> room_cols;
        for (const auto l : col)
            if (l > 0) ++room_cols[l];
        for (const auto& [l, k] : room_cols)
            if (k > largest[l].first) largest[l] = {k, fp.storey};
        for (const auto& f : fp.faces) {
            std::map<int, std::size_t> inside;
            std::size_t cols = 0;
            Bounds fb;
            for (const auto& p : f.ring) fb.extend(Eigen::Vector3d(p.x(), p.y(), 0));
            const int x0 = std::max(0, int((fb.min.x() - V.origin.x()) / V.voxel)), x1 = std::min(V.nx - 1, int((fb.max.x() - V.origin.x()) / V.voxel));
            const int y0 = std::max(0, int((fb.min.y() - V.origin.y()) / V.voxel)), y1 = std::min(V.ny - 1, int((fb.max.y() - V.origin.y()) / V.voxel));
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const Eigen::Vector2d q = V.origin.head<2>() + Eigen::Vector2d(x + 0.5, y + 0.5) * V.voxel;
                    if (!f.contains(q)) continue;
                    ++cols;
                    if (const int l = col[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)]; l > 0) ++inside[l];
                }
            bool any = false;
            for (const auto& [l, k] : inside)
                if (2 * k >= std::min(cols, room_cols[l])) agreed.insert(l), any = true;
            if (!any) {
                nlohmann::json rings = nlohmann::json::array({ring(f.ring)});
                for (const auto& h : f.holes) rings.push_back(ring(h));
                faces_only.push_back({{"storey", fp.storey}, {"area", r3(f.area())}, {"rings", rings}});
            }
        }
    }
    for (const auto& [l, ks] : largest)
        if (!agreed.count(l)) rooms_only.push_back({{"room", l}, {"storey", ks.second}});
}

nlohmann::json diagnostics_json(const ReportInput& in, const std::vector<StoreyInfo>& storeys) {
    nlohmann::json d{{"open_wall_ends", nullptr}, {"unseen_floor", nullptr}, {"faces_only_walls", nullptr}, {"rooms_only_volume", nullptr}};
    if (in.plans) d["open_wall_ends"] = open_wall_ends(*in.plans);
    if (in.rooms) d["unseen_floor"] = unseen_floor(*in.rooms, storeys);
    if (in.plans && in.rooms) {
        nlohmann::json faces = nlohmann::json::array(), rooms = nlohmann::json::array();
        walls_vs_volume(in, storeys, faces, rooms);
        d["faces_only_walls"] = faces;
        d["rooms_only_volume"] = rooms;
    }
    return d;
}

// What a file of a run folder is and what opens it, by its name.
std::pair<std::string, std::string> file_role(const std::string& name) {
    const std::string ext = fs::path(name).extension().string();
    static const std::vector<std::tuple<std::string, std::string, std::string>> kNamed{
        {"summary.json", "counts, seconds per stage, peak memory, the configuration used", "a text editor, any JSON viewer"},
        {"storeys.json", "storeys: floor and ceiling heights", "a text editor"},
        {"rooms.json", "rooms with areas, volumes, doors, neighbours", "a text editor, scripts"},
        {"navgraph.json", "the navigation graph (nodes, links)", "scripts (networkx, ...)"},
        {"rooms.ply", "input points with their room", "CloudCompare, MeshLab"},
        {"classes.ply", "every point with its class and room", "CloudCompare, MeshLab"},
        {"rooms.vdb", "room label volume (OpenVDB)", "Blender, Houdini"},
        {"building.gml", "IndoorGML 1.0: rooms as cells, the graph as their dual", "IndoorGML viewers, FME"},
        {"building.ifc", "IFC building model: storeys, walls, spaces", "a BIM tool (Bonsai/BlenderBIM, FreeCAD, BIMvision)"},
        {"building.dxf", "per storey: walls, rooms, doors, graph, labels", "any CAD program, QGIS"},
        {"navgraph.graphml", "the navigation graph as GraphML", "Gephi, yEd, networkx"},
        {"floorplan.svg", "walls and openings per storey", "a browser, Inkscape"},
    };
    for (const auto& [n, what, opens] : kNamed)
        if (name == n) return {what, opens};
    if (ext == ".geojson") return {fs::path(name).stem().string() + " as GeoJSON features", "QGIS, geojson.io"};
    if (ext == ".las" || ext == ".laz") return {"every point with its class and room (LAS 1.4)", "CloudCompare, QGIS, PDAL"};
    if (ext == ".png") return {"picture: " + fs::path(name).stem().string(), "a browser, any image viewer"};
    if (ext == ".ifc") return {"IFC building model", "a BIM tool (Bonsai/BlenderBIM, FreeCAD, BIMvision)"};
    if (ext == ".html") return {"web page", "a browser"};
    return {"", ""};
}

nlohmann::json files_json(const fs::path& report, const std::vector<std::string>& names) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& n : names) {
        std::error_code ec;
        const auto bytes = fs::file_size(report.parent_path() / n, ec);
        const auto [what, opens] = file_role(n);
        j.push_back({{"name", n}, {"bytes", ec ? nlohmann::json(nullptr) : nlohmann::json(bytes)}, {"what", what}, {"opens", opens}});
    }
    return j;
}

// Fill the template's three slots, each found in the template itself (never in inserted text).
std::string fill_template(const std::string& title, const std::string& data) {
    const std::string_view t = kReportTemplate;
    std::string page;
    page.reserve(t.size() + kReportScript.size() + data.size() + 1024);
    std::size_t at = 0;
    for (;;) {
        const std::size_t next = t.find('@', at);
        if (next == std::string_view::npos) break;
        const std::string_view rest = t.substr(next);
        std::string insert;
        std::size_t skip = 0;
        if (rest.starts_with("@TITLE@")) insert = html_escape(title), skip = 7;
        else if (rest.starts_with("@DATA@")) insert = script_safe(data), skip = 6;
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
    return page;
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
    d["storeys"] = storeys_json(storeys);
    d["points"] = points_json(in, storeys, origin);
    d["walls"] = walls_json(in, storeys);
    d["rooms"] = rooms_json(in, storeys);
    d["doors"] = nlohmann::json::array();
    if (in.rooms)
        for (const auto& door : in.rooms->doors)
            d["doors"].push_back({{"id", door.id}, {"centre", p3(door.centre)}, {"width", r3(door.width_m)}, {"rooms", {door.room_a, door.room_b}}});
    const nlohmann::json g = in.graph ? graph_json(*in.graph) : nlohmann::json{{"nodes", nlohmann::json::array()}, {"links", nlohmann::json::array()}};
    d["nodes"] = g["nodes"];
    d["links"] = g["links"];
    d["diagnostics"] = diagnostics_json(in, storeys);
    d["files"] = files_json(path, in.files);
    io::write_text_file(path, fill_template(in.title, d.dump()));
}

}  // namespace indoormap::outputs
