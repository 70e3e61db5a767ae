// building.ifc, step 2: IfcProject (SI units, the Model context with its Axis and Body sub-contexts, the
// georeferenced offset as IfcMapConversion), IfcSite, IfcBuilding and one IfcBuildingStorey per storey.
#include "ifc_builder.hpp"

#include "indoormap/core/point_cloud.hpp"

#include <ifcpp/IFC4/include/IfcBuilding.h>
#include <ifcpp/IFC4/include/IfcDimensionCount.h>
#include <ifcpp/IFC4/include/IfcElementCompositionEnum.h>
#include <ifcpp/IFC4/include/IfcGeometricProjectionEnum.h>
#include <ifcpp/IFC4/include/IfcLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcMapConversion.h>
#include <ifcpp/IFC4/include/IfcProject.h>
#include <ifcpp/IFC4/include/IfcProjectedCRS.h>
#include <ifcpp/IFC4/include/IfcReal.h>
#include <ifcpp/IFC4/include/IfcRelAggregates.h>
#include <ifcpp/IFC4/include/IfcSIUnit.h>
#include <ifcpp/IFC4/include/IfcSIUnitName.h>
#include <ifcpp/IFC4/include/IfcSite.h>
#include <ifcpp/IFC4/include/IfcText.h>
#include <ifcpp/IFC4/include/IfcUnitAssignment.h>
#include <ifcpp/IFC4/include/IfcUnitEnum.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace indoormap::outputs::ifc {

namespace {

// The offset of a georeferenced run: the input's coordinates rounded as a reader rounds a cloud's origin
// (each coordinate beyond 100 m to 100 m), taken at the plan's lower-left corner and the lowest floor, so the
// model's coordinates stay small and a local run's are its own.
Eigen::Vector3d georeferenced_offset(const BimInput& in) {
    double x = std::numeric_limits<double>::infinity(), y = x;
    auto see = [&](const Eigen::Vector2d& q) {
        x = std::min(x, q.x());
        y = std::min(y, q.y());
    };
    for (const auto& w : in.walls) see(w.a), see(w.b);
    for (const auto& s : in.spaces)
        for (const auto& pg : s.footprint)
            for (const auto& q : pg.outer) see(q);
    if (!std::isfinite(x)) x = y = 0;
    return local_origin_for({x, y, in.storeys.front().floor_z});
}

shared_ptr<IfcUnitAssignment> units(Builder& B) {
    auto ua = B.add<IfcUnitAssignment>();
    const std::pair<IfcUnitEnum::IfcUnitEnumEnum, IfcSIUnitName::IfcSIUnitNameEnum> si[] = {
        {IfcUnitEnum::ENUM_LENGTHUNIT, IfcSIUnitName::ENUM_METRE},
        {IfcUnitEnum::ENUM_AREAUNIT, IfcSIUnitName::ENUM_SQUARE_METRE},
        {IfcUnitEnum::ENUM_VOLUMEUNIT, IfcSIUnitName::ENUM_CUBIC_METRE},
        {IfcUnitEnum::ENUM_PLANEANGLEUNIT, IfcSIUnitName::ENUM_RADIAN}};
    for (const auto& [type, name] : si) {
        auto u = B.add<IfcSIUnit>();
        u->m_UnitType = std::make_shared<IfcUnitEnum>(type);
        u->m_Name = std::make_shared<IfcSIUnitName>(name);
        ua->m_Units.push_back(u);
    }
    return ua;
}

void contexts(Builder& B) {
    B.context = B.add<IfcGeometricRepresentationContext>();
    B.context->m_ContextType = std::make_shared<IfcLabel>(L"Model");
    B.context->m_CoordinateSpaceDimension = std::make_shared<IfcDimensionCount>(3);
    B.context->m_Precision = std::make_shared<IfcReal>(1e-5);
    B.context->m_WorldCoordinateSystem = B.axes(Eigen::Vector3d::Zero());
    auto sub = [&](const wchar_t* id, IfcGeometricProjectionEnum::IfcGeometricProjectionEnumEnum view) {
        auto c = B.add<IfcGeometricRepresentationSubContext>();
        c->m_ContextIdentifier = std::make_shared<IfcLabel>(id);
        c->m_ContextType = std::make_shared<IfcLabel>(L"Model");
        c->m_ParentContext = B.context;
        c->m_TargetView = std::make_shared<IfcGeometricProjectionEnum>(view);
        return c;
    };
    B.axis_context = sub(L"Axis", IfcGeometricProjectionEnum::ENUM_GRAPH_VIEW);
    B.body_context = sub(L"Body", IfcGeometricProjectionEnum::ENUM_MODEL_VIEW);
}

// Model coordinates are the world's less the offset: the offset is the map conversion's eastings, northings
// and height. The run's files name no coordinate reference system, so the target CRS is named as unknown.
void map_conversion(Builder& B) {
    if (B.offset.isZero()) return;
    auto crs = B.add<IfcProjectedCRS>();
    crs->m_Name = std::make_shared<IfcLabel>(L"unknown");
    crs->m_Description = std::make_shared<IfcText>(L"the frame of the input point clouds");
    auto mc = B.add<IfcMapConversion>();
    mc->m_SourceCRS = B.context;
    mc->m_TargetCRS = crs;
    mc->m_Eastings = std::make_shared<IfcLengthMeasure>(B.offset.x());
    mc->m_Northings = std::make_shared<IfcLengthMeasure>(B.offset.y());
    mc->m_OrthogonalHeight = std::make_shared<IfcLengthMeasure>(B.offset.z());
    mc->m_XAxisAbscissa = std::make_shared<IfcReal>(1.0);
    mc->m_XAxisOrdinate = std::make_shared<IfcReal>(0.0);
    mc->m_Scale = std::make_shared<IfcReal>(1.0);
}

template <class T>
void aggregate(Builder& B, const std::string& key, const shared_ptr<IfcObjectDefinition>& whole, const std::vector<shared_ptr<T>>& parts) {
    auto rel = B.root<IfcRelAggregates>(key);
    rel->m_RelatingObject = whole;
    rel->m_RelatedObjects.assign(parts.begin(), parts.end());
}

}  // namespace

void add_project(Builder& B) {
    B.offset = georeferenced_offset(B.in);
    auto project = B.root<IfcProject>("project", "indoormap");
    project->m_LongName = std::make_shared<IfcLabel>(L"Building from indoor point clouds");
    project->m_UnitsInContext = units(B);
    contexts(B);
    project->m_RepresentationContexts.push_back(B.context);
    B.model->setIfcProject(project);
    map_conversion(B);

    auto site = B.root<IfcSite>("site", "Site");
    site->m_CompositionType = std::make_shared<IfcElementCompositionEnum>(IfcElementCompositionEnum::ENUM_ELEMENT);
    site->m_ObjectPlacement = B.placement(nullptr, B.axes(Eigen::Vector3d::Zero()));
    auto building = B.root<IfcBuilding>("building", "Building");
    building->m_CompositionType = std::make_shared<IfcElementCompositionEnum>(IfcElementCompositionEnum::ENUM_ELEMENT);
    building->m_ObjectPlacement = B.placement(site->m_ObjectPlacement, B.axes(Eigen::Vector3d::Zero()));
    aggregate(B, "project/site", project, std::vector<shared_ptr<IfcSite>>{site});
    aggregate(B, "site/building", site, std::vector<shared_ptr<IfcBuilding>>{building});

    std::vector<shared_ptr<IfcBuildingStorey>> storeys;
    for (const auto& s : B.in.storeys) {
        const double elevation = s.floor_z - B.offset.z();
        StoreyNode node;
        node.storey = B.root<IfcBuildingStorey>(fmt::format("storey/{}", s.index), fmt::format("Storey {}", s.index));
        node.storey->m_CompositionType = std::make_shared<IfcElementCompositionEnum>(IfcElementCompositionEnum::ENUM_ELEMENT);
        node.storey->m_Elevation = std::make_shared<IfcLengthMeasure>(elevation);
        node.placement = B.placement(building->m_ObjectPlacement, B.axes({0, 0, elevation}));
        node.storey->m_ObjectPlacement = node.placement;
        storeys.push_back(node.storey);
        B.storeys.push_back(std::move(node));
    }
    aggregate(B, "building/storeys", building, storeys);
}

}  // namespace indoormap::outputs::ifc
