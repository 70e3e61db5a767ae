#include "indoormap/core/kdtree.hpp"

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif
#include <tbb/parallel_for.h>
#include <cstdlib>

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
struct View {  // one part of the packed points, as nanoflann reads it
    const std::array<float, 3>* p = nullptr;
    std::size_t n = 0;
    std::size_t kdtree_get_point_count() const { return n; }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return p[i][dim]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
        return false;
    }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, View>, View, 3, std::uint32_t>;

// A result set that sees a part's indices as indices into all the packed points.
template <class RS>
struct Shifted {
    RS& rs;
    std::uint32_t offset;
    float worstDist() const { return rs.worstDist(); }
    bool addPoint(float d, std::uint32_t i) { return rs.addPoint(d, i + offset); }
    bool full() const { return rs.full(); }
};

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
    std::vector<std::array<float, 3>> p;  // packed points
    std::vector<std::uint32_t> original;  // packed position -> cloud index
    // The points in one or two parts along the cell order, each with its own tree: two trees build on two
    // threads (nanoflann 1.4 builds one on one). A query visits its home part, then the other where the
    // other's box comes within the query's reach.
    std::vector<std::uint32_t> offset;
    std::vector<View> views;  // the trees keep references to these
    std::vector<std::unique_ptr<Tree>> trees;
    std::vector<std::uint32_t> order;                        // packed positions, leaf after leaf
    std::vector<std::pair<std::size_t, std::size_t>> leaves;  // ranges of order, depth first within a part
    std::vector<std::uint8_t> leaf_part;

    float box_distance2(std::size_t t, const float* q) const {
        float s = 0;
        for (int d = 0; d < 3; ++d) {
            const auto& b = trees[t]->root_bbox[std::size_t(d)];
            const float e = q[d] < b.low ? b.low - q[d] : q[d] > b.high ? q[d] - b.high : 0.0f;
            s += e * e;
        }
        return s;
    }
    template <class RS>
    void search(RS& rs, const float* q, const nanoflann::SearchParams& sp, std::size_t home) const {
        Shifted<RS> first{rs, offset[home]};
        trees[home]->findNeighbors(first, q, sp);
        for (std::size_t t = 0; t < trees.size(); ++t)
            if (t != home && box_distance2(t, q) <= rs.worstDist()) {
                Shifted<RS> other{rs, offset[t]};
                trees[t]->findNeighbors(other, q, sp);
            }
    }
    std::size_t nearest_part(const float* q) const {
        std::size_t best = 0;
        for (std::size_t t = 1; t < trees.size(); ++t)
            if (box_distance2(t, q) < box_distance2(best, q)) best = t;
        return best;
    }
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
    Impl& m = *impl_;
    m.p.resize(n);
    m.original.resize(n);
    std::uint32_t split = std::uint32_t(n);  // where the second part starts (n: one part)
    if (n > 0) {
        // Points go to their cell of a coarse grid in Morton order of the cells, in input order within a cell:
        // a counting sort, one pass to count and one to place.
        constexpr int bits = 6;
        const Bounds b = c.bounds();
        const Eigen::Vector3d lo = b.min - c.origin;
        const double ext = std::max(1e-6, b.size().maxCoeff());
        const double scale = double(1 << bits) / ext;
        const auto q = [&](float v, double l) { return std::min<std::uint64_t>((1 << bits) - 1, std::uint64_t(std::max(0.0, (double(v) - l) * scale))); };
        // Two parts from 64k points on, on the two sides of a plane across the widest axis at the cell
        // boundary nearest the median: each part's tree builds on a thread of its own, and the parts' boxes
        // meet only at the plane (a query near it visits both). The parts depend on the points only, not on
        // the threads: the same neighbours whatever the thread count.
        int axis = 0;
        for (int d = 1; d < 3; ++d)
            if (b.size()[d] > b.size()[axis]) axis = d;
        const auto& along = axis == 0 ? c.x : axis == 1 ? c.y : c.z;
        int plane = 1 << bits;  // slabs [0, plane) make part 0
        if (n >= (1u << 16)) {
            std::vector<std::size_t> slab(std::size_t(1) << bits, 0);
            for (std::size_t i = 0; i < n; ++i) ++slab[q(along[i], lo[axis])];
            std::size_t below = 0, best = n;
            for (int s = 1; s < (1 << bits); ++s) {
                below += slab[std::size_t(s - 1)];
                const std::size_t off = below > n / 2 ? below - n / 2 : n / 2 - below;
                if (below > 0 && below < n && off < best) best = off, plane = s;
            }
        }
        constexpr std::uint32_t cells = 1u << (3 * bits);
        std::vector<std::uint32_t> cell(n), start(2 * std::size_t(cells), 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i)
                cell[i] = (int(q(along[i], lo[axis])) >= plane ? cells : 0) +
                          std::uint32_t(spread(q(c.x[i], lo.x())) | spread(q(c.y[i], lo.y())) << 1 | spread(q(c.z[i], lo.z())) << 2);
        });
        for (std::size_t i = 0; i < n; ++i) ++start[cell[i]];
        std::uint32_t sum = 0;
        for (auto& s : start) {
            const std::uint32_t t = s;
            s = sum;
            sum += t;
        }
        split = start[cells];  // where part 1 starts
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t k = start[cell[i]]++;
            m.original[k] = std::uint32_t(i);
            m.p[k] = {c.x[i], c.y[i], c.z[i]};
        }
    }
    m.offset = split > 0 && split < n ? std::vector<std::uint32_t>{0, split} : std::vector<std::uint32_t>{0};
    m.trees.resize(m.offset.size());
    m.views.resize(m.offset.size());
    for (std::size_t t = 0; t < m.views.size(); ++t)
        m.views[t] = View{m.p.data() + m.offset[t], (t + 1 < m.offset.size() ? m.offset[t + 1] : n) - m.offset[t]};
    tbb::parallel_for(std::size_t(0), m.views.size(), [&](std::size_t t) {
        m.trees[t] = std::make_unique<Tree>(3, m.views[t], nanoflann::KDTreeSingleIndexAdaptorParams(64));
        m.trees[t]->buildIndex();
    });
    for (std::size_t t = 0; t < m.trees.size(); ++t) {
        const Tree& tree = *m.trees[t];
        if (!tree.root_node) continue;
        std::vector<const Tree::Node*> stack{tree.root_node};
        while (!stack.empty()) {
            const Tree::Node* node = stack.back();
            stack.pop_back();
            if (!node->child1 && !node->child2) {
                const std::size_t first = m.order.size();
                for (std::size_t j = node->node_type.lr.left; j < node->node_type.lr.right; ++j) m.order.push_back(m.offset[t] + tree.vAcc[j]);
                m.leaves.emplace_back(first, m.order.size());
                m.leaf_part.push_back(std::uint8_t(t));
                continue;
            }
            if (node->child2) stack.push_back(node->child2);
            if (node->child1) stack.push_back(node->child1);
        }
    }
}

PointIndex::~PointIndex() = default;

std::size_t PointIndex::knn(const float q[3], std::size_t k, std::uint32_t* indices, float* squared_distances) const {
    if (impl_->p.empty() || k == 0) return 0;
    nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
    rs.init(indices, squared_distances);
    impl_->search(rs, q, nanoflann::SearchParams(), impl_->nearest_part(q));
    const std::size_t found = rs.size();
    for (std::size_t j = 0; j < found; ++j) indices[j] = impl_->original[indices[j]];
    return found;
}

namespace {
// Squared distances from p to the candidates (coordinates side by side).
void distances_plain(const float* cx, const float* cy, const float* cz, std::size_t nc, const float* p, float* dd) {
    for (std::size_t j = 0; j < nc; ++j) {
        const float dx = cx[j] - p[0], dy = cy[j] - p[1], dz = cz[j] - p[2];
        dd[j] = dx * dx + dy * dy + dz * dz;
    }
}

// The keys (distance bits << 32 | position) of the candidates from `first` on within t appended to `wide`,
// of those within g to `tight`, in the candidates' order; nw, nt count them. Both arrays hold nc + 16.
void append_within(const float* dd, std::size_t first, std::size_t nc, float t, float g, std::uint64_t* wide, std::size_t& nw, std::uint64_t* tight,
                   std::size_t& nt) {
    for (std::size_t j = first; j < nc; ++j) {
        std::uint32_t bits;
        std::memcpy(&bits, &dd[j], 4);
        const std::uint64_t key = std::uint64_t(bits) << 32 | j;
        wide[nw] = key;
        tight[nt] = key;
        nw += dd[j] <= t;
        nt += dd[j] <= g;
    }
}

// The candidates within r2: their distances and ids (ci) to d2 and idx, in the candidates' order; the count.
// Both arrays hold nc + 16.
std::size_t select_within_plain(const float* dd, const std::uint32_t* ci, std::size_t nc, float r2, float* d2, std::uint32_t* idx) {
    std::size_t n = 0;
    for (std::size_t j = 0; j < nc; ++j) {
        d2[n] = dd[j];
        idx[n] = ci[j];
        n += dd[j] <= r2;
    }
    return n;
}

#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12's AVX-512 headers start some conversions from an undefined register it then reports as uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// The same three with AVX-512 where the processor has it, 16 candidates a step, the chosen ones compressed in
// registers: the same values in the same order (no fused multiply-adds: -ffp-contract=off). On the 561,113
// apartment points all_knn took 0.26-0.30 s with the plain loops and 0.22-0.26 s with these, and all_radius
// at 0.1 m over the 5 cm grid's points 0.019 s against 0.015 s (0.049 s when it still branched per point).
__attribute__((target("avx512f"))) void distances_avx512(const float* cx, const float* cy, const float* cz, std::size_t nc, const float* p, float* dd) {
    const __m512 px = _mm512_set1_ps(p[0]), py = _mm512_set1_ps(p[1]), pz = _mm512_set1_ps(p[2]);
    std::size_t j = 0;
    for (; j + 16 <= nc; j += 16) {
        const __m512 dx = _mm512_sub_ps(_mm512_loadu_ps(cx + j), px), dy = _mm512_sub_ps(_mm512_loadu_ps(cy + j), py),
                     dz = _mm512_sub_ps(_mm512_loadu_ps(cz + j), pz);
        _mm512_storeu_ps(dd + j, _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)), _mm512_mul_ps(dz, dz)));
    }
    distances_plain(cx + j, cy + j, cz + j, nc - j, p, dd + j);
}

__attribute__((target("avx512f"))) void gather_within_avx512(const float* dd, std::size_t nc, float t, float g, std::uint64_t* wide, std::size_t& nw,
                                                            std::uint64_t* tight, std::size_t& nt) {
    nw = nt = 0;
    const __m512 tv = _mm512_set1_ps(t), gv = _mm512_set1_ps(g);
    const __m512i step = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
    std::size_t j = 0;
    for (; j + 16 <= nc; j += 16) {
        const __m512 d = _mm512_loadu_ps(dd + j);
        const __mmask16 mw = _mm512_cmp_ps_mask(d, tv, _CMP_LE_OQ), mt = _mm512_cmp_ps_mask(d, gv, _CMP_LE_OQ);
        const __m512i bits = _mm512_castps_si512(d);
        const __m512i lo = _mm512_or_si512(_mm512_slli_epi64(_mm512_cvtepu32_epi64(_mm512_castsi512_si256(bits)), 32),
                                           _mm512_add_epi64(_mm512_set1_epi64(std::int64_t(j)), step));
        const __m512i hi = _mm512_or_si512(_mm512_slli_epi64(_mm512_cvtepu32_epi64(_mm512_extracti64x4_epi64(bits, 1)), 32),
                                           _mm512_add_epi64(_mm512_set1_epi64(std::int64_t(j + 8)), step));
        const __mmask8 w0 = __mmask8(mw), w1 = __mmask8(mw >> 8), t0 = __mmask8(mt), t1 = __mmask8(mt >> 8);
        _mm512_storeu_si512(wide + nw, _mm512_maskz_compress_epi64(w0, lo));
        nw += std::size_t(__builtin_popcount(w0));
        _mm512_storeu_si512(wide + nw, _mm512_maskz_compress_epi64(w1, hi));
        nw += std::size_t(__builtin_popcount(w1));
        _mm512_storeu_si512(tight + nt, _mm512_maskz_compress_epi64(t0, lo));
        nt += std::size_t(__builtin_popcount(t0));
        _mm512_storeu_si512(tight + nt, _mm512_maskz_compress_epi64(t1, hi));
        nt += std::size_t(__builtin_popcount(t1));
    }
    append_within(dd, j, nc, t, g, wide, nw, tight, nt);
}

__attribute__((target("avx512f"))) std::size_t select_within_avx512(const float* dd, const std::uint32_t* ci, std::size_t nc, float r2, float* d2,
                                                                    std::uint32_t* idx) {
    const __m512 rv = _mm512_set1_ps(r2);
    std::size_t n = 0, j = 0;
    for (; j + 16 <= nc; j += 16) {
        const __m512 d = _mm512_loadu_ps(dd + j);
        const __mmask16 in = _mm512_cmp_ps_mask(d, rv, _CMP_LE_OQ);
        _mm512_storeu_ps(d2 + n, _mm512_maskz_compress_ps(in, d));
        _mm512_storeu_si512(idx + n, _mm512_maskz_compress_epi32(in, _mm512_loadu_si512(ci + j)));
        n += std::size_t(__builtin_popcount(in));
    }
    return n + select_within_plain(dd + j, ci + j, nc - j, r2, d2 + n, idx + n);
}

// The k smallest of ns distinct keys by their ranks (how many are smaller: 8 compared a step), each put at
// its rank: ascending, without the branches of nth_element (the apartment's all_knn 0.235 -> 0.222 s).
__attribute__((target("avx512f"))) void smallest_sorted_avx512(const std::uint64_t* keys, std::size_t ns, std::size_t k, std::uint64_t* out) {
    for (std::size_t i = 0; i < ns; ++i) {
        const __m512i ki = _mm512_set1_epi64(std::int64_t(keys[i]));
        std::size_t rank = 0, j = 0;
        for (; j + 8 <= ns; j += 8) rank += std::size_t(__builtin_popcount(_mm512_cmplt_epu64_mask(_mm512_loadu_si512(keys + j), ki)));
        if (j < ns) rank += std::size_t(__builtin_popcount(_mm512_mask_cmplt_epu64_mask(__mmask8((1u << (ns - j)) - 1), _mm512_loadu_si512(keys + j), ki)));
        if (rank < k) out[rank] = keys[i];
    }
}

#pragma GCC diagnostic pop

const bool has_avx512 = __builtin_cpu_supports("avx512f") && !std::getenv("INDOORMAP_NO_AVX512");
#else
const bool has_avx512 = false;
#endif

// The four steps as the search calls them: the AVX-512 path where the processor has it, else the plain one.
void distances(const float* cx, const float* cy, const float* cz, std::size_t nc, const float* p, float* dd) {
#if defined(__x86_64__) && defined(__GNUC__)
    if (has_avx512) return distances_avx512(cx, cy, cz, nc, p, dd);
#endif
    distances_plain(cx, cy, cz, nc, p, dd);
}

void gather_within(const float* dd, std::size_t nc, float t, float g, std::uint64_t* wide, std::size_t& nw, std::uint64_t* tight, std::size_t& nt) {
#if defined(__x86_64__) && defined(__GNUC__)
    if (has_avx512) return gather_within_avx512(dd, nc, t, g, wide, nw, tight, nt);
#endif
    nw = nt = 0;
    append_within(dd, 0, nc, t, g, wide, nw, tight, nt);
}

std::size_t select_within(const float* dd, const std::uint32_t* ci, std::size_t nc, float r2, float* d2, std::uint32_t* idx) {
#if defined(__x86_64__) && defined(__GNUC__)
    if (has_avx512) return select_within_avx512(dd, ci, nc, r2, d2, idx);
#endif
    return select_within_plain(dd, ci, nc, r2, d2, idx);
}

// The k smallest of ns distinct keys, ascending, to out.
void smallest_sorted(std::uint64_t* keys, std::size_t ns, std::size_t k, std::uint64_t* out) {
#if defined(__x86_64__) && defined(__GNUC__)
    if (has_avx512 && ns <= 64) return smallest_sorted_avx512(keys, ns, k, out);
#endif
    std::nth_element(keys, keys + k - 1, keys + ns);
    std::sort(keys, keys + k);
    std::copy(keys, keys + k, out);
}

// A leaf's bounding-box centre and half diagonal.
void leaf_ball(const std::vector<std::uint32_t>& order, const std::vector<std::array<float, 3>>& pts, std::size_t first, std::size_t last, float c[3],
               float& h) {
    float lo[3] = {pts[order[first]][0], pts[order[first]][1], pts[order[first]][2]};
    float hi[3] = {lo[0], lo[1], lo[2]};
    for (std::size_t m = first; m < last; ++m)
        for (int d = 0; d < 3; ++d) {
            lo[d] = std::min(lo[d], pts[order[m]][d]);
            hi[d] = std::max(hi[d], pts[order[m]][d]);
        }
    for (int d = 0; d < 3; ++d) c[d] = 0.5f * (lo[d] + hi[d]);
    h = 0.5f * std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}
}  // namespace

void PointIndex::all_radius(float r, const RadiusVisitor& fn, Progress* progress) const {
    const Impl& m = *impl_;
    const auto& pts = m.p;
    const auto& original = m.original;
    const auto& order = m.order;
    const auto& leaves = m.leaves;
    if (pts.empty() || !(r > 0)) return;
    const float r2 = r * r;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& rg) {
        std::vector<std::pair<std::uint32_t, float>> cand;
        std::vector<float> cx, cy, cz;
        std::vector<std::uint32_t> ci, idx;
        std::vector<float> d2, dd;
        for (std::size_t l = rg.begin(); l < rg.end(); ++l) {
            const auto [first, last] = leaves[l];
            float c[3], h;
            leaf_ball(order, pts, first, last, c, h);
            // Every point within r of a leaf point lies within r + h of the leaf's centre.
            cand.clear();
            nanoflann::RadiusResultSet<float, std::uint32_t> rr((r + h) * (r + h) * 1.0001f, cand);
            m.search(rr, c, nanoflann::SearchParams(32, 0.0f, false), m.leaf_part[l]);
            const std::size_t nc = cand.size();
            cx.resize(nc), cy.resize(nc), cz.resize(nc), ci.resize(nc);
            for (std::size_t j = 0; j < nc; ++j) {
                const auto& q = pts[cand[j].first];
                cx[j] = q[0], cy[j] = q[1], cz[j] = q[2], ci[j] = original[cand[j].first];
            }
            dd.resize(nc);
            idx.resize(nc + 16);
            d2.resize(nc + 16);
            for (std::size_t i = first; i < last; ++i) {
                const float* p = pts[order[i]].data();
                distances(cx.data(), cy.data(), cz.data(), nc, p, dd.data());
                const std::size_t count = select_within(dd.data(), ci.data(), nc, r2, d2.data(), idx.data());
                fn(original[order[i]], idx.data(), d2.data(), count);
            }
            if (progress) progress->advance(last - first);
        }
    });
}

void PointIndex::all_knn(std::size_t k, const KnnVisitor& fn, Progress* progress) const {
    const Impl& m = *impl_;
    const auto& pts = m.p;
    const auto& original = m.original;
    const auto& order = m.order;
    const auto& leaves = m.leaves;
    if (pts.empty() || k == 0) return;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<std::uint32_t> idx(k), out_idx(k);
        std::vector<float> d2(k);
        std::vector<std::pair<std::uint32_t, float>> cand;
        std::vector<float> cx, cy, cz, dd;
        bool have_prev = false;       // idx holds the k neighbours of the previous point
        bool prev_from_cand = false;  // ... and prev_j their positions among the leaf's candidates
        std::vector<std::uint32_t> prev_j(k);
        std::vector<std::uint64_t> keys, near, chosen(k);
        for (std::size_t l = r.begin(); l < r.end(); ++l) {
            const auto [first, last] = leaves[l];
            float c[3], h;
            leaf_ball(order, pts, first, last, c, h);
            // Ball of the candidates: the k-th distance seen from the leaf's centre plus the leaf's half
            // diagonal (a point off centre has its neighbours further out on one side; measured: 1.6 % of the
            // points of the apartment scans then need a query of their own).
            nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
            rs.init(idx.data(), d2.data());
            m.search(rs, c, nanoflann::SearchParams(), m.leaf_part[l]);
            have_prev = rs.size() == k;
            prev_from_cand = false;
            const float ball = (rs.size() == k ? std::sqrt(d2[k - 1]) : std::numeric_limits<float>::max() / 4) + h;
            cand.clear();
            if (rs.size() == k) {
                nanoflann::RadiusResultSet<float, std::uint32_t> rr(ball * ball, cand);
                m.search(rr, c, nanoflann::SearchParams(32, 0.0f, false), m.leaf_part[l]);
            }
            const std::size_t nc = cand.size();
            cx.resize(nc), cy.resize(nc), cz.resize(nc), dd.resize(nc);
            keys.resize(nc + 16), near.resize(nc + 16);  // room for the AVX-512 path's full-vector stores
            for (std::size_t j = 0; j < nc; ++j) {
                const auto& q = pts[cand[j].first];
                cx[j] = q[0], cy[j] = q[1], cz[j] = q[2];
            }
            for (std::size_t i = first; i < last; ++i) {
                const std::uint32_t pi = order[i];
                const float* p = pts[pi].data();
                std::size_t found = 0;
                if (nc >= k) {
                    distances(cx.data(), cy.data(), cz.data(), nc, p, dd.data());
                    // The previous point's k neighbours are k points within t of this one: only candidates as
                    // close compete (~60 of ~180). The previous point's k-th distance, a little enlarged, is a
                    // tighter guess g that usually holds k too (~34 compete); both sets are gathered without
                    // branches in one pass and the k nearest of the smaller one that holds k are chosen
                    // (smallest_sorted). Selecting among those within t alone by nth_element was 1.7x faster
                    // than inserting each candidate into a sorted list; the guess g 1.2x faster again.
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
                    std::size_t nb = 0, ng = 0;
                    gather_within(dd.data(), nc, t, g, keys.data(), nb, near.data(), ng);
                    std::vector<std::uint64_t>& sel = ng >= k ? near : keys;
                    const std::size_t ns = ng >= k ? ng : nb;
                    if (ns >= k) {
                        smallest_sorted(sel.data(), ns, k, chosen.data());
                        found = k;
                        for (std::size_t j = 0; j < k; ++j) {
                            const std::uint32_t bits = std::uint32_t(chosen[j] >> 32);
                            std::memcpy(&d2[j], &bits, 4);
                            prev_j[j] = std::uint32_t(chosen[j]);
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
                    m.search(own, p, nanoflann::SearchParams(), m.leaf_part[l]);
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
