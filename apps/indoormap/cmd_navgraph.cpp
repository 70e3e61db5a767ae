// indoormap navgraph IN... --out DIR — navigation network (seed 002); indoormap route — shortest routes.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/file.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/report/plan_canvas.hpp"

#include <fmt/format.h>

#include <cstdio>

namespace indoormap::cli {

namespace {

struct NavOptions {
    ScanInput in;
    std::string out;
    bool overwrite = false;
    NavParams p;
};

nlohmann::json xyz(const Eigen::Vector3d& v) {
    return {std::round(v.x() * 1e3) / 1e3, std::round(v.y() * 1e3) / 1e3, std::round(v.z() * 1e3) / 1e3};
}

void write_outputs(const std::filesystem::path& dir, const NavGraph& g) {
    nlohmann::json feats = nlohmann::json::array(), nodes = nlohmann::json::array(), links = nlohmann::json::array();
    for (const auto& n : g.nodes) {
        const std::string kind = n.degree == 1 ? "end" : n.degree >= 3 ? "junction" : "bend";
        feats.push_back(io::geojson_feature({{"type", "Point"}, {"coordinates", xyz(n.position)}},
                                            {{"id", n.id}, {"storey", n.storey}, {"kind", kind}, {"room", n.room}}));
        nodes.push_back({{"id", n.id}, {"storey", n.storey}, {"kind", kind}, {"room", n.room}, {"position", xyz(n.position)}});
    }
    for (const auto& l : g.links) {
        nlohmann::json line = nlohmann::json::array();
        for (const auto& q : l.polyline) line.push_back(xyz(q));
        feats.push_back(io::geojson_feature({{"type", "LineString"}, {"coordinates", line}},
                                            {{"id", l.id}, {"from", l.a + 1}, {"to", l.b + 1}, {"length_m", l.length_m}, {"clearance_m", l.clearance_m}}));
        links.push_back({{"id", l.id}, {"from", l.a + 1}, {"to", l.b + 1}, {"length_m", l.length_m}, {"clearance_m", l.clearance_m},
                         {"polyline", line}});
    }
    io::write_json(dir / "navgraph.geojson", io::geojson_collection(feats, "navgraph"));
    io::write_json(dir / "navgraph.json", {{"nodes", nodes}, {"links", links}});
    std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\">\n"
                    "  <key id=\"x\" for=\"node\" attr.name=\"x\" attr.type=\"double\"/>\n"
                    "  <key id=\"y\" for=\"node\" attr.name=\"y\" attr.type=\"double\"/>\n"
                    "  <key id=\"z\" for=\"node\" attr.name=\"z\" attr.type=\"double\"/>\n"
                    "  <key id=\"storey\" for=\"node\" attr.name=\"storey\" attr.type=\"int\"/>\n"
                    "  <key id=\"length\" for=\"edge\" attr.name=\"length_m\" attr.type=\"double\"/>\n"
                    "  <key id=\"clearance\" for=\"edge\" attr.name=\"clearance_m\" attr.type=\"double\"/>\n"
                    "  <graph id=\"navgraph\" edgedefault=\"undirected\">\n";
    for (const auto& n : g.nodes)
        x += fmt::format("    <node id=\"n{}\"><data key=\"x\">{:.3f}</data><data key=\"y\">{:.3f}</data><data key=\"z\">{:.3f}</data>"
                         "<data key=\"storey\">{}</data></node>\n",
                         n.id, n.position.x(), n.position.y(), n.position.z(), n.storey);
    for (const auto& l : g.links)
        x += fmt::format("    <edge id=\"e{}\" source=\"n{}\" target=\"n{}\"><data key=\"length\">{:.3f}</data>"
                         "<data key=\"clearance\">{:.3f}</data></edge>\n",
                         l.id, l.a + 1, l.b + 1, l.length_m, l.clearance_m);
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
            canvas.polyline(pl, {0.1, 0.2, 0.9, 1}, 2);
        }
        for (const auto& n : g.nodes)
            if (n.storey == R.storey) canvas.circle(n.position.head<2>(), 3, n.degree >= 3 ? report::Colour{0.8, 0, 0, 1} : report::Colour{0.2, 0.2, 0.2, 1});
        canvas.write_png(dir / fmt::format("walkable_{}.png", R.storey));
    }
}

int run_navgraph(const NavOptions& o, const GlobalOptions& gl) {
    auto ctx = make_context(gl);
    const std::filesystem::path dir(o.out);
    prepare_output_dir(dir, o.overwrite, o.in.paths(), {"navgraph.geojson", "navgraph.json", "navgraph.graphml"});
    const ScanSet scans = o.in.read(*ctx);
    PreprocessParams pp;
    pp.outliers = pp.mls = false;
    const auto pre = preprocess(scans, pp, *ctx);
    const NavGraph g = build_navgraph(pre.cloud, pre.storeys, o.p, *ctx);
    std::filesystem::create_directories(dir);
    write_outputs(dir, g);
    std::printf("%zu storeys, %zu nodes, %zu links -> %s\n", g.rasters.size(), g.nodes.size(), g.links.size(), dir.string().c_str());
    return 0;
}

struct RouteOptions {
    std::string graph, from, to;
};

Eigen::Vector3d parse_point(const std::string& s, const char* what) {
    Eigen::Vector3d v;
    if (std::sscanf(s.c_str(), "%lf,%lf,%lf", &v.x(), &v.y(), &v.z()) != 3) throw UsageError(fmt::format("{} must be X,Y,Z (got '{}')", what, s));
    return v;
}

int run_route(const RouteOptions& o) {
    const auto path = std::filesystem::path(o.graph) / "navgraph.json";
    const auto j = io::read_json(path);
    NavGraph g;
    try {
        for (const auto& n : j.at("nodes")) {
            NavNode nd;
            nd.id = n.at("id").get<int>();
            nd.storey = n.at("storey").get<int>();
            nd.position = {n.at("position")[0].get<double>(), n.at("position")[1].get<double>(), n.at("position")[2].get<double>()};
            g.nodes.push_back(nd);
        }
        for (const auto& l : j.at("links")) {
            NavLink lk;
            lk.id = l.at("id").get<int>();
            lk.a = l.at("from").get<int>() - 1;
            lk.b = l.at("to").get<int>() - 1;
            lk.length_m = l.at("length_m").get<double>();
            for (const auto& q : l.at("polyline")) lk.polyline.emplace_back(q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
            g.links.push_back(lk);
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path.string(), std::string("not a navgraph.json: ") + e.what());
    }
    const auto r = shortest_route(g, parse_point(o.from, "--from"), parse_point(o.to, "--to"));
    if (!r) {
        std::fprintf(stderr, "error: no route between the two points\n");
        return 1;
    }
    nlohmann::json line = nlohmann::json::array();
    for (const auto& q : r->polyline) line.push_back(xyz(q));
    std::printf("%s\n", io::geojson_collection({io::geojson_feature({{"type", "LineString"}, {"coordinates", line}},
                                                                    {{"length_m", r->length_m}, {"nodes", r->nodes}})},
                                               "route")
                            .dump()
                            .c_str());
    std::fprintf(stderr, "route length %.2f m over %zu nodes\n", r->length_m, r->nodes.size());
    return 0;
}

}  // namespace

void add_navgraph(CLI::App& app, Runner* run) {
    auto o = std::make_shared<NavOptions>();
    auto* cmd = app.add_subcommand("navgraph", "Navigation network: walkable area, skeleton graph per storey");
    o->in.add_to(cmd);
    cmd->add_option("--out", o->out, "Output folder")->required();
    cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty --out folder");
    cmd->add_option("--cell", o->p.cell_m, "Raster cell [m]")->capture_default_str();
    cmd->add_option("--agent-radius", o->p.agent_radius_m, "Pedestrian radius [m]")->capture_default_str();
    cmd->add_option("--min-spur", o->p.min_spur_m, "Dead ends shorter than this are pruned [m]")->capture_default_str();
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_navgraph(*o, g); }; });
    auto r = std::make_shared<RouteOptions>();
    auto* rc = app.add_subcommand("route", "Shortest route on a navgraph, printed as GeoJSON");
    rc->add_option("--graph", r->graph, "Output folder of indoormap navgraph")->required();
    rc->add_option("--from", r->from, "Start X,Y,Z")->required();
    rc->add_option("--to", r->to, "Goal X,Y,Z")->required();
    rc->callback([run, r] { *run = [r](const GlobalOptions&) { return run_route(*r); }; });
}

}  // namespace indoormap::cli
