#include "indoormap/preprocess/pipeline.hpp"

#include "indoormap/core/error.hpp"

#include <fmt/format.h>

#include <chrono>

namespace indoormap {

void check_params(const PreprocessParams& p, const Bounds& scene) {
    if (p.outliers && p.outlier.k < 1) throw UsageError(fmt::format("--sor-k must be at least 1 (got {})", p.outlier.k));
    if (p.outliers && !(p.outlier.alpha >= 0)) throw UsageError(fmt::format("--sor-alpha must not be negative (got {})", p.outlier.alpha));
    if (p.voxel && !(p.voxel_grid.leaf_m > 0)) throw UsageError(fmt::format("--voxel must be positive (got {})", p.voxel_grid.leaf_m));
    if (p.voxel && !scene.empty() && p.voxel_grid.leaf_m > scene.size().maxCoeff())
        throw UsageError(fmt::format("--voxel {} m is larger than the scene ({:.2f} m across)", p.voxel_grid.leaf_m, scene.size().maxCoeff()));
    if (p.mls && !(p.mls_params.radius_m > 0)) throw UsageError(fmt::format("--mls-radius must be positive (got {})", p.mls_params.radius_m));
    if (p.mls && (p.mls_params.order < 1 || p.mls_params.order > 2)) throw UsageError("--mls-order must be 1 or 2");
    if (p.dynamic_objects && !(p.dynamic.voxel_m > 0)) throw UsageError("--dynamic-voxel must be positive");
}

PreprocessResult preprocess(const ScanSet& scans, const PreprocessParams& p, Context& ctx) {
    check_params(p, scans.points.bounds());
    PreprocessResult r;
    auto step = [&](const std::string& name, std::size_t in, auto&& fn) {
        const auto t0 = std::chrono::steady_clock::now();
        fn();
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        r.steps.push_back({name, in, r.cloud.size(), s});
        ctx.log().debug("{}: {} -> {} points in {:.3f} s", name, in, r.cloud.size(), s);
    };
    r.cloud = scans.points;
    step("storeys", r.cloud.size(), [&] { r.storeys = detect_storeys(scans, p.storeys, ctx); });
    if (p.dynamic_objects) step("dynamic objects", r.cloud.size(), [&] { r.cloud.filter(dynamic_object_mask(scans, p.dynamic, ctx)); });
    if (p.outliers) step("outliers", r.cloud.size(), [&] { r.cloud.filter(statistical_outlier_mask(r.cloud, p.outlier, ctx)); });
    if (p.voxel) step("voxel grid", r.cloud.size(), [&] { r.cloud = voxel_downsample(r.cloud, p.voxel_grid, ctx); });
    if (p.mls) step("mls", r.cloud.size(), [&] { r.cloud = mls_smooth(r.cloud, p.mls_params, ctx); });
    if (p.floor_ceiling)
        step("floor/ceiling", r.cloud.size(), [&] { r.cloud.filter(floor_ceiling_mask(r.cloud, r.storeys, p.floor_ceiling_params)); });
    return r;
}

}  // namespace indoormap
