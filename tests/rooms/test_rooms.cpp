#include "indoormap/core/error.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/rooms/passages.hpp"
#include "indoormap/rooms/rooms.hpp"
#include "indoormap/rooms/unseen_space.hpp"
#include "indoormap/synth/plan.hpp"
#include "indoormap/synth/scanner.hpp"

#include "../../src/rooms/steps.hpp"  // the steps of the room segmentation, tested one by one
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>

using namespace indoormap;

namespace {

Context& quiet() {
    static Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
    return ctx;
}


// Seed 001's rule: a truth room is matched when ≥ 85 % of its free voxels carry one label and ≥ 85 % of that
// label's voxels lie in it (one-to-one). Returns the number of matched truth rooms.
std::size_t matched_rooms(const synth::Building& b, const RoomSegmentation& seg) {
    const RoomVolume& V = seg.volume;
    std::map<int, std::map<int, std::size_t>> in_truth;  // truth -> label -> voxels
    std::map<int, std::size_t> label_total;
    for (int z = 0; z < V.nz; ++z)
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x) {
                const int l = V.label_at(x, y, z);
                const Eigen::Vector3d q = V.origin + Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5) * V.voxel;
                if (l > 0) ++label_total[l];
                const int t = b.room_at(q);
                if (t > 0 && V.state_at(x, y, z) == 1) ++in_truth[t][l];
            }
    std::size_t matched = 0;
    for (const auto& [t, hist] : in_truth) {
        std::size_t total = 0, best = 0;
        int best_l = 0;
        for (const auto& [l, n] : hist) {
            total += n;
            if (l > 0 && n > best) {
                best = n;
                best_l = l;
            }
        }
        if (best_l > 0 && double(best) >= 0.85 * double(total) && double(best) >= 0.85 * double(label_total[best_l])) ++matched;
    }
    return matched;
}

// The building scanned by `sensor` (the static scanner unless said): 300,000 points, the scan's seed `seed`.
ScanSet scanned(const synth::Building& b, std::uint64_t seed, const std::string& sensor = "tls") {
    synth::ScanParams sp;
    sp.sensor = sensor;
    sp.points = 300000;
    sp.seed = seed;
    return synth::to_scan_set(synth::simulate_scans(b, sp, quiet()));
}

// What indoormap rooms hands the rooms stage: the scans preprocessed (without outlier removal and MLS, as the
// command does) and the walls stage's floor plans.
struct Walled {
    PreprocessResult pre;
    std::vector<FloorPlan> plans;
};
Walled with_walls(const ScanSet& s, const WallParams& wp = {}) {
    PreprocessParams pp;
    pp.outliers = pp.mls = false;
    Walled w{preprocess(s, pp, quiet()), {}};
    w.plans = extract_walls(w.pre.cloud, w.pre.storeys, wp, quiet(), s.sensor_stations());
    return w;
}

}  // namespace

TEST(Rooms, ApartmentHasFiveRoomsForDoorWidthsFrom06To10) {
    INDOORMAP_REQUIRE_SHARED(dir, "a1-apartment");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    const ScanSet s = io::read_scan_set(files, {}, quiet());
    const auto storeys = detect_storeys(s, {}, quiet());
    // Alone and with the walls stage's plans (as indoormap rooms and run do). Above a door leaf's width
    // (1.0 m) the spheres no longer pass the opening between the hall and the living room; at 0.8 m they do,
    // so the two stay one room, as at every narrower width.
    PreprocessParams pp;
    pp.outliers = pp.mls = false;
    const auto plans = extract_walls(preprocess(s, pp, quiet()).cloud, storeys, WallParams{}, quiet(), s.sensor_stations());
    for (const bool with_walls : {false, true})
        for (double w : {0.6, 0.7, 0.8, 1.0}) {
            RoomParams p;
            p.door_width_m = w;
            const auto seg = segment_rooms(s, storeys, p, quiet(), with_walls ? &plans : nullptr);
            EXPECT_EQ(seg.rooms.size(), 5u) << "door width " << w << (with_walls ? ", with the walls" : "");
            EXPECT_GE(seg.doors.size(), 4u) << "door width " << w;  // five rooms are joined by four doors at least
        }
}

TEST(Rooms, SyntheticRoomsAreMatchedOneToOne) {
    // Without the walls stage. (The hall is not here: its side rooms' doors open onto hall space seen only in
    // thin fans of rays, and which front takes those depends on the seed; with the walls it is matched whole,
    // see below.)
    for (const auto& [preset, seed] : std::vector<std::pair<std::string, std::uint64_t>>{{"apartment", 3}, {"apartment", 4}, {"apartment", 5}}) {
        const synth::Building b = synth::generate_building({preset, seed, -1});
        const ScanSet s = scanned(b, seed);
        const auto seg = segment_rooms(s, detect_storeys(s, {}, quiet()), {}, quiet());
        EXPECT_EQ(seg.rooms.size(), b.rooms.size()) << preset << " " << seed;
        EXPECT_EQ(matched_rooms(b, seg), b.rooms.size()) << preset << " " << seed;
        // Points know their room: most wall points of a truth room carry one label.
        std::size_t labelled = 0;
        for (auto l : seg.point_room) labelled += l > 0;
        EXPECT_GT(double(labelled), 0.9 * double(s.points.size())) << preset;
        // Points the stage did not see get their room as its own points do: the rest of a sampled input.
        const std::vector<std::int32_t> again = rooms_of_points(s, seg);
        ASSERT_EQ(again.size(), seg.point_room.size());
        std::size_t same = 0;
        for (std::size_t i = 0; i < again.size(); ++i) same += again[i] == seg.point_room[i];
        EXPECT_GT(double(same), 0.9999 * double(again.size())) << preset;  // up to a corner's rounding
    }
}

TEST(Rooms, AFinerVoxelFindsTheSameRooms) {
    // The door width means the same passage at every voxel size: packing stops at spheres of min_sphere_m, not
    // of one voxel. Stopping at the voxel, 0.05 m voxels let chains of 0.05 m spheres through doors that a
    // 0.08 m grid closes, and the rooms they joined were parted again only where a wider threshold closed them.
    for (const std::uint64_t seed : {3u, 4u}) {
        const synth::Building b = synth::generate_building({"apartment", seed, -1});
        const ScanSet s = scanned(b, seed);
        RoomParams p;
        p.voxel_m = 0.05;
        const auto seg = segment_rooms(s, detect_storeys(s, {}, quiet()), p, quiet());
        EXPECT_EQ(seg.rooms.size(), b.rooms.size()) << "seed " << seed;
        EXPECT_EQ(matched_rooms(b, seg), b.rooms.size()) << "seed " << seed;
    }
}

TEST(Rooms, AtFinerVoxelsTheCorridorIsStillOneRoom) {
    // The office at 0.05 m voxels with the walls: the static scans see the corridor in thin fans of rays, and
    // where three of its pieces meet at one cut, each pair touches over only part of its width. Joined pieces
    // are measured again as one, so the corridor and every room come out whole.
    const synth::Building b = synth::generate_building({"office", 1, -1});
    const ScanSet s = scanned(b, 1);
    const auto [pre, plans] = with_walls(s);
    RoomParams p;
    p.voxel_m = 0.05;
    const auto seg = segment_rooms(s, pre.storeys, p, quiet(), &plans);
    EXPECT_EQ(seg.rooms.size(), b.rooms.size());
    EXPECT_EQ(matched_rooms(b, seg), b.rooms.size());
}

TEST(Rooms, TheVolumeIsStoredOverTheColumnsRaysCross) {
    // A plan at 45° to the axes fills about half of its bounding box: the corners outside no ray crosses are not
    // stored, and the rooms are the same as ever.
    const synth::Building b = synth::generate_building({"apartment", 3, 45.0});
    const ScanSet s = scanned(b, 3);
    const auto seg = segment_rooms(s, detect_storeys(s, {}, quiet()), {}, quiet());
    const RoomVolume& V = seg.volume;
    const double box = double(V.nx) * double(V.ny) * double(V.nz);
    EXPECT_LT(double(V.label.size()), 0.75 * box);
    EXPECT_EQ(V.label.size(), V.state.size());
    EXPECT_EQ(seg.rooms.size(), b.rooms.size());
    EXPECT_EQ(matched_rooms(b, seg), b.rooms.size());
}

TEST(Rooms, TheWallsStagesFacesJoinACorridorCutIntoPieces) {
    // An office: a long corridor with a door every few metres, which sphere packing cuts into pieces and
    // whose pieces the rooms' fronts then take through their doors. The walls stage closes the plan into
    // one face per room; with it every room comes out whole.
    const synth::Building b = synth::generate_building({"office", 1, -1});
    const ScanSet s = scanned(b, 1);
    const auto storeys = detect_storeys(s, {}, quiet());
    const auto [pre, plans] = with_walls(s);
    const auto alone = segment_rooms(s, pre.storeys, {}, quiet());
    const auto with_walls = segment_rooms(s, pre.storeys, {}, quiet(), &plans);
    EXPECT_LT(matched_rooms(b, alone), b.rooms.size());  // what the faces are for
    EXPECT_EQ(with_walls.rooms.size(), b.rooms.size());
    EXPECT_EQ(matched_rooms(b, with_walls), b.rooms.size());
}

TEST(Rooms, DoorsAreReportedWhereTheyAre) {
    // The office scanned by the mobile mapper: rooms also touch their corridor through the gaps of sparsely
    // seen walls, metres from the door. A door is the largest patch of the rooms' contact: every open door
    // between two rooms is reported within 0.4 m of its centre and within 0.15 m of its width.
    const synth::Building b = synth::generate_building({"office", 1, -1});
    const ScanSet s = scanned(b, 1, "mobile");
    const auto [pre, plans] = with_walls(s);
    const auto seg = segment_rooms(s, pre.storeys, {}, quiet(), &plans);
    std::size_t doors = 0, found = 0;
    for (const auto& d : b.doors) {
        if (!d.open || d.room_a == 0 || d.room_b == 0) continue;
        ++doors;
        for (const auto& f : seg.doors)
            if ((f.centre.head<2>() - d.centre).norm() < 0.4 && std::abs(f.width_m - d.width) < 0.15) {
                ++found;
                break;
            }
    }
    EXPECT_GT(doors, 10u);
    EXPECT_EQ(found, doors);
}

TEST(Rooms, TheWallsStagesDoorsCutRoomsTheSpheresJoined) {
    // The hall's side room and the nonmanhattan plan's two rooms are joined by the spheres through an open
    // door (and, in the hall, where two walls' voxels meet only diagonally). When the walls do not close every
    // face (as when a wall was not seen), the walls, their doors closed, cut them apart. Here: the hall's walls
    // not extended onto the walls they reach (extend_m 0: one corner stays open), the nonmanhattan plan's
    // faces taken away.
    struct Case {
        std::string preset;
        std::uint64_t seed;
        double extend_m;
        bool faces;
    };
    for (const auto& c : std::vector<Case>{{"hall", 1, 0.0, true}, {"nonmanhattan", 1, WallParams{}.extend_m, false}}) {
        const synth::Building b = synth::generate_building({c.preset, c.seed, -1});
        const ScanSet s = scanned(b, c.seed);
        WallParams wp;
        wp.extend_m = c.extend_m;
        auto [pre, plans] = with_walls(s, wp);
        if (!c.faces)
            for (auto& fp : plans) fp.faces.clear();
        RoomParams no_cuts;
        no_cuts.wall_door_max_m = 0;
        no_cuts.passage_ratio = 0;  // step 8b parts many of the same rooms at the same doors
        EXPECT_LT(matched_rooms(b, segment_rooms(s, pre.storeys, no_cuts, quiet(), &plans)), b.rooms.size()) << c.preset;
        const auto cut = segment_rooms(s, pre.storeys, {}, quiet(), &plans);
        EXPECT_EQ(cut.rooms.size(), b.rooms.size()) << c.preset;
        EXPECT_EQ(matched_rooms(b, cut), b.rooms.size()) << c.preset;
    }
}

TEST(Rooms, AStairWellThroughThreeStoreysIsOneRoom) {
    // The house's stair well: the sphere chain breaks under a flight, and the lower and upper halves, both
    // spanning storeys, meet along the flight over metres. They are one room; the storeys' rooms and the
    // double-height room beside them stay apart.
    const synth::Building b = synth::generate_building({"house", 1, -1});
    const ScanSet s = scanned(b, 1);
    const auto storeys = detect_storeys(s, {}, quiet());
    RoomParams apart;
    apart.merge_contact_m2 = 0;
    EXPECT_LT(matched_rooms(b, segment_rooms(s, storeys, apart, quiet())), b.rooms.size());
    const auto seg = segment_rooms(s, storeys, {}, quiet());
    EXPECT_EQ(seg.rooms.size(), b.rooms.size());
    EXPECT_EQ(matched_rooms(b, seg), b.rooms.size());
}

TEST(Rooms, AStairWellsPiecesOneAboveTheOtherAreOneRoom) {
    // The house scanned with seed 4: the stair well's chain breaks at a landing, and its top storey's piece,
    // a room of one storey, lies on the lower piece over square metres of horizontal faces (a door's fronts
    // meet in horizontal faces under its lintel over a few tenths of one). The well is one room through the
    // three storeys, and every room is matched.
    const synth::Building b = synth::generate_building({"house", 4, -1});
    const ScanSet s = scanned(b, 4);
    const auto [pre, plans] = with_walls(s);
    const auto seg = segment_rooms(s, pre.storeys, {}, quiet(), &plans);
    EXPECT_EQ(seg.rooms.size(), b.rooms.size());
    EXPECT_EQ(matched_rooms(b, seg), b.rooms.size());
    EXPECT_TRUE(std::any_of(seg.rooms.begin(), seg.rooms.end(), [](const RoomInfo& r) { return r.storeys.size() == 3; }));
}

TEST(Rooms, WithoutViewpointsTheStoreysInteriorIsFreeSpace) {
    // The same scans with their viewpoints dropped (a merged cloud, as many users have): the documented
    // fallback still finds the apartment's rooms.
    for (std::uint64_t seed : {1, 3}) {
        const synth::Building b = synth::generate_building({"apartment", seed, -1});
        ScanSet s = scanned(b, seed);
        const auto storeys = detect_storeys(s, {}, quiet());
        for (auto& scan : s.scans) scan.viewpoint.reset();
        ASSERT_FALSE(s.has_sensor_positions());
        const auto seg = segment_rooms(s, storeys, {}, quiet());
        EXPECT_EQ(seg.rooms.size(), b.rooms.size()) << "seed " << seed;
        EXPECT_EQ(matched_rooms(b, seg), b.rooms.size()) << "seed " << seed;
    }
}

TEST(Rooms, BadInput) {
    ScanSet s;
    s.points.resize(10);
    s.scans.resize(1);
    s.scans[0].end = 10;
    s.scans[0].viewpoint = Viewpoint{};
    RoomParams p;
    p.voxel_m = 0;
    EXPECT_THROW(segment_rooms(s, {}, p, quiet()), UsageError);
    p = {};
    p.door_width_m = -1;
    EXPECT_THROW(segment_rooms(s, {}, p, quiet()), UsageError);
}

#include "indoormap/eval/rooms_eval.hpp"

TEST(RoomsEval, OverlapRuleIsOneToOne) {
    auto square = [](int id, double x0, double y0, double x1, double y1) {
        Footprint f;
        f.id = id;
        f.polygons.push_back({{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}});
        return f;
    };
    const std::vector<Footprint> truth{square(1, 0, 0, 4, 4), square(2, 4, 0, 8, 4)};
    // Room 1 found almost exactly; room 2 found together with half of room 1's neighbour space (too big).
    const std::vector<Footprint> found{square(10, 0.1, 0, 4, 4), square(11, 4, 0, 10, 4)};
    const auto m = evaluate_rooms(found, truth);
    EXPECT_EQ(m.matched, 1u);
    EXPECT_DOUBLE_EQ(m.precision, 0.5);
    EXPECT_DOUBLE_EQ(m.recall, 0.5);
    EXPECT_NEAR(m.mean_iou, 3.9 / 4.0, 0.02);
    // The ipa_room_segmentation per-pixel measures: truth rooms covered 97.5 % and 100 % by the found room
    // overlapping each most; found rooms 100 % and 16/24 inside the truth room they overlap most.
    EXPECT_NEAR(m.pixel_recall, (0.975 + 1.0) / 2, 0.01);
    EXPECT_NEAR(m.pixel_precision, (1.0 + 16.0 / 24.0) / 2, 0.01);
    ASSERT_EQ(m.per_truth.size(), 2u);
    EXPECT_TRUE(m.per_truth[0].matched);
    EXPECT_EQ(m.per_truth[1].found_id, 11);
    EXPECT_FALSE(m.per_truth[1].matched);
}

// ---- 8b. doorways of any width (rooms/passages.hpp), on hand-drawn plans (synth --plan) ----

namespace {

// A plan image of free pixels (5 cm) with occupied rectangles [c0, c1) × [r0, r1) (image rows), built into a
// 2.6 m storey with open doorways (no lintel) and scanned with a station per room.
struct DrawnPlan {
    synth::GreyImage im;
    DrawnPlan(int w, int h) : im{w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h), 255)} { wall(0, 0, w, 4), wall(0, h - 4, w, h), wall(0, 0, 4, h), wall(w - 4, 0, w, h); }
    DrawnPlan& wall(int c0, int r0, int c1, int r1) {
        for (int r = r0; r < r1; ++r)
            for (int c = c0; c < c1; ++c) im.grey[std::size_t(r) * std::size_t(im.width) + std::size_t(c)] = 0;
        return *this;
    }
    synth::Building building(const test::TempDir& dir, const DrawnPlan* truth = nullptr) const {
        synth::write_png_grey(dir / "plan.png", im);
        synth::PlanParams pp;
        pp.plan = dir / "plan.png";
        if (truth) {
            synth::write_png_grey(dir / "truth.png", truth->im);
            pp.truth = dir / "truth.png";
        }
        return synth::building_from_plan(pp);
    }
};

}  // namespace

TEST(Rooms, AnOpenDoorwayWiderThanADoorLeafPartsTwoRooms) {
    // Two rooms of 4.0 × 3.6 m, a 1.6 m doorway with no lintel between them (twice the widest door leaf that
    // the spheres and step 6 know), a station in each: without step 8b one room; the clearance saddle at the
    // gap in the wall parts them.
    test::TempDir dir;
    DrawnPlan plan(170, 80);
    plan.wall(83, 0, 87, 24).wall(83, 56, 87, 80);  // rows 24-55 open: 1.6 m
    DrawnPlan truth = plan;
    truth.wall(84, 24, 86, 56);
    const synth::Building b = plan.building(dir, &truth);
    ASSERT_EQ(b.rooms.size(), 2u);
    const ScanSet s = scanned(b, 1);
    const auto storeys = detect_storeys(s, {}, quiet());
    // Step 8b runs with the walls stage's plans only (like 6a, 7 and 8); the plans given here are one storey's
    // with no wall, so that the rooms stage's own evidence is what is tested.
    const std::vector<FloorPlan> plans(1);
    RoomParams p;
    p.passage_ratio = 0;
    EXPECT_EQ(segment_rooms(s, storeys, p, quiet(), &plans).rooms.size(), 1u);
    const auto seg = segment_rooms(s, storeys, RoomParams{}, quiet(), &plans);
    EXPECT_EQ(seg.rooms.size(), 2u);
    EXPECT_EQ(matched_rooms(b, seg), 2u);
}

TEST(Rooms, ARoomWithANicheAndAWideJointStaysOneRoom) {
    // An L of a 4 m wide room and a 2.8 m wide, 2.4 m long arm, and a niche 2.4 m wide and 1.2 m deep in the
    // room's left wall: where the spaces join, the clearance is that of the narrower one, no saddle: one room.
    // (The station sees the whole arm: an arm seen only in part, its far walls unseen, shows a clearance
    // maximum of its own; docs/rooms.md.)
    test::TempDir dir;
    DrawnPlan plan(160, 150);
    plan.wall(108, 60, 160, 150);                  // the arm: rows 4-59 right of the room
    plan.wall(0, 0, 28, 60).wall(0, 108, 28, 150);  // the left wall 1.4 m thick, but for the niche (rows 60-107)
    const synth::Building b = plan.building(dir);
    ASSERT_EQ(b.rooms.size(), 1u);
    const ScanSet s = scanned(b, 2);
    const auto storeys = detect_storeys(s, {}, quiet());
    RoomParams plan_setting;  // the setting for empty floor plans (docs/rooms.md)
    plan_setting.passage_ratio = 0.9;
    plan_setting.passage_pinch_ratio = 0.5;
    const std::vector<FloorPlan> plans(1);
    for (const RoomParams& p : {RoomParams{}, plan_setting}) {
        const auto seg = segment_rooms(s, storeys, p, quiet(), &plans);
        EXPECT_EQ(seg.rooms.size(), 1u) << p.passage_ratio;
        EXPECT_EQ(matched_rooms(b, seg), 1u) << p.passage_ratio;
    }
}

namespace {

// A storey from 0 to 2.6 m, its points 0.3 m below to 3.0 m.
StoreyInfo one_storey() {
    StoreyInfo st;
    st.floor_z = 0.0;
    st.ceiling_z = 2.6;
    st.z_min = -0.3;
    st.z_max = 3.0;
    return st;
}

}  // namespace

TEST(Rooms, TheUnseenInteriorBesideFreeSpaceIsFreeButNotTheOutsideOrAPillarsCore) {
    // One storey (floor 0, ceiling 2.6 m) in a dense 60 × 40 column volume of 0.1 m voxels: walls seen all round
    // (x = 5 and 55, y = 5 and 35, with a 0.6 m gap in the top wall no station saw), free space seen in the
    // left half, the right half unknown (a corridor between two door fans), a pillar 1 m wide in it whose core
    // no ray reached, and unknown space outside the walls.
    RoomVolume V;
    V.voxel = 0.1;
    V.nx = 60, V.ny = 40, V.nz = 30;
    V.origin = Eigen::Vector3d(0, 0, -0.15);
    V.state.assign(std::size_t(V.nx * V.ny * V.nz), 0);
    auto set = [&](int x, int y, std::uint8_t s) {
        for (int z = 0; z < V.nz; ++z) V.state[V.index(x, y, z)] = s;
    };
    for (int y = 5; y <= 35; ++y)
        for (int x = 5; x <= 55; ++x) {
            const bool wall = x == 5 || x == 55 || y == 5 || (y == 35 && !(x >= 40 && x < 46));
            const bool pillar = x >= 40 && x < 50 && y >= 15 && y < 25;
            const bool pillar_face = pillar && (x == 40 || x == 49 || y == 15 || y == 24);
            if (wall || pillar_face) set(x, y, 2);
            else if (x < 30 && !pillar) set(x, y, 1);
        }
    const StoreyInfo st = one_storey();
    RoomParams p;
    EXPECT_GT(free_unseen_interior(V, {st}, p), 0u);
    EXPECT_EQ(V.state[V.index(40, 10, 12)], 1);  // the unseen right half, 1.35 m above the floor
    EXPECT_EQ(V.state[V.index(40, 10, 0)], 0);   // below the floor: unknown still
    EXPECT_EQ(V.state[V.index(44, 20, 12)], 0);  // the pillar's core
    EXPECT_EQ(V.state[V.index(44, 37, 12)], 0);  // outside, beyond the unseen gap in the wall
    EXPECT_EQ(V.state[V.index(2, 20, 12)], 0);   // outside
    p.unseen_close_m = 0;
    RoomVolume W = V;
    EXPECT_EQ(free_unseen_interior(W, {st}, p), 0u);
}

namespace {

// A dense volume of 0.1 m voxels over one storey (z from -0.15 m, 30 layers), every voxel occupied and
// unlabelled until a test carves its rooms; and a wall of a floor plan, seen 1.0–2.0 m above the floor.
struct SolidStorey {
    RoomVolume V;
    rooms::detail::Grid g{V, Eigen::Vector3d::Zero(), 0.1, 0, 0, 0, {}};
    SolidStorey(int nx, int ny) {
        V.voxel = 0.1;
        V.nx = nx, V.ny = ny, V.nz = 30;
        V.origin = Eigen::Vector3d(0, 0, -0.15);
        g.plane = g.C = std::size_t(V.nx * V.ny);
        g.N = g.C * std::size_t(V.nz);
        for (std::size_t k = 0; k < g.C; ++k) V.column.push_back(std::int32_t(k)), V.xy.push_back(std::int32_t(k));
        V.state.assign(g.N, 2);
        V.label.assign(g.N, 0);
    }
    // Step 8 on the storey's labels with wall_wide_door_max_m = wide (the storey itself left as it was): the
    // room at each (x, y), 1.35 m above the floor, after the cut.
    std::function<int(double, double)> cut_at_wall_doors(const FloorPlan& fp, double wide, int next) {
        const rooms::detail::Labels before = V.label;
        RoomParams p;
        p.wall_wide_door_max_m = wide;
        rooms::detail::cut_at_wall_doors(g, {one_storey()}, {fp}, p, next);
        rooms::detail::Labels after = std::move(V.label);
        V.label = before;
        return [this, after = std::move(after)](double x, double y) { return after[V.index(int(x / 0.1), int(y / 0.1), 15)]; };
    }
};

int add_wall(FloorPlan& fp, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    WallSegment w;
    w.id = int(fp.walls.size()) + 1, w.a = a, w.b = b, w.z_min = 1.0, w.z_max = 2.0;
    fp.walls.push_back(w);
    return w.id;
}

}  // namespace

TEST(Rooms, Step8ARoomsTwoMetreMouthOntoACorridorCutsItButAWallLineAcrossTheCorridorDoesNot) {
    // 0.1 m voxels, a 14 × 10 m storey: a corridor 2 m wide (y 4.0–6.0 m) across it, rooms north and south of
    // it parted by partitions in line on both sides of the corridor (x = 7 m). The south-west room opens onto
    // the corridor through a 2 m opening with no leaf or lintel, and an earlier step left it one room with the
    // corridor (label 1; the clearance has no saddle there); it also has a 1 m door onto the corridor. The
    // walls stage's plan: the corridor's two walls, the mouth an opening of the south one, and the partitions
    // one wall across the corridor, the corridor its 2.1 m "door", with a door beside it on either side. The
    // mouth (up to wall_wide_door_max_m, the space widening past it) parts the room from the corridor; the
    // partitions' line, from one corridor wall to the other, leaves the corridor whole although the space
    // widens past it through the doors beside it.
    SolidStorey st(140, 100);
    RoomVolume& V = st.V;
    rooms::detail::Grid& g = st.g;
    for (int y = 1; y < V.ny - 1; ++y)
        for (int x = 1; x < V.nx - 1; ++x) {
            const bool corridor = y >= 40 && y < 60, south = y < 39, north = y > 60;
            const bool mouth = y == 39 && ((x >= 20 && x < 40) || (x >= 58 && x < 68));  // and a door
            const bool door = (y == 60 || y == 39) && x >= 72 && x < 82, partition = x == 70 && (south || north);
            if (partition || (!corridor && !south && !north && !mouth && !door)) continue;
            const int label = corridor || mouth || (south && x < 70) ? 1 : south || y == 39 ? 2 : x < 70 ? 3 : 4;
            for (int z = 1; z < V.nz - 1; ++z) V.state[V.index(x, y, z)] = 1, V.label[V.index(x, y, z)] = label;
        }
    g.link_columns();
    FloorPlan fp;
    auto wall = [&](Eigen::Vector2d a, Eigen::Vector2d b) { return add_wall(fp, a, b); };
    const int south_wall = wall({0.05, 3.95}, {13.95, 3.95}), north_wall = wall({0.05, 6.05}, {13.95, 6.05});
    const int partitions = wall({7.05, 0.05}, {7.05, 9.95});
    fp.openings.push_back({south_wall, 1.95, 3.95, true});  // the mouth, x 2.0–4.0 m
    fp.openings.push_back({south_wall, 5.75, 6.75, true});  // its door
    fp.openings.push_back({south_wall, 7.15, 8.15, true});  // doors beside the partitions: past the corridor's
    fp.openings.push_back({north_wall, 7.15, 8.15, true});  // cross-section the space widens through them
    fp.openings.push_back({partitions, 3.9, 6.0, true});    // the corridor between the corridor's walls
    for (const double wide : {0.0, 2.5}) {
        const auto at = st.cut_at_wall_doors(fp, wide, 5);
        EXPECT_EQ(at(1.0, 5.0), at(13.0, 5.0)) << wide;  // one corridor
        if (wide > 0) EXPECT_NE(at(3.0, 2.0), at(3.0, 5.0));  // the room apart from it
        else EXPECT_EQ(at(3.0, 2.0), at(3.0, 5.0));
    }
}

TEST(Rooms, Step8ACorridorsMouthIntoAHallPartsThemButNotTheCorridorsTurn) {
    // 0.1 m voxels, 15 × 6.7 m: a hall 6 × 6.5 m (x 0.1–6.0) whose right wall (x 6.15) stops at a corridor's
    // side; the corridor, 1.5 m wide (y 5.1–6.6), runs from the hall's top to the right, then turns down
    // (x 13.4–14.9); a room (label 2) below it. An earlier step left the hall, the corridor and its turn one room
    // (label 1): no saddle, no opening of a wall. The line on from the hall's wall across the corridor to its far
    // wall has the corridor on one side and the hall on the other: it parts them. At the turn the lines on from
    // the corridor's inner corner have a corridor on both sides: the corridor stays one, the hall keeps the
    // corridor's width above it.
    SolidStorey st(151, 68);
    RoomVolume& V = st.V;
    rooms::detail::Grid& g = st.g;
    for (int y = 1; y <= 65; ++y)
        for (int x = 1; x <= 148; ++x) {
            const bool hall = x <= 60, corridor = (y >= 51 && x >= 61) || x >= 134, room = x >= 62 && x <= 132 && y <= 49;
            if (!hall && !corridor && !room) continue;
            for (int z = 1; z < V.nz - 1; ++z) V.state[V.index(x, y, z)] = 1, V.label[V.index(x, y, z)] = room ? 2 : 1;
        }
    g.link_columns();
    FloorPlan fp;
    auto wall = [&](Eigen::Vector2d a, Eigen::Vector2d b) { return add_wall(fp, a, b); };
    wall({0.05, 6.65}, {14.95, 6.65});  // the corridor's far wall, over the hall too
    wall({6.15, 5.05}, {13.35, 5.05});  // its near wall, from the hall's corner to the turn
    wall({6.15, 0.05}, {6.15, 5.05});   // the hall's right wall
    wall({13.35, 0.05}, {13.35, 5.05}); // the turn's inner wall
    wall({14.95, 0.05}, {14.95, 6.65});
    wall({0.05, 0.05}, {0.05, 6.65});
    wall({0.05, 0.05}, {14.95, 0.05});
    for (const double wide : {0.0, 2.5}) {
        const auto at = st.cut_at_wall_doors(fp, wide, 3);
        EXPECT_EQ(at(10.0, 5.8), at(14.1, 2.0)) << wide;  // the corridor and its turn
        EXPECT_EQ(at(3.0, 3.0), at(3.0, 5.8)) << wide;    // the hall and the corridor's width above it
        if (wide > 0) EXPECT_NE(at(3.0, 3.0), at(10.0, 5.8));
        else EXPECT_EQ(at(3.0, 3.0), at(10.0, 5.8));
        EXPECT_EQ(at(9.0, 2.0), 2);
    }
}

TEST(Rooms, Step8bACorridorsPieceNoSensorStoodInJoinsTheCorridorNotTheRoomItsDoorLeadsTo) {
    // 0.1 m voxels: a corridor 2 m wide and 13.8 m long (y 0.1-2.1 m), two rooms north of it (parted at x = 7 m),
    // each with a 0.8 m door into it. An earlier step left room A with the corridor's west half (label 1) and
    // room B with its east half (label 2), cut where the corridor runs on at its full width. A station stood in
    // each room and one in the corridor's east half. The corridor's west half, where no sensor stood, is not
    // room A's (they meet at a door, a saddle of 0.4 m) but the corridor's (they meet over its whole width):
    // three rooms, A, B and the whole corridor. So is it when the west half is a room of its own, no sensor in it.
    for (const bool west_apart : {false, true}) {
        RoomVolume V;
        V.voxel = 0.1;
        V.nx = 140, V.ny = 80, V.nz = 30;
        V.origin = Eigen::Vector3d(0, 0, -0.15);
        V.state.assign(std::size_t(V.nx * V.ny * V.nz), 0);
        V.label.assign(V.state.size(), 0);
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x) {
                const bool outline = x == 0 || x == V.nx - 1 || y == 0 || y == V.ny - 1;
                const bool door = (x >= 20 && x < 28) || (x >= 110 && x < 118);
                const bool wall = outline || (y == 21 && !door) || (x == 70 && y > 21);
                const int label = wall ? 0 : x >= 70 ? 2 : (west_apart && y < 21) ? 3 : 1;
                for (int z = 0; z < V.nz; ++z) {
                    V.state[V.index(x, y, z)] = wall ? 2 : 1;
                    V.label[V.index(x, y, z)] = label;
                }
            }
        const std::vector<Eigen::Vector3d> sensors{{3.5, 5.0, 1.5}, {10.5, 5.0, 1.5}, {12.0, 1.1, 1.5}};
        const int next = split_at_passages(V, {one_storey()}, RoomParams{}, west_apart ? 4 : 3, sensors);
        auto at = [&](double x, double y) { return V.label[V.index(int(x / 0.1), int(y / 0.1), 15)]; };
        const int a = at(3.5, 5.0), b = at(10.5, 5.0), corridor = at(12.0, 1.1);
        EXPECT_GT(a, 0);
        EXPECT_GT(b, 0);
        EXPECT_GT(corridor, 0);
        EXPECT_NE(a, b);
        EXPECT_NE(a, corridor);
        EXPECT_NE(b, corridor);
        EXPECT_EQ(at(1.0, 1.1), corridor);  // the west half, far from every sensor
        EXPECT_EQ(at(6.9, 1.1), corridor);
        std::set<int> labels;
        for (const int l : V.label)
            if (l > 0) labels.insert(l);
        EXPECT_EQ(labels.size(), 3u) << west_apart;
        EXPECT_GE(next, 3);
    }
}

TEST(Rooms, ASolidBlockTheCorridorTouchesWhereNoRaySawItsFaceStaysUnknown) {
    // 0.1 m voxels: a corridor 2 m wide and 10 m long (y 1.0–3.0 m) seen only in the fans of two doors at its
    // ends (x 0.5–2.0 and 9.0–10.5 m), the 7 m between them unknown; above it a solid block of 10 × 10 m
    // whose faces were seen from the room beyond it, but whose face on the corridor no ray reached over 2 m
    // (x 5.0–7.0): one unknown pocket of 114 m² through that gap.
    RoomVolume V;
    V.voxel = 0.1;
    V.nx = 112, V.ny = 156, V.nz = 30;
    V.origin = Eigen::Vector3d(0, 0, -0.15);
    V.state.assign(std::size_t(V.nx) * std::size_t(V.ny) * std::size_t(V.nz), 0);
    auto set = [&](int x, int y, std::uint8_t s) {
        for (int z = 0; z < V.nz; ++z) V.state[V.index(x, y, z)] = s;
    };
    for (int y = 9; y <= 151; ++y)
        for (int x = 4; x <= 106; ++x) {
            const bool outer = x == 4 || x == 106 || y == 9 || y == 151;
            const bool block_face = (y == 31 && !(x >= 50 && x < 70)) || y == 131;
            if (outer || block_face) set(x, y, 2);
            else if (y > 9 && y < 31 && (x <= 20 || x >= 90)) set(x, y, 1);  // the fans
            else if (y > 131) set(x, y, 1);                                  // the room beyond the block
        }
    const StoreyInfo st = one_storey();
    RoomParams p;
    RoomVolume W = V;
    EXPECT_GT(free_unseen_interior(W, {st}, p), 0u);
    EXPECT_EQ(W.state[W.index(55, 20, 12)], 1);  // the corridor between the fans
    EXPECT_EQ(W.state[W.index(30, 12, 12)], 1);  // ... beside its wall
    EXPECT_EQ(W.state[W.index(55, 80, 12)], 0);  // the block's core
    EXPECT_EQ(W.state[W.index(10, 120, 12)], 0);  // ... its far corner
    // Taken for a pocket (the old rule: whatever unknown space free space reaches), the block would be free.
    p.unseen_pocket_m2 = 200;
    W = V;
    free_unseen_interior(W, {st}, p);
    EXPECT_EQ(W.state[W.index(55, 80, 12)], 1);
    // Fans farther apart than the span leave the corridor's middle unknown.
    p.unseen_pocket_m2 = 20;
    p.unseen_span_m = 5;
    W = V;
    free_unseen_interior(W, {st}, p);
    EXPECT_EQ(W.state[W.index(55, 20, 12)], 0);
}
namespace {

// Two boxes of free space, 1.4 × 0.9 × 0.7 m each at 0.1 m voxels, parted by a wall with a one-voxel hole in
// it (at x = 15), in a dense volume of 31 × 11 × 9 voxels; everything else is occupied.
struct TwoBoxes {
    RoomVolume V;
    rooms::detail::Grid g{V, Eigen::Vector3d::Zero(), 0.1, 0, 0, 0, {}};
    TwoBoxes() {
        V.voxel = 0.1;
        V.nx = 31, V.ny = 11, V.nz = 9;
        g.plane = g.C = std::size_t(V.nx * V.ny);
        g.N = g.C * std::size_t(V.nz);
        for (std::size_t k = 0; k < g.C; ++k) V.column.push_back(std::int32_t(k)), V.xy.push_back(std::int32_t(k));
        V.state.assign(g.N, 2);
        for (int z = 1; z <= 7; ++z)
            for (int y = 1; y <= 9; ++y)
                for (int x = 1; x <= 29; ++x)
                    if (x != 15 || (y == 5 && z == 4)) V.state[V.index(x, y, z)] = 1;
        g.link_columns();
    }
};

}  // namespace

TEST(Rooms, Step2TheClearanceIsTheDistanceToTheNearestNonFreeVoxel) {
    TwoBoxes b;
    const rooms::detail::Clearance dist = rooms::detail::distance_transform(b.g);
    EXPECT_NEAR(dist[b.V.index(7, 5, 4)], 0.4, 1e-6);   // 4 voxels to the floor and to the ceiling
    EXPECT_NEAR(dist[b.V.index(15, 5, 4)], 0.1, 1e-6);  // the hole: beside the wall
    EXPECT_NEAR(dist[b.V.index(2, 2, 1)], 0.1, 1e-6);
    EXPECT_EQ(dist[b.V.index(15, 2, 4)], 0.0f);         // the wall
}

TEST(Rooms, Steps3To5TwoBoxesAreTwoSeedsAndTheFrontsMeetAtTheHole) {
    TwoBoxes b;
    const rooms::detail::Clearance dist = rooms::detail::distance_transform(b.g);
    RoomParams p;
    p.min_volume_m3 = 0.01;
    rooms::detail::Seeds seeds = rooms::detail::seed_rooms(b.g, dist, {}, p, 0.2);
    EXPECT_EQ(seeds.count, 2);
    EXPECT_GT(seeds.spheres, 2u);
    b.V.label = std::move(seeds.label);
    rooms::detail::grow(b.g, dist, b.V.label);
    const int left = b.V.label[b.V.index(7, 5, 4)], right = b.V.label[b.V.index(23, 5, 4)];
    EXPECT_GT(left, 0);
    EXPECT_GT(right, 0);
    EXPECT_NE(left, right);
    for (int z = 1; z <= 7; ++z)
        for (int y = 1; y <= 9; ++y)
            for (int x = 1; x <= 29; ++x) {
                if (x == 15) continue;  // the hole
                EXPECT_EQ(b.V.label[b.V.index(x, y, z)], x < 15 ? left : right) << x << " " << y << " " << z;
            }
    // Where they touch: at the hole only, a voxel's face or two.
    const rooms::detail::Contacts ct = rooms::detail::contacts(b.g);
    ASSERT_EQ(ct.size(), 1u);
    EXPECT_EQ(ct.begin()->first, std::make_pair(std::min(left, right), std::max(left, right)));
    EXPECT_LE(ct.begin()->second.pts.size(), 2u);
}

TEST(Rooms, RenumberingNamesRoomsInTheOrderOfTheirFirstVoxel) {
    rooms::detail::Labels label{0, 7, 7, 3, 0, 9, 3};
    rooms::detail::LabelSets sets(10);
    sets.join(9, 7);
    EXPECT_EQ(rooms::detail::renumber(label, [&](int l) { return sets.find(l); }), 3);
    EXPECT_EQ(label, (rooms::detail::Labels{0, 1, 1, 2, 0, 1, 2}));
}
