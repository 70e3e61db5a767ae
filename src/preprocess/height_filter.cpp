#include "indoormap/preprocess/height_filter.hpp"

namespace indoormap {

std::vector<bool> storey_band_mask(const PointCloud& c, const std::vector<StoreyInfo>& storeys, double from_m, double to_m) {
    std::vector<bool> keep(c.size(), false);
    if (storeys.empty()) return keep;
    for (std::size_t i = 0; i < c.size(); ++i) {
        const double z = c.origin.z() + c.z[i];
        const auto& s = storeys[std::size_t(storey_of(storeys, z))];
        keep[i] = z >= s.floor_z + from_m && z <= s.floor_z + to_m;
    }
    return keep;
}

std::vector<bool> floor_ceiling_mask(const PointCloud& c, const std::vector<StoreyInfo>& storeys, const FloorCeilingParams& p) {
    std::vector<bool> keep(c.size(), true);
    if (storeys.empty()) return keep;
    for (std::size_t i = 0; i < c.size(); ++i) {
        const double z = c.origin.z() + c.z[i];
        const auto& s = storeys[std::size_t(storey_of(storeys, z))];
        bool k = true;
        for (double f : s.floors) k = k && !(z < f + p.floor_margin_m && z > f - 0.3);
        for (double ce : s.ceilings) k = k && !(z > ce - p.ceiling_margin_m && z < ce + 0.3);
        if (!s.ceilings.empty() && z > s.ceilings.back() - p.ceiling_margin_m) k = false;
        if (z < s.floors.front() + p.floor_margin_m) k = false;
        keep[i] = k;
    }
    return keep;
}

}  // namespace indoormap
