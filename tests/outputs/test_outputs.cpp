// Outlines, and the exports read back by the tools users open them with (GDAL/OGR as in QGIS, xmllint).
#include "indoormap/core/outline.hpp"
#include "indoormap/outputs/outputs.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

using namespace indoormap;
using namespace indoormap::outputs;

namespace {

std::string capture(const std::string& cmd) {
    std::string out;
    if (FILE* p = popen(cmd.c_str(), "r")) {
        char buf[4096];
        while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
        pclose(p);
    }
    return out;
}

bool have(const char* tool) { return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0; }

// A small building by hand: two rooms (one with a pillar hole), a door between them, a graph through it.
struct Scene {
    std::vector<StoreyInfo> storeys;
    std::vector<FloorPlan> plans;
    RoomSegmentation rooms;
    NavGraph graph;
    Scene() {
        StoreyInfo s;
        s.floor_z = 0;
        s.ceiling_z = 2.6;
        s.z_min = -0.3;
        s.z_max = 3;
        storeys.push_back(s);
        FloorPlan fp;
        for (auto [a, b] : {std::pair{Eigen::Vector2d(0, 0), Eigen::Vector2d(8, 0)}, {Eigen::Vector2d(8, 0), Eigen::Vector2d(8, 4)},
                            {Eigen::Vector2d(8, 4), Eigen::Vector2d(0, 4)}, {Eigen::Vector2d(0, 4), Eigen::Vector2d(0, 0)},
                            {Eigen::Vector2d(4, 0), Eigen::Vector2d(4, 4)}}) {
            WallSegment w;
            w.id = int(fp.walls.size()) + 1;
            w.a = a;
            w.b = b;
            fp.walls.push_back(w);
        }
        plans.push_back(fp);
        RoomVolume& V = rooms.volume;
        V.voxel = 0.1;
        V.nx = 80;
        V.ny = 40;
        V.nz = 26;
        V.label.assign(std::size_t(V.nx) * std::size_t(V.ny) * std::size_t(V.nz), 0);
        for (int z = 1; z < 25; ++z)
            for (int y = 1; y < 39; ++y)
                for (int x = 1; x < 79; ++x) {
                    if (x == 40) continue;                              // the wall between the rooms
                    if (x >= 15 && x < 20 && y >= 15 && y < 20) continue;  // a pillar in room 1
                    V.label[V.index(x, y, z)] = x < 40 ? 1 : 2;
                }
        for (int id : {1, 2}) {
            RoomInfo r;
            r.id = id;
            r.storeys = {0};
            r.floor_area_m2 = 14;
            r.centroid = {id == 1 ? 2.0 : 6.0, 2.0, 1.2};
            rooms.rooms.push_back(r);
        }
        DoorInfo d;
        d.id = 1;
        d.room_a = 1;
        d.room_b = 2;
        d.centre = {4, 2, 1};
        d.width_m = 0.9;
        d.height_m = 2;
        rooms.doors.push_back(d);
        for (double x : {2.0, 4.0, 6.0}) {
            NavNode n;
            n.id = int(graph.nodes.size()) + 1;
            n.position = {x, 2, 0};
            n.room = x < 4 ? 1 : x > 4 ? 2 : 0;
            n.kind = x == 4 ? "door" : "end";
            graph.nodes.push_back(n);
        }
        for (int i = 0; i < 2; ++i) {
            NavLink l;
            l.id = i + 1;
            l.a = i;
            l.b = i + 1;
            l.polyline = {graph.nodes[std::size_t(i)].position, graph.nodes[std::size_t(i + 1)].position};
            l.length_m = 2;
            graph.links.push_back(l);
        }
    }
};

}  // namespace

TEST(Outline, SquareWithHoleIsOnePolygonWithOneHole) {
    // 6 × 6 block with a 2 × 2 hole; cell 0.5 m.
    std::vector<std::int32_t> L(36, 1);
    for (int y = 2; y < 4; ++y)
        for (int x = 2; x < 4; ++x) L[std::size_t(y * 6 + x)] = 0;
    const auto out = label_outlines(L, 6, 6, {10, 20}, 0.5);
    ASSERT_EQ(out.size(), 1u);
    const auto& mp = out.at(1);
    ASSERT_EQ(mp.size(), 1u);
    ASSERT_EQ(mp[0].holes.size(), 1u);
    EXPECT_EQ(mp[0].outer.size(), 4u);  // collinear vertices dropped
    EXPECT_NEAR(signed_area(mp[0].outer), 9.0, 1e-9);
    EXPECT_NEAR(signed_area(mp[0].holes[0]), -1.0, 1e-9);
    EXPECT_NEAR(mp[0].outer[0].x(), 10.0, 1e-9);
}

TEST(Outline, CornerTouchingCellsGiveSeparateSimpleRings) {
    // Two cells touching at one corner, and an L of another label.
    std::vector<std::int32_t> L{1, 0, 2,
                                0, 1, 2,
                                2, 2, 2};
    const auto out = label_outlines(L, 3, 3, {0, 0}, 1);
    ASSERT_EQ(out.at(1).size(), 2u);
    for (const auto& p : out.at(1)) EXPECT_NEAR(signed_area(p.outer), 1.0, 1e-9);
    ASSERT_EQ(out.at(2).size(), 1u);
    EXPECT_EQ(out.at(2)[0].outer.size(), 6u);
    EXPECT_NEAR(signed_area(out.at(2)[0].outer), 5.0, 1e-9);
}

TEST(Outputs, RoomFootprintsFollowTheLabelVolume) {
    Scene s;
    const auto fp = room_footprints(s.rooms.volume, 0.2, 2.0);
    ASSERT_EQ(fp.size(), 2u);
    ASSERT_EQ(fp.at(1).size(), 1u);
    EXPECT_EQ(fp.at(1)[0].holes.size(), 1u);  // the pillar
    EXPECT_NEAR(signed_area(fp.at(1)[0].outer) + signed_area(fp.at(1)[0].holes[0]), 3.9 * 3.8 - 0.25, 1e-6);
    EXPECT_NEAR(signed_area(fp.at(2)[0].outer), 3.8 * 3.8, 1e-6);
}

namespace {

// A dense volume of 0.1 m voxels at the origin, every voxel unknown and of no room.
RoomVolume unknown_volume(int nx, int ny, int nz) {
    RoomVolume V;
    V.voxel = 0.1;
    V.nx = nx, V.ny = ny, V.nz = nz;
    V.label.assign(std::size_t(nx) * std::size_t(ny) * std::size_t(nz), 0);
    V.state.assign(V.label.size(), 0);
    return V;
}

// Two rooms of 2 m x 3 m free columns side by side (0.1 m voxels), parted by a wall one column thick at x 2.2-2.3
// and closed by occupied columns around (x 0.1-0.2, y 0.1-0.2 and 3.2-3.3), but for the east room's east side.
RoomVolume two_rooms_and_a_wall() {
    RoomVolume V = unknown_volume(50, 34, 25);
    for (int z = 0; z < V.nz; ++z)
        for (int y = 1; y <= 32; ++y)
            for (int x = 1; x <= 42; ++x) {
                const bool wall = y == 1 || y == 32 || x == 1 || x == 22;
                if (wall) V.state[V.index(x, y, z)] = 2;
                else if (x <= 21) V.label[V.index(x, y, z)] = 1, V.state[V.index(x, y, z)] = 1;
                else if (x <= 42) V.label[V.index(x, y, z)] = 2, V.state[V.index(x, y, z)] = 1;
            }
    return V;
}

Eigen::AlignedBox2d outer_box(const MultiPolygon& mp) {
    Eigen::AlignedBox2d b;
    for (const auto& poly : mp)
        for (const auto& q : poly.outer) b.extend(q);
    return b;
}

}  // namespace

TEST(Outputs, RoomFootprintsSpanGapsBetweenRayFans) {
    // A 6 m x 3 m room far from its scanner: free space known in fans, with an unknown stripe 0.4 m wide
    // between two of them and one 1.2 m wide further on, and an occupied pillar. The narrow stripe lies
    // between columns of the room and is the room's; the wide one, the pillar and the unseen outside are not.
    // The room's edge at the pillar lies half a column into it, where its surface is expected.
    RoomVolume V = unknown_volume(70, 40, 25);
    for (int z = 0; z < V.nz; ++z)
        for (int y = 0; y < 30; ++y)
            for (int x = 0; x < 60; ++x) {
                const bool narrow = x >= 20 && x < 24, wide = x >= 36 && x < 48, pillar = x >= 10 && x < 13 && y >= 10 && y < 13;
                if (pillar) V.state[V.index(x, y, z)] = 2;
                else if (!narrow && !wide) V.label[V.index(x, y, z)] = 1, V.state[V.index(x, y, z)] = 1;
            }
    const auto fp = room_footprints(V, 0.2, 2.0);
    ASSERT_EQ(fp.at(1).size(), 2u);  // the wide stripe still parts it
    double area = 0;
    std::size_t holes = 0;
    for (const auto& poly : fp.at(1)) {
        area += signed_area(poly.outer);
        for (const auto& h : poly.holes) area += signed_area(h), ++holes;
    }
    EXPECT_EQ(holes, 1u);  // the pillar: its surface half a column inside its 0.3 m of occupied columns
    EXPECT_NEAR(area, (3.6 + 1.2) * 3.0 - 0.2 * 0.2, 1e-6);  // the narrow stripe filled, not the wide one; edges at unknown space stay
}

TEST(Outputs, RoomFootprintsReachTheirWallsSurfaces) {
    // Two rooms of 2 m x 3 m free columns side by side, parted by a wall one column (0.1 m) thick and closed
    // by occupied columns around: each footprint reaches half a column into its walls (the expected surface),
    // 2.1 m x 3.1 m, and the two meet in the middle of the wall they share without overlapping. An edge at
    // unknown space (the east room's east side, a window) stays at the last free column.
    RoomVolume V = two_rooms_and_a_wall();
    const auto fp = room_footprints(V, 0.2, 2.0);
    const auto west = outer_box(fp.at(1)), east = outer_box(fp.at(2));
    EXPECT_NEAR(west.min().x(), 0.15, 1e-9);  // half into the wall at x 0.1-0.2
    EXPECT_NEAR(west.max().x(), 2.25, 1e-9);  // to the middle of the shared wall at x 2.2-2.3
    EXPECT_NEAR(east.min().x(), 2.25, 1e-9);
    EXPECT_NEAR(east.max().x(), 4.3, 1e-9);   // unknown beyond: the last free column's edge
    EXPECT_NEAR(west.min().y(), 0.15, 1e-9);
    EXPECT_NEAR(west.max().y(), 3.25, 1e-9);
}

TEST(Outputs, RoomFootprintsStopAtTheWallSurfacesTheirPointsShow) {
    // The two rooms of the test above, with the points their walls returned (RoomVolume::surface): the west
    // wall's face at x 0.19 (0.9 into its column), the shared wall's faces at x 2.21 and 2.29, the south wall's
    // face at y 0.12. Each footprint edge lies within a quarter column (0.025 m) of its face; halves of
    // columns put them 0.04 m off, into the walls.
    RoomVolume V = two_rooms_and_a_wall();
    std::array<std::uint8_t, 16> none{};
    std::fill(none.begin(), none.begin() + 4, 255);
    std::fill(none.begin() + 8, none.begin() + 12, 255);
    V.surface.assign(std::size_t(V.nx) * std::size_t(V.ny), none);
    auto face_x = [&](int x, int y, std::initializer_list<double> at) {  // points at these fractions of the column in x
        auto& s = V.surface[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)];
        for (int r = 0; r < 4; ++r)
            for (const double u : at) {
                s[std::size_t(r)] = std::min<std::uint8_t>(s[std::size_t(r)], std::uint8_t(u * 256));
                s[std::size_t(4 + r)] = std::max<std::uint8_t>(s[std::size_t(4 + r)], std::uint8_t(u * 256));
            }
    };
    for (int y = 2; y <= 31; ++y) face_x(1, y, {0.9}), face_x(22, y, {0.1, 0.9});
    for (int x = 2; x <= 42; ++x) {
        auto& s = V.surface[std::size_t(1) * std::size_t(V.nx) + std::size_t(x)];
        for (int q = 0; q < 4; ++q) s[std::size_t(8 + q)] = s[std::size_t(12 + q)] = std::uint8_t(0.2 * 256);
    }
    const auto fp = room_footprints(V, 0.2, 2.0);
    const auto west = outer_box(fp.at(1)), east = outer_box(fp.at(2));
    EXPECT_NEAR(west.min().x(), 0.19, 0.025);
    EXPECT_NEAR(west.max().x(), 2.21, 0.025);
    EXPECT_NEAR(east.min().x(), 2.29, 0.025);
    EXPECT_NEAR(west.min().y(), 0.12, 0.025);
    EXPECT_NEAR(east.min().y(), 0.12, 0.025);
    EXPECT_NEAR(west.max().y(), 3.25, 1e-9);  // no points in the north wall's columns: half into it
}

TEST(Outputs, DxfOpensInGdalWithLayersPerStorey) {
    if (!have("ogrinfo")) GTEST_SKIP() << "ogrinfo (gdal-bin) not installed";
    test::TempDir d;
    Scene s;
    write_dxf(d / "b.dxf", s.storeys, s.plans, &s.rooms, &s.graph);
    const std::string info = capture("ogrinfo -ro -al -q " + (d / "b.dxf").string() + " 2>&1");
    auto count = [&](const std::string& what) {
        std::size_t n = 0;
        for (std::size_t at = 0; (at = info.find(what, at)) != std::string::npos; at += what.size()) ++n;
        return n;
    };
    EXPECT_EQ(count("Layer (String) = S0_WALLS"), 5u) << info.substr(0, 2000);
    EXPECT_EQ(count("Layer (String) = S0_ROOMS"), 3u);  // two outlines and the pillar's hole
    EXPECT_EQ(count("Layer (String) = S0_NAVGRAPH"), 2u);
    EXPECT_EQ(count("Layer (String) = S0_DOORS"), 1u);
    EXPECT_EQ(info.find("ERROR"), std::string::npos) << info.substr(0, 2000);
}

TEST(Outputs, IndoorGmlIsWellFormedWithCellsStatesAndTransitions) {
    if (!have("xmllint")) GTEST_SKIP() << "xmllint (libxml2-utils) not installed";
    test::TempDir d;
    Scene s;
    write_indoorgml(d / "b.gml", s.storeys, s.rooms, s.graph);
    const std::string f = (d / "b.gml").string();
    ASSERT_EQ(std::system(("xmllint --noout " + f).c_str()), 0);
    auto xpath = [&](const std::string& q) {
        std::string s = capture("xmllint --xpath \"" + q + "\" " + f + " 2>/dev/null");
        while (!s.empty() && s.back() == '\n') s.pop_back();
        return s;
    };
    EXPECT_EQ(xpath("count(//*[local-name()='CellSpace'])"), "2");
    EXPECT_EQ(xpath("count(//*[local-name()='State'])"), "3");
    EXPECT_EQ(xpath("count(//*[local-name()='Transition'])"), "2");
    EXPECT_EQ(xpath("count(//*[local-name()='Transition']/*[local-name()='connects'])"), "4");
    // Duality both ways: a room's cell names a state that names the cell back.
    EXPECT_EQ(xpath("string(//*[local-name()='CellSpace'][@*[local-name()='id']='C1']/*[local-name()='duality']/@*[local-name()='href'])"), "#S1");
    EXPECT_EQ(xpath("string(//*[local-name()='State'][@*[local-name()='id']='S1']/*[local-name()='duality']/@*[local-name()='href'])"), "#C1");
    EXPECT_EQ(xpath("count(//*[local-name()='CellSpace'][1]//*[local-name()='interior'])"), "1");  // the pillar
}

TEST(Outputs, RoomsGeojsonOpensInGdal) {
    if (!have("ogrinfo")) GTEST_SKIP() << "ogrinfo (gdal-bin) not installed";
    test::TempDir d;
    Scene s;
    PointCloud pts;
    s.rooms.point_room.clear();
    write_rooms(d.path(), pts, s.storeys, s.rooms);
    const std::string info = capture("ogrinfo -ro -al -so " + (d / "rooms.geojson").string() + " 2>&1");
    EXPECT_NE(info.find("Feature Count: 2"), std::string::npos) << info;
    EXPECT_NE(info.find("Multi Polygon"), std::string::npos) << info;
}
