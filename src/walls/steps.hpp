// Internal: the steps of the wall extraction (seed 000 §4.2) and the structures they pass on, per storey.
//  slice.cpp       1. the slice and the bands around it, thinned; the floor seen and stood on
//  ransac.cpp      2. iterative RANSAC lines of the slice: hypotheses, refinement
//  clipping.cpp    3-4. each line clipped into stretches (windows bridged, bends cut into facets, short ones left)
//  clustering.cpp  5. pieces paired and joined into walls; a wall seen again within a stronger one dropped
//  jambs.cpp       5. a wall shorter than the minimum kept where it is a doorway's jamb
//  fitting.cpp     6. one segment per cluster: lean, faces, extent, the tests a wall passes
//  junctions.cpp   7. ends extended or trimmed to L, T and X junctions; ends that stop short of each other met
//  openings.cpp    8. openings: gaps along a wall, doors open to the floor
//  doorways.cpp    9. free ends across a doorway to the wall ahead or to a wall in line, where that parts two scanned spaces
//  faces.cpp       the room faces of the plan (planar arrangement)
//  seen_faces.cpp  ... those a sensor saw into (a solid block the walls enclose is no room)
// walls.cpp calls them in order (extract_walls).
#pragma once

#include "indoormap/walls/walls.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <tuple>
#include <unordered_set>
#include <utility>
#include <vector>

namespace indoormap {

/// The closed regions bounded by the walls, of at least `min_area_m2` (faces.cpp).
std::vector<RoomFace> wall_faces(const std::vector<WallSegment>& walls, double min_area_m2);

/// Drops the faces (world coordinates) whose inside, away from their walls, holds no point of the storey between
/// its floor and ceiling (seen_faces.cpp).
void keep_seen_faces(std::vector<RoomFace>& faces, const PointCloud& cloud, const StoreyInfo& st);

namespace walls::detail {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;  // x, y (local) and height above the storey floor

struct Line {
    V2 n = V2(1, 0);  // unit normal
    double c = 0;     // n·p = c
    V2 dir() const { return {-n.y(), n.x()}; }
    double dist(const V2& p) const { return n.dot(p) - c; }
    /// The line through p whose dir() is the unit vector d.
    static Line along(const V2& p, const V2& d) {
        Line l;
        l.n = V2(d.y(), -d.x());
        l.c = l.n.dot(p);
        return l;
    }
};

// Total least squares line through the points idx of pts (ransac.cpp).
Line fit_line(const std::vector<V2>& pts, const std::vector<std::uint32_t>& idx);

// The element at the middle of the sorted values (the upper median for an even count).
inline double middle(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// Least-squares line y = intercept + slope * x through added points.
struct LineFit {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    void add(double x, double y) { n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y; }
    double spread() const { return sxx - sx * sx / n; }  // n times the variance of x
    double slope() const { return (sxy - sx * sy / n) / spread(); }
    double intercept(double slope) const { return (sy - slope * sx) / n; }
};

// Occupied stretches of sorted 1D coordinates on a grid, bridging gaps below max_gap (clipping.cpp).
std::vector<std::pair<double, double>> occupied_runs(std::vector<double> u, double cell, double max_gap);

// Share of the cells of [a, b] that hold a point (clipping.cpp).
double covered(const std::vector<double>& u_sorted, double a, double b, double cell);

// A face segment found by RANSAC + clipping.
struct Piece {
    Line line;
    double u0 = 0, u1 = 0;              // along line.dir()
    std::vector<std::uint32_t> points;  // into the slice points
    double rms = 0;
    bool facet = false;  // cut at a bend from a longer run
};

// Positions along a line (sorted) of its inliers, with their index into the slice points.
using Along = std::vector<std::pair<double, std::uint32_t>>;

// Step 1's result: a storey's slice, thinned, and the bands around it that the later steps look at.
struct Slice {
    std::vector<V2> pts;     // slice, thinned, local coordinates
    std::vector<double> hs;  // mean height above the floor of each thinned slice point
    std::vector<V3> low;     // the low band (openings)
    std::vector<V3> top;     // the slice's top 10 cm: walls reach it, cupboards and shelves do not
    std::vector<V3> bottom;  // the slice's bottom 10 cm: what the top is compared with
    std::vector<V3> mid;     // 1.0-1.6 m: doors and windows leave gaps here (the slice runs over their lintels)
    std::vector<V3> above;   // up to 0.6 m above the slice: the wall over a tall door or window
    std::unordered_set<std::uint64_t> floor_cells;  // 10 cm plan cells where the floor was seen

    static std::uint64_t floor_cell(const V2& q) {
        return (std::uint64_t(std::int64_t(std::floor(q.x() / 0.1)) + (1 << 30)) << 32) |
               std::uint64_t(std::int64_t(std::floor(q.y() / 0.1)) + (1 << 30));
    }
    bool floor_at(const V2& q) const { return floor_cells.count(floor_cell(q)) > 0; }

    // Whether the stretch [g0, g1] along a line is open down to the floor (openings.cpp; see there).
    bool open_to_floor(const Line& line, double g0, double g1, bool through, double lo = 0, double hi = 0, double slope = 0) const;
};

// Step 1: the storey's points by height band into `slice` (the slice thinned to one centroid per 5 cm cube);
// returns the slice's points as they are (slice.cpp).
PointCloud slice_storey(const PointCloud& cloud, const StoreyInfo& st, const WallParams& p, Slice& slice);

// Step 1: the floor under each sensor station of the storey, hidden in its blind cone, counted as seen (slice.cpp).
void floor_under_stations(const std::vector<Eigen::Vector3d>& stations, const StoreyInfo& st, const Eigen::Vector3d& origin,
                          Slice& slice);

// One of the faces of a cluster: its pieces' offsets from the reference line, clustered within 7 cm.
struct Face {
    double offset = 0;  // weighted sum, then mean
    std::size_t weight = 0;
    std::vector<std::size_t> pieces;
};

// A cluster's wall in the making (step 6): the line of its largest piece, its lean, the offsets of its outer
// faces, and which pieces are faces of it.
struct WallFit {
    Line L;
    V2 dir;
    V2 leaning = V2::Zero();  // slope, offset of the plane at the floor
    double slope = 0;
    double lo = 0, hi = 0;            // the faces' offsets at the floor, lowest and highest
    std::vector<char> use;            // per piece: a face of this wall
    std::vector<std::size_t> rest;    // members that are no face of it and lie beyond its ends: another wall's
    bool bent = false;                // made of facets of a bent run
    // Offsets are taken at the floor: a leaning wall's slice points lie further in the higher they are.
    double off(const V2& q, double h) const { return L.dist(q) - slope * h; }
    double off3(const V3& q) const { return off(q.head<2>(), q.z()); }
    bool two() const { return hi - lo >= 0.05; }
    // A band point belongs to this wall when it lies between its faces, give or take 5 cm.
    bool on_wall(const V3& q) const {
        const double o = off3(q);
        return o > lo - 0.05 && o < hi + 0.05;
    }
};

// The points of a wall's faces along it (step 6): sorted positions, and their squared distances to their faces.
struct WallExtent {
    std::vector<double> u;
    double ss = 0;
    std::size_t cnt = 0;
};

// What a stretch between two points shows of a wall (step 7; see Extractor::look).
struct Evidence {
    bool sharp = true;     // no even fill on both sides
    bool backed = true;    // points along over half of the stretch
    bool passage = false;  // open to the floor through it, and no wall seen over it
};

// Where each wall started and ended before the junction step moved its ends (a jog: where it was made).
struct WallEnds {
    std::vector<V2> starts, ends;
    void add(const std::vector<WallSegment>& walls, std::size_t from) {
        for (std::size_t i = from; i < walls.size(); ++i) starts.push_back(walls[i].a), ends.push_back(walls[i].b);
    }
};

// The steps of one storey, on its slice, in local coordinates.
struct Extractor : Slice {
    const WallParams& p;
    std::mt19937_64 rng;
    std::vector<double> shortest;  // per wall of cluster(): the length it keeps (less for a bent run's facets and for jambs)

    Extractor(const WallParams& params, std::uint64_t seed) : p(params), rng(seed) {}

    // Step 2 (ransac.cpp): lines of the slice, one after another, each clipped into pieces (step 3).
    std::vector<Piece> ransac();
    // The best of the RANSAC hypotheses on a sample of the points alive, and its score (ransac.cpp).
    struct PartnerGrid;
    std::pair<Line, std::size_t> hypothesise(const std::vector<std::uint32_t>& alive, const std::vector<char>& active,
                                             const PartnerGrid& grid);
    // The inliers among the points alive of the line, refined to them by total least squares (ransac.cpp).
    std::vector<std::uint32_t> refine(Line& best, const std::vector<std::uint32_t>& alive) const;

    // Step 3 (clipping.cpp): a line's inliers into continuous stretches, appended to `pieces`; `release` marks
    // the inliers left to the next facet of a bent wall.
    void clip(const Line& best, const std::vector<std::uint32_t>& in, std::vector<Piece>& pieces, std::vector<char>& release) const;
    // A piece of `line` from inliers [s0, s1) of `along` (clipping.cpp).
    Piece piece_of(const Along& along, std::size_t s0, std::size_t s1, const Line& line, bool cut) const;
    // A stretch long enough to be a wall, one piece per facet between its bends (clipping.cpp).
    void facets(const Line& best, const Along& along, std::size_t s, std::size_t e, std::vector<Piece>& pieces,
                std::vector<char>& release) const;
    // Where a straight run of points along a line bends: cut positions along it (clipping.cpp).
    std::vector<double> bends(const Line& line, const Along& along, std::size_t s, std::size_t e) const;

    // Step 5 (clustering.cpp): pieces into walls, with their openings (step 8); fills `shortest`.
    std::vector<WallSegment> cluster(const std::vector<Piece>& pieces, std::vector<WallOpening>& openings);
    // Pairs of pieces that may be one wall: |sin| of their angle, i, j, closest in direction first.
    std::vector<std::tuple<double, std::size_t, std::size_t>> candidate_pairs(const std::vector<Piece>& pieces) const;

    // Step 5: the floor is seen over a tenth of the strip between lines a and b along [u0, u1] of a (clustering.cpp).
    bool floor_between(const Line& a, const Line& b, double u0, double u1) const;

    // Step 6 (fitting.cpp): the faces of a cluster's wall; nothing for a surface steeper than a wall leans.
    std::optional<WallFit> fit_faces(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members) const;
    // Lean of a wall from vertical: slope and offset at the floor; {0, 0} upright; nothing: too steep (fitting.cpp).
    std::optional<V2> lean(const Line& L, const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, std::size_t ref) const;
    // The members' offsets from the reference line, clustered within 7 cm (fitting.cpp).
    std::vector<Face> offset_faces(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, const WallFit& w,
                                   std::size_t& total) const;
    // Per face: it runs up through the slice's top 10 cm, as a cupboard's front does not (fitting.cpp).
    std::vector<char> reach_top(const std::vector<Piece>& pieces, const std::vector<Face>& faces) const;
    // The faces of the wall, the seen one and its other side: sets w.use, w.lo, w.hi (fitting.cpp).
    void choose_faces(const std::vector<Piece>& pieces, const std::vector<Face>& faces, const std::vector<char>& reaches_top,
                      std::size_t total, WallFit& w) const;
    // Small faces at the wall's faces join it; members beyond its ends go to w.rest (fitting.cpp).
    void small_faces(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, const std::vector<Face>& faces,
                     const std::vector<char>& reaches_top, std::size_t total, WallFit& w) const;
    // The wall's faces' points along it (fitting.cpp).
    WallExtent extent(const std::vector<Piece>& pieces, const std::vector<std::size_t>& members, const WallFit& w) const;
    // Beside at least one side of the wall the slice holds clearly less per area than on its faces (fitting.cpp).
    bool sharp_band(const WallFit& w, const WallExtent& e) const;
    // The wall runs up through the slice's top, as tall furniture does not (fitting.cpp).
    bool runs_up(const WallFit& w, const WallExtent& e) const;
    // The fitted segment, its thickness, lean and quality (fitting.cpp).
    WallSegment segment(const WallFit& w, const WallExtent& e) const;

    // Step 7 (junctions.cpp): ends onto junctions, then dangling pairs met; jogs appended. Returns the walls found before.
    std::size_t junctions(std::vector<WallSegment>& walls) const;
    // What the stretch from `from` to `to` shows of a wall of that thickness (junctions.cpp).
    Evidence look(double thickness, const V2& from, const V2& to) const;
    // The quality of the jogs (walls from `found` on), from the slice's points along them (junctions.cpp).
    void rate_jogs(std::vector<WallSegment>& walls, std::size_t found) const;
    // Wall i of those cluster() found has the minimum length (half of it for facets of a bent wall and for jambs).
    bool long_enough(const std::vector<WallSegment>& walls, std::size_t i) const { return walls[i].length() >= shortest[i]; }

    // Step 8 (openings.cpp): the gaps of a cluster's wall (number `wall`) 1.0-1.6 m above the floor.
    std::vector<WallOpening> wall_openings(const WallFit& w, const WallExtent& e, int wall) const;
    // Openings in the stretches the junction step added to the walls' ends (openings.cpp).
    void openings_on_extensions(const std::vector<WallSegment>& walls, const WallEnds& before, std::vector<WallOpening>& openings) const;

    // Step 9 (doorways.cpp): the doorways that part two scanned faces closed, each a door opening of its wall;
    // walls in line joined. `stations` in local coordinates; none: nothing closes.
    void close_doorways(std::vector<WallSegment>& walls, std::vector<WallOpening>& openings, const std::vector<V2>& stations) const;
};

// Step 7 (junctions.cpp): whether E meets a wall (lies within 10 cm of it) other than walls `skip` and
// `also_skip`; whether segment p0-p1 crosses wall w away from the segment's ends.
bool meets_wall(const std::vector<WallSegment>& walls, const V2& E, std::size_t skip, std::size_t also_skip = std::size_t(-1));
bool crosses(const V2& p0, const V2& p1, const WallSegment& w);

// Step 5 (jambs.cpp): a wall shorter than the minimum length is a doorway's jamb when it lies in line with one of
// the first `count` walls (within the cluster angle, its ends within the two walls' half thicknesses and 10 cm of
// that wall's line) across a gap of 10 cm to `max_doorway`, and an end of it meets another of them (25 cm).
bool in_line_across_a_doorway(const std::vector<WallSegment>& walls, std::size_t count, const WallSegment& s, double angle_deg,
                              double max_doorway);

// Step 9 (doorways.cpp): a wall's free end across a gap to the wall ahead (`other_end` -1, `to` on its line) or
// to another free end in line (`to` that end), `gap` long.
struct Doorway {
    double gap = 0;
    std::size_t wall = 0;
    int end = 0;
    std::size_t other = 0;
    int other_end = -1;
    V2 from = V2::Zero(), to = V2::Zero();
    bool in_line = false;
    // A gap longer than max_doorway across a wall seen in pieces: its empty stretches of a door's width or more
    // (from, to along the way from `from`), the openings there; the rest is wall.
    bool in_pieces = false;
    std::vector<std::pair<double, double>> empty;
};
// The doorways of the walls' free ends (those 10 cm or more from every other wall) up to `max_doorway` long,
// crossing no other wall: an end in line facing back (within 10°, 35 cm aside: a line fitted to one face
// of a wall up to 0.6 m thick beside one fitted between both) or the first wall ahead met
// at 20° or more; closest first, each end once. With the slice's points `seen`, also a gap up to four times
// max_doorway where they show the wall in pieces along it: none of its empty stretches longer than
// max_doorway, two points a metre or more (a corridor's wall far from every station, seen at a grazing angle).
std::vector<Doorway> doorway_candidates(const std::vector<WallSegment>& walls, double max_doorway, const std::vector<V2>* seen = nullptr);
// Per doorway: with all kept ones closed, it parts two spaces of the plan (the walls drawn on a 5 cm grid)
// that each hold a station; dropped ones are left open and the rest tested again. Those marked in `fixed` are
// kept whatever the test says.
std::vector<char> doorways_parting_scanned_spaces(const std::vector<WallSegment>& walls, const std::vector<Doorway>& doorways,
                                                 const std::vector<V2>& stations, const std::vector<char>& fixed = {});

// Step 8 (openings.cpp): openings are measured from a wall's start: follow it where the junction step moved it.
void follow_moved_starts(const std::vector<WallSegment>& walls, const WallEnds& before, std::vector<WallOpening>& openings);

}  // namespace walls::detail
}  // namespace indoormap
