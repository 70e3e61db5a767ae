// Step 8 of the rooms stage: the walls stage's walls, their doors closed, cut a room into parts of at least
// min_part_m2 each: that many rooms. See steps.hpp.
#include "band_plan.hpp"
#include "steps.hpp"

#include <deque>
#include <optional>

namespace indoormap::rooms::detail {

namespace {

// A door opening of the walls closed across the floor: where, and how wide it is.
struct ClosedOpening {
    Eigen::Vector2d a, b;
    double width = 0;
    int z0 = 0, z1 = 0;  // the storey's voxel layers
};

// Whether a wall of the plan other than `skip` runs across direction u (at 60° or more) at q: its line within
// `near` of q (plus half the wall's thickness), q within the wall's length but for `margin(sin)` at each end
// (sin: of the angle between the wall and u).
template <class Margin>
bool wall_across(const FloorPlan& fp, const WallSegment* skip, const Eigen::Vector2d& q, const Eigen::Vector2d& u, double near,
                 Margin margin) {
    constexpr double kCos60 = 0.5;
    for (const auto& w : fp.walls) {
        const double len = w.length();
        if (&w == skip || len <= 0) continue;
        const Eigen::Vector2d d = (w.b - w.a) / len, e = q - w.a;
        const double c = d.dot(u);
        if (std::abs(c) > kCos60) continue;
        const double s = e.dot(d), off = std::abs(e.x() * d.y() - e.y() * d.x()), m = margin(std::sqrt(1 - c * c));
        if (off <= near + w.thickness_m / 2 && s >= m && s <= len - m) return true;
    }
    return false;
}

// Whether a door opening spans a corridor from side to side: at each of its ends a wall of the plan runs
// across its line (at 60° or more) and on to both sides of it by kOn. Partitions on both sides of a corridor
// that lie in line are one wall with the corridor as its "door"; a doorway's jambs, and a room's mouth onto a
// corridor, have no wall going on across the line at one end at least.
bool spans_a_corridor(const FloorPlan& fp, const WallOpening& op) {
    constexpr double kNear = 0.15, kOn = 0.3;  // [m]
    const auto [p0, p1] = opening_ends(fp, op);
    if ((p1 - p0).norm() <= 0) return false;
    const Eigen::Vector2d u = (p1 - p0).normalized();
    const WallSegment* own = &fp.walls[std::size_t(op.wall - 1)];
    auto on_both_sides = [&](double sin) { return kOn / sin; };
    return wall_across(fp, own, p0, u, kNear, on_both_sides) && wall_across(fp, own, p1, u, kNear, on_both_sides);
}

// Whether the free space widens past a door opening's ends on at least one side of its wall (at shoulder
// height, the median over 0.3–1.0 m off the wall's faces, by 0.3 m beyond each end): a doorway between two
// rooms, a room's mouth onto a corridor. Where it is no wider than the opening on both sides, the opening
// spans a corridor from side to side, and closing it would cut the corridor in two.
bool widens_past(const BandPlan& B, const Eigen::Vector2d& origin, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                 double half_thickness) {
    constexpr double kOffFrom = 0.3, kOffTo = 1.0, kBeyond = 0.3;  // [m]
    const double w = (p1 - p0).norm();
    if (w <= 0) return false;
    const Eigen::Vector2d u = (p1 - p0) / w, n(-u.y(), u.x()), mid = (p0 + p1) / 2;
    const double wide = (w + 2 * kBeyond) / B.cell, reach = wide / 2 + 1;
    for (const double side : {1.0, -1.0}) {
        std::vector<double> runs;
        for (double t = half_thickness + kOffFrom; t <= half_thickness + kOffTo + 1e-9; t += B.cell) {
            const Eigen::Vector2d q = (mid + side * t * n - origin) / B.cell - Eigen::Vector2d(0.5, 0.5);
            runs.push_back(B.occupied_at(q.x() + 0.5, q.y() + 0.5)
                               ? 0
                               : B.free_run(q.x(), q.y(), u.x(), u.y(), reach) + B.free_run(q.x(), q.y(), -u.x(), -u.y(), reach));
        }
        std::nth_element(runs.begin(), runs.begin() + std::ptrdiff_t(runs.size() / 2), runs.end());
        if (runs[runs.size() / 2] > wide) return true;
    }
    return false;
}

// The line from a wall's end on along the wall across the free floor, when it meets another wall (at 60° or
// more to it) within 0.6 m–max_width; false otherwise.
bool line_on_to_a_wall(const FloorPlan& fp, const WallSegment& w, bool at_b, const BandPlan& B, const Eigen::Vector2d& origin,
                       double max_width, Eigen::Vector2d& end, Eigen::Vector2d& hit) {
    const double len = w.length();
    if (len <= 0) return false;
    end = at_b ? w.b : w.a;
    const Eigen::Vector2d d = (at_b ? w.b - w.a : w.a - w.b) / len, c0 = (end - origin) / B.cell;
    // From two cells past the end (off the wall's own cells) to the first occupied cell.
    const double width = (B.free_run(c0.x() - 0.5 + d.x() * 2, c0.y() - 0.5 + d.y() * 2, d.x(), d.y(), max_width / B.cell + 1) + 2) * B.cell;
    if (width < 0.6 || width > max_width) return false;
    hit = end + d * width;
    return wall_across(fp, &w, hit, d, 0.15 + B.cell, [](double) { return -0.1; });  // up to 0.1 m past its ends
}

// Whether the line from p0 to p1 has a corridor on one side and a wider space on the other, over the cells of
// the room it crosses at shoulder height (0.3 m off the line or more): a clearance of at most 1.2 × half the
// line's length within 2 m of its middle on one side, and of twice that within 3 m on the other.
bool corridor_beside_a_wider_space(const BandPlan& B, const Eigen::Vector2d& origin, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1) {
    const double half = (p1 - p0).norm() / 2;
    const Eigen::Vector2d u = (p1 - p0).normalized(), n(-u.y(), u.x()), cm = ((p0 + p1) / 2 - origin) / B.cell;
    if (B.occupied_at(cm.x(), cm.y())) return false;
    const std::int32_t room = B.room[std::size_t(int(cm.y())) * std::size_t(B.nx) + std::size_t(int(cm.x()))];
    if (room <= 0) return false;
    float wide[2] = {0, 0}, near[2] = {0, 0};  // per side: the clearance's highest within 3 m, within 2 m
    const int R = int(std::ceil(3.0 / B.cell));
    for (int dy = -R; dy <= R; ++dy)
        for (int dx = -R; dx <= R; ++dx) {
            const int x = int(cm.x()) + dx, y = int(cm.y()) + dy;
            if (x < 0 || y < 0 || x >= B.nx || y >= B.ny) continue;
            const std::size_t c = std::size_t(y) * std::size_t(B.nx) + std::size_t(x);
            const Eigen::Vector2d off = Eigen::Vector2d(dx, dy) * B.cell;
            const double across = off.dot(n), r = off.norm();
            if (!B.free(c) || B.room[c] != room || std::abs(across) < 0.3 || r > 3.0) continue;
            const int k = across > 0 ? 0 : 1;
            wide[k] = std::max(wide[k], B.clearance[c]);
            if (r <= 2.0) near[k] = std::max(near[k], B.clearance[c]);
        }
    for (int k = 0; k < 2; ++k)
        if (near[k] > 0 && near[k] <= 1.2 * half && wide[1 - k] >= 2.0 * half) return true;
    return false;
}

// Where a corridor runs into a wider space with no narrowing and no opening in a wall (a lab's corridor into
// its hall, whose wall stops at the corridor's side): the line from that wall's end on across the corridor to
// its far wall, when it has the corridor on one side and the wider space on the other. At a corridor's turn or
// junction both sides are corridors; at a doorway the line is the door opening, closed already.
std::vector<ClosedOpening> corridor_mouths(const FloorPlan& fp, const BandPlan& B, const Eigen::Vector2d& origin, double max_width) {
    std::vector<ClosedOpening> out;
    for (const auto& w : fp.walls)
        for (const bool at_b : {false, true}) {
            Eigen::Vector2d end, hit;
            if (line_on_to_a_wall(fp, w, at_b, B, origin, max_width, end, hit) && corridor_beside_a_wider_space(B, origin, end, hit))
                out.push_back({end, hit, (hit - end).norm(), 0, 0});
        }
    return out;
}

// Barrier cells of a storey's plan: every wall, its door openings closed (those wider than wall_door_max_m
// left open, but for those up to wall_wide_door_max_m that span no corridor and past which the free space
// widens: `spans_a_corridor`, `widens_past`), and the corridors' mouths (`corridor_mouths`; these two
// appended to `closed_wide`), extended by a voxel at each end and drawn 4-connected so that no diagonal step
// crosses it. The walls seal what the occupancy leaves open along them: where two walls' voxels meet at a
// corner only diagonally, a wall seen in the slice but not below it. (Drawing only the doors and the walls'
// ends found 139 of 168 synth rooms, whole walls 157.) Over the bounding box's columns; empty when the plan
// has no wall. `B`: the storey's plan at shoulder height (null: no wide opening or mouth is closed).
std::vector<char> wall_barrier(const FloorPlan& fp, const Grid& g, const RoomParams& p, const BandPlan* B,
                               std::vector<ClosedOpening>& closed_wide) {
    if (fp.walls.empty()) return {};
    const RoomVolume& V = g.V;
    const double vox = g.vox;
    std::vector<char> barrier(g.plane, 0);
    auto draw = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        const Eigen::Vector2d A = (a - V.origin.head<2>()) / vox, B = (b - V.origin.head<2>()) / vox;
        const int steps = std::max(1, int(std::ceil((B - A).norm() * 4)));
        int px = -1, py = -1;
        for (int s = 0; s <= steps; ++s) {
            const Eigen::Vector2d q = A + (B - A) * (double(s) / steps);
            const int x = int(std::floor(q.x())), y = int(std::floor(q.y()));
            auto mark = [&](int cx, int cy) {
                if (cx < 0 || cy < 0 || cx >= V.nx || cy >= V.ny) return;
                barrier[std::size_t(cy) * std::size_t(V.nx) + std::size_t(cx)] = 1;
            };
            mark(x, y);
            if (px >= 0 && px != x && py != y) mark(x, py);  // close the diagonal step
            px = x, py = y;
        }
    };
    for (std::size_t wi = 0; wi < fp.walls.size(); ++wi) {
        const WallSegment& w = fp.walls[wi];
        const Eigen::Vector2d d = (w.b - w.a).normalized();
        std::vector<std::pair<double, double>> open;
        for (const auto& op : fp.openings) {
            const double width = op.s1 - op.s0;
            if (op.wall != int(wi) + 1 || !op.door || width <= p.wall_door_max_m) continue;
            const auto [a, b] = opening_ends(fp, op);
            if (B && width <= p.wall_wide_door_max_m && !spans_a_corridor(fp, op) &&
                widens_past(*B, V.origin.head<2>(), a, b, w.thickness_m / 2))
                closed_wide.push_back({a, b, width, 0, 0});
            else
                open.push_back({op.s0, op.s1});
        }
        std::sort(open.begin(), open.end());
        double from = -vox;
        for (const auto& [s0, s1] : open) {
            if (s0 > from) draw(w.a + d * from, w.a + d * s0);
            from = std::max(from, s1);
        }
        if (w.length() + vox > from) draw(w.a + d * from, w.a + d * (w.length() + vox));
    }
    if (B && p.wall_wide_door_max_m > p.wall_door_max_m)
        for (const auto& m : corridor_mouths(fp, *B, V.origin.head<2>(), p.wall_wide_door_max_m)) {
            draw(m.a, m.b);
            closed_wide.push_back(m);
        }
    return barrier;
}

// The parts of a room off the barrier (ids from 1 in part_of), their floor areas (columns), and whether each
// is anchored: a part of a space spanning storeys that meets the space beyond the storey's bottom or top layer.
struct RoomParts {
    std::vector<std::size_t> area{0};
    std::vector<char> anchored{0};
};

// The cuts of all storeys, and the scratch they share: part_of / owner_of dense over the volume, allocated
// once and cleared over each room's voxels.
class DoorCuts {
public:
    DoorCuts(const Grid& g, const RoomParams& p, int next)
        : g_(g), p_(p), next_(next), uncut_(next), cut_from_(static_cast<std::size_t>(next)), part_of_(g.N, 0), owner_of_(g.N, 0),
          col_mark_(g.C, 0) {
        std::iota(cut_from_.begin(), cut_from_.end(), 0);
    }
    void cut_storey(const FloorPlan& fp, const StoreyInfo& st, const std::vector<StoreyInfo>& storeys);
    int rejoin_wide_cuts();

private:
    bool on_barrier(std::size_t k) const { return barrier_[std::size_t(g_.V.xy[k % g_.C])] != 0; }
    RoomParts parts_of(int l, const std::vector<std::size_t>& vs, bool spans);
    double widest_cut(const Contact& ct) const;
    void cut_room(int l, const std::vector<std::size_t>& vs, bool spans);

    const Grid& g_;
    const RoomParams& p_;
    int next_, uncut_;
    std::vector<int> cut_from_;  // the room a label was cut from
    Labels part_of_, owner_of_;
    std::vector<char> col_mark_;
    std::vector<std::size_t> touched_;
    // The storey being cut: its barrier, layers, and the layers within 0.4 m above a floor level.
    std::vector<char> barrier_;
    std::vector<ClosedOpening> closed_wide_;  // of all storeys
    int z0_ = 0, z1_ = 0;
    std::vector<char> standing_;
};

// Rooms of this storey by their voxels (of a room spanning storeys, those on this storey). The cut is made in
// 3D: over a room's 2D columns a taller space above a lower room's ceiling would join its two sides.
void DoorCuts::cut_storey(const FloorPlan& fp, const StoreyInfo& st, const std::vector<StoreyInfo>& storeys) {
    const RoomVolume& V = g_.V;
    const double vox = g_.vox;
    const std::size_t C = g_.C;
    z0_ = std::max(0, int((st.z_min - V.origin.z()) / vox)), z1_ = std::min(V.nz - 1, int((st.z_max - V.origin.z()) / vox));
    std::optional<BandPlan> band;
    if (int b0 = 0, b1 = 0; p_.wall_wide_door_max_m > p_.wall_door_max_m && band_layers(V, st, b0, b1)) band = band_plan(V, b0, b1);
    const std::size_t first = closed_wide_.size();
    barrier_ = wall_barrier(fp, g_, p_, band ? &*band : nullptr, closed_wide_);
    for (std::size_t i = first; i < closed_wide_.size(); ++i) closed_wide_[i].z0 = z0_, closed_wide_[i].z1 = z1_;
    if (barrier_.empty()) return;
    const std::vector<char> multi = spanning_storeys(g_, storeys, next_);
    std::map<int, std::vector<std::size_t>> voxels;
    for (int z = z0_; z <= z1_; ++z)
        for (std::size_t c2 = 0; c2 < C; ++c2)
            if (const int l = V.label[std::size_t(z) * C + c2]; l > 0) voxels[l].push_back(std::size_t(z) * C + c2);
    standing_.assign(std::size_t(V.nz), 0);  // voxel layers within 0.4 m above a floor level
    for (double f : st.floors.empty() ? std::vector<double>{st.floor_z} : st.floors)
        for (int z = std::max(0, int(std::floor((f - V.origin.z()) / vox))); z < V.nz && V.origin.z() + z * vox < f + 0.4; ++z)
            standing_[std::size_t(z)] = 1;
    for (auto& [l, vs] : voxels) {
        if (std::none_of(vs.begin(), vs.end(), [&](std::size_t k) { return on_barrier(k); })) continue;
        // A space spanning storeys (a stair well) is cut only in what of it lies on this storey and is not
        // joined to it on another: a corridor its seed reached through the well's door on this storey. Its
        // parts that reach the storey's bottom or top layer and meet the space there stay the space whatever
        // their size.
        cut_room(l, vs, multi[std::size_t(l)] != 0);
    }
}

// Parts: 26-connected components of the room's voxels off the barrier; their floor areas (the columns where
// the part holds free space within 0.4 m above one of the storey's floor levels: space over a cupboard or
// under a sloped ceiling is no floor to stand on).
RoomParts DoorCuts::parts_of(int l, const std::vector<std::size_t>& vs, bool spans) {
    const RoomVolume& V = g_.V;
    const std::size_t C = g_.C;
    RoomParts parts;
    std::deque<std::size_t> queue;
    for (std::size_t v0 : vs) {
        if (part_of_[v0] || on_barrier(v0)) continue;
        const int id = int(parts.area.size());
        std::size_t cols = 0;
        bool anchor = false;
        part_of_[v0] = id;
        queue.push_back(v0);
        while (!queue.empty()) {
            const std::size_t k = queue.front();
            queue.pop_front();
            if (standing_[k / C] && !col_mark_[k % C]) col_mark_[k % C] = 1, touched_.push_back(k % C), ++cols;
            if (const int z = int(k / C); spans && !anchor && (z == z0_ || z == z1_)) {
                const int beyond = z == z0_ ? z0_ - 1 : z1_ + 1;  // the layer under or over the storey
                if (beyond >= 0 && beyond < V.nz)
                    g_.neighbours(k, beyond, beyond, [&](std::size_t n) { anchor = anchor || V.label[n] == l; });
            }
            g_.neighbours(k, z0_, z1_, [&](std::size_t n) {
                if (V.label[n] != l || on_barrier(n) || part_of_[n]) return;
                part_of_[n] = id;
                queue.push_back(n);
            });
        }
        for (std::size_t col : touched_) col_mark_[col] = 0;
        touched_.clear();
        parts.area.push_back(cols);
        parts.anchored.push_back(anchor);
    }
    return parts;
}

void DoorCuts::cut_room(int l, const std::vector<std::size_t>& vs, bool spans) {
    RoomVolume& V = g_.V;
    const RoomParts parts = parts_of(l, vs, spans);
    // Big parts: the space's anchored parts first (one label, the room's), then those of min_part_m2.
    std::vector<int> big_parts;
    for (std::size_t q = 1; q < parts.area.size(); ++q)
        if (parts.anchored[q]) big_parts.push_back(int(q));
    const std::size_t kept = big_parts.size();
    for (std::size_t q = 1; q < parts.area.size(); ++q)
        if (!parts.anchored[q] && double(parts.area[q]) * g_.vox * g_.vox >= p_.min_part_m2) big_parts.push_back(int(q));
    if (big_parts.size() < 2 || (spans && (kept == 0 || kept == big_parts.size()))) {
        for (std::size_t v0 : vs) part_of_[v0] = 0;
        return;
    }
    // Every voxel of the room joins the big part it reaches first (the barrier, small parts).
    std::map<int, int> new_label;
    for (std::size_t q = 0; q < big_parts.size(); ++q) {
        const bool same = q == 0 || q < kept;
        new_label[big_parts[q]] = same ? l : next_++;
        if (!same) cut_from_.push_back(cut_from_[std::size_t(l)]);
    }
    std::deque<std::size_t> queue;
    for (std::size_t v0 : vs)
        if (part_of_[v0] && new_label.count(part_of_[v0])) {
            owner_of_[v0] = part_of_[v0];
            queue.push_back(v0);
        }
    while (!queue.empty()) {
        const std::size_t k = queue.front();
        queue.pop_front();
        g_.neighbours(k, z0_, z1_, [&](std::size_t n) {
            if (V.label[n] != l || owner_of_[n]) return;
            owner_of_[n] = owner_of_[k];
            queue.push_back(n);
        });
    }
    for (std::size_t v0 : vs) {
        if (owner_of_[v0]) V.label[v0] = new_label[owner_of_[v0]];
        part_of_[v0] = owner_of_[v0] = 0;
    }
}

// The width a contact may have and still be a cut at a door: wall_door_max_m, or the widest of the wide
// openings and corridor mouths closed (closed_wide_) that most of the contact lies along (within two voxels).
double DoorCuts::widest_cut(const Contact& ct) const {
    const Eigen::Vector2d to_world = (g_.V.origin - g_.lo).head<2>();  // contacts are in the cloud's local coordinates
    double widest = p_.wall_door_max_m;
    for (const auto& op : closed_wide_) {
        if (op.width <= widest) continue;
        const Eigen::Vector2d ab = op.b - op.a;
        std::size_t along = 0;
        for (const auto& local : ct.pts) {
            const int z = int(std::floor((local.z() - g_.lo.z()) / g_.vox));
            if (z < op.z0 - 1 || z > op.z1 + 1) continue;
            const Eigen::Vector2d q = local.head<2>() + to_world;
            const double s = std::clamp((q - op.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
            along += (q - (op.a + s * ab)).norm() <= 2 * g_.vox;
        }
        if (2 * along > ct.pts.size()) widest = op.width;
    }
    return widest;
}

// Parts of one room whose contact's largest patch is wider than a door (`widest_cut` and two voxels,
// Contact::width: area over height, so a doorway open to the ceiling counts its opening's width) were cut
// where no wall stands (a wall line through open floor: a balcony's edge, a wall extended too far): they are
// one room again. The largest patch, not the whole contact: parts cut at two doors side by side touch at
// both, and parts cut at a door may also touch at a corner far from it, through a gap of a voxel or two.
int DoorCuts::rejoin_wide_cuts() {
    LabelSets sets(static_cast<std::size_t>(next_));
    bool merged = false;
    if (next_ > uncut_)
        for (const auto& [ab, ct] : contacts(g_)) {
            if (cut_from_[std::size_t(ab.first)] != cut_from_[std::size_t(ab.second)]) continue;
            const Contact patch = largest_patch(ct, g_.lo, g_.vox);
            if (patch.width(g_.vox) <= widest_cut(patch) + 2 * g_.vox) continue;
            merged = sets.join(ab.first, ab.second) || merged;
        }
    if (merged) return renumber(g_.V.label, [&](int l) { return sets.find(l); });
    return next_;
}

}  // namespace

// A room the walls cut into parts: the spheres passed an open door, and no closed face holds the room because
// a wall elsewhere was not seen; the room's own occupancy closes the plan there. A cut along a wall the room
// does not cross changes nothing.
int cut_at_wall_doors(const Grid& g, const std::vector<StoreyInfo>& storeys, const std::vector<FloorPlan>& plans,
                      const RoomParams& p, int next) {
    DoorCuts cuts(g, p, next);
    for (const auto& fp : plans) cuts.cut_storey(fp, storeys[std::size_t(fp.storey)], storeys);
    return cuts.rejoin_wide_cuts();
}

}  // namespace indoormap::rooms::detail
