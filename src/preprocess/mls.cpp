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
    const float inv_h2 = float(1.0 / h2);
    index.all_radius(float(p.radius_m), [&](std::size_t i, const std::uint32_t* nb, const float* nd2, std::size_t count) {
        if (int(count) < p.min_neighbours) return;
        // Neighbours relative to the query point (small numbers: sums of squares keep their precision).
        thread_local std::vector<float> rx, ry, rz;
        rx.resize(count), ry.resize(count), rz.resize(count);
        const float qx = c.x[i], qy = c.y[i], qz = c.z[i];
        double sx = 0, sy = 0, sz = 0;
        for (std::size_t j = 0; j < count; ++j) {
            rx[j] = c.x[nb[j]] - qx, ry[j] = c.y[nb[j]] - qy, rz[j] = c.z[nb[j]] - qz;
            sx += rx[j], sy += ry[j], sz += rz[j];
        }
        // Weighted plane through the centroid: the covariance's smallest axis.
        const double inv_n = 1.0 / double(count);
        const Eigen::Vector3d mean(sx * inv_n, sy * inv_n, sz * inv_n);
        double cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0;
        for (std::size_t j = 0; j < count; ++j) {
            const double dx = rx[j] - mean.x(), dy = ry[j] - mean.y(), dz = rz[j] - mean.z();
            cxx += dx * dx, cxy += dx * dy, cxz += dx * dz, cyy += dy * dy, cyz += dy * dz, czz += dz * dz;
        }
        Eigen::Matrix3d cov;
        cov << cxx, cxy, cxz, cxy, cyy, cyz, cxz, cyz, czz;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(cov);
        const Eigen::Vector3d nrm = es.eigenvectors().col(0);
        const Eigen::Vector3d u = es.eigenvectors().col(2), v = es.eigenvectors().col(1);
        // The query's foot on the plane is the local origin; fit height = poly(u, v).
        const double qh = -mean.dot(nrm);
        const Eigen::Vector3d o = -qh * nrm;  // relative to the query point
        Eigen::Vector3d result = o;
        if (p.order == 2) {
            // Normal equations of the weighted fit of 1, a, b, a², ab, b²: the 21 sums of the upper triangle.
            double A[6][6] = {}, rhs[6] = {};
            const float ox = float(o.x()), oy = float(o.y()), oz = float(o.z());
            const float ux = float(u.x()), uy = float(u.y()), uz = float(u.z()), vx = float(v.x()), vy = float(v.y()), vz = float(v.z());
            const float nx = float(nrm.x()), ny = float(nrm.y()), nz = float(nrm.z());
            for (std::size_t j = 0; j < count; ++j) {
                const float dx = rx[j] - ox, dy = ry[j] - oy, dz = rz[j] - oz;
                const double aa = dx * ux + dy * uy + dz * uz, bb = dx * vx + dy * vy + dz * vz, hgt = dx * nx + dy * ny + dz * nz;
                const double w = std::exp(-nd2[j] * inv_h2);
                const double t[6] = {1, aa, bb, aa * aa, aa * bb, bb * bb};
                for (int r = 0; r < 6; ++r) {
                    const double wr = w * t[r];
                    for (int q = r; q < 6; ++q) A[r][q] += wr * t[q];
                    rhs[r] += wr * hgt;
                }
            }
            Eigen::Matrix<double, 6, 6> M;
            for (int r = 0; r < 6; ++r)
                for (int q = r; q < 6; ++q) M(r, q) = M(q, r) = A[r][q];
            const Eigen::Matrix<double, 6, 1> coef = M.ldlt().solve(Eigen::Map<const Eigen::Matrix<double, 6, 1>>(rhs));
            if (coef.allFinite()) result = o + coef[0] * nrm;  // poly(0, 0): the query projects to u = v = 0
        }
        out.x[i] = float(qx + result.x());
        out.y[i] = float(qy + result.y());
        out.z[i] = float(qz + result.z());
    }, &progress);
    ctx.check_cancelled();
    return out;
}

}  // namespace indoormap
