#include "indoormap/core/kdtree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>

using namespace indoormap;

namespace {
void add(PointCloud& c, float x, float y, float z) {
    c.x.push_back(x);
    c.y.push_back(y);
    c.z.push_back(z);
}

// Densities a scan mixes: a dense wall patch, sparse points in the room, exact duplicates, a lone cluster
// smaller than k far away.
PointCloud mixed_density_cloud() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0, 1);
    PointCloud c;
    for (int i = 0; i < 4000; ++i) add(c, 2 + 0.5f * u(rng), 1 + 0.3f * u(rng), 0.001f * u(rng));
    for (int i = 0; i < 1500; ++i) add(c, 10 * u(rng), 10 * u(rng), 3 * u(rng));
    for (int i = 0; i < 40; ++i) add(c, 5, 5, 1);
    for (int i = 0; i < 5; ++i) add(c, 100 + u(rng), 100, 0);
    return c;
}
}  // namespace

TEST(PointIndex, AllKnnFindsTheExactNeighboursOfEveryPoint) {
    const PointCloud c = mixed_density_cloud();
    const std::size_t n = c.size();
    const PointIndex index(c);
    for (std::size_t k : {1u, 13u, 21u}) {
        std::vector<std::vector<float>> got(n);
        std::vector<int> visits(n, 0);
        std::atomic<int> wrong_self{0};
        index.all_knn(k, [&](std::size_t i, const std::uint32_t* idx, const float* d2, std::size_t found) {
            ++visits[i];
            got[i].assign(d2, d2 + found);
            bool self = false;
            for (std::size_t j = 0; j < found; ++j) {
                const float dx = c.x[idx[j]] - c.x[i], dy = c.y[idx[j]] - c.y[i], dz = c.z[idx[j]] - c.z[i];
                EXPECT_NEAR(dx * dx + dy * dy + dz * dz, d2[j], 1e-6f * (1 + d2[j]));
                self |= idx[j] == i || d2[j] == 0;
            }
            if (!self) ++wrong_self;
        });
        EXPECT_EQ(wrong_self, 0) << "k " << k;
        std::size_t mismatched = 0;
        std::vector<float> all(n);
        for (std::size_t i = 0; i < n; ++i) {
            ASSERT_EQ(visits[i], 1) << "point " << i << " k " << k;
            for (std::size_t j = 0; j < n; ++j) {
                const float dx = c.x[j] - c.x[i], dy = c.y[j] - c.y[i], dz = c.z[j] - c.z[i];
                all[j] = dx * dx + dy * dy + dz * dz;
            }
            std::partial_sort(all.begin(), all.begin() + std::ptrdiff_t(k), all.end());
            std::vector<float> g = got[i];
            std::sort(g.begin(), g.end());
            ASSERT_EQ(g.size(), k);
            for (std::size_t j = 0; j < k; ++j)
                if (std::abs(g[j] - all[j]) > 1e-6f * (1 + all[j])) {
                    ++mismatched;
                    break;
                }
        }
        EXPECT_EQ(mismatched, 0u) << "k " << k;
    }
}

TEST(PointIndex, AllRadiusFindsExactlyThePointsWithinTheRadius) {
    const PointCloud c = mixed_density_cloud();
    const std::size_t n = c.size();
    const PointIndex index(c);
    for (float r : {0.02f, 0.1f, 0.3f}) {
        std::vector<std::vector<std::uint32_t>> got(n);
        std::vector<int> visits(n, 0);
        index.all_radius(r, [&](std::size_t i, const std::uint32_t* idx, const float* d2, std::size_t count) {
            ++visits[i];
            got[i].assign(idx, idx + count);
            for (std::size_t j = 0; j < count; ++j) {
                const float dx = c.x[idx[j]] - c.x[i], dy = c.y[idx[j]] - c.y[i], dz = c.z[idx[j]] - c.z[i];
                EXPECT_NEAR(dx * dx + dy * dy + dz * dz, d2[j], 1e-6f * (1 + d2[j]));
            }
        });
        std::size_t mismatched = 0;
        for (std::size_t i = 0; i < n; ++i) {
            ASSERT_EQ(visits[i], 1) << "point " << i << " r " << r;
            std::vector<std::uint32_t> want;
            for (std::size_t j = 0; j < n; ++j) {
                const float dx = c.x[j] - c.x[i], dy = c.y[j] - c.y[i], dz = c.z[j] - c.z[i];
                if (dx * dx + dy * dy + dz * dz <= r * r) want.push_back(std::uint32_t(j));
            }
            std::vector<std::uint32_t> g = got[i];
            std::sort(g.begin(), g.end());
            mismatched += g != want;
        }
        EXPECT_EQ(mismatched, 0u) << "r " << r;
    }
}

TEST(PointIndex, AllKnnOnACloudSmallerThanK) {
    PointCloud c;
    for (int i = 0; i < 4; ++i) {
        c.x.push_back(float(i));
        c.y.push_back(0);
        c.z.push_back(0);
    }
    const PointIndex index(c);
    std::vector<std::size_t> found(4, 99);
    index.all_knn(10, [&](std::size_t i, const std::uint32_t*, const float*, std::size_t f) { found[i] = f; });
    for (std::size_t f : found) EXPECT_EQ(f, 4u);
}

TEST(PointIndex, ExactOnACloudLargeEnoughToBeSplitInTwoParts) {
    // From 64k points on the index keeps two trees; neighbours across the parts' border must still be found.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    PointCloud c;
    for (int i = 0; i < 60000; ++i) add(c, 4 * u(rng), 3 * u(rng), 0.002f * u(rng));  // a floor
    for (int i = 0; i < 20000; ++i) add(c, 4 * u(rng), 0.002f * u(rng), 2.5f * u(rng));  // a wall
    for (int i = 0; i < 2000; ++i) add(c, 4 * u(rng), 3 * u(rng), 2.5f * u(rng));         // clutter
    const std::size_t n = c.size();
    const PointIndex index(c);
    const std::size_t k = 21;
    const float r = 0.05f;
    std::vector<std::vector<float>> knn_d(n), radius_d(n);
    index.all_knn(k, [&](std::size_t i, const std::uint32_t*, const float* d2, std::size_t found) { knn_d[i].assign(d2, d2 + found); });
    index.all_radius(r, [&](std::size_t i, const std::uint32_t*, const float* d2, std::size_t count) { radius_d[i].assign(d2, d2 + count); });
    std::vector<float> all(n);
    std::size_t wrong_knn = 0, wrong_radius = 0, wrong_single = 0;
    for (int s = 0; s < 300; ++s) {
        const std::size_t i = std::size_t(rng()) % n;
        for (std::size_t j = 0; j < n; ++j) {
            const float dx = c.x[j] - c.x[i], dy = c.y[j] - c.y[i], dz = c.z[j] - c.z[i];
            all[j] = dx * dx + dy * dy + dz * dz;
        }
        std::vector<float> sorted = all;
        std::partial_sort(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
        std::vector<float> got = knn_d[i];
        std::sort(got.begin(), got.end());
        wrong_knn += got.size() != k || std::abs(got[k - 1] - sorted[k - 1]) > 1e-6f * (1 + sorted[k - 1]);
        const std::size_t within = std::size_t(std::count_if(all.begin(), all.end(), [&](float d) { return d <= r * r; }));
        wrong_radius += radius_d[i].size() != within;
        const float q[3] = {c.x[i] + 0.01f, c.y[i] - 0.01f, c.z[i] + 0.01f};
        std::uint32_t idx[5];
        float d2[5];
        const std::size_t found = index.knn(q, 5, idx, d2);
        for (std::size_t j = 0; j < n; ++j) {
            const float dx = c.x[j] - q[0], dy = c.y[j] - q[1], dz = c.z[j] - q[2];
            all[j] = dx * dx + dy * dy + dz * dz;
        }
        std::partial_sort(all.begin(), all.begin() + 5, all.end());
        wrong_single += found != 5 || std::abs(d2[4] - all[4]) > 1e-6f * (1 + all[4]);
    }
    EXPECT_EQ(wrong_knn, 0u);
    EXPECT_EQ(wrong_radius, 0u);
    EXPECT_EQ(wrong_single, 0u);
}
