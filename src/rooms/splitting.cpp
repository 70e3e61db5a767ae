// Steps 6 and 6a of the rooms stage: rooms split at passages narrower than a door that the given door width
// let the spheres through, and, with the walls' plans, joined at passages wider than a door leaf. See
// steps.hpp.
#include "steps.hpp"

namespace indoormap::rooms::detail {

namespace {

// The seeds (1..n) that fall into each room, each seed in the room that holds most of its voxels.
std::map<int, std::vector<int>> seeds_of_rooms(const Labels& room, const Labels& seed, int n) {
    std::vector<std::map<int, std::size_t>> in_room(static_cast<std::size_t>(n) + 1);
    for (std::size_t k = 0; k < seed.size(); ++k)
        if (seed[k] > 0 && room[k] > 0) ++in_room[std::size_t(seed[k])][room[k]];
    std::map<int, std::vector<int>> seeds_of_room;
    for (int sd = 1; sd <= n; ++sd) {
        if (in_room[std::size_t(sd)].empty()) continue;
        auto best = std::max_element(in_room[std::size_t(sd)].begin(), in_room[std::size_t(sd)].end(),
                                     [](const auto& a, const auto& b2) { return a.second < b2.second; });
        seeds_of_room[best->first].push_back(sd);
    }
    return seeds_of_room;
}

}  // namespace

// Seeds at wider door thresholds that fall in one room mean it holds a door-narrow passage the given width
// let the spheres through. Each room to split is re-grown over its own voxels only (a list, in increasing
// order, and one scratch label volume cleared over them after each).
int split_at_narrower_passages(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, int next) {
    Labels& label = g.V.label;
    const std::size_t N = g.N;
    Labels sub;
    for (double w = p.door_width_m + 0.1; w <= p.max_door_width_m + 1e-9; w += 0.1) {
        const Seeds seeds = seed_rooms(g, dist, unseen, p, w);
        const Labels& seed = seeds.label;
        const int n = seeds.count;
        if (n < 2) continue;
        const std::map<int, std::vector<int>> seeds_of_room = seeds_of_rooms(label, seed, n);
        std::vector<int> slot(static_cast<std::size_t>(next), -1);  // room -> its voxel list below
        std::vector<std::vector<std::uint32_t>> voxels_of;
        for (const auto& [room, sds] : seeds_of_room)
            if (sds.size() >= 2) slot[std::size_t(room)] = int(voxels_of.size()), voxels_of.emplace_back();
        if (voxels_of.empty()) continue;
        for (std::size_t k = 0; k < N; ++k)
            if (label[k] > 0 && slot[std::size_t(label[k])] >= 0) voxels_of[std::size_t(slot[std::size_t(label[k])])].push_back(std::uint32_t(k));
        if (sub.empty()) sub.assign(N, 0);
        for (const auto& [room, sds] : seeds_of_room) {
            if (sds.size() < 2) continue;
            const std::vector<std::uint32_t>& vs = voxels_of[std::size_t(slot[std::size_t(room)])];
            std::map<int, int> id;
            for (std::size_t i = 0; i < sds.size(); ++i) id[sds[i]] = i == 0 ? room : next++;
            for (const std::uint32_t k : vs)
                if (seed[k] > 0 && id.count(seed[k])) sub[k] = id[seed[k]];
            grow(g, dist, sub, room, &vs);
            for (const std::uint32_t k : vs) {
                if (sub[k] > 0) label[k] = sub[k];
                sub[k] = 0;
            }
        }
    }
    return next;
}

// A seed at max_door_width_m that holds at least τ of free space in each of two rooms shows a passage wider
// than an interior door between them, which the given width kept the spheres out of (an open hall between a
// corridor and a living room). With 6., the rooms no longer depend on a door width above the leaf's. Only
// with the plans: a seed at the leaf width also spills past doors of the rooms the given width grew, and the
// walls' door cuts (8.) part what that joins at a wall; without them nothing would.
void join_at_wide_passages(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, int next) {
    Labels& label = g.V.label;
    const double vox = g.vox;
    const Seeds seeds = seed_rooms(g, dist, unseen, p, p.max_door_width_m);
    const Labels& seed = seeds.label;
    std::map<std::pair<int, int>, std::size_t> in_room;  // (seed, room) -> voxels
    for (std::size_t k = 0; k < g.N; ++k)
        if (seed[k] > 0 && label[k] > 0) ++in_room[{seed[k], label[k]}];
    const double min_voxels = p.min_volume_m3 / (vox * vox * vox);
    std::vector<int> first(static_cast<std::size_t>(seeds.count) + 1, 0);  // per seed: the first room it holds τ of
    LabelSets sets(static_cast<std::size_t>(next));
    for (const auto& [sr, count] : in_room) {
        if (double(count) < min_voxels) continue;
        int& f = first[std::size_t(sr.first)];
        if (f == 0) f = sr.second;
        else sets.join(f, sr.second);
    }
    for (auto& l : label)
        if (l > 0) l = sets.find(l);
}

}  // namespace indoormap::rooms::detail
