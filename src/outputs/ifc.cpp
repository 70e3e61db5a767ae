// building.ifc: the driver (steps in src/outputs/ifc_*.cpp), the pieces every step makes, GlobalIds, and the
// STEP file written by IfcPlusPlus's WriterSTEP.
#include "ifc_builder.hpp"

#include "indoormap/io/file.hpp"

#include <ifcpp/IFC4/include/IfcArbitraryProfileDefWithVoids.h>
#include <ifcpp/IFC4/include/IfcIdentifier.h>
#include <ifcpp/IFC4/include/IfcLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcPositiveLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcProfileTypeEnum.h>
#include <ifcpp/IFC4/include/IfcPropertySet.h>
#include <ifcpp/IFC4/include/IfcPropertySingleValue.h>
#include <ifcpp/IFC4/include/IfcReal.h>
#include <ifcpp/IFC4/include/IfcRectangleProfileDef.h>
#include <ifcpp/IFC4/include/IfcAxis2Placement2D.h>
#include <ifcpp/IFC4/include/IfcRelAggregates.h>
#include <ifcpp/IFC4/include/IfcRelContainedInSpatialStructure.h>
#include <ifcpp/IFC4/include/IfcRelDefinesByProperties.h>
#include <ifcpp/writer/WriterSTEP.h>

#include <fmt/format.h>

#include <sstream>

#ifndef INDOORMAP_VERSION
#define INDOORMAP_VERSION "unknown"
#endif

namespace indoormap::outputs {

namespace {

std::uint64_t fmix64(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ull;
    return k ^ (k >> 33);
}

}  // namespace

std::array<std::uint8_t, 16> hash128(const std::string& text) {
    using u128 = unsigned __int128;
    const u128 prime = (u128(1) << 88) + 0x13B;
    u128 h = (u128(0x6c62272e07bb0142ull) << 64) | 0x62b821756295c58dull;
    for (const unsigned char c : text) {
        h ^= c;
        h *= prime;
    }
    // FNV's last bytes reach the high bits only through the multiplication: keys that differ at their end
    // would give ids that differ in a few characters. MurmurHash3's finalisation spreads every bit over both
    // halves.
    std::uint64_t h1 = std::uint64_t(h >> 64), h2 = std::uint64_t(h);
    h1 += h2;
    h2 += h1;
    h1 = fmix64(h1);
    h2 = fmix64(h2);
    h1 += h2;
    h2 += h1;
    std::array<std::uint8_t, 16> out{};
    for (int i = 7; i >= 0; --i, h1 >>= 8, h2 >>= 8) {
        out[std::size_t(i)] = std::uint8_t(h1 & 0xff);
        out[std::size_t(i) + 8] = std::uint8_t(h2 & 0xff);
    }
    return out;
}

std::string ifc_guid(const std::array<std::uint8_t, 16>& bits) {
    static const char* const kAlphabet = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_$";
    unsigned __int128 v = 0;
    for (const auto b : bits) v = (v << 8) | b;
    std::string s(22, '0');
    for (int i = 21; i >= 0; --i, v >>= 6) s[std::size_t(i)] = kAlphabet[unsigned(v & 63)];
    return s;
}

namespace ifc {

std::wstring wide(const std::string& s) { return {s.begin(), s.end()}; }

Builder::Builder(const BimInput& input, const IfcParams& params) : in(input), p(params) {}

std::string Builder::guid(const std::string& key) const { return ifc_guid(hash128(in.key + "/" + key)); }

shared_ptr<IfcCartesianPoint> Builder::point(double x, double y, double z) {
    auto e = add<IfcCartesianPoint>();
    for (double v : {x, y, z}) e->m_Coordinates.push_back(std::make_shared<IfcLengthMeasure>(v));
    return e;
}

shared_ptr<IfcCartesianPoint> Builder::point(double x, double y) {
    auto e = add<IfcCartesianPoint>();
    for (double v : {x, y}) e->m_Coordinates.push_back(std::make_shared<IfcLengthMeasure>(v));
    return e;
}

shared_ptr<IfcDirection> Builder::direction(const Eigen::Vector3d& d) {
    auto e = add<IfcDirection>();
    for (int i = 0; i < 3; ++i) e->m_DirectionRatios.push_back(std::make_shared<IfcReal>(d[i]));
    return e;
}

shared_ptr<IfcAxis2Placement3D> Builder::axes(const Eigen::Vector3d& at, const Eigen::Vector3d& z, const Eigen::Vector3d& x) {
    auto e = add<IfcAxis2Placement3D>();
    e->m_Location = point(at.x(), at.y(), at.z());
    e->m_Axis = direction(z);
    e->m_RefDirection = direction(x);
    return e;
}

shared_ptr<IfcLocalPlacement> Builder::placement(const shared_ptr<IfcObjectPlacement>& parent, const shared_ptr<IfcAxis2Placement3D>& a) {
    auto e = add<IfcLocalPlacement>();
    e->m_PlacementRelTo = parent;
    e->m_RelativePlacement = a;
    return e;
}

shared_ptr<IfcPolyline> Builder::polyline(const std::vector<Eigen::Vector2d>& pts, bool closed) {
    auto e = add<IfcPolyline>();
    for (const auto& q : pts) e->m_Points.push_back(point(q.x(), q.y()));
    if (closed && !pts.empty()) e->m_Points.push_back(e->m_Points.front());  // a closed polyline repeats its first point
    return e;
}

shared_ptr<IfcExtrudedAreaSolid> Builder::extrusion(const Polygon& profile, const shared_ptr<IfcAxis2Placement3D>& at,
                                                    const Eigen::Vector3d& dir, double depth) {
    shared_ptr<IfcArbitraryClosedProfileDef> area;
    if (profile.holes.empty()) {
        area = add<IfcArbitraryClosedProfileDef>();
    } else {
        auto with_voids = add<IfcArbitraryProfileDefWithVoids>();
        for (const auto& h : profile.holes) with_voids->m_InnerCurves.push_back(polyline(h, true));
        area = with_voids;
    }
    area->m_ProfileType = std::make_shared<IfcProfileTypeEnum>(IfcProfileTypeEnum::ENUM_AREA);
    area->m_OuterCurve = polyline(profile.outer, true);
    auto e = add<IfcExtrudedAreaSolid>();
    e->m_SweptArea = area;
    e->m_Position = at;
    e->m_ExtrudedDirection = direction(dir);
    e->m_Depth = std::make_shared<IfcPositiveLengthMeasure>(depth);
    return e;
}

shared_ptr<IfcExtrudedAreaSolid> Builder::box(double x0, double x1, double y0, double y1, double z0, double z1) {
    auto rect = add<IfcRectangleProfileDef>();
    rect->m_ProfileType = std::make_shared<IfcProfileTypeEnum>(IfcProfileTypeEnum::ENUM_AREA);
    auto centre = add<IfcAxis2Placement2D>();
    centre->m_Location = point((x0 + x1) / 2, (y0 + y1) / 2);
    rect->m_Position = centre;
    rect->m_XDim = std::make_shared<IfcPositiveLengthMeasure>(x1 - x0);
    rect->m_YDim = std::make_shared<IfcPositiveLengthMeasure>(y1 - y0);
    auto e = add<IfcExtrudedAreaSolid>();
    e->m_SweptArea = rect;
    e->m_Position = axes({0, 0, z0});
    e->m_ExtrudedDirection = direction(Eigen::Vector3d::UnitZ());
    e->m_Depth = std::make_shared<IfcPositiveLengthMeasure>(z1 - z0);
    return e;
}

shared_ptr<IfcProductDefinitionShape> Builder::shape(const std::vector<shared_ptr<IfcRepresentationItem>>& body,
                                                     const shared_ptr<IfcRepresentationItem>& axis) {
    auto e = add<IfcProductDefinitionShape>();
    if (axis) {
        auto r = add<IfcShapeRepresentation>();
        r->m_ContextOfItems = axis_context;
        r->m_RepresentationIdentifier = std::make_shared<IfcLabel>(L"Axis");
        r->m_RepresentationType = std::make_shared<IfcLabel>(L"Curve2D");
        r->m_Items.push_back(axis);
        e->m_Representations.push_back(r);
    }
    auto r = add<IfcShapeRepresentation>();
    r->m_ContextOfItems = body_context;
    r->m_RepresentationIdentifier = std::make_shared<IfcLabel>(L"Body");
    r->m_RepresentationType = std::make_shared<IfcLabel>(L"SweptSolid");
    r->m_Items = body;
    e->m_Representations.push_back(r);
    return e;
}

void Builder::properties(const shared_ptr<IfcObjectDefinition>& object, const std::string& key, const std::string& name,
                         const std::vector<std::pair<std::string, shared_ptr<IfcValue>>>& values) {
    auto set = root<IfcPropertySet>(key + "/" + name, name);
    for (const auto& [n, v] : values) {
        auto prop = add<IfcPropertySingleValue>();
        prop->m_Name = std::make_shared<IfcIdentifier>(wide(n));
        prop->m_NominalValue = v;
        set->m_HasProperties.push_back(prop);
    }
    auto rel = root<IfcRelDefinesByProperties>(key + "/" + name + "/rel");
    rel->m_RelatedObjects.push_back(object);
    rel->m_RelatingPropertyDefinition = set;
}

void relate_storeys(Builder& B) {
    for (std::size_t i = 0; i < B.storeys.size(); ++i) {
        auto& s = B.storeys[i];
        if (!s.contains.empty()) {
            auto rel = B.root<IfcRelContainedInSpatialStructure>(fmt::format("storey/{}/contains", i));
            rel->m_RelatingStructure = s.storey;
            rel->m_RelatedElements = s.contains;
        }
        if (!s.spaces.empty()) {
            auto rel = B.root<IfcRelAggregates>(fmt::format("storey/{}/spaces", i));
            rel->m_RelatingObject = s.storey;
            rel->m_RelatedObjects.assign(s.spaces.begin(), s.spaces.end());
        }
    }
}

}  // namespace ifc

IfcCounts write_ifc(const std::filesystem::path& path, const BimInput& in, const IfcParams& params) {
    ifc::Builder B(in, params);
    ifc::add_project(B);
    ifc::add_walls(B);
    ifc::add_spaces(B);
    ifc::add_room_doors(B);
    ifc::add_stairs(B);
    ifc::relate_storeys(B);
    // The header's time stamp is fixed: the same run gives the same bytes. The file's name in it is kept to
    // printable ASCII without quotes (STEP strings escape the rest, which no reader needs here).
    std::string name = path.filename().string();
    for (char& c : name)
        if (c < 0x20 || c > 0x7e || c == '\'' || c == '\\') c = '_';
    B.model->setFileHeader(ifc::wide(fmt::format("HEADER;\nFILE_DESCRIPTION(('ViewDefinition [DesignTransferView]'),'2;1');\n"
                                                 "FILE_NAME('{}','1970-01-01T00:00:00',(''),(''),'IfcPlusPlus','indoormap {}','');\n"
                                                 "FILE_SCHEMA(('IFC4'));\nENDSEC;\n",
                                                 name, INDOORMAP_VERSION)));
    std::stringstream out;
    WriterSTEP writer;
    writer.writeModelToStream(out, B.model);
    // The one thing written by hand: IfcSIUnit's Dimensions is derived in IFC4 (STEP's '*'), which WriterSTEP
    // writes as unset ('$').
    std::string text = out.str();
    for (std::size_t at = text.find("IFCSIUNIT($,"); at != std::string::npos; at = text.find("IFCSIUNIT($,", at)) text[at + 10] = '*';
    io::write_text_file(path, text);
    IfcCounts n;
    for (const auto& [id, e] : B.model->getMapIfcEntities()) {
        const std::string c = e->className();
        n.storeys += c == "IfcBuildingStorey";
        n.walls += c == "IfcWall";
        n.openings += c == "IfcOpeningElement";
        n.doors += c == "IfcDoor";
        n.windows += c == "IfcWindow";
        n.spaces += c == "IfcSpace";
        n.boundaries += c == "IfcRelSpaceBoundary";
        n.stairs += c == "IfcStair";
    }
    return n;
}

}  // namespace indoormap::outputs
