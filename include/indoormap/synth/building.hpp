// Synthetic buildings with exactly known truth: the plan (storeys, walls, rooms, doors, stairs), the objects
// in it, and (from the scanner) per-point labels. Every later stage is tested against these.
//
// The generator works in a plan frame and rotates the whole building by Building::rotation_rad at the end,
// so presets that are Manhattan in their own frame are not axis-aligned in the output.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace indoormap::synth {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Polygon2 = std::vector<Vec2>;  ///< counter-clockwise, not closed (last != first)

/// Per-point semantic class written by the scanner (PLY property "class").
enum class Label : std::uint8_t {
    Unknown = 0,
    Floor = 1,
    Ceiling = 2,
    Wall = 3,
    Door = 4,         ///< a closed door leaf
    WindowFrame = 5,
    Furniture = 6,
    Clutter = 7,
    Pedestrian = 8,
    Stair = 9,
    Lamp = 10,
};
const char* to_string(Label l);

struct Opening {
    enum class Kind { Door, Window };
    Kind kind = Kind::Door;
    double s0 = 0, s1 = 0;  ///< along the wall from its start point a [m]
    double z0 = 0, z1 = 0;  ///< world heights [m]
    bool closed = false;    ///< a door closed by a leaf flush with the wall face
    int door_id = 0;        ///< Door::id for doors
};

struct Wall {
    int id = 0;
    int storey = 0;
    Vec2 a = Vec2::Zero(), b = Vec2::Zero();  ///< centre line, junction to junction [m]
    double thickness = 0.2;  ///< [m]
    double z0 = 0, z1 = 0;   ///< bottom and top [m]
    double tilt_rad = 0;     ///< lean of a slanted wall: the top is shifted by tan(tilt)·height along the normal
    bool exterior = false;
    int curve_id = 0;        ///< walls that are chords of one curved wall share a non-zero id
    std::vector<Opening> openings;
    double length() const { return (b - a).norm(); }
};

struct Room {
    int id = 0;                  ///< 1-based; 0 means "no room / outside"
    std::string name;
    std::string kind = "room";   ///< room, corridor, hall, stair
    std::vector<int> storeys;    ///< a space crossing storeys lists all of them
    Polygon2 polygon;            ///< free-space outline at floor level (inside wall faces)
    std::vector<Polygon2> holes; ///< footprints of rooms nested inside (with their walls)
    double z0 = 0, z1 = 0;       ///< floor and ceiling [m]
    int parent = 0;              ///< enclosing room of a nested room
    double area() const;         ///< polygon minus holes [m²]
};

struct Door {
    int id = 0;
    int storey = 0;
    Vec2 centre = Vec2::Zero();  ///< on the wall's centre line [m]
    double z0 = 0;          ///< threshold height [m]
    double width = 0.9, height = 2.0;
    bool open = true;
    int room_a = 0, room_b = 0;  ///< 0 = outside
    int wall_id = 0;
};

struct Stair {
    int id = 0;
    int room = 0;                 ///< the stair well
    int storey_from = 0, storey_to = 1;
    Polygon2 footprint;           ///< the flights and landings between the two storeys
    double z0 = 0, z1 = 0;
};

/// An oriented box: furniture, a lamp, a pedestrian, clutter.
struct Box {
    Vec3 centre = Vec3::Zero();
    Vec3 half = Vec3::Zero();  ///< half extents in the box frame
    double yaw = 0;    ///< rotation about z [rad]
    Label label = Label::Furniture;
    int room = 0;
    std::string kind;  ///< table, chair, cupboard, bookshelf, lamp, pedestrian, ...
    int pedestrian_group = 0;  ///< pedestrians: which scans see it (see Scanner)
};

struct Storey {
    int index = 0;
    double floor_z = 0, ceiling_z = 0;  ///< floor and the highest ceiling of the storey [m]
};

struct Building {
    std::string preset;
    std::uint64_t seed = 0;
    double rotation_rad = 0;
    std::vector<Storey> storeys;
    std::vector<Wall> walls;
    std::vector<Room> rooms;
    std::vector<Door> doors;
    std::vector<Stair> stairs;
    std::vector<Box> objects;          ///< furniture, lamps, clutter, pedestrians
    /// Floor and ceiling slabs: per room and storey, the cell outline (under the walls) at a height.
    struct Slab {
        Polygon2 outline;
        double z = 0;
        bool faces_up = true;
        int room = 0;
        Label label = Label::Floor;
    };
    std::vector<Slab> slabs;
    /// Stair geometry as boxes (treads and landings), label Stair.
    std::vector<Box> stair_parts;
    /// Wall bodies, door leaves and window frames as hexahedra: corners 0-3 the bottom face counter-clockwise
    /// seen from above, 4-7 above them. face_room: the room each face looks into (bottom, top, sides 01,
    /// 12, 23, 30), 0 for faces hidden inside other walls or facing outside.
    struct Solid {
        std::array<Vec3, 8> corners;
        Label label = Label::Wall;
        int instance = 0;  ///< Wall::id
        std::array<int, 6> face_room{};
    };
    std::vector<Solid> solids;
    /// Where a static scanner stands in each room (on the floor), used by the tls and tablet sensors.
    std::vector<Vec3> scan_positions;
    /// A walk through every room through open doors, used by the mobile sensor (points on the floor).
    std::vector<Vec3> walk;

    const Room* room(int id) const;
    /// The room whose free space contains p (at its height), 0 if none; nested rooms win over their parent.
    int room_at(const Vec3& p) const;
};

struct GeneratorParams {
    std::string preset = "apartment";  ///< apartment, office, house, hall, nonmanhattan, large
    std::uint64_t seed = 1;
    double rotation_deg = -1;          ///< plan rotation; < 0 = random from the seed
};

const std::vector<std::string>& preset_names();

/// Build a building. Throws UsageError for an unknown preset.
Building generate_building(const GeneratorParams& params);

// Plan geometry helpers (exposed for tests).
double polygon_area(const Polygon2& p);

}  // namespace indoormap::synth
