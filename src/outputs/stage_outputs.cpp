// The files of the walls, rooms and navigation stages.
#include "indoormap/outputs/outputs.hpp"
#include "indoormap/outputs/stage_json.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/file.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/report/plan_canvas.hpp"

#include <fmt/format.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

namespace indoormap::outputs {

const std::vector<std::string> kWallFiles{"walls.geojson", "rooms_from_walls.geojson", "openings.geojson", "floorplan.png", "floorplan.svg"};
const std::vector<std::string> kRoomFiles{"rooms.json", "rooms.geojson", "doors.geojson", "rooms.ply", "rooms.vdb"};
const std::vector<std::string> kNavFiles{"navgraph.geojson", "navgraph.json", "navgraph.graphml"};
const std::vector<std::string> kExportFiles{"classes.ply", "classes.las", "building.dxf", "building.gml", "building.ifc", "report.html", "summary.json"};

namespace {

nlohmann::json xy(const Eigen::Vector2d& v) { return io::geojson_xy(v); }
nlohmann::json xyz(const Eigen::Vector3d& v) {
    return {std::round(v.x() * 1e3) / 1e3, std::round(v.y() * 1e3) / 1e3, std::round(v.z() * 1e3) / 1e3};
}

nlohmann::json ring_json(const Ring& r) { return io::geojson_ring(r); }

nlohmann::json multipolygon_json(const MultiPolygon& mp) {
    nlohmann::json polys = nlohmann::json::array();
    for (const auto& p : mp) {
        nlohmann::json rings = nlohmann::json::array({ring_json(p.outer)});
        for (const auto& h : p.holes) rings.push_back(ring_json(h));
        polys.push_back(rings);
    }
    return {{"type", "MultiPolygon"}, {"coordinates", polys}};
}

}  // namespace

WallsJson walls_json(const std::vector<FloorPlan>& plans) {
    nlohmann::json walls = nlohmann::json::array(), faces = nlohmann::json::array(), ops = nlohmann::json::array();
    for (const auto& fp : plans) {
        for (const auto& w : fp.walls) {
            nlohmann::json props{{"id", w.id},           {"storey", w.storey},     {"length_m", w.length()},
                                 {"faces", w.faces},     {"z_min", w.z_min},       {"z_max", w.z_max},
                                 {"inliers", w.inliers}, {"rms_m", w.rms_m},       {"coverage", w.coverage},
                                 {"lean_deg", w.lean_deg}};
            props["thickness_m"] = w.faces == 2 ? nlohmann::json(w.thickness_m) : nlohmann::json(nullptr);
            walls.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", {xy(w.a), xy(w.b)}}}, props));
        }
        int fid = 1;
        for (const auto& face : fp.faces) {
            const RoomFace f = at_wall_surfaces(face, fp.walls);
            nlohmann::json rings = nlohmann::json::array({ring_json(f.ring)});
            for (const auto& h : f.holes) rings.push_back(ring_json(h));
            faces.push_back(io::geojson_feature({{"type", "Polygon"}, {"coordinates", rings}},
                                                {{"id", fid++}, {"storey", fp.storey}, {"area_m2", f.area()}}));
        }
        for (const auto& o : fp.openings) {
            const auto [a, b] = opening_ends(fp, o);
            ops.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", {xy(a), xy(b)}}},
                                              {{"wall", o.wall}, {"storey", fp.storey}, {"kind", o.door ? "door" : "window"},
                                               {"width_m", o.s1 - o.s0}}));
        }
    }
    return {io::geojson_collection(walls, "walls"), io::geojson_collection(faces, "rooms_from_walls"), io::geojson_collection(ops, "openings")};
}

void write_walls(const fs::path& dir, const std::vector<FloorPlan>& plans) {
    for (const auto& fp : plans) {
        // Picture: slice points in grey, walls in colour with ids, openings, a scale bar.
        const Bounds b = fp.slice.bounds();
        if (b.empty()) continue;
        const Eigen::Vector2d lo = b.min.head<2>() - Eigen::Vector2d(0.5, 0.5), hi = b.max.head<2>() + Eigen::Vector2d(0.5, 0.5);
        report::PlanCanvas canvas(lo, hi, 50, fmt::format("storey {} - floor {:.2f} m - {} walls, {} room faces - slice {:.1f}-{:.1f} m",
                                                           fp.storey, fp.floor_z, fp.walls.size(), fp.faces.size(),
                                                           fp.walls.empty() ? 0.0 : fp.walls[0].z_min - fp.floor_z,
                                                           fp.walls.empty() ? 0.0 : fp.walls[0].z_max - fp.floor_z));
        for (std::size_t i = 0; i < fp.faces.size(); ++i) {
            const RoomFace f = at_wall_surfaces(fp.faces[i], fp.walls);
            canvas.polygon(f.ring, report::palette(int(i) + 1, 0.15), {0, 0, 0, 0}, 0, f.holes);
        }
        canvas.points(fp.slice);
        for (const auto& w : fp.walls) {
            canvas.polyline({w.a, w.b}, report::palette(w.id), 3);
            canvas.text((w.a + w.b) / 2, std::to_string(w.id), 11, {0, 0, 0, 1});
        }
        for (const auto& o : fp.openings) {
            const auto [a, b] = opening_ends(fp, o);
            canvas.polyline({a, b}, o.door ? report::Colour{0, 0.7, 0, 1} : report::Colour{0, 0.6, 1, 1}, 6);
        }
        canvas.write_png(dir / fmt::format("floorplan_{}.png", fp.storey));
        if (fp.storey == plans.front().storey) {
            canvas.write_png(dir / "floorplan.png");
            canvas.write_svg(dir / "floorplan.svg");
        }
    }
    const WallsJson j = walls_json(plans);
    io::write_json(dir / "walls.geojson", j.walls);
    io::write_json(dir / "rooms_from_walls.geojson", j.faces);
    io::write_json(dir / "openings.geojson", j.openings);
}

namespace {

// A room's free columns stop at the first column occupied by its wall, whose surface lies somewhere inside
// that column. The outlines are traced on quarters of columns: of an occupied column next to a room's column
// (4-neighbours), the room takes the quarters on its side of the column's points nearest to it
// (RoomVolume::surface: per row or column of quarters, else over the whole column), or the half next to it
// where the column holds no point in the band (or the volume has no surfaces); the smaller id where two
// rooms claim a quarter. An edge at a wall lies on the wall's surface to a quarter of a voxel, the rooms on
// the two sides of a one-column wall stop at its two faces, a pillar's hole is the pillar. Edges at unknown
// space (a window, the unseen outside) stay.
std::map<int, MultiPolygon> to_wall_surfaces(const std::vector<std::int32_t>& cols, const std::vector<char>& blocked, const RoomVolume& V) {
    constexpr int F = 4;  // quarters
    const int w = F * V.nx, h = F * V.ny;
    std::vector<std::int32_t> out(std::size_t(w) * std::size_t(h), 0);
    auto coarse = [&](int x, int y) { return std::size_t(y) * std::size_t(V.nx) + std::size_t(x); };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) out[std::size_t(y) * std::size_t(w) + std::size_t(x)] = cols[coarse(x / F, y / F)];
    // Whether quarter (i, j) of occupied column (cx, cy) lies between its points and its neighbour (dx, dy).
    auto on_side = [&](int cx, int cy, int i, int j, int dx, int dy) {
        const std::array<std::uint8_t, 16>* s =
            V.surface.empty() || !V.stored(cx, cy) ? nullptr : &V.surface[V.column.empty() ? coarse(cx, cy) : std::size_t(V.column[coarse(cx, cy)])];
        const int along = dx != 0 ? j : i;      // the row (or column) of quarters
        const int across = dx != 0 ? i : j;     // the quarter's place across it
        const int lo = dx != 0 ? 0 : 8, hi = lo + 4;
        int low = 256, high = -1;
        if (s && (*s)[std::size_t(lo + along)] <= (*s)[std::size_t(hi + along)]) {
            low = (*s)[std::size_t(lo + along)], high = (*s)[std::size_t(hi + along)];
        } else if (s) {
            for (int k = 0; k < 4; ++k)
                if ((*s)[std::size_t(lo + k)] <= (*s)[std::size_t(hi + k)]) low = std::min(low, int((*s)[std::size_t(lo + k)])), high = std::max(high, int((*s)[std::size_t(hi + k)]));
        }
        const int centre = (2 * across + 1) * 256 / (2 * F);
        if (high < 0) return (dx + dy < 0) ? across < F / 2 : across >= F / 2;  // no point: the half next to the room
        return (dx + dy < 0) ? centre < low : centre > high;
    };
    for (int cy = 0; cy < V.ny; ++cy)
        for (int cx = 0; cx < V.nx; ++cx) {
            if (cols[coarse(cx, cy)] != 0 || !blocked[coarse(cx, cy)]) continue;
            for (int j = 0; j < F; ++j)
                for (int i = 0; i < F; ++i) {
                    std::int32_t best = 0;
                    for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
                        const int u = cx + dx, v = cy + dy;
                        if (u < 0 || v < 0 || u >= V.nx || v >= V.ny || blocked[coarse(u, v)]) continue;
                        const std::int32_t l = cols[coarse(u, v)];
                        if (l > 0 && (best == 0 || l < best) && on_side(cx, cy, i, j, dx, dy)) best = l;
                    }
                    out[std::size_t(F * cy + j) * std::size_t(w) + std::size_t(F * cx + i)] = best;
                }
        }
    return label_outlines(out, w, h, V.origin.head<2>(), V.voxel / F);
}

/// OpenVDB gives every file a random UUID (36 characters after the 21-byte header start): it is replaced by one
/// derived from the rest of the file, so that the same run writes the same rooms.vdb.
void content_uuid(const fs::path& path) {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    constexpr std::size_t at = 21, len = 36;
    if (bytes.size() < at + len || bytes[at + 8] != '-' || bytes[at + 13] != '-' || bytes[at + 18] != '-' || bytes[at + 23] != '-') return;
    std::uint64_t h[2] = {1469598103934665603ull, 1099511628211ull * 7};
    for (std::size_t i = at + len; i < bytes.size(); ++i) {
        h[0] = (h[0] ^ std::uint8_t(bytes[i])) * 1099511628211ull;
        h[1] = (h[1] ^ std::uint8_t(bytes[i])) * 0x100000001b3ull + (h[0] >> 29);
    }
    const std::string id = fmt::format("{:08x}-{:04x}-4{:03x}-8{:03x}-{:012x}", std::uint32_t(h[0] >> 32), std::uint32_t(h[0] >> 16) & 0xffff,
                                       std::uint32_t(h[0]) & 0xfff, std::uint32_t(h[1] >> 52) & 0xfff, h[1] & 0xffffffffffffull);
    f.clear();
    f.seekp(std::streamoff(at));
    f.write(id.data(), std::streamsize(len));
}

}  // namespace

std::vector<std::int32_t> column_rooms(const RoomVolume& V, double z0, double z1) {
    const int k0 = std::max(0, int((z0 - V.origin.z()) / V.voxel)), k1 = std::min(V.nz - 1, int((z1 - V.origin.z()) / V.voxel));
    std::vector<std::int32_t> col(std::size_t(V.nx) * std::size_t(V.ny), 0);
    std::vector<std::pair<int, int>> counts;
    for (int y = 0; y < V.ny; ++y)
        for (int x = 0; x < V.nx; ++x) {
            counts.clear();
            for (int z = k0; z <= k1; ++z) {
                const int l = V.label_at(x, y, z);
                if (l <= 0) continue;
                auto it = std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == l; });
                if (it == counts.end()) counts.push_back({l, 1});
                else ++it->second;
            }
            // Most voxels wins; ties to the smaller id (deterministic).
            int best = 0, best_n = 0;
            for (const auto& [l, n] : counts)
                if (n > best_n || (n == best_n && l < best)) best = l, best_n = n;
            col[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)] = best;
        }
    return col;
}

std::map<int, MultiPolygon> room_footprints(const RoomVolume& V, double z0, double z1) {
    const int k0 = std::max(0, int((z0 - V.origin.z()) / V.voxel)), k1 = std::min(V.nz - 1, int((z1 - V.origin.z()) / V.voxel));
    const std::vector<std::int32_t> col = column_rooms(V, z0, z1);
    // Gaps between ray fans: far from a scanner, free space is known only along its rays, and columns between
    // them stay unknown inside the room. A column with no room and nothing occupied in the band that lies
    // between two columns of one room, within 0.5 m on each side along a row, a column or a diagonal with
    // only such columns between, is that room's (the lowest such id; one pass, so the order does not matter).
    // A room's edge at a window or at the unseen outside has no room beyond it and stays where it is. Without
    // the occupancy (a label grid alone) nothing is filled.
    if (V.state.size() != V.label.size()) return label_outlines(col, V.nx, V.ny, V.origin.head<2>(), V.voxel);
    std::vector<char> blocked(col.size(), 0);
    for (int y = 0; y < V.ny; ++y)
        for (int x = 0; x < V.nx; ++x)
            for (int z = k0; z <= k1 && !blocked[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)]; ++z)
                blocked[std::size_t(y) * std::size_t(V.nx) + std::size_t(x)] = V.state_at(x, y, z) == 2;
    const int reach = std::max(1, int(0.5 / V.voxel));
    std::vector<std::int32_t> filled = col;
    for (int y = 0; y < V.ny; ++y)
        for (int x = 0; x < V.nx; ++x) {
            const std::size_t c = std::size_t(y) * std::size_t(V.nx) + std::size_t(x);
            if (col[c] != 0 || blocked[c]) continue;
            const auto first = [&](int dx, int dy) -> std::int32_t {
                for (int k = 1; k <= reach; ++k) {
                    const int u = x + k * dx, v = y + k * dy;
                    if (u < 0 || v < 0 || u >= V.nx || v >= V.ny) return 0;
                    const std::size_t e = std::size_t(v) * std::size_t(V.nx) + std::size_t(u);
                    if (blocked[e]) return 0;
                    if (col[e] != 0) return col[e];
                }
                return 0;
            };
            std::int32_t best = 0;
            for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}, std::pair{1, 1}, std::pair{1, -1}}) {
                const std::int32_t a = first(dx, dy);
                if (a > 0 && a == first(-dx, -dy) && (best == 0 || a < best)) best = a;
            }
            filled[c] = best;
        }
    return to_wall_surfaces(filled, blocked, V);
}

RoomsJson rooms_json(const std::vector<StoreyInfo>& storeys, const RoomSegmentation& seg) {
    const RoomVolume& V = seg.volume;
    std::vector<std::map<int, MultiPolygon>> prints;
    for (const auto& st : storeys) {
        const auto [z0, z1] = footprint_band(st);
        prints.push_back(room_footprints(V, z0, z1));
    }
    nlohmann::json rooms = nlohmann::json::array(), feats = nlohmann::json::array(), doors = nlohmann::json::array();
    for (const auto& r : seg.rooms) {
        nlohmann::json j{{"id", r.id},
                         {"storeys", r.storeys},
                         {"volume_m3", r.volume_m3},
                         {"floor_area_m2", r.floor_area_m2},
                         {"z_min", r.z_min},
                         {"z_max", r.z_max},
                         {"centroid", {r.centroid.x(), r.centroid.y(), r.centroid.z()}},
                         {"neighbours", r.neighbours},
                         {"doors", r.doors}};
        rooms.push_back(j);
        for (int s : r.storeys) {
            const auto it = prints[std::size_t(s)].find(r.id);
            if (it == prints[std::size_t(s)].end()) continue;
            nlohmann::json props = j;
            props["storey"] = s;
            props.erase("centroid");
            // GIS attribute tables hold scalars: lists as text.
            props["storeys"] = j["storeys"].dump();
            props["neighbours"] = j["neighbours"].dump();
            props["doors"] = j["doors"].dump();
            feats.push_back(io::geojson_feature(multipolygon_json(it->second), props));
        }
    }
    nlohmann::json dj = nlohmann::json::array();
    for (const auto& d : seg.doors) {
        doors.push_back(io::geojson_feature({{"type", "Point"}, {"coordinates", xyz(d.centre)}},
                                            {{"id", d.id}, {"rooms", nlohmann::json{d.room_a, d.room_b}.dump()}, {"room_a", d.room_a},
                                             {"room_b", d.room_b}, {"width_m", d.width_m}, {"height_m", d.height_m}}));
        dj.push_back({{"id", d.id}, {"rooms", {d.room_a, d.room_b}}, {"centre", xyz(d.centre)}, {"width_m", d.width_m}, {"height_m", d.height_m}});
    }
    return {{{"voxel_m", V.voxel}, {"rooms", rooms}, {"doors", dj}}, io::geojson_collection(feats, "rooms"),
            io::geojson_collection(doors, "doors")};
}

PointCloud with_room(const PointCloud& points, std::span<const std::int32_t> point_room) {
    PointCloud pts = points;
    auto& room = pts.add_field("room", ScalarType::Int32);
    for (std::size_t i = 0; i < pts.size(); ++i) room.values[i] = float(point_room[i]);
    return pts;
}

void write_rooms(const fs::path& dir, const PointCloud& points, const std::vector<StoreyInfo>& storeys, const RoomSegmentation& seg) {
    write_room_files(dir, points, storeys, seg);
    io::write_cloud(dir / "rooms.ply", with_room(points, seg.point_room));  // points with their room, for CloudCompare
}

void write_room_files(const fs::path& dir, const PointCloud& points, const std::vector<StoreyInfo>& storeys, const RoomSegmentation& seg) {
    const RoomVolume& V = seg.volume;
    const RoomsJson j = rooms_json(storeys, seg);
    io::write_json(dir / "rooms.json", j.rooms);
    io::write_json(dir / "rooms.geojson", j.footprints);
    io::write_json(dir / "doors.geojson", j.doors);
    // The label grid as an OpenVDB Int32 grid (index space = the dense volume, transform = voxel size).
    openvdb::initialize();
    auto grid = openvdb::Int32Grid::create(0);
    grid->setName("rooms");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(V.voxel));
    grid->transform().postTranslate(openvdb::Vec3d(V.origin.x(), V.origin.y(), V.origin.z()));
    auto acc = grid->getAccessor();
    for (int z = 0; z < V.nz; ++z)
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x)
                if (const int l = V.label_at(x, y, z); l > 0) acc.setValue(openvdb::Coord(x, y, z), l);
    // OpenVDB writes the file itself: to a temporary name, renamed when complete, removed on failure.
    const auto tmp = dir / "rooms.vdb.tmp";
    try {
        openvdb::io::File f(tmp.string());
        f.write({grid});
        f.close();
        content_uuid(tmp);
        fs::rename(tmp, dir / "rooms.vdb");
    } catch (const std::exception& e) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw InputError((dir / "rooms.vdb").string(), std::string("cannot write: ") + e.what());
    }
    // Top views: the label at 1 m above each storey's floor, points of that storey over it.
    for (const auto& st : storeys) {
        const Eigen::Vector2d lo = V.origin.head<2>(), hi = lo + Eigen::Vector2d(V.nx, V.ny) * V.voxel;
        report::PlanCanvas canvas(lo, hi, 40, fmt::format("storey {}: {} rooms, {} doors (voxel {} m)", st.index, seg.rooms.size(),
                                                          seg.doors.size(), V.voxel));
        const int kz = std::clamp(int((st.floor_z + 1.0 - V.origin.z()) / V.voxel), 0, V.nz - 1);
        for (int y = 0; y < V.ny; ++y)
            for (int x = 0; x < V.nx; ++x) {
                const int l = V.label_at(x, y, kz);
                if (l <= 0) continue;
                const Eigen::Vector2d a = V.origin.head<2>() + Eigen::Vector2d(x, y) * V.voxel;
                canvas.polygon({a, a + Eigen::Vector2d(V.voxel, 0), a + Eigen::Vector2d(V.voxel, V.voxel), a + Eigen::Vector2d(0, V.voxel)},
                               report::palette(l, 0.55), {0, 0, 0, 0}, 0);
            }
        canvas.points(points, st.floor_z + 0.3, std::min(st.z_max, st.floor_z + 2.0));
        for (const auto& r : seg.rooms)
            if (std::find(r.storeys.begin(), r.storeys.end(), st.index) != r.storeys.end())
                canvas.text(r.centroid.head<2>(), fmt::format("{} ({:.0f} m²)", r.id, r.floor_area_m2), 14, {0, 0, 0, 1});
        for (const auto& d : seg.doors) canvas.circle(d.centre.head<2>(), 5, {0.8, 0, 0, 1});
        canvas.write_png(dir / fmt::format("rooms_{}.png", st.index));
    }
}

NavGraphJson navgraph_json(const NavGraph& g) {
    nlohmann::json feats = nlohmann::json::array(), nodes = nlohmann::json::array(), links = nlohmann::json::array();
    for (const auto& n : g.nodes) {
        nlohmann::json props{{"id", n.id}, {"storey", n.storey}, {"kind", n.kind}, {"room", n.room}, {"door", n.door}};
        feats.push_back(io::geojson_feature({{"type", "Point"}, {"coordinates", xyz(n.position)}}, props));
        props["position"] = xyz(n.position);
        nodes.push_back(props);
    }
    for (const auto& l : g.links) {
        nlohmann::json line = nlohmann::json::array();
        for (const auto& q : l.polyline) line.push_back(xyz(q));
        nlohmann::json props{{"id", l.id},          {"from", l.a + 1},          {"to", l.b + 1}, {"length_m", l.length_m},
                             {"clearance_m", l.clearance_m}, {"step_m", l.step_m}, {"via", l.via}};
        feats.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", line}}, props));
        props["polyline"] = line;
        links.push_back(props);
    }
    // The walkable area per storey, run-length coded row by row from cell (0, 0): `route` snaps points to
    // links they see across it.
    nlohmann::json walk = nlohmann::json::array();
    for (const auto& R : g.rasters) {
        nlohmann::json runs = nlohmann::json::array();
        std::uint8_t cur = 0;
        std::size_t len = 0;
        for (std::uint8_t v : R.walkable) {
            if ((v != 0) != (cur != 0)) {
                runs.push_back(len);
                cur = v != 0;
                len = 0;
            }
            ++len;
        }
        runs.push_back(len);
        walk.push_back({{"storey", R.storey}, {"origin", {R.origin.x(), R.origin.y()}}, {"cell_m", R.cell}, {"width", R.w}, {"height", R.h},
                        {"runs", runs}});
    }
    return {io::geojson_collection(feats, "navgraph"), {{"nodes", nodes}, {"links", links}, {"walkable", walk}}};
}

void write_navgraph(const fs::path& dir, const NavGraph& g) {
    const NavGraphJson j = navgraph_json(g);
    io::write_json(dir / "navgraph.geojson", j.geojson);
    io::write_json(dir / "navgraph.json", j.graph);
    std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\">\n"
                    "  <key id=\"x\" for=\"node\" attr.name=\"x\" attr.type=\"double\"/>\n"
                    "  <key id=\"y\" for=\"node\" attr.name=\"y\" attr.type=\"double\"/>\n"
                    "  <key id=\"z\" for=\"node\" attr.name=\"z\" attr.type=\"double\"/>\n"
                    "  <key id=\"storey\" for=\"node\" attr.name=\"storey\" attr.type=\"int\"/>\n"
                    "  <key id=\"kind\" for=\"node\" attr.name=\"kind\" attr.type=\"string\"/>\n"
                    "  <key id=\"room\" for=\"node\" attr.name=\"room\" attr.type=\"int\"/>\n"
                    "  <key id=\"length\" for=\"edge\" attr.name=\"length_m\" attr.type=\"double\"/>\n"
                    "  <key id=\"clearance\" for=\"edge\" attr.name=\"clearance_m\" attr.type=\"double\"/>\n"
                    "  <key id=\"via\" for=\"edge\" attr.name=\"via\" attr.type=\"string\"/>\n"
                    "  <graph id=\"navgraph\" edgedefault=\"undirected\">\n";
    for (const auto& n : g.nodes)
        x += fmt::format("    <node id=\"n{}\"><data key=\"x\">{:.3f}</data><data key=\"y\">{:.3f}</data><data key=\"z\">{:.3f}</data>"
                         "<data key=\"storey\">{}</data><data key=\"kind\">{}</data><data key=\"room\">{}</data></node>\n",
                         n.id, n.position.x(), n.position.y(), n.position.z(), n.storey, n.kind, n.room);
    for (const auto& l : g.links)
        x += fmt::format("    <edge id=\"e{}\" source=\"n{}\" target=\"n{}\"><data key=\"length\">{:.3f}</data>"
                         "<data key=\"clearance\">{:.3f}</data><data key=\"via\">{}</data></edge>\n",
                         l.id, l.a + 1, l.b + 1, l.length_m, l.clearance_m, l.via);
    x += "  </graph>\n</graphml>\n";
    io::write_text_file(dir / "navgraph.graphml", x);
    for (const auto& R : g.rasters) {
        const Eigen::Vector2d lo = R.origin, hi = lo + Eigen::Vector2d(R.w, R.h) * R.cell;
        report::PlanCanvas canvas(lo, hi, 40, fmt::format("storey {}: walkable (green), walls (black), objects (orange)", R.storey));
        for (int y = 0; y < R.h; ++y)
            for (int xx = 0; xx < R.w; ++xx) {
                const std::size_t k = std::size_t(y) * std::size_t(R.w) + std::size_t(xx);
                report::Colour col;
                if (R.walkable[k]) col = {0.55, 0.85, 0.55, 1};
                else if (R.cls[k] == 1) col = {0.85, 0.9, 0.85, 1};
                else if (R.cls[k] == 2) col = {0.1, 0.1, 0.1, 1};
                else if (R.cls[k] == 3) col = {0.95, 0.6, 0.2, 1};
                else continue;
                const Eigen::Vector2d a = R.origin + Eigen::Vector2d(xx, y) * R.cell;
                canvas.polygon({a, a + Eigen::Vector2d(R.cell, 0), a + Eigen::Vector2d(R.cell, R.cell), a + Eigen::Vector2d(0, R.cell)}, col, {0, 0, 0, 0}, 0);
            }
        for (const auto& l : g.links) {
            if (g.nodes[std::size_t(l.a)].storey != R.storey) continue;
            std::vector<Eigen::Vector2d> pl;
            for (const auto& q : l.polyline) pl.push_back(q.head<2>());
            if (l.via == "shortcut" || l.via == "lattice") canvas.polyline(pl, report::Colour{0.45, 0.55, 1.0, 0.8}, 1);
            else canvas.polyline(pl, l.via.empty() ? report::Colour{0.1, 0.2, 0.9, 1} : report::Colour{0.8, 0, 0.8, 1}, 2);
        }
        for (const auto& n : g.nodes)
            if (n.storey == R.storey)
                canvas.circle(n.position.head<2>(), n.kind == "door" ? 5 : 3,
                              n.kind == "door" ? report::Colour{0.8, 0, 0.8, 1}
                              : n.degree >= 3  ? report::Colour{0.8, 0, 0, 1}
                                               : report::Colour{0.2, 0.2, 0.2, 1});
        canvas.write_png(dir / fmt::format("walkable_{}.png", R.storey));
    }
}

}  // namespace indoormap::outputs
