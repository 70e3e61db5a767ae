// Steps 6b and 9 of the rooms stage: rooms that touch over more than a door's area, or lie on each other, are
// one; a room too small to be one joins the room it touches most. See steps.hpp.
#include "steps.hpp"

namespace indoormap::rooms::detail {

// Rooms of one storey that touch over more than a door's area (merge_contact_m2) are one room: pieces of a
// corridor whose sphere chain broke at a pinch. The growth's fronts meet at the narrowest place between two
// seeds, so two real rooms meet at their door. A space spanning storeys and a room of one storey stay apart
// however widely they touch side by side (a gallery beside a double-height room's void, a room whose thin wall
// to the void the rays carved); two spaces spanning storeys that touch over more than a square metre are one
// (a stair well whose chain broke under a flight: the halves meet along the flight, not at a door). Two rooms
// of which one lies on the other over more than a square metre of horizontal faces are one, whatever their
// storeys: a well's pieces cut at a landing (a door's fronts meet horizontally under its lintel over a few
// tenths of a square metre; a floor slab parts the rooms of two storeys).
// Rooms of one storey are joined only with the walls stage's plans: a room whose seed reached through its
// door into a corridor piece without a seed of its own touches the next piece widely, and only the door cuts
// of step 8 part the two again.
int join_touching_rooms(const Grid& g, const std::vector<StoreyInfo>& storeys, const RoomParams& p, bool with_walls, int next) {
    const double vox = g.vox;
    std::vector<int> main;
    const std::vector<char> multi = spanning_storeys(g, storeys, next, &main);
    LabelSets sets(static_cast<std::size_t>(next));
    bool merged = false;
    for (const auto& [ab, ct] : contacts(g)) {
        const bool ma = multi[std::size_t(ab.first)], mb = multi[std::size_t(ab.second)];
        // One above the other (a well, a void): over a square metre of horizontal faces, between rooms mostly
        // on two storeys or, on one storey, with more horizontal faces than vertical ones. Fronts that meet at
        // a door in sparsely seen space meet over a ragged surface whose steps are horizontal faces too: at
        // 0.05 m voxels, a square metre of them beside two of vertical ones. (A well's pieces meet along its
        // flight as much as at a landing, so between storeys the share is not asked.)
        const bool stacked = ct.faces[2] * vox * vox > 1.0 &&
                             (main[std::size_t(ab.first)] != main[std::size_t(ab.second)] || ct.faces[2] > ct.faces[0] + ct.faces[1]);
        if (!stacked && (ma != mb || (!ma && !with_walls) || ct.area(vox) <= (ma ? 1.0 : p.merge_contact_m2))) continue;
        merged = sets.join(ab.first, ab.second) || merged;
    }
    if (merged) next = renumber(g.V.label, [&](int l) { return sets.find(l); });
    return next;
}

// A pocket under a landing or a table that kept a seed.
int join_small_rooms(const Grid& g, const RoomParams& p, int next) {
    const double vox = g.vox;
    std::vector<std::size_t> size(static_cast<std::size_t>(next), 0);
    for (const auto l : g.V.label)
        if (l > 0) ++size[std::size_t(l)];
    std::map<int, std::pair<double, int>> best;  // small room -> (contact area, neighbour)
    for (const auto& [ab, ct] : contacts(g))
        for (const auto& [a, b2] : {ab, std::pair{ab.second, ab.first}}) {
            if (double(size[std::size_t(a)]) * vox * vox * vox >= p.min_room_m3) continue;
            auto& bst = best[a];
            if (ct.area(vox) > bst.first) bst = {ct.area(vox), b2};
        }
    if (!best.empty()) {
        LabelSets sets(static_cast<std::size_t>(next));
        for (const auto& [a, nb] : best) sets.join(a, nb.second);
        next = renumber(g.V.label, [&](int l) { return sets.find(l); });
    }
    return next;
}

}  // namespace indoormap::rooms::detail
