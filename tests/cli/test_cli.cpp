// The indoormap binary as a user runs it: exit codes, one-line errors, JSON output.
#include "indoormap/io/cloud_io.hpp"

#include "cli_run.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace indoormap;

namespace {

using test::lines;
using test::run_indoormap;
using test::slurp;

}  // namespace

TEST(Cli, VersionAndHelp) {
    test::TempDir d;
    auto r = run_indoormap("--version", d);
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("indoormap "), std::string::npos);
    r = run_indoormap("--help", d);
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("info"), std::string::npos);
}

TEST(Cli, BadUsageExitsWith2) {
    test::TempDir d;
    EXPECT_EQ(run_indoormap("", d).code, 2);
    EXPECT_EQ(run_indoormap("frobnicate", d).code, 2);
    EXPECT_EQ(run_indoormap("info", d).code, 2);  // no files
    EXPECT_EQ(run_indoormap("--threads -3 info x.ply", d).code, 2);
}

TEST(Cli, InfoJsonReportsPointsFieldsAndViewpoint) {
    test::TempDir d;
    io::WriteOptions w;
    w.viewpoint = Viewpoint{{1, 2, 1.5}, Eigen::Quaterniond::Identity()};
    io::write_cloud(d / "a.ply", test::random_cloud(1234), w);
    const auto r = run_indoormap("info --json " + (d / "a.ply").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["points"], 1234);
    EXPECT_EQ(j["viewpoints"], 1);
    EXPECT_EQ(j["scans"][0]["viewpoint"][1], 2.0);
    const auto fields = j["fields"].get<std::vector<std::string>>();
    EXPECT_NE(std::find(fields.begin(), fields.end(), "label"), fields.end());
}

TEST(Cli, EachBadInputGivesOneLineAndExit1) {
    test::TempDir d;
    std::ofstream(d / "empty.ply").close();
    std::ofstream(d / "junk.las") << "not a las file at all";
    std::ofstream(d / "a.laz") << "LASF";
    std::ofstream(d / "nan.xyz") << "1 2 3\nnan 1 1\n";
    std::ofstream(d / "a.e57") << "ASTM-E57";
    std::ofstream(d / "a.foo") << "1 2 3\n";
    for (const std::string f : {"missing.ply", "empty.ply", "junk.las", "a.laz", "nan.xyz", "a.e57", "a.foo"}) {
        const auto r = run_indoormap("info " + (d / f).string(), d);
        EXPECT_EQ(r.code, 1) << f;
        EXPECT_EQ(lines(r.err), 1u) << f << ": " << r.err;
        EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
    }
    EXPECT_EQ(run_indoormap("info --drop-invalid " + (d / "nan.xyz").string(), d).code, 0);
}

// A LAS file whose header's z scale or offset was corrupted: its points kilometres apart in height, or
// kilometres above the other scans' (or, with a corrupted y scale, farther apart than the Earth is wide). Bad input (exit 1, one line naming the file), never bad usage; `info`
// still describes it and says why it has no storey guess.
TEST(Cli, ACloudTooTallOrWideIsBadInputNamingItsFile) {
    test::TempDir d;
    io::write_cloud(d / "good.las", test::random_cloud(3000));
    auto patch = [&](const std::string& name, std::size_t at, double factor, double add) {
        std::ifstream f(d / "good.las", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        double v;
        std::memcpy(&v, bytes.data() + at, 8);
        v = v * factor + add;
        std::memcpy(bytes.data() + at, &v, 8);
        std::ofstream(d / name, std::ios::binary) << bytes;
    };
    patch("tall.las", 131 + 16, 1e4, 0);      // z scale 0.001 -> 10: 10 m of points span 100 km
    patch("shifted.las", 155 + 16, 1, 1e7);   // z offset + 10,000 km
    patch("wide.las", 131 + 8, 1e8, 0);       // y scale 0.001 -> 1e5: 10 m of points span 10^6 km
    const std::string tall = (d / "tall.las").string(), good = (d / "good.las").string(), shifted = (d / "shifted.las").string();

    for (const std::string cmd : {"run", "walls", "rooms", "navgraph", "preprocess"}) {
        const auto out = d / ("out_" + cmd);
        auto r = run_indoormap("-q " + cmd + " " + tall + " --out " + out.string(), d);
        EXPECT_EQ(r.code, 1) << cmd << ": " << r.err;
        EXPECT_EQ(lines(r.err), 1u) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find("tall.las: "), std::string::npos) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find("in height"), std::string::npos) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find("z scale or offset"), std::string::npos) << cmd << ": " << r.err;
        EXPECT_FALSE(std::filesystem::exists(out)) << cmd << ": an output folder was left";
        // Among several scans, the one out of the others' range is named, the others are not.
        r = run_indoormap("-q " + cmd + " " + good + " " + shifted + " --out " + out.string(), d);
        EXPECT_EQ(r.code, 1) << cmd << ": " << r.err;
        EXPECT_EQ(lines(r.err), 1u) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find("shifted.las: "), std::string::npos) << cmd << ": " << r.err;
        EXPECT_EQ(r.err.find("good.las"), std::string::npos) << cmd << ": " << r.err;
        EXPECT_FALSE(std::filesystem::exists(out)) << cmd << ": an output folder was left";
        // Too wide is the same (the voxel grids would call it bad usage).
        r = run_indoormap("-q " + cmd + " " + (d / "wide.las").string() + " --out " + out.string(), d);
        EXPECT_EQ(r.code, 1) << cmd << ": " << r.err;
        EXPECT_EQ(lines(r.err), 1u) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find("wide.las: "), std::string::npos) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find("y scale or offset"), std::string::npos) << cmd << ": " << r.err;
        EXPECT_FALSE(std::filesystem::exists(out)) << cmd << ": an output folder was left";
    }
    // The memory estimate does not get there first (it would call a wrong file bad usage).
    auto r = run_indoormap("-q run " + tall + " --memory-limit 0.5 --out " + (d / "m").string(), d);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("tall.las: "), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d / "m"));

    r = run_indoormap("info " + tall, d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_NE(r.out.find("points:      3000"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("bounds:"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("storeys:     no guess: " + tall + ": "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("z scale or offset"), std::string::npos) << r.out;
    r = run_indoormap("info --json " + good + " " + shifted, d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["points"], 6000);
    EXPECT_GT(j["bounds"]["max"][2].get<double>() - j["bounds"]["min"][2].get<double>(), 9e6);
    EXPECT_TRUE(j["storeys_guess"].empty());
    const std::string why = j["no_storey_guess"].get<std::string>();
    EXPECT_EQ(why.rfind(shifted + ": ", 0), 0u) << why;
    EXPECT_EQ(why.find("good.las"), std::string::npos) << why;
    // A cloud of ordinary height has no such note.
    r = run_indoormap("info --json " + good, d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(nlohmann::json::parse(r.out).contains("no_storey_guess"));
}

TEST(Cli, ApartmentInfo) {
    INDOORMAP_REQUIRE_SHARED(dir, "a1-apartment");
    test::TempDir d;
    const auto r = run_indoormap("info --json " + (dir / "scan*.pcd").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["points"], 561113);
    EXPECT_EQ(j["viewpoints"], 16);
    ASSERT_EQ(j["storeys_guess"].size(), 1u);
    EXPECT_NEAR(j["storeys_guess"][0]["floor_z"].get<double>(), -1.73, 0.03);
}

TEST(Cli, SynthWritesADatasetAndRefusesANonEmptyFolder) {
    test::TempDir d;
    const std::string out = (d / "ds").string();
    auto r = run_indoormap("synth --preset apartment --points 20000 --out " + out, d);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"scan_001.ply", "viewpoints.json", "truth.json", "truth_walls.geojson", "truth_rooms.geojson", "plan_0.png"})
        EXPECT_TRUE(std::filesystem::exists(d / "ds" / f)) << f;
    r = run_indoormap("synth --preset apartment --points 20000 --out " + out, d);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("not empty"), std::string::npos) << r.err;
    EXPECT_EQ(run_indoormap("synth --preset castle --out " + out, d).code, 2);
    r = run_indoormap("info --json " + out + "/scan_*.ply", d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["viewpoints"], j["scans"].size());
}

TEST(Cli, PreprocessWritesCleanedCloudAndStoreysAndRejectsBadParameters) {
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --points 30000 --no-render --out " + (d / "in").string(), d).code, 0);
    const std::string in = (d / "in").string() + "/scan_*.ply";
    auto r = run_indoormap("preprocess " + in + " --out " + (d / "out").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(d / "out" / "cleaned.ply"));
    const auto st = nlohmann::json::parse(slurp(d / "out" / "storeys.json"));
    EXPECT_EQ(st["storeys"].size(), 1u);
    EXPECT_NE(r.out.find("outliers"), std::string::npos);
    for (const std::string bad : {"--sor-k 0", "--mls-radius -1", "--voxel 1000", "--sor-alpha -2"}) {
        r = run_indoormap("preprocess " + in + " --overwrite " + bad + " --out " + (d / "out").string(), d);
        EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
    }
}

TEST(Cli, WallsThenEvalWalls) {
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --seed 2 --points 150000 --no-render --out " + (d / "in").string(), d).code, 0);
    auto r = run_indoormap("walls " + (d / "in").string() + "/scan_*.ply --out " + (d / "w").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"walls.geojson", "rooms_from_walls.geojson", "openings.geojson", "floorplan.png", "floorplan.svg"})
        EXPECT_TRUE(std::filesystem::exists(d / "w" / f)) << f;
    r = run_indoormap("eval walls --json --truth " + (d / "in" / "truth.json").string() + " " + (d / "w").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GE(j["completeness"].get<double>(), 0.9);
    EXPECT_GE(j["correctness"].get<double>(), 0.9);
    EXPECT_EQ(run_indoormap("eval walls --truth " + (d / "nothing.json").string() + " " + (d / "w").string(), d).code, 1);
}

TEST(Cli, RoomsWritesItsOutputs) {
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --seed 3 --points 100000 --no-render --out " + (d / "in").string(), d).code, 0);
    const auto r = run_indoormap("rooms " + (d / "in").string() + "/scan_*.ply --out " + (d / "r").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"rooms.json", "rooms.geojson", "doors.geojson", "rooms.ply", "rooms.vdb", "rooms_0.png"})
        EXPECT_TRUE(std::filesystem::exists(d / "r" / f)) << f;
    const auto j = nlohmann::json::parse(slurp(d / "r" / "rooms.json"));
    EXPECT_FALSE(j["rooms"].empty());
    EXPECT_EQ(run_indoormap("rooms " + (d / "in").string() + "/scan_*.ply --door-width -1 --overwrite --out " + (d / "r").string(), d).code, 2);
}

TEST(Cli, NavgraphThenRoute) {
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --seed 1 --points 150000 --no-render --out " + (d / "in").string(), d).code, 0);
    auto r = run_indoormap("navgraph " + (d / "in").string() + "/scan_*.ply --out " + (d / "n").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"navgraph.geojson", "navgraph.json", "navgraph.graphml", "walkable_0.png"})
        EXPECT_TRUE(std::filesystem::exists(d / "n" / f)) << f;
    const auto g = nlohmann::json::parse(slurp(d / "n" / "navgraph.json"));
    ASSERT_GE(g["nodes"].size(), 2u);
    const auto& a = g["nodes"][0]["position"];
    const auto& b = g["nodes"][g["nodes"].size() - 1]["position"];
    const std::string from = std::to_string(a[0].get<double>()) + "," + std::to_string(a[1].get<double>()) + "," + std::to_string(a[2].get<double>());
    const std::string to = std::to_string(b[0].get<double>()) + "," + std::to_string(b[1].get<double>()) + "," + std::to_string(b[2].get<double>());
    r = run_indoormap("route --graph " + (d / "n").string() + " --from " + from + " --to " + to, d);
    if (r.code == 0) {
        const auto route = nlohmann::json::parse(r.out);
        EXPECT_EQ(route["type"], "FeatureCollection");
        EXPECT_GT(route["features"][0]["properties"]["length_m"].get<double>(), 0.0);
    } else {
        EXPECT_EQ(r.code, 1);  // the two nodes may lie in parts the network does not join
    }
    EXPECT_EQ(run_indoormap("route --graph " + (d / "n").string() + " --from 1,2 --to 3,4,5", d).code, 2);
}

TEST(Cli, RunWritesEveryStageAndExportAndRefusesToOverwrite) {
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --seed 2 --points 150000 --no-render --out " + (d / "in").string(), d).code, 0);
    const std::string in = (d / "in").string() + "/scan_*.ply";
    auto r = run_indoormap("-q run " + in + " --out " + (d / "o").string() + " --json", d);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"walls.geojson", "rooms_from_walls.geojson", "openings.geojson", "floorplan.png", "floorplan.svg", "rooms.json",
                          "rooms.geojson", "doors.geojson", "rooms.ply", "rooms.vdb", "navgraph.geojson", "navgraph.json", "navgraph.graphml",
                          "storeys.json", "classes.ply", "classes.las", "building.dxf", "building.gml", "building.ifc", "report.html", "summary.json"})
        EXPECT_TRUE(std::filesystem::exists(d / "o" / f)) << f;
    const auto summary = nlohmann::json::parse(r.out);
    EXPECT_EQ(summary["storeys"], 1);
    EXPECT_GE(summary["rooms"].get<int>(), 3);
    EXPECT_EQ(summary["stages"].size(), 7u);
    // The stages share ids: graph nodes stand in rooms, and every room with nodes reaches every other.
    const auto g = nlohmann::json::parse(slurp(d / "o" / "navgraph.json"));
    std::size_t in_room = 0;
    for (const auto& n : g["nodes"]) in_room += n["room"].get<int>() > 0;
    EXPECT_GT(in_room, g["nodes"].size() / 2);
    std::vector<int> parent(g["nodes"].size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = int(i);
    auto find = [&](int i) {
        while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)];
        return i;
    };
    for (const auto& l : g["links"]) parent[std::size_t(find(l["from"].get<int>() - 1))] = find(l["to"].get<int>() - 1);
    std::map<int, int> component_of_room;
    for (std::size_t i = 0; i < parent.size(); ++i)
        if (const int room = g["nodes"][i]["room"].get<int>(); room > 0) component_of_room[room] = find(int(i));
    std::set<int> components;
    for (const auto& [room, c] : component_of_room) components.insert(c);
    EXPECT_EQ(components.size(), 1u) << "rooms in " << components.size() << " unconnected parts of the graph";
    // Labelled LAS: classification codes from the documented set.
    const auto las = io::read_cloud(d / "o" / "classes.las");
    std::set<int> codes(las.cloud.classification.begin(), las.cloud.classification.end());
    for (int c : codes) EXPECT_TRUE(c == 1 || (c >= 64 && c <= 69)) << c;
    EXPECT_TRUE(codes.count(64) && codes.count(66));  // floor and walls
    ASSERT_NE(las.cloud.find_field("room"), nullptr);
    // --laz: the same labelled points as classes.laz instead of classes.las, a fraction of its size.
    ASSERT_EQ(run_indoormap("-q run " + in + " --out " + (d / "z").string() + " --laz", d).code, 0);
    EXPECT_FALSE(std::filesystem::exists(d / "z" / "classes.las"));
    const auto laz = io::read_cloud(d / "z" / "classes.laz");
    ASSERT_EQ(laz.cloud.size(), las.cloud.size());
    EXPECT_TRUE(std::equal(laz.cloud.classification.begin(), laz.cloud.classification.end(), las.cloud.classification.begin()));
    EXPECT_TRUE(std::equal(laz.cloud.x.begin(), laz.cloud.x.end(), las.cloud.x.begin()));
    EXPECT_LT(std::filesystem::file_size(d / "z" / "classes.laz"), std::filesystem::file_size(d / "o" / "classes.las") / 2);
    // Routes with alternatives between the two nodes in rooms farthest apart: shortest first, each at least
    // as long.
    std::size_t fa = 0, fb = 0;
    double far = -1;
    for (std::size_t i = 0; i < g["nodes"].size(); ++i)
        for (std::size_t j = 0; j < g["nodes"].size(); ++j) {
            if (g["nodes"][i]["room"].get<int>() <= 0 || g["nodes"][j]["room"].get<int>() <= 0) continue;
            const auto &p = g["nodes"][i]["position"], &q = g["nodes"][j]["position"];
            const double dd = std::hypot(p[0].get<double>() - q[0].get<double>(), p[1].get<double>() - q[1].get<double>());
            if (dd > far) far = dd, fa = i, fb = j;
        }
    auto point = [&](std::size_t i) {
        const auto& p = g["nodes"][i]["position"];
        return std::to_string(p[0].get<double>()) + "," + std::to_string(p[1].get<double>()) + "," + std::to_string(p[2].get<double>());
    };
    r = run_indoormap("route --graph " + (d / "o").string() + " --from " + point(fa) + " --to " + point(fb) + " --alternatives 3", d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto routes = nlohmann::json::parse(r.out)["features"];
    ASSERT_GE(routes.size(), 1u);
    for (std::size_t k = 0; k < routes.size(); ++k) {
        EXPECT_EQ(routes[k]["properties"]["rank"], k + 1);
        EXPECT_GE(routes[k]["properties"]["length_m"].get<double>() + 1e-9, far - 0.1);
        if (k) {
            EXPECT_GE(routes[k]["properties"]["length_m"].get<double>() + 1e-9, routes[k - 1]["properties"]["length_m"].get<double>());
        }
    }
    // A memory limit the run cannot keep is refused before the work, with one line and no output.
    r = run_indoormap("-q run " + in + " --memory-limit 0.05 --out " + (d / "m").string(), d);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("--memory-limit"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(d / "m" / "summary.json"));
    // A second run into the same folder is refused unless --overwrite.
    r = run_indoormap("-q run " + in + " --out " + (d / "o").string(), d);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("--overwrite"), std::string::npos);
}

TEST(Cli, ConfigDefaultsRoundTripAndBadConfigsAreOneLineErrors) {
    test::TempDir d;
    auto r = run_indoormap("config --defaults", d);
    ASSERT_EQ(r.code, 0);
    const auto j = nlohmann::json::parse(r.out, nullptr, true, /*ignore_comments=*/true);
    EXPECT_EQ(j["rooms"]["door_width_m"], 0.7);
    EXPECT_EQ(j["walls"]["slice_from_m"], 1.7);
    EXPECT_EQ(j["navigation"]["agent_radius_m"], 0.3);
    EXPECT_NE(r.out.find("// "), std::string::npos);
    {
        std::ofstream(d / "defaults.json") << r.out;
        std::ofstream(d / "bad.json") << "{\"rooms\": {\"door_widht_m\": 0.8}}";
        std::ofstream(d / "bad.yaml") << "rooms:\n  door_width_m: wide\n";
        std::ofstream(d / "ok.yaml") << "rooms:\n  door_width_m: 0.8\nnavigation:\n  agent_radius_m: 0.25\n";
    }
    ASSERT_EQ(run_indoormap("synth --preset apartment --seed 2 --points 60000 --no-render --out " + (d / "in").string(), d).code, 0);
    const std::string in = (d / "in").string() + "/scan_*.ply";
    r = run_indoormap("-q run " + in + " --config " + (d / "bad.json").string() + " --out " + (d / "o1").string(), d);
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("rooms.door_widht_m"), std::string::npos) << r.err;
    r = run_indoormap("-q run " + in + " --config " + (d / "bad.yaml").string() + " --out " + (d / "o2").string(), d);
    EXPECT_NE(r.code, 0);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    r = run_indoormap("-q run " + in + " --set rooms.nothing=1 --out " + (d / "o3").string(), d);
    EXPECT_EQ(r.code, 2);
    EXPECT_FALSE(std::filesystem::exists(d / "o1" / "report.html"));
    r = run_indoormap("-q run " + in + " --config " + (d / "ok.yaml").string() + " --set walls.seed=7 --out " + (d / "o4").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto s = nlohmann::json::parse(slurp(d / "o4" / "summary.json"));
    EXPECT_EQ(s["config"]["rooms"]["door_width_m"], 0.8);
    EXPECT_EQ(s["config"]["navigation"]["agent_radius_m"], 0.25);
    EXPECT_EQ(s["config"]["walls"]["seed"], 7);
    r = run_indoormap("-q run " + in + " --config " + (d / "defaults.json").string() + " --out " + (d / "o5").string(), d);
    EXPECT_EQ(r.code, 0) << r.err;
}

TEST(Cli, RunGivesTheSameFilesForAnyThreadCount) {
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --sensor mobile --seed 4 --points 80000 --no-render --out " + (d / "in").string(), d).code, 0);
    const std::string in = (d / "in").string() + "/scan.ply --trajectory " + (d / "in").string() + "/trajectory.txt";
    for (int t : {1, 2}) ASSERT_EQ(run_indoormap("-q --threads " + std::to_string(t) + " run " + in + " --out " + (d / ("t" + std::to_string(t))).string(), d).code, 0);
    for (const char* f : {"walls.geojson", "rooms.json", "rooms.geojson", "doors.geojson", "navgraph.json", "building.gml", "building.dxf",
                          "building.ifc", "classes.las", "storeys.json"})
        EXPECT_EQ(slurp(d / "t1" / f), slurp(d / "t2" / f)) << f;
}

TEST(Cli, AnInputOverMaxPointsRunsOnASampleAndLabelsEveryPoint) {
    // docs/streaming.md: the stages see an even sample of input.max_points; every input point is labelled and
    // exported in input order from a second pass over the file, whatever the thread count.
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --sensor mobile --seed 4 --points 200000 --no-render --out " + (d / "in").string(), d).code, 0);
    const std::string in = (d / "in").string() + "/scan.ply --trajectory " + (d / "in").string() + "/trajectory.txt";
    const std::string sample = " --set input.max_points=60000 --set input.chunk_points=30000";
    for (int t : {1, 2})
        ASSERT_EQ(run_indoormap("-q --threads " + std::to_string(t) + " run " + in + sample + " --out " + (d / ("t" + std::to_string(t))).string(), d).code, 0);
    const PointCloud input = io::read_cloud(d / "in" / "scan.ply").cloud;
    const PointCloud classes = io::read_cloud(d / "t1" / "classes.las").cloud, rooms = io::read_cloud(d / "t1" / "rooms.ply").cloud;
    ASSERT_EQ(classes.size(), input.size());
    ASSERT_EQ(rooms.size(), input.size());
    for (std::size_t i = 0; i < input.size(); i += 7) {
        ASSERT_LT((classes.world(i) - input.world(i)).norm(), 0.001) << i;  // LAS keeps millimetres
        ASSERT_EQ(rooms.world(i), input.world(i)) << i;
    }
    // The points the stages did not see get their class as well as the sample's points do: the same share of
    // each truth class agrees (the sample: point g where floor((g + 1) m / n) > floor(g m / n)).
    const std::size_t n = input.size(), m = 60000;
    std::map<int, std::array<std::pair<std::size_t, std::size_t>, 2>> agree;  // truth class -> (matches, total) off / in the sample
    const std::map<int, int> expect{{1, 64}, {2, 65}, {3, 66}};
    for (std::size_t g = 0; g < n; ++g)
        if (auto it = expect.find(input.classification[g]); it != expect.end()) {
            auto& a = agree[it->first][(g + 1) * m / n > g * m / n];
            a.second++;
            a.first += classes.classification[g] == it->second;
        }
    for (const auto& [t, a] : agree) {
        const double off = double(a[0].first) / double(a[0].second), in_sample = double(a[1].first) / double(a[1].second);
        std::printf("truth class %d: %.3f of the points off the sample agree, %.3f in it\n", t, off, in_sample);
        EXPECT_NEAR(off, in_sample, 0.02) << "truth class " << t;
        EXPECT_GE(off, 0.7) << "truth class " << t;
    }
    const auto summary = nlohmann::json::parse(slurp(d / "t1" / "summary.json"));
    EXPECT_EQ(summary["points"].get<std::size_t>(), input.size());
    EXPECT_EQ(summary["stage_points"].get<std::size_t>(), 60000u);
    const auto eval = run_indoormap("eval rooms " + (d / "t1").string() + " --truth " + (d / "in" / "truth.json").string() + " --json", d);
    ASSERT_EQ(eval.code, 0) << eval.err;
    EXPECT_EQ(nlohmann::json::parse(eval.out)["recall"].get<double>(), 1.0);
    for (const char* f : {"classes.las", "classes.ply", "rooms.ply", "rooms.json", "navgraph.json"})
        EXPECT_EQ(slurp(d / "t1" / f), slurp(d / "t2" / f)) << f;
}

TEST(Cli, PreprocessGivesTheSameBytesWithOrWithoutAvx512) {
    // The neighbour search takes AVX-512 paths where the processor has them; the output must not depend on
    // it (on a processor without AVX-512 both runs take the plain path).
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset apartment --points 90000 --no-render --out " + (d / "in").string(), d).code, 0);
    const std::string in = (d / "in").string() + "/scan_*.ply";
    ASSERT_EQ(run_indoormap("-q preprocess " + in + " --out " + (d / "a").string(), d).code, 0);
    ASSERT_EQ(run_indoormap("-q preprocess " + in + " --out " + (d / "b").string(), d, "INDOORMAP_NO_AVX512=1").code, 0);
    EXPECT_EQ(slurp(d / "a" / "cleaned.ply"), slurp(d / "b" / "cleaned.ply"));
}

TEST(Cli, RunClassesAgreeWithTheSynthTruth) {
    // classes.las against the generator's per-point classes (docs/synth-truth.md): the share of each truth
    // class that gets our code (floor 64, ceiling 65, wall 66, stair 69).
    test::TempDir d;
    ASSERT_EQ(run_indoormap("synth --preset house --sensor tls --seed 1 --no-render --out " + (d / "in").string(), d).code, 0);
    ASSERT_EQ(run_indoormap("-q run " + (d / "in").string() + "/scan_*.ply --out " + (d / "o").string(), d).code, 0);
    std::vector<std::filesystem::path> scans;
    for (const auto& e : std::filesystem::directory_iterator(d / "in"))
        if (e.path().extension() == ".ply") scans.push_back(e.path());
    std::sort(scans.begin(), scans.end());
    std::vector<std::uint8_t> truth;
    for (const auto& f : scans) {
        const auto c = io::read_cloud(f).cloud;
        truth.insert(truth.end(), c.classification.begin(), c.classification.end());
    }
    const auto ours = io::read_cloud(d / "o" / "classes.las").cloud.classification;
    ASSERT_EQ(ours.size(), truth.size());
    std::map<int, std::pair<std::size_t, std::size_t>> agree;  // truth class -> (ours matches, total)
    const std::map<int, int> expect{{1, 64}, {2, 65}, {3, 66}, {9, 69}};
    for (std::size_t i = 0; i < truth.size(); ++i)
        if (auto it = expect.find(truth[i]); it != expect.end()) {
            agree[truth[i]].second++;
            agree[truth[i]].first += ours[i] == it->second;
        }
    auto share = [&](int t) { return double(agree[t].first) / double(std::max<std::size_t>(1, agree[t].second)); };
    EXPECT_GE(share(1), 0.9) << "floor";
    EXPECT_GE(share(2), 0.95) << "ceiling";
    EXPECT_GE(share(3), 0.85) << "wall";
    EXPECT_GE(share(9), 0.6) << "stair";
    std::printf("truth -> ours: floor %.3f, ceiling %.3f, wall %.3f, stair %.3f\n", share(1), share(2), share(3), share(9));
}

TEST(Cli, InfoOnAnE57FileListsItsScansWithTheirViewpoints) {
    test::TempDir d;
    PointCloud c = test::random_cloud(1000);
    io::WriteOptions o;
    Viewpoint a, b;
    a.position = {1, 2, 1.5};
    b.position = {-4, 3, 1.25};
    o.scans = {{"hall", a, 0, 600}, {"kitchen", b, 600, 1000}};
    io::write_cloud(d / "two.e57", c, o);
    auto r = run_indoormap("info --json " + (d / "two.e57").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["points"], 1000);
    EXPECT_EQ(j["viewpoints"], 2);
    ASSERT_EQ(j["scans"].size(), 2u);
    EXPECT_EQ(j["scans"][0]["name"], "hall");
    EXPECT_EQ(j["scans"][1]["name"], "kitchen");
    EXPECT_EQ(j["scans"][1]["points"], 400);
    EXPECT_EQ(j["scans"][1]["viewpoint"][0], -4.0);
    r = run_indoormap("info " + (d / "two.e57").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("two.e57: kitchen"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("scans:       2 (2 with a viewpoint)"), std::string::npos) << r.out;
}

TEST(Cli, SharedE57FilesExitAsTheirReadmeSays) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    test::TempDir d;
    EXPECT_EQ(run_indoormap("info " + (dir / "ZeroPoints.e57").string(), d).code, 0);
    EXPECT_EQ(run_indoormap("info " + (dir / "bunnyDouble.e57").string(), d).code, 0);
    for (const char* f : {"ZeroPointsInvalid.e57", "InvalidCVHeader.e57", "bad-crc.e57", "empty.e57"}) {
        const auto r = run_indoormap("info " + (dir / f).string(), d);
        EXPECT_EQ(r.code, 1) << f;
        EXPECT_EQ(lines(r.err), 1u) << f << ": " << r.err;
        EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
    }
}

// `convert` keeps the scans and their viewpoints: the synth apartment's PLY scans as one E57 (a data3D per
// scan with its pose) give a run whose walls, rooms, doors, graph and room grid are byte for byte those of the
// PLY run, without --viewpoints. (classes.ply and rooms.ply differ by the synth's `instance` field, which E57
// cannot hold.) A one-cloud format refuses several scans unless --merge; a folder gets a file per scan.
TEST(Cli, ConvertedToE57TheScansGiveTheSameRun) {
    test::TempDir d;
    const std::string syn = (d / "syn").string();
    ASSERT_EQ(run_indoormap("-q synth --preset apartment --points 60000 --no-render --out " + syn, d).code, 0);
    std::string plys;
    for (const auto& e : std::filesystem::directory_iterator(d / "syn"))
        if (e.path().extension() == ".ply") plys += " " + e.path().string();
    auto r = run_indoormap("-q convert" + plys + " --out " + (d / "all.e57").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    r = run_indoormap("info " + (d / "all.e57").string() + " --json", d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto info = nlohmann::json::parse(r.out);
    EXPECT_GT(info["scans"].size(), 1u);
    for (const auto& s : info["scans"]) EXPECT_TRUE(s.contains("viewpoint") && !s["viewpoint"].is_null()) << s.dump();

    r = run_indoormap("-q convert" + plys + " --out " + (d / "all.las").string(), d);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("--merge"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d / "all.las"));
    EXPECT_EQ(run_indoormap("-q convert" + plys + " --merge --out " + (d / "all.laz").string(), d).code, 0);
    EXPECT_EQ(io::read_cloud(d / "all.laz").cloud.size(), io::read_cloud(d / "all.e57").cloud.size());
    r = run_indoormap("-q convert " + (d / "all.e57").string() + " --format pcd --out " + (d / "each").string(), d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(std::size_t(std::distance(std::filesystem::directory_iterator(d / "each"), {})), info["scans"].size() + 1);  // + viewpoints.json
    EXPECT_TRUE(io::read_cloud(d / "each" / "scan_001.pcd").viewpoint.has_value());

    ASSERT_EQ(run_indoormap("-q run" + plys + " --out " + (d / "from_ply").string(), d).code, 0);
    ASSERT_EQ(run_indoormap("-q run " + (d / "all.e57").string() + " --threads 1 --out " + (d / "from_e57").string(), d).code, 0);
    for (const char* f : {"storeys.json", "walls.geojson", "rooms_from_walls.geojson", "openings.geojson", "rooms.json", "rooms.geojson",
                          "doors.geojson", "rooms.vdb", "navgraph.json", "navgraph.geojson"})
        EXPECT_EQ(slurp(d / "from_ply" / f), slurp(d / "from_e57" / f)) << f;
}
