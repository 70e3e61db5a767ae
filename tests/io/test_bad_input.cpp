// Bad input gives one InputError line that names the file and the problem — never a crash or a silent result.
#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"

#include "read_error.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace indoormap;

namespace {

using test::expect_read_error;
using test::write_bytes;

std::string binary_ply(std::size_t declared, std::size_t actual) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(declared) +
                    "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    s.append(actual * 12, '\0');
    return s;
}

}  // namespace

TEST(BadInput, MissingFile) {
    test::TempDir d;
    expect_read_error(d / "nothing.ply", "no such file");
}

TEST(BadInput, EmptyFile) {
    test::TempDir d;
    for (const char* name : {"e.ply", "e.pcd", "e.las", "e.xyz"}) {
        write_bytes(d / name, "");
        expect_read_error(d / name, "empty");
    }
}

TEST(BadInput, Directory) {
    test::TempDir d;
    std::filesystem::create_directories(d / "dir.ply");
    expect_read_error(d / "dir.ply", "directory");
}

TEST(BadInput, TruncatedBinaryBodies) {
    test::TempDir d;
    write_bytes(d / "t.ply", binary_ply(100, 60));
    expect_read_error(d / "t.ply", "truncated");
    std::string pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 50\nHEIGHT 1\nPOINTS 50\nDATA binary\n";
    pcd.append(12 * 10, '\0');
    write_bytes(d / "t.pcd", pcd);
    expect_read_error(d / "t.pcd", "truncated");
    // A LAS file cut in its point data: write a valid one, then chop it.
    PointCloud c = test::random_cloud(100);
    io::write_cloud(d / "ok.las", c);
    std::ifstream in(d / "ok.las", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    write_bytes(d / "t.las", bytes.substr(0, bytes.size() - 500));
    expect_read_error(d / "t.las", "truncated");
    write_bytes(d / "h.las", bytes.substr(0, 100));
    expect_read_error(d / "h.las", "truncated");
}

TEST(BadInput, HeaderThatLiesAboutItsCount) {
    test::TempDir d;
    write_bytes(d / "more.ply", binary_ply(10, 40));
    expect_read_error(d / "more.ply", "declares 10 vertices");
    write_bytes(d / "a.ply", "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                             "property float z\nend_header\n1 2 3\n4 5 6\n");
    expect_read_error(d / "a.ply", "declares 5 vertices");
    write_bytes(d / "p.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                             "POINTS 4\nDATA ascii\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n");
    expect_read_error(d / "p.pcd", "inconsistent");
    write_bytes(d / "q.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                             "POINTS 2\nDATA ascii\n1 2 3\n1 2 3\n1 2 3\n");
    expect_read_error(d / "q.pcd", "more data");
    PointCloud c = test::random_cloud(10);
    io::write_cloud(d / "ok.las", c);
    std::ifstream in(d / "ok.las", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    // A LAS header that declares more points than follow is refused; one that declares fewer is believed,
    // since LAS 1.3 waveform packets and LAS 1.4 extended VLRs legitimately follow the points.
    std::uint64_t liar = 30;
    std::memcpy(bytes.data() + 247, &liar, 8);
    write_bytes(d / "l.las", bytes);
    expect_read_error(d / "l.las", "declares 30 points");
    liar = 3;
    std::memcpy(bytes.data() + 247, &liar, 8);
    write_bytes(d / "fewer.las", bytes);
    EXPECT_EQ(io::read_cloud(d / "fewer.las").cloud.size(), 3u);
}

TEST(BadInput, GarbageBytes) {
    test::TempDir d;
    std::string junk;
    std::mt19937 rng(3);
    for (int i = 0; i < 5000; ++i) junk += char(rng());
    write_bytes(d / "g.ply", junk);
    expect_read_error(d / "g.ply", "not a PLY");
    write_bytes(d / "g.las", junk);
    expect_read_error(d / "g.las", "not a LAS");
    write_bytes(d / "g.xyz", junk);
    expect_read_error(d / "g.xyz", "binary data");
    write_bytes(d / "g.pcd", "hello world\nthis is text\n");
    expect_read_error(d / "g.pcd", "not a PCD");
    write_bytes(d / "h.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty quux x\nend_header\n");
    expect_read_error(d / "h.ply", "unknown property type");
    write_bytes(d / "w.xyz", "1 2 3\n4 five 6\n");
    expect_read_error(d / "w.xyz", "line 2");
    write_bytes(d / "c.xyz", "1 2 3\n4 5\n");
    expect_read_error(d / "c.xyz", "expected 3 values");
}

TEST(BadInput, NonFiniteCoordinates) {
    test::TempDir d;
    write_bytes(d / "n.xyz", "1 2 3\nnan 2 3\n4 inf 6\n7 8 9\n");
    expect_read_error(d / "n.xyz", "non-finite");
    io::ReadOptions drop;
    drop.drop_invalid = true;
    const auto f = io::read_cloud(d / "n.xyz", drop);
    EXPECT_EQ(f.cloud.size(), 2u);
    EXPECT_EQ(f.dropped_invalid, 2u);
    write_bytes(d / "n.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                             "property float z\nend_header\n1 NaN 2\n");
    expect_read_error(d / "n.ply", "non-finite");
}

TEST(BadInput, UnknownExtensionLazAndForeignContent) {
    test::TempDir d;
    write_bytes(d / "a.foo", "1 2 3\n");
    expect_read_error(d / "a.foo", "unknown point-cloud format");
    // LAZ is read now: a LAZ file too short for a header is bad input like a LAS one.
    write_bytes(d / "a.laz", "LASF");
    expect_read_error(d / "a.laz", "truncated");
    write_bytes(d / "a.e57", "ASTM-E57");  // read now, but 8 bytes are no E57 file
    expect_read_error(d / "a.e57", "truncated");
    // The compression bit of the point format without the laszip VLR that says how.
    PointCloud c = test::random_cloud(10);
    io::write_cloud(d / "ok.las", c);
    std::ifstream in(d / "ok.las", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    bytes[104] = char(std::uint8_t(bytes[104]) | 0x80);
    write_bytes(d / "z.las", bytes);
    expect_read_error(d / "z.las", "LAZ");
    write_bytes(d / "e.ply", "ASTM-E57 pretending");
    expect_read_error(d / "e.ply", "E57");
}

TEST(BadInput, FailedWriteLeavesNoFile) {
    test::TempDir d;
    {
        io::AtomicFile f(d / "partial.ply");
        f.write("ply\n");
        // destroyed without commit, as when an exception unwinds a writer
    }
    EXPECT_TRUE(std::filesystem::is_empty(d.path()));
    EXPECT_THROW(io::write_cloud(d / "no" / "such" / "dir.ply", test::random_cloud(3)), InputError);
}

// Mutated files of every format — bytes flipped, cut short, header digits changed, a header line doubled or
// dropped — end in a cloud that is consistent or in one InputError line naming the file; never a crash, a hang
// or another exception (this file runs under ASan/UBSan in scripts/test.sh).
TEST(BadInput, MutatedFilesOfEveryFormatGiveACloudOrOneLine) {
    test::TempDir d;
    PointCloud c = test::random_cloud(200, Eigen::Vector3d(1000, 2000, 10), 7);
    c.intensity.resize(c.size());
    c.classification.resize(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) c.intensity[i] = float(i % 97), c.classification[i] = std::uint8_t(i % 7);
    std::vector<std::pair<std::string, std::string>> sources;  // name, bytes
    for (const char* name : {"b.ply", "a.ply", "b.pcd", "a.pcd", "p.las", "p.laz", "t.xyz"}) {
        io::WriteOptions w;
        w.encoding = name[0] == 'a' ? io::Encoding::Ascii : io::Encoding::Binary;
        io::write_cloud(d / name, c, w);
        sources.push_back({name, test::slurp(d / name)});
    }
    std::mt19937 rng(2026);
    auto pick = [&](std::size_t n) { return n ? std::size_t(rng() % n) : 0; };
    auto mutate = [&](std::string s, int kind) {
        switch (kind) {
            case 0:  // flip bytes anywhere
                for (int k = 0; k < 4; ++k) s[pick(s.size())] ^= char(1 << (rng() % 8));
                return s;
            case 1:  // cut short
                return s.substr(0, pick(s.size()));
            case 2: {  // a digit of the header (the first 400 bytes) changed
                for (int k = 0; k < 40; ++k)
                    if (const std::size_t at = pick(std::min<std::size_t>(400, s.size())); s[at] >= '0' && s[at] <= '9') {
                        s[at] = char('0' + rng() % 10);
                        break;
                    }
                return s;
            }
            case 3: {  // a byte of the binary header (LAS: counts, offsets, scales) set to 0xFF
                s[pick(std::min<std::size_t>(375, s.size()))] = char(0xFF);
                return s;
            }
            default: {  // a line of the first 400 bytes doubled or dropped
                const std::size_t a = s.find('\n', pick(std::min<std::size_t>(400, s.size())));
                if (a == std::string::npos) return s;
                const std::size_t b = s.find('\n', a + 1);
                if (b == std::string::npos) return s;
                return rng() % 2 ? s.substr(0, a + 1) + s.substr(b + 1) : s.substr(0, b + 1) + s.substr(a + 1);
            }
        }
    };
    std::size_t files = 0, errors = 0;
    for (const auto& [name, bytes] : sources)
        for (int m = 0; m < 60; ++m) {
            const std::filesystem::path p = d / ("m" + std::to_string(files++) + "_" + name);
            write_bytes(p, mutate(bytes, m % 5));
            try {
                const io::CloudFile f = io::read_cloud(p);
                f.cloud.check_consistent();
            } catch (const InputError& e) {
                ++errors;
                const std::string msg = e.what();
                EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
                EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
            } catch (const std::exception& e) {
                ADD_FAILURE() << name << " mutation " << m << ": not an InputError: " << e.what();
            }
            std::filesystem::remove(p);
        }
    EXPECT_EQ(files, 420u);
    EXPECT_GT(errors, files / 4) << "most cut-short files at least should be refused";
}
