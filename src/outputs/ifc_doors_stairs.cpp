// building.ifc, step 5: the doors of the rooms stage (narrow passages between two rooms) as IfcDoor, and an
// IfcStair per stair link of the navigation graph: a flight per climbing piece of the link's polyline, as wide
// as the link's clearance allows, with steps of about the nominal riser.
#include "ifc_builder.hpp"

#include <ifcpp/IFC4/include/IfcCountMeasure.h>
#include <ifcpp/IFC4/include/IfcDoor.h>
#include <ifcpp/IFC4/include/IfcDoorTypeEnum.h>
#include <ifcpp/IFC4/include/IfcInteger.h>
#include <ifcpp/IFC4/include/IfcPositiveLengthMeasure.h>
#include <ifcpp/IFC4/include/IfcStair.h>
#include <ifcpp/IFC4/include/IfcStairTypeEnum.h>
#include <ifcpp/IFC4/include/IfcText.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace indoormap::outputs::ifc {

namespace {

// The storey a point stands on: the highest whose floor lies below it (the lowest when none does).
int storey_below(const BimInput& in, double z) {
    int s = 0;
    for (const auto& st : in.storeys)
        if (st.floor_z <= z + 0.05) s = st.index;
    return s;
}

// The direction of the wall of `storey` nearest to `q` within 0.5 m (a door stands in its wall's line);
// x when there is none.
Eigen::Vector2d door_direction(const BimInput& in, int storey, const Eigen::Vector2d& q) {
    double best = 0.5;
    Eigen::Vector2d dir = Eigen::Vector2d::UnitX();
    for (const auto& w : in.walls) {
        const Eigen::Vector2d ab = w.b - w.a;
        if (w.storey != storey || ab.squaredNorm() == 0) continue;
        const double t = std::clamp((q - w.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const double d = (w.a + t * ab - q).norm();
        if (d < best) best = d, dir = ab.normalized();
    }
    return dir;
}

void add_room_door(Builder& B, const BimDoor& d) {
    const int s = storey_below(B.in, d.centre.z() - d.height_m / 2);
    const BimStorey& st = B.in.storeys[std::size_t(s)];
    const double height = std::min(d.height_m > 0 ? d.height_m : B.p.door_height_m, st.height() - 0.05);
    const Eigen::Vector2d dir = door_direction(B.in, s, d.centre.head<2>());
    const Eigen::Vector2d start = plan(B, d.centre.head<2>()) - dir * d.width_m / 2;
    const std::string key = fmt::format("door/{}", d.id);
    auto door = B.root<IfcDoor>(key, fmt::format("Door {}", d.id));
    door->m_Description = std::make_shared<IfcText>(wide(fmt::format("between rooms {} and {}", d.room_a, d.room_b)));
    door->m_OverallWidth = std::make_shared<IfcPositiveLengthMeasure>(d.width_m);
    door->m_OverallHeight = std::make_shared<IfcPositiveLengthMeasure>(height);
    door->m_PredefinedType = std::make_shared<IfcDoorTypeEnum>(IfcDoorTypeEnum::ENUM_DOOR);
    door->m_ObjectPlacement = B.placement(B.storeys[std::size_t(s)].placement,
                                          B.axes({start.x(), start.y(), 0}, Eigen::Vector3d::UnitZ(), {dir.x(), dir.y(), 0}));
    door->m_Representation = B.shape({B.box(0, d.width_m, -B.p.leaf_m / 2, B.p.leaf_m / 2, 0, height)});
    B.properties(door, key, "Indoormap_Door",
                 {{"RoomA", std::make_shared<IfcInteger>(d.room_a)},
                  {"RoomB", std::make_shared<IfcInteger>(d.room_b)},
                  {"Source", std::make_shared<IfcText>(L"rooms stage: a narrow passage between two rooms")}});
    B.storeys[std::size_t(s)].contains.push_back(door);
}

// The side view of a flight of `n` steps, `going` deep and `riser` high: treads and risers above, the
// soffit a riser below the nosings.
Polygon flight_profile(int n, double going, double riser) {
    Polygon p;
    p.outer.push_back({0, 0});
    for (int i = 1; i <= n; ++i) {
        p.outer.push_back({(i - 1) * going, i * riser});
        p.outer.push_back({i * going, i * riser});
    }
    p.outer.push_back({n * going, (n - 1) * riser});
    if (n > 1) p.outer.push_back({going, 0});
    std::reverse(p.outer.begin(), p.outer.end());  // counter-clockwise
    return p;
}

// One flight per climbing piece of the link's polyline (a switchback stair's polyline turns on its landing):
// its steps of about the nominal riser, swept across the piece, centred on it. Returns the risers and the
// going it covers.
std::pair<int, double> add_flight(Builder& B, const BimStair& s, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                  std::vector<shared_ptr<IfcRepresentationItem>>& solids) {
    const BimStorey& st = B.in.storeys[std::size_t(s.storey)];
    const double rise = to.z() - from.z();
    const int n = std::max(1, int(std::lround(rise / B.p.riser_m)));
    Eigen::Vector2d dir = (to - from).head<2>();
    double run = dir.norm();
    if (run < 0.05) dir = Eigen::Vector2d::UnitX(), run = 0.25 * n;  // a piece straight up: a nominal going
    dir.normalize();
    const double width = std::max(s.width_m, B.p.min_stair_width_m);
    // The profile's x runs up the flight and its y up; it is swept across the flight.
    const Eigen::Vector3d across(dir.y(), -dir.x(), 0);
    const Eigen::Vector2d foot = plan(B, from.head<2>());
    const Eigen::Vector3d at = Eigen::Vector3d(foot.x(), foot.y(), from.z() - st.floor_z) - across * width / 2;
    solids.push_back(B.extrusion(flight_profile(n, run / n, rise / n), B.axes(at, across, {dir.x(), dir.y(), 0}), Eigen::Vector3d::UnitZ(), width));
    return {n, run};
}

void add_stair(Builder& B, const BimStair& s) {
    const std::string key = fmt::format("stair/{}", s.link);
    auto stair = B.root<IfcStair>(key, fmt::format("Stair {}", s.link));
    stair->m_PredefinedType = std::make_shared<IfcStairTypeEnum>(IfcStairTypeEnum::ENUM_STRAIGHT_RUN_STAIR);
    stair->m_ObjectPlacement = B.placement(B.storeys[std::size_t(s.storey)].placement, B.axes(Eigen::Vector3d::Zero()));
    std::vector<shared_ptr<IfcRepresentationItem>> solids;
    int risers = 0;
    double going = 0;
    for (std::size_t i = 0; i + 1 < s.polyline.size(); ++i)
        if (s.polyline[i + 1].z() - s.polyline[i].z() >= 0.05) {
            const auto [n, run] = add_flight(B, s, s.polyline[i], s.polyline[i + 1], solids);
            risers += n, going += run;
        }
    if (solids.empty()) {  // a link with no climb to speak of: one riser from its foot to its top
        const auto [n, run] = add_flight(B, s, s.polyline.front(), s.polyline.back() + Eigen::Vector3d(0, 0, 0.05), solids);
        risers += n, going += run;
    }
    if (solids.size() > 1) stair->m_PredefinedType = std::make_shared<IfcStairTypeEnum>(IfcStairTypeEnum::ENUM_NOTDEFINED);
    stair->m_Representation = B.shape(solids);
    const double rise = s.polyline.back().z() - s.polyline.front().z();
    B.properties(stair, key, "Pset_StairCommon",
                 {{"NumberOfRiser", std::make_shared<IfcCountMeasure>(risers)},
                  {"NumberOfTreads", std::make_shared<IfcCountMeasure>(risers)},
                  {"RiserHeight", std::make_shared<IfcPositiveLengthMeasure>(std::max(rise, 0.05) / risers)},
                  {"TreadLength", std::make_shared<IfcPositiveLengthMeasure>(going / risers)}});
    B.properties(stair, key, "Indoormap_Stair",
                 {{"NavigationLink", std::make_shared<IfcInteger>(s.link)},
                  {"Source", std::make_shared<IfcText>(L"stair link of the navigation graph: a flight per climbing piece of its polyline, "
                                                       L"width from its clearance, steps of about the nominal riser")}});
    B.storeys[std::size_t(s.storey)].contains.push_back(stair);
}

}  // namespace

void add_room_doors(Builder& B) {
    for (const auto& d : B.in.doors) add_room_door(B, d);
}

void add_stairs(Builder& B) {
    for (const auto& s : B.in.stairs) add_stair(B, s);
}

}  // namespace indoormap::outputs::ifc
