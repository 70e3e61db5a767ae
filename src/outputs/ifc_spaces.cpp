// building.ifc, step 4: one IfcSpace per room and storey — its footprint of rooms.geojson swept from the
// floor to the ceiling, Qto_SpaceBaseQuantities (floor area, height, volume) — and IfcRelSpaceBoundary to
// each wall of its storey that runs along the footprint's edge.
#include "ifc_builder.hpp"

#include <ifcpp/IFC4/include/IfcAreaMeasure.h>
#include <ifcpp/IFC4/include/IfcElementCompositionEnum.h>
#include <ifcpp/IFC4/include/IfcElementQuantity.h>
#include <ifcpp/IFC4/include/IfcInternalOrExternalEnum.h>
#include <ifcpp/IFC4/include/IfcLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcPhysicalOrVirtualEnum.h>
#include <ifcpp/IFC4/include/IfcQuantityArea.h>
#include <ifcpp/IFC4/include/IfcQuantityLength.h>
#include <ifcpp/IFC4/include/IfcQuantityVolume.h>
#include <ifcpp/IFC4/include/IfcRelDefinesByProperties.h>
#include <ifcpp/IFC4/include/IfcRelSpaceBoundary.h>
#include <ifcpp/IFC4/include/IfcSpaceTypeEnum.h>
#include <ifcpp/IFC4/include/IfcVolumeMeasure.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace indoormap::outputs::ifc {

namespace {

double area(const MultiPolygon& mp) {
    double a = 0;
    for (const auto& pg : mp) {
        a += std::abs(signed_area(pg.outer));
        for (const auto& h : pg.holes) a -= std::abs(signed_area(h));
    }
    return a;
}

double distance_to_ring(const Eigen::Vector2d& q, const Ring& r) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < r.size(); ++i) {
        const Eigen::Vector2d& a = r[i];
        const Eigen::Vector2d ab = r[(i + 1) % r.size()] - a;
        const double len2 = ab.squaredNorm();
        const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        best = std::min(best, (a + t * ab - q).norm());
    }
    return best;
}

// A wall bounds a footprint where its axis runs within half its thickness and `boundary_m` of the footprint's
// edge over at least `boundary_length_m` (sampled every 5 cm). Bounding boxes first: most pairs are far apart.
bool bounds(const Builder& B, const BimWall& w, const MultiPolygon& mp) {
    const double t = w.faces == 2 && w.thickness_m > 0 ? w.thickness_m : B.p.default_thickness_m;
    const double reach = t / 2 + B.p.boundary_m;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& pg : mp)
        for (const auto& q : pg.outer) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    const Eigen::Vector2d wlo = w.a.cwiseMin(w.b).array() - reach, whi = w.a.cwiseMax(w.b).array() + reach;
    if ((wlo.array() > hi.array()).any() || (whi.array() < lo.array()).any()) return false;
    const double length = (w.b - w.a).norm(), step = 0.05;
    const int n = std::max(1, int(length / step));
    int near = 0;
    for (int i = 0; i <= n; ++i) {
        const Eigen::Vector2d q = w.a + (w.b - w.a) * (double(i) / n);
        double d = std::numeric_limits<double>::infinity();
        for (const auto& pg : mp) {
            d = std::min(d, distance_to_ring(q, pg.outer));
            for (const auto& h : pg.holes) d = std::min(d, distance_to_ring(q, h));
        }
        near += d <= reach;
    }
    return double(near) * length / (n + 1) >= std::min(B.p.boundary_length_m, length / 2);
}

void quantities(Builder& B, const shared_ptr<IfcSpace>& space, const std::string& key, double floor_area, double height) {
    auto q = B.root<IfcElementQuantity>(key + "/Qto_SpaceBaseQuantities", "Qto_SpaceBaseQuantities");
    auto a = B.add<IfcQuantityArea>();
    a->m_Name = std::make_shared<IfcLabel>(L"NetFloorArea");
    a->m_AreaValue = std::make_shared<IfcAreaMeasure>(floor_area);
    auto h = B.add<IfcQuantityLength>();
    h->m_Name = std::make_shared<IfcLabel>(L"Height");
    h->m_LengthValue = std::make_shared<IfcLengthMeasure>(height);
    auto v = B.add<IfcQuantityVolume>();
    v->m_Name = std::make_shared<IfcLabel>(L"NetVolume");
    v->m_VolumeValue = std::make_shared<IfcVolumeMeasure>(floor_area * height);
    q->m_Quantities = {a, h, v};
    auto rel = B.root<IfcRelDefinesByProperties>(key + "/Qto_SpaceBaseQuantities/rel");
    rel->m_RelatedObjects.push_back(space);
    rel->m_RelatingPropertyDefinition = q;
}

void add_space(Builder& B, const BimSpace& s) {
    const BimStorey& st = B.in.storeys[std::size_t(s.storey)];
    const std::string key = fmt::format("space/{}/{}", s.storey, s.room);
    auto space = B.root<IfcSpace>(key, fmt::format("Room {}", s.room));
    space->m_LongName = std::make_shared<IfcLabel>(wide(fmt::format("Room {} on storey {}", s.room, s.storey)));
    space->m_CompositionType = std::make_shared<IfcElementCompositionEnum>(IfcElementCompositionEnum::ENUM_ELEMENT);
    space->m_PredefinedType = std::make_shared<IfcSpaceTypeEnum>(IfcSpaceTypeEnum::ENUM_SPACE);
    space->m_ObjectPlacement = B.placement(B.storeys[std::size_t(s.storey)].placement, B.axes(Eigen::Vector3d::Zero()));
    std::vector<shared_ptr<IfcRepresentationItem>> solids;
    for (const auto& pg : s.footprint) {
        Polygon local;
        for (const auto& q : pg.outer) local.outer.push_back(plan(B, q));
        for (const auto& h : pg.holes) {
            local.holes.emplace_back();
            for (const auto& q : h) local.holes.back().push_back(plan(B, q));
        }
        solids.push_back(B.extrusion(local, B.axes(Eigen::Vector3d::Zero()), Eigen::Vector3d::UnitZ(), st.height()));
    }
    space->m_Representation = B.shape(solids);
    quantities(B, space, key, area(s.footprint), st.height());
    B.storeys[std::size_t(s.storey)].spaces.push_back(space);
    for (const auto& w : B.in.walls) {
        if (w.storey != s.storey || !bounds(B, w, s.footprint)) continue;
        auto rel = B.root<IfcRelSpaceBoundary>(fmt::format("{}/boundary/{}", key, w.id));
        rel->m_RelatingSpace = space;
        rel->m_RelatedBuildingElement = B.walls.at({w.storey, w.id});
        rel->m_PhysicalOrVirtualBoundary = std::make_shared<IfcPhysicalOrVirtualEnum>(IfcPhysicalOrVirtualEnum::ENUM_PHYSICAL);
        rel->m_InternalOrExternalBoundary = std::make_shared<IfcInternalOrExternalEnum>(IfcInternalOrExternalEnum::ENUM_NOTDEFINED);
    }
}

}  // namespace

void add_spaces(Builder& B) {
    for (const auto& s : B.in.spaces) add_space(B, s);
}

}  // namespace indoormap::outputs::ifc
