#include "indoormap/preprocess/mls.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/kdtree.hpp"

#include <Eigen/Dense>
#include <tbb/parallel_for.h>

#include <cmath>

namespace indoormap {

PointCloud mls_smooth(const PointCloud& c, const MlsParams& p, Context& ctx) {
    if (!(p.radius_m > 0)) throw UsageError("MLS: radius must be positive");
    if (p.order < 1 || p.order > 2) throw UsageError("MLS: polynomial order must be 1 or 2");
    PointCloud out = c;
    const std::size_t n = c.size();
    if (n == 0) return out;
    auto timer = ctx.timer("mls");
    const PointIndex index(c);
    const double h2 = p.radius_m * p.radius_m;  // Gaussian weight exp(-d²/h²), as PCL's default
    Progress progress(ctx, "moving least squares", n);
    index.all_radius(float(p.radius_m), [&](std::size_t i, const std::uint32_t* nb, const float* nd2, std::size_t count) {
        if (int(count) < p.min_neighbours) return;
        // Weighted plane through the weighted centroid.
        const Eigen::Vector3d pq(c.x[i], c.y[i], c.z[i]);
        auto at = [&](std::size_t j) { return Eigen::Vector3d(c.x[nb[j]], c.y[nb[j]], c.z[nb[j]]); };
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (std::size_t j = 0; j < count; ++j) mean += at(j);
        mean /= double(count);
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t j = 0; j < count; ++j) {
            const Eigen::Vector3d d = at(j) - mean;
            cov += d * d.transpose();
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(cov);
        const Eigen::Vector3d nrm = es.eigenvectors().col(0);
        const Eigen::Vector3d u = es.eigenvectors().col(2), v = es.eigenvectors().col(1);
        // The query's foot on the plane is the local origin; fit height = poly(u, v).
        const double qh = (pq - mean).dot(nrm);
        const Eigen::Vector3d o = pq - qh * nrm;
        Eigen::Vector3d result = o;
        if (p.order == 2) {
            Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
            Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
            for (std::size_t j = 0; j < count; ++j) {
                const Eigen::Vector3d d = at(j) - o;
                const double a = d.dot(u), b = d.dot(v), hgt = d.dot(nrm);
                const double w = std::exp(-double(nd2[j]) / h2);
                Eigen::Matrix<double, 6, 1> t;
                t << 1, a, b, a * a, a * b, b * b;
                A += w * t * t.transpose();
                rhs += w * hgt * t;
            }
            const Eigen::Matrix<double, 6, 1> coef = A.ldlt().solve(rhs);
            if (coef.allFinite()) result = o + coef[0] * nrm;  // poly(0, 0): the query projects to u = v = 0
        }
        out.x[i] = float(result.x());
        out.y[i] = float(result.y());
        out.z[i] = float(result.z());
    }, &progress);
    ctx.check_cancelled();
    return out;
}

}  // namespace indoormap
