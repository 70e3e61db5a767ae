// building.gml — IndoorGML 1.0 core: the primal space (a CellSpace per room, its footprint per storey as a
// 2D geometry at the floor's elevation) and its dual graph (a State per navigation node, a Transition per link).
// IndoorGML makes the duality one-to-one: each State points at its room's CellSpace, and each CellSpace at
// the State of its node nearest to the room's centroid.
#include "indoormap/outputs/outputs.hpp"

#include "indoormap/io/file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <limits>

namespace indoormap::outputs {

namespace {

std::string pos_list(const Ring& r, double z) {
    std::string s;
    for (std::size_t i = 0; i <= r.size(); ++i) {
        const auto& p = r[i % r.size()];
        s += fmt::format("{}{:.4f} {:.4f} {:.4f}", s.empty() ? "" : " ", p.x(), p.y(), z);
    }
    return s;
}

}  // namespace

void write_indoorgml(const fs::path& path, const std::vector<StoreyInfo>& storeys, const RoomSegmentation& rooms, const NavGraph& graph) {
    // Representative state per room.
    std::map<int, int> rep;
    for (const auto& r : rooms.rooms) {
        double best = std::numeric_limits<double>::max();
        for (const auto& n : graph.nodes)
            if (n.room == r.id && (n.position.head<2>() - r.centroid.head<2>()).norm() < best) {
                best = (n.position.head<2>() - r.centroid.head<2>()).norm();
                rep[r.id] = n.id;
            }
    }
    std::vector<std::map<int, MultiPolygon>> prints;
    for (const auto& st : storeys) {
        const auto [z0, z1] = footprint_band(st);
        prints.push_back(room_footprints(rooms.volume, z0, z1));
    }
    std::string x;
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<core:IndoorFeatures xmlns:core=\"http://www.opengis.net/indoorgml/1.0/core\" xmlns:gml=\"http://www.opengis.net/gml/3.2\"\n"
         "    xmlns:xlink=\"http://www.w3.org/1999/xlink\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
         "    xsi:schemaLocation=\"http://www.opengis.net/indoorgml/1.0/core http://schemas.opengis.net/indoorgml/1.0/indoorgmlcore.xsd\"\n"
         "    gml:id=\"IFs\">\n"
         "  <core:primalSpaceFeatures>\n    <core:PrimalSpaceFeatures gml:id=\"PS1\">\n";
    int poly_id = 0;
    for (const auto& r : rooms.rooms) {
        x += fmt::format("      <core:cellSpaceMember>\n        <core:CellSpace gml:id=\"C{}\">\n", r.id);
        x += fmt::format("          <gml:description>volume {:.2f} m3, floor area {:.2f} m2, storeys {}</gml:description>\n", r.volume_m3,
                         r.floor_area_m2, fmt::join(r.storeys, " "));
        x += fmt::format("          <gml:name>Room {}</gml:name>\n", r.id);
        // The largest footprint polygon of the room's lowest storey stands for the cell.
        const Polygon* best = nullptr;
        double z = 0;
        for (int s : r.storeys) {
            const auto it = prints[std::size_t(s)].find(r.id);
            if (it == prints[std::size_t(s)].end() || it->second.empty()) continue;
            best = &it->second.front();
            z = storeys[std::size_t(s)].floor_z;
            break;
        }
        if (best) {
            x += fmt::format("          <core:cellSpaceGeometry>\n            <core:Geometry2D>\n              <gml:Polygon gml:id=\"G{}\" srsDimension=\"3\">\n", ++poly_id);
            x += fmt::format("                <gml:exterior><gml:LinearRing><gml:posList>{}</gml:posList></gml:LinearRing></gml:exterior>\n",
                             pos_list(best->outer, z));
            for (const auto& h : best->holes)
                x += fmt::format("                <gml:interior><gml:LinearRing><gml:posList>{}</gml:posList></gml:LinearRing></gml:interior>\n",
                                 pos_list(h, z));
            x += "              </gml:Polygon>\n            </core:Geometry2D>\n          </core:cellSpaceGeometry>\n";
        }
        if (rep.count(r.id)) x += fmt::format("          <core:duality xlink:href=\"#S{}\"/>\n", rep[r.id]);
        x += "        </core:CellSpace>\n      </core:cellSpaceMember>\n";
    }
    x += "    </core:PrimalSpaceFeatures>\n  </core:primalSpaceFeatures>\n";
    x += "  <core:multiLayeredGraph>\n    <core:MultiLayeredGraph gml:id=\"MLG1\">\n      <core:spaceLayers gml:id=\"SLs1\">\n"
         "        <core:spaceLayerMember>\n          <core:SpaceLayer gml:id=\"SL1\">\n            <core:nodes gml:id=\"N1\">\n";
    std::vector<std::vector<int>> incident(graph.nodes.size());
    for (const auto& l : graph.links) {
        incident[std::size_t(l.a)].push_back(l.id);
        incident[std::size_t(l.b)].push_back(l.id);
    }
    for (const auto& n : graph.nodes) {
        x += fmt::format("              <core:stateMember>\n                <core:State gml:id=\"S{}\">\n", n.id);
        x += fmt::format("                  <gml:name>{} {}</gml:name>\n", n.kind, n.id);
        if (n.room > 0 && rep.count(n.room)) x += fmt::format("                  <core:duality xlink:href=\"#C{}\"/>\n", n.room);
        for (int t : incident[std::size_t(n.id - 1)]) x += fmt::format("                  <core:connects xlink:href=\"#T{}\"/>\n", t);
        x += fmt::format("                  <core:geometry><gml:Point gml:id=\"P{}\" srsDimension=\"3\"><gml:pos>{:.4f} {:.4f} {:.4f}</gml:pos></gml:Point></core:geometry>\n",
                         n.id, n.position.x(), n.position.y(), n.position.z());
        x += "                </core:State>\n              </core:stateMember>\n";
    }
    x += "            </core:nodes>\n            <core:edges gml:id=\"E1\">\n";
    for (const auto& l : graph.links) {
        x += fmt::format("              <core:transitionMember>\n                <core:Transition gml:id=\"T{}\">\n", l.id);
        if (!l.via.empty()) x += fmt::format("                  <gml:name>through {}</gml:name>\n", l.via);
        x += fmt::format("                  <core:weight>{:.4f}</core:weight>\n", l.length_m);
        x += fmt::format("                  <core:connects xlink:href=\"#S{}\"/>\n                  <core:connects xlink:href=\"#S{}\"/>\n", l.a + 1, l.b + 1);
        std::string pl;
        for (const auto& q : l.polyline) pl += fmt::format("{}{:.4f} {:.4f} {:.4f}", pl.empty() ? "" : " ", q.x(), q.y(), q.z());
        x += fmt::format("                  <core:geometry><gml:LineString gml:id=\"L{}\" srsDimension=\"3\"><gml:posList>{}</gml:posList></gml:LineString></core:geometry>\n",
                         l.id, pl);
        x += "                </core:Transition>\n              </core:transitionMember>\n";
    }
    x += "            </core:edges>\n          </core:SpaceLayer>\n        </core:spaceLayerMember>\n      </core:spaceLayers>\n"
         "    </core:MultiLayeredGraph>\n  </core:multiLayeredGraph>\n</core:IndoorFeatures>\n";
    io::write_text_file(path, x);
}

}  // namespace indoormap::outputs
