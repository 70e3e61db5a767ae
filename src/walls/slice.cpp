// Step 1 of the wall extraction: the slice 1.7-2.3 m above the storey floor and the bands the later steps
// look at (openings, the slice's top and bottom, 1.0-1.6 m, above it), and where the floor is seen.
#include "steps.hpp"

#include <unordered_map>

namespace indoormap::walls::detail {

PointCloud slice_storey(const PointCloud& cloud, const StoreyInfo& st, const WallParams& p, Slice& slice) {
    // Slice, thinned to one point (the centroid) per 5 cm cube so that dense patches near a scanner do not
    // dominate; a wall's support is then its seen area, whatever the density.
    std::unordered_map<std::uint64_t, std::pair<V3, int>> thin;
    std::vector<std::uint64_t> order;
    std::vector<bool> keep(cloud.size(), false);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const double z = cloud.origin.z() + cloud.z[i];
        if (z < st.z_min || z >= st.z_max) continue;
        const double h = z - st.floor_z;
        const V3 q(cloud.x[i], cloud.y[i], h);
        if (h >= p.slice_from_m && h <= p.slice_to_m) {
            keep[i] = true;
            if (h >= p.slice_to_m - 0.1) slice.top.push_back(q);
            if (h <= p.slice_from_m + 0.1) slice.bottom.push_back(q);
            const std::uint64_t k = (std::uint64_t(std::int64_t(std::floor(q.x() / 0.05)) + (1 << 23)) << 40) |
                                    (std::uint64_t(std::int64_t(std::floor(q.y() / 0.05)) + (1 << 23)) << 16) |
                                    std::uint64_t(std::int64_t(std::floor(h / 0.05)) + (1 << 15));
            auto [it, fresh] = thin.try_emplace(k, V3::Zero(), 0);
            if (fresh) order.push_back(k);
            it->second.first += q;
            ++it->second.second;
        } else if (h >= p.opening_band_from_m && h <= p.opening_band_to_m) {
            slice.low.push_back(q);
        } else if (std::any_of(st.floors.begin(), st.floors.end(), [&](double f) { return std::abs(z - f) < 0.1; }) ||
                   std::abs(h) < 0.1) {
            slice.floor_cells.insert(Slice::floor_cell(q.head<2>()));
        } else if (h >= 1.0 && h <= 1.6) {
            slice.mid.push_back(q);
        } else if (h > p.slice_to_m && h <= p.slice_to_m + 0.6) {
            slice.above.push_back(q);
        }
    }
    for (auto k : order) {
        const V3 c = thin[k].first / double(thin[k].second);
        slice.pts.push_back(c.head<2>());
        slice.hs.push_back(c.z());
    }
    PointCloud kept = cloud;
    kept.filter(keep);
    return kept;
}

void floor_under_stations(const std::vector<Eigen::Vector3d>& stations, const StoreyInfo& st, const Eigen::Vector3d& origin,
                          Slice& slice) {
    // A sensor stands on floor: under each station of this storey 0.2-2.5 m above its floor, the disc a
    // scanner's blind cone hides (30° about the vertical, 0.2-1.0 m) is floor. A static scan set up in a
    // corridor in line with the partitions on both sides left the corridor's floor unseen there, and the
    // two partitions were one wall across it.
    for (const auto& s : stations) {
        const double h = s.z() - st.floor_z;
        if (s.z() < st.z_min || s.z() >= st.z_max || h < 0.2 || h > 2.5) continue;
        const double r = std::clamp(h * std::tan(30 * M_PI / 180), 0.2, 1.0);
        const V2 c = (s - origin).head<2>();
        for (double dy = -r; dy <= r + 1e-9; dy += 0.05)
            for (double dx = -r; dx <= r + 1e-9; dx += 0.05)
                if (dx * dx + dy * dy <= r * r) slice.floor_cells.insert(Slice::floor_cell(c + V2(dx, dy)));
    }
}

}  // namespace indoormap::walls::detail
