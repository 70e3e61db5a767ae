// Step 2 of the wall extraction: iterative RANSAC of vertical planes, i.e. 2D lines of the thinned slice,
// seeded and deterministic. Each line found is clipped into pieces (clipping.cpp) and its inliers leave the pool.
#include "steps.hpp"

#include <Eigen/Dense>

#include <numeric>
#include <unordered_map>

namespace indoormap::walls::detail {

Line fit_line(const std::vector<V2>& pts, const std::vector<std::uint32_t>& idx) {
    V2 mean = V2::Zero();
    for (auto i : idx) mean += pts[i];
    mean /= double(idx.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (auto i : idx) {
        const V2 d = pts[i] - mean;
        cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    Line l;
    l.n = es.eigenvectors().col(0).normalized();
    l.c = l.n.dot(mean);
    return l;
}

// Neighbour cells (0.5 m) of the slice points, for sampling pairs on the same wall.
struct Extractor::PartnerGrid {
    static constexpr double cell = 0.5;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
    explicit PartnerGrid(const std::vector<V2>& pts) {
        auto key = [&](const V2& q) {
            return (std::uint64_t(std::int64_t(std::floor(q.x() / cell)) + (1 << 24)) << 32) |
                   std::uint64_t(std::int64_t(std::floor(q.y() / cell)) + (1 << 24));
        };
        for (std::uint32_t i = 0; i < pts.size(); ++i) grid[key(pts[i])].push_back(i);
    }
};

std::pair<Line, std::size_t> Extractor::hypothesise(const std::vector<std::uint32_t>& alive, const std::vector<char>& active,
                                                    const PartnerGrid& partners) {
    const double cell = PartnerGrid::cell;
    const auto& grid = partners.grid;
    // Score hypotheses on a sample of the remaining points.
    std::vector<std::uint32_t> sample;
    const std::size_t step = std::max<std::size_t>(1, alive.size() / 3000);
    for (std::size_t k = 0; k < alive.size(); k += step) sample.push_back(alive[k]);
    Line best;
    std::size_t best_score = 0;
    for (int it = 0; it < p.ransac_iterations; ++it) {
        const std::uint32_t i = alive[std::uniform_int_distribution<std::size_t>(0, alive.size() - 1)(rng)];
        // A partner from the same or a neighbouring cell.
        std::vector<std::uint32_t> cand;
        const std::int64_t cx = std::int64_t(std::floor(pts[i].x() / cell)), cy = std::int64_t(std::floor(pts[i].y() / cell));
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy) {
                auto g = grid.find((std::uint64_t(cx + dx + (1 << 24)) << 32) | std::uint64_t(cy + dy + (1 << 24)));
                if (g == grid.end()) continue;
                for (auto j : g->second)
                    if (active[j] && (pts[j] - pts[i]).norm() > 0.15) cand.push_back(j);
            }
        if (cand.empty()) continue;
        const std::uint32_t j = cand[std::uniform_int_distribution<std::size_t>(0, cand.size() - 1)(rng)];
        const V2 d = (pts[j] - pts[i]).normalized();
        Line l;
        l.n = V2(-d.y(), d.x());
        l.c = l.n.dot(pts[i]);
        std::size_t score = 0;
        for (auto k : sample) score += std::abs(l.dist(pts[k])) < p.inlier_m;
        if (score > best_score) {
            best_score = score;
            best = l;
        }
    }
    return {best, best_score};
}

std::vector<std::uint32_t> Extractor::refine(Line& best, const std::vector<std::uint32_t>& alive) const {
    // Refine on all remaining points: inliers, total least squares, inliers again.
    std::vector<std::uint32_t> in;
    for (int round = 0; round < 2; ++round) {
        in.clear();
        for (auto k : alive)
            if (std::abs(best.dist(pts[k])) < p.inlier_m) in.push_back(k);
        if (in.size() < 2) break;
        best = fit_line(pts, in);
    }
    return in;
}

std::vector<Piece> Extractor::ransac() {
    std::vector<Piece> pieces;
    const std::size_t m = pts.size();
    std::vector<char> active(m, 1);
    const PartnerGrid grid(pts);
    std::vector<std::uint32_t> alive(m);
    std::iota(alive.begin(), alive.end(), 0);
    int failures = 0;
    while (alive.size() >= p.min_inliers && pieces.size() < 2000 && failures < 200) {
        auto [best, best_score] = hypothesise(alive, active, grid);
        if (best_score == 0) break;
        const std::vector<std::uint32_t> in = refine(best, alive);
        if (in.size() < p.min_inliers) break;  // no line with enough support is left
        std::vector<char> release(m, 0);  // inliers that belong to the next facet of a bent wall
        const std::size_t before = pieces.size();
        clip(best, in, pieces, release);
        failures = pieces.size() > before ? 0 : failures + 1;
        for (auto k : in) active[k] = release[k] ? 1 : 0;
        alive.erase(std::remove_if(alive.begin(), alive.end(), [&](std::uint32_t k) { return !active[k]; }), alive.end());
    }
    return pieces;
}

}  // namespace indoormap::walls::detail
