// building.ifc: the IfcPlusPlus model under construction and the small pieces every step makes (points,
// placements, extrusions, representations, property sets), shared by the steps in src/outputs/ifc_*.cpp.
#pragma once

#include "indoormap/outputs/ifc.hpp"

#include <ifcpp/IFC4/include/IfcArbitraryClosedProfileDef.h>
#include <ifcpp/IFC4/include/IfcAxis2Placement3D.h>
#include <ifcpp/IFC4/include/IfcBuildingStorey.h>
#include <ifcpp/IFC4/include/IfcCartesianPoint.h>
#include <ifcpp/IFC4/include/IfcDirection.h>
#include <ifcpp/IFC4/include/IfcExtrudedAreaSolid.h>
#include <ifcpp/IFC4/include/IfcGeometricRepresentationSubContext.h>
#include <ifcpp/IFC4/include/IfcGloballyUniqueId.h>
#include <ifcpp/IFC4/include/IfcLabel.h>
#include <ifcpp/IFC4/include/IfcLocalPlacement.h>
#include <ifcpp/IFC4/include/IfcPolyline.h>
#include <ifcpp/IFC4/include/IfcProduct.h>
#include <ifcpp/IFC4/include/IfcProductDefinitionShape.h>
#include <ifcpp/IFC4/include/IfcShapeRepresentation.h>
#include <ifcpp/IFC4/include/IfcSpace.h>
#include <ifcpp/IFC4/include/IfcValue.h>
#include <ifcpp/IFC4/include/IfcWall.h>
#include <ifcpp/model/BuildingModel.h>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace indoormap::outputs::ifc {

std::wstring wide(const std::string& s);  ///< ASCII text as IfcPlusPlus's strings

/// A storey as built: its entity and placement, and what it contains and aggregates (related at the end).
struct StoreyNode {
    shared_ptr<IfcBuildingStorey> storey;
    shared_ptr<IfcLocalPlacement> placement;
    std::vector<shared_ptr<IfcProduct>> contains;
    std::vector<shared_ptr<IfcSpace>> spaces;
};

class Builder {
public:
    Builder(const BimInput& in, const IfcParams& params);

    const BimInput& in;
    const IfcParams& p;
    shared_ptr<BuildingModel> model = std::make_shared<BuildingModel>();
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< world = offset + model coordinates
    shared_ptr<IfcGeometricRepresentationContext> context;
    shared_ptr<IfcGeometricRepresentationSubContext> body_context, axis_context;
    std::vector<StoreyNode> storeys;
    std::map<std::pair<int, int>, shared_ptr<IfcWall>> walls;  ///< by (storey, wall id), for the space boundaries

    /// A new entity of the model (ids follow the order of creation, so the file's bytes do too).
    template <class T>
    shared_ptr<T> add() {
        auto e = std::make_shared<T>();
        model->insertEntity(e);
        return e;
    }
    /// A new rooted entity: its GlobalId hashes the run's key and `key`; its name.
    template <class T>
    shared_ptr<T> root(const std::string& key, const std::string& name = {}) {
        auto e = add<T>();
        e->m_GlobalId = std::make_shared<IfcGloballyUniqueId>(wide(guid(key)));
        if (!name.empty()) e->m_Name = std::make_shared<IfcLabel>(wide(name));
        return e;
    }
    std::string guid(const std::string& key) const;

    shared_ptr<IfcCartesianPoint> point(double x, double y, double z);
    shared_ptr<IfcCartesianPoint> point(double x, double y);
    shared_ptr<IfcDirection> direction(const Eigen::Vector3d& d);
    /// Axes at `at` with z along `z` and x along `x` (both written: no defaults left to the reader).
    shared_ptr<IfcAxis2Placement3D> axes(const Eigen::Vector3d& at, const Eigen::Vector3d& z = Eigen::Vector3d::UnitZ(),
                                         const Eigen::Vector3d& x = Eigen::Vector3d::UnitX());
    shared_ptr<IfcLocalPlacement> placement(const shared_ptr<IfcObjectPlacement>& parent, const shared_ptr<IfcAxis2Placement3D>& a);
    shared_ptr<IfcPolyline> polyline(const std::vector<Eigen::Vector2d>& pts, bool closed);
    /// A profile (outer ring and holes, in the placement's x, y) swept along `dir` (placement frame) by `depth`.
    shared_ptr<IfcExtrudedAreaSolid> extrusion(const Polygon& profile, const shared_ptr<IfcAxis2Placement3D>& at,
                                               const Eigen::Vector3d& dir, double depth);
    /// A rectangle x0..x1 × y0..y1 swept straight up (placement frame) from z0 to z1.
    shared_ptr<IfcExtrudedAreaSolid> box(double x0, double x1, double y0, double y1, double z0, double z1);
    /// Body (SweptSolid) and optionally Axis (Curve2D) representations of a product.
    shared_ptr<IfcProductDefinitionShape> shape(const std::vector<shared_ptr<IfcRepresentationItem>>& body,
                                                const shared_ptr<IfcRepresentationItem>& axis = nullptr);
    /// A property set of single values, attached to `object`.
    void properties(const shared_ptr<IfcObjectDefinition>& object, const std::string& key, const std::string& name,
                    const std::vector<std::pair<std::string, shared_ptr<IfcValue>>>& values);
};

// The steps, in the order write_ifc runs them (each in its own file).
void add_project(Builder& B);                       // ifc_project.cpp: project, units, contexts, site, building, storeys
void add_walls(Builder& B);                         // ifc_walls.cpp: walls, their openings and what fills them
void add_spaces(Builder& B);                        // ifc_spaces.cpp: spaces, quantities, boundaries to the walls
void add_room_doors(Builder& B);                    // ifc_doors_stairs.cpp: doors of the rooms stage
void add_stairs(Builder& B);                        // ifc_doors_stairs.cpp: stair flights of the navigation graph
void relate_storeys(Builder& B);                    // ifc.cpp: containment and aggregation per storey

/// Model coordinates of a world point in plan (the offset removed).
inline Eigen::Vector2d plan(const Builder& B, const Eigen::Vector2d& w) { return w - B.offset.head<2>(); }

}  // namespace indoormap::outputs::ifc
