// indoormap navgraph IN... --out DIR — navigation network (seed 002); indoormap route — shortest routes.
#include "commands.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/io/cloud_io.hpp"
#include "indoormap/io/json_io.hpp"
#include "indoormap/navigation/navgraph.hpp"
#include "indoormap/preprocess/pipeline.hpp"
#include "indoormap/outputs/outputs.hpp"
#include "indoormap/outputs/stage_json.hpp"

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

int run_navgraph(const NavOptions& o, const GlobalOptions& gl) {
    auto ctx = make_context(gl);
    const std::filesystem::path dir(o.out);
    std::vector<std::string> files = outputs::kNavFiles;
    files.push_back("classes.ply");
    prepare_output_dir(dir, o.overwrite, o.in.paths(), files);
    const ScanSet scans = o.in.read(*ctx);
    PreprocessParams pp;
    pp.outliers = pp.mls = false;
    const auto pre = preprocess(scans, pp, *ctx);
    const NavGraph g = build_navgraph(pre.cloud, pre.storeys, o.p, *ctx);
    std::filesystem::create_directories(dir);
    outputs::write_navgraph(dir, g);
    // Labelled points (floor / wall / object by the rasters' rule), as CloudCompare scalar fields.
    const auto labels = outputs::label_points(pre.cloud, pre.storeys, g, nullptr, o.p);
    PointCloud pts = pre.cloud;
    pts.classification.assign(labels.cls.begin(), labels.cls.end());
    io::write_cloud(dir / "classes.ply", pts);
    std::printf("%zu storeys, %zu nodes, %zu links -> %s\n", g.rasters.size(), g.nodes.size(), g.links.size(), dir.string().c_str());
    return 0;
}

struct RouteOptions {
    std::string graph, from, to;
    std::size_t alternatives = 1;
    AgentProfile agent;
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
        g = navgraph_from_json(j);
    } catch (const std::exception& e) {
        throw InputError(path.string(), std::string("not a navgraph.json: ") + e.what());
    }
    const auto routes = k_shortest_routes(g, parse_point(o.from, "--from"), parse_point(o.to, "--to"), o.alternatives, o.agent);
    if (routes.empty()) {
        std::fprintf(stderr, "error: no route between the two points for this agent\n");
        return 1;
    }
    for (std::size_t k = 0; k < routes.size(); ++k)
        std::fprintf(stderr, "route %zu: %.2f m over %zu nodes\n", k + 1, routes[k].length_m, routes[k].nodes.size());
    std::printf("%s\n", outputs::routes_geojson(routes).dump().c_str());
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
    cmd->add_option("--shortcut-max", o->p.shortcut_max_m, "Straight links between nodes that see each other, up to this far [m] (0: none)")
        ->capture_default_str();
    cmd->add_option("--shortcut-saving", o->p.shortcut_min_saving, "... when they shorten the way between them by this share")
        ->capture_default_str();
    cmd->add_option("--lattice", o->p.lattice_m, "Open floor: lattice nodes this far apart, linked to what they see within 2.3x [m] (0: none)")
        ->capture_default_str();
    cmd->callback([run, o] { *run = [o](const GlobalOptions& g) { return run_navgraph(*o, g); }; });
    auto r = std::make_shared<RouteOptions>();
    auto* rc = app.add_subcommand("route", "Shortest route on a navgraph, printed as GeoJSON");
    rc->add_option("--graph", r->graph, "Output folder of indoormap navgraph")->required();
    rc->add_option("--from", r->from, "Start X,Y,Z")->required();
    rc->add_option("--to", r->to, "Goal X,Y,Z")->required();
    rc->add_option("--alternatives", r->alternatives, "Routes to find: the shortest and K-1 alternatives (Yen)")
        ->capture_default_str()
        ->check(CLI::Range(std::size_t(1), std::size_t(100)));
    rc->add_option("--agent-radius", r->agent.radius_m, "Agent radius: links with less clearance are not used [m]")->capture_default_str();
    rc->add_option("--max-step", r->agent.max_step_m, "Highest step the agent takes: steeper links (stairs) are not used [m]");
    rc->callback([run, r] { *run = [r](const GlobalOptions&) { return run_route(*r); }; });
}

}  // namespace indoormap::cli
