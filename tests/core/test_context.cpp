#include "indoormap/core/context.hpp"
#include "indoormap/core/error.hpp"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <thread>

using namespace indoormap;

TEST(Context, ThreadLimitIsApplied) {
    ContextOptions o;
    o.threads = 1;
    o.progress = ProgressStyle::None;
    Context ctx(o);
    EXPECT_EQ(ctx.threads(), 1);
    std::atomic<int> concurrent{0}, peak{0};
    tbb::parallel_for(0, 64, [&](int) {
        const int c = ++concurrent;
        int p = peak.load();
        while (c > p && !peak.compare_exchange_weak(p, c)) {
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        --concurrent;
    });
    EXPECT_EQ(peak.load(), 1);
}

TEST(Context, CancelStopsWork) {
    Context ctx(ContextOptions{1, spdlog::level::warn, ProgressStyle::None});
    EXPECT_NO_THROW(ctx.check_cancelled());
    ctx.cancel();
    EXPECT_TRUE(ctx.cancelled());
    EXPECT_THROW(ctx.check_cancelled(), Cancelled);
}

TEST(Context, TimersAccumulateByName) {
    Context ctx(ContextOptions{1, spdlog::level::warn, ProgressStyle::None});
    {
        auto t = ctx.timer("stage");
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    {
        auto t = ctx.timer("stage");
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const auto ts = ctx.timings();
    ASSERT_EQ(ts.size(), 1u);
    EXPECT_EQ(ts[0].name, "stage");
    EXPECT_GE(ts[0].seconds, 0.009);
}

TEST(Context, ProgressCountsFromManyThreads) {
    Context ctx(ContextOptions{2, spdlog::level::warn, ProgressStyle::Lines});
    Progress p(ctx, "work", 10000);
    tbb::parallel_for(0, 10000, [&](int) { p.advance(); });
    EXPECT_EQ(p.done(), 10000u);
    p.finish();
    p.finish();  // idempotent
}

TEST(Context, PeakRssIsReported) { EXPECT_GT(peak_rss_bytes(), 1u << 20); }
