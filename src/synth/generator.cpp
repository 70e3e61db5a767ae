// Building generator. Each storey's plan is a partition of the footprint into convex cells (binary space
// partition; strips for offices); walls are the cell edges, split at every junction into pieces whose two
// sides each face one room; rooms are the cells shrunk by half the thickness of their walls.
#include "geometry2d.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/core/geometry2d.hpp"
#include "indoormap/synth/building.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

namespace indoormap::synth {

using namespace detail;

const char* to_string(Label l) {
    switch (l) {
        case Label::Unknown: return "unknown";
        case Label::Floor: return "floor";
        case Label::Ceiling: return "ceiling";
        case Label::Wall: return "wall";
        case Label::Door: return "door";
        case Label::WindowFrame: return "window_frame";
        case Label::Furniture: return "furniture";
        case Label::Clutter: return "clutter";
        case Label::Pedestrian: return "pedestrian";
        case Label::Stair: return "stair";
        case Label::Lamp: return "lamp";
    }
    return "unknown";
}

const std::vector<std::string>& preset_names() {
    static const std::vector<std::string> names{"apartment", "office", "house", "hall", "nonmanhattan", "large"};
    return names;
}

double Room::area() const {
    double a = std::abs(polygon_area(polygon));
    for (const auto& h : holes) a -= std::abs(polygon_area(h));
    return a;
}

const Room* Building::room(int id) const {
    for (const auto& r : rooms)
        if (r.id == id) return &r;
    return nullptr;
}

int Building::room_at(const Vec3& p) const {
    int best = 0;
    for (const auto& r : rooms) {
        if (p.z() < r.z0 - 0.05 || p.z() > r.z1 + 0.05) continue;
        if (!point_in_ring(r.polygon, p.head<2>())) continue;
        bool in_hole = false;
        for (const auto& h : r.holes) in_hole = in_hole || point_in_ring(h, p.head<2>());
        if (in_hole) continue;
        if (best == 0 || r.parent == best) best = r.id;
    }
    return best;
}

namespace {

struct Rng {
    std::mt19937_64 g;
    explicit Rng(std::uint64_t seed) : g(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
    double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
    int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g); }
    bool chance(double p) { return uniform(0, 1) < p; }
};

struct Cell {
    Polygon2 poly;             // centre-line outline, CCW
    int room = 0;              // room id
    std::string kind = "room";
    double ceiling = 2.7;      // above the storey floor
    bool open_below = false;   // continues the room of the storey below (no floor slab)
    bool open_above = false;   // continues into the storey above (no ceiling slab)
    bool stair = false;
    Vec2 stair_origin, stair_u, stair_v;  // stair well frame: near-landing edge at v = 0
};

struct Plan {
    std::vector<Cell> cells;
    double floor_z = 0;
    double next_floor_z = -1;  // < 0 for the top storey
    int tilted_line_hint = -1; // index of the footprint edge to tilt (nonmanhattan)
};

// Repeatedly split the largest splittable cell until `count` cells exist.
std::vector<Polygon2> partition(const Polygon2& footprint, int count, Rng& rng, bool manhattan, double min_w) {
    std::vector<Polygon2> cells{footprint};
    std::vector<bool> stuck{false};
    while (int(cells.size()) < count) {
        int best = -1;
        for (int i = 0; i < int(cells.size()); ++i)
            if (!stuck[std::size_t(i)] && (best < 0 || polygon_area(cells[std::size_t(i)]) > polygon_area(cells[std::size_t(best)]))) best = i;
        if (best < 0) break;
        const Polygon2 c = cells[std::size_t(best)];
        bool done = false;
        for (int attempt = 0; attempt < 40 && !done; ++attempt) {
            // Cut across the cell's longer extent.
            double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
            for (const auto& q : c) {
                lo_x = std::min(lo_x, q.x());
                hi_x = std::max(hi_x, q.x());
                lo_y = std::min(lo_y, q.y());
                hi_y = std::max(hi_y, q.y());
            }
            const bool along_x = (hi_x - lo_x) >= (hi_y - lo_y);
            Vec2 n = along_x ? Vec2(1, 0) : Vec2(0, 1);
            if (!manhattan) {
                const double a = rng.uniform(-0.6, 0.6);
                n = Vec2(std::cos(a) * n.x() - std::sin(a) * n.y(), std::sin(a) * n.x() + std::cos(a) * n.y());
            }
            const double f = rng.uniform(0.35, 0.65);
            Vec2 p(lo_x + f * (hi_x - lo_x), lo_y + f * (hi_y - lo_y));
            if (manhattan) p = (p / 0.05).array().round().matrix() * 0.05;
            auto [a, b] = split_convex(c, p, n);
            if (a.size() < 3 || b.size() < 3) continue;
            if (min_width(a) < min_w || min_width(b) < min_w) continue;
            if (polygon_area(a) < 6.0 || polygon_area(b) < 6.0) continue;
            cells[std::size_t(best)] = a;
            cells.push_back(b);
            stuck.push_back(false);
            done = true;
        }
        if (!done) stuck[std::size_t(best)] = true;
    }
    return cells;
}

// Strip of rooms along x in [x0, x1] × [y0, y1], with room widths around `w`.
std::vector<Polygon2> strip(double x0, double x1, double y0, double y1, int count) {
    std::vector<Polygon2> out;
    const double w = (x1 - x0) / count;
    for (int i = 0; i < count; ++i) out.push_back(rect(x0 + i * w, y0, x0 + (i + 1) * w, y1));
    return out;
}

// ------------------------------------------------------------------------------------------------------
// Plans per preset (plan frame, metres). Room ids are assigned by the caller.

struct Preset {
    std::vector<Plan> storeys;
    std::vector<std::pair<int, int>> nested;  // (inner room, parent room)
    int entrance_room = 0;
    int tilt_wall_room = 0;  // nonmanhattan: one exterior wall of this room leans inwards
};

int g_next_room = 1;

Cell make_cell(const Polygon2& p, const std::string& kind, double ceiling) {
    Cell c;
    c.poly = p;
    c.room = g_next_room++;
    c.kind = kind;
    c.ceiling = ceiling;
    return c;
}

// The cell of a room that spans storeys (stair well, double-height space) on storey k: the first storey
// creates the room, later storeys reuse its id and have no floor slab there; `up`: it continues above.
void span_storeys(Cell& c, int& room, int k, bool up) {
    if (k == 0) room = c.room;
    else {
        --g_next_room;  // the id make_cell took is given back
        c.room = room;
        c.open_below = true;
    }
    c.open_above = up;
}

Plan single_storey(std::vector<Cell> cells) {
    Plan p;
    p.cells = std::move(cells);
    return p;
}

Preset preset_apartment(Rng& rng) {
    const double L = rng.uniform(11, 14), W = rng.uniform(8, 10);
    const int n = rng.integer(4, 6);
    std::vector<Cell> cells;
    for (const auto& poly : partition(rect(0, 0, L, W), n, rng, true, 2.4))
        cells.push_back(make_cell(poly, "room", rng.uniform(2.5, 3.2)));
    Preset pr;
    pr.storeys.push_back(single_storey(cells));
    pr.entrance_room = cells.front().room;
    return pr;
}

std::vector<Cell> office_floor(Rng& rng, double L, double W, double corridor, int n_rooms, double ceil_lo,
                               double ceil_hi, double stair_bay) {
    const double y0 = (W - corridor) / 2, y1 = y0 + corridor;
    std::vector<Cell> cells;
    const double x_end = L - stair_bay;
    cells.push_back(make_cell(rect(0, y0, x_end, y1), "corridor", std::min(ceil_hi, 2.6)));
    const int south = n_rooms / 2, north = n_rooms - south;
    for (const auto& p : strip(0, x_end, 0, y0, south)) cells.push_back(make_cell(p, "room", rng.uniform(ceil_lo, ceil_hi)));
    for (const auto& p : strip(0, x_end, y1, W, north)) cells.push_back(make_cell(p, "room", rng.uniform(ceil_lo, ceil_hi)));
    return cells;
}

Preset preset_office(Rng& rng) {
    const int n = rng.integer(8, 15);
    const double W = rng.uniform(13, 16), corridor = rng.uniform(1.8, 2.2);
    const double L = std::ceil(n / 2.0) * rng.uniform(3.6, 4.6);
    Preset pr;
    pr.storeys.push_back(single_storey(office_floor(rng, L, W, corridor, n, 2.6, 3.4, 0)));
    pr.entrance_room = pr.storeys[0].cells[0].room;
    return pr;
}

Preset preset_hall(Rng& rng) {
    const double L = rng.uniform(18, 22), W = rng.uniform(13, 15);
    const double side = rng.uniform(4, 5);
    std::vector<Cell> cells;
    Cell hall = make_cell(rect(side, 0, L, W), "hall", rng.uniform(3.2, 3.5));
    cells.push_back(hall);
    for (const auto& p : strip(0, W, 0, side, 2)) {  // two side rooms along x = 0 (built along y, then mapped)
        Polygon2 q;
        for (const auto& v : p) q.push_back(Vec2(v.y(), v.x()));
        std::reverse(q.begin(), q.end());
        cells.push_back(make_cell(q, "room", rng.uniform(2.6, 3.0)));
    }
    // A room inside the hall: free-standing walls, lower ceiling.
    const double iw = rng.uniform(4.5, 5.5), id = rng.uniform(3.5, 4.5);
    const double cx = side + (L - side) / 2 + rng.uniform(-1, 1), cy = W / 2 + rng.uniform(-1, 1);
    Cell inner = make_cell(rect(cx - iw / 2, cy - id / 2, cx + iw / 2, cy + id / 2), "room", rng.uniform(2.4, 2.6));
    cells.push_back(inner);
    Preset pr;
    pr.storeys.push_back(single_storey(cells));
    pr.nested.push_back({inner.room, hall.room});
    pr.entrance_room = hall.room;
    return pr;
}

Preset preset_nonmanhattan(Rng& rng) {
    const double L = rng.uniform(13, 16), W = rng.uniform(10, 12);
    const double c1 = rng.uniform(2.5, 3.5), c2 = rng.uniform(2, 3);
    // A hexagon (two corners cut at non-right angles) with an outward arc in place of the top edge.
    Polygon2 fp{{c1, 0}, {L, 0}, {L, W - c2}, {L - c2 * 1.3, W}};
    const Vec2 a(L - c2 * 1.3, W), b(0, W);
    const double sag = rng.uniform(0.8, 1.3), chord = (b - a).norm();
    const double radius = (chord * chord / 4 + sag * sag) / (2 * sag);
    const Vec2 mid = (a + b) / 2, out = perp((b - a).normalized()) * -1.0;  // outward = +y
    const Vec2 centre = mid - out * (radius - sag);
    const double ta = std::atan2(a.y() - centre.y(), a.x() - centre.x());
    const double tb = std::atan2(b.y() - centre.y(), b.x() - centre.x());
    const int chords = 10;
    for (int i = 1; i < chords; ++i) {
        const double t = ta + (tb - ta) * i / chords;
        fp.push_back(centre + radius * Vec2(std::cos(t), std::sin(t)));
    }
    fp.push_back(b);
    fp.push_back({0, c1 * 0.8});
    std::vector<Cell> cells;
    for (const auto& poly : partition(fp, 5, rng, false, 2.6)) cells.push_back(make_cell(poly, "room", rng.uniform(2.6, 3.2)));
    Preset pr;
    pr.storeys.push_back(single_storey(cells));
    pr.entrance_room = cells.front().room;
    // The wall on the footprint's bottom edge (y = 0) leans inwards.
    for (const auto& c : cells)
        for (std::size_t i = 0; i < c.poly.size(); ++i) {
            const Vec2 &p = c.poly[i], &q = c.poly[(i + 1) % c.poly.size()];
            if (std::abs(p.y()) < 1e-9 && std::abs(q.y()) < 1e-9 && pr.tilt_wall_room == 0) pr.tilt_wall_room = c.room;
        }
    return pr;
}

// A U-shaped stair well: near landing (storey floors, doors), two half flights, far landing.
Cell stair_cell(double x0, double y0, double w, double l, double ceiling) {
    Cell c = make_cell(rect(x0, y0, x0 + w, y0 + l), "stair", ceiling);
    c.stair = true;
    c.stair_origin = Vec2(x0, y0);
    c.stair_u = Vec2(1, 0);
    c.stair_v = Vec2(0, 1);
    return c;
}

constexpr double kPitch = 3.3;    // storey to storey [m]
constexpr double kSlab = 0.3;     // floor slab thickness [m]
constexpr double kLanding = 1.5;  // depth of a stair well's landings [m]

Preset preset_house(Rng& rng) {
    const double L = rng.uniform(11, 13), W = rng.uniform(9, 10);
    const double sw = 2.7, sl = 5.4;  // stair well
    const double dh_w = rng.uniform(4.5, 5.5), dh_d = rng.uniform(4, 4.5);
    Preset pr;
    int stair_room = 0, dh_room = 0;
    for (int k = 0; k < 3; ++k) {
        Plan plan;
        plan.floor_z = k * kPitch;
        plan.next_floor_z = k < 2 ? (k + 1) * kPitch : -1;
        Cell st = stair_cell(0, 0, sw, sl, kPitch - kSlab);
        span_storeys(st, stair_room, k, k < 2);
        plan.cells.push_back(st);
        plan.cells.push_back(make_cell(rect(0, sl, sw, W), "room", rng.uniform(2.5, 2.9)));
        // The rest: x in [sw, L]. Storeys 0 and 1 share a double-height space at the far corner.
        Polygon2 rest = rect(sw, 0, L, W);
        if (k <= 1) {
            Cell dh = make_cell(rect(L - dh_w, W - dh_d, L, W), "room", k == 0 ? kPitch + 2.8 : 2.8);
            span_storeys(dh, dh_room, k, k == 0);
            plan.cells.push_back(dh);
            plan.cells.push_back(make_cell(rect(L - dh_w, 0, L, W - dh_d), "room", rng.uniform(2.5, 2.9)));
            rest = rect(sw, 0, L - dh_w, W);
        }
        for (const auto& p : partition(rest, 2, rng, true, 2.6)) plan.cells.push_back(make_cell(p, "room", rng.uniform(2.5, 2.9)));
        pr.storeys.push_back(plan);
    }
    pr.entrance_room = pr.storeys[0].cells[1].room;
    return pr;
}

Preset preset_large(Rng& rng) {
    const int n = 14;
    const double W = 15, corridor = 2.2, bay = 5.6;
    const double L = std::ceil(n / 2.0) * 4.2 + bay;
    Preset pr;
    int stair_room = 0;
    for (int k = 0; k < 3; ++k) {
        Plan plan;
        plan.floor_z = k * kPitch;
        plan.next_floor_z = k < 2 ? (k + 1) * kPitch : -1;
        std::vector<Cell> cells = office_floor(rng, L, W, corridor, n, 2.6, 3.0, bay);
        // East bay: the stair well on the corridor's axis, a room on each side.
        const double y0 = (W - corridor) / 2, sx = L - bay, swd = 2.8;
        const double sy0 = y0 + corridor / 2 - swd / 2;
        Cell st = stair_cell(sx, sy0, bay, swd, kPitch - kSlab);
        // The well runs along x here: near landing at x = sx (facing the corridor).
        st.stair_origin = Vec2(sx, sy0 + swd);
        st.stair_u = Vec2(0, -1);
        st.stair_v = Vec2(1, 0);
        span_storeys(st, stair_room, k, k < 2);
        cells.push_back(st);
        cells.push_back(make_cell(rect(sx, 0, L, sy0), "room", rng.uniform(2.6, 3.0)));
        cells.push_back(make_cell(rect(sx, sy0 + swd, L, W), "room", rng.uniform(2.6, 3.0)));
        plan.cells = cells;
        pr.storeys.push_back(plan);
    }
    pr.entrance_room = pr.storeys[0].cells[0].room;
    return pr;
}

// ------------------------------------------------------------------------------------------------------
// Walls from cells.

struct Piece {
    Vec2 a, b;          // along the line direction
    int line = 0;       // supporting line index
    int room_pos = 0;   // room on the left (+n) side, 0 = outside
    int room_neg = 0;   // room on the right side
    int cell_pos = -1, cell_neg = -1;
    std::vector<Opening> openings;  // s relative to a
    int wall = 0;       // truth wall id
    double ext_a = 0, ext_b = 0;
};

struct Line {
    Vec2 p, d;           // point, unit direction (canonical)
    double thickness = 0.2;
    bool exterior = false;
    double tilt = 0;
    int curve = 0;
};

struct StoreyWalls {
    std::vector<Line> lines;
    std::vector<Piece> pieces;
};

std::pair<Vec2, double> canonical(Vec2 d, const Vec2& p) {
    d.normalize();
    if (d.x() < -1e-9 || (std::abs(d.x()) <= 1e-9 && d.y() < 0)) d = -d;
    return {d, cross(d, p)};
}

StoreyWalls derive_walls(const Plan& plan, Rng& rng, double ext_thickness) {
    StoreyWalls sw;
    const auto& cells = plan.cells;
    // All cell vertices, to split edges at junctions.
    std::vector<Vec2> verts;
    for (const auto& c : cells) verts.insert(verts.end(), c.poly.begin(), c.poly.end());
    struct Elem {
        Vec2 a, b;
        std::vector<int> cells;
    };
    std::map<std::array<long long, 4>, Elem> elems;
    auto key = [](Vec2 a, Vec2 b) {
        auto r = [](double v) { return (long long)std::llround(v * 1e5); };
        std::array<long long, 4> k{r(a.x()), r(a.y()), r(b.x()), r(b.y())};
        if (std::make_pair(k[0], k[1]) > std::make_pair(k[2], k[3])) k = {k[2], k[3], k[0], k[1]};
        return k;
    };
    for (int ci = 0; ci < int(cells.size()); ++ci) {
        const auto& poly = cells[std::size_t(ci)].poly;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
            const Vec2 d = b - a;
            const double len = d.norm();
            if (len < 1e-6) continue;
            std::vector<double> ts{0.0, 1.0};
            for (const auto& v : verts) {
                const double t = (v - a).dot(d) / (len * len);
                if (t > 1e-6 && t < 1 - 1e-6 && distance_to_segment(v, a, b) < 1e-6) ts.push_back(t);
            }
            std::sort(ts.begin(), ts.end());
            for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
                if (ts[k + 1] - ts[k] < 1e-9) continue;
                const Vec2 p = a + ts[k] * d, q = a + ts[k + 1] * d;
                auto& e = elems[key(p, q)];
                e.a = p;
                e.b = q;
                e.cells.push_back(ci);
            }
        }
    }
    // Supporting lines.
    std::map<std::pair<long long, long long>, int> line_index;  // (angle key, offset key)
    for (auto& [k, e] : elems) {
        auto [d, off] = canonical(e.b - e.a, e.a);
        const std::pair<long long, long long> lk{std::llround(std::atan2(d.y(), d.x()) * 1e6), std::llround(off * 1e4)};
        int li;
        if (auto it = line_index.find(lk); it != line_index.end()) li = it->second;
        else {
            li = int(sw.lines.size());
            line_index[lk] = li;
            Line L;
            L.p = e.a;
            L.d = d;
            L.thickness = std::round(rng.uniform(0.10, 0.20) * 100) / 100;
            sw.lines.push_back(L);
        }
        Piece pc;
        pc.line = li;
        const Vec2 dd = sw.lines[std::size_t(li)].d;
        pc.a = (e.b - e.a).dot(dd) > 0 ? e.a : e.b;
        pc.b = (e.b - e.a).dot(dd) > 0 ? e.b : e.a;
        const Vec2 n = perp(dd);
        const Vec2 mid = (pc.a + pc.b) / 2;
        for (int ci : e.cells) {
            const bool pos = n.dot(centroid(cells[std::size_t(ci)].poly) - mid) > 0;
            (pos ? pc.cell_pos : pc.cell_neg) = ci;
        }
        if (e.cells.size() == 1) {
            // An edge of one cell only: outside, or the wall of a room nested in another cell.
            const int ci = e.cells[0];
            const bool pos_side = pc.cell_pos == ci;
            const Vec2 probe = mid + n * (pos_side ? -0.3 : 0.3);
            for (int cj = 0; cj < int(cells.size()); ++cj)
                if (cj != ci && point_in_ring(cells[std::size_t(cj)].poly, probe)) (pos_side ? pc.cell_neg : pc.cell_pos) = cj;
        }
        pc.room_pos = pc.cell_pos >= 0 ? cells[std::size_t(pc.cell_pos)].room : 0;
        pc.room_neg = pc.cell_neg >= 0 ? cells[std::size_t(pc.cell_neg)].room : 0;
        if (pc.room_pos == 0 || pc.room_neg == 0) {
            sw.lines[std::size_t(li)].exterior = true;
            sw.lines[std::size_t(li)].thickness = ext_thickness;
        }
        sw.pieces.push_back(pc);
    }
    return sw;
}

// ------------------------------------------------------------------------------------------------------

struct Builder {
    Rng& rng;
    Building& b;
    Preset& pr;
    std::vector<StoreyWalls> walls;  // per storey
    int next_wall = 1, next_door = 1;

    double storey_top(const Plan& p, int ci) const {
        return p.next_floor_z >= 0 ? p.next_floor_z : p.floor_z + p.cells[std::size_t(ci)].ceiling;
    }

    void run() {
        for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
            walls.push_back(derive_walls(pr.storeys[k], rng, rng.uniform(0.25, 0.30)));
        }
        mark_tilt();
        make_rooms();
        make_doors();
        make_windows();
        make_truth_walls();
        make_solids();
        make_slabs_and_stairs();
        make_scan_positions_and_walk();
        make_objects();
    }

    void mark_tilt() {
        if (!pr.tilt_wall_room) return;
        auto& sw = walls[0];
        for (auto& pc : sw.pieces) {
            if ((pc.room_pos == pr.tilt_wall_room && pc.room_neg == 0) || (pc.room_neg == pr.tilt_wall_room && pc.room_pos == 0)) {
                auto& L = sw.lines[std::size_t(pc.line)];
                if (std::abs(L.d.y()) < 1e-9) {
                    L.tilt = (pc.room_pos ? 1.0 : -1.0) * 10.0 * M_PI / 180.0;  // towards the room
                    return;
                }
            }
        }
    }

    // Rooms: cells shrunk by half the thickness of the wall on each edge.
    void make_rooms() {
        std::map<int, std::size_t> room_index;
        for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
            const Plan& plan = pr.storeys[k];
            const auto& sw = walls[k];
            for (const auto& c : plan.cells) {
                std::vector<double> inset;
                for (std::size_t i = 0; i < c.poly.size(); ++i) {
                    const Vec2 a = c.poly[i], e = c.poly[(i + 1) % c.poly.size()];
                    double t = 0.1;
                    const Vec2 mid = (a + e) / 2;
                    for (const auto& pc : sw.pieces)
                        if (distance_to_segment(mid, pc.a, pc.b) < 1e-6 ||
                            (distance_to_segment(pc.a, a, e) < 1e-6 && distance_to_segment(pc.b, a, e) < 1e-6))
                            t = sw.lines[std::size_t(pc.line)].thickness / 2;
                    inset.push_back(t);
                }
                const Polygon2 free = inset_convex(c.poly, inset);
                if (auto it = room_index.find(c.room); it != room_index.end()) {
                    Room& r = b.rooms[it->second];
                    r.storeys.push_back(int(k));
                    r.z1 = plan.floor_z + c.ceiling;
                    continue;
                }
                Room r;
                r.id = c.room;
                r.kind = c.kind;
                r.name = fmt::format("{} {}", c.kind, c.room);
                r.storeys = {int(k)};
                r.polygon = free;
                r.z0 = plan.floor_z;
                r.z1 = plan.floor_z + c.ceiling;
                room_index[c.room] = b.rooms.size();
                b.rooms.push_back(r);
            }
        }
        for (const auto& [inner, parent] : pr.nested) {
            Room* in = nullptr;
            Room* par = nullptr;
            for (auto& r : b.rooms) {
                if (r.id == inner) in = &r;
                if (r.id == parent) par = &r;
            }
            if (!in || !par) continue;
            in->parent = parent;
            // The hole in the parent: the inner room's outline including its walls.
            Polygon2 outer;
            for (const auto& c : pr.storeys[0].cells)
                if (c.room == inner) outer = inset_convex(c.poly, std::vector<double>(c.poly.size(), -0.06));
            par->holes.push_back(outer);
        }
    }

    const Cell& cell(int storey, int ci) const { return pr.storeys[std::size_t(storey)].cells[std::size_t(ci)]; }

    // Doors: a spanning tree over the cells' adjacencies (all corridor/hall adjacencies in offices), some
    // extra doors (a share of them closed), one entrance.
    void make_doors() {
        for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
            auto& sw = walls[k];
            const Plan& plan = pr.storeys[k];
            std::vector<int> parent(plan.cells.size());
            std::iota(parent.begin(), parent.end(), 0);
            std::function<int(int)> find = [&](int x) { return parent[std::size_t(x)] == x ? x : parent[std::size_t(x)] = find(parent[std::size_t(x)]); };
            // Cells that share a room with the storey below are reached from there; join them first.
            std::vector<int> order(sw.pieces.size());
            std::iota(order.begin(), order.end(), 0);
            std::shuffle(order.begin(), order.end(), rng.g);
            auto hub = [&](int ci) { const auto& kd = plan.cells[std::size_t(ci)].kind; return kd == "corridor" || kd == "hall"; };
            std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
                const auto& px = sw.pieces[std::size_t(x)];
                const auto& py = sw.pieces[std::size_t(y)];
                const int hx = (px.cell_pos >= 0 && hub(px.cell_pos)) || (px.cell_neg >= 0 && hub(px.cell_neg));
                const int hy = (py.cell_pos >= 0 && hub(py.cell_pos)) || (py.cell_neg >= 0 && hub(py.cell_neg));
                return hx > hy;
            });
            for (int pi : order) {
                Piece& pc = sw.pieces[std::size_t(pi)];
                if (pc.cell_pos < 0 || pc.cell_neg < 0) continue;
                const Cell& cp = plan.cells[std::size_t(pc.cell_pos)];
                const Cell& cn = plan.cells[std::size_t(pc.cell_neg)];
                const bool joins = find(pc.cell_pos) != find(pc.cell_neg);
                const bool office_hub = hub(pc.cell_pos) != hub(pc.cell_neg) && (cp.kind == "corridor" || cn.kind == "corridor");
                const bool extra = !joins && !office_hub && rng.chance(0.25);
                if (!joins && !office_hub && !extra) continue;
                if (place_door(int(k), pc, joins || office_hub ? true : !rng.chance(0.5))) {
                    parent[std::size_t(find(pc.cell_pos))] = find(pc.cell_neg);
                }
            }
            // Entrance on the ground floor.
            if (k == 0) {
                for (int pi : order) {
                    Piece& pc = sw.pieces[std::size_t(pi)];
                    const int inside = pc.room_pos ? pc.room_pos : pc.room_neg;
                    if ((pc.room_pos == 0) != (pc.room_neg == 0) && inside == pr.entrance_room && place_door(0, pc, true)) break;
                }
            }
        }
    }

    double end_margin(int storey, const Piece& pc, const Vec2& p) const {
        double m = 0.25;
        for (const auto& o : walls[std::size_t(storey)].pieces)
            if (&o != &pc && ((o.a - p).norm() < 1e-6 || (o.b - p).norm() < 1e-6))
                m = std::max(m, walls[std::size_t(storey)].lines[std::size_t(o.line)].thickness / 2 + 0.2);
        return m;
    }

    bool place_door(int storey, Piece& pc, bool open) {
        const Plan& plan = pr.storeys[std::size_t(storey)];
        const double len = (pc.b - pc.a).norm();
        const double w = std::round(rng.uniform(0.8, 1.0) * 20) / 20;
        const double m0 = end_margin(storey, pc, pc.a), m1 = end_margin(storey, pc, pc.b);
        double lo = m0, hi = len - m1 - w;
        // A stair well is entered from its near landing only.
        for (int ci : {pc.cell_pos, pc.cell_neg}) {
            if (ci < 0 || !plan.cells[std::size_t(ci)].stair) continue;
            const Cell& c = plan.cells[std::size_t(ci)];
            const Vec2 d = (pc.b - pc.a) / len;
            // Positions along the piece whose distance from the near edge (v = 0) is within [0.1, 1.2].
            const double va = (pc.a - c.stair_origin).dot(c.stair_v), dv = d.dot(c.stair_v);
            if (std::abs(dv) < 1e-9) {
                if (std::abs(va) > 0.05) return false;  // parallel to the landing edge: only that edge itself
            } else {
                const double s_at0 = (0.1 - va) / dv, s_at1 = (kLanding - 0.05 - va) / dv;
                lo = std::max(lo, std::min(s_at0, s_at1));
                hi = std::min(hi, std::max(s_at0, s_at1) - w);
            }
        }
        if (!pc.openings.empty() || hi < lo) return false;  // one door per piece
        const double s0 = rng.uniform(lo, hi);
        double ceil_min = 1e9;
        for (int ci : {pc.cell_pos, pc.cell_neg})
            if (ci >= 0) ceil_min = std::min(ceil_min, plan.cells[std::size_t(ci)].ceiling);
        const double h = std::min(std::round(rng.uniform(2.0, 2.1) * 20) / 20, ceil_min - 0.2);
        // Above its first storey a double-height space has no floor: a door there would open onto the void.
        // (Decided after the draws, so that the scenes without such a door stay as they were.)
        for (int ci : {pc.cell_pos, pc.cell_neg})
            if (ci >= 0 && plan.cells[std::size_t(ci)].open_below && !plan.cells[std::size_t(ci)].stair) return false;
        Opening op;
        op.kind = Opening::Kind::Door;
        op.s0 = s0;
        op.s1 = s0 + w;
        op.z0 = plan.floor_z;
        op.z1 = plan.floor_z + h;
        op.closed = !open;
        op.door_id = next_door++;
        pc.openings.push_back(op);
        Door d;
        d.id = op.door_id;
        d.storey = storey;
        d.centre = pc.a + (pc.b - pc.a) / len * (s0 + w / 2);
        d.z0 = plan.floor_z;
        d.width = w;
        d.height = h;
        d.open = open;
        d.room_a = pc.room_pos;
        d.room_b = pc.room_neg;
        if (d.room_a == 0) std::swap(d.room_a, d.room_b);
        b.doors.push_back(d);
        return true;
    }

    void make_windows() {
        for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
            const Plan& plan = pr.storeys[k];
            for (auto& pc : walls[k].pieces) {
                if ((pc.room_pos == 0) == (pc.room_neg == 0)) continue;  // exterior pieces only
                const int ci = pc.cell_pos >= 0 ? pc.cell_pos : pc.cell_neg;
                const Cell& c = plan.cells[std::size_t(ci)];
                if (c.stair) continue;
                const double len = (pc.b - pc.a).norm();
                const double m0 = end_margin(int(k), pc, pc.a) + 0.2, m1 = end_margin(int(k), pc, pc.b) + 0.2;
                const int n = int((len - m0 - m1) / 3.2);
                if (n < 1) continue;
                const double slot = (len - m0 - m1) / n;
                for (int i = 0; i < n; ++i) {
                    const double w = std::min(slot - 0.6, std::round(rng.uniform(1.0, 1.6) * 10) / 10);
                    if (w < 0.6) continue;
                    const double s0 = m0 + i * slot + (slot - w) / 2;
                    bool clash = false;
                    for (const auto& o : pc.openings) clash = clash || (s0 < o.s1 + 0.3 && s0 + w > o.s0 - 0.3);
                    if (clash) continue;
                    Opening op;
                    op.kind = Opening::Kind::Window;
                    op.s0 = s0;
                    op.s1 = s0 + w;
                    op.z0 = plan.floor_z + 0.9;
                    op.z1 = plan.floor_z + std::min(2.1, c.ceiling - 0.25);
                    pc.openings.push_back(op);
                }
                std::sort(pc.openings.begin(), pc.openings.end(), [](const auto& x, const auto& y) { return x.s0 < y.s0; });
            }
        }
    }

    double piece_top(int storey, const Piece& pc) const {
        const Plan& plan = pr.storeys[std::size_t(storey)];
        if (plan.next_floor_z >= 0) return plan.next_floor_z;
        double top = plan.floor_z;
        for (int ci : {pc.cell_pos, pc.cell_neg})
            if (ci >= 0) top = std::max(top, plan.floor_z + plan.cells[std::size_t(ci)].ceiling);
        return top;
    }

    // Truth walls: collinear pieces that touch, merged; openings re-expressed along the merged wall.
    void make_truth_walls() {
        for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
            auto& sw = walls[k];
            std::map<int, std::vector<int>> by_line;
            for (int i = 0; i < int(sw.pieces.size()); ++i) by_line[sw.pieces[std::size_t(i)].line].push_back(i);
            for (auto& [li, idx] : by_line) {
                const Line& L = sw.lines[std::size_t(li)];
                std::sort(idx.begin(), idx.end(), [&](int x, int y) {
                    return sw.pieces[std::size_t(x)].a.dot(L.d) < sw.pieces[std::size_t(y)].a.dot(L.d);
                });
                Wall* cur = nullptr;
                Vec2 cur_end;
                for (int i : idx) {
                    Piece& pc = sw.pieces[std::size_t(i)];
                    if (!cur || (pc.a - cur_end).norm() > 1e-6) {
                        Wall w;
                        w.id = next_wall++;
                        w.storey = int(k);
                        w.a = pc.a;
                        w.thickness = L.thickness;
                        w.z0 = pr.storeys[k].floor_z;
                        w.z1 = piece_top(int(k), pc);
                        w.tilt_rad = L.tilt;
                        w.exterior = L.exterior;
                        b.walls.push_back(w);
                        cur = &b.walls.back();
                    }
                    const double base = (pc.a - cur->a).norm();
                    for (auto op : pc.openings) {
                        op.s0 += base;
                        op.s1 += base;
                        cur->openings.push_back(op);
                    }
                    cur->b = pc.b;
                    cur->z1 = std::max(cur->z1, piece_top(int(k), pc));
                    cur_end = pc.b;
                    pc.wall = cur->id;
                    for (auto& d : b.doors)
                        for (const auto& op : pc.openings)
                            if (d.id == op.door_id) d.wall_id = cur->id;
                }
            }
            // Chords of the curved outer wall share a curve id.
        }
        // Curved walls: short exterior walls whose direction differs from both neighbours'.
        int curve = 0;
        for (auto& w : b.walls)
            if (w.exterior && w.length() < 2.0 && b.preset == "nonmanhattan") {
                if (curve == 0) curve = 1;
                w.curve_id = curve;
            }
    }

    // Hexahedron for a wall piece over s ∈ [s0, s1], t ∈ [t0, t1], z ∈ [z0, z1].
    Building::Solid hexa(const Piece& pc, const Line& L, double s0, double s1, double t0, double t1, double z0,
                         double z1, double wall_z0, Label label, int wall_id) const {
        const Vec2 u = L.d, n = perp(L.d);
        const double tan_t = std::tan(L.tilt);
        Building::Solid so;
        const double ss[4] = {s0, s1, s1, s0}, tt[4] = {t0, t0, t1, t1};
        for (int i = 0; i < 4; ++i) {
            for (int top = 0; top < 2; ++top) {
                const double z = top ? z1 : z0;
                const Vec2 q = pc.a + u * ss[i] + n * (tt[i] + (z - wall_z0) * tan_t);
                so.corners[std::size_t(i + 4 * top)] = Vec3(q.x(), q.y(), z);
            }
        }
        so.label = label;
        so.instance = wall_id;
        so.face_room = {0, 0, pc.room_neg, 0, pc.room_pos, 0};
        return so;
    }

    void make_solids() {
        for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
            auto& sw = walls[k];
            // End extensions: into the abutting wall, so corners and T-junctions are closed.
            for (auto& pc : sw.pieces) {
                for (int end = 0; end < 2; ++end) {
                    const Vec2 P = end ? pc.b : pc.a;
                    bool collinear = false;
                    double ext = 0;
                    for (const auto& o : sw.pieces) {
                        if (&o == &pc) continue;
                        if ((o.a - P).norm() > 1e-6 && (o.b - P).norm() > 1e-6 && distance_to_segment(P, o.a, o.b) > 1e-6) continue;
                        const Line& OL = sw.lines[std::size_t(o.line)];
                        if (o.line == pc.line) collinear = true;
                        else ext = std::max(ext, OL.thickness / 2 + std::abs(std::tan(OL.tilt)) * 3.5);
                    }
                    (end ? pc.ext_b : pc.ext_a) = collinear ? 0.0 : ext;
                }
            }
            for (const auto& pc : sw.pieces) {
                const Line& L = sw.lines[std::size_t(pc.line)];
                const double len = (pc.b - pc.a).norm(), h = L.thickness / 2;
                const double z0 = pr.storeys[k].floor_z, z1 = piece_top(int(k), pc);
                double s = -pc.ext_a;
                auto add = [&](double a, double e, double za, double zb, Label lab) {
                    if (e - a > 1e-6 && zb - za > 1e-6) b.solids.push_back(hexa(pc, L, a, e, -h, h, za, zb, z0, lab, pc.wall));
                };
                for (const auto& op : pc.openings) {
                    add(s, op.s0, z0, z1, Label::Wall);
                    add(op.s0, op.s1, z0, op.z0, Label::Wall);
                    add(op.s0, op.s1, op.z1, z1, Label::Wall);
                    if (op.kind == Opening::Kind::Door && op.closed) {
                        // The leaf is flush with the face on the +n side.
                        Building::Solid leaf = hexa(pc, L, op.s0, op.s1, h - 0.04, h, op.z0, op.z1, z0, Label::Door, pc.wall);
                        b.solids.push_back(leaf);
                    }
                    if (op.kind == Opening::Kind::Window) {
                        const double f = 0.05;
                        b.solids.push_back(hexa(pc, L, op.s0, op.s0 + f, -h, h, op.z0, op.z1, z0, Label::WindowFrame, pc.wall));
                        b.solids.push_back(hexa(pc, L, op.s1 - f, op.s1, -h, h, op.z0, op.z1, z0, Label::WindowFrame, pc.wall));
                        b.solids.push_back(hexa(pc, L, op.s0 + f, op.s1 - f, -h, h, op.z0, op.z0 + f, z0, Label::WindowFrame, pc.wall));
                        b.solids.push_back(hexa(pc, L, op.s0 + f, op.s1 - f, -h, h, op.z1 - f, op.z1, z0, Label::WindowFrame, pc.wall));
                        // The mullion.
                        const double m = (op.s0 + op.s1) / 2;
                        b.solids.push_back(hexa(pc, L, m - f / 2, m + f / 2, -0.03, 0.03, op.z0, op.z1, z0, Label::WindowFrame, pc.wall));
                    }
                    s = op.s1;
                }
                add(s, len + pc.ext_b, z0, z1, Label::Wall);
            }
        }
    }

    void box(Vec3 centre, Vec3 half, double yaw, Label label, int room, const std::string& kind,
             std::vector<Box>& out, int group = 0) {
        Box bx;
        bx.centre = centre;
        bx.half = half;
        bx.yaw = yaw;
        bx.label = label;
        bx.room = room;
        bx.kind = kind;
        bx.pedestrian_group = group;
        out.push_back(bx);
    }

    void make_slabs_and_stairs() {
        int stair_id = 1;
        for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
            const Plan& plan = pr.storeys[k];
            for (const auto& c : plan.cells) {
                if (c.stair) {
                    // Near landing floor at this storey; flights up to the next.
                    auto frame = [&](double u, double v) { return Vec2(c.stair_origin + c.stair_u * u + c.stair_v * v); };
                    double well_w = 0, well_l = 0;
                    for (const auto& q : c.poly) {
                        well_w = std::max(well_w, std::abs((q - c.stair_origin).dot(c.stair_u)));
                        well_l = std::max(well_l, std::abs((q - c.stair_origin).dot(c.stair_v)));
                    }
                    const double land = kLanding, run = well_l - 2 * land, w = well_w / 2;  // w: flight width
                    Polygon2 near{frame(0, 0), frame(well_w, 0), frame(well_w, land), frame(0, land)};
                    if (polygon_area(near) < 0) std::reverse(near.begin(), near.end());
                    // The bottom of the well has a full floor; above, only the near landing.
                    b.slabs.push_back({c.open_below ? near : c.poly, plan.floor_z, true, c.room, Label::Floor});
                    if (plan.next_floor_z < 0) {
                        b.slabs.push_back({c.poly, plan.floor_z + c.ceiling, false, c.room, Label::Ceiling});
                        continue;
                    }
                    const double rise_total = plan.next_floor_z - plan.floor_z;
                    const int steps = int(std::ceil(rise_total / 2 / 0.18));
                    const double rise = rise_total / 2 / steps, tread = run / steps;
                    const Vec2 vv = c.stair_v;
                    const double yaw = std::atan2(vv.y(), vv.x());
                    for (int i = 0; i < steps; ++i) {
                        const double top = plan.floor_z + (i + 1) * rise;
                        const Vec2 ca = frame(w / 2, land + (i + 0.5) * tread);
                        box(Vec3(ca.x(), ca.y(), top - 0.1), Vec3(tread / 2, w / 2 - 0.03, 0.1), yaw, Label::Stair, c.room, "step", b.stair_parts);
                        const double top2 = plan.floor_z + rise_total / 2 + (i + 1) * rise;
                        const Vec2 cb = frame(well_w - w / 2, land + run - (i + 0.5) * tread);
                        box(Vec3(cb.x(), cb.y(), top2 - 0.1), Vec3(tread / 2, w / 2 - 0.03, 0.1), yaw, Label::Stair, c.room, "step", b.stair_parts);
                    }
                    const Vec2 fl = frame(well_w / 2, well_l - land / 2);
                    box(Vec3(fl.x(), fl.y(), plan.floor_z + rise_total / 2 - 0.1), Vec3(land / 2, well_w / 2, 0.1), yaw,
                        Label::Stair, c.room, "landing", b.stair_parts);
                    Stair st;
                    st.id = stair_id++;
                    st.room = c.room;
                    st.storey_from = int(k);
                    st.storey_to = int(k) + 1;
                    st.footprint = c.poly;
                    st.z0 = plan.floor_z;
                    st.z1 = plan.next_floor_z;
                    b.stairs.push_back(st);
                    continue;
                }
                if (!c.open_below) b.slabs.push_back({c.poly, plan.floor_z, true, c.room, Label::Floor});
                if (!c.open_above) b.slabs.push_back({c.poly, plan.floor_z + c.ceiling, false, c.room, Label::Ceiling});
            }
        }
    }

    // Static scanner positions (room centroids, more in large rooms) and a walk through every room.
    void make_scan_positions_and_walk() {
        for (const auto& r : b.rooms) {
            if (r.kind == "stair") {
                for (int s : r.storeys) {
                    // On the near landing of each storey.
                    for (const auto& c : pr.storeys[std::size_t(s)].cells)
                        if (c.room == r.id) {
                            const Vec2 p = c.stair_origin + c.stair_u * 1.35 + c.stair_v * 0.65;
                            b.scan_positions.push_back(Vec3(p.x(), p.y(), pr.storeys[std::size_t(s)].floor_z));
                        }
                }
                continue;
            }
            const Vec2 c = centroid(r.polygon);
            const int s = r.storeys.front();
            const double z = pr.storeys[std::size_t(s)].floor_z;
            Vec2 cc = c;
            // A nested room's parent: its centroid may fall inside the nested room; move beside it.
            if (!r.holes.empty())
                for (const auto& h : r.holes)
                    if (point_in_ring(h, cc)) {
                        double lo = 1e300, hi = -1e300;
                        for (const auto& q : h) {
                            lo = std::min(lo, q.x());
                            hi = std::max(hi, q.x());
                        }
                        cc.x() = hi + 2.0;
                    }
            b.scan_positions.push_back(Vec3(cc.x(), cc.y(), z));
            if (r.area() > 12.0) {
                // Two more, halfway to the ends of the room's longer axis: surveys overlap their scans.
                double lo = 1e300, hi = -1e300;
                Vec2 axis(1, 0);
                {
                    double bw = 0;
                    for (std::size_t i = 0; i < r.polygon.size(); ++i) {
                        const Vec2 d = r.polygon[(i + 1) % r.polygon.size()] - r.polygon[i];
                        if (d.norm() > bw) {
                            bw = d.norm();
                            axis = d.normalized();
                        }
                    }
                }
                for (const auto& q : r.polygon) {
                    lo = std::min(lo, (q - c).dot(axis));
                    hi = std::max(hi, (q - c).dot(axis));
                }
                for (double f : {0.5 * lo, 0.5 * hi}) {
                    const Vec2 p = c + axis * f;
                    bool ok = point_in_ring(r.polygon, p);
                    for (const auto& h : r.holes) ok = ok && !point_in_ring(h, p) && distance_to_segment(p, h[0], h[1]) > 1.0;
                    if (ok) b.scan_positions.push_back(Vec3(p.x(), p.y(), z));
                }
            }
        }
        // Walk: depth-first over (room, storey) through open doors, stairs joining storeys.
        std::map<std::pair<int, int>, std::vector<std::pair<std::pair<int, int>, std::vector<Vec3>>>> adj;
        for (const auto& d : b.doors) {
            if (!d.open || d.room_a == 0 || d.room_b == 0) continue;
            const Room* rb = b.room(d.room_b);
            const Vec2 into_b = side_normal(d, *rb);
            const double z = d.z0;
            const Vec3 c3(d.centre.x(), d.centre.y(), z);
            const Vec3 pa(d.centre.x() - into_b.x() * 0.7, d.centre.y() - into_b.y() * 0.7, z);
            const Vec3 pb(d.centre.x() + into_b.x() * 0.7, d.centre.y() + into_b.y() * 0.7, z);
            adj[{d.room_a, d.storey}].push_back({{d.room_b, d.storey}, {pa, c3, pb}});
            adj[{d.room_b, d.storey}].push_back({{d.room_a, d.storey}, {pb, c3, pa}});
        }
        for (const auto& st : b.stairs) {
            for (const auto& c : pr.storeys[std::size_t(st.storey_from)].cells) {
                if (c.room != st.room) continue;
                double well_w = 0, well_l = 0;
                for (const auto& q : c.poly) {
                    well_w = std::max(well_w, std::abs((q - c.stair_origin).dot(c.stair_u)));
                    well_l = std::max(well_l, std::abs((q - c.stair_origin).dot(c.stair_v)));
                }
                auto P = [&](double u, double v, double z) {
                    const Vec2 q = c.stair_origin + c.stair_u * u + c.stair_v * v;
                    return Vec3(q.x(), q.y(), z);
                };
                const double z0 = st.z0, z1 = st.z1, zm = (z0 + z1) / 2, land = kLanding;
                std::vector<Vec3> up{P(0.65, 0.65, z0),          P(0.67, land, z0),       P(0.67, well_l - land, zm),
                                     P(well_w / 2, well_l - 0.6, zm), P(well_w - 0.67, well_l - land, zm),
                                     P(well_w - 0.67, land, z1), P(1.35, 0.65, z1)};
                std::vector<Vec3> down(up.rbegin(), up.rend());
                adj[{st.room, st.storey_from}].push_back({{st.room, st.storey_to}, up});
                adj[{st.room, st.storey_to}].push_back({{st.room, st.storey_from}, down});
            }
        }
        std::set<std::pair<int, int>> seen;
        std::function<void(std::pair<int, int>)> visit = [&](std::pair<int, int> node) {
            seen.insert(node);
            const Vec3 home = node_point(node);
            b.walk.push_back(home);
            for (const auto& [next, path] : adj[node]) {
                if (seen.count(next)) continue;
                for (const auto& p : path) b.walk.push_back(p);
                visit(next);
                for (auto it = path.rbegin(); it != path.rend(); ++it) b.walk.push_back(*it);
                b.walk.push_back(home);
            }
        };
        visit({pr.entrance_room, 0});
    }

    Vec2 side_normal(const Door& d, const Room& into) const {
        // Unit normal of the door's wall pointing into `into`.
        for (const auto& w : b.walls)
            if (w.id == d.wall_id) {
                Vec2 n = perp((w.b - w.a).normalized());
                if (!point_in_ring(into.polygon, d.centre + n * 0.5)) n = -n;
                return n;
            }
        return {1, 0};
    }

    Vec3 node_point(std::pair<int, int> node) const {
        const Room* r = b.room(node.first);
        const double z = pr.storeys[std::size_t(node.second)].floor_z;
        if (r->kind == "stair") {
            for (const auto& c : pr.storeys[std::size_t(node.second)].cells)
                if (c.room == r->id) {
                    const Vec2 p = c.stair_origin + c.stair_u * 1.0 + c.stair_v * 0.65;
                    return Vec3(p.x(), p.y(), z);
                }
        }
        for (const auto& p : b.scan_positions)
            if (std::abs(p.z() - z) < 1e-6 && b.room_at(Vec3(p.x(), p.y(), z + 1.0)) == r->id) return p;
        const Vec2 c = centroid(r->polygon);
        return Vec3(c.x(), c.y(), z);
    }

    // Furniture, lamps, clutter and pedestrians, kept clear of doors, scanner positions and the walk.
    void make_objects() {
        auto clear_of = [&](const Vec2& c, double radius, double z) {
            for (const auto& d : b.doors)
                if (std::abs(d.z0 - z) < 0.5 && (d.centre - c).norm() < radius + d.width / 2 + 0.9) return false;
            for (const auto& p : b.scan_positions)
                if (std::abs(p.z() - z) < 0.5 && (p.head<2>() - c).norm() < radius + 0.6) return false;
            for (std::size_t i = 0; i + 1 < b.walk.size(); ++i)
                if (std::abs(b.walk[i].z() - z) < 0.5 && distance_to_segment(c, b.walk[i].head<2>(), b.walk[i + 1].head<2>()) < radius + 0.45)
                    return false;
            for (const auto& o : b.objects)
                if (std::abs(o.centre.z() - z) < 3.0 && o.label != Label::Lamp && (o.centre.head<2>() - c).norm() < radius + o.half.head<2>().norm() + 0.1)
                    return false;
            return true;
        };
        auto inside = [&](const Room& r, const Vec2& c, double radius) {
            if (!point_in_ring(r.polygon, c)) return false;
            for (std::size_t i = 0; i < r.polygon.size(); ++i)
                if (distance_to_segment(c, r.polygon[i], r.polygon[(i + 1) % r.polygon.size()]) < radius + 0.02) return false;
            for (const auto& h : r.holes) {
                if (point_in_ring(h, c)) return false;
                for (std::size_t i = 0; i < h.size(); ++i)
                    if (distance_to_segment(c, h[i], h[(i + 1) % h.size()]) < radius + 0.05) return false;
            }
            return true;
        };
        int group = 1;
        for (const auto& r : b.rooms) {
            const double z = r.z0;
            if (r.kind == "stair") continue;
            // Tall furniture against the walls.
            const int tall = r.kind == "corridor" ? 1 : rng.integer(1, 3);
            for (int i = 0, tries = 0; i < tall && tries < 60; ++tries) {
                const std::size_t e = std::size_t(rng.integer(0, int(r.polygon.size()) - 1));
                const Vec2 a = r.polygon[e], c2 = r.polygon[(e + 1) % r.polygon.size()];
                const double len = (c2 - a).norm();
                const double width = rng.uniform(0.8, 2.0), depth = rng.uniform(0.35, 0.6), height = rng.uniform(1.8, 2.2);
                if (len < width + 0.4) continue;
                const Vec2 d = (c2 - a) / len, n = perp(d);
                const Vec2 c = a + d * rng.uniform(0.2 + width / 2, len - 0.2 - width / 2) + n * (depth / 2 + 0.02);
                const double radius = std::hypot(width, depth) / 2;
                if (!inside(r, c, 0.0) || !clear_of(c, radius, z)) continue;
                bool window_behind = false;
                for (const auto& w : b.walls)
                    for (const auto& op : w.openings)
                        if (op.kind == Opening::Kind::Window && std::abs(op.z0 - z - 0.9) < 0.5) {
                            const Vec2 wc = w.a + (w.b - w.a).normalized() * ((op.s0 + op.s1) / 2);
                            if ((wc - c).norm() < (op.s1 - op.s0) / 2 + width / 2 + 0.3) window_behind = true;
                        }
                if (window_behind) continue;
                box(Vec3(c.x(), c.y(), z + height / 2), Vec3(width / 2, depth / 2, height / 2), std::atan2(d.y(), d.x()),
                    Label::Furniture, r.id, rng.chance(0.5) ? "cupboard" : "bookshelf", b.objects);
                ++i;
            }
            // A table with chairs.
            if (r.kind != "corridor") {
                for (int tries = 0; tries < 60; ++tries) {
                    const Vec2 c = centroid(r.polygon) + Vec2(rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5));
                    const double tl = rng.uniform(1.2, 1.8), tw = rng.uniform(0.7, 0.9);
                    const double radius = std::hypot(tl, tw) / 2 + 0.55;
                    if (!inside(r, c, radius) || !clear_of(c, radius, z)) continue;
                    const double yaw = rng.uniform(0, M_PI);
                    box(Vec3(c.x(), c.y(), z + 0.725), Vec3(tl / 2, tw / 2, 0.025), yaw, Label::Furniture, r.id, "table", b.objects);
                    for (double sx : {-1.0, 1.0}) {
                        const Vec2 leg = c + Vec2(std::cos(yaw), std::sin(yaw)) * sx * (tl / 2 - 0.05);
                        box(Vec3(leg.x(), leg.y(), z + 0.35), Vec3(0.03, tw / 2 - 0.05, 0.35), yaw, Label::Furniture, r.id, "table", b.objects);
                    }
                    for (double sy : {-1.0, 1.0}) {
                        const Vec2 off = Vec2(-std::sin(yaw), std::cos(yaw)) * sy * (tw / 2 + 0.3);
                        const Vec2 ch = c + off;
                        box(Vec3(ch.x(), ch.y(), z + 0.225), Vec3(0.22, 0.22, 0.225), yaw, Label::Furniture, r.id, "chair", b.objects);
                        const Vec2 back = c + off * ((tw / 2 + 0.5) / (tw / 2 + 0.3));
                        box(Vec3(back.x(), back.y(), z + 0.675), Vec3(0.22, 0.02, 0.225), yaw, Label::Furniture, r.id, "chair", b.objects);
                    }
                    // Clutter on the table.
                    box(Vec3(c.x() + 0.2, c.y(), z + 0.8), Vec3(0.15, 0.1, 0.05), yaw, Label::Clutter, r.id, "box", b.objects);
                    break;
                }
            }
            // Clutter on the floor.
            for (int i = 0, tries = 0; i < 2 && tries < 40; ++tries) {
                const Vec2 c = centroid(r.polygon) + Vec2(rng.uniform(-4, 4), rng.uniform(-4, 4));
                const double s = rng.uniform(0.1, 0.25);
                if (!inside(r, c, s + 0.1) || !clear_of(c, s, z)) continue;
                box(Vec3(c.x(), c.y(), z + s), Vec3(s, s * 0.8, s), rng.uniform(0, M_PI), Label::Clutter, r.id, "box", b.objects);
                ++i;
            }
            // Lamps hanging 0.3-0.5 m below the ceiling.
            const Vec2 lc = centroid(r.polygon);
            if (inside(r, lc, 0.3)) {
                const double drop = rng.uniform(0.3, 0.5), top = r.z1;
                box(Vec3(lc.x(), lc.y(), top - drop), Vec3(0.25, 0.25, 0.04), 0, Label::Lamp, r.id, "lamp", b.objects);
                box(Vec3(lc.x(), lc.y(), top - drop / 2 + 0.02), Vec3(0.01, 0.01, drop / 2 - 0.02), 0, Label::Lamp, r.id, "lamp", b.objects);
            }
            // Pedestrians in some rooms, seen by only some scans.
            if (r.kind != "stair" && rng.chance(0.5)) {
                for (int tries = 0; tries < 30; ++tries) {
                    const Vec2 c = centroid(r.polygon) + Vec2(rng.uniform(-2, 2), rng.uniform(-2, 2));
                    if (!inside(r, c, 0.4) || !clear_of(c, 0.3, z)) continue;
                    const double yaw = rng.uniform(0, M_PI);
                    const int g = group++;
                    box(Vec3(c.x(), c.y(), z + 0.45), Vec3(0.12, 0.18, 0.45), yaw, Label::Pedestrian, r.id, "pedestrian", b.objects, g);
                    box(Vec3(c.x(), c.y(), z + 1.3), Vec3(0.14, 0.24, 0.4), yaw, Label::Pedestrian, r.id, "pedestrian", b.objects, g);
                    box(Vec3(c.x(), c.y(), z + 1.82), Vec3(0.1, 0.1, 0.12), yaw, Label::Pedestrian, r.id, "pedestrian", b.objects, g);
                    break;
                }
            }
        }
    }
};

void rotate_building(Building& b, double th) {
    const double c = std::cos(th), s = std::sin(th);
    auto R2 = [&](const Vec2& p) { return Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y()); };
    auto R3 = [&](const Vec3& p) { return Vec3(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()); };
    for (auto& w : b.walls) {
        w.a = R2(w.a);
        w.b = R2(w.b);
    }
    for (auto& r : b.rooms) {
        for (auto& p : r.polygon) p = R2(p);
        for (auto& h : r.holes)
            for (auto& p : h) p = R2(p);
    }
    for (auto& d : b.doors) d.centre = R2(d.centre);
    for (auto& st : b.stairs)
        for (auto& p : st.footprint) p = R2(p);
    for (auto* list : {&b.objects, &b.stair_parts})
        for (auto& o : *list) {
            o.centre = R3(o.centre);
            o.yaw += th;
        }
    for (auto& sl : b.slabs)
        for (auto& p : sl.outline) p = R2(p);
    for (auto& so : b.solids)
        for (auto& p : so.corners) p = R3(p);
    for (auto& p : b.scan_positions) p = R3(p);
    for (auto& p : b.walk) p = R3(p);
}

}  // namespace

Building generate_building(const GeneratorParams& params) {
    const auto& names = preset_names();
    if (std::find(names.begin(), names.end(), params.preset) == names.end())
        throw UsageError(fmt::format("unknown preset '{}' (apartment, office, house, hall, nonmanhattan, large)", params.preset));
    Rng rng(params.seed ^ std::hash<std::string>{}(params.preset));
    g_next_room = 1;
    Preset pr = params.preset == "apartment"      ? preset_apartment(rng)
                : params.preset == "office"       ? preset_office(rng)
                : params.preset == "hall"         ? preset_hall(rng)
                : params.preset == "nonmanhattan" ? preset_nonmanhattan(rng)
                : params.preset == "house"        ? preset_house(rng)
                                                  : preset_large(rng);
    Building b;
    b.preset = params.preset;
    b.seed = params.seed;
    for (std::size_t k = 0; k < pr.storeys.size(); ++k) {
        Storey s;
        s.index = int(k);
        s.floor_z = pr.storeys[k].floor_z;
        double top = s.floor_z;
        for (const auto& c : pr.storeys[k].cells)
            if (!c.open_below)
                top = std::max(top, s.floor_z + (pr.storeys[k].next_floor_z < 0 ? c.ceiling : std::min(c.ceiling, kPitch - kSlab)));
        s.ceiling_z = top;
        b.storeys.push_back(s);
    }
    Builder builder{rng, b, pr, {}};
    builder.run();
    b.rotation_rad = params.rotation_deg >= 0 ? params.rotation_deg * M_PI / 180.0 : rng.uniform(0, 2 * M_PI);
    rotate_building(b, b.rotation_rad);
    return b;
}

}  // namespace indoormap::synth
