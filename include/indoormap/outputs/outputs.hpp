// What each stage writes into an output folder, shared by the stage commands and `indoormap run`, and the
// exports for other tools: labelled points (PLY/LAS), DXF, IndoorGML, and the self-contained report.html.
// Every file is written atomically (temporary file, then rename).
#pragma once

#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/core/outline.hpp"
#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"
#include "indoormap/walls/walls.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace indoormap::io {
class CloudWriter;
}

namespace indoormap::outputs {

namespace fs = std::filesystem;

/// Fixed file names of each writer (per-storey pictures come on top), for the output-folder checks.
extern const std::vector<std::string> kWallFiles, kRoomFiles, kNavFiles, kExportFiles;

/// walls.geojson, rooms_from_walls.geojson, openings.geojson, floorplan.svg/png, floorplan_<storey>.png
void write_walls(const fs::path& dir, const std::vector<FloorPlan>& plans);

/// rooms.json, rooms.geojson, doors.geojson, rooms.ply (`points` with a room field), rooms.vdb, rooms_<storey>.png
void write_rooms(const fs::path& dir, const PointCloud& points, const std::vector<StoreyInfo>& storeys, const RoomSegmentation& seg);
/// The same without rooms.ply (PointExports writes it for points streamed from the input); `points` are drawn
/// in the pictures.
void write_room_files(const fs::path& dir, const PointCloud& points, const std::vector<StoreyInfo>& storeys, const RoomSegmentation& seg);
/// The points with a "room" field (Int32) holding point_room (one per point): rooms.ply's records.
PointCloud with_room(const PointCloud& points, std::span<const std::int32_t> point_room);

/// navgraph.geojson, navgraph.json, navgraph.graphml, walkable_<storey>.png
void write_navgraph(const fs::path& dir, const NavGraph& graph);

/// Room of every column (y · nx + x) of the label volume between z0 and z1: the room holding most of its
/// voxels there (ties to the smaller id), 0 for none.
std::vector<std::int32_t> column_rooms(const RoomVolume& V, double z0, double z1);
/// Room footprints of one storey: each column of the label volume between z0 and z1 goes to the room
/// holding most of its voxels there; outlines per room.
std::map<int, MultiPolygon> room_footprints(const RoomVolume& V, double z0, double z1);

/// Point classes, as LAS classification codes in the user-definable range (docs/outputs.md).
enum class PointClass : std::uint8_t { Unclassified = 1, Floor = 64, Ceiling = 65, Wall = 66, Door = 67, Object = 68, Stair = 69 };
const char* to_string(PointClass c);

/// Class of every point from the navigation rasters (floor / wall / object cells, by the body-band rule),
/// the storey's ceiling band and the doors of the rooms stage; room id from the rooms stage (0 = none).
struct PointLabels {
    std::vector<std::uint8_t> cls;
    std::vector<std::int32_t> room;
};
/// The rooms are point_room's when it holds one per point, else rooms->point_room's when that does.
PointLabels label_points(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, const NavGraph& graph,
                         const RoomSegmentation* rooms, const NavParams& nav, std::span<const std::int32_t> point_room = {});

/// classes.ply (class, room as scalar fields) and classes.las (classification codes, room as an extra-bytes
/// field, scan as point source id) — classes.laz instead with `laz`, the same records compressed.
void write_labelled_points(const fs::path& dir, const PointCloud& cloud, const PointLabels& labels, bool laz = false);
/// The points with their class as classification and a "room" field (Int32): classes.las/ply's records.
PointCloud with_labels(const PointCloud& cloud, const PointLabels& labels);

/// The files that carry every input point — rooms.ply, classes.las (classes.laz with `laz`) and classes.ply —
/// written chunk by chunk in the input's order, for inputs too large to hold (docs/streaming.md). Each file holds
/// the same records as write_rooms / write_labelled_points would write for the whole cloud.
class PointExports {
public:
    /// `layout`: a cloud with the input's fields and origin (its points are not written); `count` points in
    /// all, within world `bounds`.
    PointExports(const fs::path& dir, const PointCloud& layout, std::size_t count, const Bounds& bounds, bool laz);
    ~PointExports();
    /// The next points in input order, with their labels.
    void append(const PointCloud& chunk, const PointLabels& labels);
    /// Every file complete and in place.
    void commit();

private:
    std::vector<std::unique_ptr<io::CloudWriter>> writers_;
};

/// building.dxf: AutoCAD R12 ASCII; per storey layers S<n>_WALLS (lines extruded to the wall height),
/// S<n>_ROOMS (closed polylines at the floor elevation), S<n>_DOORS, S<n>_NAVGRAPH, S<n>_LABELS.
void write_dxf(const fs::path& path, const std::vector<StoreyInfo>& storeys, const std::vector<FloorPlan>& plans,
               const RoomSegmentation* rooms, const NavGraph* graph);

/// building.gml: IndoorGML 1.0 core — one CellSpace per room (its floor outline), one State per graph node
/// (dual to its room's CellSpace), one Transition per link.
void write_indoorgml(const fs::path& path, const std::vector<StoreyInfo>& storeys, const RoomSegmentation& rooms,
                     const NavGraph& graph);

/// report.html: one self-contained page (three.js inlined): a plan view (ceilings hidden) and a 3D view of the
/// points, walls, room footprints, doors and the navigation graph; a summary, a rooms table, route and measure
/// tools, a diagnostics layer (open wall ends, unseen floor, links through closed doors, rooms found by one
/// stage only) and links to the run's files (docs/outputs.md).
struct ReportInput {
    std::string title;
    const PointCloud* points = nullptr;  ///< decimated for display to at most `max_points`
    const PointLabels* labels = nullptr;
    const std::vector<StoreyInfo>* storeys = nullptr;
    const std::vector<FloorPlan>* plans = nullptr;
    const RoomSegmentation* rooms = nullptr;
    const NavGraph* graph = nullptr;
    std::size_t max_points = 2000000;  ///< points drawn at most, evenly over the building
    nlohmann::json summary;  ///< points, scans, seconds: shown in the summary table
    std::vector<std::string> files;  ///< the run folder's files (beside the report) to link, with what opens them
};
void write_report_html(const fs::path& path, const ReportInput& in);

}  // namespace indoormap::outputs
