// CloudReader against read_cloud: for every format, the chunks put end to end are exactly the whole file's
// cloud (same points, origin, fields and values bit for bit, same header facts and dropped counts), for chunk
// sizes that split the file anywhere (1, 7, around a LAZ chunk of 50 000 points, more than the file).
#include "e57_test_file.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/cloud_stream.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

using namespace indoormap;

namespace {

template <class A>
bool same_bits(const A& whole, std::size_t at, const A& part) {
    if (part.empty()) return whole.empty();
    if (at + part.size() > whole.size()) return false;
    return std::memcmp(whole.data() + at, part.data(), part.size() * sizeof(part[0])) == 0;
}

// The chunk holds the whole cloud's points [at, at + chunk.size()), field for field and bit for bit.
void expect_chunk_of(const PointCloud& whole, std::size_t at, const PointCloud& chunk) {
    ASSERT_EQ(chunk.origin, whole.origin);
    ASSERT_EQ(chunk.field_names(), whole.field_names());
    ASSERT_EQ(chunk.extra.size(), whole.extra.size());
    for (std::size_t k = 0; k < whole.extra.size(); ++k) {
        ASSERT_EQ(chunk.extra[k].type, whole.extra[k].type) << whole.extra[k].name;
        ASSERT_TRUE(same_bits(whole.extra[k].values, at, chunk.extra[k].values)) << whole.extra[k].name << " at " << at;
    }
    ASSERT_TRUE(same_bits(whole.x, at, chunk.x)) << "x at " << at;
    ASSERT_TRUE(same_bits(whole.y, at, chunk.y)) << "y at " << at;
    ASSERT_TRUE(same_bits(whole.z, at, chunk.z)) << "z at " << at;
    ASSERT_TRUE(same_bits(whole.intensity, at, chunk.intensity)) << "intensity at " << at;
    ASSERT_TRUE(same_bits(whole.rgb, at, chunk.rgb)) << "rgb at " << at;
    ASSERT_TRUE(same_bits(whole.time, at, chunk.time)) << "time at " << at;
    ASSERT_TRUE(same_bits(whole.scan_id, at, chunk.scan_id)) << "scan_id at " << at;
    ASSERT_TRUE(same_bits(whole.classification, at, chunk.classification)) << "classification at " << at;
}

void expect_same_viewpoint(const std::optional<Viewpoint>& a, const std::optional<Viewpoint>& b) {
    ASSERT_EQ(a.has_value(), b.has_value());
    if (!a) return;
    EXPECT_EQ(a->position, b->position);
    EXPECT_EQ(a->orientation.coeffs(), b->orientation.coeffs());
}

// Reads `path` in chunks of `max` points and checks them against read_cloud; `streamed`: the format's own
// chunk-by-chunk reader is expected (else the whole-file one).
void expect_chunks_are_whole(const std::filesystem::path& path, std::size_t max, bool streamed,
                             io::ReadOptions options = {}) {
    SCOPED_TRACE(path.filename().string() + " in chunks of " + std::to_string(max));
    const io::CloudFile whole = io::read_cloud(path, options);
    io::CloudReader reader(path, options);
    EXPECT_EQ(reader.streamed(), streamed);
    const io::CloudHeader& h = reader.header();
    EXPECT_EQ(h.points, whole.cloud.size() + whole.dropped_invalid + whole.dropped_flagged);
    EXPECT_EQ(h.origin, whole.cloud.origin);
    EXPECT_EQ(h.encoding, whole.encoding);
    expect_same_viewpoint(h.viewpoint, whole.viewpoint);
    ASSERT_EQ(h.scans.size(), whole.scans.size());
    for (std::size_t k = 0; k < h.scans.size(); ++k) {
        EXPECT_EQ(h.scans[k].name, whole.scans[k].name);
        EXPECT_EQ(h.scans[k].begin, whole.scans[k].begin);
        EXPECT_EQ(h.scans[k].end, whole.scans[k].end);
        expect_same_viewpoint(h.scans[k].viewpoint, whole.scans[k].viewpoint);
    }
    PointCloud chunk;
    std::size_t at = 0, chunks = 0;
    while (reader.next(chunk, max)) {
        ASSERT_FALSE(chunk.empty()) << "next() returned true with an empty chunk";
        ASSERT_LE(chunk.size(), max);
        ASSERT_NO_FATAL_FAILURE(expect_chunk_of(whole.cloud, at, chunk));
        at += chunk.size();
        ++chunks;
    }
    EXPECT_TRUE(chunk.empty());
    EXPECT_EQ(at, whole.cloud.size());
    EXPECT_FALSE(reader.next(chunk, max)) << "a reader at its end gives more";
    EXPECT_EQ(reader.dropped_invalid(), whole.dropped_invalid);
    EXPECT_EQ(reader.dropped_flagged(), whole.dropped_flagged);
    if (options.drop_invalid == false && whole.dropped_invalid == 0 && whole.dropped_flagged == 0) {
        EXPECT_EQ(chunks, (whole.cloud.size() + max - 1) / max) << "every chunk but the last should be full";
    }
}

void expect_chunks_are_whole(const std::filesystem::path& path, std::initializer_list<std::size_t> sizes,
                             bool streamed, io::ReadOptions options = {}) {
    for (std::size_t max : sizes) ASSERT_NO_FATAL_FAILURE(expect_chunks_are_whole(path, max, streamed, options));
}

constexpr std::size_t kHuge = std::size_t(1) << 40;

io::WriteOptions with_viewpoint(io::Encoding e = io::Encoding::Binary) {
    io::WriteOptions w;
    w.encoding = e;
    w.viewpoint = Viewpoint{{1.5, -2.25, 1.2}, Eigen::Quaterniond(0.9, 0.1, 0.3, 0.2).normalized()};
    return w;
}

// A big-endian PLY of n vertices (x y z float, intensity ushort, red green blue uchar, time double, label int)
// written byte by byte, after a face element of no faces.
void write_big_endian_ply(const std::filesystem::path& p, std::size_t n) {
    std::string s = "ply\nformat binary_big_endian 1.0\ncomment viewpoint 1 2 3\nelement vertex " + std::to_string(n) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty ushort intensity\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty double time\n"
                    "property int label\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
    const auto put = [&](auto v) {
        char b[sizeof v];
        std::memcpy(b, &v, sizeof v);
        for (std::size_t k = sizeof v; k-- > 0;) s += b[k];
    };
    for (std::size_t i = 0; i < n; ++i) {
        put(float(i) * 0.01f + 512300.0f);
        put(float(i % 97) * 0.1f);
        put(-float(i % 13));
        put(std::uint16_t(i * 7));
        s += char(i);
        s += char(i * 3);
        s += char(255 - i);
        put(1.7e9 + double(i));
        put(std::int32_t(i) - 5000);
    }
    test::write_bytes(p, s);
}

}  // namespace

TEST(CloudReader, PlyBinaryLittleEndianChunksAreTheWholeFile) {
    test::TempDir d;
    io::write_cloud(d / "local.ply", test::random_cloud(3000), with_viewpoint());
    io::write_cloud(d / "utm.ply", test::random_cloud(2000, {512300.0, 5412300.0, 300.0}, 7));
    expect_chunks_are_whole(d / "local.ply", {1, 7, 1000, 2999, 3000, kHuge}, true);
    expect_chunks_are_whole(d / "utm.ply", {1, 7, 50000, kHuge}, true);
}

TEST(CloudReader, PlyBinaryBigEndianChunksAreTheWholeFile) {
    test::TempDir d;
    write_big_endian_ply(d / "be.ply", 10007);
    const auto whole = io::read_cloud(d / "be.ply");
    ASSERT_EQ(whole.encoding, "binary_big_endian");
    ASSERT_FALSE(whole.cloud.origin.isZero());
    expect_chunks_are_whole(d / "be.ply", {1, 7, 4096, 50000, kHuge}, true);
}

TEST(CloudReader, PlyAsciiIsReadWhole) {
    test::TempDir d;
    io::write_cloud(d / "a.ply", test::random_cloud(500), with_viewpoint(io::Encoding::Ascii));
    expect_chunks_are_whole(d / "a.ply", {1, 7, 50000, kHuge}, false);
}

TEST(CloudReader, PcdChunksAreTheWholeFile) {
    test::TempDir d;
    io::write_cloud(d / "b.pcd", test::random_cloud(3000), with_viewpoint());
    io::write_cloud(d / "a.pcd", test::random_cloud(500), with_viewpoint(io::Encoding::Ascii));
    expect_chunks_are_whole(d / "b.pcd", {1, 7, 50000, kHuge}, true);
    expect_chunks_are_whole(d / "a.pcd", {1, 7, kHuge}, false);
}

TEST(CloudReader, OrganisedPcdDropsItsMissingReturnsAsTheWholeFileDoes) {
    test::TempDir d;
    PointCloud c = test::random_cloud(3000);
    for (std::size_t i = 0; i < c.size(); i += 11) c.x[i] = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 100; i < 130; ++i) c.y[i] = std::numeric_limits<float>::infinity();  // a run of them
    io::write_cloud(d / "o.pcd", c);
    std::string bytes = test::slurp(d / "o.pcd");
    const std::size_t w = bytes.find("WIDTH 3000\nHEIGHT 1\n");
    ASSERT_NE(w, std::string::npos);
    bytes.replace(w, 20, "WIDTH 1500\nHEIGHT 2\n");
    test::write_bytes(d / "o.pcd", bytes);
    ASSERT_GT(io::read_cloud(d / "o.pcd").dropped_invalid, 300u);
    expect_chunks_are_whole(d / "o.pcd", {1, 7, 20, kHuge}, true);
}

TEST(CloudReader, LasChunksAreTheWholeFile) {
    test::TempDir d;
    io::write_cloud(d / "local.las", test::random_cloud(3000));
    io::write_cloud(d / "utm.las", test::random_cloud(2000, {512300.0, 5412300.0, 300.0}, 7));
    expect_chunks_are_whole(d / "local.las", {1, 7, 2999, kHuge}, true);
    expect_chunks_are_whole(d / "utm.las", {1, 7, kHuge}, true);
}

TEST(CloudReader, LasSourceIdsAndColourDepthAreTheWholeFilesFromTheFirstChunk) {
    test::TempDir d;
    PointCloud c = test::random_cloud(5000);
    c.scan_id.resize(c.size(), 0);
    c.scan_id[c.size() - 1] = 3;  // only the last point says the source ids are scan ids
    io::write_cloud(d / "ids.las", c);
    ASSERT_TRUE(io::read_cloud(d / "ids.las").cloud.has_scan_id());
    expect_chunks_are_whole(d / "ids.las", {1, 7, 4999, kHuge}, true);
    // 8-bit colour stored unscaled: every channel <= 255, but for one channel of the last point in the 16-bit file.
    std::string bytes = test::slurp(d / "ids.las");
    std::uint32_t offset = 0;
    std::uint16_t length = 0;
    std::memcpy(&offset, bytes.data() + 96, 4);
    std::memcpy(&length, bytes.data() + 105, 2);
    ASSERT_EQ(bytes[104], char(7));
    for (std::size_t i = 0; i < c.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            const std::uint16_t v = std::uint16_t((i * 31 + std::size_t(k) * 50) % 256);
            std::memcpy(bytes.data() + offset + i * length + 30 + 2 * k, &v, 2);
        }
    test::write_bytes(d / "eight.las", bytes);
    const std::uint16_t wide = 300;
    std::memcpy(bytes.data() + offset + (c.size() - 1) * length + 32, &wide, 2);
    test::write_bytes(d / "sixteen.las", bytes);
    ASSERT_NE(io::read_cloud(d / "eight.las").cloud.rgb[5], io::read_cloud(d / "sixteen.las").cloud.rgb[5]);
    expect_chunks_are_whole(d / "eight.las", {7, 4999, kHuge}, true);
    expect_chunks_are_whole(d / "sixteen.las", {7, 4999, kHuge}, true);
}

TEST(CloudReader, LazWrittenByUsChunksAreTheWholeFile) {
    test::TempDir d;
    // 110 007 points: three LAZ chunks, the last one short.
    PointCloud c = test::random_cloud(110007, {512300.0, 5412300.0, 300.0}, 3);
    io::write_cloud(d / "a.laz", c);
    expect_chunks_are_whole(d / "a.laz", {1, 7, 49999, 50000, 50001, 100000, kHuge}, true);
    c.scan_id.resize(c.size(), 0);
    c.scan_id[c.size() - 2] = 9;  // a source id only in the last LAZ chunk
    c.rgb.clear();
    io::write_cloud(d / "ids.laz", c);
    ASSERT_TRUE(io::read_cloud(d / "ids.laz").cloud.has_scan_id());
    expect_chunks_are_whole(d / "ids.laz", {7, 50000, kHuge}, true);
}

TEST(CloudReader, SharedLasAndLazFilesChunksAreTheWholeFile) {
    INDOORMAP_REQUIRE_SHARED(dir, "las");
    std::size_t seen = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        const std::string ext = entry.path().extension().string();
        if (ext != ".las" && ext != ".laz") continue;
        ++seen;
        expect_chunks_are_whole(entry.path(), {1, 7, 50000, kHuge}, true);
    }
    EXPECT_GE(seen, 10u);
}

namespace {

// The InputError read_cloud throws for `path` ("" when it reads it), and the one a CloudReader throws,
// from its constructor or from the chunk that meets the problem.
std::pair<std::string, std::string> errors_of(const std::filesystem::path& path, std::size_t max) {
    std::pair<std::string, std::string> e;
    try {
        io::read_cloud(path);
    } catch (const InputError& x) {
        e.first = x.what();
    }
    try {
        io::CloudReader reader(path);
        PointCloud chunk;
        while (reader.next(chunk, max)) {
        }
    } catch (const InputError& x) {
        e.second = x.what();
    }
    return e;
}

}  // namespace

TEST(CloudReader, XyzChunksAreTheWholeFile) {
    test::TempDir d;
    io::write_cloud(d / "a.xyz", test::random_cloud(700));
    io::write_cloud(d / "utm.xyz", test::random_cloud(2000, {512300.0, 5412300.0, 300.0}, 7));
    expect_chunks_are_whole(d / "a.xyz", {1, 7, 699, kHuge}, true);
    expect_chunks_are_whole(d / "utm.xyz", {1, 7, 1000, kHuge}, true);
    // Comma separated with CR LF, comments and blank lines, the last line without its newline.
    std::string csv = "# exported\r\nx, y, z, intensity, label\r\n";
    for (int i = 0; i < 500; ++i) {
        csv += std::to_string(i * 0.25) + ", " + std::to_string(-i) + ", 1.5, " + std::to_string(i % 9) + ", 3\r\n";
        if (i % 50 == 0) csv += "\r\n# a comment\r\n";
    }
    csv += "1, 2, 3, 4, 5";
    test::write_bytes(d / "b.csv", csv);
    // PTS: a count line, then x y z intensity red green blue.
    std::string pts = "300\n";
    for (int i = 0; i < 300; ++i) pts += std::to_string(i) + " 0.5 -2 " + std::to_string(i % 100) + " 10 20 " + std::to_string(i % 256) + "\n";
    test::write_bytes(d / "c.pts", pts);
    // Named colour channels without green: green is zero, also in a chunk handed back.
    std::string rb = "x y z red blue\n";
    for (int i = 0; i < 300; ++i) rb += std::to_string(i) + " 1 2 " + std::to_string(i % 256) + " 7\n";
    test::write_bytes(d / "d.txt", rb);
    for (const char* name : {"b.csv", "c.pts", "d.txt"}) expect_chunks_are_whole(d / name, {1, 7, 299, 300, kHuge}, true);
}

TEST(CloudReader, XyzLargerThanItsReadBlocksChunksAreTheWholeFile) {
    test::TempDir d;
    io::write_cloud(d / "big.xyz", test::random_cloud(300000, {512300.0, 5412300.0, 300.0}, 3));
    // More than a 16 MiB window of text: a chunk of the whole file is parsed a window at a time.
    ASSERT_GT(std::filesystem::file_size(d / "big.xyz"), std::uintmax_t(17) << 20);
    expect_chunks_are_whole(d / "big.xyz", {997, 65536, kHuge}, true);
}

TEST(CloudReader, XyzErrorsAreReadCloudsFromTheChunkThatMeetsThem) {
    test::TempDir d;
    io::write_cloud(d / "a.xyz", test::random_cloud(3000));
    const std::string good = test::slurp(d / "a.xyz");
    std::string bad = good;
    const std::size_t line = [&] {  // the start of line 2001 (the header line is line 1)
        std::size_t at = 0;
        for (int k = 0; k < 2000; ++k) at = bad.find('\n', at) + 1;
        return at;
    }();
    bad.insert(line, "1 2 x3\n");
    test::write_bytes(d / "word.xyz", bad);
    bad = good;
    bad.insert(line, "1 2\n");
    test::write_bytes(d / "short.xyz", bad);
    test::write_bytes(d / "names.xyz", "a b c\n1 2 3\n");
    test::write_bytes(d / "none.xyz", "# nothing\n\n");
    for (const char* name : {"word.xyz", "short.xyz", "names.xyz", "none.xyz"})
        for (std::size_t max : {std::size_t(7), std::size_t(1000), kHuge}) {
            SCOPED_TRACE(std::string(name) + " in chunks of " + std::to_string(max));
            const auto [whole, streamed] = errors_of(d / name, max);
            EXPECT_FALSE(whole.empty());
            EXPECT_EQ(streamed, whole);
        }
}

namespace {

// Three scans of one cloud, each with its viewpoint (the second one rotated), as write_cloud writes them.
// Scans [0, n/3), [n/3, 3n/5), [3n/5, n) of n points (3000: 1000, 800, 1200).
io::WriteOptions three_scans_of(std::size_t n) {
    io::WriteOptions w;
    const Eigen::Quaterniond turned(0.9, 0.1, 0.3, 0.2);
    w.scans = {io::FileScan{"hall", Viewpoint{{1, 2, 1.5}, Eigen::Quaterniond::Identity()}, 0, n / 3},
               io::FileScan{"office", Viewpoint{{-4, 0.5, 1.2}, turned.normalized()}, n / 3, n * 3 / 5},
               io::FileScan{"stairs", Viewpoint{{7, -3, 0.2}, Eigen::Quaterniond::Identity()}, n * 3 / 5, n}};
    return w;
}
io::WriteOptions three_scans() { return three_scans_of(3000); }

}  // namespace

TEST(CloudReader, E57WrittenByUsChunksAreTheWholeFile) {
    test::TempDir d;
    io::write_cloud(d / "one.e57", test::random_cloud(700), with_viewpoint());
    io::write_cloud(d / "utm.e57", test::random_cloud(2000, {512300.0, 5412300.0, 300.0}, 7));
    io::write_cloud(d / "three.e57", test::random_cloud(3000, Eigen::Vector3d::Zero(), 5), three_scans());
    ASSERT_EQ(io::read_cloud(d / "three.e57").scans.size(), 3u);
    expect_chunks_are_whole(d / "one.e57", {1, 7, 1000, kHuge}, true);
    expect_chunks_are_whole(d / "utm.e57", {1, 7, 1000, kHuge}, true);
    // 999, 1000, 1001, 800: chunks that end just before, at and after a scan's end, or hold a whole scan.
    expect_chunks_are_whole(d / "three.e57", {1, 7, 800, 999, 1000, 1001, kHuge}, true);
}

namespace {

namespace e57t = test::e57;

// Five scans built byte by byte: cartesian doubles with an invalid state flagging every fifth point and an
// intensity; a scan of no points; a scan whose every point is flagged; a spherical one without invalid
// states, in colour and moved; ScaledInteger coordinates, far off and rotated, every third point flagged.
std::string flagged_scans() {
    const std::size_t na = 2000, nb = 300, nc = 1500;
    std::vector<double> ax(na), ay(na), az(na), r(nc), th(nc), ph(nc), bx(nb, 1.0);
    std::vector<std::int64_t> ainv(na), aint(na), binv(nb, 1), red(nc), green(nc), blue(nc);
    for (std::size_t i = 0; i < na; ++i) {
        ax[i] = 0.01 * double(i), ay[i] = double(i % 17), az[i] = -0.5 * double(i % 5);
        ainv[i] = i % 5 == 0 ? 1 : 0, aint[i] = std::int64_t(i % 1000);
    }
    for (std::size_t i = 0; i < nc; ++i) {
        r[i] = 1.0 + 0.01 * double(i), th[i] = 0.003 * double(i), ph[i] = 0.5 - 0.0005 * double(i);
        red[i] = std::int64_t(i % 256), green[i] = std::int64_t(255 - i % 256), blue[i] = std::int64_t(i % 7);
    }
    e57t::Scan a{"<name type=\"String\">a</name>",
                 {e57t::float_field("cartesianX", ax), e57t::float_field("cartesianY", ay), e57t::float_field("cartesianZ", az),
                  e57t::integer_field("cartesianInvalidState", 0, 2, ainv), e57t::integer_field("intensity", 0, 999, aint)},
                 na, 1000};
    e57t::Scan b{"<name type=\"String\">b</name>",
                 {e57t::float_field("cartesianX", bx), e57t::float_field("cartesianY", bx), e57t::float_field("cartesianZ", bx),
                  e57t::integer_field("cartesianInvalidState", 0, 2, binv)},
                 nb, 500};
    e57t::Scan c{"<name type=\"String\">c</name>" + e57t::pose_xml(1, 0, 0, 0, 3, -2, 1),
                 {e57t::float_field("sphericalRange", r), e57t::float_field("sphericalAzimuth", th),
                  e57t::float_field("sphericalElevation", ph), e57t::integer_field("colorRed", 0, 255, red),
                  e57t::integer_field("colorGreen", 0, 255, green), e57t::integer_field("colorBlue", 0, 255, blue)},
                 nc, 700};
    e57t::Scan none{"<name type=\"String\">none</name>", {e57t::float_field("cartesianX", {}),
                     e57t::float_field("cartesianY", {}), e57t::float_field("cartesianZ", {})}, 0, 100, false};
    std::vector<std::int64_t> dx(na), dinv(na);
    for (std::size_t i = 0; i < na; ++i) dx[i] = std::int64_t(i * 37 % 20001) - 10000, dinv[i] = i % 3 == 1 ? 2 : 0;
    e57t::Scan d{"<name type=\"String\">d</name>" + e57t::pose_xml(0.8, 0, 0.6, 0, 512300, 5412300, 300),
                 {e57t::integer_field("cartesianX", -10000, 10000, dx, "0.001"),
                  e57t::integer_field("cartesianY", -10000, 10000, dx, "0.002"),
                  e57t::integer_field("cartesianZ", -10000, 10000, dx, "0.0005"),
                  e57t::integer_field("cartesianInvalidState", 0, 2, dinv)},
                 na, 900};
    return e57t::make_file({a, none, b, c, d});
}

}  // namespace

TEST(CloudReader, E57FlaggedPointsAreDroppedAsInTheWholeFile) {
    test::TempDir d;
    test::write_bytes(d / "flagged.e57", flagged_scans());
    const io::CloudFile whole = io::read_cloud(d / "flagged.e57");
    ASSERT_EQ(whole.scans.size(), 5u);
    ASSERT_EQ(whole.dropped_flagged, 400u + 300u + 667u);
    ASSERT_EQ(whole.scans[3].begin, 1600u);
    expect_chunks_are_whole(d / "flagged.e57", {1, 7, 299, 1000, 2000, 2300, kHuge}, true);
    io::ReadOptions drop;
    drop.drop_invalid = true;
    expect_chunks_are_whole(d / "flagged.e57", {7, 1000, kHuge}, true, drop);
}

TEST(CloudReader, E57NonFinitePointsAreDroppedOrRefusedAsInTheWholeFile) {
    test::TempDir d;
    PointCloud c = test::random_cloud(3000, Eigen::Vector3d::Zero(), 5);
    c.x[1200] = std::numeric_limits<float>::quiet_NaN();  // in the second scan
    for (std::size_t i = 2000; i < 2010; ++i) c.z[i] = std::numeric_limits<float>::infinity();
    io::write_cloud(d / "nan.e57", c, three_scans());
    io::ReadOptions drop;
    drop.drop_invalid = true;
    ASSERT_EQ(io::read_cloud(d / "nan.e57", drop).dropped_invalid, 11u);
    expect_chunks_are_whole(d / "nan.e57", {1, 7, 1000, kHuge}, true, drop);
    std::string whole;
    try {
        io::read_cloud(d / "nan.e57");
    } catch (const InputError& e) {
        whole = e.what();
    }
    ASSERT_NE(whole.find("non-finite"), std::string::npos) << whole;
    for (std::size_t max : {std::size_t(7), std::size_t(1000), kHuge}) {
        io::CloudReader reader(d / "nan.e57");
        PointCloud chunk;
        std::size_t read = 0;
        try {
            while (reader.next(chunk, max)) read += chunk.size();
            ADD_FAILURE() << "a non-finite coordinate was read";
        } catch (const InputError& e) {
            EXPECT_EQ(e.what(), whole);
        }
        EXPECT_EQ(read, 1200 / max * max) << "the chunks before the one that holds it were read";
    }
}

TEST(CloudReader, SharedE57FilesChunksAreTheWholeFile) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    std::size_t read = 0, refused = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".e57") continue;
        SCOPED_TRACE(entry.path().filename().string());
        const auto [whole, streamed] = errors_of(entry.path(), 7);
        EXPECT_EQ(streamed, whole);
        if (!whole.empty()) {
            ++refused;
            continue;
        }
        ++read;
        expect_chunks_are_whole(entry.path(), {1, 7, 1000, 50000, kHuge}, true);
    }
    EXPECT_GE(read, 5u);
    EXPECT_GE(refused, 3u);
}

TEST(CloudReader, DamagedE57FilesAreRefusedAsReadCloudRefusesThem) {
    test::TempDir d;
    io::write_cloud(d / "a.e57", test::random_cloud(20000, Eigen::Vector3d::Zero(), 5), three_scans_of(20000));
    const std::string bytes = test::slurp(d / "a.e57");
    std::string cut = bytes;
    cut.resize(bytes.size() - 10);
    test::write_bytes(d / "truncated.e57", cut);
    std::string late = bytes;  // a byte of the last scan's points, its page's checksum left as it was
    late[bytes.size() * 3 / 4] ^= 0x20;
    test::write_bytes(d / "late_crc.e57", late);
    std::string early = bytes;  // a byte of the first scan's points
    early[bytes.size() / 8] ^= 0x01;
    test::write_bytes(d / "early_crc.e57", early);
    std::string bad_xml = bytes;  // the XML section, checksums fixed: read_cloud's parse error
    const std::size_t at = bad_xml.find("<e57Root");
    ASSERT_NE(at, std::string::npos);
    bad_xml[at + 1] = '!';
    e57t::fix_checksums(bad_xml);
    test::write_bytes(d / "bad_xml.e57", bad_xml);
    for (const char* name : {"truncated.e57", "late_crc.e57", "early_crc.e57", "bad_xml.e57"})
        for (std::size_t max : {std::size_t(1000), kHuge}) {
            SCOPED_TRACE(std::string(name) + " in chunks of " + std::to_string(max));
            const auto [whole, streamed] = errors_of(d / name, max);
            EXPECT_FALSE(whole.empty());
            EXPECT_EQ(streamed, whole);
        }
}

TEST(CloudReader, MutatedE57FilesGiveWhatReadCloudGives) {
    test::TempDir d;
    io::write_cloud(d / "ours.e57", test::random_cloud(3000, Eigen::Vector3d::Zero(), 5), three_scans());
    test::write_bytes(d / "flagged.e57", flagged_scans());
    std::mt19937 rng(11);
    std::size_t errors = 0, read = 0;
    for (const char* source : {"ours.e57", "flagged.e57"}) {
        const std::string bytes = test::slurp(d / source);
        for (int m = 0; m < 60; ++m) {
            std::string mutated = bytes;
            // A byte anywhere, or in the XML section; checksums fixed for most, so the damage gets past them.
            const std::size_t xml = bytes.find("<?xml");
            const std::size_t at = m % 3 == 0 ? xml + rng() % (bytes.size() - xml) : rng() % bytes.size();
            mutated[at] = char(std::uint8_t(mutated[at]) ^ std::uint8_t(1u << (rng() % 8)));
            if (m % 4 != 0) e57t::fix_checksums(mutated);
            const auto p = d / ("m" + std::to_string(m) + source);
            test::write_bytes(p, mutated);
            const auto [whole, streamed] = errors_of(p, 700);
            ASSERT_EQ(streamed, whole) << source << " mutation " << m << " at byte " << at;
            if (whole.empty()) {
                ++read;
                ASSERT_NO_FATAL_FAILURE(expect_chunks_are_whole(p, {700}, true));
            } else {
                ++errors;
            }
        }
    }
    EXPECT_GT(errors, 20u);
    EXPECT_GT(read, 10u);
}

TEST(CloudReader, DroppedInvalidPointsCountAsInTheWholeFile) {
    test::TempDir d;
    PointCloud c = test::random_cloud(3000);
    c.x[0] = std::numeric_limits<float>::quiet_NaN();  // the first point, which picks the origin
    for (std::size_t i = 40; i < 75; ++i) c.z[i] = std::numeric_limits<float>::infinity();  // whole chunks of 7
    c.y[2999] = std::numeric_limits<float>::quiet_NaN();
    io::write_cloud(d / "nan.ply", c);
    io::write_cloud(d / "nan.pcd", c);
    io::ReadOptions drop;
    drop.drop_invalid = true;
    ASSERT_EQ(io::read_cloud(d / "nan.ply", drop).dropped_invalid, 37u);
    expect_chunks_are_whole(d / "nan.ply", {1, 7, 1000, kHuge}, true, drop);
    expect_chunks_are_whole(d / "nan.pcd", {1, 7, 1000, kHuge}, true, drop);
}

TEST(CloudReader, NonFiniteCoordinateWithoutDropInvalidIsAnErrorNamingTheFile) {
    test::TempDir d;
    PointCloud c = test::random_cloud(3000);
    c.z[2500] = std::numeric_limits<float>::quiet_NaN();
    const auto p = d / "nan.ply";
    io::write_cloud(p, c);
    io::CloudReader reader(p);
    PointCloud chunk;
    std::size_t read = 0;
    try {
        while (reader.next(chunk, 1000)) read += chunk.size();
        FAIL() << "a non-finite coordinate was read";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(p.string()), std::string::npos) << m;
        EXPECT_NE(m.find("point 2500 "), std::string::npos) << m;
        EXPECT_NE(m.find("non-finite"), std::string::npos) << m;
    }
    EXPECT_EQ(read, 2000u);  // the chunks before the one that holds it were read
}

TEST(CloudReader, TruncatedFilesAreRefusedByTheConstructor) {
    test::TempDir d;
    io::write_cloud(d / "a.ply", test::random_cloud(300));
    io::write_cloud(d / "a.las", test::random_cloud(300));
    io::write_cloud(d / "a.pcd", test::random_cloud(300));
    for (const char* name : {"a.ply", "a.las", "a.pcd"}) {
        const auto p = d / name;
        std::string bytes = test::slurp(p);
        bytes.resize(bytes.size() - 10);
        test::write_bytes(p, bytes);
        try {
            io::CloudReader reader(p);
            ADD_FAILURE() << "a truncated " << name << " was opened";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(p.string()), std::string::npos) << m;
            EXPECT_NE(m.find("truncated"), std::string::npos) << m;
        }
    }
}

TEST(CloudReader, BadHeadersAreRefusedAsReadCloudRefusesThem) {
    test::TempDir d;
    test::write_bytes(d / "bad.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nend_header\n");
    test::write_bytes(d / "bad.las", "LASF and not much more");
    test::write_bytes(d / "wrong.pcd", "ply\nformat ascii 1.0\n");
    for (const char* name : {"bad.ply", "bad.las", "wrong.pcd", "missing.laz"}) {
        const auto p = d / name;
        std::string whole, streamed;
        try {
            io::read_cloud(p);
        } catch (const InputError& e) {
            whole = e.what();
        }
        try {
            io::CloudReader reader(p);
        } catch (const InputError& e) {
            streamed = e.what();
        }
        EXPECT_FALSE(whole.empty()) << name;
        EXPECT_EQ(streamed, whole) << name;
    }
}

TEST(CloudReader, EmptyFilesGiveNoChunk) {
    test::TempDir d;
    for (const char* name : {"e.ply", "e.pcd", "e.las", "e.laz", "e.e57"}) {
        io::write_cloud(d / name, PointCloud{});
        io::CloudReader reader(d / name);
        EXPECT_TRUE(reader.streamed()) << name;
        EXPECT_EQ(reader.header().points, 0u) << name;
        PointCloud chunk = test::random_cloud(3);
        EXPECT_FALSE(reader.next(chunk, 10)) << name;
        EXPECT_TRUE(chunk.empty()) << name;
    }
}

TEST(CloudReader, AChunkTheCallerChangedOrKeptIsNotReusedWrongly) {
    test::TempDir d;
    io::write_cloud(d / "a.ply", test::random_cloud(1000));
    io::write_cloud(d / "a.laz", test::random_cloud(1000));
    io::write_cloud(d / "a.e57", test::random_cloud(1000), three_scans_of(1000));
    for (const char* name : {"a.ply", "a.laz", "a.e57"}) {
        SCOPED_TRACE(name);
        const io::CloudFile whole = io::read_cloud(d / name);
        io::CloudReader reader(d / name);
        PointCloud chunk, kept;
        ASSERT_TRUE(reader.next(chunk, 300));
        kept = chunk;
        chunk.add_field("mine", ScalarType::Float32, 5.0f);  // a field of the caller's: not the reader's chunk any more
        ASSERT_TRUE(reader.next(chunk, 300));
        expect_chunk_of(whole.cloud, 300, chunk);
        std::fill(chunk.x.begin(), chunk.x.end(), 0.0f);  // the same fields, other values: overwritten
        ASSERT_TRUE(reader.next(chunk, 300));
        expect_chunk_of(whole.cloud, 600, chunk);
        PointCloud moved = std::move(chunk);
        ASSERT_TRUE(reader.next(chunk, 300));
        expect_chunk_of(whole.cloud, 900, chunk);
        expect_chunk_of(whole.cloud, 0, kept);
        expect_chunk_of(whole.cloud, 600, moved);
    }
}
