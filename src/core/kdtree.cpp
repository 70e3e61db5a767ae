#include "indoormap/core/kdtree.hpp"

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace indoormap {

namespace {
// Points are copied, packed (one cache line holds several) and ordered by cells of a coarse grid taken along
// a Morton curve, so that the points of a tree leaf sit near each other in memory: measured 2x faster k-NN
// than over the cloud's SoA arrays. 64 cells per axis (~20 cm on a 13 m apartment) order the points as well
// for the tree's queries as a full Morton sort did, by a counting sort in 0.01 s instead of 0.075 s
// (sort and gather) on the 561,113 apartment points.
struct Packed {
    std::vector<std::array<float, 3>> p;
    std::size_t kdtree_get_point_count() const { return p.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return p[i][dim]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
        return false;
    }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Packed>, Packed, 3, std::uint32_t>;

std::uint64_t spread(std::uint64_t v) {  // up to 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
}
}  // namespace

struct PointIndex::Impl {
    Packed packed;
    std::vector<std::uint32_t> original;  // packed position -> cloud index
    std::unique_ptr<Tree> tree;
};

LocalShape local_shape(const PointCloud& c, const std::uint32_t* idx, std::size_t n) {
    LocalShape out;
    if (n == 0) return out;
    for (std::size_t j = 0; j < n; ++j) out.mean += Eigen::Vector3d(c.x[idx[j]], c.y[idx[j]], c.z[idx[j]]);
    out.mean /= double(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < n; ++j) {
        const Eigen::Vector3d d = Eigen::Vector3d(c.x[idx[j]], c.y[idx[j]], c.z[idx[j]]) - out.mean;
        cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov / double(n));
    out.eigenvalues = es.eigenvalues();
    out.axes = es.eigenvectors();
    return out;
}

PointIndex::PointIndex(const PointCloud& c) : impl_(std::make_unique<Impl>()) {
    const std::size_t n = c.size();
    impl_->packed.p.resize(n);
    impl_->original.resize(n);
    if (n > 0) {
        // Points go to their cell of a coarse grid in Morton order of the cells, in input order within a cell:
        // a counting sort, one pass to count and one to place.
        constexpr int bits = 6;
        const Bounds b = c.bounds();
        const Eigen::Vector3d lo = b.min - c.origin;
        const double ext = std::max(1e-6, b.size().maxCoeff());
        const double scale = double(1 << bits) / ext;
        std::vector<std::uint32_t> cell(n), start(std::size_t(1) << (3 * bits), 0);
        const auto q = [&](float v, double l) { return std::min<std::uint64_t>((1 << bits) - 1, std::uint64_t(std::max(0.0, (double(v) - l) * scale))); };
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i)
                cell[i] = std::uint32_t(spread(q(c.x[i], lo.x())) | spread(q(c.y[i], lo.y())) << 1 | spread(q(c.z[i], lo.z())) << 2);
        });
        for (std::size_t i = 0; i < n; ++i) ++start[cell[i]];
        std::uint32_t sum = 0;
        for (auto& s : start) {
            const std::uint32_t t = s;
            s = sum;
            sum += t;
        }
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t k = start[cell[i]]++;
            impl_->original[k] = std::uint32_t(i);
            impl_->packed.p[k] = {c.x[i], c.y[i], c.z[i]};
        }
    }
    impl_->tree = std::make_unique<Tree>(3, impl_->packed, nanoflann::KDTreeSingleIndexAdaptorParams(32));
    impl_->tree->buildIndex();
}

PointIndex::~PointIndex() = default;

std::size_t PointIndex::knn(const float q[3], std::size_t k, std::uint32_t* indices, float* squared_distances) const {
    nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
    rs.init(indices, squared_distances);
    impl_->tree->findNeighbors(rs, q, nanoflann::SearchParams());
    const std::size_t found = rs.size();
    for (std::size_t j = 0; j < found; ++j) indices[j] = impl_->original[indices[j]];
    return found;
}

namespace {
// The tree's leaves as ranges of its index array, depth first (neighbouring leaves are near in space).
std::vector<std::pair<std::size_t, std::size_t>> tree_leaves(const Tree& tree) {
    std::vector<std::pair<std::size_t, std::size_t>> leaves;
    std::vector<const Tree::Node*> stack{tree.root_node};
    while (!stack.empty()) {
        const Tree::Node* node = stack.back();
        stack.pop_back();
        if (!node->child1 && !node->child2) {
            leaves.emplace_back(node->node_type.lr.left, node->node_type.lr.right);
            continue;
        }
        if (node->child2) stack.push_back(node->child2);
        if (node->child1) stack.push_back(node->child1);
    }
    return leaves;
}

// A leaf's bounding-box centre and half diagonal.
void leaf_ball(const Tree& tree, const std::vector<std::array<float, 3>>& pts, std::size_t first, std::size_t last, float c[3], float& h) {
    float lo[3] = {pts[tree.vAcc[first]][0], pts[tree.vAcc[first]][1], pts[tree.vAcc[first]][2]};
    float hi[3] = {lo[0], lo[1], lo[2]};
    for (std::size_t m = first; m < last; ++m)
        for (int d = 0; d < 3; ++d) {
            lo[d] = std::min(lo[d], pts[tree.vAcc[m]][d]);
            hi[d] = std::max(hi[d], pts[tree.vAcc[m]][d]);
        }
    for (int d = 0; d < 3; ++d) c[d] = 0.5f * (lo[d] + hi[d]);
    h = 0.5f * std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}
}  // namespace

void PointIndex::all_radius(float r, const RadiusVisitor& fn, Progress* progress) const {
    const Tree& tree = *impl_->tree;
    const auto& pts = impl_->packed.p;
    const auto& original = impl_->original;
    if (pts.empty() || !(r > 0)) return;
    const auto leaves = tree_leaves(tree);
    const float r2 = r * r;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& rg) {
        std::vector<std::pair<std::uint32_t, float>> cand;
        std::vector<float> cx, cy, cz;
        std::vector<std::uint32_t> ci, idx;
        std::vector<float> d2;
        for (std::size_t l = rg.begin(); l < rg.end(); ++l) {
            const auto [first, last] = leaves[l];
            float c[3], h;
            leaf_ball(tree, pts, first, last, c, h);
            // Every point within r of a leaf point lies within r + h of the leaf's centre.
            cand.clear();
            nanoflann::RadiusResultSet<float, std::uint32_t> rr((r + h) * (r + h) * 1.0001f, cand);
            tree.findNeighbors(rr, c, nanoflann::SearchParams(32, 0.0f, false));
            const std::size_t nc = cand.size();
            cx.resize(nc), cy.resize(nc), cz.resize(nc), ci.resize(nc);
            for (std::size_t j = 0; j < nc; ++j) {
                const auto& q = pts[cand[j].first];
                cx[j] = q[0], cy[j] = q[1], cz[j] = q[2], ci[j] = original[cand[j].first];
            }
            for (std::size_t m = first; m < last; ++m) {
                const float* p = pts[tree.vAcc[m]].data();
                idx.clear();
                d2.clear();
                for (std::size_t j = 0; j < nc; ++j) {
                    const float dx = cx[j] - p[0], dy = cy[j] - p[1], dz = cz[j] - p[2];
                    const float dd = dx * dx + dy * dy + dz * dz;
                    if (dd <= r2) {
                        idx.push_back(ci[j]);
                        d2.push_back(dd);
                    }
                }
                fn(original[tree.vAcc[m]], idx.data(), d2.data(), idx.size());
            }
            if (progress) progress->advance(last - first);
        }
    });
}

void PointIndex::all_knn(std::size_t k, const KnnVisitor& fn, Progress* progress) const {
    const Tree& tree = *impl_->tree;
    const auto& pts = impl_->packed.p;
    const auto& original = impl_->original;
    if (pts.empty() || k == 0) return;
    const auto leaves = tree_leaves(tree);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<std::uint32_t> idx(k), out_idx(k);
        std::vector<float> d2(k);
        std::vector<std::pair<std::uint32_t, float>> cand;
        std::vector<float> cx, cy, cz, dd;
        bool have_prev = false;       // idx holds the k neighbours of the previous point
        bool prev_from_cand = false;  // ... and prev_j their positions among the leaf's candidates
        std::vector<std::uint32_t> prev_j(k);
        std::vector<std::uint64_t> keys, near;
        for (std::size_t l = r.begin(); l < r.end(); ++l) {
            const auto [first, last] = leaves[l];
            float c[3], h;
            leaf_ball(tree, pts, first, last, c, h);
            // Ball of the candidates: the k-th distance seen from the leaf's centre plus the leaf's half
            // diagonal (a point off centre has its neighbours further out on one side; measured: 1.6 % of the
            // points of the apartment scans then need a query of their own).
            nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
            rs.init(idx.data(), d2.data());
            tree.findNeighbors(rs, c, nanoflann::SearchParams());
            have_prev = rs.size() == k;
            prev_from_cand = false;
            const float ball = (rs.size() == k ? std::sqrt(d2[k - 1]) : std::numeric_limits<float>::max() / 4) + h;
            cand.clear();
            if (rs.size() == k) {
                nanoflann::RadiusResultSet<float, std::uint32_t> rr(ball * ball, cand);
                tree.findNeighbors(rr, c, nanoflann::SearchParams(32, 0.0f, false));
            }
            const std::size_t nc = cand.size();
            cx.resize(nc), cy.resize(nc), cz.resize(nc), dd.resize(nc);
            for (std::size_t j = 0; j < nc; ++j) {
                const auto& q = pts[cand[j].first];
                cx[j] = q[0], cy[j] = q[1], cz[j] = q[2];
            }
            for (std::size_t m = first; m < last; ++m) {
                const std::uint32_t pi = tree.vAcc[m];
                const float* p = pts[pi].data();
                std::size_t found = 0;
                if (nc >= k) {
                    for (std::size_t j = 0; j < nc; ++j) {
                        const float dx = cx[j] - p[0], dy = cy[j] - p[1], dz = cz[j] - p[2];
                        dd[j] = dx * dx + dy * dy + dz * dz;
                    }
                    // The previous point's k neighbours are k points within t of this one: only candidates as
                    // close compete (~55 of ~150). The previous point's k-th distance, a little enlarged, is a
                    // tighter guess g that usually holds k too (~25 compete); both sets are gathered without
                    // branches in one pass and the smaller one that holds k is selected by nth_element
                    // (measured 1.7x faster than inserting each into a sorted list, and g 1.2x faster again).
                    float t = std::numeric_limits<float>::max(), g = t;
                    if (prev_from_cand) {  // the previous neighbours' distances to this point are in dd
                        float m = 0;
                        for (std::size_t j = 0; j < k; ++j) m = m > dd[prev_j[j]] ? m : dd[prev_j[j]];
                        t = m;
                    } else if (have_prev) {
                        float m = 0;
                        for (std::size_t j = 0; j < k; ++j) {
                            const float* q = pts[idx[j]].data();
                            const float v = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
                            m = m > v ? m : v;
                        }
                        t = m;
                    }
                    if (have_prev) g = std::min(t, d2[k - 1] * 1.21f);
                    keys.resize(nc);
                    near.resize(nc);
                    std::size_t nb = 0, ng = 0;
                    for (std::size_t j = 0; j < nc; ++j) {
                        std::uint32_t bits;
                        std::memcpy(&bits, &dd[j], 4);
                        const std::uint64_t key = std::uint64_t(bits) << 32 | j;
                        keys[nb] = key;
                        near[ng] = key;
                        nb += dd[j] <= t;
                        ng += dd[j] <= g;
                    }
                    std::vector<std::uint64_t>& sel = ng >= k ? near : keys;
                    const std::size_t ns = ng >= k ? ng : nb;
                    if (ns >= k) {
                        std::nth_element(sel.begin(), sel.begin() + std::ptrdiff_t(k - 1), sel.begin() + std::ptrdiff_t(ns));
                        found = k;
                        for (std::size_t j = 0; j < k; ++j) {
                            const std::uint32_t bits = std::uint32_t(sel[j] >> 32);
                            std::memcpy(&d2[j], &bits, 4);
                            prev_j[j] = std::uint32_t(sel[j]);
                            idx[j] = cand[prev_j[j]].first;
                        }
                    }
                    // Exact when the k-th neighbour's sphere lies inside the candidates' ball.
                    const float off = std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) +
                                                (p[2] - c[2]) * (p[2] - c[2]));
                    const float room = (ball - off) * 0.9999f;
                    if (found < k || !(d2[k - 1] < room * room)) found = 0;
                    prev_from_cand = found == k;
                }
                if (found == 0) {
                    nanoflann::KNNResultSet<float, std::uint32_t> own(k);
                    own.init(idx.data(), d2.data());
                    tree.findNeighbors(own, p, nanoflann::SearchParams());
                    found = own.size();
                    have_prev = found == k;
                    prev_from_cand = false;
                }
                for (std::size_t j = 0; j < found; ++j) out_idx[j] = original[idx[j]];
                fn(original[pi], out_idx.data(), d2.data(), found);
            }
            if (progress) progress->advance(last - first);
        }
    });
}

}  // namespace indoormap
