// A storey from a 2D occupancy plan (include/indoormap/synth/plan.hpp): the truth from the images, the scene
// (walls, lintels, furniture, floor and ceiling) as boxes and slabs, scanner stations and the mobile walk.
#include "indoormap/synth/plan.hpp"

#include "indoormap/core/distance_transform.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/core/grid_flood.hpp"
#include "indoormap/core/grid_path.hpp"
#include "indoormap/core/outline.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

namespace indoormap::synth {

namespace {

constexpr int kFreeGrey = 250;  // a grey value above this is free floor

/// The plan on a grid with y up: cell (c, j) is image pixel (c, h − 1 − j).
struct PlanGrid {
    int w = 0, h = 0;
    double res = 0.05;
    std::vector<std::uint8_t> occupied;   // walls and everything not free in the plan
    std::vector<std::uint8_t> furniture;  // free in the plan, occupied in the furnished variant
    std::vector<std::int32_t> room;       // truth room (1-based), 0 = none
    std::size_t at(int c, int j) const { return std::size_t(j) * std::size_t(w) + std::size_t(c); }
    Vec2 centre(int c, int j) const { return {(c + 0.5) * res, (j + 0.5) * res}; }
};

std::vector<std::uint8_t> mask_of(const GreyImage& im, bool free_pixels) {
    std::vector<std::uint8_t> m(im.grey.size());
    for (int j = 0; j < im.height; ++j)
        for (int c = 0; c < im.width; ++c)
            m[std::size_t(j) * std::size_t(im.width) + std::size_t(c)] = (im.at(c, im.height - 1 - j) > kFreeGrey) == free_pixels;
    return m;
}

GreyImage read_same_size(const std::filesystem::path& path, const GreyImage& plan) {
    GreyImage im = read_png_grey(path);
    if (im.width != plan.width || im.height != plan.height)
        throw InputError(path.string(), fmt::format("is {} x {} pixels, the plan {} x {}", im.width, im.height, plan.width, plan.height));
    return im;
}

/// 8-connected components of the cells where `in` is set, numbered from 1 in raster order; `size` gets each
/// component's cell count (index 0 unused).
std::vector<std::int32_t> components8(const std::vector<std::uint8_t>& in, int w, int h, std::vector<std::size_t>& size) {
    std::vector<std::int32_t> lab(in.size(), 0);
    size.assign(1, 0);
    std::vector<std::size_t> stack;
    for (std::size_t s = 0; s < in.size(); ++s) {
        if (!in[s] || lab[s]) continue;
        const auto id = std::int32_t(size.size());
        size.push_back(0);
        lab[s] = id;
        stack.push_back(s);
        while (!stack.empty()) {
            const std::size_t k = stack.back();
            stack.pop_back();
            ++size.back();
            const int c = int(k % std::size_t(w)), j = int(k / std::size_t(w));
            for (int dj = -1; dj <= 1; ++dj)
                for (int dc = -1; dc <= 1; ++dc) {
                    const int cc = c + dc, jj = j + dj;
                    if (cc < 0 || jj < 0 || cc >= w || jj >= h) continue;
                    const std::size_t n = std::size_t(jj) * std::size_t(w) + std::size_t(cc);
                    if (in[n] && !lab[n]) {
                        lab[n] = id;
                        stack.push_back(n);
                    }
                }
        }
    }
    return lab;
}

/// Truth rooms: components of the truth image's free cells over the size limit, renumbered 1..n.
void label_rooms(PlanGrid& g, const std::vector<std::uint8_t>& truth_free, int min_pixels) {
    std::vector<std::size_t> size;
    const auto comp = components8(truth_free, g.w, g.h, size);
    std::vector<std::int32_t> id(size.size(), 0);
    std::int32_t next = 0;
    g.room.assign(comp.size(), 0);
    for (std::size_t k = 0; k < comp.size(); ++k) {
        const auto l = std::size_t(comp[k]);
        if (!l || size[l] < std::size_t(min_pixels) || g.occupied[k]) continue;
        if (!id[l]) id[l] = ++next;
        g.room[k] = id[l];
    }
}

/// Whether a person's centre (kept `radius` cells from every occupied cell: `clear` holds the squared distance
/// to one) passes from room `a` to room `b` over their cells and door component `l`'s alone, within the
/// component's box `box` (c0, j0, c1, j1, inclusive) widened by `margin` cells.
bool passes_between(const PlanGrid& g, const std::vector<float>& clear, const std::vector<std::int32_t>& comp, std::int32_t l, int a,
                    int b, const std::array<int, 4>& box, int margin, double radius) {
    const int c0 = std::max(0, box[0] - margin), j0 = std::max(0, box[1] - margin);
    const int c1 = std::min(g.w - 1, box[2] + margin), j1 = std::min(g.h - 1, box[3] + margin);
    const float r2 = float(radius * radius);
    auto open = [&](std::size_t k) {
        const int c = int(k % std::size_t(g.w)), j = int(k / std::size_t(g.w));
        return c >= c0 && c <= c1 && j >= j0 && j <= j1 && clear[k] >= r2 && (g.room[k] == a || g.room[k] == b || (g.room[k] == 0 && comp[k] == l));
    };
    std::vector<std::size_t> from;
    for (int j = j0; j <= j1; ++j)
        for (int c = c0; c <= c1; ++c)
            if (g.room[g.at(c, j)] == a && open(g.at(c, j))) from.push_back(g.at(c, j));
    std::vector<std::uint8_t> seen(g.room.size(), 0);
    for (const std::size_t k : flood4(g.w, g.h, from, seen, open))
        if (g.room[k] == b) return true;
    return false;
}

/// Doors: components of free plan cells outside every room that touch two or more rooms. Of the rooms a
/// component touches, the two it touches most and every other it touches at least half as much as the second
/// take part, and a door joins each pair of them between which a person (0.3 m across the shoulders' half,
/// as the navigation stage's agent) passes over the two rooms and the component alone: a gap at a
/// partition's end joins the room across to both rooms beside the partition, but one beside it reaches the
/// other only round the partition's end, through the room across; a stroke that ends on a room divider of the
/// truth joins the divider's two sides too (a door per pair, at the same place). When no pair passes (a
/// doorway narrower than a person), the two touched most. `door_of` gets each cell's first door (1-based index
/// into the result), 0 elsewhere.
std::vector<Door> find_doors(const PlanGrid& g, std::vector<std::int32_t>& door_of) {
    std::vector<std::uint8_t> gap(g.room.size());
    for (std::size_t k = 0; k < gap.size(); ++k) gap[k] = !g.occupied[k] && g.room[k] == 0;
    std::vector<std::size_t> size;
    const auto comp = components8(gap, g.w, g.h, size);
    std::vector<std::map<int, int>> touches(size.size());
    std::vector<std::vector<Vec2>> cells(size.size());
    std::vector<std::array<int, 4>> box(size.size(), {g.w, g.h, -1, -1});
    for (int j = 0; j < g.h; ++j)
        for (int c = 0; c < g.w; ++c) {
            const auto l = std::size_t(comp[g.at(c, j)]);
            if (!l) continue;
            cells[l].push_back(g.centre(c, j));
            box[l] = {std::min(box[l][0], c), std::min(box[l][1], j), std::max(box[l][2], c), std::max(box[l][3], j)};
            for (int dj = -1; dj <= 1; ++dj)
                for (int dc = -1; dc <= 1; ++dc) {
                    const int cc = c + dc, jj = j + dj;
                    if (cc >= 0 && jj >= 0 && cc < g.w && jj < g.h && g.room[g.at(cc, jj)]) ++touches[l][g.room[g.at(cc, jj)]];
                }
        }
    // Squared distance to the nearest occupied cell, in cells, for passes_between.
    std::vector<float> clear(g.occupied.size());
    for (std::size_t k = 0; k < clear.size(); ++k) clear[k] = g.occupied[k] ? 0.0f : 1e20f;
    squared_edt_2d(clear.data(), std::size_t(g.w), std::size_t(g.h));
    const double radius = 0.3 / g.res;
    const int margin = int(std::ceil(1.0 / g.res));
    std::vector<Door> doors;
    std::vector<int> door_index(size.size(), 0);
    for (std::size_t l = 1; l < size.size(); ++l) {
        if (touches[l].size() < 2) continue;
        std::vector<std::pair<int, int>> by_count;  // (−count, room): most touched first, then the lower id
        for (const auto& [r, n] : touches[l]) by_count.emplace_back(-n, r);
        std::sort(by_count.begin(), by_count.end());
        std::size_t joined = 2;
        while (joined < by_count.size() && -by_count[joined].first * 2 >= -by_count[1].first) ++joined;
        Door d;
        Vec2 mean = Vec2::Zero();
        for (const auto& p : cells[l]) mean += p;
        mean /= double(cells[l].size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (const auto& p : cells[l]) cov += (p - mean) * (p - mean).transpose();
        const Vec2 axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1);
        double lo = 1e300, hi = -1e300;
        for (const auto& p : cells[l]) {
            lo = std::min(lo, (p - mean).dot(axis));
            hi = std::max(hi, (p - mean).dot(axis));
        }
        d.centre = mean;
        d.width = hi - lo + g.res;
        door_index[l] = int(doors.size()) + 1;
        std::vector<std::pair<int, int>> pairs;
        for (std::size_t a = 0; a < joined; ++a)
            for (std::size_t b = a + 1; b < joined; ++b)
                if (joined == 2 || passes_between(g, clear, comp, std::int32_t(l), by_count[a].second, by_count[b].second, box[l], margin, radius))
                    pairs.emplace_back(by_count[a].second, by_count[b].second);
        if (pairs.empty()) pairs.emplace_back(by_count[0].second, by_count[1].second);
        for (const auto& [ra, rb] : pairs) {
            d.id = int(doors.size()) + 1;
            d.room_a = std::min(ra, rb);
            d.room_b = std::max(ra, rb);
            doors.push_back(d);
        }
    }
    door_of.assign(comp.size(), 0);
    for (std::size_t k = 0; k < comp.size(); ++k) door_of[k] = door_index[std::size_t(comp[k])];
    return doors;
}

/// Rectangles of equal labels: runs of a row, merged with identical runs of the rows above. Cells labelled
/// `skip` are left out. Each rectangle is (c0, j0, c1, j1, label), c1 and j1 exclusive.
using Rect = std::tuple<int, int, int, int, std::int32_t>;
std::vector<Rect> rectangles(const std::vector<std::int32_t>& lab, int w, int h, std::int32_t skip) {
    std::vector<Rect> out;
    std::map<std::tuple<int, int, std::int32_t>, int> open;  // (c0, c1, label) -> first row
    for (int j = 0; j <= h; ++j) {
        std::map<std::tuple<int, int, std::int32_t>, int> next;
        for (int c = 0; j < h && c < w;) {
            const std::int32_t l = lab[std::size_t(j) * std::size_t(w) + std::size_t(c)];
            int e = c + 1;
            while (e < w && lab[std::size_t(j) * std::size_t(w) + std::size_t(e)] == l) ++e;
            if (l != skip) {
                const auto key = std::make_tuple(c, e, l);
                const auto it = open.find(key);
                next[key] = it == open.end() ? j : it->second;
            }
            c = e;
        }
        for (const auto& [key, j0] : open)
            if (!next.count(key)) out.emplace_back(std::get<0>(key), j0, std::get<1>(key), j, std::get<2>(key));
        open = std::move(next);
    }
    return out;
}

Building::Solid box_solid(const PlanGrid& g, const Rect& r, double z0, double z1) {
    const auto [c0, j0, c1, j1, l] = r;
    const double x0 = c0 * g.res, y0 = j0 * g.res, x1 = c1 * g.res, y1 = j1 * g.res;
    Building::Solid s;
    const Vec2 q[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    for (int i = 0; i < 4; ++i) {
        s.corners[std::size_t(i)] = Vec3(q[i].x(), q[i].y(), z0);
        s.corners[std::size_t(i + 4)] = Vec3(q[i].x(), q[i].y(), z1);
    }
    s.label = Label::Wall;
    return s;
}

/// Walls floor to ceiling, lintels over the doors, furniture columns, and a floor and a ceiling slab per
/// rectangle of one room's cells (so that every floor and ceiling point carries its room).
void build_scene(const PlanGrid& g, const std::vector<std::int32_t>& door_of, const PlanParams& p, Building& b) {
    const double top = p.storey_height_m;
    std::vector<std::int32_t> lab(g.room.size());
    for (std::size_t k = 0; k < lab.size(); ++k) lab[k] = g.occupied[k] ? 1 : 0;
    for (const auto& r : rectangles(lab, g.w, g.h, 0)) b.solids.push_back(box_solid(g, r, 0.0, top));
    if (p.lintel_m > 0)
        for (const auto& r : rectangles(door_of, g.w, g.h, 0)) b.solids.push_back(box_solid(g, r, p.lintel_m, top));
    for (std::size_t k = 0; k < lab.size(); ++k) lab[k] = g.furniture[k] ? g.room[k] + 1 : 0;
    for (const auto& r : rectangles(lab, g.w, g.h, 0)) {
        const auto [c0, j0, c1, j1, l] = r;
        Box o;
        o.centre = Vec3((c0 + c1) * 0.5 * g.res, (j0 + j1) * 0.5 * g.res, p.furniture_height_m / 2);
        o.half = Vec3((c1 - c0) * 0.5 * g.res, (j1 - j0) * 0.5 * g.res, p.furniture_height_m / 2);
        o.label = Label::Furniture;
        o.room = l - 1;
        o.kind = "furniture";
        b.objects.push_back(o);
    }
    for (std::size_t k = 0; k < lab.size(); ++k) lab[k] = g.occupied[k] ? -1 : g.room[k];
    for (const auto& r : rectangles(lab, g.w, g.h, -1)) {
        const auto [c0, j0, c1, j1, l] = r;
        const double x0 = c0 * g.res, y0 = j0 * g.res, x1 = c1 * g.res, y1 = j1 * g.res;
        b.slabs.push_back({{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, 0.0, true, l, Label::Floor});
        b.slabs.push_back({{{x0, y0}, {x0, y1}, {x1, y1}, {x1, y0}}, top, false, l, Label::Ceiling});
    }
}

/// Room outlines from the truth raster: the largest polygon of each room (its cells touching only at a
/// corner elsewhere are left out of the outline), with its holes.
void room_outlines(const PlanGrid& g, const PlanParams& p, int rooms, Building& b) {
    const auto outlines = label_outlines(g.room, g.w, g.h, Vec2::Zero(), g.res);
    for (int id = 1; id <= rooms; ++id) {
        Room r;
        r.id = id;
        r.name = fmt::format("room {}", id);
        r.storeys = {0};
        r.z0 = 0;
        r.z1 = p.storey_height_m;
        const auto it = outlines.find(id);
        if (it != outlines.end()) {
            const Polygon* best = nullptr;
            for (const auto& poly : it->second)
                if (!best || signed_area(poly.outer) > signed_area(best->outer)) best = &poly;
            r.polygon = best->outer;
            r.holes = best->holes;
        }
        b.rooms.push_back(std::move(r));
    }
}

/// Clearance of every cell to the nearest wall or furniture [cells²].
std::vector<float> clearance2(const PlanGrid& g) {
    std::vector<float> d(g.room.size());
    for (std::size_t k = 0; k < d.size(); ++k) d[k] = (g.occupied[k] || g.furniture[k]) ? 0.0f : 1e20f;
    squared_edt_2d(d.data(), std::size_t(g.w), std::size_t(g.h));
    return d;
}

/// A station per room: its cell farthest from any obstacle (the first in raster order among equals).
std::vector<std::pair<int, int>> stations(const PlanGrid& g, const std::vector<float>& d2, int rooms) {
    std::vector<std::pair<int, int>> at(std::size_t(rooms) + 1, {-1, -1});
    std::vector<float> best(std::size_t(rooms) + 1, -1.0f);
    for (int j = 0; j < g.h; ++j)
        for (int c = 0; c < g.w; ++c) {
            const auto r = std::size_t(g.room[g.at(c, j)]);
            if (r && d2[g.at(c, j)] > best[r]) {
                best[r] = d2[g.at(c, j)];
                at[r] = {c, j};
            }
        }
    return at;
}

/// The mobile walk: depth-first from the room with the most doors through the doors (lowest room id first), to
/// each room's station and back, on cells at least 0.3 m from any obstacle where such a way exists; rooms no
/// door leads to are walked to over any free cells, or left out.
std::vector<Vec3> walk_through(const PlanGrid& g, const std::vector<float>& d2, const std::vector<std::pair<int, int>>& at,
                               const std::vector<Door>& doors, int rooms) {
    std::vector<std::uint8_t> wide(d2.size()), free(d2.size());
    const float keep = float(std::pow(0.3 / g.res, 2));
    for (std::size_t k = 0; k < d2.size(); ++k) {
        wide[k] = d2[k] >= keep;
        free[k] = d2[k] > 0;
    }
    std::vector<std::vector<int>> next(std::size_t(rooms) + 1);
    for (const auto& d : doors) {
        next[std::size_t(d.room_a)].push_back(d.room_b);
        next[std::size_t(d.room_b)].push_back(d.room_a);
    }
    for (auto& n : next) std::sort(n.begin(), n.end());
    std::vector<Vec3> walk;
    std::vector<std::uint8_t> seen(std::size_t(rooms) + 1, 0);
    auto cell_point = [&](std::pair<int, int> q) { return Vec3((q.first + 0.5) * g.res, (q.second + 0.5) * g.res, 0.0); };
    auto visit = [&](auto&& self, int r) -> void {
        seen[std::size_t(r)] = 1;
        walk.push_back(cell_point(at[std::size_t(r)]));
        for (int n : next[std::size_t(r)]) {
            if (seen[std::size_t(n)] || at[std::size_t(n)].first < 0) continue;
            std::vector<std::pair<int, int>> way;
            if (grid_shortest_path(wide, g.w, g.h, at[std::size_t(r)], at[std::size_t(n)], &way) < 0 &&
                grid_shortest_path(free, g.w, g.h, at[std::size_t(r)], at[std::size_t(n)], &way) < 0)
                continue;
            for (const auto& q : way) walk.push_back(cell_point(q));
            self(self, n);
            for (auto it = way.rbegin(); it != way.rend(); ++it) walk.push_back(cell_point(*it));
        }
    };
    // The walk starts in the room with the most doors (the lowest id among equals): a first room that no door
    // leads to would leave the walk there.
    std::vector<int> order;
    for (int r = 1; r <= rooms; ++r) order.push_back(r);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return next[std::size_t(a)].size() > next[std::size_t(b)].size(); });
    for (const int r : order) {
        if (seen[std::size_t(r)] || at[std::size_t(r)].first < 0) continue;
        if (!walk.empty()) {  // a room no door leads to: walk there over any free cells, or leave it out
            const std::pair<int, int> from{int(walk.back().x() / g.res), int(walk.back().y() / g.res)};
            std::vector<std::pair<int, int>> way;
            if (grid_shortest_path(free, g.w, g.h, from, at[std::size_t(r)], &way) < 0) continue;
            for (const auto& q : way) walk.push_back(cell_point(q));
        }
        visit(visit, r);
    }
    // A plan of one room (or of rooms no door and no free way joins): the walker steps about in the first.
    if (walk.size() == 1) {
        const auto [c0, j0] = at[std::size_t(order.front())];
        for (const auto& [dc, dj] : {std::pair{10, 0}, {-10, 0}, {0, 10}, {0, -10}}) {
            std::vector<std::pair<int, int>> way;
            if (c0 + dc < 0 || j0 + dj < 0 || c0 + dc >= g.w || j0 + dj >= g.h) continue;
            if (grid_shortest_path(free, g.w, g.h, {c0, j0}, {c0 + dc, j0 + dj}, &way) < 0) continue;
            for (const auto& q : way) walk.push_back(cell_point(q));
            break;
        }
    }
    return walk;
}

}  // namespace

std::vector<std::uint8_t> occupied_cells(const GreyImage& plan) { return mask_of(plan, false); }

Building building_from_plan(const PlanParams& p) {
    if (!(p.resolution_m > 0) || !(p.storey_height_m > 0.5) || p.lintel_m < 0 || (p.lintel_m > 0 && p.lintel_m >= p.storey_height_m) ||
        !(p.furniture_height_m > 0) || p.furniture_height_m >= p.storey_height_m)
        throw UsageError("plan: --resolution, --storey-height, --lintel and the furniture height must be positive, the lintel and "
                         "the furniture below the ceiling");
    const GreyImage plan = read_png_grey(p.plan);
    PlanGrid g;
    g.w = plan.width;
    g.h = plan.height;
    g.res = p.resolution_m;
    g.occupied = mask_of(plan, false);
    g.furniture.assign(g.occupied.size(), 0);
    if (!p.furniture.empty()) {
        const auto furnished = mask_of(read_same_size(p.furniture, plan), false);
        for (std::size_t k = 0; k < furnished.size(); ++k) g.furniture[k] = furnished[k] && !g.occupied[k];
    }
    label_rooms(g, p.truth.empty() ? mask_of(plan, true) : mask_of(read_same_size(p.truth, plan), true), p.min_room_pixels);
    const int rooms = g.room.empty() ? 0 : *std::max_element(g.room.begin(), g.room.end());
    if (rooms == 0) throw InputError((p.truth.empty() ? p.plan : p.truth).string(), "no room: no free area over 100 pixels");
    Building b;
    b.preset = "plan:" + p.plan.stem().string();
    b.storeys.push_back({0, 0.0, p.storey_height_m});
    std::vector<std::int32_t> door_of;
    b.doors = find_doors(g, door_of);
    for (auto& d : b.doors) d.height = p.lintel_m > 0 ? p.lintel_m : p.storey_height_m;
    build_scene(g, door_of, p, b);
    room_outlines(g, p, rooms, b);
    const auto d2 = clearance2(g);
    const auto at = stations(g, d2, rooms);
    for (int r = 1; r <= rooms; ++r)
        if (at[std::size_t(r)].first >= 0) b.scan_positions.push_back(Vec3((at[std::size_t(r)].first + 0.5) * g.res, (at[std::size_t(r)].second + 0.5) * g.res, 0.0));
    b.walk = walk_through(g, d2, at, b.doors, rooms);
    return b;
}

}  // namespace indoormap::synth
