// Preprocessed, Walls, Rooms, NavGraph and Routes: the JSON views are those of the files the CLI writes
// (walls.geojson, rooms.json, rooms.geojson, navgraph.json, route's output), made by the same functions.
#include "results.hpp"

#include "indoormap/preprocess/storeys.hpp"

#include <fmt/format.h>

namespace indoormap::py {

const outputs::WallsJson& Walls::geojson() {
    if (!json) json = outputs::walls_json(plans);
    return *json;
}

const outputs::RoomsJson& Rooms::files() {
    if (!json) json = outputs::rooms_json(storeys, seg);
    return *json;
}

const outputs::NavGraphJson& Graph::files() {
    if (!json) json = outputs::navgraph_json(graph);
    return *json;
}

namespace {

py::list feature_properties(const nlohmann::json& collection) {
    py::list l;
    for (const auto& f : collection["features"]) l.append(to_python(f["properties"]));
    return l;
}

py::array wall_segments(const Walls& w) {
    std::size_t n = 0;
    for (const auto& fp : w.plans) n += fp.walls.size();
    py::array_t<double> a({py::ssize_t(n), py::ssize_t(2), py::ssize_t(2)});
    auto m = a.mutable_unchecked<3>();
    py::ssize_t k = 0;
    for (const auto& fp : w.plans)
        for (const auto& wall : fp.walls) {
            m(k, 0, 0) = wall.a.x(), m(k, 0, 1) = wall.a.y(), m(k, 1, 0) = wall.b.x(), m(k, 1, 1) = wall.b.y();
            ++k;
        }
    return a;
}

py::array route_polyline(const Route& r) {
    py::array_t<double> a({py::ssize_t(r.polyline.size()), py::ssize_t(3)});
    for (std::size_t i = 0; i < r.polyline.size(); ++i)
        for (int d = 0; d < 3; ++d) a.mutable_at(py::ssize_t(i), py::ssize_t(d)) = r.polyline[i][d];
    return a;
}

void bind_preprocessed(py::module_& m) {
    py::class_<Preprocessed, std::shared_ptr<Preprocessed>>(m, "Preprocessed", "The cleaned cloud and the storeys")
        .def_property_readonly("points", [](const Preprocessed& p) { return world_points(p.pre.cloud); }, "(N, 3) float64 world coordinates of the cleaned cloud")
        .def_property_readonly("storeys", [](const Preprocessed& p) { return to_python(storeys_to_json(p.pre.storeys)["storeys"]); }, "storeys.json's storeys")
        .def("__len__", [](const Preprocessed& p) { return p.pre.cloud.size(); })
        .def("__repr__", [](const Preprocessed& p) { return fmt::format("<indoormap.Preprocessed {} points, {} storeys>", p.pre.cloud.size(), p.pre.storeys.size()); });
}

void bind_walls(py::module_& m) {
    py::class_<Walls, std::shared_ptr<Walls>>(m, "Walls", "Wall segments, room faces and openings per storey")
        .def_property_readonly("segments", &wall_segments, "(K, 2, 2) float64: each wall's two ends (x, y), in walls.geojson's order")
        .def_property_readonly("walls", [](Walls& w) { return feature_properties(w.geojson().walls); }, "each wall's properties in walls.geojson")
        .def("to_geojson", [](Walls& w) { return to_python(w.geojson().walls); }, "walls.geojson as a dict")
        .def("faces_geojson", [](Walls& w) { return to_python(w.geojson().faces); }, "rooms_from_walls.geojson as a dict")
        .def("openings_geojson", [](Walls& w) { return to_python(w.geojson().openings); }, "openings.geojson as a dict")
        .def("__len__", [](const Walls& w) { std::size_t n = 0; for (const auto& fp : w.plans) n += fp.walls.size(); return n; })
        .def("__repr__", [](const Walls& w) {
            std::size_t n = 0;
            for (const auto& fp : w.plans) n += fp.walls.size();
            return fmt::format("<indoormap.Walls {} walls on {} storeys>", n, w.plans.size());
        });
}

void bind_rooms(py::module_& m) {
    py::class_<Rooms, std::shared_ptr<Rooms>>(m, "Rooms", "3D rooms, their doors and the room of every input point")
        .def_property_readonly("labels", [](const py::object& self) {
            const auto& r = *self.cast<std::shared_ptr<Rooms>>();
            return view(r.seg.point_room.data(), r.seg.point_room.size(), self);
        }, "int32 room id of every input point (0: none), a read-only view")
        .def_property_readonly("rooms", [](Rooms& r) { return to_python(r.files().rooms["rooms"]); }, "rooms.json's rooms")
        .def_property_readonly("doors", [](Rooms& r) { return to_python(r.files().rooms["doors"]); }, "rooms.json's doors")
        .def_property_readonly("voxel_m", [](const Rooms& r) { return r.seg.volume.voxel; })
        .def_property_readonly("storeys", [](const Rooms& r) { return to_python(storeys_to_json(r.storeys)["storeys"]); }, "storeys.json's storeys: those the rooms were found in")
        .def("to_json", [](Rooms& r) { return to_python(r.files().rooms); }, "rooms.json as a dict")
        .def("to_geojson", [](Rooms& r) { return to_python(r.files().footprints); }, "rooms.geojson (footprints per room and storey) as a dict")
        .def("doors_geojson", [](Rooms& r) { return to_python(r.files().doors); }, "doors.geojson as a dict")
        .def("__len__", [](const Rooms& r) { return r.seg.rooms.size(); })
        .def("__repr__", [](const Rooms& r) { return fmt::format("<indoormap.Rooms {} rooms, {} doors>", r.seg.rooms.size(), r.seg.doors.size()); });
}

void bind_graph(py::module_& m) {
    py::class_<Graph, std::shared_ptr<Graph>>(m, "NavGraph", "The navigation graph: nodes (with their rooms and doors) and links")
        .def_property_readonly("nodes", [](Graph& g) { return to_python(g.files().graph["nodes"]); }, "navgraph.json's nodes")
        .def_property_readonly("links", [](Graph& g) { return to_python(g.files().graph["links"]); }, "navgraph.json's links")
        .def_property_readonly("positions", [](const Graph& g) {
            py::array_t<double> a({py::ssize_t(g.graph.nodes.size()), py::ssize_t(3)});
            for (std::size_t i = 0; i < g.graph.nodes.size(); ++i)
                for (int d = 0; d < 3; ++d) a.mutable_at(py::ssize_t(i), py::ssize_t(d)) = g.graph.nodes[i].position[d];
            return a;
        }, "(nodes, 3) float64 node positions")
        .def("to_json", [](Graph& g) { return to_python(g.files().graph); }, "navgraph.json as a dict")
        .def("to_geojson", [](Graph& g) { return to_python(g.files().geojson); }, "navgraph.geojson as a dict")
        .def("__repr__", [](const Graph& g) { return fmt::format("<indoormap.NavGraph {} nodes, {} links>", g.graph.nodes.size(), g.graph.links.size()); });
}

void bind_route(py::module_& m) {
    py::class_<Route>(m, "Route", "One route: its length, nodes, links and polyline")
        .def_readonly("length_m", &Route::length_m)
        .def_property_readonly("nodes", [](const Route& r) { return py::cast(r.nodes); })
        .def_property_readonly("links", [](const Route& r) { return py::cast(r.links); })
        .def_property_readonly("polyline", &route_polyline, "(points, 3) float64")
        .def("__repr__", [](const Route& r) { return fmt::format("<indoormap.Route {:.2f} m over {} nodes>", r.length_m, r.nodes.size()); });
}

void bind_routes(py::module_& m) {
    py::class_<Routes, std::shared_ptr<Routes>>(m, "Routes", "The shortest route and its alternatives, shortest first")
        .def("__len__", [](const Routes& r) { return r.routes.size(); })
        .def("__getitem__", [](const Routes& r, py::ssize_t i) {
            if (i < 0) i += py::ssize_t(r.routes.size());
            if (i < 0 || std::size_t(i) >= r.routes.size()) throw py::index_error("route index out of range");
            return r.routes[std::size_t(i)];
        })
        .def("to_geojson", [](const Routes& r) { return to_python(outputs::routes_geojson(r.routes)); }, "what indoormap route prints, as a dict")
        .def("__repr__", [](const Routes& r) { return fmt::format("<indoormap.Routes {}>", r.routes.size()); });
}

}  // namespace

void bind_results(py::module_& m) {
    bind_preprocessed(m);
    bind_walls(m);
    bind_rooms(m);
    bind_graph(m);
    bind_route(m);
    bind_routes(m);
}

}  // namespace indoormap::py
