#include "indoormap/preprocess/outliers.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/kdtree.hpp"

#include <algorithm>
#include <cmath>

namespace indoormap {

std::vector<bool> statistical_outlier_mask(const PointCloud& cloud, const OutlierParams& p, Context& ctx) {
    if (p.k < 1) throw UsageError("outlier removal: k must be at least 1");
    if (!(p.alpha >= 0)) throw UsageError("outlier removal: alpha must not be negative");
    const std::size_t n = cloud.size();
    std::vector<bool> keep(n, true);
    if (n <= std::size_t(p.k)) return keep;
    auto timer = ctx.timer("outliers");
    const PointIndex index(cloud);
    std::vector<double> mean(n);
    Progress progress(ctx, "outlier removal", n);
    index.all_knn(std::size_t(p.k) + 1, [&](std::size_t i, const std::uint32_t*, const float* d2, std::size_t found) {
        // The point itself is among the k + 1 (distance 0) and is not its own neighbour. Square roots in
        // single precision summed in double, as PCL's StatisticalOutlierRemoval does.
        double s = 0;
        for (std::size_t j = 0; j < found; ++j) s += double(std::sqrt(d2[j]));
        mean[i] = found > 1 ? s / double(found - 1) : 0.0;
        ctx.check_cancelled();
    }, &progress);
    double sum = 0, sum2 = 0;
    for (double m : mean) {
        sum += m;
        sum2 += m * m;
    }
    const double mu = sum / double(n);
    const double sigma = std::sqrt(std::max(0.0, (sum2 - sum * sum / double(n)) / double(n - 1)));
    const double limit = mu + p.alpha * sigma;
    for (std::size_t i = 0; i < n; ++i) keep[i] = mean[i] <= limit;
    return keep;
}

}  // namespace indoormap
