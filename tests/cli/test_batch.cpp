// indoormap batch: the manifest is checked whole before anything runs. A bad one exits 1 with one line naming
// the manifest and the problem, and leaves --out untouched. (The runs themselves: batch/tests, pytest.)
#include "indoormap/io/cloud_io.hpp"

#include "cli_run.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

using namespace indoormap;

namespace {

using test::lines;

test::CliResult batch(const std::string& args, const test::TempDir& dir) { return test::run_indoormap("batch " + args, dir); }

// Two small scans in a/ and one in b/, beside the manifests.
void write_scans(const test::TempDir& d) {
    std::filesystem::create_directories(d / "a");
    std::filesystem::create_directories(d / "b");
    io::write_cloud(d / "a/s1.ply", test::random_cloud(500));
    io::write_cloud(d / "a/s2.ply", test::random_cloud(500, {}, 2));
    io::write_cloud(d / "b/s.ply", test::random_cloud(500, {}, 3));
    test::write_bytes(d / "a/notes.foo", "not a cloud\n");
    test::write_bytes(d / "cfg.yaml", "rooms:\n  door_width_m: 0.8\n");
    test::write_bytes(d / "bad_cfg.yaml", "rooms:\n  door_widht_m: 0.8\n");
}

const char* kGood = "buildings:\n  - name: a\n    scans: a/*.ply\n  - name: b\n    scans: [b/s.ply]\n";

}  // namespace

TEST(CliBatch, EachBadManifestGivesOneLineAndExit1BeforeAnythingRuns) {
    test::TempDir d;
    write_scans(d);
    const std::vector<std::pair<std::string, std::string>> cases = {
        // manifest text (YAML unless it starts with '{'), a word the one line must hold
        {"buildings: [ {name: a, scans: a/*.ply", "not valid YAML"},
        {"{\"buildings\": [ {\"name\": \"a\", ", "not valid JSON"},
        {"- a\n- b\n", "mapping with 'buildings'"},
        {"buildings: []\n", "non-empty list"},
        {"defaults: {laz: true}\n", "non-empty list"},
        {"buildings:\n  - scans: a/*.ply\n", "needs a 'name'"},
        {"buildings:\n  - name: a\n", "needs 'scans'"},
        {"buildings:\n  - name: a\n    scans: a/missing.ply\n", "not found"},
        {"buildings:\n  - name: a\n    scans: c/*.ply\n", "matches no file"},
        {"buildings:\n  - name: a\n    scans: a/*\n", "notes.foo"},
        {"buildings:\n  - name: a\n    sacns: a/*.ply\n", "unknown key 'sacns'"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    set: {rooms.no_such_m: 1}\n", "unknown parameter rooms.no_such_m"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    set: {walls: {min_length_m: abc}}\n", "must be a number"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    set: [rooms.door_width_m]\n", "section.key=value"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    config: bad_cfg.yaml\n", "unknown parameter rooms.door_widht_m"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    config: none.yaml\n", "config 'none.yaml' not found"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    viewpoints: vp.txt\n", "viewpoints 'vp.txt' not found"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    laz: yes please\n", "'laz' must be true or false"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n    memory_limit_gb: -1\n", "memory_limit_gb"},
        {"defaults: {threads: 2}\nbuildings:\n  - name: a\n    scans: a/*.ply\n", "defaults: unknown key 'threads'"},
        {"buildings:\n  - name: a\n    scans: a/*.ply\n  - name: a\n    scans: b/s.ply\n", "duplicate name (building 1 is 'a')"},
        {"buildings:\n  - name: Hall\n    scans: a/*.ply\n  - name: hall\n    scans: b/s.ply\n", "duplicate name (building 1 is 'Hall')"},
        {"buildings:\n  - name: ../x\n    scans: a/*.ply\n", "path separator"},
        {"buildings:\n  - name: /tmp/x\n    scans: a/*.ply\n", "path separator"},
        {"buildings:\n  - name: a\\\\b\n    scans: a/*.ply\n", "path separator"},
        {"buildings:\n  - name: ..\n    scans: a/*.ply\n", "starts with '.'"},
        {"buildings:\n  - name: .hidden\n    scans: a/*.ply\n", "starts with '.'"},
        {"buildings:\n  - name: ''\n    scans: a/*.ply\n", "is empty"},
        {"buildings:\n  - name: index.html\n    scans: a/*.ply\n", "index.html"},
        {"buildings:\n  - name: 12\n    scans: a/*.ply\n", "needs a 'name' (a string)"},
    };
    for (const auto& [text, word] : cases) {
        const std::string file = text.front() == '{' ? "m.json" : "m.yaml";
        test::write_bytes(d / file, text);
        const auto r = batch((d / file).string() + " --out " + (d / "out").string(), d);
        EXPECT_EQ(r.code, 1) << text << r.err;
        EXPECT_EQ(lines(r.err), 1u) << text << ": " << r.err;
        EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(word), std::string::npos) << "want '" << word << "' in: " << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
        EXPECT_FALSE(std::filesystem::exists(d / "out")) << text;
    }
    for (const std::string missing : {"nothing.yaml", "m.txt"}) {
        if (missing == "m.txt") test::write_bytes(d / missing, kGood);
        const auto r = batch((d / missing).string() + " --out " + (d / "out").string(), d);
        EXPECT_EQ(r.code, 1) << missing;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
    }
}

TEST(CliBatch, PrepareResolvesScansOptionsAndDefaults) {
    test::TempDir d;
    write_scans(d);
    test::write_bytes(d / "m.yaml",
                      "defaults:\n  set: {rooms.door_width_m: 0.8}\n  laz: true\n"
                      "buildings:\n  - name: a\n    scans: [a/*.ply, a/s1.ply]\n    config: cfg.yaml\n    title: Flat A\n"
                      "  - name: b\n    scans: b/s.ply\n    laz: false\n    set: {walls: {min_length_m: 1.5}}\n");
    const auto r = batch((d / "m.yaml").string() + " --out " + (d / "out").string() + " --prepare", d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("2 buildings checked"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(test::slurp(d / "out/.batch/jobs.json"));
    ASSERT_EQ(j["buildings"].size(), 2u);
    const auto a = j["buildings"][0]["args"].get<std::vector<std::string>>();
    const auto b = j["buildings"][1]["args"].get<std::vector<std::string>>();
    const std::vector<std::string> want_a = {(d / "a/s1.ply").string(), (d / "a/s2.ply").string(), "--config", (d / "cfg.yaml").string(),
                                             "--set", "rooms.door_width_m=0.8", "--title", "Flat A", "--laz"};
    EXPECT_EQ(a, want_a);
    const std::vector<std::string> want_b = {(d / "b/s.ply").string(), "--set", "rooms.door_width_m=0.8", "--set", "walls.min_length_m=1.5",
                                             "--title", "b"};
    EXPECT_EQ(b, want_b);
    EXPECT_EQ(j["buildings"][0]["name"], "a");
    EXPECT_TRUE(std::filesystem::exists(j["indoormap"].get<std::string>()));
    EXPECT_TRUE(std::filesystem::exists(j["driver"].get<std::string>()));
}

TEST(CliBatch, OutMustBeNewEmptyOrABatchsFolder) {
    test::TempDir d;
    write_scans(d);
    test::write_bytes(d / "m.yaml", kGood);
    test::write_bytes(d / "file", "x");
    std::filesystem::create_directories(d / "full");
    test::write_bytes(d / "full/keep.txt", "x");
    for (const std::string out : {"file", "full"}) {
        const auto r = batch((d / "m.yaml").string() + " --out " + (d / out).string() + " --prepare", d);
        EXPECT_EQ(r.code, 2) << out;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
    }
    EXPECT_EQ(test::slurp(d / "full/keep.txt"), "x");
    EXPECT_EQ(batch((d / "m.yaml").string() + " --out " + (d / "out").string() + " --prepare", d).code, 0);
    EXPECT_EQ(batch((d / "m.yaml").string() + " --out " + (d / "out").string() + " --prepare", d).code, 0);  // a batch's folder
    EXPECT_EQ(batch((d / "m.yaml").string() + " --out " + (d / "o2").string() + " --scheduler localhost:8786", d).code, 2);
    EXPECT_EQ(batch((d / "m.yaml").string() + " --out " + (d / "o2").string() + " --workers 0", d).code, 2);
}
