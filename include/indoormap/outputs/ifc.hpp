// building.ifc — the building as IFC4 (ISO 16739) for BIM tools, written and read back with IfcPlusPlus.
//
// The model is built from a finished run's files (storeys.json, walls.geojson, openings.geojson, rooms.json,
// rooms.geojson, navgraph.json), so `indoormap run` and `indoormap export-ifc RUN_DIR` write the same bytes:
// IfcProject (metres) → IfcSite → IfcBuilding → one IfcBuildingStorey per storey at its floor; an IfcWall per
// wall (Axis and Body, a swept rectangle from floor to ceiling with its lean), an IfcOpeningElement per opening
// voiding its wall and filled by an IfcDoor or IfcWindow; an IfcDoor per door of the rooms stage; an IfcSpace
// per room and storey (its footprint extruded floor to ceiling, Qto_SpaceBaseQuantities) with IfcRelSpaceBoundary
// to the walls along it; an IfcStair per stair link of the navigation graph. GlobalIds are hashes of the run's
// files and the element's key, so the same input and configuration give the same ids (docs/outputs.md).
#pragma once

#include "indoormap/core/outline.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace indoormap::outputs {

/// What building.ifc is made of, as read from a run's files (world coordinates, metres, z up).
struct BimStorey {
    int index = 0;
    double floor_z = 0, ceiling_z = 0;
    double height() const { return ceiling_z > floor_z ? ceiling_z - floor_z : 2.5; }  ///< floor to ceiling [m]
};
struct BimWall {
    int id = 0, storey = 0, faces = 1;
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();  ///< axis on the floor
    double thickness_m = 0;  ///< 0 when one face was seen
    double lean_deg = 0;     ///< > 0 towards the left of a→b
};
struct BimOpening {
    int wall = 0, storey = 0;
    double s0 = 0, s1 = 0;  ///< along the wall from its start [m]
    bool door = false;
};
struct BimSpace {  ///< one room on one storey
    int room = 0, storey = 0;
    MultiPolygon footprint;
};
struct BimDoor {  ///< a door of the rooms stage (a narrow passage between two rooms)
    int id = 0, room_a = 0, room_b = 0;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double width_m = 0, height_m = 0;
};
struct BimStair {  ///< a stair link of the navigation graph: its polyline runs over the flights
    int link = 0, storey = 0;
    std::vector<Eigen::Vector3d> polyline;  ///< from the foot up to the top
    double width_m = 0;
};
struct BimInput {
    std::vector<BimStorey> storeys;
    std::vector<BimWall> walls;
    std::vector<BimOpening> openings;
    std::vector<BimSpace> spaces;
    std::vector<BimDoor> doors;
    std::vector<BimStair> stairs;
    std::string key;  ///< the content of the files read: GlobalIds are hashes of it and of each element's key
};

/// Reads the files building.ifc is made from. Throws InputError naming the file when the folder or a file is
/// missing or a file is not what the run writes.
BimInput read_bim_input(const std::filesystem::path& run_dir);

/// Sizes the run's files do not hold, with the values written when they are missing.
struct IfcParams {
    double default_thickness_m = 0.1;  ///< a wall seen from one face only (said in its Indoormap_Wall properties) [m]
    double door_height_m = 2.0;        ///< an opening of the walls stage open to the floor [m, capped below the ceiling]
    double window_sill_m = 0.9;        ///< an opening above a sill: from here ... [m above the floor]
    double window_head_m = 2.1;        ///< ... to here [m above the floor, capped below the ceiling]
    double leaf_m = 0.05;              ///< depth of a door or window leaf's body [m]
    double boundary_m = 0.15;          ///< a wall bounds a space when its faces come this close to the footprint's edge ...
    double boundary_length_m = 0.3;    ///< ... along at least this length [m]
    double riser_m = 0.175;            ///< a stair's nominal riser: its number of risers is rise / riser, rounded [m]
    double min_stair_width_m = 0.8;    ///< a flight narrower than this in the graph (its clearance) is drawn this wide [m]
};

/// What write_ifc wrote, per IFC class.
struct IfcCounts {
    std::size_t storeys = 0, walls = 0, openings = 0, doors = 0, windows = 0, spaces = 0, boundaries = 0, stairs = 0;
};

/// Writes `path` (IFC4, STEP physical file) atomically; its file name goes into the STEP header.
IfcCounts write_ifc(const std::filesystem::path& path, const BimInput& in, const IfcParams& params = {});

/// IFC's 22-character GlobalId of a 128-bit value: the first character carries the top 2 bits, the other 21
/// six bits each, in the alphabet 0-9 A-Z a-z _ $.
std::string ifc_guid(const std::array<std::uint8_t, 16>& bits);
/// 128-bit FNV-1a of `text`, its bits spread by MurmurHash3's finalisation.
std::array<std::uint8_t, 16> hash128(const std::string& text);

}  // namespace indoormap::outputs
