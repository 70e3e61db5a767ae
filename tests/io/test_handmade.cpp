// Files written by hand (byte by byte or as literal text), as other tools write them.
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

extern "C" {
#include <liblzf/lzf.h>
}

#include <bit>
#include <charconv>
#include <cstring>
#include <fstream>

using namespace indoormap;

namespace {

using test::write_bytes;

template <class T>
void put(std::string& s, T v, bool big_endian = false) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_endian) std::reverse(b, b + sizeof(T));
    s.append(b, sizeof(T));
}

}  // namespace

TEST(HandmadePly, AsciiWithCommentsFacesAndLabels) {
    test::TempDir dir;
    write_bytes(dir / "a.ply",
                "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\nproperty float x\nproperty float y\n"
                "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty int label\n"
                "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                "0 0 0 255 0 0 7\n1.5 0 0.25 0 255 0 -3\n0 2 1 0 0 255 100000\n3 0 1 2\n");
    const auto f = io::read_cloud(dir / "a.ply");
    ASSERT_EQ(f.cloud.size(), 3u);
    EXPECT_FLOAT_EQ(f.cloud.x[1], 1.5f);
    EXPECT_FLOAT_EQ(f.cloud.z[1], 0.25f);
    EXPECT_EQ(f.cloud.rgb[2], (Rgb{0, 0, 255}));
    const ScalarField* label = f.cloud.find_field("label");
    ASSERT_NE(label, nullptr);
    EXPECT_EQ(label->type, ScalarType::Int32);
    EXPECT_EQ(label->values[1], -3.0f);
    EXPECT_EQ(label->values[2], 100000.0f);
}

TEST(HandmadePly, BinaryBigEndianDoublesAfterAnotherElement) {
    test::TempDir dir;
    std::string s =
        "ply\nformat binary_big_endian 1.0\nelement camera 1\nproperty float view_px\nelement vertex 2\n"
        "property double x\nproperty double y\nproperty double z\nproperty ushort intensity\nend_header\n";
    put(s, 9.0f, true);  // the camera element
    put(s, 512345.125, true);
    put(s, 5412345.5, true);
    put(s, 301.25, true);
    put(s, std::uint16_t(1234), true);
    put(s, 512346.0, true);
    put(s, 5412344.0, true);
    put(s, 302.0, true);
    put(s, std::uint16_t(65535), true);
    write_bytes(dir / "be.ply", s);
    const auto f = io::read_cloud(dir / "be.ply");
    ASSERT_EQ(f.cloud.size(), 2u);
    EXPECT_NEAR(f.cloud.world(0).x(), 512345.125, 1e-6);
    EXPECT_NEAR(f.cloud.world(0).y(), 5412345.5, 1e-6);
    EXPECT_NEAR(f.cloud.world(1).z(), 302.0, 1e-6);
    EXPECT_EQ(f.cloud.intensity[0], 1234.0f);
    EXPECT_EQ(f.cloud.intensity[1], 65535.0f);
    EXPECT_EQ(f.encoding, "binary_big_endian");
}

TEST(HandmadePcd, AsciiWithViewpointAndPackedColour) {
    test::TempDir dir;
    const std::uint32_t red = 0x00FF0000u, teal = 0x00008080u;
    float fr, ft;
    std::memcpy(&fr, &red, 4);
    std::memcpy(&ft, &teal, 4);
    char br[32], bt[32];
    *std::to_chars(br, br + 31, fr).ptr = 0;
    *std::to_chars(bt, bt + 31, ft).ptr = 0;
    write_bytes(dir / "a.pcd", std::string("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb intensity\nSIZE 4 4 4 4 4\n"
                                           "TYPE F F F F F\nCOUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                                           "VIEWPOINT 1 2 3 1 0 0 0\nPOINTS 2\nDATA ascii\n") +
                                   "0.5 0.25 -1 " + br + " 12\n1 2 3 " + bt + " 13\n");
    const auto f = io::read_cloud(dir / "a.pcd");
    ASSERT_EQ(f.cloud.size(), 2u);
    EXPECT_EQ(f.cloud.rgb[0], (Rgb{255, 0, 0}));
    EXPECT_EQ(f.cloud.rgb[1], (Rgb{0, 128, 128}));
    EXPECT_EQ(f.cloud.intensity[1], 13.0f);
    ASSERT_TRUE(f.viewpoint);
    EXPECT_EQ(f.viewpoint->position, Eigen::Vector3d(1, 2, 3));
}

TEST(HandmadePcd, BinaryCompressedIsColumnMajor) {
    test::TempDir dir;
    const std::size_t n = 1000;
    std::string cols;
    for (std::size_t i = 0; i < n; ++i) put(cols, float(i) * 0.01f);    // x
    for (std::size_t i = 0; i < n; ++i) put(cols, -float(i) * 0.02f);   // y
    for (std::size_t i = 0; i < n; ++i) put(cols, 1.5f);                // z
    for (std::size_t i = 0; i < n; ++i) put(cols, std::uint32_t(i));    // label
    std::vector<char> packed(cols.size() * 2 + 64);
    const unsigned csize = lzf_compress(cols.data(), unsigned(cols.size()), packed.data(), unsigned(packed.size()));
    ASSERT_GT(csize, 0u);
    std::string s = "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 1000\n"
                    "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000\nDATA binary_compressed\n";
    put(s, std::uint32_t(csize));
    put(s, std::uint32_t(cols.size()));
    s.append(packed.data(), csize);
    write_bytes(dir / "c.pcd", s);
    const auto f = io::read_cloud(dir / "c.pcd");
    ASSERT_EQ(f.cloud.size(), n);
    EXPECT_FLOAT_EQ(f.cloud.x[500], 5.0f);
    EXPECT_FLOAT_EQ(f.cloud.y[10], -0.2f);
    EXPECT_FLOAT_EQ(f.cloud.z[999], 1.5f);
    EXPECT_EQ(f.cloud.find_field("label")->values[777], 777.0f);
}

TEST(HandmadePcd, OrganisedCloudSkipsNaNPixels) {
    test::TempDir dir;
    std::string s = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\n"
                    "POINTS 4\nDATA binary\n";
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (float v : {0.f, 0.f, 1.f, nan, nan, nan, 1.f, 1.f, 1.f, 2.f, 2.f, 2.f}) put(s, v);
    write_bytes(dir / "o.pcd", s);
    const auto f = io::read_cloud(dir / "o.pcd");
    EXPECT_EQ(f.cloud.size(), 3u);
    EXPECT_EQ(f.dropped_invalid, 1u);
}

namespace {
// A LAS file by the book: header (227/375 bytes), no VLR, point records.
std::string make_las(int minor, int format, std::uint16_t record_length, const std::vector<std::array<std::int32_t, 3>>& xyz,
                     double scale, double offset, bool with_rgb16) {
    const std::size_t header = minor >= 4 ? 375 : 227;
    std::string s(header, '\0');
    std::memcpy(s.data(), "LASF", 4);
    s[24] = 1;
    s[25] = char(minor);
    auto at = [&](std::size_t off, auto v) { std::memcpy(s.data() + off, &v, sizeof v); };
    at(94, std::uint16_t(header));
    at(96, std::uint32_t(header));
    at(100, std::uint32_t(0));
    s[104] = char(format);
    at(105, record_length);
    at(107, std::uint32_t(format >= 6 ? 0 : xyz.size()));
    for (int k = 0; k < 3; ++k) {
        at(131 + 8 * std::size_t(k), scale);
        at(155 + 8 * std::size_t(k), offset);
    }
    if (minor >= 4) at(247, std::uint64_t(xyz.size()));
    for (std::size_t i = 0; i < xyz.size(); ++i) {
        std::string r(record_length, '\0');
        std::memcpy(r.data(), xyz[i].data(), 12);
        const std::uint16_t inten = std::uint16_t(100 + i);
        std::memcpy(r.data() + 12, &inten, 2);
        if (format < 6) r[15] = char(0x20 | 6);  // synthetic flag bit + class 6 (building)
        else r[16] = char(66);
        if (with_rgb16) {
            const std::size_t off = format == 3 ? 28 : format == 2 ? 20 : 30;
            const std::uint16_t c[3] = {65535, 32896, 0};
            std::memcpy(r.data() + off, c, 6);
        }
        s += r;
    }
    return s;
}
}  // namespace

TEST(HandmadeLas, Format3ScaleOffsetAnd16BitColour) {
    test::TempDir dir;
    write_bytes(dir / "a.las", make_las(2, 3, 34, {{100, 200, 300}, {-100, 0, 5}}, 0.01, 1000.0, true));
    const auto f = io::read_cloud(dir / "a.las");
    ASSERT_EQ(f.cloud.size(), 2u);
    EXPECT_NEAR(f.cloud.world(0).x(), 1001.0, 1e-9);
    EXPECT_NEAR(f.cloud.world(0).z(), 1003.0, 1e-9);
    EXPECT_NEAR(f.cloud.world(1).x(), 999.0, 1e-9);
    EXPECT_EQ(f.cloud.classification[0], 6);  // flag bits masked off
    EXPECT_EQ(f.cloud.intensity[1], 101.0f);
    EXPECT_EQ(f.cloud.rgb[0], (Rgb{255, 128, 0}));
    EXPECT_EQ(f.encoding, "LAS 1.2 format 3");
}

TEST(HandmadeLas, Format8WithExtraRecordBytes) {
    test::TempDir dir;
    // Record length 40 = 38 (format 8) + 2 undocumented extra bytes, which must be skipped correctly.
    write_bytes(dir / "b.las", make_las(4, 8, 40, {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, 0.001, 0.0, true));
    const auto f = io::read_cloud(dir / "b.las");
    ASSERT_EQ(f.cloud.size(), 3u);
    EXPECT_NEAR(f.cloud.world(2).y(), 0.008, 1e-7);
    EXPECT_EQ(f.cloud.classification[1], 66);  // full byte in formats 6-10
    EXPECT_EQ(f.cloud.rgb[2], (Rgb{255, 128, 0}));
}

TEST(HandmadeLas, AllPointFormatsRead) {
    test::TempDir dir;
    const std::size_t sizes[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
    for (int fmt = 0; fmt <= 10; ++fmt) {
        const auto p = dir / ("f" + std::to_string(fmt) + ".las");
        write_bytes(p, make_las(4, fmt, std::uint16_t(sizes[fmt]), {{1000, 2000, 3000}}, 0.001, 10.0, false));
        const auto f = io::read_cloud(p);
        ASSERT_EQ(f.cloud.size(), 1u) << "format " << fmt;
        EXPECT_NEAR(f.cloud.world(0).y(), 12.0, 1e-9) << "format " << fmt;
    }
}

TEST(HandmadeText, CsvWithHeader) {
    test::TempDir dir;
    write_bytes(dir / "a.csv", "X,Y,Z,Intensity,Room\n1.5,2.5,0.25,100,3\n-1,-2,-3,7,4\n");
    const auto f = io::read_cloud(dir / "a.csv");
    ASSERT_EQ(f.cloud.size(), 2u);
    EXPECT_FLOAT_EQ(f.cloud.y[0], 2.5f);
    EXPECT_EQ(f.cloud.intensity[1], 7.0f);
    ASSERT_NE(f.cloud.find_field("Room"), nullptr);
    EXPECT_EQ(f.cloud.find_field("Room")->values[1], 4.0f);
}

TEST(HandmadeText, WhitespaceColumnsByCount) {
    test::TempDir dir;
    write_bytes(dir / "a.xyz", "# comment\n1 2 3 255 128 0\n\n4 5 6 1 2 3\r\n");
    const auto f = io::read_cloud(dir / "a.xyz");
    ASSERT_EQ(f.cloud.size(), 2u);
    EXPECT_EQ(f.cloud.rgb[0], (Rgb{255, 128, 0}));
    EXPECT_FLOAT_EQ(f.cloud.z[1], 6.0f);
    write_bytes(dir / "b.txt", "1 2 3 0.5 0.1 0.9\n");  // not colours: kept as extra columns
    const auto g = io::read_cloud(dir / "b.txt");
    EXPECT_FALSE(g.cloud.has_rgb());
    EXPECT_NE(g.cloud.find_field("column_4"), nullptr);
}

TEST(HandmadeText, PtsWithCountLine) {
    test::TempDir dir;
    write_bytes(dir / "a.pts", "2\n1 2 3 -500 10 20 30\n4 5 6 -400 40 50 60\n");
    const auto f = io::read_cloud(dir / "a.pts");
    ASSERT_EQ(f.cloud.size(), 2u);
    EXPECT_EQ(f.cloud.intensity[0], -500.0f);
    EXPECT_EQ(f.cloud.rgb[1], (Rgb{40, 50, 60}));
}

TEST(HandmadeText, ManyChunksKeepOrder) {
    test::TempDir dir;
    std::string s;
    const std::size_t n = 400000;  // > one 4 MiB parse chunk
    for (std::size_t i = 0; i < n; ++i) s += std::to_string(i) + ".5 " + std::to_string(i % 97) + " 1.25\n";
    write_bytes(dir / "big.xyz", s);
    const auto f = io::read_cloud(dir / "big.xyz");
    ASSERT_EQ(f.cloud.size(), n);
    for (std::size_t i = 0; i < n; i += 9973) ASSERT_EQ(f.cloud.x[i], float(double(i) + 0.5)) << i;
}
