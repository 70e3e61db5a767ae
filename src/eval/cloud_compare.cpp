#include "indoormap/eval/cloud_compare.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/kdtree.hpp"

#include <Eigen/Dense>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace indoormap {

std::vector<float> cloud_to_cloud(const PointCloud& ref, const PointCloud& c, const CompareParams& p, Context& ctx) {
    if (ref.empty()) throw UsageError("compare: the reference cloud is empty");
    if (p.local_plane && p.k < 3) throw UsageError("compare: a local plane needs k >= 3");
    auto timer = ctx.timer("compare");
    const PointIndex index(ref);
    const Eigen::Vector3d shift = c.origin - ref.origin;  // cloud local -> reference local
    std::vector<float> d(c.size());
    Progress progress(ctx, "cloud to cloud", c.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 4096), [&](const auto& r) {
        const std::size_t k = p.local_plane ? std::size_t(p.k) : 1;
        std::vector<std::uint32_t> idx(k);
        std::vector<float> d2(k);
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const Eigen::Vector3d q = shift + Eigen::Vector3d(c.x[i], c.y[i], c.z[i]);
            const float qf[3] = {float(q.x()), float(q.y()), float(q.z())};
            const std::size_t found = index.knn(qf, k, idx.data(), d2.data());
            double dist = std::sqrt(double(d2[0]));
            if (p.local_plane && found >= 3) {
                Eigen::Vector3d mean = Eigen::Vector3d::Zero();
                for (std::size_t j = 0; j < found; ++j) mean += ref.local(idx[j]).cast<double>();
                mean /= double(found);
                Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
                for (std::size_t j = 0; j < found; ++j) {
                    const Eigen::Vector3d e = ref.local(idx[j]).cast<double>() - mean;
                    cov += e * e.transpose();
                }
                Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
                es.computeDirect(cov);
                dist = std::min(dist, std::abs(es.eigenvectors().col(0).dot(q - mean)));
            }
            d[i] = float(dist);
        }
        progress.advance(r.size());
    });
    return d;
}

DistanceSummary summarise(const std::vector<float>& d) {
    DistanceSummary s;
    s.points = d.size();
    if (d.empty()) return s;
    std::vector<float> v = d;
    std::sort(v.begin(), v.end());
    double sum = 0, ss = 0;
    std::size_t near = 0;
    for (float x : v) {
        sum += x;
        ss += double(x) * x;
        near += x < 0.05f;
    }
    s.mean = sum / double(v.size());
    s.rms = std::sqrt(ss / double(v.size()));
    s.median = v[v.size() / 2];
    s.p95 = v[std::min(v.size() - 1, std::size_t(0.95 * double(v.size())))];
    s.max = v.back();
    s.within_5cm = double(near) / double(v.size());
    return s;
}

}  // namespace indoormap
