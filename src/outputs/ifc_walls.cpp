// building.ifc, step 3: one IfcWall per wall of the walls stage — its axis (Axis, Curve2D) and a rectangle of
// its thickness swept from the floor to the ceiling along its lean (Body, SweptSolid) — and per opening an
// IfcOpeningElement voiding it (IfcRelVoidsElement), filled (IfcRelFillsElement) by an IfcDoor or IfcWindow.
#include "ifc_builder.hpp"

#include <ifcpp/IFC4/include/IfcDoor.h>
#include <ifcpp/IFC4/include/IfcDoorTypeEnum.h>
#include <ifcpp/IFC4/include/IfcIdentifier.h>
#include <ifcpp/IFC4/include/IfcInteger.h>
#include <ifcpp/IFC4/include/IfcOpeningElement.h>
#include <ifcpp/IFC4/include/IfcOpeningElementTypeEnum.h>
#include <ifcpp/IFC4/include/IfcPositiveLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcReal.h>
#include <ifcpp/IFC4/include/IfcRelFillsElement.h>
#include <ifcpp/IFC4/include/IfcRelVoidsElement.h>
#include <ifcpp/IFC4/include/IfcText.h>
#include <ifcpp/IFC4/include/IfcWallTypeEnum.h>
#include <ifcpp/IFC4/include/IfcWindow.h>
#include <ifcpp/IFC4/include/IfcWindowTypeEnum.h>

#include <fmt/format.h>

#include <cmath>

namespace indoormap::outputs::ifc {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// The bottom and top of an opening above the floor [m]: a door from the floor (to the height of a door of the
// rooms stage standing in it, else the default), a window from the default sill to the default head; both
// below the ceiling. `source` says which.
struct OpeningHeights {
    double z0 = 0, z1 = 0;
    std::string source;
};

OpeningHeights opening_heights(const Builder& B, const BimWall& w, const BimOpening& o, double height) {
    OpeningHeights h;
    const double top = height - 0.05;
    if (!o.door) {
        h.z1 = std::min(B.p.window_head_m, top);
        h.z0 = std::min(B.p.window_sill_m, h.z1 / 2);
        h.source = "default sill and head (the walls stage measures the width of an opening only)";
        return h;
    }
    h.z1 = std::min(B.p.door_height_m, top);
    h.source = "default door height (the walls stage measures the width of an opening only)";
    const Eigen::Vector2d d = (w.b - w.a).normalized();
    for (const auto& door : B.in.doors) {
        const Eigen::Vector2d q = door.centre.head<2>() - w.a;
        const double s = q.dot(d), off = std::abs(q.x() * d.y() - q.y() * d.x());
        const double floor_z = B.in.storeys[std::size_t(w.storey)].floor_z;
        const bool on_storey = door.centre.z() > floor_z && door.centre.z() < floor_z + height;
        if (on_storey && s >= o.s0 && s <= o.s1 && off < 0.3 && door.height_m > 0.5) {
            h.z1 = std::min(door.height_m, top);
            h.source = fmt::format("height of door {} of the rooms stage, standing in it", door.id);
            break;
        }
    }
    return h;
}

void add_opening(Builder& B, const BimWall& w, const BimOpening& o, int k, const shared_ptr<IfcWall>& wall, double thickness) {
    const BimStorey& st = B.in.storeys[std::size_t(w.storey)];
    const OpeningHeights h = opening_heights(B, w, o, st.height());
    const double width = o.s1 - o.s0;
    const std::string key = fmt::format("wall/{}/{}/opening/{}", w.storey, w.id, k);
    // Deeper than the wall by 5 cm on each side, and by the lean over its height.
    const double half = thickness / 2 + 0.05 + h.z1 * std::abs(std::tan(w.lean_deg * kDegToRad));
    auto op = B.root<IfcOpeningElement>(key, fmt::format("Opening {} of wall {}", k, w.id));
    op->m_PredefinedType = std::make_shared<IfcOpeningElementTypeEnum>(IfcOpeningElementTypeEnum::ENUM_OPENING);
    op->m_ObjectPlacement = B.placement(wall->m_ObjectPlacement, B.axes({o.s0, 0, 0}));
    op->m_Representation = B.shape({B.box(0, width, -half, half, h.z0, h.z1)});
    auto voids = B.root<IfcRelVoidsElement>(key + "/voids");
    voids->m_RelatingBuildingElement = wall;
    voids->m_RelatedOpeningElement = op;

    shared_ptr<IfcElement> fill;
    const auto body = B.shape({B.box(0, width, -B.p.leaf_m / 2, B.p.leaf_m / 2, h.z0, h.z1)});
    const auto at = B.placement(op->m_ObjectPlacement, B.axes(Eigen::Vector3d::Zero()));
    if (o.door) {
        auto door = B.root<IfcDoor>(key + "/door", fmt::format("Door in wall {}", w.id));
        door->m_OverallWidth = std::make_shared<IfcPositiveLengthMeasure>(width);
        door->m_OverallHeight = std::make_shared<IfcPositiveLengthMeasure>(h.z1 - h.z0);
        door->m_PredefinedType = std::make_shared<IfcDoorTypeEnum>(IfcDoorTypeEnum::ENUM_DOOR);
        fill = door;
    } else {
        auto window = B.root<IfcWindow>(key + "/window", fmt::format("Window in wall {}", w.id));
        window->m_OverallWidth = std::make_shared<IfcPositiveLengthMeasure>(width);
        window->m_OverallHeight = std::make_shared<IfcPositiveLengthMeasure>(h.z1 - h.z0);
        window->m_PredefinedType = std::make_shared<IfcWindowTypeEnum>(IfcWindowTypeEnum::ENUM_WINDOW);
        fill = window;
    }
    fill->m_ObjectPlacement = at;
    fill->m_Representation = body;
    B.properties(fill, key, "Indoormap_Opening", {{"HeightSource", std::make_shared<IfcText>(wide(h.source))}});
    auto fills = B.root<IfcRelFillsElement>(key + "/fills");
    fills->m_RelatingOpeningElement = op;
    fills->m_RelatedBuildingElement = fill;
    B.storeys[std::size_t(w.storey)].contains.push_back(fill);
}

shared_ptr<IfcWall> add_wall(Builder& B, const BimWall& w) {
    const BimStorey& st = B.in.storeys[std::size_t(w.storey)];
    const double length = (w.b - w.a).norm(), height = st.height();
    const Eigen::Vector2d d = length > 0 ? Eigen::Vector2d((w.b - w.a) / length) : Eigen::Vector2d::UnitX();
    const bool measured = w.faces == 2 && w.thickness_m > 0;
    const double t = measured ? w.thickness_m : B.p.default_thickness_m;
    const std::string key = fmt::format("wall/{}/{}", w.storey, w.id);
    auto wall = B.root<IfcWall>(key, fmt::format("Wall {}", w.id));
    wall->m_Tag = std::make_shared<IfcIdentifier>(wide(std::to_string(w.id)));
    wall->m_PredefinedType = std::make_shared<IfcWallTypeEnum>(IfcWallTypeEnum::ENUM_STANDARD);
    const Eigen::Vector2d a = plan(B, w.a);
    wall->m_ObjectPlacement = B.placement(B.storeys[std::size_t(w.storey)].placement, B.axes({a.x(), a.y(), 0}, Eigen::Vector3d::UnitZ(), {d.x(), d.y(), 0}));
    // In the wall's frame x runs along the axis and y to its left; a lean tilts the sweep towards +y.
    const double lean = w.lean_deg * kDegToRad;
    Polygon rect;
    rect.outer = {{0, -t / 2}, {length, -t / 2}, {length, t / 2}, {0, t / 2}};
    auto body = B.extrusion(rect, B.axes(Eigen::Vector3d::Zero()), {0, std::sin(lean), std::cos(lean)}, height / std::cos(lean));
    wall->m_Representation = B.shape({body}, B.polyline({{0, 0}, {length, 0}}, false));
    B.properties(wall, key, "Indoormap_Wall",
                 {{"Faces", std::make_shared<IfcInteger>(w.faces)},
                  {"Thickness", std::make_shared<IfcPositiveLengthMeasure>(t)},
                  {"ThicknessSource", std::make_shared<IfcText>(measured ? L"measured between its two faces"
                                                                         : wide(fmt::format("default {} m: one face seen", t)))},
                  {"LeanDegrees", std::make_shared<IfcReal>(w.lean_deg)}});
    B.storeys[std::size_t(w.storey)].contains.push_back(wall);
    B.walls[{w.storey, w.id}] = wall;
    int k = 0;
    for (const auto& o : B.in.openings)
        if (o.wall == w.id && o.storey == w.storey) add_opening(B, w, o, ++k, wall, t);
    return wall;
}

}  // namespace

void add_walls(Builder& B) {
    for (const auto& w : B.in.walls) add_wall(B, w);
}

}  // namespace indoormap::outputs::ifc
