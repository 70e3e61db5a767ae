// Read throughput of the point-cloud readers on a generated cloud (default 10 M points, x y z + rgb), and the
// LAZ and E57 writers' throughput. The cloud's points are in random order: the worst case for LAZ's predictions.
//   build/bin/bench_io [--points N] [--threads N] [google-benchmark flags, e.g. --benchmark_repetitions=5]
// Reports points/s ("items_per_second") per format; the files are written once to a temporary folder.
#include "indoormap/core/context.hpp"
#include "indoormap/io/cloud_io.hpp"

#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <random>

using namespace indoormap;

namespace {

std::size_t g_points = 10'000'000;
std::filesystem::path g_dir;

PointCloud make_cloud(std::size_t n) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(0.0f, 30.0f), h(0.0f, 3.0f);
    PointCloud c;
    c.resize(n);
    c.rgb.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        c.x[i] = u(rng);
        c.y[i] = u(rng);
        c.z[i] = h(rng);
        c.rgb[i] = Rgb{std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng())};
    }
    return c;
}

void read_file(benchmark::State& state, const std::string& name) {
    const auto path = g_dir / name;
    std::size_t n = 0;
    for (auto _ : state) {
        const auto f = io::read_cloud(path);
        n = f.cloud.size();
        benchmark::DoNotOptimize(f.cloud.x.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations() * n));
    state.counters["MB"] = double(std::filesystem::file_size(path)) / 1e6;
}

void write_laz(benchmark::State& state, const PointCloud* cloud) {
    for (auto _ : state) io::write_cloud(g_dir / "written.laz", *cloud);
    state.SetItemsProcessed(std::int64_t(state.iterations() * cloud->size()));
}

void write_e57(benchmark::State& state, const PointCloud* cloud) {
    for (auto _ : state) io::write_cloud(g_dir / "written.e57", *cloud);
    state.SetItemsProcessed(std::int64_t(state.iterations() * cloud->size()));
}

}  // namespace

int main(int argc, char** argv) {
    int threads = 0;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--points") && i + 1 < argc) g_points = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::stoi(argv[++i]);
        else rest.push_back(argv[i]);
    }
    Context ctx(ContextOptions{threads, spdlog::level::warn, ProgressStyle::None});
    g_dir = std::filesystem::temp_directory_path() / ("indoormap-bench-io-" + std::to_string(::getpid()));
    std::filesystem::create_directories(g_dir);
    const PointCloud c = make_cloud(g_points);
    {
        io::write_cloud(g_dir / "cloud.ply", c);
        io::write_cloud(g_dir / "cloud.las", c);
        io::write_cloud(g_dir / "cloud.laz", c);
        io::write_cloud(g_dir / "cloud.xyz", c);
        io::write_cloud(g_dir / "cloud.e57", c);
        io::WriteOptions ascii;
        ascii.encoding = io::Encoding::Binary;
        io::write_cloud(g_dir / "cloud.pcd", c, ascii);
    }
    std::printf("%zu points, %d threads\n", g_points, ctx.threads());
    benchmark::RegisterBenchmark("read/ply_binary", read_file, "cloud.ply")->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("read/pcd_binary", read_file, "cloud.pcd")->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("read/las_1.4", read_file, "cloud.las")->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("read/xyz_ascii", read_file, "cloud.xyz")->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("read/laz_1.4", read_file, "cloud.laz")->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("write/laz_1.4", write_laz, &c)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("read/e57_double", read_file, "cloud.e57")->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("write/e57_double", write_e57, &c)->Unit(benchmark::kMillisecond)->UseRealTime();
    int rc = int(rest.size());
    benchmark::Initialize(&rc, rest.data());
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    std::filesystem::remove_all(g_dir);
    return 0;
}
