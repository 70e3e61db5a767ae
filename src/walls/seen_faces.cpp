// Room faces a sensor saw into: a face whose inside holds no point between the storey's floor and ceiling is
// the inside of a solid block (a thick wall's core between its two faces, a shaft, a massive core the rooms
// are built around) that the walls happen to enclose, not a room. See steps.hpp.
#include "steps.hpp"

#include "indoormap/core/geometry2d.hpp"

#include <cmath>

namespace indoormap {

void keep_seen_faces(std::vector<RoomFace>& faces, const PointCloud& cloud, const StoreyInfo& st) {
    if (faces.empty() || cloud.empty()) return;
    // Occupied 0.2 m cells of the storey's points (world coordinates), over the faces' bounding box.
    constexpr double cell = 0.2, margin = 0.35, min_seen_m2 = 0.25;
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto& f : faces)
        for (const auto& q : f.ring) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    const int nx = int(std::ceil((hi.x() - lo.x()) / cell)) + 1, ny = int(std::ceil((hi.y() - lo.y()) / cell)) + 1;
    std::vector<std::uint8_t> seen(std::size_t(nx) * std::size_t(ny), 0);
    const double z0 = st.floor_z - 0.1, z1 = std::max(st.ceiling_z, st.floor_z + 1.0) + 0.1;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d q = cloud.world(i);
        if (q.z() < z0 || q.z() > z1) continue;
        const int x = int(std::floor((q.x() - lo.x()) / cell)), y = int(std::floor((q.y() - lo.y()) / cell));
        if (x >= 0 && y >= 0 && x < nx && y < ny) seen[std::size_t(y) * std::size_t(nx) + std::size_t(x)] = 1;
    }
    // A face is kept when cells of its inside farther than `margin` from its walls (the points of a wall and
    // of the rooms beside it lie within a wall's half thickness of its line) hold points over min_seen_m2, or
    // over half of that inside (a WC of 1 m²). The core of a thick wall has no such inside.
    std::vector<RoomFace> kept;
    for (auto& f : faces) {
        Eigen::Vector2d flo(1e300, 1e300), fhi(-1e300, -1e300);
        for (const auto& q : f.ring) flo = flo.cwiseMin(q), fhi = fhi.cwiseMax(q);
        std::size_t n = 0, inside = 0;
        for (int y = std::max(0, int((flo.y() - lo.y()) / cell)); y < std::min(ny, int((fhi.y() - lo.y()) / cell) + 1); ++y)
            for (int x = std::max(0, int((flo.x() - lo.x()) / cell)); x < std::min(nx, int((fhi.x() - lo.x()) / cell) + 1); ++x) {
                const Eigen::Vector2d c = lo + Eigen::Vector2d(x + 0.5, y + 0.5) * cell;
                if (!f.contains(c) || distance_to_edges(f.ring, c) < margin) continue;
                if (std::any_of(f.holes.begin(), f.holes.end(), [&](const auto& h) { return distance_to_edges(h, c) < margin; })) continue;
                ++inside;
                n += seen[std::size_t(y) * std::size_t(nx) + std::size_t(x)];
            }
        if (n > 0 && (double(n) * cell * cell >= min_seen_m2 || 2 * n >= inside)) kept.push_back(std::move(f));
    }
    faces = std::move(kept);
}

}  // namespace indoormap
