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
        // The plane through the neighbours' centroid: their covariance's smallest axis.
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
            // Normal equations of the weighted fit of 1, a, b, a², ab, b²: their entries are the 15 weighted
            // moments sum w a^p b^q (p + q <= 4) and the right side 6 more with the heights. Summed a few at a
            // time over the neighbours' (a, b, height, weight), so the sums stay in registers.
            thread_local std::vector<double> wa, wb, wh, ww;
            wa.resize(count), wb.resize(count), wh.resize(count), ww.resize(count);
            const float ox = float(o.x()), oy = float(o.y()), oz = float(o.z());
            const float ux = float(u.x()), uy = float(u.y()), uz = float(u.z()), vx = float(v.x()), vy = float(v.y()), vz = float(v.z());
            const float nx = float(nrm.x()), ny = float(nrm.y()), nz = float(nrm.z());
            for (std::size_t j = 0; j < count; ++j) {
                const float dx = rx[j] - ox, dy = ry[j] - oy, dz = rz[j] - oz;
                wa[j] = dx * ux + dy * uy + dz * uz;
                wb[j] = dx * vx + dy * vy + dz * vz;
                wh[j] = dx * nx + dy * ny + dz * nz;
                ww[j] = std::exp(-nd2[j] * inv_h2);
            }
            double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0;
            for (std::size_t j = 0; j < count; ++j) {
                const double w = ww[j], a = wa[j], b = wb[j];
                m00 += w, m10 += w * a, m01 += w * b, m20 += w * a * a, m11 += w * a * b, m02 += w * b * b;
            }
            double m30 = 0, m21 = 0, m12 = 0, m03 = 0;
            for (std::size_t j = 0; j < count; ++j) {
                const double w = ww[j], a = wa[j], b = wb[j];
                m30 += w * a * a * a, m21 += w * a * a * b, m12 += w * a * b * b, m03 += w * b * b * b;
            }
            double m40 = 0, m31 = 0, m22 = 0, m13 = 0, m04 = 0;
            for (std::size_t j = 0; j < count; ++j) {
                const double w = ww[j], a = wa[j], b = wb[j], aa = a * a, bb = b * b;
                m40 += w * aa * aa, m31 += w * aa * a * b, m22 += w * aa * bb, m13 += w * a * b * bb, m04 += w * bb * bb;
            }
            double r0 = 0, r1 = 0, r2 = 0, r3 = 0, r4 = 0, r5 = 0;
            for (std::size_t j = 0; j < count; ++j) {
                const double wh_ = ww[j] * wh[j], a = wa[j], b = wb[j];
                r0 += wh_, r1 += wh_ * a, r2 += wh_ * b, r3 += wh_ * a * a, r4 += wh_ * a * b, r5 += wh_ * b * b;
            }
            Eigen::Matrix<double, 6, 6> M;
            M << m00, m10, m01, m20, m11, m02,  //
                m10, m20, m11, m30, m21, m12,   //
                m01, m11, m02, m21, m12, m03,   //
                m20, m30, m21, m40, m31, m22,   //
                m11, m21, m12, m31, m22, m13,   //
                m02, m12, m03, m22, m13, m04;
            const Eigen::Matrix<double, 6, 1> rhs = (Eigen::Matrix<double, 6, 1>() << r0, r1, r2, r3, r4, r5).finished();
            const Eigen::Matrix<double, 6, 1> coef = M.ldlt().solve(rhs);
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
