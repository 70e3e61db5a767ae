// LAS files other programs wrote (../shared/data/las, from laspy's test data): each reads with the point
// count its header declares, whatever follows the points (LAS 1.3 waveform packets, LAS 1.4 extended VLRs).
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>

using namespace indoormap;

namespace {

// The header's own count, read independently of the reader: the legacy 32-bit field, or the 64-bit one of
// LAS 1.4 when the legacy field is zero.
std::uint64_t declared_points(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::string h(375, '\0');
    in.read(h.data(), std::streamsize(h.size()));
    std::uint32_t legacy = 0;
    std::memcpy(&legacy, h.data() + 107, 4);
    std::uint64_t count64 = 0;
    if (h[25] >= 4) std::memcpy(&count64, h.data() + 247, 8);
    return legacy != 0 ? legacy : count64;
}

}  // namespace

TEST(LasFiles, EveryFileReadsItsDeclaredPointCount) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    // The counts the folder's README gives, so a reader and a header parser that agree on a wrong count fail.
    const std::map<std::string, std::size_t> expected = {
        {"1_4_w_evlr.las", 1000}, {"autzen.las", 106},     {"extrabytes.las", 1065}, {"simple.las", 1065},
        {"simple1_1.las", 1065},  {"simple1_3.las", 999},  {"simple1_4.las", 22600}, {"test1_4.las", 1000},
        {"unregistered_extra_bytes.las", 4}};
    std::size_t seen = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".las") continue;
        ++seen;
        const std::string name = entry.path().filename().string();
        SCOPED_TRACE(name);
        io::CloudFile f;
        ASSERT_NO_THROW(f = io::read_cloud(entry.path())) << name;
        EXPECT_EQ(f.cloud.size(), declared_points(entry.path()));
        const auto it = expected.find(name);
        if (it != expected.end()) {
            EXPECT_EQ(f.cloud.size(), it->second);
        }
    }
    EXPECT_GE(seen, expected.size());
}

TEST(LasFiles, WaveformPacketsAfterThePointsAreNotPoints) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    // simple1_3.las holds 999 points of format 4 followed by their waveform packets.
    const auto f = io::read_cloud(dir / "simple1_3.las");
    EXPECT_EQ(f.cloud.size(), 999u);
    EXPECT_EQ(f.encoding, "LAS 1.3 format 4");
    EXPECT_TRUE(f.cloud.has_time());
}

TEST(LasFiles, FileShorterThanItsDeclaredPointsIsRefused) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    test::TempDir d;
    std::ifstream in(dir / "simple.las", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    bytes.resize(bytes.size() - 10);  // the last record loses its tail
    std::ofstream(d / "short.las", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    try {
        io::read_cloud(d / "short.las");
        FAIL() << "a truncated file was read";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("short.las"), std::string::npos) << m;
        EXPECT_NE(m.find("truncated"), std::string::npos) << m;
    }
}
