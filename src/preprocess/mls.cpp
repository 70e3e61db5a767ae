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
    const auto& order = index.spatial_order();
    const float r = float(p.radius_m);
    const double h2 = p.radius_m * p.radius_m;  // Gaussian weight exp(-d²/h²), as PCL's default
    Progress progress(ctx, "moving least squares", n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& rg) {
        std::vector<std::pair<std::uint32_t, float>> nb;
        for (std::size_t oi = rg.begin(); oi < rg.end(); ++oi) {
            const std::size_t i = order[oi];
            const float q[3] = {c.x[i], c.y[i], c.z[i]};
            index.radius(q, r, nb);
            if (int(nb.size()) < p.min_neighbours) continue;
            // Weighted plane through the weighted centroid.
            const Eigen::Vector3d pq(q[0], q[1], q[2]);
            Eigen::Vector3d mean = Eigen::Vector3d::Zero();
            for (const auto& [j, d2] : nb) mean += Eigen::Vector3d(c.x[j], c.y[j], c.z[j]);
            mean /= double(nb.size());
            Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
            for (const auto& [j, d2] : nb) {
                const Eigen::Vector3d d = Eigen::Vector3d(c.x[j], c.y[j], c.z[j]) - mean;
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
            if (p.order == 1) {
                result = o;
            } else {
                Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
                Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
                for (const auto& [j, d2] : nb) {
                    const Eigen::Vector3d d = Eigen::Vector3d(c.x[j], c.y[j], c.z[j]) - o;
                    const double a = d.dot(u), b = d.dot(v), hgt = d.dot(nrm);
                    const double w = std::exp(-double(d2) / h2);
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
        }
        progress.advance(rg.size());
        ctx.check_cancelled();
    });
    return out;
}

}  // namespace indoormap
