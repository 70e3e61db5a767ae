// Navigation network (seed 002), per storey:
//  1. clip the storey −0.1 … 2.6 m above its floor and rasterise at 5 cm: highest point (DSM), lowest point
//     and point count per cell;
//  2. classify cells by the points in the body band (0.3 m above the floor to head height 1.9 m): none —
//     floor (lintels, lamps and low ceilings above the head do not block); spanning at least 1.2 m — wall
//     (count alone would call a dense table top a wall); otherwise an object;
//  2b. with the rooms stage's occupancy (indoormap run): unobserved cells whose column the rays crossed above a
//     floor are floor, and cells no ray saw are left out of step 3's filling (ray_evidence);
//  3. fill floor gaps and holes: unobserved cells within `floor_gap_m` of floor cells are floor (sparse
//     returns far from the sensor), and so are those in the floor's morphological closing by a disk of
//     `floor_close_m` (the gaps between the rings a scanner's lines draw on a far floor, which open onto the
//     outside through an outer door); cells without points that cannot be reached from the raster border
//     through other empty cells are occlusion shadows, i.e. floor — up to `max_hole_m2`: a larger enclosed
//     void is the opening of a double-height space or a stair well, not floor;
//  4. walkable: floor cells at least the agent radius from every wall, object and unobserved cell (exact 2D
//     distance transform);
//  5. thin the walkable area to a one-cell skeleton (Zhang–Suen), nodes at junctions and ends, links traced
//     along the skeleton with their length and clearance, spurs shorter than `min_spur_m` pruned;
//  6. route with Dijkstra (Boost.Graph), k alternatives by Yen's algorithm, for an agent profile.
#pragma once

#include "indoormap/core/context.hpp"
#include "indoormap/core/point_cloud.hpp"
#include "indoormap/preprocess/storeys.hpp"
#include "indoormap/rooms/rooms.hpp"
#include "indoormap/walls/walls.hpp"

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace indoormap {

struct NavParams {
    double cell_m = 0.05;           ///< raster cell [m]
    double clip_from_m = -0.1;      ///< storey clip bottom above the floor [m]
    double clip_to_m = 2.6;         ///< storey clip top above the floor [m]
    double floor_max_m = 0.3;       ///< cells with points below this height and none in the body band are floor [m]
    double head_m = 1.9;            ///< pedestrian height: points above it do not block [m]
    double wall_extent_m = 1.2;     ///< cells whose body-band points span this much height are wall [m]
    double agent_radius_m = 0.3;    ///< pedestrian radius: walkable cells are this far from obstacles [m]
    double floor_gap_m = 0.15;      ///< unobserved cells this close to floor cells are floor (sparse returns) [m]
    double floor_close_m = 0.35;    ///< unobserved cells in the floor's closing by a disk this wide are floor [m]
    double min_spur_m = 0.5;        ///< dead-end links shorter than this are pruned [m]
    double max_hole_m2 = 4.0;       ///< enclosed empty regions up to this area are occlusion shadows (floor); larger
                                    ///< ones are voids (a double-height space, a stair opening) [m²]
    double shortcut_max_m = 15.0;   ///< sight-line shortcuts between nodes up to this far apart (0: none) [m]
    double shortcut_min_saving = 0.1;  ///< ... when they shorten the graph's way between them by this share
    double lattice_m = 1.5;         ///< open floor: lattice nodes this far apart, each linked to what it sees within 2.3x (0: none) [m]
};

struct NavNode {
    int id = 0, storey = 0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world, on the floor
    int degree = 0;  ///< 1 = end, ≥ 3 = junction
    int room = 0;    ///< room id from the rooms stage (attach_rooms), 0 when unknown
    std::string kind = "bend";  ///< "end", "bend", "junction", "door" (a portal node at a door of the rooms
                                ///< stage), "corner" or "lattice" (open floor, see add_lattice)
    int door = 0;               ///< door id for "door" nodes
    bool open_floor() const { return kind == "lattice" || kind == "corner"; }  ///< added by add_lattice
};

struct NavLink {
    int id = 0, a = 0, b = 0;
    std::vector<Eigen::Vector3d> polyline;  ///< world, along the skeleton
    double length_m = 0;
    double clearance_m = 0;  ///< smallest distance to an obstacle along the link
    double step_m = 0;       ///< highest step along the link (a stair's riser; 0 on a level floor)
    /// "" for links traced along the skeleton (pulled taut inside the walkable area); "shortcut" for a straight
    /// link between two nodes that see each other across the walkable area; "door" for a link added through a
    /// door of the rooms stage that the walkable area does not pass (a closed door seen as wall, or a leaf
    /// narrower than the agent); "narrow" and "stair" (see attach_rooms).
    std::string via;
};

struct NavRaster {
    int storey = 0;
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world x, y of cell (0, 0)'s corner
    double cell = 0.05;
    int w = 0, h = 0;
    std::vector<std::uint8_t> cls;       ///< 0 unobserved, 1 floor, 2 wall, 3 object
    std::vector<float> dsm;              ///< highest point above the floor [m] (NaN when empty)
    std::vector<float> clearance;        ///< distance to the nearest obstacle [m]
    std::vector<std::uint8_t> walkable, skeleton;
    std::vector<std::uint8_t> rayless;   ///< cells no ray of the rooms stage saw (RayEvidence::None); empty without them
    /// World position of a cell's centre (cell = y * w + x) at height z.
    Eigen::Vector3d cell_centre(std::int64_t cell, double z) const {
        return {origin.x() + (double(cell % w) + 0.5) * this->cell, origin.y() + (double(cell / w) + 0.5) * this->cell, z};
    }
    /// Column and row of the cell holding world (x, y), outside the raster too.
    std::pair<int, int> cell_xy(double x, double y) const {
        return {int(std::floor((x - origin.x()) / cell)), int(std::floor((y - origin.y()) / cell))};
    }
    /// The cell (y * w + x) holding world (x, y); -1 outside the raster.
    std::int64_t cell_at(double x, double y) const {
        const auto [cx, cy] = cell_xy(x, y);
        return cx < 0 || cy < 0 || cx >= w || cy >= h ? -1 : std::int64_t(cy) * w + cx;
    }
    std::pair<int, int> cell_xy(const Eigen::Vector3d& p) const { return cell_xy(p.x(), p.y()); }
    std::int64_t cell_at(const Eigen::Vector3d& p) const { return cell_at(p.x(), p.y()); }
};

struct NavGraph {
    std::vector<NavNode> nodes;
    std::vector<NavLink> links;
    std::vector<NavRaster> rasters;
    /// The raster of a storey, nullptr when it has none.
    const NavRaster* raster(int storey) const {
        for (const auto& r : rasters)
            if (r.storey == storey) return &r;
        return nullptr;
    }
};

/// Step 1 of build_navgraph for one storey: the points between clip_from_m and clip_to_m above its floor
/// rasterised at cell_m over the bounds' footprint, each cell's highest point (dsm) and class from the
/// point count and vertical extent of its body band (cls: 0 unobserved, 1 floor, 2 wall, 3 object). One
/// pass over the points.
NavRaster rasterise_storey(const PointCloud& cloud, const StoreyInfo& storey, const Bounds& bounds, const NavParams& params);

/// Each skeleton link's polyline pulled taut: vertices dropped while the straight line between the kept ones
/// stays on walkable cells; length and clearance recomputed. build_navgraph does this.
void straighten_links(NavGraph& graph);
/// Straight links (via = "shortcut") between nodes of a storey up to max_m apart that see each other across
/// walkable cells, where the graph's way between them is longer than the line by more than min_saving (a
/// share); nearest pairs first, each only when the links added before do not already shorten it enough.
/// Node degrees and kinds stay those of the skeleton. build_navgraph does this.
void add_shortcuts(NavGraph& graph, double max_m, double min_saving);

/// Lattice nodes (kind "lattice") every spacing_m over each storey's walkable area where no node stands within
/// half a spacing, each linked straight (via = "lattice") to every node within 2.3 spacings that it sees
/// across the walkable area: the skeleton alone leaves open floor far from the graph and routes across a room
/// bent along the medial axis. build_navgraph does this after straightening, before the shortcuts.
void add_lattice(NavGraph& graph, double spacing_m);
/// Every door node (attach_rooms) linked straight to each node of its storey within reach_m that it sees
/// across the walkable area (via = "lattice"): a door is where ways through a wall bend, and the corner and
/// lattice nodes on the two sides of a narrow door rarely see each other through it.
void link_door_nodes(NavGraph& graph, double reach_m);

/// Whether the straight segment a-b (x, y) stays on walkable cells of R (sampled every third of a cell); the
/// smallest clearance along it into *clearance when given and R has clearances.
bool line_of_sight(const NavRaster& R, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* clearance = nullptr);

/// Splits link `link` at `at`, a point of its polyline's segment `seg`, by the node `node` (appended): the
/// link keeps its start and properties up to the node, a new link (appended, same id and properties) runs
/// on from it; the length is shared in proportion to the polyline's. Returns the node's index.
int split_link(NavGraph& graph, std::size_t link, std::size_t seg, const Eigen::Vector3d& at, NavNode node);

/// The point of a polyline nearest to q: segment index, parameter along it, the point and its distance; in
/// x, y only when `planar`. A one-point polyline is its point (segment 0). Polyline not empty.
struct PolylinePoint {
    std::size_t seg = 0;
    double t = 0;
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    double distance = 0;
};
PolylinePoint nearest_on_polyline(const std::vector<Eigen::Vector3d>& polyline, const Eigen::Vector3d& q, bool planar);

/// Length of a polyline [m].
double polyline_length(const std::vector<Eigen::Vector3d>& polyline);

/// A segment the walkable area must not cross (a wall of the walls stage, without its door openings).
struct Barrier {
    int storey = 0;
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
};

/// What the rooms stage's rays say of a cell's column, over the body band (floor_max_m to head_m above the
/// storey floor) of its occupancy: no voxel of it seen nor set free by the rooms' step 1b (None: the core of a
/// wall or pillar, the unseen outside), at least four fifths free by the rays themselves (more than 0.45 m from a
/// wall cell, by step 1b's unseen interior too: a corridor seen only through its doors), none occupied and the
/// voxel under the floor not free (Free: rays passed above a floor), or anything else (Seen).
struct RayEvidence {
    enum : std::uint8_t { None = 0, Free = 1, Seen = 2 };
};

/// Step 2b of build_navgraph: the evidence of each cell of R from the rooms stage's occupancy (see RayEvidence).
std::vector<std::uint8_t> ray_evidence(const NavRaster& R, const RoomSegmentation& rooms, const StoreyInfo& storey, const NavParams& params);

/// Unobserved cells whose column the rays prove free are floor: a corridor seen from afar, whose floor
/// returns are sparse rings, is walkable where the rays went over it.
void apply_ray_evidence(NavRaster& R, const std::vector<std::uint8_t>& evidence);

/// `rays` (optional): the rooms stage's result, for its occupancy. With it, unobserved cells the rays prove free above a floor
/// are floor (step 2b), and the gap and hole filling of step 3 leaves cells no ray saw and step 1b did not take
/// for unseen interior (the core of a thick wall or pillar) unobserved: what no sensor saw is not floor.
NavGraph build_navgraph(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, const NavParams& params, Context& ctx,
                        const std::vector<Barrier>& barriers = {}, const RoomSegmentation* rays = nullptr);

/// The walls of the walls stage as barriers: every wall but its door openings (the stretches where the walls
/// stage saw the wall open down to the floor) and the openings it took for windows that the rooms stage's rays
/// crossed below sill height (0.3-0.8 m above the floor, over 0.3 m of the opening, nothing occupied there: a
/// doorway seen at a slant from afar, its floor unseen). A door of the rooms stage widens an opening it overlaps (the
/// two stages place a door a few decimetres apart) but opens no barrier alone: a contact between two rooms'
/// voxels can leak through a wall one voxel thick. Barriers are drawn 4-connected, so no path slips through.
std::vector<Barrier> barriers_from_walls(const std::vector<FloorPlan>& plans, const RoomSegmentation& rooms);

/// Joins the rooms stage to the graph: every node gets the room of the free space it stands in; a link that
/// passes a door is split there by a "door" node; where the graph does not connect a door's two rooms (a
/// closed door seen as wall, or a leaf too narrow for the agent's clearance) a door node and two links marked
/// via = "door" are added, along the cheapest path over non-wall cells to the nearest node of each room, so
/// the graph connects what the rooms stage connects (and never through a wall cell). A flight of stairs or a
/// ramp seen on a storey's raster (tops climbing from below 0.35 m to above 1 m in steps of at most 0.25 m)
/// whose room spans the storey above, or touches a room of it at the upper floor's level (the stair's
/// opening in the slab), joins the storeys by a link marked via = "stair" from the node nearest its foot,
/// over the flight's foot and the top of what was seen of it, to the room's node on the storey above, with
/// the rise's riser as step_m and the horizontal distance between its nodes plus twice the rise as its walking
/// length. A double-height room's floor and a gallery above it are not joined: no flight climbs there.
/// With `plans`, a door of the walls stage (an opening open to the floor, 0.6 m wide or more) at a door of the
/// rooms stage says that door is passable where the rooms' contact is narrower or lower than a person (a
/// walk's noisy jambs, rays that crossed the doorway only at a slant).
void attach_rooms(NavGraph& graph, const RoomSegmentation& rooms, const std::vector<FloorPlan>* plans = nullptr);

/// The connected part of the graph every node is in: two nodes are joined by links when their values are equal.
std::vector<int> node_components(const NavGraph& graph);

/// A graph as written to navgraph.json (of the rasters, the walkable masks only). Throws nlohmann::json exceptions or
/// std::out_of_range on a malformed file; callers name the file.
NavGraph navgraph_from_json(const nlohmann::json& j);

struct Route {
    std::vector<int> nodes;  ///< node ids, start to goal (-1: where a point joins a link mid-way)
    std::vector<int> links;  ///< link ids along the route
    std::vector<Eigen::Vector3d> polyline;
    double length_m = 0;
};

/// Who walks: links narrower than the radius (clearance) or with a higher step than max_step_m (stairs)
/// are not used. The default profile uses every link.
struct AgentProfile {
    double radius_m = 0;
    double max_step_m = std::numeric_limits<double>::infinity();
};

/// Up to k loop-free routes between two points, shortest first (deterministic). Each point joins the graph at
/// the nearest point of a link the agent may use (3D distance), preferring links it sees across the walkable
/// area (when the graph has its rasters) and a connected part of the graph that both points reach; mid-link
/// the join is a node with id -1 (the link's two parts keep its id). With the rasters, each point is itself the
/// route's end node (id -1), linked straight to its join, to every usable node within 10 m it sees, and to
/// the other point when they see each other (Boost.Graph's Dijkstra over that). Routes 2..k are Yen's routes
/// over the skeleton's corridors (no lattice or corner nodes; joined at the nearest link), after its first.
/// With the rasters every route's polyline is then pulled taut on each floor (sampled every 0.2 m, straight
/// from each kept point to the farthest later sample in sight with the agent's clearance) and length_m is the
/// pulled polyline's; nodes and links name the graph's way it was pulled from.
/// Empty when the graph has no link the agent may use.
std::vector<Route> k_shortest_routes(const NavGraph& g, const Eigen::Vector3d& from, const Eigen::Vector3d& to, std::size_t k,
                                     const AgentProfile& agent = {});

/// The shortest of them; nullopt when not connected.
std::optional<Route> shortest_route(const NavGraph& g, const Eigen::Vector3d& from, const Eigen::Vector3d& to, const AgentProfile& agent = {});

}  // namespace indoormap
