// Where the rooms of the label volume touch (contacts, their extent, their largest patch), and which rooms
// span storeys: what the joining, cutting and door steps of the rooms stage ask. See steps.hpp.
#include "steps.hpp"

#include <Eigen/Dense>

namespace indoormap::rooms::detail {

Contacts contacts(const Grid& g) {
    const RoomVolume& V = g.V;
    Contacts m;
    for (std::size_t k = 0; k < g.N; ++k) {
        const int a = V.label[k];
        if (a == 0) continue;
        const std::size_t col = k % g.C;
        const int z = int(k / g.C);
        for (int axis = 0; axis < 3; ++axis) {
            const std::ptrdiff_t n = g.step_at(col, z, axis == 0, axis == 1, axis == 2);
            if (n < 0) continue;
            const int b2 = V.label[std::size_t(n)];
            if (b2 == 0 || a == b2) continue;
            Contact& ct = m[{std::min(a, b2), std::max(a, b2)}];
            const int x = g.x_of(col), y = g.y_of(col);
            ct.pts.push_back(g.lo + Eigen::Vector3d(x + 0.5 + 0.5 * (axis == 0), y + 0.5 + 0.5 * (axis == 1), z + 0.5 + 0.5 * (axis == 2)) * g.vox);
            ++ct.faces[axis];
        }
    }
    return m;
}

// Per layer, so that a few layers where the fronts also meet beside a jamb do not widen the door.
void extent(const Contact& ct, double vox, double& width, double& height, Eigen::Vector3d& centre, bool per_layer) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& q : ct.pts) mean += q;
    mean /= double(ct.pts.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& q : ct.pts) {
        const Eigen::Vector2d d = (q - mean).head<2>();
        cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    const Eigen::Vector2d axis = es.eigenvectors().col(1);
    std::map<long, std::pair<double, double>> layer;  // extent along the axis per voxel layer (one layer if not per_layer)
    for (const auto& q : ct.pts) {
        const double t = (q - mean).head<2>().dot(axis);
        auto [it, fresh] = layer.try_emplace(per_layer ? long(std::floor(q.z() / vox)) : 0L, t, t);
        it->second.first = std::min(it->second.first, t);
        it->second.second = std::max(it->second.second, t);
    }
    std::vector<double> widths;
    for (const auto& [z, e] : layer) widths.push_back(e.second - e.first);
    std::nth_element(widths.begin(), widths.begin() + std::ptrdiff_t(widths.size() / 2), widths.end());
    // The faces' own size; per layer also the jambs' voxels, which hold returns and are on average half
    // open on each side (a door's faces span only its wholly free voxels).
    width = widths[widths.size() / 2] + (per_layer ? 2 : 1) * vox;
    height = ct.height(vox);
    centre = mean;
}

// The door, where two rooms also touch through gaps of a sparsely seen wall elsewhere along it.
Contact largest_patch(const Contact& ct, const Eigen::Vector3d& lo, double vox) {
    const std::size_t n = ct.pts.size();
    LabelSets sets(n);
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;  // face centres by voxel
    auto at = [&](std::size_t i, int k) { return int(std::floor((ct.pts[i][k] - lo[k]) / vox)); };
    for (std::size_t i = 0; i < n; ++i) cells[cell_key(at(i, 0), at(i, 1), at(i, 2))].push_back(i);
    for (std::size_t i = 0; i < n; ++i)
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    auto it = cells.find(cell_key(at(i, 0) + dx, at(i, 1) + dy, at(i, 2) + dz));
                    if (it == cells.end()) continue;
                    for (std::size_t j : it->second)
                        if (j > i && (ct.pts[i] - ct.pts[j]).norm() < 1.01 * vox) sets.join(int(i), int(j));
                }
    std::vector<std::size_t> size(n, 0);
    for (std::size_t i = 0; i < n; ++i) ++size[std::size_t(sets.find(int(i)))];
    const std::size_t best = std::size_t(std::max_element(size.begin(), size.end()) - size.begin());
    Contact patch;
    for (std::size_t i = 0; i < n; ++i) {
        if (std::size_t(sets.find(int(i))) != best) continue;
        patch.pts.push_back(ct.pts[i]);
        // A face's centre lies on a voxel boundary along the axis it faces, mid-voxel along the other two.
        for (int k = 0; k < 3; ++k) {
            const double u = (ct.pts[i][k] - lo[k]) / vox;
            if (std::abs(u - std::round(u)) < 0.25) ++patch.faces[k];
        }
    }
    return patch;
}

// On a storey, a room holds 10 % of its voxels or 20 m³ (a 2 by 3.5 m well 3 m high): a well whose seed
// reached a corridor and its rooms is a tenth of them on the other storeys, and taken for a room of the
// corridor's storey it was cut into one room per storey.
std::vector<char> spanning_storeys(const Grid& g, const std::vector<StoreyInfo>& storeys, int next, std::vector<int>* main) {
    const RoomVolume& V = g.V;
    std::vector<std::map<int, std::size_t>> by_storey(static_cast<std::size_t>(next));
    for (int z = 0; z < V.nz; ++z) {
        const int st = storey_of(storeys, V.origin.z() + (z + 0.5) * g.vox);
        for (std::size_t k = std::size_t(z) * g.C; k < std::size_t(z + 1) * g.C; ++k)
            if (V.label[k] > 0) ++by_storey[std::size_t(V.label[k])][st];
    }
    std::vector<char> multi(static_cast<std::size_t>(next), 0);
    for (int l = 1; l < next; ++l) {
        std::size_t total = 0, big = 0;
        for (const auto& [st, n] : by_storey[std::size_t(l)]) total += n;
        for (const auto& [st, n] : by_storey[std::size_t(l)]) big += on_storey(n, total, g.vox);
        multi[std::size_t(l)] = big > 1;
    }
    if (main) {
        main->assign(static_cast<std::size_t>(next), -1);
        for (int l = 1; l < next; ++l) {
            std::size_t most = 0;
            for (const auto& [st, n] : by_storey[std::size_t(l)])
                if (n > most) most = n, (*main)[std::size_t(l)] = st;
        }
    }
    return multi;
}

}  // namespace indoormap::rooms::detail
