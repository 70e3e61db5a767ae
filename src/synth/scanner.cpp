#include "indoormap/synth/scanner.hpp"

#include "geometry2d.hpp"
#include "indoormap/core/error.hpp"
#include "indoormap/core/geometry2d.hpp"

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

namespace indoormap::synth {

const std::vector<std::string>& sensor_names() {
    static const std::vector<std::string> names{"tls", "mobile", "tablet"};
    return names;
}

namespace {

// ---- counter-based random numbers: the same value for the same (seed, stream, index) on any thread ----
inline std::uint64_t splitmix(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}
inline double unit(std::uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }
inline double gauss(std::uint64_t h) {
    const double u1 = std::max(unit(splitmix(h)), 1e-300), u2 = unit(splitmix(h ^ 0xA5A5A5A5ull));
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}
inline std::uint64_t mix(std::uint64_t a, std::uint64_t b, std::uint64_t c) { return splitmix(a ^ splitmix(b ^ splitmix(c))); }

struct TriInfo {
    Label label;
    int room;
    int instance;
};

struct Mesh {
    std::vector<float> vertices;             // xyz
    std::vector<std::uint32_t> indices;      // 3 per triangle
    std::vector<TriInfo> info;
    void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, TriInfo t) {
        const std::uint32_t base = std::uint32_t(vertices.size() / 3);
        for (const Vec3* p : {&a, &b, &c, &d})
            for (int k = 0; k < 3; ++k) vertices.push_back(float((*p)[k]));
        indices.insert(indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        info.push_back(t);
        info.push_back(t);
    }
    void hexa(const std::array<Vec3, 8>& c, Label label, int instance, const std::array<int, 6>& rooms) {
        static constexpr int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
        for (int f = 0; f < 6; ++f)
            quad(c[std::size_t(faces[f][0])], c[std::size_t(faces[f][1])], c[std::size_t(faces[f][2])], c[std::size_t(faces[f][3])],
                 {label, rooms[std::size_t(f)], instance});
    }
    void box(const Box& b) {
        std::array<Vec3, 8> c;
        const double cs = std::cos(b.yaw), sn = std::sin(b.yaw);
        const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
        for (int i = 0; i < 4; ++i)
            for (int top = 0; top < 2; ++top) {
                const double lx = sx[i] * b.half.x(), ly = sy[i] * b.half.y();
                c[std::size_t(i + 4 * top)] = Vec3(b.centre.x() + cs * lx - sn * ly, b.centre.y() + sn * lx + cs * ly,
                                                   b.centre.z() + (top ? b.half.z() : -b.half.z()));
            }
        hexa(c, b.label, 0, {b.room, b.room, b.room, b.room, b.room, b.room});
    }
    void slab(const Building::Slab& s) {
        const std::uint32_t base = std::uint32_t(vertices.size() / 3);
        for (const auto& p : s.outline) {
            vertices.push_back(float(p.x()));
            vertices.push_back(float(p.y()));
            vertices.push_back(float(s.z));
        }
        for (std::uint32_t i = 1; i + 1 < s.outline.size(); ++i) {
            indices.insert(indices.end(), {base, base + i, base + i + 1});
            info.push_back({s.label, s.room, 0});
        }
    }
};

struct Scene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<std::vector<TriInfo>> info;  // per geometry id
    std::map<int, unsigned> group_mask;      // pedestrian group -> mask bit
    ~Scene() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    void attach(Mesh& m, unsigned mask) {
        if (m.indices.empty()) {
            info.emplace_back();
            return;
        }
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size() / 3));
        std::copy(m.vertices.begin(), m.vertices.end(), v);
        auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.indices.size() / 3));
        std::copy(m.indices.begin(), m.indices.end(), ix);
        rtcSetGeometryMask(g, mask);
        rtcCommitGeometry(g);
        const unsigned id = rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        if (info.size() <= id) info.resize(id + 1);
        info[id] = std::move(m.info);
    }
};

std::unique_ptr<Scene> build_scene(const Building& b) {
    auto s = std::make_unique<Scene>();
    s->device = rtcNewDevice(nullptr);
    if (!s->device) throw std::runtime_error("Embree: cannot create a device");
    s->scene = rtcNewScene(s->device);
    rtcSetSceneBuildQuality(s->scene, RTC_BUILD_QUALITY_HIGH);
    Mesh fixed;
    for (const auto& so : b.solids) fixed.hexa(so.corners, so.label, so.instance, so.face_room);
    for (const auto& sl : b.slabs) fixed.slab(sl);
    for (const auto& o : b.objects)
        if (o.label != Label::Pedestrian) fixed.box(o);
    for (const auto& o : b.stair_parts) fixed.box(o);
    s->attach(fixed, 1u);
    std::map<int, Mesh> peds;
    for (const auto& o : b.objects)
        if (o.label == Label::Pedestrian) peds[o.pedestrian_group].box(o);
    for (auto& [g, m] : peds) {
        const unsigned bit = 1u << (1 + (unsigned(g) - 1) % 31);
        s->group_mask[g] = bit;
        s->attach(m, bit);
    }
    rtcCommitScene(s->scene);
    return s;
}

struct RayResult {
    float x, y, z;
    float t;  // time offset (mobile)
    std::uint8_t label;
    std::int32_t room, instance;
    bool hit;
};

struct Sensor {
    double min_range, max_range, sigma_abs, sigma_rel, height;
};

Sensor sensor_model(const std::string& name) {
    if (name == "tls") return {0.1, 30.0, 0.002, 0.0, 1.5};
    if (name == "mobile") return {0.1, 30.0, 0.025, 0.0, 1.7};
    return {0.5, 4.0, 0.0, 0.01, 1.3};  // tablet
}

inline bool cast(const Scene& s, const Vec3& o, const Vec3& d, unsigned mask, const Sensor& sm, std::uint64_t h,
                 RayResult& out) {
    RTCIntersectContext ic;
    rtcInitIntersectContext(&ic);
    RTCRayHit rh;
    rh.ray.org_x = float(o.x());
    rh.ray.org_y = float(o.y());
    rh.ray.org_z = float(o.z());
    rh.ray.dir_x = float(d.x());
    rh.ray.dir_y = float(d.y());
    rh.ray.dir_z = float(d.z());
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = float(sm.max_range);
    rh.ray.mask = mask;
    rh.ray.flags = 0;
    rh.ray.time = 0;
    rh.ray.id = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s.scene, &ic, &rh);
    out.hit = false;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.ray.tfar < sm.min_range) return false;
    const TriInfo& ti = s.info[rh.hit.geomID][rh.hit.primID];
    const double r = rh.ray.tfar + gauss(h) * (sm.sigma_abs + sm.sigma_rel * rh.ray.tfar);
    const Vec3 p = o + d * r;
    out.x = float(p.x());
    out.y = float(p.y());
    out.z = float(p.z());
    out.label = std::uint8_t(ti.label);
    out.room = ti.room;
    out.instance = ti.instance;
    out.hit = true;
    return true;
}

Vec3 fibonacci_dir(std::size_t i, std::size_t n) {
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double a = golden * double(i);
    return {r * std::cos(a), r * std::sin(a), z};
}

PointCloud to_cloud(const std::vector<RayResult>& rays, bool with_time, double t0) {
    std::size_t n = 0;
    for (const auto& r : rays) n += r.hit;
    PointCloud c;
    c.resize(n);
    c.classification.resize(n);
    c.add_field("room", ScalarType::Int32);
    c.add_field("instance", ScalarType::Int32);
    if (with_time) c.time.resize(n);
    auto& room = c.find_field("room")->values;
    auto& inst = c.find_field("instance")->values;
    std::size_t j = 0;
    for (const auto& r : rays) {
        if (!r.hit) continue;
        c.x[j] = r.x;
        c.y[j] = r.y;
        c.z[j] = r.z;
        c.classification[j] = r.label;
        room[j] = float(r.room);
        inst[j] = float(r.instance);
        if (with_time) c.time[j] = t0 + r.t;
        ++j;
    }
    return c;
}

// Which pedestrian groups a static scan sees: a pedestrian stands in its room during one scan only — the
// first scan made in that room — and has walked away for the others.
unsigned static_mask(const Scene& s, const Building& b, const std::vector<Vec3>& positions, std::size_t scan) {
    unsigned mask = 1u;
    for (const auto& o : b.objects) {
        if (o.label != Label::Pedestrian) continue;
        for (std::size_t k = 0; k < positions.size(); ++k)
            if (b.room_at(positions[k] + Vec3(0, 0, 1.0)) == o.room) {
                if (k == scan) mask |= s.group_mask.at(o.pedestrian_group);
                break;
            }
    }
    return mask;
}

std::vector<Vec3> tablet_positions(const Building& b) {
    std::vector<Vec3> out = b.scan_positions;
    for (const auto& r : b.rooms) {
        if (r.kind == "stair") continue;
        double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
        for (const auto& q : r.polygon) {
            lo_x = std::min(lo_x, q.x());
            hi_x = std::max(hi_x, q.x());
            lo_y = std::min(lo_y, q.y());
            hi_y = std::max(hi_y, q.y());
        }
        for (double x = lo_x + 1.0; x < hi_x - 0.5; x += 2.5)
            for (double y = lo_y + 1.0; y < hi_y - 0.5; y += 2.5) {
                const Vec2 p(x, y);
                if (!point_in_ring(r.polygon, p)) continue;
                bool ok = true;
                for (std::size_t i = 0; i < r.polygon.size(); ++i)
                    ok = ok && distance_to_segment(p, r.polygon[i], r.polygon[(i + 1) % r.polygon.size()]) > 0.6;
                for (const auto& h : r.holes) ok = ok && !point_in_ring(h, p) && distance_to_segment(p, h[0], h[2]) > 0.0;
                for (const auto& o : b.objects)
                    ok = ok && !(std::abs(o.centre.z() - r.z0) < 2.5 && (o.centre.head<2>() - p).norm() < o.half.head<2>().norm() + 0.4);
                for (const auto& q : out) ok = ok && (q.head<2>() - p).norm() > 1.2;
                if (ok && b.room_at(Vec3(x, y, r.z0 + 1.0)) == r.id) out.push_back(Vec3(x, y, r.z0));
            }
    }
    return out;
}

}  // namespace

ScanSet to_scan_set(const Simulation& sim) {
    ScanSet set;
    for (std::size_t q = 0; q < sim.scans.size(); ++q) {
        PointCloud pc = sim.scans[q].cloud;
        pc.scan_id.assign(pc.size(), std::uint16_t(q));
        Scan sc;
        sc.source = sim.scans[q].name + ".ply";
        sc.viewpoint = sim.scans[q].viewpoint;
        sc.begin = set.points.size();
        set.points.append(pc);
        sc.end = set.points.size();
        set.scans.push_back(std::move(sc));
    }
    set.trajectory = sim.trajectory;
    return set;
}

namespace {

// The walk of a mobile sensor: 0.8 m/s, poses at 20 Hz from t = 1000 s.
constexpr double kWalkSpeed = 0.8, kPoseRate = 20.0, kWalkStart = 1000.0;

// Mobile trajectory: the building's walk resampled at the walking speed, a pose per 1/20 s at the sensor's
// height, looking along the walk.
Trajectory walk_trajectory(const Building& b, const Sensor& sm) {
    constexpr double speed = kWalkSpeed, rate = kPoseRate;
    std::vector<Vec3> walk = b.walk;
    if (walk.size() < 2) throw std::runtime_error("synthetic building has no walk");
    std::vector<double> acc{0.0};
    for (std::size_t i = 1; i < walk.size(); ++i) acc.push_back(acc.back() + (walk[i] - walk[i - 1]).norm());
    const double duration = acc.back() / speed;
    const std::size_t poses = std::max<std::size_t>(2, std::size_t(duration * rate));
    Trajectory traj;
    std::size_t seg = 0;
    const double t_start = kWalkStart;
    for (std::size_t k = 0; k < poses; ++k) {
        const double s = acc.back() * double(k) / double(poses - 1);
        while (seg + 2 < acc.size() && acc[seg + 1] < s) ++seg;
        const double span = std::max(acc[seg + 1] - acc[seg], 1e-9);
        const Vec3 p = walk[seg] + (walk[seg + 1] - walk[seg]) * std::clamp((s - acc[seg]) / span, 0.0, 1.0);
        TrajectoryPose tp;
        tp.time = t_start + double(k) / rate;
        tp.position = p + Vec3(0, 0, sm.height);
        const Vec3 dir = walk[seg + 1] - walk[seg];
        tp.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(dir.y(), dir.x()), Vec3::UnitZ()));
        traj.poses.push_back(tp);
    }
    traj.has_orientation = true;
    return traj;
}

// Mobile pilot: the share of rays that return, on up to 200 poses, gives the rays per pose for `points` points.
std::size_t rays_per_pose(const Scene& scene, const Trajectory& traj, const Sensor& sm, std::size_t points) {
    const std::size_t poses = traj.poses.size();
    std::size_t pilot_hits = 0, pilot_rays = 0;
    const std::size_t pilot_n = 64;
    for (std::size_t k = 0; k < poses; k += std::max<std::size_t>(1, poses / 200))
        for (std::size_t i = 0; i < pilot_n; ++i, ++pilot_rays) {
            RayResult r;
            pilot_hits += cast(scene, traj.poses[k].position, fibonacci_dir(i, pilot_n), 1u, sm, i, r);
        }
    const double frac = std::max(0.05, double(pilot_hits) / double(pilot_rays));
    return std::max<std::size_t>(8, std::size_t(double(points) / frac / double(poses)));
}

// Pedestrians: each stands where it is for 6 s from when the walk, in its room, first comes within 5 m of it,
// and has walked away afterwards. Per pedestrian group, when it arrives.
std::map<int, double> pedestrian_arrivals(const Building& b, const Trajectory& traj) {
    std::map<int, double> arrives;
    for (const auto& o : b.objects) {
        if (o.label != Label::Pedestrian || arrives.count(o.pedestrian_group)) continue;
        arrives[o.pedestrian_group] = -1e300;
        for (const auto& tp : traj.poses)
            if ((tp.position.head<2>() - o.centre.head<2>()).norm() < 5.0 && b.room_at(tp.position - Vec3(0, 0, 0.5)) == o.room) {
                arrives[o.pedestrian_group] = tp.time;
                break;
            }
    }
    return arrives;
}

// Mobile casting: each pose fires `per_pose` rays over the 1/20 s to the next pose, in parallel over poses.
std::vector<RayResult> cast_walk(const Scene& scene, const Trajectory& traj, std::size_t per_pose, std::map<int, double>& arrives,
                                 const Sensor& sm, std::uint64_t seed, Context& ctx) {
    constexpr double rate = kPoseRate;
    const double t_start = kWalkStart;
    const std::size_t poses = traj.poses.size();
    std::vector<RayResult> rays(poses * per_pose);
    Progress progress(ctx, "simulating mobile", poses);
    auto mask_at = [&](double t) {
        unsigned m = 1u;
        for (const auto& [g, bit] : scene.group_mask)
            if (t >= arrives[g] && t < arrives[g] + 6.0) m |= bit;
        return m;
    };
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, poses, 16), [&](const auto& r) {
        for (std::size_t k = r.begin(); k < r.end(); ++k) {
            const std::uint64_t hs = mix(seed, 0x4D4F42494Cull, k);
            // Each pose fires a Fibonacci sphere of rays in its own random orientation.
            const Eigen::Quaterniond q(Eigen::AngleAxisd(2 * M_PI * unit(hs), Vec3::UnitZ()) *
                                       Eigen::AngleAxisd(M_PI * unit(splitmix(hs)), Vec3::UnitX()));
            const double tk = traj.poses[k].time;
            const unsigned mask = mask_at(tk);
            for (std::size_t i = 0; i < per_pose; ++i) {
                const double dt = (double(i) / double(per_pose)) / rate;
                const Vec3 origin = k + 1 < poses ? Vec3(traj.poses[k].position + (traj.poses[k + 1].position - traj.poses[k].position) * (dt * rate))
                                                  : traj.poses[k].position;
                const Vec3 d = q * fibonacci_dir(i, per_pose);
                RayResult& out = rays[k * per_pose + i];
                out.t = float(tk - t_start + dt);
                cast(scene, origin, d, mask, sm, mix(seed, k, i), out);
            }
            progress.advance();
        }
        ctx.check_cancelled();
    });
    return rays;
}

// A mobile sensor carried along the walk: one scan with the time of each point, and its trajectory.
Simulation simulate_walk(const Building& b, const Scene& scene, const Sensor& sm, const ScanParams& params, Context& ctx) {
    Simulation sim;
    Trajectory traj = walk_trajectory(b, sm);
    const std::size_t per_pose = rays_per_pose(scene, traj, sm, params.points);
    std::map<int, double> arrives = pedestrian_arrivals(b, traj);
    const std::vector<RayResult> rays = cast_walk(scene, traj, per_pose, arrives, sm, params.seed, ctx);
    SimulatedScan sc;
    sc.name = "scan";
    sc.cloud = to_cloud(rays, true, kWalkStart);
    sim.scans.push_back(std::move(sc));
    sim.trajectory = std::move(traj);
    return sim;
}

// Static pilot: per station, the share of 2048 rays over the sphere that return.
std::vector<double> station_returns(const Scene& scene, const std::vector<Vec3>& positions, const Sensor& sm) {
    const std::size_t pilot_n = 2048;
    std::vector<double> frac(positions.size());
    tbb::parallel_for(std::size_t(0), positions.size(), [&](std::size_t s) {
        std::size_t hits = 0;
        const Vec3 o = positions[s] + Vec3(0, 0, sm.height);
        for (std::size_t i = 0; i < pilot_n; ++i) {
            RayResult r;
            Vec3 d = fibonacci_dir(i, pilot_n);
            hits += cast(scene, o, d, 1u, sm, i, r);
        }
        frac[s] = std::max(0.02, double(hits) / double(pilot_n));
    });
    return frac;
}

// Static casting: the regular grid of a static scanner at station s (viewpoint o), equal angular steps in
// azimuth and elevation, about `rays_wanted` rays; in parallel over azimuths.
std::vector<RayResult> cast_station(const Scene& scene, const Building& b, const std::vector<Vec3>& positions, std::size_t s,
                                    const Vec3& o, double rays_wanted, const std::string& sensor, const Sensor& sm, std::uint64_t seed) {
    const double el_lo = (sensor == "tls" ? -65.0 : -75.0) * M_PI / 180, el_hi = (sensor == "tls" ? 90.0 : 75.0) * M_PI / 180;
    const double step = std::sqrt(2 * M_PI * (el_hi - el_lo) / rays_wanted);
    const std::size_t n_az = std::size_t(std::ceil(2 * M_PI / step)), n_el = std::size_t(std::ceil((el_hi - el_lo) / step));
    const double az0 = 2 * M_PI * unit(mix(seed, s, 0xA2ull));
    const unsigned mask = static_mask(scene, b, positions, s);
    std::vector<RayResult> rays(n_az * n_el);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_az, 8), [&](const auto& r) {
        for (std::size_t a = r.begin(); a < r.end(); ++a) {
            const double az = az0 + double(a) * 2 * M_PI / double(n_az);
            for (std::size_t e = 0; e < n_el; ++e) {
                const double el = el_lo + (double(e) + 0.5) * (el_hi - el_lo) / double(n_el);
                const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
                cast(scene, o, d, mask, sm, mix(seed, s, a * n_el + e), rays[a * n_el + e]);
            }
        }
    });
    return rays;
}

// Registration error of a tablet's scan s: a small rotation about the viewpoint o and a shift.
void misregister(PointCloud& cloud, const Vec3& o, std::uint64_t seed, std::size_t s) {
    const std::uint64_t h = mix(seed, s, 0x7AB1E7ull);
    const double yaw = (unit(splitmix(h)) * 2 - 1) * 0.5 * M_PI / 180;
    const double tilt = (unit(splitmix(h + 1)) * 2 - 1) * 0.2 * M_PI / 180;
    const double ang = 2 * M_PI * unit(splitmix(h + 2)), dist = 0.05 * std::sqrt(unit(splitmix(h + 3)));
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(tilt, Vec3::UnitX())).toRotationMatrix();
    const Vec3 t(dist * std::cos(ang), dist * std::sin(ang), 0.01 * (unit(splitmix(h + 4)) * 2 - 1));
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Vec3 p = o + R * (cloud.world(i) - o) + t;
        cloud.x[i] = float(p.x());
        cloud.y[i] = float(p.y());
        cloud.z[i] = float(p.z());
    }
}

// Static sensors (tls, tablet): one scan per station, its share of the points after the pilot.
Simulation simulate_stations(const Building& b, const Scene& scene, const Sensor& sm, const ScanParams& params, Context& ctx) {
    Simulation sim;
    const std::vector<Vec3> positions = params.sensor == "tablet" ? tablet_positions(b) : b.scan_positions;
    if (positions.empty()) throw std::runtime_error("synthetic building has no scan positions");
    const std::vector<double> frac = station_returns(scene, positions, sm);
    const double per_scan = double(params.points) / double(positions.size());
    Progress progress(ctx, "simulating " + params.sensor, positions.size());
    sim.scans.resize(positions.size());
    for (std::size_t s = 0; s < positions.size(); ++s) {
        const Vec3 o = positions[s] + Vec3(0, 0, sm.height);
        const std::vector<RayResult> rays = cast_station(scene, b, positions, s, o, per_scan / frac[s], params.sensor, sm, params.seed);
        SimulatedScan& sc = sim.scans[s];
        sc.name = fmt::format("scan_{:03d}", s + 1);
        sc.cloud = to_cloud(rays, false, 0);
        sc.viewpoint = Viewpoint{o, Eigen::Quaterniond::Identity()};
        if (params.sensor == "tablet") misregister(sc.cloud, o, params.seed, s);
        progress.advance();
        ctx.check_cancelled();
    }
    return sim;
}

}  // namespace

Simulation simulate_scans(const Building& b, const ScanParams& params, Context& ctx) {
    const auto& names = sensor_names();
    if (std::find(names.begin(), names.end(), params.sensor) == names.end())
        throw UsageError(fmt::format("unknown sensor '{}' (tls, mobile, tablet)", params.sensor));
    if (params.points < 1000) throw UsageError("--points must be at least 1000");
    const Sensor sm = sensor_model(params.sensor);
    auto scene = [&] {
        auto t = ctx.timer("synth: build scene");
        return build_scene(b);
    }();
    auto tm = ctx.timer("synth: cast rays");
    if (params.sensor == "mobile") return simulate_walk(b, *scene, sm, params, ctx);
    return simulate_stations(b, *scene, sm, params, ctx);
}

}  // namespace indoormap::synth
