// Synthetic scenes: the simulated points must agree with the truth they are written with.
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/synth/dataset.hpp"
#include "indoormap/synth/plan.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <queue>
#include <set>
#include <sstream>

using namespace indoormap;
using namespace indoormap::synth;

namespace {

Context& quiet() {
    static Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    return ctx;
}

// Signed distance to a convex hexahedron (max over its face planes): < 0 inside, ≈ 0 on the surface.
double signed_distance(const Building::Solid& s, const Vec3& p) {
    static constexpr int faces[6][3] = {{0, 2, 1}, {4, 5, 6}, {0, 1, 5}, {1, 2, 6}, {2, 3, 7}, {3, 0, 4}};
    Vec3 centre = Vec3::Zero();
    for (const auto& c : s.corners) centre += c / 8.0;
    double d = -1e300;
    for (const auto& f : faces) {
        const Vec3 a = s.corners[std::size_t(f[0])], b = s.corners[std::size_t(f[1])], c = s.corners[std::size_t(f[2])];
        Vec3 n = (b - a).cross(c - a).normalized();
        if (n.dot(centre - a) > 0) n = -n;  // outward
        d = std::max(d, n.dot(p - a));
    }
    return d;
}

struct Case {
    std::string preset, sensor;
    std::uint64_t seed;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.preset << "_" << c.sensor << "_" << c.seed; }

class SynthScene : public ::testing::TestWithParam<Case> {};

TEST_P(SynthScene, PointsAgreeWithTruth) {
    const Case& c = GetParam();
    const Building b = generate_building({c.preset, c.seed, -1});
    ScanParams sp;
    sp.sensor = c.sensor;
    sp.points = 60000;
    sp.seed = c.seed;
    const Simulation sim = simulate_scans(b, sp, quiet());
    std::size_t total = 0, wall_points = 0, wall_near = 0, inside = 0;
    const double sigma = c.sensor == "tls" ? 0.002 : c.sensor == "mobile" ? 0.025 : 0.04;
    const double tol = 3 * sigma + (c.sensor == "tablet" ? 0.06 : 0.0);  // tablet: + registration error
    std::vector<const Building::Solid*> walls;
    for (const auto& s : b.solids)
        if (s.label == Label::Wall) walls.push_back(&s);
    std::map<int, std::size_t> per_label;
    for (const auto& sc : sim.scans) {
        total += sc.cloud.size();
        for (std::size_t i = 0; i < sc.cloud.size(); ++i) {
            const Label l = Label(sc.cloud.classification[i]);
            ++per_label[int(l)];
            const Vec3 p = sc.cloud.world(i);
            double best = 1e300, deepest = 1e300;
            for (const auto* w : walls) {
                const double d = signed_distance(*w, p);
                best = std::min(best, std::abs(d));
                deepest = std::min(deepest, d);
            }
            if (l == Label::Wall) {
                ++wall_points;
                wall_near += best <= tol;
            }
            // No point lies deep inside a wall body (beyond the noise).
            if (l != Label::Wall && l != Label::Door && l != Label::WindowFrame) {
                bool in_wall = false;
                for (const auto* w : walls) in_wall = in_wall || signed_distance(*w, p) < -(tol + 0.005);
                inside += in_wall;
            }
        }
    }
    EXPECT_NEAR(double(total), double(sp.points), 0.3 * double(sp.points));
    ASSERT_GT(wall_points, total / 10);
    EXPECT_GE(double(wall_near), 0.99 * double(wall_points)) << wall_near << " of " << wall_points << " wall points near a wall";
    EXPECT_LE(inside, total / 1000) << inside << " non-wall points inside walls";
    EXPECT_GT(per_label[int(Label::Floor)], 0u);
    EXPECT_GT(per_label[int(Label::Ceiling)], 0u);
    EXPECT_GT(per_label[int(Label::Furniture)], 0u);
}

TEST_P(SynthScene, EveryRoomReachableThroughDoors) {
    const Case& c = GetParam();
    const Building b = generate_building({c.preset, c.seed, -1});
    std::map<int, std::set<int>> adj;
    for (const auto& d : b.doors)
        if (d.room_a && d.room_b) {
            adj[d.room_a].insert(d.room_b);
            adj[d.room_b].insert(d.room_a);
        }
    std::set<int> seen{b.rooms.front().id};
    std::queue<int> q;
    q.push(b.rooms.front().id);
    while (!q.empty()) {
        const int r = q.front();
        q.pop();
        for (int n : adj[r])
            if (seen.insert(n).second) q.push(n);
    }
    EXPECT_EQ(seen.size(), b.rooms.size());
    // The walk of the mobile sensor visits every room.
    std::set<int> walked;
    for (const auto& p : b.walk) walked.insert(b.room_at(p + Vec3(0, 0, 1.0)));
    walked.erase(0);
    EXPECT_EQ(walked.size(), b.rooms.size());
    // Every room has a static scan position.
    std::set<int> scanned;
    for (const auto& p : b.scan_positions) scanned.insert(b.room_at(p + Vec3(0, 0, 1.0)));
    for (const auto& r : b.rooms) EXPECT_TRUE(scanned.count(r.id)) << "room " << r.id << " has no scan position";
}

INSTANTIATE_TEST_SUITE_P(Presets, SynthScene,
                         ::testing::Values(Case{"apartment", "tls", 1}, Case{"apartment", "mobile", 2},
                                           Case{"apartment", "tablet", 3}, Case{"office", "tls", 4},
                                           Case{"office", "mobile", 5}, Case{"hall", "tls", 6},
                                           Case{"nonmanhattan", "tls", 7}, Case{"nonmanhattan", "tablet", 8},
                                           Case{"house", "tls", 9}, Case{"house", "mobile", 10},
                                           Case{"large", "tls", 11}),
                         [](const auto& info) {
                             return info.param.preset + "_" + info.param.sensor + "_" + std::to_string(info.param.seed);
                         });

TEST(Synth, PresetsHaveTheirShape) {
    for (std::uint64_t seed : {1, 2, 3, 4, 5}) {
        const Building apt = generate_building({"apartment", seed, -1});
        EXPECT_GE(apt.rooms.size(), 4u);
        EXPECT_LE(apt.rooms.size(), 6u);
        const Building off = generate_building({"office", seed, -1});
        int corridors = 0;
        for (const auto& r : off.rooms) corridors += r.kind == "corridor";
        EXPECT_EQ(corridors, 1);
        EXPECT_GE(off.rooms.size(), 9u);   // 8-15 rooms + the corridor
        EXPECT_LE(off.rooms.size(), 16u);
        const Building house = generate_building({"house", seed, -1});
        EXPECT_EQ(house.storeys.size(), 3u);
        EXPECT_EQ(house.stairs.size(), 2u);
        int double_height = 0;
        for (const auto& r : house.rooms) double_height += r.storeys.size() == 2;
        EXPECT_EQ(double_height, 1);
        const Building hall = generate_building({"hall", seed, -1});
        int nested = 0;
        for (const auto& r : hall.rooms) nested += r.parent != 0;
        EXPECT_EQ(nested, 1);
        const Building nm = generate_building({"nonmanhattan", seed, -1});
        int oblique = 0, curved = 0, tilted = 0;
        for (const auto& w : nm.walls) {
            const Vec2 d = (w.b - w.a).normalized();
            const double a = std::fmod(std::abs(std::atan2(d.y(), d.x()) - nm.rotation_rad), M_PI / 2);
            oblique += a > 0.05 && a < M_PI / 2 - 0.05;
            curved += w.curve_id != 0;
            tilted += w.tilt_rad != 0;
        }
        EXPECT_GE(oblique, 2);
        EXPECT_GE(curved, 5);
        EXPECT_EQ(tilted, 1);
        // Windows and closed doors exist somewhere.
        int windows = 0;
        for (const auto& w : off.walls)
            for (const auto& o : w.openings) windows += o.kind == Opening::Kind::Window;
        EXPECT_GT(windows, 3);
    }
}

TEST(Synth, SameSeedSameBytes) {
    test::TempDir d;
    for (const char* sub : {"a", "b"}) {
        std::filesystem::create_directories(d / sub);
        const Building b = generate_building({"apartment", 42, -1});
        ScanParams sp;
        sp.sensor = "mobile";
        sp.points = 20000;
        sp.seed = 42;
        write_dataset(d / sub, b, sp, simulate_scans(b, sp, quiet()));
    }
    for (const char* f : {"scan.ply", "trajectory.txt", "truth.json", "truth_walls.geojson", "truth_rooms.geojson"}) {
        std::ifstream a(d / "a" / f, std::ios::binary), b(d / "b" / f, std::ios::binary);
        std::stringstream sa, sb;
        sa << a.rdbuf();
        sb << b.rdbuf();
        EXPECT_FALSE(sa.str().empty()) << f;
        EXPECT_EQ(sa.str(), sb.str()) << f;
    }
}

TEST(Synth, DatasetReadsBackWithViewpointsAndLabels) {
    test::TempDir d;
    const Building b = generate_building({"office", 3, -1});
    ScanParams sp;
    sp.points = 30000;
    const auto files = write_dataset(d.path(), b, sp, simulate_scans(b, sp, quiet()));
    ASSERT_EQ(files.size(), b.scan_positions.size());
    const auto f = io::read_cloud(files[0]);
    ASSERT_TRUE(f.viewpoint);
    EXPECT_TRUE(f.cloud.has_classification());
    EXPECT_NE(f.cloud.find_field("room"), nullptr);
    const auto truth = io::read_json(d / "truth.json");
    EXPECT_EQ(truth["rooms"].size(), b.rooms.size());
    EXPECT_EQ(truth["walls"].size(), b.walls.size());
    EXPECT_EQ(io::read_json(d / "truth_rooms.geojson")["features"].size(), b.rooms.size());
}

TEST(Synth, TabletRangeAndPedestriansInSomeScans) {
    const Building b = generate_building({"office", 6, -1});
    ScanParams sp;
    sp.sensor = "tablet";
    sp.points = 60000;
    const Simulation sim = simulate_scans(b, sp, quiet());
    std::size_t scans_with_people = 0;
    for (const auto& sc : sim.scans) {
        std::size_t people = 0;
        for (std::size_t i = 0; i < sc.cloud.size(); ++i) {
            ASSERT_LE((sc.cloud.world(i) - sc.viewpoint->position).norm(), 4.0 * 1.05 + 0.1);
            people += sc.cloud.classification[i] == std::uint8_t(Label::Pedestrian);
        }
        scans_with_people += people > 0;
    }
    EXPECT_GT(scans_with_people, 0u);
    EXPECT_LT(scans_with_people, sim.scans.size());
}

TEST(Synth, BadParameters) {
    EXPECT_THROW(generate_building({"castle", 1, -1}), UsageError);
    const Building b = generate_building({"apartment", 1, -1});
    ScanParams sp;
    sp.sensor = "sonar";
    EXPECT_THROW(simulate_scans(b, sp, quiet()), UsageError);
}

}  // namespace

// ---- a storey from a plan image (synth --plan) ----

namespace {

// A plan of w × h pixels, all free, with walls drawn as occupied rectangles [c0, c1) × [r0, r1) (image rows).
struct HandPlan {
    GreyImage im;
    HandPlan(int w, int h) { im = {w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h), 255)}; }
    void fill(int c0, int r0, int c1, int r1, std::uint8_t v) {
        for (int r = r0; r < r1; ++r)
            for (int c = c0; c < c1; ++c) im.grey[std::size_t(r) * std::size_t(im.width) + std::size_t(c)] = v;
    }
};

// Two rooms of 3 × 3 m (60 × 60 pixels of 5 cm) side by side, walls 0.2 m thick, a 1.0 m doorway in the wall
// between them; the truth image strokes the doorway.
HandPlan two_rooms() {
    HandPlan p(128, 68);
    p.fill(0, 0, 128, 4, 0);
    p.fill(0, 64, 128, 68, 0);
    p.fill(0, 0, 4, 68, 0);
    p.fill(124, 0, 128, 68, 0);
    p.fill(62, 0, 66, 24, 0);   // partition, above the doorway (rows 24-43 open: 1.0 m)
    p.fill(62, 44, 66, 68, 0);
    return p;
}

// The storey of a plan and its truth image, written as PNGs into dir.
Building building_of(const HandPlan& plan, const HandPlan& truth, const test::TempDir& dir) {
    write_png_grey(dir.path() / "plan.png", plan.im);
    write_png_grey(dir.path() / "gt.png", truth.im);
    PlanParams pp;
    pp.plan = dir.path() / "plan.png";
    pp.truth = dir.path() / "gt.png";
    return building_from_plan(pp);
}

}  // namespace

TEST(SynthPlan, RoomsDoorsAndStationsComeFromTheImages) {
    test::TempDir dir;
    HandPlan plan = two_rooms();
    HandPlan truth = plan;
    truth.fill(63, 24, 65, 44, 0);  // the stroke across the doorway
    HandPlan furnished = plan;
    furnished.fill(20, 20, 22, 22, 0);  // a table leg in the left room
    write_png_grey(dir.path() / "plan.png", plan.im);
    write_png_grey(dir.path() / "gt.png", truth.im);
    write_png_grey(dir.path() / "furn.png", furnished.im);
    PlanParams pp;
    pp.plan = dir.path() / "plan.png";
    pp.truth = dir.path() / "gt.png";
    pp.furniture = dir.path() / "furn.png";
    pp.lintel_m = 2.0;
    const Building b = building_from_plan(pp);
    ASSERT_EQ(b.rooms.size(), 2u);
    // Left room: pixels 4-61 by 60 rows, and the doorway column beside the stroke.
    EXPECT_NEAR(b.rooms[0].area(), (58 * 60 + 20) * 0.0025, 0.01);
    ASSERT_EQ(b.doors.size(), 1u);
    EXPECT_EQ(b.doors[0].room_a, 1);
    EXPECT_EQ(b.doors[0].room_b, 2);
    EXPECT_NEAR(b.doors[0].width, 1.0, 0.051);
    EXPECT_NEAR(b.doors[0].centre.x(), 3.2, 0.03);
    EXPECT_NEAR(b.doors[0].centre.y(), 1.7, 0.03);  // rows 24-43 of 68: y from 1.2 to 2.2 m
    ASSERT_EQ(b.scan_positions.size(), 2u);
    EXPECT_EQ(b.room_at(b.scan_positions[0] + Vec3(0, 0, 1)), 1);
    EXPECT_EQ(b.room_at(b.scan_positions[1] + Vec3(0, 0, 1)), 2);
    ASSERT_EQ(b.objects.size(), 1u);
    EXPECT_EQ(b.objects[0].room, 1);
    EXPECT_NEAR(b.objects[0].centre.x(), 1.05, 1e-9);
    // The walk goes from one station to the other through the doorway, never through a wall.
    ASSERT_GE(b.walk.size(), 3u);
    for (const auto& q : b.walk) {
        const int c = int(q.x() / 0.05), r = 67 - int(q.y() / 0.05);
        EXPECT_GT(plan.im.at(c, r), 250) << q.transpose();
    }
    // A lintel spans the doorway from 2.0 m; the walls reach the ceiling.
    bool lintel = false;
    for (const auto& s : b.solids) lintel = lintel || (std::abs(s.corners[0].z() - 2.0) < 1e-9 && std::abs(s.corners[4].z() - 2.6) < 1e-9);
    EXPECT_TRUE(lintel);
    // Scanned, every floor point carries the room it lies in.
    ScanParams sp;
    sp.points = 20000;
    const Simulation sim = simulate_scans(b, sp, quiet());
    std::size_t floor_points = 0;
    for (const auto& sc : sim.scans) {
        const auto& room = sc.cloud.find_field("room")->values;
        for (std::size_t i = 0; i < sc.cloud.size(); ++i) {
            if (sc.cloud.classification[i] != std::uint8_t(Label::Floor) || room[i] == 0) continue;
            ++floor_points;
            EXPECT_EQ(int(room[i]), b.room_at(Vec3(sc.cloud.x[i], sc.cloud.y[i], 0.5)));
        }
    }
    EXPECT_GT(floor_points, 1000u);
}

TEST(SynthPlan, AGapAtAPartitionsEndJoinsTheRoomAcrossToBothRoomsBesideIt) {
    // Two rooms side by side above a third; their partition ends in the middle of a 2 m gap in the wall to the
    // room below, and the truth strokes the gap. A person passes from the room below into either room above
    // through it, but from one room above to the other only round the partition's end, through the room
    // below: a door for each of the two pairs, at the same place, and none between the rooms beside the
    // partition.
    test::TempDir dir;
    HandPlan plan(128, 100);
    plan.fill(0, 0, 128, 4, 0);
    plan.fill(0, 96, 128, 100, 0);
    plan.fill(0, 0, 4, 100, 0);
    plan.fill(124, 0, 128, 100, 0);
    plan.fill(4, 48, 44, 52, 0);  // the wall above the lower room, a gap at columns 44-83
    plan.fill(84, 48, 124, 52, 0);
    plan.fill(62, 4, 66, 48, 0);  // the partition, ending at the gap
    HandPlan truth = plan;
    truth.fill(44, 48, 84, 52, 0);  // the stroke across the gap
    const Building b = building_of(plan, truth, dir);
    ASSERT_EQ(b.rooms.size(), 3u);
    // Rows 4-48 of 100 are y 2.6-4.8 m, rows 52-96 y 0.2-2.4 m.
    const int left = b.room_at(Vec3(1.6, 3.7, 1)), right = b.room_at(Vec3(4.8, 3.7, 1)), below = b.room_at(Vec3(3.2, 1.3, 1));
    ASSERT_TRUE(left > 0 && right > 0 && below > 0 && left != right && right != below && left != below);
    std::set<std::pair<int, int>> pairs;
    for (const auto& d : b.doors) {
        pairs.insert({d.room_a, d.room_b});
        EXPECT_NEAR(d.centre.x(), 3.2, 0.05);
        EXPECT_NEAR(d.width, 2.0, 0.06);
    }
    EXPECT_EQ(b.doors.size(), 2u);
    EXPECT_EQ(pairs, (std::set<std::pair<int, int>>{{std::min(left, below), std::max(left, below)},
                                                    {std::min(right, below), std::max(right, below)}}));
}

TEST(SynthPlan, TheMobileWalkStartsWhereDoorsLeadOn) {
    // Two rooms joined by a doorway, and a closet at the bottom left that no door leads to: it is room 1 (the
    // first in raster order), and a walk started there would go nowhere.
    test::TempDir dir;
    HandPlan plan = two_rooms();
    plan.fill(0, 44, 30, 48, 0);  // the closet's wall: rows 48-63 of columns 4-29 are walled off
    plan.fill(30, 44, 34, 68, 0);
    HandPlan truth = plan;
    truth.fill(63, 24, 65, 44, 0);
    const Building b = building_of(plan, truth, dir);
    ASSERT_EQ(b.rooms.size(), 3u);
    ASSERT_EQ(b.doors.size(), 1u);
    EXPECT_EQ(b.room_at(b.walk.front() + Vec3(0, 0, 1)), b.doors[0].room_a);
    std::set<int> walked;
    for (const auto& q : b.walk) {
        walked.insert(b.room_at(q + Vec3(0, 0, 1)));
        const int c = int(q.x() / 0.05), r = 67 - int(q.y() / 0.05);
        EXPECT_GT(plan.im.at(c, r), 250) << q.transpose();
    }
    EXPECT_TRUE(walked.count(b.doors[0].room_a) && walked.count(b.doors[0].room_b));
    ScanParams sp;
    sp.sensor = "mobile";
    sp.points = 20000;
    EXPECT_NO_THROW(simulate_scans(b, sp, quiet()));
}

TEST(SynthPlan, BadImagesAreRefusedWithTheirName) {
    test::TempDir dir;
    write_png_grey(dir.path() / "plan.png", two_rooms().im);
    write_png_grey(dir.path() / "small.png", HandPlan(10, 10).im);
    {
        std::ofstream f(dir.path() / "not.png");
        f << "this is not a PNG";
    }
    PlanParams pp;
    pp.plan = dir.path() / "not.png";
    try {
        building_from_plan(pp);
        FAIL() << "a text file was read as a plan";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not.png"), std::string::npos) << e.what();
    }
    pp.plan = dir.path() / "plan.png";
    pp.truth = dir.path() / "small.png";
    EXPECT_THROW(building_from_plan(pp), InputError);
    pp.truth.clear();
    pp.lintel_m = 3.0;  // above the ceiling
    EXPECT_THROW(building_from_plan(pp), UsageError);
}
