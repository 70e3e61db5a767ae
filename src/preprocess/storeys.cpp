#include "indoormap/preprocess/storeys.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/core/kdtree.hpp"
#include "indoormap/preprocess/voxel_grid.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace indoormap {

namespace {

struct Peak {
    double z = 0, area = 0;
    std::size_t bin = 0;
};

// Peaks of a histogram (area per bin), each the area-weighted mean height of its bin and neighbours.
std::vector<Peak> histogram_peaks(const std::vector<double>& area, const std::vector<double>& zsum, double min_area) {
    std::vector<Peak> out;
    const std::size_t m = area.size();
    for (std::size_t i = 0; i < m; ++i) {
        const double l = i ? area[i - 1] : 0, r = i + 1 < m ? area[i + 1] : 0;
        if (!(area[i] > 0 && area[i] >= l && area[i] > r)) continue;
        double a = 0, z = 0;
        for (std::size_t j = i ? i - 1 : 0; j <= std::min(m - 1, i + 1); ++j) {
            a += area[j];
            z += zsum[j];
        }
        if (a < min_area) continue;
        out.push_back({z / a, a, i});
    }
    return out;
}

}  // namespace

std::string TooTall::files_text() const {
    std::string s;
    for (std::size_t i = 0; i < files.size() && i < 3; ++i) s += (i ? ", " : "") + files[i];
    if (files.size() > 3) s += fmt::format(" and {} more", files.size() - 3);
    return s;
}

std::string TooTall::what() const { return files.empty() ? problem : files_text() + ": " + problem; }

namespace {

// The scans that make the cloud span `limit` or more along `axis` (0 x, 1 y, 2 z), and the problem in user
// terms; std::nullopt when it spans less.
std::optional<TooTall> out_of_range(const ScanSet& scans, int axis, double limit, const char* limit_text) {
    const PointCloud& c = scans.points;
    if (c.empty()) return std::nullopt;
    const auto& v = axis == 0 ? c.x : axis == 1 ? c.y : c.z;
    const auto [lo_it, hi_it] = std::minmax_element(v.begin(), v.end());
    const double o = c.origin[axis], lo = o + *lo_it, hi = o + *hi_it;
    if (hi - lo < limit) return std::nullopt;
    // The culprits: scans with points at least half the limit from the median of the scans' medians (one
    // wrong file among many lies far from the others, whatever its point count). As the cloud spans the
    // limit or more, at least one point, and so one scan, lies that far from any value.
    struct Range {
        double lo = 0, hi = 0;
        bool any = false;
    };
    std::vector<Range> r(scans.scans.size());
    std::vector<float> z;
    std::vector<double> medians;
    for (std::size_t k = 0; k < r.size(); ++k) {
        const Scan& s = scans.scans[k];
        if (s.size() == 0 || s.end > c.size()) continue;
        z.assign(v.begin() + std::ptrdiff_t(s.begin), v.begin() + std::ptrdiff_t(s.end));
        const auto [a, b] = std::minmax_element(z.begin(), z.end());
        r[k].lo = o + *a, r[k].hi = o + *b, r[k].any = true;
        std::nth_element(z.begin(), z.begin() + std::ptrdiff_t(z.size() / 2), z.end());
        medians.push_back(o + z[z.size() / 2]);
    }
    TooTall t;
    double rest_lo = 1e300, rest_hi = -1e300, bad_lo = 1e300, bad_hi = -1e300;
    if (!medians.empty()) {
        // Of two middle values (an even number of scans), the one nearer zero: coordinates on Earth lie
        // within kilometres of sea level (and within its size of the frame's origin), so two scans apart
        // by more than the limit are told apart.
        std::sort(medians.begin(), medians.end());
        const std::size_t h = medians.size() / 2;
        double m = medians[h];
        if (medians.size() % 2 == 0 && std::abs(medians[h - 1]) < std::abs(m)) m = medians[h - 1];
        for (std::size_t k = 0; k < r.size(); ++k) {
            if (!r[k].any) continue;
            if (r[k].hi - m >= limit / 2 || m - r[k].lo >= limit / 2) {
                t.files.push_back(scans.scans[k].source);
                bad_lo = std::min(bad_lo, r[k].lo), bad_hi = std::max(bad_hi, r[k].hi);
            } else {
                rest_lo = std::min(rest_lo, r[k].lo), rest_hi = std::max(rest_hi, r[k].hi);
            }
        }
    }
    const char name = "xyz"[axis];
    const std::string span = axis == 2 ? "in height" : fmt::format("in {}", name);
    const std::string question = fmt::format("(is {} {} scale or offset right?)", t.files.size() <= 1 ? "the file's" : "each file's", name);
    if (!t.files.empty() && rest_lo <= rest_hi)
        t.problem = fmt::format("{} at {} {:.4g} .. {:.4g} m, the other scans at {:.4g} .. {:.4g} m: the points span {:.3g} m {}; {} {}",
                                t.files.size() == 1 ? "its points lie" : "their points lie", name, bad_lo, bad_hi, rest_lo, rest_hi,
                                hi - lo, span, limit_text, question);
    else
        t.problem = fmt::format("the points span {:.3g} m {} ({} {:.4g} .. {:.4g} m); {} {}", hi - lo, span, name, lo, hi, limit_text, question);
    return t;
}

}  // namespace

std::optional<TooTall> find_too_tall(const ScanSet& scans) {
    return out_of_range(scans, 2, kMaxStoreyCloudHeightM,
                        fmt::format("the storey detector needs under {:.0f} m", kMaxStoreyCloudHeightM).c_str());
}

std::optional<TooTall> find_too_wide(const ScanSet& scans) {
    for (int axis = 0; axis < 2; ++axis)
        if (auto t = out_of_range(scans, axis, kMaxCloudWidthM, "no building is that wide")) return t;
    return std::nullopt;
}

void check_cloud_extent(const ScanSet& scans) {
    auto t = find_too_tall(scans);
    if (!t) t = find_too_wide(scans);
    if (t) throw InputError(t->files_text(), t->problem);
}

namespace {

// The 0.5 m column of element i (both the blind orientation and the table-top test work on such columns).
std::uint64_t column_key(const PointCloud& c, std::size_t i) {
    return (std::uint64_t(std::int64_t(std::floor(c.x[i] / 0.5)) + (1 << 20)) << 22) ^
           std::uint64_t(std::int64_t(std::floor(c.y[i] / 0.5)) + (1 << 20));
}

// Without sensor positions, orientation is inferred column by column: from the bottom, the lowest horizontal
// surface (facing 0) is a floor, the first one at least min_ceiling_height above it a ceiling (what lies
// between is furniture), a surface less than 1.2 m above a ceiling the next floor, and so on.
void infer_facing_by_column(const PointCloud& c, std::vector<int>& facing, double min_ceiling_height_m) {
    const std::size_t n = c.size();
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cols;
    for (std::size_t i = 0; i < n; ++i)
        if (facing[i] == 0) cols[column_key(c, i)].push_back(std::uint32_t(i));
    for (auto& [key, v] : cols) {
        std::sort(v.begin(), v.end(), [&](std::uint32_t a, std::uint32_t b) { return c.z[a] < c.z[b]; });
        enum { Floor, Between, Slab } state = Floor;
        double floor = 0, ceiling = 0;
        for (std::uint32_t i : v) {
            const double z = c.z[i];
            if (state == Floor) {
                floor = z;
                facing[i] = 1;
                state = Between;
            } else if (state == Between) {
                if (z - floor < 0.15) facing[i] = 1;                        // the same floor
                else if (z - floor < min_ceiling_height_m) facing[i] = 1;  // furniture tops
                else {
                    ceiling = z;
                    facing[i] = -1;
                    state = Slab;
                }
            } else {
                if (z - ceiling < 0.15) facing[i] = -1;  // the same ceiling
                else if (z - ceiling < 1.2) {
                    floor = z;
                    facing[i] = 1;
                    state = Between;
                } else {
                    facing[i] = -1;  // a higher ceiling (a double-height space)
                    ceiling = z;
                }
            }
        }
    }
}

}  // namespace

std::vector<StoreyInfo> detect_storeys(const ScanSet& scans, const StoreyParams& p, Context& ctx) {
    if (!(p.analysis_voxel_m > 0) || !(p.bin_m > 0)) throw UsageError("storeys: voxel and bin must be positive");
    check_cloud_extent(scans);
    auto timer = ctx.timer("storeys");
    const PointCloud& full = scans.points;
    if (full.size() < 100) return {};
    // Each voxel keeps its first point's scan and time, so the sensor position it implies is a real one
    // (an averaged time may fall on another storey of the walk).
    const PointCloud c = voxel_downsample(full, {p.analysis_voxel_m, false}, ctx);
    const std::size_t n = c.size();
    const PointIndex index(c);
    const double cos_h = std::cos(p.horizontal_deg * M_PI / 180.0);
    // facing: +1 up (seen from above), -1 down, 0 unknown orientation, 2 not horizontal.
    std::vector<int> facing(n, 2);
    const double cell_area = p.analysis_voxel_m * p.analysis_voxel_m;
    index.all_knn(12, [&](std::size_t i, const std::uint32_t* idx, const float*, std::size_t k) {
        if (k < 6) return;
        if (std::abs(local_shape(c, idx, k).axes.col(0).z()) < cos_h) return;
        facing[i] = 0;
        std::optional<Eigen::Vector3d> s;
        if (c.has_scan_id() && c.scan_id[i] < scans.scans.size() && scans.scans[c.scan_id[i]].viewpoint)
            s = scans.scans[c.scan_id[i]].viewpoint->position;
        else if (!scans.trajectory.empty() && c.has_time())
            s = scans.trajectory.position_at(c.time[i]);
        if (s) facing[i] = s->z() > c.origin.z() + c.z[i] ? 1 : -1;
    });
    bool any_oriented = false;
    for (std::size_t i = 0; i < n && !any_oriented; ++i) any_oriented = facing[i] == 1 || facing[i] == -1;
    if (!any_oriented) infer_facing_by_column(c, facing, p.min_ceiling_height_m);
    float zlo = *std::min_element(c.z.begin(), c.z.end()), zhi = *std::max_element(c.z.begin(), c.z.end());
    const std::size_t bins = std::size_t((zhi - zlo) / p.bin_m) + 2;
    std::vector<double> up(bins, 0), up_z(bins, 0), down(bins, 0), down_z(bins, 0);
    for (std::size_t i = 0; i < n; ++i) {
        if (facing[i] == 2) continue;
        const std::size_t b = std::size_t((c.z[i] - zlo) / p.bin_m);
        const double z = c.origin.z() + c.z[i];
        if (facing[i] == 1) {
            up[b] += cell_area;
            up_z[b] += cell_area * z;
        } else if (facing[i] == -1) {
            down[b] += cell_area;
            down_z[b] += cell_area * z;
        }
    }
    // Table tops: up-facing elements with another up-facing element 0.3-1.8 m below in their 0.5 m column.
    std::unordered_map<std::uint64_t, std::vector<float>> columns;
    for (std::size_t i = 0; i < n; ++i)
        if (facing[i] == 1) columns[column_key(c, i)].push_back(c.z[i]);
    std::vector<double> raised(bins, 0);
    for (std::size_t i = 0; i < n; ++i) {
        if (facing[i] != 1) continue;
        const auto& v = columns[column_key(c, i)];
        const bool above_other = std::any_of(v.begin(), v.end(), [&](float z) { return c.z[i] - z > 0.3f && c.z[i] - z < 1.8f; });
        if (above_other) raised[std::size_t((c.z[i] - zlo) / p.bin_m)] += cell_area;
    }
    std::vector<Peak> floor_peaks, ceiling_peaks;
    for (const auto& pk : histogram_peaks(up, up_z, p.min_floor_area_m2)) {
        double a = 0, rz = 0;
        for (std::size_t j = pk.bin ? pk.bin - 1 : 0; j <= std::min(bins - 1, pk.bin + 1); ++j) {
            a += up[j];
            rz += raised[j];
        }
        if (rz < 0.3 * a) floor_peaks.push_back(pk);
    }
    ceiling_peaks = histogram_peaks(down, down_z, 1.0);
    std::sort(floor_peaks.begin(), floor_peaks.end(), [](const Peak& a, const Peak& b) { return a.z < b.z; });
    // Merge split levels; drop floors that would be tiny compared with the largest.
    double largest = 0;
    for (const auto& f : floor_peaks) largest = std::max(largest, f.area);
    std::vector<StoreyInfo> out;
    for (const auto& f : floor_peaks) {
        if (f.area < 0.05 * largest) continue;
        if (!out.empty() && f.z - out.back().floors.back() < p.split_level_m) {
            auto& s = out.back();
            s.floors.push_back(f.z);
            if (f.area > s.floor_area_m2) s.floor_z = f.z;
            s.floor_area_m2 += f.area;
            continue;
        }
        // Two floors closer than a storey's height: the larger is the storey's. Seen blind (no sensor
        // positions), a column whose floor went unseen starts from its ceiling, taken for a floor.
        while (!out.empty() && f.z - out.back().floor_z < p.min_ceiling_height_m && f.area > out.back().floor_area_m2) out.pop_back();
        if (!out.empty() && f.z - out.back().floor_z < p.min_ceiling_height_m) continue;
        StoreyInfo s;
        s.floor_z = f.z;
        s.floors = {f.z};
        s.floor_area_m2 = f.area;
        out.push_back(s);
    }
    for (std::size_t k = 0; k < out.size(); ++k) {
        auto& s = out[k];
        s.index = int(k);
        const double next = k + 1 < out.size() ? out[k + 1].floor_z : 1e300;
        double best_area = 0;
        for (const auto& cpk : ceiling_peaks) {
            if (cpk.z < s.floor_z + p.min_ceiling_height_m || cpk.z >= next) continue;
            s.ceilings.push_back(cpk.z);
            if (cpk.area > best_area) {
                best_area = cpk.area;
                s.ceiling_z = cpk.z;
            }
        }
        if (s.ceilings.empty()) s.ceiling_z = std::min(next - 0.3, double(c.origin.z() + zhi));
        s.z_min = k == 0 ? std::min(s.floor_z - 0.3, double(c.origin.z() + zlo)) : s.floor_z - 0.3;
        s.z_max = k + 1 < out.size() ? out[k + 1].floor_z - 0.3 : double(c.origin.z() + zhi) + 0.01;
    }
    return out;
}

int storey_of(const std::vector<StoreyInfo>& storeys, double z) {
    for (const auto& s : storeys)
        if (z >= s.z_min && z < s.z_max) return s.index;
    if (storeys.empty()) return -1;
    return z < storeys.front().z_min ? 0 : storeys.back().index;
}

nlohmann::json storeys_to_json(const std::vector<StoreyInfo>& storeys) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& s : storeys)
        a.push_back({{"index", s.index},
                     {"floor_z", s.floor_z},
                     {"ceiling_z", s.ceiling_z},
                     {"floors", s.floors},
                     {"ceilings", s.ceilings},
                     {"floor_area_m2", s.floor_area_m2},
                     {"z_min", s.z_min},
                     {"z_max", s.z_max}});
    return {{"storeys", a}};
}

}  // namespace indoormap
