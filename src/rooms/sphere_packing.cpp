// Steps 3 and 4 of the rooms stage: inner-sphere packing above the door threshold, the sphere graph and its
// connected components, the seed rooms. See steps.hpp.
#include "steps.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>
#include <tbb/parallel_sort.h>

namespace indoormap::rooms::detail {

SpherePacking pack_spheres(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, double w) {
    const RoomVolume& V = g.V;
    const std::size_t N = g.N;
    const double vox = g.vox;
    const double r_min = std::max(vox, p.min_sphere_m);
    const double thr = w / 2;
    std::vector<std::uint32_t> cand;
    for (std::size_t i = 0; i < N; ++i)
        if (V.state[i] == 1 && dist[i] > thr + r_min && (unseen.empty() || !unseen[i])) cand.push_back(std::uint32_t(i));
    tbb::parallel_sort(cand.begin(), cand.end(), [&](std::uint32_t a, std::uint32_t b2) {
        return dist[a] != dist[b2] ? dist[a] > dist[b2] : a < b2;
    });
    SpherePacking out;
    std::vector<Sphere>& spheres = out.spheres;
    std::vector<char> covered(N, 0);
    const double max_r = cand.empty() ? 0.0 : dist[cand.front()] - thr;
    const double hcell = out.hcell = std::max(2 * max_r, vox);
    // Largest first from one sorted list; voxels inside placed spheres are skipped, like the paper's
    // erase-and-re-sort but without re-sorting.
    for (std::uint32_t v : cand) {
        if (covered[v]) continue;
        const double r = dist[v] - thr;
        if (r <= r_min) break;
        const Eigen::Vector3d q = g.centre_of(v);
        bool reject = false;
        out.near(q, [&](std::uint32_t j) {
            const double d = (spheres[j].c - q).norm();
            if (d < r + spheres[j].r && (r + spheres[j].r - d) / std::min(r, spheres[j].r) > p.overlap) reject = true;
        });
        covered[v] = 1;
        if (reject) continue;
        const std::uint32_t id = std::uint32_t(spheres.size());
        spheres.push_back({q, r});
        out.hash[cell_key(int(std::floor(q.x() / hcell)), int(std::floor(q.y() / hcell)), int(std::floor(q.z() / hcell)))].push_back(id);
        int cx, cy, cz;
        g.cell(q, cx, cy, cz);
        const int R = int(std::ceil(r / vox));
        for (int z = std::max(0, cz - R); z <= std::min(V.nz - 1, cz + R); ++z)
            for (int y = std::max(0, cy - R); y <= std::min(V.ny - 1, cy + R); ++y)
                for (int x = std::max(0, cx - R); x <= std::min(V.nx - 1, cx + R); ++x)
                    if (double((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz)) * vox * vox <= r * r && V.stored(x, y))
                        covered[V.index(x, y, z)] = 1;
    }
    return out;
}

Seeds sphere_graph_seeds(const Grid& g, const SpherePacking& packing, const RoomParams& p) {
    const RoomVolume& V = g.V;
    const std::size_t N = g.N;
    const double vox = g.vox;
    const std::vector<Sphere>& spheres = packing.spheres;
    Seeds out;
    out.spheres = spheres.size();
    // Sphere graph: an edge where two spheres overlap; its connected components are the seed rooms.
    using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
    Graph graph(spheres.size());
    for (std::uint32_t i = 0; i < spheres.size(); ++i)
        packing.near(spheres[i].c, [&](std::uint32_t j) {
            if (j > i && (spheres[j].c - spheres[i].c).norm() < spheres[i].r + spheres[j].r) boost::add_edge(i, j, graph);
        });
    std::vector<int> comp(spheres.size());
    const int ncomp = spheres.empty() ? 0 : boost::connected_components(graph, comp.data());
    Labels& seed = out.label;
    seed.assign(N, 0);
    std::vector<std::size_t> comp_voxels(static_cast<std::size_t>(ncomp), 0);
    for (std::uint32_t i = 0; i < spheres.size(); ++i) {
        int cx, cy, cz;
        g.cell(spheres[i].c, cx, cy, cz);
        const double r = spheres[i].r;
        const int R = int(std::ceil(r / vox));
        for (int z = std::max(0, cz - R); z <= std::min(V.nz - 1, cz + R); ++z)
            for (int y = std::max(0, cy - R); y <= std::min(V.ny - 1, cy + R); ++y)
                for (int x = std::max(0, cx - R); x <= std::min(V.nx - 1, cx + R); ++x) {
                    if (!V.stored(x, y)) continue;
                    const std::size_t k = V.index(x, y, z);
                    if (V.state[k] == 1 && seed[k] == 0 &&
                        double((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz)) * vox * vox <= r * r) {
                        seed[k] = comp[i] + 1;
                        ++comp_voxels[std::size_t(comp[i])];
                    }
                }
    }
    // Components under τ are dropped; the others are numbered 1.. in order of their first voxel.
    std::vector<int> remap(static_cast<std::size_t>(ncomp) + 1, 0);
    int n = 0;
    for (std::size_t k = 0; k < N; ++k) {
        const int l = seed[k];
        if (l == 0) continue;
        if (remap[std::size_t(l)] == 0)
            remap[std::size_t(l)] = double(comp_voxels[std::size_t(l - 1)]) * vox * vox * vox >= p.min_volume_m3 ? ++n : -1;
        seed[k] = std::max(0, remap[std::size_t(l)]);
    }
    out.count = n;
    return out;
}

Seeds seed_rooms(const Grid& g, const Clearance& dist, const UnseenVoxels& unseen, const RoomParams& p, double w) {
    return sphere_graph_seeds(g, pack_spheres(g, dist, unseen, p, w), p);
}

}  // namespace indoormap::rooms::detail
