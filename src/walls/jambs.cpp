// Step 5, the jambs: a wall shorter than the minimum length (down to half of it, as fragments are) stays where
// it is a doorway's jamb. Real floor plans have stretches of 0.5-1 m between a doorway and a corner or between
// two doors; dropping them leaves the corner wall's end free, and the doorway step then closes the wrong gap
// (across the corridor instead of the room's door).
// A cupboard's side or a shelf's front stands on its own in a room; a jamb lies in line with the wall it belongs to,
// a doorway's width away, and meets another wall at its other end (the corner or the partition behind it).
#include "steps.hpp"

#include "indoormap/core/geometry2d.hpp"

namespace indoormap::walls::detail {

namespace {

const double face_alone_thickness_m = 0.2;  // a wall seen from one side only: its other face as far as a common wall's
const double in_line_m = 0.1;               // the ends' offset from the line beyond the half thicknesses
const double min_gap_m = 0.1;               // shorter gaps are the same wall's
const double meets_m = 0.25;                // an end this close to a wall meets it (a face ends at the other wall's face)

double half_thickness(const WallSegment& w) { return (w.thickness_m > 0 ? w.thickness_m : face_alone_thickness_m) / 2; }

}  // namespace

bool in_line_across_a_doorway(const std::vector<WallSegment>& walls, std::size_t count, const WallSegment& s, double angle_deg,
                              double max_doorway) {
    const V2 ds = (s.b - s.a).normalized();
    if (!ds.allFinite() || !(max_doorway > 0)) return false;
    for (std::size_t i = 0; i < count && i < walls.size(); ++i) {
        const WallSegment& w = walls[i];
        const double len = w.length();
        if (len < 1e-9) continue;
        const V2 d = (w.b - w.a) / len, n(-d.y(), d.x());
        if (std::abs(d.x() * ds.y() - d.y() * ds.x()) > std::sin(angle_deg * M_PI / 180)) continue;
        const double off = half_thickness(w) + half_thickness(s) + in_line_m;
        if (std::abs(n.dot(s.a - w.a)) > off || std::abs(n.dot(s.b - w.a)) > off) continue;
        const double u0 = std::min(d.dot(s.a - w.a), d.dot(s.b - w.a)), u1 = std::max(d.dot(s.a - w.a), d.dot(s.b - w.a));
        const double gap = std::max(u0 - len, -u1);
        if (gap < min_gap_m || gap > max_doorway) continue;
        for (std::size_t k = 0; k < count && k < walls.size(); ++k)
            if (k != i && std::min(distance_to_segment(s.a, walls[k].a, walls[k].b), distance_to_segment(s.b, walls[k].a, walls[k].b)) <= meets_m)
                return true;
    }
    return false;
}

}  // namespace indoormap::walls::detail
