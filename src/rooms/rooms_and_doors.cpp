// Step 10 of the rooms stage: the rooms (centroid, extent, volume, floor area, storeys), a door where two rooms
// touch, and the room of every input point. See steps.hpp.
#include "steps.hpp"

#include <tbb/parallel_for.h>

namespace indoormap::rooms::detail {

void describe_rooms(const Grid& g, const std::vector<StoreyInfo>& storeys, int next, std::vector<RoomInfo>& rooms) {
    const RoomVolume& V = g.V;
    const double vox = g.vox;
    const std::size_t C = g.C;
    rooms.resize(std::size_t(next - 1));
    std::vector<std::size_t> count(static_cast<std::size_t>(next), 0);
    std::vector<std::vector<char>> column(static_cast<std::size_t>(next));
    for (int l = 1; l < next; ++l) {
        rooms[std::size_t(l - 1)].id = l;
        rooms[std::size_t(l - 1)].z_min = 1e300;
        rooms[std::size_t(l - 1)].z_max = -1e300;
        column[std::size_t(l)].assign(C, 0);
    }
    std::vector<std::map<int, std::size_t>> per_storey(static_cast<std::size_t>(next));
    for (std::size_t k = 0; k < g.N; ++k) {
        const int l = V.label[k];
        if (l <= 0) continue;
        RoomInfo& r = rooms[std::size_t(l - 1)];
        const std::size_t col = k % C;
        const Eigen::Vector3d q = V.origin + Eigen::Vector3d(g.x_of(col) + 0.5, g.y_of(col) + 0.5, double(k / C) + 0.5) * vox;
        r.centroid += q;
        r.z_min = std::min(r.z_min, q.z() - vox / 2);
        r.z_max = std::max(r.z_max, q.z() + vox / 2);
        ++count[std::size_t(l)];
        column[std::size_t(l)][col] = 1;
        ++per_storey[std::size_t(l)][storey_of(storeys, q.z())];
    }
    for (int l = 1; l < next; ++l) {
        RoomInfo& r = rooms[std::size_t(l - 1)];
        r.centroid /= double(std::max<std::size_t>(1, count[std::size_t(l)]));
        r.volume_m3 = double(count[std::size_t(l)]) * vox * vox * vox;
        r.floor_area_m2 = double(std::count(column[std::size_t(l)].begin(), column[std::size_t(l)].end(), 1)) * vox * vox;
        for (const auto& [s, n] : per_storey[std::size_t(l)])
            if (s >= 0 && on_storey(n, count[std::size_t(l)], vox)) r.storeys.push_back(s);
    }
}

void find_doors(const Grid& g, const Eigen::Vector3d& origin, RoomSegmentation& out) {
    int door_id = 1;
    for (const auto& [ab, ct] : contacts(g)) {
        DoorInfo d;
        d.id = door_id++;
        d.room_a = ab.first;
        d.room_b = ab.second;
        extent(largest_patch(ct, g.lo, g.vox), g.vox, d.width_m, d.height_m, d.centre, true);
        d.centre += origin;
        out.doors.push_back(d);
        for (int s : {0, 1}) {
            RoomInfo& r = out.rooms[std::size_t((s ? ab.second : ab.first) - 1)];
            r.neighbours.push_back(s ? ab.first : ab.second);
            r.doors.push_back(d.id);
        }
    }
}

void label_points(const ScanSet& scans, const Grid& g, std::vector<std::int32_t>& point_room) {
    label_points(scans, g.V, g.lo, point_room);
}

void label_points(const ScanSet& scans, const RoomVolume& V, const Eigen::Vector3d& lo, std::vector<std::int32_t>& point_room) {
    const PointCloud& c = scans.points;
    const double vox = V.voxel;
    auto cell = [&](const Eigen::Vector3d& q, int& x, int& y, int& z) { return voxel_of(V, lo, vox, q, x, y, z); };
    point_room.assign(c.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 8192), [&](const auto& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const auto sp = scans.sensor_position(i);
            const Eigen::Vector3d e(c.x[i], c.y[i], c.z[i]);
            if (!sp) {
                // No sensor: the first labelled voxel among the point's 26 neighbours, in a fixed order.
                int x, y, z;
                if (!cell(e, x, y, z)) continue;
                for (int dz = -1; dz <= 1 && !point_room[i]; ++dz)
                    for (int dy = -1; dy <= 1 && !point_room[i]; ++dy)
                        for (int dx = -1; dx <= 1 && !point_room[i]; ++dx) {
                            const int X = x + dx, Y = y + dy, Z = z + dz;
                            if (X >= 0 && Y >= 0 && Z >= 0 && X < V.nx && Y < V.ny && Z < V.nz) point_room[i] = std::max(0, V.label_at(X, Y, Z));
                        }
                continue;
            }
            const Eigen::Vector3d toward = (*sp - c.origin - e).normalized();
            // The free voxel in front of the surface the point lies on.
            for (double back : {1.0, 2.0}) {
                int x, y, z;
                if (!cell(e + toward * (back * vox), x, y, z)) continue;
                const int l = V.label_at(x, y, z);
                if (l > 0) {
                    point_room[i] = l;
                    break;
                }
            }
        }
    });
}

}  // namespace indoormap::rooms::detail

namespace indoormap {

std::vector<std::int32_t> rooms_of_points(const ScanSet& scans, const RoomSegmentation& seg) {
    std::vector<std::int32_t> room;
    rooms::detail::label_points(scans, seg.volume, seg.volume.origin - scans.points.origin, room);
    return room;
}

}  // namespace indoormap
