#include "indoormap/core/kdtree.hpp"

#include <nanoflann.hpp>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <array>
#include <cmath>

namespace indoormap {

namespace {
// Points are copied, packed (one cache line holds several) and sorted along a Morton curve, so that the
// points of a tree leaf sit together in memory: measured 2x faster k-NN than over the cloud's SoA arrays.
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

std::uint64_t spread(std::uint64_t v) {  // 21 bits -> every third bit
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

PointIndex::PointIndex(const PointCloud& c) : impl_(std::make_unique<Impl>()) {
    const std::size_t n = c.size();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
    if (n > 0) {
        const Bounds b = c.bounds();
        const Eigen::Vector3d lo = b.min - c.origin;
        const double ext = std::max(1e-6, b.size().maxCoeff());
        const double scale = double((1 << 21) - 1) / ext;
        tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
            const auto q = [&](float v, double l) { return std::uint64_t(std::max(0.0, (double(v) - l) * scale)); };
            keys[i] = {spread(q(c.x[i], lo.x())) | spread(q(c.y[i], lo.y())) << 1 | spread(q(c.z[i], lo.z())) << 2, std::uint32_t(i)};
        });
        tbb::parallel_sort(keys.begin(), keys.end());
    }
    impl_->packed.p.resize(n);
    impl_->original.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t i = keys[k].second;
        impl_->original[k] = i;
        impl_->packed.p[k] = {c.x[i], c.y[i], c.z[i]};
    }
    impl_->tree = std::make_unique<Tree>(3, impl_->packed, nanoflann::KDTreeSingleIndexAdaptorParams(24));
    impl_->tree->buildIndex();
}

PointIndex::~PointIndex() = default;

const std::vector<std::uint32_t>& PointIndex::spatial_order() const { return impl_->original; }

std::size_t PointIndex::knn(const float q[3], std::size_t k, std::uint32_t* indices, float* squared_distances,
                            float max_squared_distance) const {
    nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
    rs.init(indices, squared_distances);
    // The result set's last slot is its pruning radius until k points are found.
    if (k > 0 && max_squared_distance < squared_distances[k - 1]) squared_distances[k - 1] = max_squared_distance;
    impl_->tree->findNeighbors(rs, q, nanoflann::SearchParams());
    const std::size_t found = rs.size();
    for (std::size_t j = 0; j < found; ++j) indices[j] = impl_->original[indices[j]];
    return found;
}

std::size_t PointIndex::radius(const float q[3], float r, std::vector<std::pair<std::uint32_t, float>>& out) const {
    out.clear();
    nanoflann::RadiusResultSet<float, std::uint32_t> rs(r * r, out);
    impl_->tree->findNeighbors(rs, q, nanoflann::SearchParams(32, 0.0f, false));
    for (auto& e : out) e.first = impl_->original[e.first];
    return out.size();
}

}  // namespace indoormap
