// CloudWriter: a cloud written chunk by chunk gives the bytes write_cloud gives for the whole cloud, whatever the
// split (chunks of one point, empty chunks, chunks in another origin), reads back as the cloud, and leaves
// nothing behind until it is committed.
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/cloud_stream.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

using namespace indoormap;

namespace {

struct Case {
    std::string name, ext;
    io::Encoding encoding;
    bool streamed;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

const Eigen::Vector3d kUtm{512345.0, 5401234.0, 310.0};  // an origin like UTM coordinates'

io::WriteOptions options_for(const Case& c) {
    io::WriteOptions o;
    o.encoding = c.encoding;
    o.viewpoint = Viewpoint{{1.5, -2.25, 1.2}, Eigen::Quaterniond(0.9, 0.1, 0.3, 0.2).normalized()};
    return o;
}

// The cloud written through a CloudWriter, `sizes` points per append (cycled); the layout in the cloud's origin.
void write_in_chunks(const std::filesystem::path& path, const PointCloud& cloud, const std::vector<std::size_t>& sizes,
                     const io::WriteOptions& o) {
    io::CloudWriter w(path, cloud.slice(0, 0), cloud.size(), cloud.bounds(), o);
    for (std::size_t at = 0, k = 0; at < cloud.size(); ++k) {
        const std::size_t end = std::min(cloud.size(), at + sizes[k % sizes.size()]);
        w.append(cloud.slice(at, end));
        at = end;
    }
    w.commit();
}

// Equal files, or where they first differ (not the whole bytes: they are megabytes).
::testing::AssertionResult same_bytes(const std::string& got, const std::string& want) {
    if (got == want) return ::testing::AssertionSuccess();
    std::size_t i = 0;
    while (i < got.size() && i < want.size() && got[i] == want[i]) ++i;
    return ::testing::AssertionFailure() << "sizes " << got.size() << " and " << want.size() << ", first difference at byte " << i;
}

bool no_file_but(const std::filesystem::path& dir, const std::string& name) {
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().filename() != name) return false;
    return true;
}

class Writer : public ::testing::TestWithParam<Case> {};

TEST_P(Writer, AnySplitGivesTheBytesOfWriteCloud) {
    const Case& c = GetParam();
    test::TempDir dir;
    for (const Eigen::Vector3d& origin : {Eigen::Vector3d::Zero().eval(), kUtm}) {
        const PointCloud cloud = test::random_cloud(120001, origin, 7);  // 2.4 LAZ chunks
        const auto o = options_for(c);
        io::write_cloud(dir / ("whole." + c.ext), cloud, o);
        const std::string whole = test::slurp(dir / ("whole." + c.ext));
        ASSERT_GT(whole.size(), 120001u);
        const std::vector<std::vector<std::size_t>> splits = {
            {120001}, {1}, {0, 7, 0, 1, 49999, 50001, 3}, {60000}, {1 << 16}, {123, 45678, 0}};
        for (const auto& split : splits) {
            if (split == std::vector<std::size_t>{1} && c.encoding == io::Encoding::Ascii) continue;  // slow, as {0, 7, ...}
            const auto path = dir / ("chunks." + c.ext);
            write_in_chunks(path, cloud, split, o);
            ASSERT_TRUE(same_bytes(test::slurp(path), whole)) << "split starting " << split[0] << ", origin " << origin.transpose();
        }
    }
}

TEST_P(Writer, ReadsBackAsTheCloud) {
    const Case& c = GetParam();
    test::TempDir dir;
    PointCloud cloud = test::random_cloud(70000, kUtm, 11);
    cloud.scan_id.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) cloud.scan_id[i] = std::uint16_t(1 + i % 3);
    const auto path = dir / ("cloud." + c.ext);
    write_in_chunks(path, cloud, {5000, 1, 0, 33333}, options_for(c));
    const io::CloudFile f = io::read_cloud(path);
    ASSERT_EQ(f.cloud.size(), cloud.size());
    // LAS: 1 mm integers; text: 0.1 mm; binary: doubles, then floats about the reader's origin (within 100 m).
    const double tol = c.ext == "las" || c.ext == "laz" ? 0.0006 : c.encoding == io::Encoding::Ascii ? 1e-4 : 1e-5;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        ASSERT_LE((f.cloud.world(i) - cloud.world(i)).cwiseAbs().maxCoeff(), tol) << i;
    ASSERT_EQ(f.cloud.rgb.size(), cloud.size());
    ASSERT_EQ(f.cloud.scan_id.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        ASSERT_EQ(f.cloud.rgb[i], cloud.rgb[i]) << i;
        ASSERT_EQ(f.cloud.intensity[i], cloud.intensity[i]) << i;
        ASSERT_EQ(f.cloud.classification[i], cloud.classification[i]) << i;
        ASSERT_EQ(f.cloud.scan_id[i], cloud.scan_id[i]) << i;
        ASSERT_DOUBLE_EQ(f.cloud.time[i], cloud.time[i]) << i;
    }
    for (const auto& field : cloud.extra) {
        const ScalarField* g = f.cloud.find_field(field.name);
        ASSERT_NE(g, nullptr) << field.name;
        for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(g->values[i], field.values[i]) << field.name << " " << i;
    }
}

TEST_P(Writer, ChunksInAnotherOriginAreReexpressed) {
    const Case& c = GetParam();
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(30000, kUtm, 13);
    PointCloud moved = cloud;  // the same points as a reader would give them, in another origin
    const Eigen::Vector3d other = kUtm + Eigen::Vector3d(-100.0, 200.0, 0.0);
    const Eigen::Vector3f shift = (kUtm - other).cast<float>();
    moved.origin = other;
    for (std::size_t i = 0; i < moved.size(); ++i) {
        moved.x[i] += shift.x();
        moved.y[i] += shift.y();
        moved.z[i] += shift.z();
    }
    PointCloud expected = cloud.slice(0, 0);  // the concatenation, in the layout's origin
    for (std::size_t at = 0; at < moved.size(); at += 7000) expected.append(moved.slice(at, std::min(moved.size(), at + 7000)));
    ASSERT_EQ(expected.origin, kUtm);
    const auto o = options_for(c);
    io::write_cloud(dir / ("whole." + c.ext), expected, o);
    {
        io::CloudWriter w(dir / ("chunks." + c.ext), cloud.slice(0, 0), moved.size(), expected.bounds(), o);
        for (std::size_t at = 0; at < moved.size(); at += 7000) w.append(moved.slice(at, std::min(moved.size(), at + 7000)));
        w.commit();
    }
    EXPECT_TRUE(same_bytes(test::slurp(dir / ("chunks." + c.ext)), test::slurp(dir / ("whole." + c.ext))));
}

TEST_P(Writer, NothingIsLeftUntilCommit) {
    const Case& c = GetParam();
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(60000, kUtm, 17);
    const auto path = dir / ("cloud." + c.ext);
    {
        io::CloudWriter w(path, cloud.slice(0, 0), cloud.size(), cloud.bounds(), options_for(c));
        EXPECT_EQ(w.streamed(), c.streamed);
        w.append(cloud.slice(0, 55000));
        EXPECT_FALSE(std::filesystem::exists(path));
    }
    EXPECT_TRUE(no_file_but(dir.path(), "")) << "a temporary file was left behind";
    io::CloudWriter w(path, cloud.slice(0, 0), cloud.size(), cloud.bounds(), options_for(c));
    w.append(cloud);
    EXPECT_FALSE(std::filesystem::exists(path));
    w.commit();
    EXPECT_TRUE(std::filesystem::exists(path));
    EXPECT_TRUE(no_file_but(dir.path(), path.filename().string())) << "a temporary file was left behind";
}

TEST_P(Writer, WrongCountsAndFieldsThrow) {
    const Case& c = GetParam();
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(1000, kUtm, 19);
    const auto path = dir / ("cloud." + c.ext);
    {
        io::CloudWriter w(path, cloud.slice(0, 0), 1001, cloud.bounds(), options_for(c));
        w.append(cloud);
        EXPECT_THROW(w.commit(), std::logic_error);
    }
    {
        io::CloudWriter w(path, cloud.slice(0, 0), 999, cloud.bounds(), options_for(c));
        EXPECT_THROW(w.append(cloud), std::logic_error);
    }
    {
        io::CloudWriter w(path, cloud.slice(0, 0), 1000, cloud.bounds(), options_for(c));
        w.append(cloud.slice(0, 10));
        PointCloud no_rgb = cloud.slice(10, 20);
        no_rgb.rgb = {};
        EXPECT_THROW(w.append(no_rgb), std::logic_error);
        PointCloud no_label = cloud.slice(10, 20);
        no_label.extra.pop_back();
        EXPECT_THROW(w.append(no_label), std::logic_error);
        w.append(cloud.slice(10, 1000));  // the refused chunks were not counted
        EXPECT_NO_THROW(w.commit());
    }
    EXPECT_TRUE(same_bytes(test::slurp(path), [&] {
        io::write_cloud(dir / ("whole." + c.ext), cloud, options_for(c));
        return test::slurp(dir / ("whole." + c.ext));
    }()));
    std::filesystem::remove(dir / ("whole." + c.ext));
    std::filesystem::remove(path);
    EXPECT_TRUE(no_file_but(dir.path(), ""));
}

// A layout with points gives the fields (its points are not written): a chunk without one of them is refused,
// and with no point appended the file still has them.
TEST_P(Writer, LayoutWithAPoint) {
    const Case& c = GetParam();
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(3000, kUtm, 41);
    io::write_cloud(dir / ("whole." + c.ext), cloud, options_for(c));
    {
        io::CloudWriter w(dir / ("chunks." + c.ext), cloud.slice(2999, 3000), cloud.size(), cloud.bounds(), options_for(c));
        PointCloud no_time = cloud.slice(0, 10);
        no_time.time = {};
        EXPECT_THROW(w.append(no_time), std::logic_error);
        w.append(cloud.slice(0, 1000));
        w.append(cloud.slice(1000, 3000));
        w.commit();
    }
    EXPECT_TRUE(same_bytes(test::slurp(dir / ("chunks." + c.ext)), test::slurp(dir / ("whole." + c.ext))));
    if (c.ext == "xyz") return;  // the whole-file writer takes the fields from the chunks, and XYZ refuses no rows
    {
        io::CloudWriter w(dir / ("none." + c.ext), cloud.slice(0, 1), 0, Bounds{}, options_for(c));
        w.commit();
    }
    const io::CloudFile f = io::read_cloud(dir / ("none." + c.ext));
    EXPECT_EQ(f.cloud.size(), 0u);
    EXPECT_NE(f.cloud.find_field("label"), nullptr);
}

TEST_P(Writer, NoPointsAtAll) {
    const Case& c = GetParam();
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(0, kUtm);
    io::write_cloud(dir / ("whole." + c.ext), cloud, options_for(c));
    io::CloudWriter w(dir / ("chunks." + c.ext), cloud, 0, Bounds{}, options_for(c));
    w.append(test::random_cloud(0));
    w.commit();
    EXPECT_TRUE(same_bytes(test::slurp(dir / ("chunks." + c.ext)), test::slurp(dir / ("whole." + c.ext))));
    if (c.ext != "xyz") {  // XYZ refuses a file without rows
        EXPECT_EQ(io::read_cloud(dir / ("chunks." + c.ext)).cloud.size(), 0u);
    }
}

INSTANTIATE_TEST_SUITE_P(Formats, Writer,
                         ::testing::Values(Case{"ply_binary", "ply", io::Encoding::Binary, true},
                                           Case{"ply_ascii", "ply", io::Encoding::Ascii, true},
                                           Case{"pcd_binary", "pcd", io::Encoding::Binary, true},
                                           Case{"pcd_ascii", "pcd", io::Encoding::Ascii, true},
                                           Case{"las", "las", io::Encoding::Binary, true},
                                           Case{"laz", "laz", io::Encoding::Binary, true},
                                           Case{"xyz", "xyz", io::Encoding::Ascii, false}),
                         [](const auto& info) { return info.param.name; });

// LAS format 6 (no colour) and 7 (colour), with extra fields, far from zero.
TEST(LasWriter, Formats6And7WithExtras) {
    test::TempDir dir;
    for (bool colour : {false, true})
        for (const char* ext : {"las", "laz"}) {
            PointCloud cloud = test::random_cloud(100003, kUtm, 23);
            if (!colour) cloud.rgb = {};
            const auto whole = dir / (std::string("whole.") + ext), chunks = dir / (std::string("chunks.") + ext);
            io::write_cloud(whole, cloud);
            write_in_chunks(chunks, cloud, {1, 4999, 0, 20000}, {});
            const std::string bytes = test::slurp(whole);
            ASSERT_TRUE(same_bytes(test::slurp(chunks), bytes)) << ext << " colour " << colour;
            EXPECT_EQ(int(std::uint8_t(bytes[104])) & 0x3F, colour ? 7 : 6);
            const io::CloudFile f = io::read_cloud(chunks);
            EXPECT_TRUE(f.encoding.ends_with(colour ? "1.4 format 7" : "1.4 format 6")) << f.encoding;
            ASSERT_EQ(f.cloud.size(), cloud.size());
            EXPECT_EQ(f.cloud.has_rgb(), colour);
            ASSERT_NE(f.cloud.find_field("label"), nullptr);
            EXPECT_EQ(f.cloud.find_field("label")->values[100002], cloud.find_field("label")->values[100002]);
        }
}

// LAZ chunks are compressed in parallel batches: the bytes are the same on one thread.
TEST(LasWriter, LazBytesDoNotDependOnThreads) {
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(260000, kUtm, 29);
    io::write_cloud(dir / "all.laz", cloud);
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        write_in_chunks(dir / "one.laz", cloud, {70001}, {});
    }
    EXPECT_TRUE(same_bytes(test::slurp(dir / "one.laz"), test::slurp(dir / "all.laz")));
}

// The header's offsets come from the announced bounds; a point outside them is refused, not wrapped around.
TEST(LasWriter, PointsOutsideTheBoundsThrow) {
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(1000, kUtm, 31);
    Bounds tight = cloud.slice(0, 500).bounds();
    for (const char* ext : {"las", "laz"}) {
        const auto path = dir / (std::string("cloud.") + ext);
        io::CloudWriter w(path, cloud.slice(0, 0), cloud.size(), tight, {});
        w.append(cloud.slice(0, 500));
        EXPECT_THROW(w.append(cloud.slice(500, 1000)), std::logic_error) << ext;
    }
    EXPECT_TRUE(no_file_but(dir.path(), ""));
}

// Announced bounds wider than the points': the offsets follow them, the header's bounds are the points' own.
TEST(LasWriter, HeaderBoundsAreThePoints) {
    test::TempDir dir;
    const PointCloud cloud = test::random_cloud(5000, kUtm, 37);
    Bounds loose = cloud.bounds();
    loose.extend(Bounds{kUtm - Eigen::Vector3d(40, 40, 4), kUtm + Eigen::Vector3d(40, 40, 4)});
    for (const char* ext : {"las", "laz"}) {
        const auto path = dir / (std::string("cloud.") + ext);
        io::CloudWriter w(path, cloud.slice(0, 0), cloud.size(), loose, {});
        w.append(cloud.slice(0, 2000));
        w.append(cloud.slice(2000, 5000));
        w.commit();
        const std::string b = test::slurp(path);
        const auto at = [&](std::size_t off) {
            double v;
            std::memcpy(&v, b.data() + off, 8);
            return v;
        };
        const Bounds want = cloud.bounds();
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(at(155 + 8 * std::size_t(k)), std::floor(loose.min[k])) << ext << " offset " << k;
            EXPECT_EQ(at(179 + 16 * std::size_t(k)), want.max[k]) << ext << " max " << k;
            EXPECT_EQ(at(187 + 16 * std::size_t(k)), want.min[k]) << ext << " min " << k;
        }
        EXPECT_EQ(io::read_cloud(path).cloud.size(), cloud.size());
    }
}

}  // namespace
