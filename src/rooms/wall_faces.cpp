// Step 7 of the rooms stage: the walls stage's closed room faces split the rooms that span two of them, and
// rooms of one face that touch widely are one. See steps.hpp and include/indoormap/rooms/rooms.hpp.
#include "steps.hpp"

#include <tuple>

namespace indoormap::rooms::detail {

namespace {

// A room's part in one face of one storey's plan: (room, storey, face).
using PartKey = std::tuple<int, int, int>;

// The parts of the rooms, each a new label (from 1) of the voxels it holds in `relabel` (0: in no part).
struct FaceParts {
    std::map<PartKey, int> id;
    std::vector<PartKey> key{{0, 0, 0}};
    Labels relabel;
};

// Per column of the bounding box, the face of the plan (1..) whose ring holds its centre; 0 none.
std::vector<std::int32_t> face_columns(const FloorPlan& fp, const Grid& g) {
    const RoomVolume& V = g.V;
    const double vox = g.vox;
    std::vector<std::int32_t> face(g.plane, 0);
    for (std::size_t f = 0; f < fp.faces.size(); ++f) {
        Eigen::Vector2d fmin = fp.faces[f].ring[0], fmax = fmin;
        for (const auto& q : fp.faces[f].ring) fmin = fmin.cwiseMin(q), fmax = fmax.cwiseMax(q);
        const int x0 = std::max(0, int((fmin.x() - V.origin.x()) / vox)), x1 = std::min(V.nx - 1, int((fmax.x() - V.origin.x()) / vox));
        const int y0 = std::max(0, int((fmin.y() - V.origin.y()) / vox)), y1 = std::min(V.ny - 1, int((fmax.y() - V.origin.y()) / vox));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const Eigen::Vector2d q = V.origin.head<2>() + Eigen::Vector2d(x + 0.5, y + 0.5) * vox;
                auto& cellf = face[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)];
                if (!cellf && fp.faces[f].contains(q)) cellf = int(f) + 1;
            }
    }
    return face;
}

// The parts of the rooms of one storey (those spanning storeys left whole), where its plan's faces cover its
// rooms: most of their voxels lie inside a face.
void storey_parts(const Grid& g, const FloorPlan& fp, const StoreyInfo& st, const std::vector<char>& multi, FaceParts& parts) {
    const RoomVolume& V = g.V;
    const std::size_t C = g.C;
    const std::vector<std::int32_t> face = face_columns(fp, g);
    const int z0 = std::max(0, int((st.z_min - V.origin.z()) / g.vox)), z1 = std::min(V.nz - 1, int((st.z_max - V.origin.z()) / g.vox));
    std::size_t in = 0, all = 0;
    for (int z = z0; z <= z1; ++z)
        for (std::size_t c2 = 0; c2 < C; ++c2) {
            const int l = V.label[std::size_t(z) * C + c2];
            if (l <= 0 || multi[std::size_t(l)]) continue;
            ++all;
            in += face[std::size_t(V.xy[c2])] > 0;
        }
    if (all == 0 || double(in) < 0.7 * double(all)) return;
    for (int z = z0; z <= z1; ++z)
        for (std::size_t c2 = 0; c2 < C; ++c2) {
            const std::size_t k = std::size_t(z) * C + c2;
            const int l = V.label[k], f = face[std::size_t(V.xy[c2])];
            if (l <= 0 || multi[std::size_t(l)] || f == 0) continue;
            auto [it, fresh] = parts.id.try_emplace({l, fp.storey, f}, int(parts.key.size()));
            if (fresh) parts.key.push_back({l, fp.storey, f});
            parts.relabel[k] = it->second;
        }
}

// The volume's labels become the parts: parts smaller than a room (under 1 m² of floor), and a room's voxels
// outside every face, go to the room's largest part; rooms without parts keep their label, moved past the
// parts. Returns where those labels start.
int labels_of_parts(const Grid& g, const FaceParts& parts) {
    RoomVolume& V = g.V;
    const std::size_t C = g.C;
    const auto& part_key = parts.key;
    std::vector<std::size_t> part_voxels(part_key.size(), 0), part_columns(part_key.size(), 0);
    std::vector<std::size_t> last_column(part_key.size(), C);  // a part's columns counted once each
    for (std::size_t col = 0; col < C; ++col)
        for (int z = 0; z < V.nz; ++z) {
            const int q = parts.relabel[std::size_t(z) * C + col];
            if (q <= 0) continue;
            ++part_voxels[std::size_t(q)];
            if (last_column[std::size_t(q)] != col) last_column[std::size_t(q)] = col, ++part_columns[std::size_t(q)];
        }
    std::map<int, int> largest;  // room -> part
    for (std::size_t q = 1; q < part_key.size(); ++q) {
        const int l = std::get<0>(part_key[q]);
        if (!largest.count(l) || part_voxels[q] > part_voxels[std::size_t(largest[l])]) largest[l] = int(q);
    }
    std::vector<int> target(part_key.size());
    for (std::size_t q = 1; q < part_key.size(); ++q)
        target[q] = double(part_columns[q]) * g.vox * g.vox < 1.0 ? largest[std::get<0>(part_key[q])] : int(q);
    const int base = int(part_key.size());
    for (std::size_t k = 0; k < g.N; ++k) {
        const int l = V.label[k];
        if (l <= 0) continue;
        if (parts.relabel[k] > 0) V.label[k] = target[std::size_t(parts.relabel[k])];
        else V.label[k] = largest.count(l) ? largest[l] : base + l;
    }
    return base;
}

// Rooms of one face touching over more than a doorway's width (face_join_m) are one room: a corridor that
// packing cut into pieces. A narrower contact may be a doorway without a leaf between two rooms of an open
// plan, in a face that no wall closes (the apartment's hall and the room it opens into, 0.93 m).
// Joined parts are measured again as one: three pieces meeting at one cut of the corridor (two of them side by
// side, each touching the third over part of the corridor's width) touch the third over the whole width once
// the two are one. A group is named by its smallest part, of the same face. Returns the next label.
int join_parts_of_a_face(const Grid& g, const RoomParams& p, const FaceParts& parts, int base, int next) {
    Labels& label = g.V.label;
    LabelSets sets(std::size_t(base + next));  // labels are parts (< base) and base + untouched rooms
    for (bool joined = true; joined;) {
        joined = false;
        for (const auto& [ab, ct] : contacts(g)) {
            const int a = ab.first, b2 = ab.second;
            if (a >= base || b2 >= base) continue;
            const auto &ka = parts.key[std::size_t(a)], &kb = parts.key[std::size_t(b2)];
            if (std::get<1>(ka) != std::get<1>(kb) || std::get<2>(ka) != std::get<2>(kb)) continue;
            double width = 0, height = 0;
            Eigen::Vector3d centre;
            extent(ct, g.vox, width, height, centre);
            if (width <= std::max(p.max_door_width_m, p.face_join_m)) continue;
            joined = sets.join(a, b2) || joined;
        }
        if (joined)
            for (auto& l : label)
                if (l > 0) l = sets.find(l);
    }
    return renumber(label, [&](int l) { return sets.find(l); });
}

}  // namespace

int split_at_wall_faces(const Grid& g, const std::vector<StoreyInfo>& storeys, const std::vector<FloorPlan>& plans,
                        const RoomParams& p, int next) {
    const std::vector<char> multi = spanning_storeys(g, storeys, next);
    FaceParts parts;
    parts.relabel.assign(g.N, 0);
    for (const auto& fp : plans)
        if (!fp.faces.empty()) storey_parts(g, fp, storeys[std::size_t(fp.storey)], multi, parts);
    if (parts.key.size() <= 1) return next;
    const int base = labels_of_parts(g, parts);
    return join_parts_of_a_face(g, p, parts, base, next);
}

}  // namespace indoormap::rooms::detail
