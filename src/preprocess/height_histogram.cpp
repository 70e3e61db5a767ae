#include "indoormap/preprocess/height_histogram.hpp"

#include "indoormap/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace indoormap {

std::vector<HeightPeak> height_peaks(const PointCloud& cloud, const HeightHistogramParams& params) {
    if (!(params.bin_m > 0)) throw UsageError("height histogram: bin must be positive");
    std::vector<HeightPeak> peaks;
    if (cloud.empty()) return peaks;
    const auto [lo_it, hi_it] = std::minmax_element(cloud.z.begin(), cloud.z.end());
    const double lo = *lo_it, hi = *hi_it;
    const std::size_t bins = std::size_t(std::floor((hi - lo) / params.bin_m)) + 1;
    if (bins > 10'000'000) throw UsageError("height histogram: the cloud is too tall for this bin size");
    std::vector<std::size_t> h(bins, 0);
    std::vector<double> zsum(bins, 0.0);
    for (float z : cloud.z) {
        const std::size_t b = std::min(bins - 1, std::size_t((double(z) - lo) / params.bin_m));
        ++h[b];
        zsum[b] += double(z);
    }
    // Light smoothing so that a surface split across two bins still reads as one peak.
    std::vector<double> s(bins);
    for (std::size_t i = 0; i < bins; ++i)
        s[i] = 0.5 * double(h[i]) + 0.25 * double(i ? h[i - 1] : 0) + 0.25 * double(i + 1 < bins ? h[i + 1] : 0);
    const double top = *std::max_element(s.begin(), s.end());
    std::vector<std::size_t> cand;
    for (std::size_t i = 0; i < bins; ++i) {
        const double l = i ? s[i - 1] : -1.0, r = i + 1 < bins ? s[i + 1] : -1.0;
        if (s[i] >= params.min_peak_ratio * top && s[i] >= l && s[i] > r) cand.push_back(i);
    }
    std::sort(cand.begin(), cand.end(), [&](auto a, auto b) { return s[a] != s[b] ? s[a] > s[b] : a < b; });
    std::vector<std::size_t> kept;
    for (auto c : cand) {
        bool near = false;
        for (auto k : kept) near = near || std::abs(double(c) - double(k)) * params.bin_m < params.min_separation_m;
        if (!near) kept.push_back(c);
    }
    std::sort(kept.begin(), kept.end());
    for (auto k : kept) {
        // The peak's height is the mean of the points in its bin and both neighbours, finer than a bin.
        std::size_t c = 0;
        double zs = 0.0;
        for (std::size_t j = k ? k - 1 : 0; j <= std::min(bins - 1, k + 1); ++j) {
            c += h[j];
            zs += zsum[j];
        }
        peaks.push_back({cloud.origin.z() + zs / double(c), c, double(c) / double(cloud.size())});
    }
    return peaks;
}

std::vector<StoreyGuess> guess_storeys(const std::vector<HeightPeak>& peaks, double min_storey_height_m) {
    std::vector<StoreyGuess> out;
    if (peaks.size() < 2) return out;
    if (peaks.back().z - peaks.front().z < min_storey_height_m) return out;
    out.push_back({peaks.front().z, peaks.back().z});
    return out;
}

}  // namespace indoormap
