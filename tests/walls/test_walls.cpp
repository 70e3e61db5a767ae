#include "indoormap/core/error.hpp"
#include "indoormap/core/geometry2d.hpp"
#include "indoormap/eval/rooms_eval.hpp"
#include "indoormap/eval/walls_eval.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/synth/scanner.hpp"

#include "../../src/walls/steps.hpp"  // the steps of the wall extraction, tested one by one

#include <gtest/gtest.h>

#include <functional>
#include <set>

using namespace indoormap;

namespace {

Context& quiet() {
    static Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    return ctx;
}

struct WallRun {
    synth::Building building;
    std::vector<FloorPlan> plans;
    WallMetrics metrics;
};

WallRun run_walls(const std::string& preset, const std::string& sensor, std::uint64_t seed) {
    WallRun r;
    r.building = synth::generate_building({preset, seed, -1});
    synth::ScanParams sp;
    sp.sensor = sensor;
    sp.points = 200000;
    sp.seed = seed;
    const auto sim = synth::simulate_scans(r.building, sp, quiet());
    const ScanSet set = synth::to_scan_set(sim);
    PreprocessParams pp;
    pp.outliers = pp.mls = false;
    const auto pre = preprocess(set, pp, quiet());
    r.plans = extract_walls(pre.cloud, pre.storeys, {}, quiet(), set.sensor_stations());
    std::vector<WallSegment> found;
    for (const auto& fp : r.plans) found.insert(found.end(), fp.walls.begin(), fp.walls.end());
    std::vector<TruthWall> truth;
    for (const auto& w : r.building.walls) truth.push_back({w.id, w.storey, w.a, w.b, w.thickness});
    r.metrics = evaluate_walls(found, truth);
    return r;
}

}  // namespace

TEST(Walls, ApartmentAndOfficeFromStaticScans) {
    for (const auto& [preset, seed] : std::vector<std::pair<std::string, std::uint64_t>>{{"apartment", 1}, {"apartment", 2}, {"office", 1}}) {
        const WallRun r = run_walls(preset, "tls", seed);
        EXPECT_GE(r.metrics.completeness, 0.95) << preset << " " << seed;
        EXPECT_GE(r.metrics.correctness, 0.95) << preset << " " << seed;
        EXPECT_LE(r.metrics.rms_m, 0.02) << preset << " " << seed;
        // The walls close the plan: one face per room.
        EXPECT_EQ(r.plans.at(0).faces.size(), r.building.rooms.size()) << preset << " " << seed;
    }
}

TEST(Walls, OpenDoorsAreDoorOpeningsOfTheirWall) {
    // Every open door is reported as a door opening of the wall it is in: centre within 0.3 m, width within
    // 0.3 m (what barriers_from_walls leaves open for the navigation graph).
    for (const auto& [preset, sensor, seed] : std::vector<std::tuple<std::string, std::string, std::uint64_t>>{
             {"apartment", "tls", 2}, {"apartment", "mobile", 1}, {"office", "tls", 1}}) {
        const WallRun r = run_walls(preset, sensor, seed);
        std::size_t open = 0, found = 0;
        for (const auto& d : r.building.doors) {
            if (!d.open || d.storey != 0) continue;
            ++open;
            for (const auto& op : r.plans.at(0).openings) {
                const WallSegment& w = r.plans.at(0).walls.at(std::size_t(op.wall - 1));
                const Eigen::Vector2d dir = (w.b - w.a).normalized();
                const Eigen::Vector2d c = w.a + dir * (0.5 * (op.s0 + op.s1));
                if (op.door && (c - d.centre).norm() < 0.3 && std::abs((op.s1 - op.s0) - d.width) < 0.3) {
                    ++found;
                    break;
                }
            }
        }
        EXPECT_EQ(found, open) << preset << " " << sensor << " " << seed;
    }
}

TEST(Walls, WallsInLineAcrossACorridorAreTwoWalls) {
    // Office seeds 2 and 7 have their partition walls in line on the two sides of the corridor; in seed 7 a
    // scan stands in the corridor on that line, so the floor there is in the scanner's blind cone and known
    // only as where the scanner stood. Each door opening a wall reports is a door of the building (within
    // 0.3 m): none runs the corridor's width across it, no window is taken for a door; and one room face
    // holds the whole corridor.
    for (std::uint64_t seed : {2, 7}) {
        const WallRun r = run_walls("office", "tls", seed);
        const FloorPlan& fp = r.plans.at(0);
        std::size_t doors = 0;
        for (const auto& op : fp.openings) {
            if (!op.door) continue;
            ++doors;
            const WallSegment& w = fp.walls.at(std::size_t(op.wall - 1));
            const Eigen::Vector2d c = w.a + (w.b - w.a).normalized() * (0.5 * (op.s0 + op.s1));
            double nearest = 1e9;
            for (const auto& d : r.building.doors) nearest = std::min(nearest, (c - d.centre).norm());
            EXPECT_LT(nearest, 0.3) << "seed " << seed << ": door opening of wall " << op.wall << " at " << c.transpose() << ", " << op.s1 - op.s0 << " m wide";
        }
        EXPECT_GT(doors, 0u) << "seed " << seed;
        EXPECT_GE(r.metrics.completeness, 0.95) << "seed " << seed;
        EXPECT_GE(r.metrics.correctness, 0.95) << "seed " << seed;
        const auto corridor = std::find_if(r.building.rooms.begin(), r.building.rooms.end(), [](const auto& room) { return room.kind == "corridor"; });
        ASSERT_NE(corridor, r.building.rooms.end());
        Eigen::AlignedBox2d box;
        for (const auto& q : corridor->polygon) box.extend(q);
        std::vector<std::size_t> in_face(fp.faces.size() + 1, 0);
        std::size_t samples = 0;
        for (double x = box.min().x(); x < box.max().x(); x += 0.1)
            for (double y = box.min().y(); y < box.max().y(); y += 0.1) {
                const Eigen::Vector2d q(x, y);
                if (!point_in_ring(corridor->polygon, q)) continue;
                ++samples;
                std::size_t f = 0;
                while (f < fp.faces.size() && !fp.faces[f].contains(q)) ++f;
                ++in_face[f];
            }
        ASSERT_GT(samples, 0u);
        const std::size_t best = *std::max_element(in_face.begin(), in_face.end() - 1);
        EXPECT_GE(double(best), 0.85 * double(samples)) << "seed " << seed << ": the corridor's largest share in one face";
    }
}

TEST(Walls, APartitionStaggeredAtACrossWallIsAWallOfItsOwn) {
    // The house of seed 6: on the first floor two partitions meet a cross wall from its two sides, offset by
    // about a wall's thickness, so that a face of one runs in line with a face of the other. The clustering
    // chains them by those faces; the second partition had been left out of the first as no face of it, or
    // had stretched it by a small face. Both are found, and the storey's walls stay correct.
    const WallRun r = run_walls("house", "tls", 6);
    std::set<int> ids;  // parallel walls of storey 1, 0.1-0.5 m apart, end to end
    for (const auto& a : r.building.walls)
        for (const auto& b : r.building.walls) {
            if (a.storey != 1 || b.storey != 1 || a.id >= b.id) continue;
            const Eigen::Vector2d d = (a.b - a.a).normalized(), n(-d.y(), d.x());
            if (std::abs(d.dot((b.b - b.a).normalized())) < std::cos(2 * M_PI / 180)) continue;
            const double off = std::abs(n.dot((b.a + b.b) / 2 - a.a));
            double s0 = d.dot(b.a - a.a), s1 = d.dot(b.b - a.a);
            if (s0 > s1) std::swap(s0, s1);
            const double gap = std::max(s0 - (a.b - a.a).norm(), -s1);
            if (off < 0.1 || off > 0.5 || gap < 0 || gap > 0.5) continue;
            ids.insert(a.id);
            ids.insert(b.id);
        }
    std::vector<TruthWall> staggered, storey;
    for (const auto& w : r.building.walls) {
        if (w.storey == 1) storey.push_back({w.id, w.storey, w.a, w.b, w.thickness});
        if (ids.count(w.id)) staggered.push_back(storey.back());
    }
    ASSERT_GE(staggered.size(), 2u);
    const std::vector<WallSegment>& found = r.plans.at(1).walls;
    EXPECT_EQ(evaluate_walls(found, staggered).detected, staggered.size());
    EXPECT_GE(evaluate_walls(found, storey).correctness, 0.95);
}

// The room faces of a run against the truth rooms (seed 001's 85 % rule, one room per storey).
static RoomMetrics face_metrics(const WallRun& r) {
    std::vector<Footprint> faces, rooms;
    for (const auto& fp : r.plans)
        for (const auto& f : fp.faces) {
            faces.push_back({int(faces.size()) + 1, fp.storey, {{f.ring}}});
            for (const auto& h : f.holes) faces.back().polygons[0].push_back(h);
        }
    for (const auto& room : r.building.rooms)
        for (int st : room.storeys) {
            Footprint f{room.id * 100 + st, st, {{room.polygon}}};
            for (const auto& h : room.holes) f.polygons[0].push_back(h);
            rooms.push_back(f);
        }
    return evaluate_rooms(faces, rooms);
}

TEST(Walls, AWallEndsAtTheCornerItIsSeenTo) {
    // Office seed 2: outer walls are seen up to a tall opening near a corner, then only over the opening (the
    // wall above it, higher than the slice) and in a stub at the corner. They reach the corner, so every room
    // is a face of its own (12 of 15 rooms were, the rest joined with the corridor). Office mobile seed 4: a
    // partition stops in the corridor at a person standing in line with it; the corridor is floor on both
    // sides and nothing of a wall stands over it, so it is not extended across: no face joins two rooms.
    {
        const WallRun r = run_walls("office", "tls", 2);
        const RoomMetrics m = face_metrics(r);
        EXPECT_EQ(m.matched, r.building.rooms.size());
        EXPECT_EQ(m.found, r.building.rooms.size());
        EXPECT_GE(r.metrics.correctness, 0.95);
    }
    {
        const WallRun r = run_walls("office", "mobile", 4);
        const RoomMetrics m = face_metrics(r);
        EXPECT_EQ(m.matched, m.found);
        EXPECT_GE(m.matched + 1, r.building.rooms.size());
        EXPECT_GE(r.metrics.correctness, 0.95);
    }
}

TEST(Walls, ThreeWallsMeetingAtOnePointCloseTheirFaces) {
    // Nonmanhattan seed 5: at the plan's south-east corner an outer wall, a diagonal partition and a facet of
    // the curved wall meet at one point; each end moved onto one neighbour's line and one was left 7 cm off
    // the others, and at the curved wall's last joint 9 cm. Every room is a face of its own.
    const WallRun r = run_walls("nonmanhattan", "tls", 5);
    const RoomMetrics m = face_metrics(r);
    EXPECT_EQ(m.matched, r.building.rooms.size());
    EXPECT_EQ(m.found, r.building.rooms.size());
}

TEST(Walls, AFaceNoSensorSawIntoIsNoRoom) {
    // A row of three faces along y = 0..3 m: a room of 4 × 3 m with floor points, a solid block of 4 × 3 m
    // beside it (the points of the walls that bound it only, and of the room's floor up to the wall's half
    // thickness beyond it), and a WC of 1 × 1.1 m whose floor was seen. The block is no room; the WC is one.
    auto wall = [](double ax, double ay, double bx, double by) {
        WallSegment w;
        w.a = {ax, ay}, w.b = {bx, by};
        return w;
    };
    const std::vector<WallSegment> walls{wall(0, 0, 9, 0), wall(0, 3, 9, 3), wall(0, 0, 0, 3), wall(4, 0, 4, 3),
                                         wall(8, 0, 8, 3), wall(9, 0, 9, 1.1), wall(8, 1.1, 9, 1.1)};
    std::vector<RoomFace> faces = wall_faces(walls, 0.5);
    ASSERT_EQ(faces.size(), 3u);  // the room, the block, the WC (open above it)
    PointCloud c;
    auto add = [&](double x, double y, double z) {
        c.resize(c.size() + 1);
        c.x[c.size() - 1] = float(x), c.y[c.size() - 1] = float(y), c.z[c.size() - 1] = float(z);
    };
    for (double x = 0.05; x < 4.2; x += 0.1)  // the room's floor, 0.15 m into the wall at x = 4
        for (double y = 0.05; y < 3; y += 0.1) add(x, y, 0.0);
    for (double y = 0.05; y < 3; y += 0.1)  // the block's walls, both heights
        for (double z : {0.5, 1.5}) add(4.02, y, z), add(7.98, y, z);
    for (double x = 8.05; x < 9; x += 0.1)  // the WC's floor
        for (double y = 0.05; y < 1.1; y += 0.1) add(x, y, 0.0);
    StoreyInfo st;
    st.floor_z = 0, st.ceiling_z = 2.6, st.z_min = -0.3, st.z_max = 3;
    keep_seen_faces(faces, c, st);
    ASSERT_EQ(faces.size(), 2u);
    for (const auto& f : faces) EXPECT_FALSE(f.contains({6, 1.5}));  // the block is gone
    EXPECT_TRUE(std::any_of(faces.begin(), faces.end(), [](const RoomFace& f) { return f.contains({8.5, 0.5}); }));
    EXPECT_TRUE(std::any_of(faces.begin(), faces.end(), [](const RoomFace& f) { return f.contains({2, 1.5}); }));
}

TEST(Walls, ANestedRoomIsAHoleOfTheFaceAroundIt) {
    // The hall's nested room stands free of the hall's walls: the hall's face has it as a hole, so no place of
    // the plan lies in two faces, and the faces are the rooms.
    const WallRun r = run_walls("hall", "tls", 1);
    const FloorPlan& fp = r.plans.at(0);
    const RoomMetrics m = face_metrics(r);
    EXPECT_EQ(m.matched, r.building.rooms.size());
    std::size_t holes = 0;
    for (const auto& f : fp.faces) holes += f.holes.size();
    EXPECT_EQ(holes, 1u);
    Eigen::AlignedBox2d box;
    for (const auto& w : fp.walls) box.extend(w.a), box.extend(w.b);
    std::size_t twice = 0, inside = 0;
    for (double x = box.min().x(); x < box.max().x(); x += 0.2)
        for (double y = box.min().y(); y < box.max().y(); y += 0.2) {
            const auto n = std::count_if(fp.faces.begin(), fp.faces.end(), [&](const RoomFace& f) { return f.contains({x, y}); });
            inside += n > 0;
            twice += n > 1;
        }
    EXPECT_GT(inside, 1000u);
    EXPECT_EQ(twice, 0u);
}

namespace {

// A storey built by hand: vertical walls 2.6 m tall (one face each) and a floor, on a 2 cm grid.
struct HandScene {
    PointCloud cloud;
    void wall(Eigen::Vector2d a, Eigen::Vector2d b, const std::function<bool(const Eigen::Vector2d&)>& hidden = {}) {
        const double len = (b - a).norm();
        for (double s = 0; s <= len; s += 0.02) {
            const Eigen::Vector2d q = a + (b - a) * (s / len);
            if (hidden && hidden(q)) continue;
            for (double z = 0.02; z <= 2.6; z += 0.02) add(q, z);
        }
    }
    // The four walls of the rectangle lo-hi.
    void box(Eigen::Vector2d lo, Eigen::Vector2d hi) {
        wall(lo, {hi.x(), lo.y()});
        wall({hi.x(), lo.y()}, hi);
        wall(hi, {lo.x(), hi.y()});
        wall({lo.x(), hi.y()}, lo);
    }
    void floor(Eigen::Vector2d lo, Eigen::Vector2d hi) {
        for (double x = lo.x(); x <= hi.x(); x += 0.05)
            for (double y = lo.y(); y <= hi.y(); y += 0.05) add({x, y}, 0);
    }
    void add(const Eigen::Vector2d& q, double z) {
        cloud.x.push_back(float(q.x()));
        cloud.y.push_back(float(q.y()));
        cloud.z.push_back(float(z));
    }
    FloorPlan plan(const std::vector<Eigen::Vector3d>& stations = {}) const {
        StoreyInfo st;
        st.floor_z = 0;
        st.ceiling_z = 2.6;
        st.floors = {0};
        st.ceilings = {2.6};
        st.z_min = -0.3;
        st.z_max = 3.0;
        return extract_walls(cloud, {st}, {}, quiet(), stations).at(0);
    }
};

double faces_area(const FloorPlan& fp) {
    double a = 0;
    for (const auto& f : fp.faces) a += f.area();
    return a;
}

}  // namespace

TEST(Walls, TwoWallsStoppingShortOfTheirCornerMeetThere) {
    // A 6 x 4 m room whose north-east corner is hidden (a wardrobe, the scanner's shadow): both walls stop
    // 1.2 m short of it, beyond the snap distance, and neither is seen on the way. Both ends point at the
    // corner and nothing says it is open: they meet there and the room is a face.
    const auto room = [] {
        const auto near_corner = [](const Eigen::Vector2d& q) { return (q - Eigen::Vector2d(6, 4)).norm() < 1.2; };
        HandScene s;
        s.wall({0, 0}, {6, 0});
        s.wall({6, 0}, {6, 4}, near_corner);
        s.wall({6, 4}, {0, 4}, near_corner);
        s.wall({0, 4}, {0, 0});
        s.floor({0.05, 0.05}, {5.95, 3.95});
        return s;
    };
    {
        const FloorPlan fp = room().plan();
        EXPECT_EQ(fp.walls.size(), 4u);
        ASSERT_EQ(fp.faces.size(), 1u);
        EXPECT_NEAR(faces_area(fp), 24.0, 0.3);
    }
    // The same walls at an opening: the floor runs on out of the room through the gap and past the corner,
    // and nothing stands over the gap. That is a passage, not a hidden corner: the walls stay as they are.
    {
        HandScene s = room();
        s.floor({4.5, 3.95}, {7.5, 5.5});
        s.floor({5.95, 2.5}, {7.5, 3.95});
        const FloorPlan fp = s.plan();
        EXPECT_EQ(fp.faces.size(), 0u);
    }
}

TEST(Walls, AJogShorterThanAWallJoinsTheWallsItOffsets) {
    // The south wall steps in by 0.7 m halfway (a chimney breast, a niche): the step is shorter than the
    // minimum length of a wall, but it joins two walls' free ends and the slice's points run along it.
    HandScene s;
    s.wall({0, 0}, {3, 0});
    s.wall({3, 0}, {3, 0.7});
    s.wall({3, 0.7}, {6, 0.7});
    s.wall({6, 0.7}, {6, 4});
    s.wall({6, 4}, {0, 4});
    s.wall({0, 4}, {0, 0});
    s.floor({0.05, 0.05}, {5.95, 3.95});
    const FloorPlan fp = s.plan();
    ASSERT_EQ(fp.walls.size(), 6u);
    const auto jog = std::find_if(fp.walls.begin(), fp.walls.end(), [](const WallSegment& w) { return w.length() < 1.0; });
    ASSERT_NE(jog, fp.walls.end());
    EXPECT_NEAR(jog->length(), 0.7, 0.05);
    EXPECT_NEAR((jog->a + jog->b).x() / 2, 3.0, 0.03);
    EXPECT_GT(jog->inliers, 0u);
    ASSERT_EQ(fp.faces.size(), 1u);
    EXPECT_NEAR(faces_area(fp), 24.0 - 3 * 0.7, 0.3);
}

TEST(Walls, AWallEndingADoorsWidthShortOfACornerHasItsDoorThere) {
    // Two rooms side by side above a hall; the left room's door to the hall is 1 m wide, beside the corner
    // where the rooms' partition meets the right room's south wall, and open up to the ceiling: no lintel
    // in the slice, floor through it. The south wall runs on to the corner with a door opening, and the left
    // room is a face apart from the hall.
    HandScene s;
    s.wall({0, -2}, {8, -2});
    s.wall({8, -2}, {8, 4});
    s.wall({8, 4}, {0, 4});
    s.wall({0, 4}, {0, -2});
    s.wall({4, 4}, {4, 0});
    s.wall({8, 0}, {4, 0});
    s.wall({0, 0}, {3, 0});
    s.floor({0.05, -1.95}, {7.95, 3.95});
    const FloorPlan fp = s.plan();
    ASSERT_EQ(fp.faces.size(), 3u);
    EXPECT_NEAR(faces_area(fp), 48.0, 0.5);
    std::size_t doors = 0;
    for (const auto& op : fp.openings) {
        const WallSegment& w = fp.walls.at(std::size_t(op.wall - 1));
        const Eigen::Vector2d c = w.a + (w.b - w.a).normalized() * (0.5 * (op.s0 + op.s1));
        if (op.door && (c - Eigen::Vector2d(3.5, 0)).norm() < 0.15) ++doors;
    }
    EXPECT_EQ(doors, 1u);
}

TEST(Walls, AFreeStandingWallADoorsWidthFromAWallStaysFree) {
    // A wardrobe's front or a room divider ending 1 m short of the middle of a wall: nothing says a door
    // stands there; the divider keeps its free end and the room stays one face. With the one scan of the room
    // standing on one side of it, closing both ends (1 m and 2 m gaps) would part a space nobody scanned from.
    HandScene s;
    s.wall({0, 0}, {6, 0});
    s.wall({6, 0}, {6, 4});
    s.wall({6, 4}, {0, 4});
    s.wall({0, 4}, {0, 0});
    s.wall({2, 2}, {5, 2});
    s.floor({0.05, 0.05}, {5.95, 3.95});
    for (const auto& stations : {std::vector<Eigen::Vector3d>{}, std::vector<Eigen::Vector3d>{{3, 1, 1.5}}}) {
        const FloorPlan fp = s.plan(stations);
        ASSERT_EQ(fp.walls.size(), 5u);
        const auto divider = std::find_if(fp.walls.begin(), fp.walls.end(), [](const WallSegment& w) { return std::abs(w.a.y() - 2) < 0.1 && std::abs(w.b.y() - 2) < 0.1; });
        ASSERT_NE(divider, fp.walls.end());
        EXPECT_NEAR(std::max(divider->a.x(), divider->b.x()), 5.0, 0.1);
        EXPECT_NEAR(std::min(divider->a.x(), divider->b.x()), 2.0, 0.1);
        ASSERT_EQ(fp.faces.size(), 1u);
        EXPECT_NEAR(faces_area(fp), 24.0, 0.3);
    }
}

namespace {

// Door openings of the plan whose middle lies within 0.15 m of c.
std::size_t doors_at(const FloorPlan& fp, const Eigen::Vector2d& c) {
    std::size_t n = 0;
    for (const auto& op : fp.openings) {
        const auto [a, b] = opening_ends(fp, op);
        n += op.door && ((a + b) / 2 - c).norm() < 0.15;
    }
    return n;
}

}  // namespace

TEST(Walls, ADoorwayWithoutALintelPartsTwoScannedRooms) {
    // Two rooms of 4 x 4 m side by side; their partition stops 1 m short of the south wall and the doorway
    // runs up to the ceiling (no lintel in the slice, the floor seen through it). With a scan in each room the
    // partition runs on to the south wall with a door opening there, and each room is a face; a scan in
    // only one of them (the other seen through the door) leaves the two one face.
    HandScene s;
    s.wall({0, 0}, {8, 0});
    s.wall({8, 0}, {8, 4});
    s.wall({8, 4}, {0, 4});
    s.wall({0, 4}, {0, 0});
    s.wall({4, 4}, {4, 1});
    s.floor({0.05, 0.05}, {7.95, 3.95});
    {
        const FloorPlan fp = s.plan({{2, 2, 1.5}, {6, 2, 1.5}});
        ASSERT_EQ(fp.faces.size(), 2u);
        for (const auto& f : fp.faces) EXPECT_NEAR(f.area(), 16.0, 0.3);
        EXPECT_EQ(doors_at(fp, {4, 0.5}), 1u);
    }
    {
        const FloorPlan fp = s.plan({{2, 2, 1.5}});
        ASSERT_EQ(fp.faces.size(), 1u);
        EXPECT_EQ(doors_at(fp, {4, 0.5}), 0u);
    }
}

TEST(Walls, TwoWallsInLineAcrossADoorwayAreOneWallWithItsDoor) {
    // The partition of two scanned rooms is two walls in line with a 1.2 m doorway between them, open to the
    // ceiling: one wall from the north wall to the south wall, a door opening in its middle, two faces.
    HandScene s;
    s.wall({0, 0}, {8, 0});
    s.wall({8, 0}, {8, 5});
    s.wall({8, 5}, {0, 5});
    s.wall({0, 5}, {0, 0});
    s.wall({4, 5}, {4, 3.1});
    s.wall({4, 1.9}, {4, 0});
    s.floor({0.05, 0.05}, {7.95, 4.95});
    const FloorPlan fp = s.plan({{2, 2.5, 1.5}, {6, 2.5, 1.5}});
    ASSERT_EQ(fp.faces.size(), 2u);
    std::size_t partitions = 0;
    for (const auto& w : fp.walls)
        if (std::abs(w.a.x() - 4) < 0.1 && std::abs(w.b.x() - 4) < 0.1) {
            ++partitions;
            EXPECT_NEAR(w.length(), 5.0, 0.15);
        }
    EXPECT_EQ(partitions, 1u);
    EXPECT_EQ(doors_at(fp, {4, 2.5}), 1u);
}

TEST(Walls, ADoorwaySplitByAPartitionEndingInItIsADoorOnBothSides) {
    // A room south of a corridor; its north wall has a 1 m doorway at x 3.5-4.5, open to the ceiling, the
    // floor seen through it. Across the corridor a partition runs south and stops 0.4 m short of the wall's
    // line at the doorway's middle. The partition's end snaps to the wall's line and both jambs run on to meet
    // it there, each over half the doorway: the two halves together are the door, an opening on each wall.
    HandScene s;
    s.box({0, 0}, {8, 5});
    s.wall({0, 3}, {3.5, 3});
    s.wall({4.5, 3}, {8, 3});
    s.wall({4, 5}, {4, 3.4});
    s.floor({0.05, 0.05}, {7.95, 4.95});
    const FloorPlan fp = s.plan({{4, 1.5, 1.5}, {2, 4, 1.5}, {6, 4, 1.5}});
    double open = 0;
    for (const auto& op : fp.openings) {
        const auto [a, b] = opening_ends(fp, op);
        if (op.door && std::abs(a.y() - 3) < 0.1 && std::abs(b.y() - 3) < 0.1 && std::max(a.x(), b.x()) > 3.4 && std::min(a.x(), b.x()) < 4.6)
            open += std::min(4.5, std::max(a.x(), b.x())) - std::max(3.5, std::min(a.x(), b.x()));
    }
    EXPECT_GE(open, 0.8);
}

TEST(Walls, ADoorwayBesideACornerClosesTheRoom) {
    // A corridor west of two rooms. Room A's 2 m doorway runs from its west wall's free end at (4, 3) to the
    // corner where the partition between A and B meets B's west wall; that wall stands 0.2 m further east
    // than A's (a wall seen a little off its line), so the jamb points 0.2 m past the partition's end. The
    // partition runs on to meet A's wall, the doorway is a door opening, and A is a face of its own.
    HandScene s;
    s.box({0, 0}, {10, 10});
    s.wall({4, 0}, {4, 3});
    s.wall({4.2, 5}, {4.2, 10});
    s.wall({4.2, 5}, {10, 5});
    s.floor({0.05, 0.05}, {9.95, 9.95});
    const FloorPlan fp = s.plan({{2, 5, 1.5}, {7, 2.5, 1.5}, {7, 7.5, 1.5}});
    ASSERT_EQ(fp.faces.size(), 3u);
    std::vector<double> areas;
    for (const auto& f : fp.faces) areas.push_back(f.area());
    std::sort(areas.begin(), areas.end());
    EXPECT_NEAR(areas[0], 5.8 * 5, 0.3);  // B
    EXPECT_NEAR(areas[1], 6 * 5, 0.3);    // A
    EXPECT_EQ(doors_at(fp, {4, 4}), 1u);
}

TEST(Walls, AJambBetweenADoorAndACornerKeepsTheCorridorWhole) {
    // Two rooms north of a corridor 1.6 m wide, scanned from the rooms and once from the corridor's east end. Room
    // A's 1.8 m door leaves a 0.6 m jamb (shorter than a wall) before the partition, which meets the corridor wall
    // there in a T; room B's door opens right after it. The jamb is a wall in line with the corridor wall: the
    // partition's end meets it, so nothing closes across the corridor, and the doors close the two rooms.
    HandScene s;
    s.wall({0, 0}, {12, 0});
    s.wall({12, 0}, {12, 6});
    s.wall({12, 6}, {0, 6});
    s.wall({0, 6}, {0, 0});
    s.wall({0, 1.6}, {3.6, 1.6});
    s.wall({5.4, 1.6}, {6, 1.6});
    s.wall({6, 6}, {6, 1.6});
    s.wall({7.2, 1.6}, {12, 1.6});
    s.floor({0.05, 0.05}, {11.95, 5.95});
    const FloorPlan fp = s.plan({{3, 4, 1.5}, {9, 4, 1.5}, {10, 0.8, 1.5}});
    for (const auto& w : fp.walls)
        EXPECT_FALSE(std::abs(w.a.x() - w.b.x()) < 0.1 && std::abs(w.a.x() - 6) < 0.2 && std::min(w.a.y(), w.b.y()) < 1.2)
            << "a wall across the corridor at x = 6";
    EXPECT_EQ(fp.faces.size(), 3u);
    EXPECT_EQ(doors_at(fp, {4.5, 1.6}), 1u);
    EXPECT_EQ(doors_at(fp, {6.6, 1.6}), 1u);
}

namespace {

// Two rooms of 4 x 4 m in an 8.5 x 4 m outline, parted by the faces of a wall 0.5 m thick (x 4 and 4.5); with
// `passage` the floor is seen between the faces.
HandScene two_rooms_and_a_thick_wall(bool passage) {
    HandScene s;
    s.wall({0, 0}, {8.5, 0});
    s.wall({8.5, 0}, {8.5, 4});
    s.wall({8.5, 4}, {0, 4});
    s.wall({0, 4}, {0, 0});
    s.wall({4, 0}, {4, 4});
    s.wall({4.5, 0}, {4.5, 4});
    s.floor({0.05, 0.05}, {3.95, 3.95});
    s.floor({4.55, 0.05}, {8.45, 3.95});
    if (passage) s.floor({4.05, 0.05}, {4.45, 3.95});
    return s;
}

}  // namespace

TEST(Walls, BothFacesOfAThickWallAreOneWall) {
    // Two rooms parted by a wall 0.5 m thick, its inside never seen (no floor between its faces): one wall
    // with its thickness, the rooms two faces. Two walls 0.5 m apart with the floor seen between them (a
    // narrow passage) stay two walls.
    for (const bool passage : {false, true}) {
        const FloorPlan fp = two_rooms_and_a_thick_wall(passage).plan();
        std::vector<WallSegment> cross;
        for (const auto& w : fp.walls)
            if (std::abs(w.a.x() - w.b.x()) < 0.1 && w.a.x() > 3.5 && w.a.x() < 5) cross.push_back(w);
        if (passage) {
            EXPECT_EQ(cross.size(), 2u);
            continue;
        }
        ASSERT_EQ(cross.size(), 1u);
        EXPECT_NEAR(cross[0].a.x(), 4.25, 0.03);
        EXPECT_NEAR(cross[0].thickness_m, 0.5, 0.03);
        EXPECT_EQ(fp.faces.size(), 2u);
    }
}

TEST(Walls, APartitionSeenInPiecesClosesItsRoomsAndKeepsItsDoorOpen) {
    // Two rooms of 4 x 8 m side by side. Their partition is seen whole over its first and last 1.5 m; between
    // them only in strips 6 cm wide every 0.8 m (a wall seen from afar at a grazing angle: successive rays
    // land that far apart along it, the gaps wider than clipping bridges), and not at all over its 1 m door at
    // y 3.4-4.4. The gap between the two walls is 5 m, wider than any doorway, but the strips show a wall
    // there: the partition is one wall and the rooms two faces. Its openings are the empty stretches of a
    // door's width: the door among them (the gaps between the strips are openings too: nothing tells them
    // from a door, and a door left closed would be a wall to the navigation graph).
    HandScene s;
    s.wall({0, 0}, {8, 0});
    s.wall({8, 0}, {8, 8});
    s.wall({8, 8}, {0, 8});
    s.wall({0, 8}, {0, 0});
    s.wall({4, 0}, {4, 8}, [](const Eigen::Vector2d& q) {
        if (q.y() <= 1.5 || q.y() >= 6.5) return false;
        if (q.y() > 3.4 && q.y() < 4.4) return true;
        return std::fmod(q.y() - 1.5, 0.8) > 0.06;
    });
    s.floor({0.05, 0.05}, {7.95, 7.95});
    const FloorPlan fp = s.plan({{2, 4, 1.5}, {6, 4, 1.5}});
    ASSERT_EQ(fp.faces.size(), 2u);
    for (const auto& f : fp.faces) EXPECT_NEAR(f.area(), 32.0, 0.5);
    std::size_t partitions = 0, at_door = 0;
    for (const auto& w : fp.walls) partitions += std::abs(w.a.x() - 4) < 0.1 && std::abs(w.b.x() - 4) < 0.1;
    EXPECT_EQ(partitions, 1u);
    for (const auto& op : fp.openings) {
        const WallSegment& w = fp.walls.at(std::size_t(op.wall - 1));
        if (std::abs(w.a.x() - 4) > 0.1 || std::abs(w.b.x() - 4) > 0.1 || !op.door) continue;
        const Eigen::Vector2d d = (w.b - w.a).normalized();
        const double y0 = (w.a + d * op.s0).y(), y1 = (w.a + d * op.s1).y();
        at_door += std::min(y0, y1) <= 3.45 && std::max(y0, y1) >= 4.35;
    }
    EXPECT_EQ(at_door, 1u);
    // Without the strips the 5 m gap is an opening, not a wall: one face.
    HandScene open;
    open.wall({0, 0}, {8, 0});
    open.wall({8, 0}, {8, 8});
    open.wall({8, 8}, {0, 8});
    open.wall({0, 8}, {0, 0});
    open.wall({4, 0}, {4, 1.5});
    open.wall({4, 6.5}, {4, 8});
    open.floor({0.05, 0.05}, {7.95, 7.95});
    EXPECT_EQ(open.plan({{2, 4, 1.5}, {6, 4, 1.5}}).faces.size(), 1u);
}

TEST(Walls, RoomFacesAtTheWallsSurfaces) {
    // The faces run on the walls' axes (they partition the storey); at_wall_surfaces moves each edge along a
    // wall seen with both faces in by half its thickness: two rooms of 4 x 4 m each side of a 0.5 m wall
    // inside an outline seen from inside only (one face: its line is the rooms' surface and stays).
    const FloorPlan fp = two_rooms_and_a_thick_wall(false).plan();
    ASSERT_EQ(fp.faces.size(), 2u);
    for (const auto& f : fp.faces) {
        EXPECT_NEAR(f.area(), 4.25 * 4, 0.3);  // to the thick wall's axis
        const RoomFace in = at_wall_surfaces(f, fp.walls);
        EXPECT_NEAR(in.area(), 4.0 * 4, 0.3);  // to its surface
        for (const auto& q : in.ring) EXPECT_TRUE(q.x() < 4.03 || q.x() > 4.47) << q.transpose();
    }
}

TEST(Walls, TwoFacesSeenOverStaggeredStretchesAreOneWall) {
    // Two rooms parted by a wall 0.12 m thick whose faces each room saw over a different stretch: the left
    // face from y 0 to 4.8 m, the right one, seen from further off (a third of the point columns), from 2.2 to
    // 8 m (the rest hidden from each room's station). Less than half of the right face lies beside the left
    // one, yet they are one wall with its thickness, not two walls 0.12 m apart whose sliver would leak each
    // room out of its face.
    HandScene s;
    s.wall({0, 0}, {8.5, 0});
    s.wall({8.5, 0}, {8.5, 8});
    s.wall({8.5, 8}, {0, 8});
    s.wall({0, 8}, {0, 0});
    s.wall({4, 0}, {4, 4.8});
    s.wall({4.12, 2.2}, {4.12, 8}, [](const Eigen::Vector2d& q) { return std::lround(q.y() / 0.02) % 3 != 0; });
    s.floor({0.05, 0.05}, {3.95, 7.95});
    s.floor({4.17, 0.05}, {8.45, 7.95});
    const FloorPlan fp = s.plan();
    std::vector<WallSegment> cross;
    for (const auto& w : fp.walls)
        if (std::abs(w.a.x() - w.b.x()) < 0.1 && w.a.x() > 3.5 && w.a.x() < 5) cross.push_back(w);
    ASSERT_EQ(cross.size(), 1u);
    EXPECT_NEAR(cross[0].a.x(), 4.06, 0.03);
    EXPECT_NEAR(cross[0].thickness_m, 0.12, 0.03);
    EXPECT_NEAR(std::abs(cross[0].b.y() - cross[0].a.y()), 8.0, 0.15);
    EXPECT_EQ(fp.faces.size(), 2u);
}

TEST(Walls, AGlassFrontIsFoundByItsPiersAndSills) {
    // The south wall is mostly glass: two windows of 2.4 m from 0.9 m up to 2.45 m above the floor (the slice
    // sees none of the wall there), between 0.3 m piers; glass returns nothing. What is seen of the wall in
    // the slice is its piers and the windows' 5 cm frames; below, the sills. It is one wall from corner to
    // corner with two windows, and the room is a face.
    HandScene s;
    const auto glass = [](const Eigen::Vector2d& q) {
        for (double x0 : {0.3, 3.3})
            if (q.x() > x0 + 0.05 && q.x() < x0 + 2.35) return true;
        return false;
    };
    s.wall({0, 0}, {6, 0}, [&](const Eigen::Vector2d& q) { return glass(q); });
    for (double x = 0.3; x < 6; x += 0.02)
        if (glass({x, 0}))
            for (double z = 0.02; z <= 2.6; z += 0.02)
                if (z < 0.9 || z > 2.45) s.add({x, 0}, z);
    s.wall({6, 0}, {6, 4});
    s.wall({6, 4}, {0, 4});
    s.wall({0, 4}, {0, 0});
    s.floor({0.05, 0.05}, {5.95, 3.95});
    const FloorPlan fp = s.plan();
    ASSERT_EQ(fp.walls.size(), 4u);
    const auto south = std::find_if(fp.walls.begin(), fp.walls.end(), [](const WallSegment& w) { return std::abs(w.a.y()) < 0.05 && std::abs(w.b.y()) < 0.05; });
    ASSERT_NE(south, fp.walls.end());
    EXPECT_NEAR(south->length(), 6.0, 0.1);
    std::size_t windows = 0;
    for (const auto& op : fp.openings) windows += op.wall == south->id && !op.door && op.s1 - op.s0 > 2.0;
    EXPECT_EQ(windows, 2u);
    ASSERT_EQ(fp.faces.size(), 1u);
    EXPECT_NEAR(faces_area(fp), 24.0, 0.3);
}

TEST(Walls, ClippingBridgesAGapShorterThanMaxGap) {
    // Step 3 on its own: the inliers of one line, two 2 m stretches 2 cm apart point to point, with a gap
    // between them. A gap of 0.4 m (under max_gap_m, 0.5 m) is bridged: one piece; one of 0.6 m is not
    // (nor a window: no sill below it): two pieces.
    for (const auto& [gap, expected] : {std::pair{0.4, 1u}, std::pair{0.6, 2u}}) {
        const WallParams p;
        walls::detail::Extractor ex(p, 1);
        std::vector<std::uint32_t> in;
        for (double x = 0; x <= 4.0 + gap + 1e-9; x += 0.02) {
            if (x > 2.0 + 1e-9 && x < 2.0 + gap - 1e-9) continue;
            in.push_back(std::uint32_t(ex.pts.size()));
            ex.pts.push_back({x, 0.0});
            ex.hs.push_back(2.0);
        }
        walls::detail::Line line;
        line.n = {0, 1};
        std::vector<walls::detail::Piece> pieces;
        std::vector<char> release(ex.pts.size(), 0);
        ex.clip(line, in, pieces, release);
        EXPECT_EQ(pieces.size(), expected) << "gap " << gap;
    }
}

TEST(Walls, LeaningAndCurvedWallsAreFoundWhereTheyStand) {
    // The nonmanhattan scene has an exterior wall leaning 10° inwards (its slice points lie ~0.35 m inside
    // its foot) and a curved wall of 1.2-1.3 m chords (adjacent chords 3-6° apart, two of them fit one 3 cm
    // RANSAC band). The leaning wall is found with its lean, on its line at the floor; the chords one by one.
    for (std::uint64_t seed : {1, 3}) {
        const WallRun r = run_walls("nonmanhattan", "tls", seed);
        EXPECT_LE(r.metrics.rms_m, 0.02) << seed;  // window frames in their reveals are not second faces
        std::vector<TruthWall> curve;
        for (const auto& w : r.building.walls) {
            if (w.curve_id) curve.push_back({w.id, w.storey, w.a, w.b, w.thickness});
            if (w.tilt_rad == 0) continue;
            const TruthWall leaning{w.id, w.storey, w.a, w.b, w.thickness};
            bool found = false;
            for (const auto& f : r.plans.at(0).walls) {
                const auto m = evaluate_walls({f}, {leaning}, 0.03, 0.8);
                if (m.detected == 1) {
                    found = true;
                    EXPECT_NEAR(std::abs(f.lean_deg), std::abs(w.tilt_rad) * 180 / M_PI, 1.0) << seed;
                }
            }
            EXPECT_TRUE(found) << "leaning wall " << w.id << " not found within 3 cm of its foot, seed " << seed;
        }
        ASSERT_GE(curve.size(), 8u);
        EXPECT_GE(evaluate_walls(r.plans.at(0).walls, curve).completeness, 0.8) << seed;
    }
}

TEST(Walls, CurvedWallChordsAlongAWalkAreWallsOneByOne) {
    // Along a walk the curved wall's chords are seen sparsely and in bands that hold two or three of them; a
    // band must not join its neighbours into one wall across the arc (fitted to one chord, the others lost).
    for (std::uint64_t seed : {3, 5}) {
        const WallRun r = run_walls("nonmanhattan", "mobile", seed);
        std::vector<TruthWall> curve;
        for (const auto& w : r.building.walls)
            if (w.curve_id) curve.push_back({w.id, w.storey, w.a, w.b, w.thickness});
        ASSERT_GE(curve.size(), 8u);
        EXPECT_GE(evaluate_walls(r.plans.at(0).walls, curve).completeness, 0.95) << seed;
        EXPECT_GE(r.metrics.completeness, 0.95) << seed;
    }
}

TEST(Walls, StairStepsAreNoWalls) {
    // The house's stair rises through the slice: its steps' edges line up in every direction. No wall is
    // drawn across the flight.
    const WallRun r = run_walls("house", "mobile", 2);
    EXPECT_GE(r.metrics.correctness, 0.95);
    for (const auto& fp : r.plans)
        for (const auto& w : fp.walls)
            for (const auto& st : r.building.stairs) {
                if (st.storey_from != fp.storey) continue;  // the flight rises through this storey's slice
                // Inside the footprint by more than 0.3 m (its walls bound it).
                const Eigen::Vector2d m = (w.a + w.b) / 2;
                EXPECT_FALSE(point_in_ring(st.footprint, m) && distance_to_ring(st.footprint, m) > 0.3)
                    << "wall " << w.id << " of storey " << fp.storey << " across stair " << st.id;
            }
}

TEST(Walls, EvaluationCountsMissingAndWrongWalls) {
    std::vector<TruthWall> truth{{1, 0, {0, 0}, {4, 0}, 0.2}, {2, 0, {4, 0}, {4, 3}, 0.2}};
    WallSegment good;
    good.a = {0.05, 0.1};  // on the +y face of wall 1
    good.b = {3.95, 0.1};
    WallSegment wrong;
    wrong.a = {1, 1.5};
    wrong.b = {3, 1.5};
    const auto m = evaluate_walls({good, wrong}, truth);
    EXPECT_EQ(m.detected, 1u);
    EXPECT_EQ(m.correct, 1u);
    EXPECT_DOUBLE_EQ(m.completeness, 0.5);
    EXPECT_DOUBLE_EQ(m.correctness, 0.5);
    EXPECT_LT(m.rms_m, 0.01);
}

TEST(Walls, EndpointsMatchOneToOneWithinTheTolerance) {
    const std::vector<TruthWall> truth{{1, 0, {0, 0}, {4, 0}, 0.2}};
    WallSegment a, b;
    a.a = {0.02, 0.1};  // 2 cm from the end of the +y face
    a.b = {4.17, 0.1};  // 7 cm beyond the face's end moved by half the thickness (an outer corner)
    b.a = {0.03, 0.1};  // competes with a.a for the same truth end
    b.b = {0.03, 2.0};
    const auto m = evaluate_walls({a, b}, truth);
    ASSERT_EQ(m.endpoints.size(), 3u);
    EXPECT_EQ(m.endpoints[0].matched, 1u);  // 5 cm: one of a.a / b.a, not both
    EXPECT_DOUBLE_EQ(m.endpoints[0].precision, 0.25);
    EXPECT_DOUBLE_EQ(m.endpoints[0].recall, 0.5);
    EXPECT_EQ(m.endpoints[1].matched, 2u);  // 10 cm: a.b too
    EXPECT_DOUBLE_EQ(m.endpoints[1].recall, 1.0);
    EXPECT_EQ(m.endpoints[2].matched, 2u);
    const auto other_storey = evaluate_walls({a}, {{1, 1, {0, 0}, {4, 0}, 0.2}});
    EXPECT_EQ(other_storey.endpoints[2].matched, 0u);
}

TEST(Walls, BadParameters) {
    WallParams p;
    p.slice_to_m = 1.0;
    EXPECT_THROW(extract_walls(PointCloud{}, {}, p, quiet()), UsageError);
}

#include "indoormap/eval/cloud_compare.hpp"

TEST(Compare, DistancesToAReferencePlane) {
    PointCloud ref, moved;
    for (int i = 0; i < 100; ++i)
        for (int j = 0; j < 100; ++j) {
            ref.x.push_back(i * 0.02f);
            ref.y.push_back(j * 0.02f);
            ref.z.push_back(0);
            moved.x.push_back(i * 0.02f + 0.01f);  // between the reference points
            moved.y.push_back(j * 0.02f + 0.01f);
            moved.z.push_back(0.03f);
        }
    const auto nearest = cloud_to_cloud(ref, moved, {false, 6}, quiet());
    const auto plane = cloud_to_cloud(ref, moved, {true, 6}, quiet());
    const auto sn = summarise(nearest), sp = summarise(plane);
    EXPECT_NEAR(sn.median, std::sqrt(0.03 * 0.03 + 2 * 0.01 * 0.01), 1e-4);  // point to point
    EXPECT_NEAR(sp.median, 0.03, 1e-4);                                      // point to plane
    EXPECT_DOUBLE_EQ(sp.within_5cm, 1.0);
    EXPECT_THROW(cloud_to_cloud(PointCloud{}, moved, {}, quiet()), UsageError);
}
