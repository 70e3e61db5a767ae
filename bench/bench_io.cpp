// Read throughput of the point-cloud readers on a generated cloud (default 10 M points, x y z + rgb), and the
// writers' throughput (PLY, PCD and LAS binary; LAZ and E57 on one thread and on all). The cloud's points are
// in random order: the worst case for LAZ's predictions.
//   build/bin/bench_io [--points N] [--threads N] [google-benchmark flags, e.g. --benchmark_repetitions=5,
//                      --benchmark_filter=e57]
// Reports points/s ("items_per_second") per format; each file is written to a temporary folder the first time
// a benchmark reads it. The ".../chunked" rows read the same files through CloudReader in 2 M-point chunks.
//   build/bin/bench_io --read FILE [--chunk N] [--drop-invalid]
// reads one file once, whole (read_cloud) or through CloudReader in chunks of N points, and prints its points/s
// and the process's peak resident memory: run it once per way to compare the memory they need. The LAZ and E57 rows run twice: on one thread (".../threads:1") and on all the
// threads the run allows (".../threads:all", --threads or every core).
#include "indoormap/core/context.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/cloud_stream.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <sys/resource.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>

using namespace indoormap;

namespace {

std::size_t g_points = 10'000'000;
std::filesystem::path g_dir;
const PointCloud* g_cloud = nullptr;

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

// The cloud written as `name` (its extension names the format), once per run.
std::filesystem::path file_for(const std::string& name) {
    const auto path = g_dir / name;
    if (!std::filesystem::exists(path)) {
        io::WriteOptions options;
        if (name.ends_with(".pcd")) options.encoding = io::Encoding::Binary;
        io::write_cloud(path, *g_cloud, options);
    }
    return path;
}

// Limits TBB to one thread for a benchmark when `one` is set, else leaves the run's limit.
std::unique_ptr<tbb::global_control> threads_for(bool one) {
    if (!one) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, 1);
}

void read_file(benchmark::State& state, const std::string& name, bool one_thread) {
    const auto path = file_for(name);
    const auto limit = threads_for(one_thread);
    std::size_t n = 0;
    for (auto _ : state) {
        const auto f = io::read_cloud(path);
        n = f.cloud.size();
        benchmark::DoNotOptimize(f.cloud.x.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations() * n));
    state.counters["MB"] = double(std::filesystem::file_size(path)) / 1e6;
}

constexpr std::size_t kChunk = 2'000'000;

// Every point of the file through CloudReader, kChunk at a time; returns the points read.
std::size_t read_chunked(const std::filesystem::path& path, std::size_t chunk_points, const io::ReadOptions& options = {}) {
    io::CloudReader reader(path, options);
    PointCloud chunk;
    std::size_t n = 0;
    while (reader.next(chunk, chunk_points)) {
        n += chunk.size();
        benchmark::DoNotOptimize(chunk.x.data());
    }
    return n;
}

void read_file_chunked(benchmark::State& state, const std::string& name, bool one_thread) {
    const auto path = file_for(name);
    const auto limit = threads_for(one_thread);
    std::size_t n = 0;
    for (auto _ : state) n = read_chunked(path, kChunk);
    state.SetItemsProcessed(std::int64_t(state.iterations() * n));
}

// --read FILE [--chunk N] [--drop-invalid]: one read of a file, its speed and the peak resident memory of the process.
int read_once(const std::filesystem::path& path, std::size_t chunk_points, const io::ReadOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n =
        chunk_points > 0 ? read_chunked(path, chunk_points, options) : io::read_cloud(path, options).cloud.size();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("%s %s: %zu points in %.3f s, %.1f M points/s, peak RSS %.0f MB\n", path.filename().c_str(),
                chunk_points > 0 ? ("chunks of " + std::to_string(chunk_points)).c_str() : "whole", n, s,
                double(n) / s / 1e6, double(ru.ru_maxrss) / 1024.0);
    return 0;
}

void write_file(benchmark::State& state, const std::string& name, bool one_thread) {
    const auto limit = threads_for(one_thread);
    for (auto _ : state) io::write_cloud(g_dir / name, *g_cloud);
    state.SetItemsProcessed(std::int64_t(state.iterations() * g_cloud->size()));
}

void add(const char* label, void (*f)(benchmark::State&, const std::string&, bool), const std::string& name,
         bool one_thread) {
    benchmark::RegisterBenchmark(label, f, name, one_thread)->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

int main(int argc, char** argv) {
    int threads = 0;
    std::size_t chunk_points = 0;
    std::filesystem::path read_path;
    io::ReadOptions read_options;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--points") && i + 1 < argc) g_points = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--read") && i + 1 < argc) read_path = argv[++i];
        else if (!std::strcmp(argv[i], "--chunk") && i + 1 < argc) chunk_points = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--drop-invalid")) read_options.drop_invalid = true;
        else rest.push_back(argv[i]);
    }
    Context ctx(ContextOptions{threads, spdlog::level::warn, ProgressStyle::None});
    if (!read_path.empty()) return read_once(read_path, chunk_points, read_options);
    g_dir = std::filesystem::temp_directory_path() / ("indoormap-bench-io-" + std::to_string(::getpid()));
    std::filesystem::create_directories(g_dir);
    const PointCloud c = make_cloud(g_points);
    g_cloud = &c;
    std::printf("%zu points, %d threads\n", g_points, ctx.threads());
    add("read/ply_binary", read_file, "cloud.ply", false);
    add("read/pcd_binary", read_file, "cloud.pcd", false);
    add("read/las_1.4", read_file, "cloud.las", false);
    add("read/xyz_ascii", read_file, "cloud.xyz", false);
    add("read/ply_binary/chunked", read_file_chunked, "cloud.ply", false);
    add("read/pcd_binary/chunked", read_file_chunked, "cloud.pcd", false);
    add("read/las_1.4/chunked", read_file_chunked, "cloud.las", false);
    add("write/ply_binary", write_file, "written.ply", false);
    add("write/pcd_binary", write_file, "written.pcd", false);
    add("write/las_1.4", write_file, "written.las", false);
    for (bool one : {true, false}) {
        const std::string t = one ? "/threads:1" : "/threads:all";
        add(("read/laz_1.4" + t).c_str(), read_file, "cloud.laz", one);
        add(("read/laz_1.4/chunked" + t).c_str(), read_file_chunked, "cloud.laz", one);
        add(("write/laz_1.4" + t).c_str(), write_file, "written.laz", one);
    }
    for (bool one : {true, false}) {
        const std::string t = one ? "/threads:1" : "/threads:all";
        add(("read/e57_double" + t).c_str(), read_file, "cloud.e57", one);
        add(("read/e57_double/chunked" + t).c_str(), read_file_chunked, "cloud.e57", one);
        add(("write/e57_double" + t).c_str(), write_file, "written.e57", one);
    }
    int rc = int(rest.size());
    benchmark::Initialize(&rc, rest.data());
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    std::filesystem::remove_all(g_dir);
    return 0;
}
