// Navigation rasterisation throughput (seed 002 §2.1: storey clip, DSM and point-count map at 5 cm): a storey
// of 20 synth apartments side by side (5 x 4 tiles of a 1 M-point tls scan, about 60 m x 60 m, 20 M points),
// rasterised in one pass. Reports points per second (items_per_second).
//   build/bin/bench_navigation [--benchmark_repetitions=5]
#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/synth/dataset.hpp"

#include <benchmark/benchmark.h>

using namespace indoormap;

namespace {
struct Storey {
    PointCloud cloud;
    StoreyInfo storey;
};

const Storey& tiled_storey() {
    static const Storey s = [] {
        Context ctx(ContextOptions{0, spdlog::level::warn, ProgressStyle::None});
        const synth::Building b = synth::generate_building({"apartment", 1, -1});
        synth::ScanParams sp;
        sp.sensor = "tls";
        sp.points = 1'000'000;
        sp.seed = 1;
        const ScanSet one = synth::to_scan_set(synth::simulate_scans(b, sp, ctx));
        const Bounds bb = one.points.bounds();
        Storey out;
        out.cloud.origin = one.points.origin;
        const std::size_t n = one.points.size();
        out.cloud.resize(n * 20);
        for (int t = 0; t < 20; ++t) {
            const float dx = float((t % 5) * (bb.size().x() + 1.0)), dy = float((t / 5) * (bb.size().y() + 1.0));
            for (std::size_t i = 0; i < n; ++i) {
                out.cloud.x[std::size_t(t) * n + i] = one.points.x[i] + dx;
                out.cloud.y[std::size_t(t) * n + i] = one.points.y[i] + dy;
                out.cloud.z[std::size_t(t) * n + i] = one.points.z[i];
            }
        }
        out.storey.index = 0;
        out.storey.floor_z = b.storeys.front().floor_z;
        out.storey.ceiling_z = b.storeys.front().floor_z + 2.6;
        return out;
    }();
    return s;
}
}  // namespace

static void BM_RasteriseStorey(benchmark::State& state) {
    const Storey& s = tiled_storey();
    const Bounds b = s.cloud.bounds();
    const NavParams p;
    for (auto _ : state) {
        NavRaster r = rasterise_storey(s.cloud, s.storey, b, p);
        benchmark::DoNotOptimize(r.cls.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(s.cloud.size()));
    state.counters["cells"] = double(std::size_t((b.size().x() / p.cell_m + 3) * (b.size().y() / p.cell_m + 3)));
}
BENCHMARK(BM_RasteriseStorey)->Unit(benchmark::kMillisecond)->MinTime(2.0);

BENCHMARK_MAIN();
