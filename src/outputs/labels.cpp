// Labelled points: class codes from the navigation rasters and the storeys, rooms from the rooms stage.
#include "indoormap/outputs/outputs.hpp"

#include "indoormap/io/cloud_io.hpp"

#include <tbb/parallel_for.h>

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
                         const RoomSegmentation* rooms, const NavParams& nav) {
    PointLabels out;
    out.cls.assign(cloud.size(), std::uint8_t(PointClass::Unclassified));
    out.room.assign(cloud.size(), 0);
    if (storeys.empty()) return out;
    std::vector<const NavRaster*> raster(storeys.size(), nullptr);
    for (const auto& R : graph.rasters)
        if (R.storey >= 0 && std::size_t(R.storey) < storeys.size()) raster[std::size_t(R.storey)] = &R;
    const bool same_points = rooms && rooms->point_room.size() == cloud.size();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Eigen::Vector3d q = cloud.world(i);
            const int s = storey_of(storeys, q.z());
            const StoreyInfo& st = storeys[std::size_t(s)];
            const double rel = q.z() - st.floor_z;
            if (same_points) out.room[i] = rooms->point_room[i];
            PointClass c = PointClass::Unclassified;
            const NavRaster* R = raster[std::size_t(s)];
            if (st.ceiling_z > st.floor_z && q.z() > st.ceiling_z - 0.15) c = PointClass::Ceiling;
            else if (std::abs(rel) < 0.1) c = PointClass::Floor;
            else if (R) {
                const int x = int(std::floor((q.x() - R->origin.x()) / R->cell)), y = int(std::floor((q.y() - R->origin.y()) / R->cell));
                if (x >= 0 && y >= 0 && x < R->w && y < R->h) {
                    const std::uint8_t k = R->cls[std::size_t(y) * std::size_t(R->w) + std::size_t(x)];
                    c = k == 2 ? PointClass::Wall : rel < nav.floor_max_m && k == 1 ? PointClass::Floor : PointClass::Object;
                }
            }
            if (rooms && (c == PointClass::Wall || c == PointClass::Object))
                for (const auto& d : rooms->doors)
                    if ((q.head<2>() - d.centre.head<2>()).norm() < d.width_m / 2 + 0.1 && q.z() < d.centre.z() + d.height_m / 2 + 0.1 &&
                        q.z() > st.floor_z)
                        c = PointClass::Door;
            out.cls[i] = std::uint8_t(c);
        }
    });
    return out;
}

void write_labelled_points(const fs::path& dir, const PointCloud& cloud, const PointLabels& labels) {
    PointCloud pts = cloud;
    pts.classification.assign(labels.cls.begin(), labels.cls.end());
    auto& room = pts.add_field("room", ScalarType::Int32);
    for (std::size_t i = 0; i < pts.size(); ++i) room.values[i] = float(labels.room[i]);
    io::write_cloud(dir / "classes.las", pts);
    io::write_cloud(dir / "classes.ply", pts);  // "classification" and "room" properties: CloudCompare scalar fields
}

}  // namespace indoormap::outputs
