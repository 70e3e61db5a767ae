// building.dxf — AutoCAD R12 ASCII (the DXF every CAD program and GDAL read), one group of layers per storey.
#include "indoormap/outputs/outputs.hpp"

#include "indoormap/io/file.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace indoormap::outputs {

namespace {

struct Dxf {
    std::string s;
    void g(int code, const std::string& v) { s += fmt::format("{:>3}\n{}\n", code, v); }
    void g(int code, double v) { s += fmt::format("{:>3}\n{:.4f}\n", code, v); }
    void gi(int code, int v) { s += fmt::format("{:>3}\n{}\n", code, v); }
    void point(int base, double x, double y, double z) {
        g(base, x);
        g(base + 10, y);
        g(base + 20, z);
    }
    void polyline(const std::string& layer, const std::vector<Eigen::Vector3d>& pts, bool closed) {
        g(0, "POLYLINE");
        g(8, layer);
        gi(66, 1);
        point(10, 0, 0, 0);
        gi(70, (closed ? 1 : 0) | 8);  // 3D polyline
        for (const auto& p : pts) {
            g(0, "VERTEX");
            g(8, layer);
            point(10, p.x(), p.y(), p.z());
            gi(70, 32);
        }
        g(0, "SEQEND");
        g(8, layer);
    }
    void text(const std::string& layer, const Eigen::Vector3d& p, double h, const std::string& t) {
        g(0, "TEXT");
        g(8, layer);
        point(10, p.x(), p.y(), p.z());
        g(40, h);
        g(1, t);
    }
};

}  // namespace

void write_dxf(const fs::path& path, const std::vector<StoreyInfo>& storeys, const std::vector<FloorPlan>& plans,
               const RoomSegmentation* rooms, const NavGraph* graph) {
    Dxf d;
    d.g(0, "SECTION");
    d.g(2, "HEADER");
    d.g(9, "$ACADVER");
    d.g(1, "AC1009");
    d.g(9, "$INSUNITS");
    d.gi(70, 6);  // metres
    d.g(0, "ENDSEC");
    // Tables: the continuous line type and one layer per storey and kind.
    const std::pair<const char*, int> kinds[] = {{"WALLS", 7}, {"ROOMS", 3}, {"DOORS", 1}, {"NAVGRAPH", 5}, {"LABELS", 2}};
    d.g(0, "SECTION");
    d.g(2, "TABLES");
    d.g(0, "TABLE");
    d.g(2, "LTYPE");
    d.gi(70, 1);
    d.g(0, "LTYPE");
    d.g(2, "CONTINUOUS");
    d.gi(70, 0);
    d.g(3, "Solid line");
    d.gi(72, 65);
    d.gi(73, 0);
    d.g(40, 0.0);
    d.g(0, "ENDTAB");
    d.g(0, "TABLE");
    d.g(2, "LAYER");
    d.gi(70, int(storeys.size() * std::size(kinds)));
    for (const auto& st : storeys)
        for (const auto& [k, colour] : kinds) {
            d.g(0, "LAYER");
            d.g(2, fmt::format("S{}_{}", st.index, k));
            d.gi(70, 0);
            d.gi(62, colour);
            d.g(6, "CONTINUOUS");
        }
    d.g(0, "ENDTAB");
    d.g(0, "ENDSEC");
    d.g(0, "SECTION");
    d.g(2, "ENTITIES");
    for (const auto& fp : plans) {
        const StoreyInfo& st = storeys[std::size_t(fp.storey)];
        const double height = st.ceiling_z > st.floor_z ? st.ceiling_z - st.floor_z : 2.5;
        const std::string layer = fmt::format("S{}_WALLS", fp.storey);
        for (const auto& w : fp.walls) {
            d.g(0, "LINE");
            d.g(8, layer);
            d.g(39, height);  // extrusion: the wall stands from the floor to the ceiling
            d.point(10, w.a.x(), w.a.y(), st.floor_z);
            d.point(11, w.b.x(), w.b.y(), st.floor_z);
        }
    }
    if (rooms) {
        for (const auto& st : storeys) {
            const auto [z0, z1] = footprint_band(st);
            const auto prints = room_footprints(rooms->volume, z0, z1);
            for (const auto& [id, mp] : prints)
                for (const auto& poly : mp) {
                    std::vector<const Ring*> rings{&poly.outer};
                    for (const auto& h : poly.holes) rings.push_back(&h);
                    for (const Ring* r : rings) {
                        std::vector<Eigen::Vector3d> pts;
                        for (const auto& p : *r) pts.emplace_back(p.x(), p.y(), st.floor_z);
                        d.polyline(fmt::format("S{}_ROOMS", st.index), pts, true);
                    }
                }
            for (const auto& r : rooms->rooms)
                if (std::find(r.storeys.begin(), r.storeys.end(), st.index) != r.storeys.end() && prints.count(r.id))
                    d.text(fmt::format("S{}_LABELS", st.index), {r.centroid.x(), r.centroid.y(), st.floor_z}, 0.25,
                           fmt::format("Room {} ({:.1f} m2)", r.id, r.floor_area_m2));
        }
        for (const auto& door : rooms->doors) {
            const int s = storey_of(storeys, door.centre.z() - door.height_m / 2);
            d.g(0, "CIRCLE");
            d.g(8, fmt::format("S{}_DOORS", s));
            d.point(10, door.centre.x(), door.centre.y(), storeys[std::size_t(s)].floor_z);
            d.g(40, door.width_m / 2);
        }
    }
    if (graph)
        for (const auto& l : graph->links) d.polyline(fmt::format("S{}_NAVGRAPH", graph->nodes[std::size_t(l.a)].storey), l.polyline, false);
    d.g(0, "ENDSEC");
    d.g(0, "EOF");
    io::write_text_file(path, d.s);
}

}  // namespace indoormap::outputs
