// Labelled points: class codes from the navigation rasters and the storeys, rooms from the rooms stage.
#include "indoormap/outputs/outputs.hpp"

#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/cloud_stream.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace indoormap::outputs {

const char* to_string(PointClass c) {
    switch (c) {
        case PointClass::Floor: return "floor";
        case PointClass::Ceiling: return "ceiling";
        case PointClass::Wall: return "wall";
        case PointClass::Door: return "door";
        case PointClass::Object: return "object";
        case PointClass::Stair: return "stair";
        default: return "unclassified";
    }
}

PointLabels label_points(const PointCloud& cloud, const std::vector<StoreyInfo>& storeys, const NavGraph& graph,
                         const RoomSegmentation* rooms, const NavParams& nav, std::span<const std::int32_t> point_room) {
    PointLabels out;
    out.cls.assign(cloud.size(), std::uint8_t(PointClass::Unclassified));
    out.room.assign(cloud.size(), 0);
    if (storeys.empty()) return out;
    std::vector<const NavRaster*> raster(storeys.size(), nullptr);
    for (const auto& R : graph.rasters)
        if (R.storey >= 0 && std::size_t(R.storey) < storeys.size()) raster[std::size_t(R.storey)] = &R;
    if (point_room.size() != cloud.size() && rooms && rooms->point_room.size() == cloud.size()) point_room = rooms->point_room;
    const bool same_points = point_room.size() == cloud.size();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Eigen::Vector3d q = cloud.world(i);
            const int s = storey_of(storeys, q.z());
            const StoreyInfo& st = storeys[std::size_t(s)];
            const double rel = q.z() - st.floor_z;
            if (same_points) out.room[i] = point_room[i];
            PointClass c = PointClass::Unclassified;
            const NavRaster* R = raster[std::size_t(s)];
            // The raster cell under the point (wall, floor, object) decides, but near a ceiling level only a
            // wall cell keeps its class: walls run up to the ceiling, everything else there is ceiling.
            int cell_cls = -1;
            if (R) {
                const int x = int(std::floor((q.x() - R->origin.x()) / R->cell)), y = int(std::floor((q.y() - R->origin.y()) / R->cell));
                if (x >= 0 && y >= 0 && x < R->w && y < R->h) cell_cls = R->cls[std::size_t(y) * std::size_t(R->w) + std::size_t(x)];
            }
            bool ceiling = st.ceiling_z > st.floor_z && q.z() > st.ceiling_z - 0.15;
            for (double cz : st.ceilings) ceiling = ceiling || (cz > st.floor_z + 1.0 && std::abs(q.z() - cz) < 0.1);
            if (cell_cls == 2 && rel >= 0.1) c = PointClass::Wall;
            else if (ceiling) c = PointClass::Ceiling;
            else if (std::abs(rel) < 0.1) c = PointClass::Floor;
            else if (cell_cls >= 0) c = rel < nav.floor_max_m && cell_cls == 1 ? PointClass::Floor : PointClass::Object;
            // Door leaves and frames: around the door-sized contacts of the rooms stage (wider contacts are
            // open passages between rooms, not doors).
            if (rooms && (c == PointClass::Wall || c == PointClass::Object))
                for (const auto& d : rooms->doors)
                    if (d.width_m <= 1.6 && d.height_m <= 2.6 && (q.head<2>() - d.centre.head<2>()).norm() < d.width_m / 2 + 0.1 &&
                        std::abs(q.z() - d.centre.z()) < d.height_m / 2 + 0.05)
                        c = PointClass::Door;
            out.cls[i] = std::uint8_t(c);
        }
    });
    // Stairs: around each stair link of the graph (within 2 m in plan of its polyline, which runs over the
    // flight), what lies between its lower and upper floor and is not wall or ceiling is the stair's treads,
    // landings and strings.
    for (const auto& l : graph.links) {
        if (l.via != "stair" || l.polyline.size() < 2) continue;
        double z_lo = l.polyline.front().z(), z_hi = z_lo;
        for (const auto& v : l.polyline) z_lo = std::min(z_lo, v.z()), z_hi = std::max(z_hi, v.z());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const auto c = PointClass(out.cls[i]);
                if (c != PointClass::Object && c != PointClass::Floor && c != PointClass::Unclassified) continue;
                const Eigen::Vector3d q = cloud.world(i);
                if (q.z() < z_lo + 0.05 || q.z() > z_hi + 0.05) continue;
                for (std::size_t k = 1; k < l.polyline.size(); ++k) {
                    const Eigen::Vector2d a2 = l.polyline[k - 1].head<2>(), ab = l.polyline[k].head<2>() - a2;
                    const double t = std::clamp((q.head<2>() - a2).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
                    if ((q.head<2>() - (a2 + ab * t)).norm() <= 2.0) {
                        out.cls[i] = std::uint8_t(PointClass::Stair);
                        break;
                    }
                }
            }
        });
    }
    return out;
}

PointCloud with_labels(const PointCloud& cloud, const PointLabels& labels) {
    PointCloud pts = cloud;
    pts.classification.assign(labels.cls.begin(), labels.cls.end());
    auto& room = pts.add_field("room", ScalarType::Int32);
    for (std::size_t i = 0; i < pts.size(); ++i) room.values[i] = float(labels.room[i]);
    return pts;
}

void write_labelled_points(const fs::path& dir, const PointCloud& cloud, const PointLabels& labels, bool laz) {
    const PointCloud pts = with_labels(cloud, labels);
    io::write_cloud(dir / (laz ? "classes.laz" : "classes.las"), pts);
    io::write_cloud(dir / "classes.ply", pts);  // "classification" and "room" properties: CloudCompare scalar fields
}

PointExports::PointExports(const fs::path& dir, const PointCloud& layout, std::size_t count, const Bounds& bounds, bool laz) {
    const PointCloud one = layout.slice(0, std::min<std::size_t>(1, layout.size()));
    const PointLabels none{std::vector<std::uint8_t>(one.size(), 0), std::vector<std::int32_t>(one.size(), 0)};
    const PointCloud rooms = with_room(one, none.room), classes = with_labels(one, none);
    writers_.push_back(std::make_unique<io::CloudWriter>(dir / "rooms.ply", rooms, count, bounds));
    writers_.push_back(std::make_unique<io::CloudWriter>(dir / (laz ? "classes.laz" : "classes.las"), classes, count, bounds));
    writers_.push_back(std::make_unique<io::CloudWriter>(dir / "classes.ply", classes, count, bounds));
}

PointExports::~PointExports() = default;

void PointExports::append(const PointCloud& chunk, const PointLabels& labels) {
    writers_[0]->append(with_room(chunk, labels.room));
    const PointCloud classes = with_labels(chunk, labels);
    writers_[1]->append(classes);
    writers_[2]->append(classes);
}

void PointExports::commit() {
    for (auto& w : writers_) w->commit();
}

}  // namespace indoormap::outputs
