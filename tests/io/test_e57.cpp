// E57: files other programs wrote (../shared/data/e57), files built byte by byte here (any bit width,
// several packets, spherical coordinates, invalid states, poses), our writer read back, and bad input.
#include "indoormap/core/context.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/scan_set_io.hpp"

#include "../../src/io/e57_format.hpp"
#include "e57_test_file.hpp"
#include "read_error.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <map>
#include <set>

using namespace indoormap;
namespace fs = std::filesystem;
namespace e57t = indoormap::test::e57;

namespace {

using test::expect_read_error;
using test::slurp;
using test::write_bytes;

template <class T>
T get(const std::string& s, std::size_t at) {
    T v;
    std::memcpy(&v, s.data() + at, sizeof v);
    return v;
}

void expect_bounds(const Bounds& b, const double lo[3], const double hi[3], double tol) {
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(b.min[k], lo[k], tol) << "axis " << k;
        EXPECT_NEAR(b.max[k], hi[k], tol) << "axis " << k;
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// The page checksum.

TEST(E57Pages, Crc32cOfPagesAndOtherLengthsMatchesItsDefinition) {
    std::mt19937 rng(7);
    std::string bytes(2100, '\0');
    const auto check = [&](std::size_t n) {
        for (char& c : bytes) c = char(rng());
        const auto got = io::e57::crc32c(reinterpret_cast<const std::byte*>(bytes.data()), n);
        EXPECT_EQ(got, e57t::crc32c(bytes.data(), n)) << n << " bytes";
    };
    for (int k = 0; k < 200; ++k) check(1020);  // a page's payload: the three-lane path
    for (std::size_t n = 0; n <= 2100; n += 7) check(n);
    std::fill(bytes.begin(), bytes.end(), '\xFF');
    EXPECT_EQ(io::e57::crc32c(reinterpret_cast<const std::byte*>(bytes.data()), 1020), e57t::crc32c(bytes.data(), 1020));
    EXPECT_EQ(io::e57::crc32c(reinterpret_cast<const std::byte*>("123456789"), 9), 0xE3069283u);  // the check value
}

// ---------------------------------------------------------------------------------------------------------
// Files written by other programs.

TEST(E57Shared, BunnyDoubleHasItsPointsWithinItsDeclaredBounds) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    const io::CloudFile f = io::read_cloud(dir / "bunnyDouble.e57");
    EXPECT_EQ(f.cloud.size(), 30571u);
    ASSERT_EQ(f.scans.size(), 1u);
    EXPECT_EQ(f.scans[0].name, "bunny");
    EXPECT_FALSE(f.viewpoint.has_value()) << "the bunny has no pose";
    EXPECT_FALSE(f.cloud.has_scan_id());
    // cartesianBounds as the XML of the file gives them (written by the E57 reference implementation).
    const double lo[3] = {-9.4688999999999995e-002, 4.0010999999999998e-002, -6.1872999999999997e-002};
    const double hi[3] = {6.1008999999999994e-002, 1.8732099999999999e-001, 5.8798999999999997e-002};
    expect_bounds(f.cloud.bounds(), lo, hi, 1e-7);
}

TEST(E57Shared, ColouredCubesFloatAndDoubleAgree) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    const io::CloudFile s = io::read_cloud(dir / "ColouredCubeFloat.e57");
    const io::CloudFile d = io::read_cloud(dir / "ColouredCubeDouble.e57");
    ASSERT_EQ(s.cloud.size(), 7680u);
    ASSERT_EQ(d.cloud.size(), 7680u);
    ASSERT_TRUE(s.cloud.has_rgb());
    ASSERT_TRUE(d.cloud.has_rgb());
    std::set<std::tuple<int, int, int>> colours;
    for (std::size_t i = 0; i < 7680; ++i) {
        ASSERT_NEAR(s.cloud.x[i], d.cloud.x[i], 1e-7) << i;
        ASSERT_NEAR(s.cloud.y[i], d.cloud.y[i], 1e-7) << i;
        ASSERT_NEAR(s.cloud.z[i], d.cloud.z[i], 1e-7) << i;
        ASSERT_EQ(s.cloud.rgb[i], d.cloud.rgb[i]) << i;
        colours.insert({s.cloud.rgb[i].r, s.cloud.rgb[i].g, s.cloud.rgb[i].b});
    }
    // Its faces are pure red, green and blue (8-bit Integer colour, colorLimits 0..255).
    EXPECT_EQ(colours, (std::set<std::tuple<int, int, int>>{{255, 0, 0}, {0, 255, 0}, {0, 0, 255}}));
    const double lo[3] = {-0.5, -0.5, -0.5}, hi[3] = {0.5, 0.5, 0.5};  // the prototype's minimum/maximum
    expect_bounds(d.cloud.bounds(), lo, hi, 1e-6);
}

TEST(E57Shared, ColourRepresentationMatchesTheLasHeaderItCameFrom) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    const fs::path p = dir / "ColourRepresentation.e57";
    const io::CloudFile f = io::read_cloud(p);
    ASSERT_EQ(f.cloud.size(), 153u);
    ASSERT_TRUE(f.cloud.has_rgb());
    // las2e57 kept the original LAS header as a blob (XML: fileOffset 48, length 227; after the blob
    // section's 16-byte header, inside page 0): its point count and bounds are an independent record of
    // what the ScaledInteger coordinates encode.
    const std::string bytes = slurp(p);
    const std::string las = bytes.substr(48 + 16, 227);
    ASSERT_EQ(las.substr(0, 4), "LASF");
    EXPECT_EQ(get<std::uint32_t>(las, 107), 153u);
    const double hi[3] = {get<double>(las, 179), get<double>(las, 195), get<double>(las, 211)};
    const double lo[3] = {get<double>(las, 187), get<double>(las, 203), get<double>(las, 219)};
    expect_bounds(f.cloud.bounds(), lo, hi, 0.0005);
    // ScaledInteger at 1 mm: every coordinate is a whole number of millimetres.
    std::map<std::tuple<int, int, int>, int> colours;
    for (std::size_t i = 0; i < f.cloud.size(); ++i) {
        const Eigen::Vector3d w = f.cloud.world(i) * 1000.0;
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(w[k], std::round(w[k]), 1e-3) << "point " << i;
        ++colours[{f.cloud.rgb[i].r, f.cloud.rgb[i].g, f.cloud.rgb[i].b}];
    }
    // 16-bit colour (0..65535) keeps its top 8 bits: full red, green and blue, as the LAS had them.
    EXPECT_EQ(colours, (std::map<std::tuple<int, int, int>, int>{{{255, 0, 0}, 50}, {{0, 255, 0}, 52}, {{0, 0, 255}, 51}}));
}

TEST(E57Shared, ZeroPointsIsAValidEmptyScan) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    const io::CloudFile f = io::read_cloud(dir / "ZeroPoints.e57");
    EXPECT_EQ(f.cloud.size(), 0u);
    ASSERT_EQ(f.scans.size(), 1u);
    Context ctx;
    const ScanSet set = io::read_scan_set({dir / "ZeroPoints.e57"}, {}, ctx);
    EXPECT_EQ(set.scans.size(), 1u);
    EXPECT_EQ(set.points.size(), 0u);
}

TEST(E57Shared, BrokenFilesAreRefusedWithOneLine) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    expect_read_error(dir / "ZeroPointsInvalid.e57", "invalid CompressedVector header");
    expect_read_error(dir / "InvalidCVHeader.e57", "invalid CompressedVector header");
    expect_read_error(dir / "bad-crc.e57", "page 0");
    expect_read_error(dir / "bad-crc.e57", "CRC-32C");
    expect_read_error(dir / "empty.e57", "no 3D scans");
}

TEST(E57Shared, TruncatedAndLyingBunniesAreRefused) {
    INDOORMAP_REQUIRE_SHARED(dir, "e57");
    test::TempDir d;
    const std::string bunny = slurp(dir / "bunnyDouble.e57");
    write_bytes(d / "cut.e57", bunny.substr(0, 500000));
    expect_read_error(d / "cut.e57", "truncated");
    write_bytes(d / "head.e57", bunny.substr(0, 30));
    expect_read_error(d / "head.e57", "truncated");
    // Whole pages kept and the header's length made to match: the XML is then past the end.
    std::string pages = bunny.substr(0, 100 * 1024);
    const std::uint64_t len = pages.size();
    std::memcpy(pages.data() + 16, &len, 8);
    e57t::fix_checksums(pages);
    write_bytes(d / "pages.e57", pages);
    expect_read_error(d / "pages.e57", "XML section");
    // One byte changed in the points: the page it is on is named.
    std::string flipped = bunny;
    flipped[5 * 1024 + 17] ^= 0x20;
    write_bytes(d / "flip.e57", flipped);
    expect_read_error(d / "flip.e57", "page 5 ");
}

// ---------------------------------------------------------------------------------------------------------
// Files built byte by byte.

namespace {

struct Expected {
    std::vector<Eigen::Vector3d> points;  // file frame
    std::vector<bool> valid;
};

// Scan A: ScaledInteger coordinates (18 bits at 0.1 mm), a 12-bit intensity, turned 90 degrees about z and
// moved; scan B: spherical Float coordinates with an invalid state, 16-bit colour, moved only.
std::vector<e57t::Scan> two_scans(Expected& ea, Expected& eb) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::int64_t> coord(-100000, 100000);
    const std::size_t na = 5000, nb = 3001;
    std::vector<std::int64_t> ax(na), ay(na), az(na), ai(na);
    const double c = std::cos(M_PI / 2), s = std::sin(M_PI / 2);
    for (std::size_t i = 0; i < na; ++i) {
        ax[i] = coord(rng), ay[i] = coord(rng), az[i] = coord(rng), ai[i] = std::int64_t(rng() % 4096);
        const Eigen::Vector3d p(double(ax[i]) * 1e-4, double(ay[i]) * 1e-4, double(az[i]) * 1e-4);
        ea.points.push_back(Eigen::Vector3d(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()) + Eigen::Vector3d(10, 20, 1.5));
        ea.valid.push_back(true);
    }
    e57t::Scan a;
    const double h = std::sqrt(0.5);
    a.header_xml = "<name type=\"String\"><![CDATA[north room]]></name>" + e57t::pose_xml(h, 0, 0, h, 10, 20, 1.5);
    a.fields = {e57t::integer_field("cartesianX", -100000, 100000, ax, "1e-4"),
                e57t::integer_field("cartesianY", -100000, 100000, ay, "1e-4"),
                e57t::integer_field("cartesianZ", -100000, 100000, az, "1e-4"),
                e57t::integer_field("intensity", 0, 4095, ai)};
    a.records = na;
    a.packet_bytes = 1000;

    std::uniform_real_distribution<double> range(0.5, 30.0), azim(-M_PI, M_PI), elev(-1.2, 1.2);
    std::vector<double> r(nb), th(nb), ph(nb);
    std::vector<std::int64_t> inv(nb), red(nb), green(nb), blue(nb);
    for (std::size_t i = 0; i < nb; ++i) {
        r[i] = range(rng), th[i] = azim(rng), ph[i] = elev(rng);
        inv[i] = i % 7 == 3 ? 2 : 0;
        red[i] = std::int64_t(rng() % 65536), green[i] = std::int64_t(rng() % 65536), blue[i] = std::int64_t(rng() % 65536);
        eb.points.push_back(Eigen::Vector3d(r[i] * std::cos(ph[i]) * std::cos(th[i]), r[i] * std::cos(ph[i]) * std::sin(th[i]),
                                            r[i] * std::sin(ph[i])) +
                            Eigen::Vector3d(-3, 4, 0));
        eb.valid.push_back(inv[i] == 0);
    }
    e57t::Scan b;
    b.header_xml = "<guid type=\"String\"><![CDATA[{south}]]></guid>" + e57t::pose_xml(1, 0, 0, 0, -3, 4, 0);
    b.fields = {e57t::float_field("sphericalRange", r), e57t::float_field("sphericalAzimuth", th),
                e57t::float_field("sphericalElevation", ph), e57t::integer_field("sphericalInvalidState", 0, 2, inv),
                e57t::integer_field("colorRed", 0, 65535, red), e57t::integer_field("colorGreen", 0, 65535, green),
                e57t::integer_field("colorBlue", 0, 65535, blue)};
    b.records = nb;
    b.packet_bytes = 2048;
    return {a, b};
}

}  // namespace

TEST(E57Handmade, TwoScansWithPosesGiveTheirPointsAndViewpoints) {
    test::TempDir d;
    Expected ea, eb;
    write_bytes(d / "two.e57", e57t::make_file(two_scans(ea, eb)));
    const io::CloudFile f = io::read_cloud(d / "two.e57");
    ASSERT_EQ(f.scans.size(), 2u);
    EXPECT_FALSE(f.viewpoint.has_value()) << "two scans have no single viewpoint";
    EXPECT_EQ(f.scans[0].name, "north room");
    EXPECT_EQ(f.scans[1].name, "{south}");
    const std::size_t valid_b = std::size_t(std::count(eb.valid.begin(), eb.valid.end(), true));
    EXPECT_EQ(f.dropped_flagged, eb.points.size() - valid_b);
    ASSERT_EQ(f.cloud.size(), ea.points.size() + valid_b);
    EXPECT_EQ(f.scans[0].begin, 0u);
    EXPECT_EQ(f.scans[0].end, ea.points.size());
    EXPECT_EQ(f.scans[1].end, f.cloud.size());
    ASSERT_TRUE(f.scans[0].viewpoint && f.scans[1].viewpoint);
    EXPECT_LT((f.scans[0].viewpoint->position - Eigen::Vector3d(10, 20, 1.5)).norm(), 1e-12);
    EXPECT_LT((f.scans[1].viewpoint->position - Eigen::Vector3d(-3, 4, 0)).norm(), 1e-12);
    std::size_t j = 0;
    for (std::size_t i = 0; i < ea.points.size(); ++i, ++j) {
        ASSERT_LT((f.cloud.world(j) - ea.points[i]).norm(), 1e-5) << "scan A point " << i;
        ASSERT_EQ(f.cloud.scan_id[j], 0);
    }
    ASSERT_TRUE(f.cloud.has_intensity() && f.cloud.has_rgb());
    for (std::size_t i = 0; i < eb.points.size(); ++i) {
        if (!eb.valid[i]) continue;
        ASSERT_LT((f.cloud.world(j) - eb.points[i]).norm(), 1e-5) << "scan B point " << i;
        ASSERT_EQ(f.cloud.scan_id[j], 1);
        ++j;
    }
    // read_scan_set makes the file two scans with their viewpoints: none has to be given.
    Context ctx;
    const ScanSet set = io::read_scan_set({d / "two.e57"}, {}, ctx);
    ASSERT_EQ(set.scans.size(), 2u);
    EXPECT_EQ(set.viewpoint_count(), 2u);
    EXPECT_EQ(set.scans[1].name, "{south}");
    EXPECT_EQ(set.scans[1].begin, ea.points.size());
    EXPECT_EQ(set.points.size(), f.cloud.size());
    EXPECT_EQ(set.points.scan_id[set.points.size() - 1], 1);
}

TEST(E57Handmade, IntegersOfEveryBitWidthAcrossPackets) {
    // One scan per width 1..64 with its values as the time field (a double, exact up to 53 bits), in packets
    // of a few bytes so that values straddle packets and pages.
    std::vector<e57t::Scan> scans;
    std::vector<std::vector<std::int64_t>> expected;
    std::mt19937_64 rng(11);
    for (unsigned w = 1; w <= 64; ++w) {
        const std::int64_t lo = w == 64 ? std::numeric_limits<std::int64_t>::min() : -(std::int64_t(1) << (w - 1)) + 5;
        const std::int64_t hi = w == 64 ? std::numeric_limits<std::int64_t>::max() : lo + (std::int64_t(1) << (w - 1)) + (std::int64_t(1) << (w - 1)) - 1;
        const std::size_t n = 97 + w;
        std::vector<std::int64_t> v(n);
        // Values over the whole range, its ends included (64 bits: any value).
        const std::uint64_t span = std::uint64_t(hi) - std::uint64_t(lo);
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint64_t r = w == 64 ? rng() : rng() % (span + 1);
            v[i] = i == 0 ? lo : i == 1 ? hi : std::int64_t(std::uint64_t(lo) + r);
        }
        std::vector<double> xs(n, 1.0);
        e57t::Scan s;
        s.fields = {e57t::float_field("cartesianX", xs), e57t::float_field("cartesianY", xs),
                    e57t::float_field("cartesianZ", xs), e57t::integer_field("timeStamp", lo, hi, v)};
        ASSERT_EQ(s.fields.back().bits, w);
        s.records = n;
        s.packet_bytes = 5 + w % 7;
        s.empty_and_index_packets = w % 2 == 0;
        scans.push_back(s);
        expected.push_back(v);
    }
    test::TempDir d;
    write_bytes(d / "widths.e57", e57t::make_file(scans));
    const io::CloudFile f = io::read_cloud(d / "widths.e57");
    ASSERT_EQ(f.scans.size(), 64u);
    ASSERT_TRUE(f.cloud.has_time());
    for (std::size_t k = 0; k < 64; ++k)
        for (std::size_t i = 0; i < expected[k].size(); ++i)
            ASSERT_EQ(f.cloud.time[f.scans[k].begin + i], double(expected[k][i])) << "width " << k + 1 << " value " << i;
}

TEST(E57Handmade, LyingFilesAreRefusedWithOneLine) {
    test::TempDir d;
    Expected ea, eb;
    const std::string good = e57t::make_file(two_scans(ea, eb));
    const auto with = [&](const std::string& name, auto change) {
        std::string s = good;
        change(s);
        e57t::fix_checksums(s);
        write_bytes(d / name, s);
        return d / name;
    };
    const auto xml = [&](const std::string& name, const std::string& from, const std::string& to) {
        write_bytes(d / name, e57t::edit_xml(good, [&](std::string& x) { x.replace(x.find(from), from.size(), to); }));
        return d / name;
    };
    // recordCounts larger than the sections hold: refused before anything is allocated for them.
    expect_read_error(xml("more.e57", "recordCount=\"5000\"", "recordCount=\"5001\""), "section ends before field");
    expect_read_error(xml("count.e57", "recordCount=\"5000\"", "recordCount=\"9999\""), "declares 9999 points");
    expect_read_error(xml("huge.e57", "recordCount=\"3001\"", "recordCount=\"18446744073709551615\""), "declares");
    expect_read_error(xml("notint.e57", "recordCount=\"3001\"", "recordCount=\"3e3\""), "recordCount");
    expect_read_error(xml("offset.e57", "fileOffset=\"48\"", "fileOffset=\"99999999\""), "past the end");
    expect_read_error(xml("nocoords.e57", "cartesianZ", "cartesianW"), "neither cartesianX/Y/Z");
    expect_read_error(xml("minmax.e57", "minimum=\"0\" maximum=\"4095\"", "minimum=\"4095\" maximum=\"0\""), "above its maximum");
    expect_read_error(xml("pose.e57", "<w type=\"Float\">", "<w type=\"Float\">x"), "not a finite number");
    std::string nest;
    for (int k = 0; k < 40; ++k) nest += "<s type=\"Structure\">";
    for (int k = 0; k < 40; ++k) nest += "</s>";
    expect_read_error(xml("deep.e57", "<prototype type=\"Structure\">", "<prototype type=\"Structure\">" + nest), "too deeply");
    expect_read_error(with("garbage.e57", [](std::string& s) { s.replace(s.find("<data3D"), 7, "<data3D<"); }), "XML section");
    expect_read_error(with("xmllen.e57", [](std::string& s) {
                     const std::uint64_t n = 1ull << 40;
                     std::memcpy(s.data() + 32, &n, 8);
                 }),
                 "does not fit");
    expect_read_error(with("xmloff.e57", [](std::string& s) {
                     const std::uint64_t n = 1021;  // inside page 0's checksum
                     std::memcpy(s.data() + 24, &n, 8);
                 }),
                 "checksum");
    expect_read_error(with("len.e57", [](std::string& s) {
                     const std::uint64_t n = s.size() + 1024;
                     std::memcpy(s.data() + 16, &n, 8);
                 }),
                 "truncated");
    // The first data packet's first bytestream length made larger than the packet.
    expect_read_error(with("stream.e57", [](std::string& s) {
                     const std::size_t packet = 48 + 32 + 8;  // header, section header, the empty packet
                     s[packet + 6] = char(0xFF);
                     s[packet + 7] = char(0xFF);
                 }),
                 "overrun");
    expect_read_error(with("ptype.e57", [](std::string& s) { s[48 + 32 + 8] = 7; }), "unknown packet type");
    expect_read_error(with("proto.e57", [](std::string& s) { s.replace(s.find("type=\"ScaledInteger\""), 20, "type=\"String\"       "); }),
                 "cannot hold");
}

// ---------------------------------------------------------------------------------------------------------
// Our writer.

TEST(E57Write, TwoScansReadBackWithTheirViewpoints) {
    test::TempDir d;
    // Georeferenced, with an origin the reader picks again from the first point (100 m steps).
    PointCloud c = test::random_cloud(20000, Eigen::Vector3d(500100, 4200300, 200));
    io::WriteOptions o;
    Viewpoint v0;
    v0.position = Eigen::Vector3d(500101.5, 4200299.25, 201.5);
    Viewpoint v1;
    v1.position = Eigen::Vector3d(500095, 4200310, 200.75);
    v1.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.3, 1).normalized()));
    o.scans = {{"first", v0, 0, 12000}, {"second", v1, 12000, 20000}};
    io::write_cloud(d / "w.e57", c, o);
    const io::CloudFile f = io::read_cloud(d / "w.e57");
    ASSERT_EQ(f.cloud.size(), c.size());
    ASSERT_EQ(f.cloud.origin, c.origin);
    ASSERT_EQ(f.scans.size(), 2u);
    EXPECT_EQ(f.scans[0].name, "first");
    EXPECT_EQ(f.scans[1].name, "second");
    EXPECT_EQ(f.scans[1].begin, 12000u);
    ASSERT_TRUE(f.scans[0].viewpoint && f.scans[1].viewpoint);
    EXPECT_EQ(f.scans[0].viewpoint->position, v0.position);
    EXPECT_EQ(f.scans[1].viewpoint->position, v1.position);
    EXPECT_LT(f.scans[1].viewpoint->orientation.angularDistance(v1.orientation), 1e-12);
    ASSERT_TRUE(f.cloud.has_intensity() && f.cloud.has_rgb() && f.cloud.has_time());
    for (std::size_t i = 0; i < c.size(); ++i) {
        // Unrotated scan: the same floats; rotated: within the rounding of the rotation and back (< 1 um).
        if (i < 12000) ASSERT_EQ(f.cloud.local(i), c.local(i)) << i;
        else ASSERT_LE((f.cloud.world(i) - c.world(i)).cwiseAbs().maxCoeff(), 1e-6) << i;
        ASSERT_EQ(f.cloud.intensity[i], c.intensity[i]);
        ASSERT_EQ(f.cloud.rgb[i], c.rgb[i]);
        ASSERT_EQ(f.cloud.time[i], c.time[i]);
        ASSERT_EQ(f.cloud.scan_id[i], i < 12000 ? 0 : 1);
    }
    Context ctx;
    const ScanSet set = io::read_scan_set({d / "w.e57"}, {}, ctx);
    ASSERT_EQ(set.scans.size(), 2u);
    EXPECT_EQ(set.viewpoint_count(), 2u);
    EXPECT_EQ(set.scans[1].viewpoint->position, v1.position);
}

TEST(E57Write, OneScanReadsBackAndWritesTheSameBytes) {
    test::TempDir d;
    const PointCloud c = test::random_cloud(70000);  // several data packets
    io::WriteOptions o;
    o.viewpoint = Viewpoint{};
    o.viewpoint->position = {1, 2, 3};
    io::write_cloud(d / "one.e57", c, o);
    const io::CloudFile f = io::read_cloud(d / "one.e57");
    ASSERT_EQ(f.cloud.size(), c.size());
    ASSERT_TRUE(f.viewpoint.has_value());
    EXPECT_EQ(f.viewpoint->position, Eigen::Vector3d(1, 2, 3));
    for (std::size_t i = 0; i < c.size(); ++i) ASSERT_EQ(f.cloud.local(i), c.local(i)) << i;
    io::WriteOptions again;
    again.viewpoint = f.viewpoint;
    PointCloud back = f.cloud;
    back.classification = c.classification;  // not an E57 field: the writer ignores it either way
    io::write_cloud(d / "again.e57", back, again);
    EXPECT_EQ(slurp(d / "one.e57"), slurp(d / "again.e57"));

    io::write_cloud(d / "none.e57", PointCloud{});
    const io::CloudFile e = io::read_cloud(d / "none.e57");
    EXPECT_EQ(e.cloud.size(), 0u);
    EXPECT_EQ(e.scans.size(), 1u);
}

// ---------------------------------------------------------------------------------------------------------
// Fuzzing: mutated files end in success or one InputError, never a crash, a hang or another exception.

namespace {

std::vector<std::pair<std::string, std::string>> fuzz_sources() {
    std::vector<std::pair<std::string, std::string>> out;
    Expected ea, eb;
    std::vector<e57t::Scan> scans = two_scans(ea, eb);
    for (auto& s : scans) s.records = std::min<std::size_t>(s.records, 700);  // small: fast under ASan
    for (auto& s : scans)
        for (auto& f : s.fields) f.values.resize(s.records);
    out.push_back({"handmade", e57t::make_file(scans)});
    const fs::path dir = test::shared_data("e57");
    if (!dir.empty())
        for (const char* n : {"ColourRepresentation.e57", "ColouredCubeFloat.e57", "ZeroPoints.e57", "InvalidCVHeader.e57",
                              "bunnyDouble.e57"})
            out.push_back({n, slurp(dir / n)});
    return out;
}

// One mutation of `s`, chosen by `kind`; positions are drawn from `rng`.
std::string mutate(std::string s, int kind, std::mt19937& rng) {
    const auto pick = [&](std::size_t lo, std::size_t hi) {
        return hi <= lo ? lo : lo + std::size_t(rng() % (hi - lo));
    };
    const std::size_t xml_at = std::size_t(get<std::uint64_t>(s, 24) / 1024 * 1020 + get<std::uint64_t>(s, 24) % 1024);
    const std::size_t xml_phys = std::size_t(get<std::uint64_t>(s, 24));
    switch (kind) {
        case 0:  // flip bytes anywhere, checksums left wrong
            for (int k = 0; k < 4; ++k) s[pick(0, s.size())] ^= char(1 << (rng() % 8));
            return s;
        case 1:  // truncate
            return s.substr(0, pick(1, s.size()));
        case 2:  // flip bytes in the binary sections (before the XML), checksums fixed
            for (int k = 0; k < 3; ++k) s[pick(48, std::min(xml_phys, std::size_t(48 + 400)))] ^= char(1 << (rng() % 8));
            break;
        case 3: {  // overwrite a 2- or 8-byte length at a section/packet header position with a large value
            const std::size_t at = pick(48, std::min(xml_phys, std::size_t(48 + 120)));
            const std::uint64_t v = rng() % 2 ? 0xFFFFull : (std::uint64_t(rng()) << 20);
            std::memcpy(s.data() + std::min(at, s.size() - 8), &v, rng() % 2 ? 2 : 8);
            break;
        }
        case 4: {  // change a digit or character in the XML
            const std::size_t phys = xml_phys + pick(0, s.size() - xml_phys);
            if (phys % 1024 < 1020) {
                const char c = s[phys];
                s[phys] = c >= '0' && c <= '9' ? char('0' + rng() % 10) : "<>\"/ x9-"[rng() % 8];
            }
            break;
        }
        default: {  // whole pages kept, the header made to agree
            const std::size_t pages = std::max<std::size_t>(1, pick(1, s.size() / 1024));
            s.resize(pages * 1024);
            const std::uint64_t len = s.size();
            std::memcpy(s.data() + 16, &len, 8);
            break;
        }
    }
    (void)xml_at;
    e57t::fix_checksums(s);
    return s;
}

}  // namespace

TEST(E57Fuzz, MutatedFilesGiveSuccessOrInputError) {
    test::TempDir d;
    const auto sources = fuzz_sources();
    std::mt19937 rng(2024);
    std::size_t files = 0, errors = 0, deep = 0;
    std::map<std::string, int> kinds;  // error messages with the file and numbers taken out
    const int per_source = sources.size() > 1 ? 48 : 240;
    for (const auto& [name, bytes] : sources) {
        for (int m = 0; m < per_source; ++m) {
            const std::string mutated = mutate(bytes, m % 6, rng);
            const fs::path p = d / ("m" + std::to_string(files++) + ".e57");
            write_bytes(p, mutated);
            try {
                const io::CloudFile f = io::read_cloud(p);
                EXPECT_EQ(f.cloud.size(), f.scans.empty() ? 0 : f.scans.back().end);
            } catch (const InputError& e) {
                ++errors;
                EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
                std::string kind;
                for (char ch : e.problem()) kind += std::isdigit(static_cast<unsigned char>(ch)) ? '#' : ch;
                ++kinds[kind.substr(0, 60)];
                deep += kind.find("CRC") == std::string::npos && kind.find("truncated") == std::string::npos;
            } catch (const std::exception& e) {
                ADD_FAILURE() << name << " mutation " << m << ": not an InputError: " << e.what();
            }
            fs::remove(p);
        }
    }
    EXPECT_GE(files, 200u);
    EXPECT_GT(errors, files / 2) << "most mutations should be caught";
    // Fixed checksums let mutations reach the XML and the binary sections.
    EXPECT_GT(deep, files / 4) << "few mutations got past the page checksums";
    std::string summary;
    for (const auto& [k, n] : kinds) summary += "  " + std::to_string(n) + "x " + k + "\n";
    std::printf("fuzz: %zu files, %zu InputErrors (%zu past the checksums and lengths), %zu kinds:\n%s", files, errors,
                deep, kinds.size(), summary.c_str());
}
