// building.ifc read back with IfcPlusPlus and checked against the run's files it was made from: counts per
// class, storey elevations, every wall's axis and thickness, every space's area, containment, GlobalIds,
// references, and the same bytes from `run` and `export-ifc`.
#include "indoormap/core/error.hpp"
#include "indoormap/core/outline.hpp"
#include "indoormap/outputs/ifc.hpp"

#include "cli_run.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <ifcpp/IFC4/include/IfcArbitraryClosedProfileDef.h>
#include <ifcpp/IFC4/include/IfcArbitraryProfileDefWithVoids.h>
#include <ifcpp/IFC4/include/IfcAreaMeasure.h>
#include <ifcpp/IFC4/include/IfcAxis2Placement3D.h>
#include <ifcpp/IFC4/include/IfcBuildingStorey.h>
#include <ifcpp/IFC4/include/IfcCartesianPoint.h>
#include <ifcpp/IFC4/include/IfcDirection.h>
#include <ifcpp/IFC4/include/IfcDoor.h>
#include <ifcpp/IFC4/include/IfcElementQuantity.h>
#include <ifcpp/IFC4/include/IfcExtrudedAreaSolid.h>
#include <ifcpp/IFC4/include/IfcGloballyUniqueId.h>
#include <ifcpp/IFC4/include/IfcIdentifier.h>
#include <ifcpp/IFC4/include/IfcLabel.h>
#include <ifcpp/IFC4/include/IfcLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcLocalPlacement.h>
#include <ifcpp/IFC4/include/IfcMapConversion.h>
#include <ifcpp/IFC4/include/IfcPolyline.h>
#include <ifcpp/IFC4/include/IfcPositiveLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcProductDefinitionShape.h>
#include <ifcpp/IFC4/include/IfcQuantityArea.h>
#include <ifcpp/IFC4/include/IfcReal.h>
#include <ifcpp/IFC4/include/IfcRelAggregates.h>
#include <ifcpp/IFC4/include/IfcRelContainedInSpatialStructure.h>
#include <ifcpp/IFC4/include/IfcRelDefinesByProperties.h>
#include <ifcpp/IFC4/include/IfcRoot.h>
#include <ifcpp/IFC4/include/IfcShapeRepresentation.h>
#include <ifcpp/IFC4/include/IfcSpace.h>
#include <ifcpp/IFC4/include/IfcWall.h>
#include <ifcpp/model/BuildingModel.h>
#include <ifcpp/reader/ReaderSTEP.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

using namespace indoormap;
namespace fs = std::filesystem;

namespace {

using test::slurp;

nlohmann::json json_of(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

using test::run_indoormap;

// The file read back by IfcPlusPlus, with every message its reader gave.
struct ReadBack {
    shared_ptr<BuildingModel> model = std::make_shared<BuildingModel>();
    std::vector<std::string> warnings;
    std::map<std::string, std::size_t> count;
    template <class T>
    std::vector<shared_ptr<T>> all() const {
        std::vector<shared_ptr<T>> v;
        for (const auto& [id, e] : model->getMapIfcEntities())
            if (auto t = dynamic_pointer_cast<T>(e)) v.push_back(t);
        return v;
    }
};

void on_message(void* obj, shared_ptr<StatusCallback::Message> m) {
    using M = StatusCallback::MessageType;
    if (m->m_message_type == M::MESSAGE_TYPE_WARNING || m->m_message_type == M::MESSAGE_TYPE_MINOR_WARNING || m->m_message_type == M::MESSAGE_TYPE_ERROR)
        static_cast<ReadBack*>(obj)->warnings.emplace_back(m->m_message_text.begin(), m->m_message_text.end());
}

std::unique_ptr<ReadBack> read_ifc(const fs::path& p) {
    auto r = std::make_unique<ReadBack>();
    ReaderSTEP reader;
    reader.setMessageCallBack(r.get(), on_message);
    r->model->setMessageCallBack(r.get(), on_message);
    std::string text = slurp(p);
    reader.loadModelFromString(text, r->model);
    for (const auto& [id, e] : r->model->getMapIfcEntities()) ++r->count[e->className()];
    return r;
}

std::string text(const shared_ptr<IfcLabel>& l) { return l ? std::string(l->m_value.begin(), l->m_value.end()) : ""; }

Eigen::Vector3d location(const shared_ptr<IfcObjectPlacement>& pl) {
    auto lp = dynamic_pointer_cast<IfcLocalPlacement>(pl);
    auto ax = dynamic_pointer_cast<IfcAxis2Placement3D>(lp->m_RelativePlacement);
    const auto& c = ax->m_Location->m_Coordinates;
    return {c[0]->m_value, c[1]->m_value, c[2]->m_value};
}

Eigen::Vector3d ref_direction(const shared_ptr<IfcObjectPlacement>& pl) {
    auto ax = dynamic_pointer_cast<IfcAxis2Placement3D>(dynamic_pointer_cast<IfcLocalPlacement>(pl)->m_RelativePlacement);
    const auto& r = ax->m_RefDirection->m_DirectionRatios;
    return {r[0]->m_value, r[1]->m_value, r[2]->m_value};
}

// The items of a product's Body representation.
std::vector<shared_ptr<IfcRepresentationItem>> body_items(const shared_ptr<IfcProduct>& p) {
    auto shape = dynamic_pointer_cast<IfcProductDefinitionShape>(p->m_Representation);
    for (const auto& rep : shape->m_Representations)
        if (text(rep->m_RepresentationIdentifier) == "Body") return rep->m_Items;
    return {};
}

// The profile an extruded solid sweeps: its outer ring and holes.
Polygon swept_profile(const shared_ptr<IfcRepresentationItem>& item) {
    auto ring = [](const shared_ptr<IfcCurve>& c) {
        Ring r;
        for (const auto& q : dynamic_pointer_cast<IfcPolyline>(c)->m_Points) r.emplace_back(q->m_Coordinates[0]->m_value, q->m_Coordinates[1]->m_value);
        r.pop_back();  // closed: the first point repeated
        return r;
    };
    Polygon pg;
    auto area = dynamic_pointer_cast<IfcArbitraryClosedProfileDef>(dynamic_pointer_cast<IfcExtrudedAreaSolid>(item)->m_SweptArea);
    pg.outer = ring(area->m_OuterCurve);
    if (auto v = dynamic_pointer_cast<IfcArbitraryProfileDefWithVoids>(area))
        for (const auto& h : v->m_InnerCurves) pg.holes.push_back(ring(h));
    return pg;
}

double polygon_area(const Polygon& pg) {
    double a = std::abs(signed_area(pg.outer));
    for (const auto& h : pg.holes) a -= std::abs(signed_area(h));
    return a;
}

double geojson_area(const nlohmann::json& multipolygon) {
    double a = 0;
    for (const auto& poly : multipolygon["coordinates"]) {
        Polygon pg;
        for (std::size_t k = 0; k < poly.size(); ++k) {
            Ring r;
            for (const auto& q : poly[k]) r.emplace_back(q[0].get<double>(), q[1].get<double>());
            r.pop_back();
            (k == 0 ? pg.outer : pg.holes.emplace_back()) = r;
        }
        a += polygon_area(pg);
    }
    return a;
}

// The text of the file: every #id referenced is defined, and the ids are those of the entities read.
void check_references(const fs::path& ifc, const ReadBack& rb) {
    const std::string s = slurp(ifc);
    std::set<long> defined, used;
    const std::regex def(R"(^#(\d+)\s*=)"), ref(R"(#(\d+))");
    std::istringstream lines(s);
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (std::regex_search(line, m, def)) defined.insert(std::stol(m[1]));
        const std::string args = line.substr(line.find('=') == std::string::npos ? 0 : line.find('='));
        for (auto it = std::sregex_iterator(args.begin(), args.end(), ref); it != std::sregex_iterator(); ++it) used.insert(std::stol((*it)[1]));
    }
    for (long id : used) EXPECT_TRUE(defined.count(id)) << "#" << id << " is referenced but not defined";
    EXPECT_EQ(s.find("IFCSIUNIT($"), std::string::npos) << "IfcSIUnit's Dimensions is derived: '*'";
    EXPECT_EQ(defined.size(), rb.model->getMapIfcEntities().size());
}

void check_guids(const ReadBack& rb) {
    std::set<std::string> seen;
    const std::string alphabet = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_$";
    for (const auto& r : rb.all<IfcRoot>()) {
        ASSERT_TRUE(r->m_GlobalId) << r->className();
        const std::string g(r->m_GlobalId->m_value.begin(), r->m_GlobalId->m_value.end());
        EXPECT_EQ(g.size(), 22u) << g;
        EXPECT_EQ(g.find_first_not_of(alphabet), std::string::npos) << g;
        EXPECT_LE(alphabet.find(g[0]), 3u) << g << ": the first character holds 2 bits";
        EXPECT_TRUE(seen.insert(g).second) << "GlobalId " << g << " twice";
    }
}

// What the run's files say the IFC must hold.
struct Expected {
    std::size_t storeys = 0, walls = 0, spaces = 0, room_doors = 0, door_openings = 0, windows = 0, stairs = 0;
};

Expected expected(const fs::path& dir) {
    Expected e;
    e.storeys = json_of(dir / "storeys.json")["storeys"].size();
    e.walls = json_of(dir / "walls.geojson")["features"].size();
    e.spaces = json_of(dir / "rooms.geojson")["features"].size();
    e.room_doors = json_of(dir / "rooms.json")["doors"].size();
    const auto openings = json_of(dir / "openings.geojson"), graph = json_of(dir / "navgraph.json");
    for (const auto& f : openings["features"]) (f["properties"]["kind"] == "door" ? e.door_openings : e.windows)++;
    for (const auto& l : graph["links"]) e.stairs += l["via"] == "stair";
    return e;
}

// Storeys by index (their names end in it); what each contains; the offset of a georeferenced model.
struct Structure {
    std::map<int, shared_ptr<IfcBuildingStorey>> storeys;
    std::map<const IfcProduct*, int> storey_of;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

Structure structure(const ReadBack& rb) {
    Structure s;
    for (const auto& st : rb.all<IfcBuildingStorey>()) s.storeys[std::stoi(text(st->m_Name).substr(7))] = st;
    auto index = [&](const IfcObjectDefinition* o) {
        for (const auto& [i, st] : s.storeys)
            if (st.get() == o) return i;
        return -1;
    };
    for (const auto& rel : rb.all<IfcRelContainedInSpatialStructure>())
        for (const auto& e : rel->m_RelatedElements) s.storey_of[e.get()] = index(rel->m_RelatingStructure.get());
    for (const auto& rel : rb.all<IfcRelAggregates>())
        for (const auto& e : rel->m_RelatedObjects)
            if (auto sp = dynamic_pointer_cast<IfcSpace>(e)) s.storey_of[sp.get()] = index(rel->m_RelatingObject.get());
    for (const auto& mc : rb.all<IfcMapConversion>())
        s.offset = {mc->m_Eastings->m_value, mc->m_Northings->m_value, mc->m_OrthogonalHeight->m_value};
    return s;
}

double net_floor_area(const ReadBack& rb, const IfcSpace* space) {
    for (const auto& rel : rb.all<IfcRelDefinesByProperties>()) {
        if (rel->m_RelatedObjects.empty() || rel->m_RelatedObjects[0].get() != space) continue;
        if (auto q = dynamic_pointer_cast<IfcElementQuantity>(rel->m_RelatingPropertyDefinition))
            for (const auto& x : q->m_Quantities)
                if (auto a = dynamic_pointer_cast<IfcQuantityArea>(x); a && text(a->m_Name) == "NetFloorArea") return a->m_AreaValue->m_value;
    }
    return -1;
}

void check_walls(const ReadBack& rb, const Structure& s, const nlohmann::json& walls, double default_thickness) {
    std::map<std::pair<int, int>, nlohmann::json> by_key;
    for (const auto& f : walls["features"]) by_key[{f["properties"]["storey"].get<int>(), f["properties"]["id"].get<int>()}] = f;
    for (const auto& w : rb.all<IfcWall>()) {
        ASSERT_TRUE(s.storey_of.count(w.get())) << text(w->m_Name) << " is in no storey";
        const int id = std::stoi(std::string(w->m_Tag->m_value.begin(), w->m_Tag->m_value.end()));
        const auto& f = by_key.at({s.storey_of.at(w.get()), id});
        const auto& c = f["geometry"]["coordinates"];
        const Eigen::Vector2d a(c[0][0].get<double>(), c[0][1].get<double>()), b(c[1][0].get<double>(), c[1][1].get<double>());
        const Polygon prof = swept_profile(body_items(w).at(0));
        double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
        for (const auto& q : prof.outer) x0 = std::min(x0, q.x()), x1 = std::max(x1, q.x()), y0 = std::min(y0, q.y()), y1 = std::max(y1, q.y());
        const Eigen::Vector3d at = location(w->m_ObjectPlacement) + s.offset, dir = ref_direction(w->m_ObjectPlacement);
        const Eigen::Vector2d ifc_a = at.head<2>() + dir.head<2>() * x0, ifc_b = at.head<2>() + dir.head<2>() * x1;
        EXPECT_LT((ifc_a - a).norm(), 1e-3) << "wall " << id;
        EXPECT_LT((ifc_b - b).norm(), 1e-3) << "wall " << id;
        EXPECT_NEAR(x1 - x0, f["properties"]["length_m"].get<double>(), 1e-3) << "wall " << id;
        const auto& t = f["properties"]["thickness_m"];
        EXPECT_NEAR(y1 - y0, t.is_null() ? default_thickness : t.get<double>(), 1e-6) << "wall " << id;
    }
}

void check_spaces(const ReadBack& rb, const Structure& s, const nlohmann::json& rooms) {
    std::map<std::pair<int, int>, double> area;
    for (const auto& f : rooms["features"]) area[{f["properties"]["storey"].get<int>(), f["properties"]["id"].get<int>()}] = geojson_area(f["geometry"]);
    for (const auto& sp : rb.all<IfcSpace>()) {
        ASSERT_TRUE(s.storey_of.count(sp.get())) << text(sp->m_Name) << " is in no storey";
        const int room = std::stoi(text(sp->m_Name).substr(5));
        const double want = area.at({s.storey_of.at(sp.get()), room});
        EXPECT_NEAR(net_floor_area(rb, sp.get()), want, 0.005 * want) << text(sp->m_LongName);
        double body = 0;
        for (const auto& item : body_items(sp)) body += polygon_area(swept_profile(item));
        EXPECT_NEAR(body, want, 0.005 * want) << text(sp->m_LongName);
    }
}

// Everything checked of a building.ifc against the run folder it was made from; the counts, for the log.
Expected check_ifc(const fs::path& ifc, const fs::path& dir, double default_thickness = 0.1) {
    const auto rb = read_ifc(ifc);
    EXPECT_TRUE(rb->warnings.empty()) << rb->warnings.size() << " warnings, the first: " << rb->warnings.front();
    const Expected e = expected(dir);
    EXPECT_EQ(rb->count["IfcProject"], 1u);
    EXPECT_EQ(rb->count["IfcSite"], 1u);
    EXPECT_EQ(rb->count["IfcBuilding"], 1u);
    EXPECT_EQ(rb->count["IfcBuildingStorey"], e.storeys);
    EXPECT_EQ(rb->count["IfcWall"], e.walls);
    EXPECT_EQ(rb->count["IfcSpace"], e.spaces);
    EXPECT_EQ(rb->count["IfcDoor"], e.room_doors + e.door_openings);
    EXPECT_EQ(rb->count["IfcWindow"], e.windows);
    EXPECT_EQ(rb->count["IfcOpeningElement"], e.door_openings + e.windows);
    EXPECT_EQ(rb->count["IfcRelVoidsElement"], e.door_openings + e.windows);
    EXPECT_EQ(rb->count["IfcRelFillsElement"], e.door_openings + e.windows);
    EXPECT_EQ(rb->count["IfcStair"], e.stairs);
    const Structure s = structure(*rb);
    const auto storeys = json_of(dir / "storeys.json")["storeys"];
    for (const auto& st : storeys) {
        const int i = st["index"].get<int>();
        EXPECT_TRUE(s.storeys.count(i)) << "storey " << i;
        if (s.storeys.count(i)) {
            EXPECT_NEAR(s.storeys.at(i)->m_Elevation->m_value + s.offset.z(), st["floor_z"].get<double>(), 1e-6) << "storey " << i;
        }
    }
    // The spatial tree: project → site → building → storeys.
    std::map<std::string, std::string> parent_of;
    for (const auto& rel : rb->all<IfcRelAggregates>())
        for (const auto& e : rel->m_RelatedObjects)
            if (!dynamic_pointer_cast<IfcSpace>(e)) parent_of[e->className() + text(e->m_Name)] = rel->m_RelatingObject->className();
    EXPECT_EQ(parent_of["IfcSiteSite"], "IfcProject");
    EXPECT_EQ(parent_of["IfcBuildingBuilding"], "IfcSite");
    for (const auto& [i, st] : s.storeys) EXPECT_EQ(parent_of["IfcBuildingStorey" + text(st->m_Name)], "IfcBuilding") << "storey " << i;
    check_walls(*rb, s, json_of(dir / "walls.geojson"), default_thickness);
    check_spaces(*rb, s, json_of(dir / "rooms.geojson"));
    for (const auto& d : rb->all<IfcDoor>()) EXPECT_TRUE(s.storey_of.count(d.get())) << text(d->m_Name) << " is in no storey";
    if (e.walls > 0 && e.spaces > 0) {
        EXPECT_GT(rb->count["IfcRelSpaceBoundary"], 0u);
    }
    check_guids(*rb);
    check_references(ifc, *rb);
    std::printf("%s: %zu storeys, %zu walls, %zu spaces, %zu doors (%zu rooms-stage + %zu in openings), %zu windows, %zu stairs, "
                "%zu space boundaries\n",
                ifc.string().c_str(), rb->count["IfcBuildingStorey"], rb->count["IfcWall"], rb->count["IfcSpace"], rb->count["IfcDoor"],
                e.room_doors, e.door_openings, rb->count["IfcWindow"], rb->count["IfcStair"], rb->count["IfcRelSpaceBoundary"]);
    return e;
}

}  // namespace

namespace {

nlohmann::json feature(nlohmann::json geometry, nlohmann::json props) {
    return {{"type", "Feature"}, {"geometry", std::move(geometry)}, {"properties", std::move(props)}};
}

nlohmann::json collection(const nlohmann::json& features) { return {{"type", "FeatureCollection"}, {"features", features}}; }

void write(const fs::path& p, const nlohmann::json& j) { std::ofstream(p) << j.dump(1); }

// A run's files by hand, `o` added to every coordinate: two storeys; on the lower an 8 × 4 m box of walls
// (two seen from one face, one leaning) parted by a wall with a door, a window in the front; room 1 with a
// pillar, room 2 through both storeys; a door of the rooms stage in the parting wall; a stair link.
void write_handmade_run(const fs::path& dir, const Eigen::Vector3d& o) {
    fs::create_directories(dir);
    write(dir / "storeys.json", {{"storeys", {{{"index", 0}, {"floor_z", o.z()}, {"ceiling_z", o.z() + 2.6}},
                                              {{"index", 1}, {"floor_z", o.z() + 3.0}, {"ceiling_z", o.z() + 5.6}}}}});
    auto p = [&](double x, double y) { return nlohmann::json{x + o.x(), y + o.y()}; };
    struct W {
        int storey, id;
        double ax, ay, bx, by, t, lean;
    };
    const W walls[] = {{0, 1, 0, 0, 8, 0, 0.2, 0}, {0, 2, 8, 0, 8, 4, 0, 0},   {0, 3, 8, 4, 0, 4, 0.15, 0},
                       {0, 4, 0, 4, 0, 0, 0, 5},   {0, 5, 4, 0, 4, 4, 0.1, 0}, {1, 1, 0, 0, 8, 0, 0, 0}};
    nlohmann::json wf = nlohmann::json::array();
    for (const auto& w : walls)
        wf.push_back(feature({{"type", "LineString"}, {"coordinates", {p(w.ax, w.ay), p(w.bx, w.by)}}},
                             {{"id", w.id}, {"storey", w.storey}, {"length_m", std::hypot(w.bx - w.ax, w.by - w.ay)}, {"faces", w.t > 0 ? 2 : 1},
                              {"thickness_m", w.t > 0 ? nlohmann::json(w.t) : nlohmann::json(nullptr)}, {"lean_deg", w.lean}}));
    write(dir / "walls.geojson", collection(wf));
    write(dir / "openings.geojson",
          collection({feature({{"type", "LineString"}, {"coordinates", {p(4, 1.5), p(4, 2.4)}}}, {{"wall", 5}, {"storey", 0}, {"kind", "door"}}),
                      feature({{"type", "LineString"}, {"coordinates", {p(5, 0), p(6.2, 0)}}}, {{"wall", 1}, {"storey", 0}, {"kind", "window"}})}));
    write(dir / "rooms.json", {{"rooms", nlohmann::json::array()},
                               {"doors", {{{"id", 1}, {"rooms", {1, 2}}, {"centre", {4 + o.x(), 1.95 + o.y(), 1.0 + o.z()}}, {"width_m", 0.9}, {"height_m", 2.05}}}}});
    auto rect = [&](double x0, double y0, double x1, double y1, bool cw) {
        nlohmann::json r = cw ? nlohmann::json{p(x0, y0), p(x0, y1), p(x1, y1), p(x1, y0), p(x0, y0)}
                              : nlohmann::json{p(x0, y0), p(x1, y0), p(x1, y1), p(x0, y1), p(x0, y0)};
        return r;
    };
    auto mp = [](nlohmann::json polygon) { return nlohmann::json{{"type", "MultiPolygon"}, {"coordinates", {polygon}}}; };
    write(dir / "rooms.geojson", collection({feature(mp({rect(0.1, 0.1, 3.95, 3.9, false), rect(1.5, 1.5, 2, 2, true)}), {{"id", 1}, {"storey", 0}}),
                                             feature(mp({rect(4.05, 0.1, 7.9, 3.9, false)}), {{"id", 2}, {"storey", 0}}),
                                             feature(mp({rect(4.05, 0.1, 7.9, 3.9, false)}), {{"id", 2}, {"storey", 1}})}));
    const nlohmann::json foot{6 + o.x(), 1 + o.y(), o.z()}, top{6 + o.x(), 3 + o.y(), 3 + o.z()};
    write(dir / "navgraph.json", {{"nodes", {{{"id", 1}, {"storey", 0}}, {{"id", 2}, {"storey", 1}}, {{"id", 3}, {"storey", 0}}}},
                                  {"links", {{{"id", 1}, {"from", 1}, {"to", 2}, {"via", "stair"}, {"polyline", {foot, top}}, {"clearance_m", 0.5}},
                                             {{"id", 2}, {"from", 1}, {"to", 3}, {"via", ""}, {"polyline", {foot, foot}}, {"clearance_m", 0.5}}}}});
}

}  // namespace

TEST(Ifc, GlobalIdsAreTheIfcEncodingOfA128BitHash) {
    std::array<std::uint8_t, 16> zero{}, ones;
    ones.fill(0xff);
    EXPECT_EQ(outputs::ifc_guid(zero), "0000000000000000000000");
    EXPECT_EQ(outputs::ifc_guid(ones), "3$$$$$$$$$$$$$$$$$$$$$");  // the first character holds the top 2 bits
    std::array<std::uint8_t, 16> one{};
    one[15] = 1;
    EXPECT_EQ(outputs::ifc_guid(one), "0000000000000000000001");
    // Keys differing in their last character give ids differing all over (about half of the 128 bits).
    const auto a = outputs::hash128("run/storey/0"), b = outputs::hash128("run/storey/1");
    int differ = 0;
    for (std::size_t i = 0; i < 16; ++i) differ += __builtin_popcount(unsigned(a[i] ^ b[i]));
    EXPECT_GT(differ, 40);
    EXPECT_EQ(outputs::hash128("run/storey/0"), a);
}

TEST(Ifc, AHandMadeRunReadsBackAsItsFilesSay) {
    test::TempDir d;
    write_handmade_run(d / "run", Eigen::Vector3d::Zero());
    const auto in = outputs::read_bim_input(d / "run");
    const auto n = outputs::write_ifc(d / "building.ifc", in);
    EXPECT_EQ(n.walls, 6u);
    EXPECT_EQ(n.spaces, 3u);
    // Room 1 is bounded by the front, back, left and parting walls, room 2 by the front, right, back and
    // parting walls on the lower storey and by the one wall of the upper.
    EXPECT_EQ(n.boundaries, 9u);
    check_ifc(d / "building.ifc", d / "run");
    const auto rb = read_ifc(d / "building.ifc");
    for (const auto& door : rb->all<IfcDoor>())
        if (text(door->m_Name) == "Door in wall 5") {
            EXPECT_NEAR(door->m_OverallHeight->m_value, 2.05, 1e-9) << "the rooms stage's door standing in it";
        }
    EXPECT_EQ(rb->count["IfcMapConversion"], 0u);
    // The same files give the same bytes; other files other GlobalIds.
    outputs::write_ifc(d / "again" / "building.ifc", (fs::create_directories(d / "again"), in));
    EXPECT_EQ(slurp(d / "building.ifc"), slurp(d / "again" / "building.ifc"));
    auto other = in;
    other.key = "another run";
    outputs::write_ifc(d / "other.ifc", other);
    const auto ro = read_ifc(d / "other.ifc");
    EXPECT_NE(ro->all<IfcWall>()[0]->m_GlobalId->m_value, rb->all<IfcWall>()[0]->m_GlobalId->m_value);
}

TEST(Ifc, AGeoreferencedRunKeepsItsOffsetInTheMapConversion) {
    test::TempDir d;
    const Eigen::Vector3d o(512345.5, 5401234.25, 312.5);
    write_handmade_run(d / "run", o);
    outputs::write_ifc(d / "building.ifc", outputs::read_bim_input(d / "run"));
    check_ifc(d / "building.ifc", d / "run");  // walls within 1 mm of the file's world coordinates
    const auto rb = read_ifc(d / "building.ifc");
    const auto mc = rb->all<IfcMapConversion>();
    ASSERT_EQ(mc.size(), 1u);
    EXPECT_EQ(mc[0]->m_Eastings->m_value, 512300.0);
    EXPECT_EQ(mc[0]->m_Northings->m_value, 5401200.0);
    EXPECT_EQ(mc[0]->m_OrthogonalHeight->m_value, 300.0);
    for (const auto& w : rb->all<IfcWall>()) EXPECT_LT(location(w->m_ObjectPlacement).head<2>().norm(), 200.0) << "model coordinates stay small";
}

TEST(Ifc, BadRunFoldersAreOneLineNamingTheFileAndWriteNothing) {
    test::TempDir d;
    const std::string out = (d / "b.ifc").string();
    auto r = run_indoormap("export-ifc " + (d / "nowhere").string() + " --out " + out, d);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("nowhere: no such folder"), std::string::npos) << r.err;
    write_handmade_run(d / "run", Eigen::Vector3d::Zero());
    fs::remove(d / "run" / "rooms.json");
    r = run_indoormap("export-ifc " + (d / "run").string() + " --out " + out, d);
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("rooms.json: missing"), std::string::npos) << r.err;
    write_handmade_run(d / "run", Eigen::Vector3d::Zero());
    std::ofstream(d / "run" / "walls.geojson") << "{\"features\": [{\"properties\": {}}]}";
    r = run_indoormap("export-ifc " + (d / "run").string() + " --out " + out, d);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("walls.geojson: not as `indoormap run` writes it"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(d.path())) EXPECT_EQ(e.path().extension(), "") << e.path() << ": nothing but the run folder";
    write_handmade_run(d / "run", Eigen::Vector3d::Zero());
    ASSERT_EQ(run_indoormap("export-ifc " + (d / "run").string() + " --out " + out, d).code, 0);
    EXPECT_EQ(run_indoormap("export-ifc " + (d / "run").string() + " --out " + out, d).code, 2) << "exists without --overwrite";
    EXPECT_EQ(run_indoormap("export-ifc " + (d / "run").string() + " --out " + out + " --overwrite", d).code, 0);
    EXPECT_EQ(run_indoormap("export-ifc " + (d / "run").string() + " --out " + (d / "run" / "walls.geojson").string() + " --overwrite", d).code, 2);
}

namespace {

// `indoormap run` and then `export-ifc` on its folder: the same bytes, and the file as its run's files say.
Expected run_and_export(const std::string& inputs, const test::TempDir& d) {
    auto r = run_indoormap("-q run " + inputs + " --out " + (d / "run").string(), d);
    EXPECT_EQ(r.code, 0) << r.err;
    fs::create_directories(d / "export");
    r = run_indoormap("export-ifc " + (d / "run").string() + " --out " + (d / "export" / "building.ifc").string(), d);
    EXPECT_EQ(r.code, 0) << r.err;
    std::printf("%s", r.out.c_str());
    EXPECT_EQ(slurp(d / "run" / "building.ifc"), slurp(d / "export" / "building.ifc"));
    return check_ifc(d / "run" / "building.ifc", d / "run");
}

}  // namespace

TEST(Ifc, TheA1ApartmentFromRunAndFromExportIfc) {
    INDOORMAP_REQUIRE_SHARED(a1, "a1-apartment");
    test::TempDir d;
    const Expected e = run_and_export((a1 / "scan*.pcd").string(), d);
    EXPECT_EQ(e.storeys, 1u);
    EXPECT_GE(e.walls, 15u);
    EXPECT_GE(e.spaces, 5u);
}

TEST(Ifc, TheSynthHouseHasItsThreeStoreysAndStairs) {
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset house --sensor tls --seed 1 --no-render --out " + (d / "in").string(), d).code, 0);
    const Expected e = run_and_export((d / "in").string() + "/scan_*.ply", d);
    EXPECT_EQ(e.storeys, 3u);
    EXPECT_GE(e.stairs, 1u);
    EXPECT_GT(e.spaces, e.storeys);
}
