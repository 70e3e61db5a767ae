// preprocess, walls, rooms, navgraph, route and run: the stages as `indoormap run` wires them
// (pipeline/run.hpp), each with the GIL released while it works, an optional progress callback between
// stages and Ctrl-C honoured there.
#include "params.hpp"
#include "results.hpp"

#include "indoormap/core/error.hpp"
#include "indoormap/pipeline/output_dir.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <limits>

namespace indoormap::py {

namespace {

/// One call of a stage function: its context and clock, and the progress callback progress(stage, done,
/// total), called after each stage from the thread that runs it, which takes the GIL for it. An exception of
/// the callback, or a KeyboardInterrupt waiting, cancels the work and is raised from the call.
class Call {
public:
    Call(const py::object& progress, int threads, std::size_t stages)
        : progress_(progress), total_(stages), ctx_(options(threads)), clock_(ctx_) {
        if (!progress_.is_none() && !PyCallable_Check(progress_.ptr())) throw py::type_error("progress must be callable as progress(stage, done, total)");
        if (threads < 0) throw UsageError("threads must be 0 (all cores) or more");
        clock_.on_lap = [this](const std::string& stage) { lap(stage); };
    }
    Context& ctx() { return ctx_; }
    pipeline::StageClock& clock() { return clock_; }

    /// f() with the GIL released.
    template <class F>
    auto run(F&& f) {
        std::optional<decltype(f())> r;
        try {
            py::gil_scoped_release release;
            r.emplace(f());
        } catch (const Cancelled&) {
            if (error_) {
                py::error_already_set e = std::move(*error_);
                error_.reset();
                throw e;
            }
            throw;
        }
        return std::move(*r);
    }

private:
    static ContextOptions options(int threads) {
        ContextOptions o;
        o.threads = threads;
        o.log_level = spdlog::level::warn;
        o.progress = ProgressStyle::None;
        return o;
    }
    void lap(const std::string& stage) {
        py::gil_scoped_acquire gil;
        try {
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            ++done_;
            if (!progress_.is_none()) progress_(stage, done_, total_);
        } catch (py::error_already_set& e) {
            error_.emplace(std::move(e));
            ctx_.cancel();
        }
    }
    py::object progress_;
    std::size_t total_, done_ = 0;
    Context ctx_;
    pipeline::StageClock clock_;
    std::optional<py::error_already_set> error_;
};

ScanSetPtr scans_arg(const ScanSetPtr& scans) {
    if (!scans) throw py::type_error("scans must be an indoormap.ScanSet (indoormap.read or ScanSet.from_numpy)");
    if (scans->points.empty()) throw InputError(scans->scans.empty() ? "points" : scans->scans.front().source, "no points");
    return scans;
}

/// The stages up to `last`, as run wires them, for the stage function `function` whose own parameters are
/// `section`'s; the GIL released, a progress lap per stage.
pipeline::Building built(const ScanSetPtr& s, const py::object& progress, int threads, const py::kwargs& params, const char* section,
                         const char* function, pipeline::Stage last) {
    const auto cfg = make_config(params, section, function);
    const auto scans = scans_arg(s);
    Call call(progress, threads, pipeline::stage_count(cfg, last));
    return call.run([&] { return pipeline::build(*scans, cfg, call.ctx(), call.clock(), last); });
}

std::shared_ptr<Preprocessed> run_preprocess(const ScanSetPtr& s, const py::object& progress, int threads, const py::kwargs& params) {
    auto out = std::make_shared<Preprocessed>();
    out->pre = built(s, progress, threads, params, "preprocess", "preprocess", pipeline::Stage::Preprocess).pre;
    return out;
}

std::shared_ptr<Walls> run_walls(const ScanSetPtr& s, const py::object& progress, int threads, const py::kwargs& params) {
    auto out = std::make_shared<Walls>();
    out->plans = built(s, progress, threads, params, "walls", "walls", pipeline::Stage::Walls).plans;
    return out;
}

std::shared_ptr<Rooms> run_rooms(const ScanSetPtr& s, const py::object& progress, int threads, const py::kwargs& params) {
    pipeline::Building b = built(s, progress, threads, params, "rooms", "rooms", pipeline::Stage::Rooms);
    auto out = std::make_shared<Rooms>();
    out->seg = std::move(b.rooms);
    out->storeys = std::move(b.pre.storeys);
    return out;
}

std::shared_ptr<Graph> run_navgraph(const ScanSetPtr& s, const py::object& progress, int threads, const py::kwargs& params) {
    auto out = std::make_shared<Graph>();
    out->graph = built(s, progress, threads, params, "navigation", "navgraph", pipeline::Stage::Navigation).graph;
    return out;
}

Eigen::Vector3d point_arg(const py::handle& p, const char* what) {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(p);
    if (!a || a.ndim() != 1 || a.shape(0) != 3) throw py::value_error(std::string(what) + " must be a point (x, y, z)");
    const Eigen::Vector3d v(a.at(0), a.at(1), a.at(2));
    if (!v.allFinite()) throw py::value_error(std::string(what) + " must be finite");
    return v;
}

std::shared_ptr<Routes> run_route(const std::shared_ptr<Graph>& g, const py::handle& a, const py::handle& b, std::size_t alternatives,
                                  double agent_radius, double max_step) {
    if (!g) throw py::type_error("graph must be an indoormap.NavGraph (indoormap.navgraph)");
    if (alternatives < 1 || alternatives > 100) throw UsageError("alternatives must be 1 to 100");
    if (!(agent_radius >= 0) || std::isinf(agent_radius)) throw UsageError("agent_radius must be a finite number of metres, 0 or more");
    if (!(max_step > 0)) throw UsageError("max_step must be more than 0 m");
    const Eigen::Vector3d from = point_arg(a, "a"), to = point_arg(b, "b");
    auto out = std::make_shared<Routes>();
    AgentProfile agent;
    agent.radius_m = agent_radius;
    agent.max_step_m = max_step;
    py::gil_scoped_release release;
    out->routes = k_shortest_routes(g->graph, from, to, alternatives, agent);
    return out;
}

py::object run_run(const ScanSetPtr& s, const std::filesystem::path& dir, bool overwrite, const std::string& title, bool laz,
                   const py::object& progress, int threads, const py::kwargs& params) {
    auto cfg = make_config(params, "", "run");
    const auto scans = scans_arg(s);
    std::vector<std::filesystem::path> inputs;
    for (const auto& scan : scans->scans)
        if (scan.source != "points") inputs.push_back(scan.source);
    pipeline::prepare_output_dir(dir, overwrite, inputs, pipeline::run_files(laz));
    Call call(progress, threads, pipeline::stage_count(cfg, pipeline::Stage::Navigation) + 2);  // and the exports, the report
    pipeline::RunFolderOptions fo;
    fo.title = title;
    fo.laz = laz;
    const auto summary = call.run([&] {
        const pipeline::Building b = pipeline::build(*scans, cfg, call.ctx(), call.clock());
        return pipeline::write_run_folder(dir, *scans, b, cfg, fo, call.clock());
    });
    return to_python(summary);
}

}  // namespace

void bind_stages(py::module_& m) {
    m.def("preprocess", &run_preprocess, py::arg("scans"), py::kw_only(), py::arg("progress") = py::none(), py::arg("threads") = 0,
          "Storeys, dynamic objects, voxel grid (as indoormap run). Parameters: the preprocess section of "
          "indoormap.defaults(), or 'section.key'");
    m.def("walls", &run_walls, py::arg("scans"), py::kw_only(), py::arg("progress") = py::none(), py::arg("threads") = 0,
          "Preprocess, then wall segments, room faces and openings per storey. Parameters: the walls section, or 'section.key'");
    m.def("rooms", &run_rooms, py::arg("scans"), py::kw_only(), py::arg("progress") = py::none(), py::arg("threads") = 0,
          "Preprocess, walls (with use_walls), then the 3D rooms and doors. Parameters: the rooms section, or 'section.key'");
    m.def("navgraph", &run_navgraph, py::arg("scans"), py::kw_only(), py::arg("progress") = py::none(), py::arg("threads") = 0,
          "Every stage up to the navigation graph, the rooms attached. Parameters: the navigation section, or 'section.key'");
    m.def("route", &run_route, py::arg("graph"), py::arg("a"), py::arg("b"), py::kw_only(), py::arg("alternatives") = 1,
          py::arg("agent_radius") = 0.0, py::arg("max_step") = std::numeric_limits<double>::infinity(),
          "Shortest route from a to b (x, y, z) and alternatives-1 more, as indoormap route --alternatives --agent-radius --max-step");
    m.def("run", &run_run, py::arg("scans"), py::arg("out_dir"), py::kw_only(), py::arg("overwrite") = false, py::arg("title") = "indoormap",
          py::arg("laz") = false, py::arg("progress") = py::none(), py::arg("threads") = 0,
          "The whole building into out_dir, every file of indoormap run; returns summary.json. Parameters as 'section.key' or "
          "section={key: value}");
    m.def("defaults", &defaults, "Every parameter with its default, as indoormap config --defaults: {section: {key: value}}");
}

}  // namespace indoormap::py
