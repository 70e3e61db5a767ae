// 3D room segmentation (seed 001, Algorithms 1 and 2, and our refinements): the driver. The steps, each in its
// own file, are listed in steps.hpp; include/indoormap/rooms/rooms.hpp describes them.
#include "indoormap/rooms/rooms.hpp"

#include "steps.hpp"

#include "indoormap/rooms/passages.hpp"
#include "indoormap/rooms/station_rooms.hpp"

#include "indoormap/core/error.hpp"

namespace indoormap {

namespace {

using namespace rooms::detail;

void check_params(const RoomParams& p) {
    if (!(p.voxel_m > 0)) throw UsageError("rooms: voxel must be positive");
    if (!(p.door_width_m > 0)) throw UsageError("rooms: door width must be positive");
    if (!(p.overlap >= 0)) throw UsageError("rooms: overlap must not be negative");
    if (!(p.min_sphere_m >= 0)) throw UsageError("rooms: min sphere must not be negative");
    if (!(p.wall_door_max_m >= 0) || !(p.wall_wide_door_max_m >= 0) || !(p.min_part_m2 >= 0) || !(p.face_join_m >= 0))
        throw UsageError("rooms: wall door width, face join width and part area must not be negative");
}

// The scans' viewpoints and trajectory poses (step 8b's stations).
std::vector<Eigen::Vector3d> sensors_of(const ScanSet& scans) {
    std::vector<Eigen::Vector3d> sensors;
    for (const auto& sc : scans.scans)
        if (sc.viewpoint) sensors.push_back(sc.viewpoint->position);
    for (const auto& pose : scans.trajectory.poses) sensors.push_back(pose.position);
    return sensors;
}

}  // namespace

RoomSegmentation segment_rooms(const ScanSet& scans, const std::vector<StoreyInfo>& storeys, const RoomParams& p, Context& ctx,
                               const std::vector<FloorPlan>* plans) {
    check_params(p);
    if (!scans.has_sensor_positions())
        ctx.log().warn("rooms: no viewpoints or trajectory: free space is taken as each storey's interior between its floor and "
                       "ceiling (docs/rooms.md); give --viewpoints or --trajectory for ray casting");
    auto timer = ctx.timer("rooms");
    const bool with_walls = plans && !plans->empty();
    RoomSegmentation out;
    RoomVolume& V = out.volume;

    auto t0 = std::chrono::steady_clock::now();
    UnseenVoxels unseen;                                                       // 1b's voxels: no seed there
    Grid g = occupancy(scans, storeys, p, ctx, V, unseen);                     // 1., 1b. occupancy
    out.times.occupancy = since(t0);

    t0 = std::chrono::steady_clock::now();
    const Clearance dist = distance_transform(g);                              // 2. distance transform
    out.times.edt = since(t0);

    t0 = std::chrono::steady_clock::now();
    g.link_columns();
    Seeds seeds = seed_rooms(g, dist, unseen, p, p.door_width_m);              // 3.-4. packing, seed rooms
    V.label = std::move(seeds.label);
    out.spheres = seeds.spheres;
    out.seeds = std::size_t(seeds.count);
    int next = seeds.count + 1;
    out.times.packing = since(t0);

    t0 = std::chrono::steady_clock::now();
    grow(g, dist, V.label);                                                    // 5. wavefront growth
    next = split_at_narrower_passages(g, dist, unseen, p, next);               // 6. splitting
    if (with_walls && p.door_width_m > p.max_door_width_m + 1e-9 && next > 2)  // 6a. joining at wide passages
        join_at_wide_passages(g, dist, unseen, p, next);
    next = renumber(V.label, [](int l) { return l; });
    if (p.merge_contact_m2 > 0 && next > 2) next = join_touching_rooms(g, storeys, p, with_walls, next);  // 6b.
    if (with_walls && next > 1) next = split_at_wall_faces(g, storeys, *plans, p, next);             // 7. faces
    if (with_walls && next > 1 && p.wall_door_max_m > 0) next = cut_at_wall_doors(g, storeys, *plans, p, next);  // 8.
    if (with_walls) next = split_at_passages(V, storeys, p, next, sensors_of(scans));               // 8b. passages
    next = station_rooms(V, scans, p, next);                                   // 8c. station rooms
    if (p.min_room_m3 > 0 && next > 2) next = join_small_rooms(g, p, next);    // 9. small rooms
    out.times.growth = since(t0);

    describe_rooms(g, storeys, next, out.rooms);                               // 10. rooms, doors, points
    find_doors(g, scans.points.origin, out);
    label_points(scans, g, out.point_room);
    out.unseen_free = std::move(unseen);                                       // for the navigation stage
    return out;
}

}  // namespace indoormap
