// The preprocessing chain (statistical outliers k=20 α=1 → 5 cm voxel grid → MLS order 2), ours against
// the same chain built from PCL classes, on the same cloud in one process. Prints per-step medians and the
// ratio. Input: the apartment scans beside the repository, or any files given on the command line.
//   build/bin/bench_preprocess [--repeat N] [--threads N] [--mls-radius R] [FILES...]
#include "indoormap/core/context.hpp"
#include "indoormap/io/scan_set_io.hpp"
#include "indoormap/preprocess/pipeline.hpp"

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

using namespace indoormap;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
    int repeat = 5, threads = 0;
    double radius = 0.1;
    std::vector<std::filesystem::path> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--mls-radius") && i + 1 < argc) radius = std::stod(argv[++i]);
        else if (argv[i][0] == '-') {
            std::fprintf(stderr, "usage: bench_preprocess [--repeat N] [--threads N] [--mls-radius M] [FILE...]\n"
                                 "  (default input: the a1 apartment scans of the shared data)\n");
            return std::strcmp(argv[i], "--help") && std::strcmp(argv[i], "-h") ? 2 : 0;
        } else files.emplace_back(argv[i]);
    }
    if (files.empty()) {
        const std::filesystem::path dir = std::filesystem::path(INDOORMAP_SHARED_DATA) / "a1-apartment";
        if (!std::filesystem::exists(dir)) {
            std::fprintf(stderr, "no input: give files, or place the shared data beside the repository (%s)\n", dir.c_str());
            return 1;
        }
        for (const auto& e : std::filesystem::directory_iterator(dir))
            if (e.path().extension() == ".pcd") files.push_back(e.path());
        std::sort(files.begin(), files.end());
    }
    Context ctx(ContextOptions{threads, spdlog::level::warn, ProgressStyle::None});
    ScanSet scans;
    try {
        scans = io::read_scan_set(files, {}, ctx);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_preprocess: %s\n", e.what());
        return 2;
    }
    const PointCloud& cloud = scans.points;
    pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
    pc->resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) (*pc)[i] = pcl::PointXYZ(cloud.x[i], cloud.y[i], cloud.z[i]);

    std::vector<double> o_sor, o_vox, o_mls, p_sor, p_vox, p_mls;
    std::size_t o_counts[3] = {}, p_counts[3] = {};
    for (int r = 0; r < repeat; ++r) {
        PointCloud a = cloud;  // a copy to filter in place, as the pipeline does; not the chain's work
        double t = now();
        a.filter(statistical_outlier_mask(a, {20, 1.0}, ctx));
        o_sor.push_back(now() - t);
        t = now();
        PointCloud b = voxel_downsample(a, {0.05}, ctx);
        o_vox.push_back(now() - t);
        t = now();
        PointCloud m = mls_smooth(b, {radius, 2, 6}, ctx);
        o_mls.push_back(now() - t);
        o_counts[0] = a.size(), o_counts[1] = b.size(), o_counts[2] = m.size();

        t = now();
        pcl::PointCloud<pcl::PointXYZ>::Ptr s1(new pcl::PointCloud<pcl::PointXYZ>);
        pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
        sor.setInputCloud(pc);
        sor.setMeanK(20);
        sor.setStddevMulThresh(1.0);
        sor.filter(*s1);
        p_sor.push_back(now() - t);
        t = now();
        pcl::PointCloud<pcl::PointXYZ>::Ptr s2(new pcl::PointCloud<pcl::PointXYZ>);
        pcl::VoxelGrid<pcl::PointXYZ> vg;
        vg.setInputCloud(s1);
        vg.setLeafSize(0.05f, 0.05f, 0.05f);
        vg.filter(*s2);
        p_vox.push_back(now() - t);
        t = now();
        pcl::PointCloud<pcl::PointXYZ> s3;
        pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointXYZ> mls;
        mls.setInputCloud(s2);
        mls.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
        mls.setPolynomialOrder(2);
        mls.setSearchRadius(radius);
        mls.process(s3);
        p_mls.push_back(now() - t);
        p_counts[0] = s1->size(), p_counts[1] = s2->size(), p_counts[2] = s3.size();
    }
    const double ours = median(o_sor) + median(o_vox) + median(o_mls);
    const double pcl = median(p_sor) + median(p_vox) + median(p_mls);
    std::printf("preprocessing chain on %zu points (%zu files), %d threads, median of %d runs, MLS radius %.2f m\n", cloud.size(),
                files.size(), ctx.threads(), repeat, radius);
    std::printf("%-22s %12s %12s %14s %14s %8s\n", "step", "ours [s]", "PCL [s]", "ours points", "PCL points", "ratio");
    const char* names[3] = {"outliers (k=20, a=1)", "voxel grid (5 cm)", "MLS (order 2)"};
    const std::vector<double>* o[3] = {&o_sor, &o_vox, &o_mls};
    const std::vector<double>* p[3] = {&p_sor, &p_vox, &p_mls};
    for (int k = 0; k < 3; ++k)
        std::printf("%-22s %12.3f %12.3f %14zu %14zu %7.1fx\n", names[k], median(*o[k]), median(*p[k]), o_counts[k], p_counts[k],
                    median(*p[k]) / median(*o[k]));
    std::printf("%-22s %12.3f %12.3f %14s %14s %7.1fx\n", "chain", ours, pcl, "", "", pcl / ours);
    return 0;
}
