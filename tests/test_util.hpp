// Helpers shared by the tests: a temporary folder per test, synthetic clouds, the shared data location.
#pragma once

#include "indoormap/core/point_cloud.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

namespace indoormap::test {

/// A fresh empty directory, removed with everything in it when the object goes.
class TempDir {
public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = info ? std::string(info->test_suite_name()) + "_" + info->name() : "indoormap";
        for (char& c : name)
            if (c == '/') c = '_';
        path_ = std::filesystem::temp_directory_path() / ("indoormap-test-" + name + "-" + std::to_string(::getpid()));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& f) const { return path_ / f; }

private:
    std::filesystem::path path_;
};

/// The bytes of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Writes `s` to `p`, byte for byte.
inline void write_bytes(const std::filesystem::path& p, const std::string& s) {
    std::ofstream f(p, std::ios::binary);
    f.write(s.data(), std::streamsize(s.size()));
}

/// A cloud of n points in a 10 m box around `origin`, with every optional field and two extra fields.
inline PointCloud random_cloud(std::size_t n, Eigen::Vector3d origin = Eigen::Vector3d::Zero(), unsigned seed = 1) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-5.0f, 5.0f);
    PointCloud c;
    c.origin = origin;
    c.resize(n);
    c.intensity.resize(n);
    c.rgb.resize(n);
    c.time.resize(n);
    c.classification.resize(n);
    c.add_field("label", ScalarType::Int32);
    c.add_field("c2c_m", ScalarType::Float32);
    auto& label = *c.find_field("label");  // add_field may move earlier fields: look both up after adding
    auto& dist = *c.find_field("c2c_m");
    for (std::size_t i = 0; i < n; ++i) {
        c.x[i] = u(rng);
        c.y[i] = u(rng);
        c.z[i] = u(rng) * 0.3f;
        c.intensity[i] = float(rng() % 4096);
        c.rgb[i] = Rgb{std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng())};
        c.time[i] = 1.7e9 + double(i) * 1e-3;
        c.classification[i] = std::uint8_t(rng() % 70);
        label.values[i] = float(int(rng() % 200000) - 1000);
        dist.values[i] = u(rng) * 0.01f;
    }
    return c;
}

/// The shared data folder, or an empty path (and the test is skipped) when it is not there.
inline std::filesystem::path shared_data(const std::string& sub) {
    const std::filesystem::path p = std::filesystem::path(INDOORMAP_SHARED_DATA) / sub;
    return std::filesystem::exists(p) ? p : std::filesystem::path();
}

#define INDOORMAP_REQUIRE_SHARED(var, sub)                                                                      \
    const auto var = ::indoormap::test::shared_data(sub);                                                       \
    if (var.empty()) GTEST_SKIP() << "shared data '" << sub << "' is not present beside the repository (" \
                                  << INDOORMAP_SHARED_DATA << "); skipping"

}  // namespace indoormap::test
