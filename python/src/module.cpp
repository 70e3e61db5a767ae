// _indoormap: the compiled part of the indoormap package (python/indoormap/__init__.py re-exports it).
#include "bind.hpp"

PYBIND11_MODULE(_indoormap, m) {
    m.doc() = "indoormap: indoor point clouds to walls, rooms and a navigation graph";
    m.attr("__version__") = INDOORMAP_VERSION;
    indoormap::py::bind_errors(m);
    indoormap::py::bind_scan_set(m);
    indoormap::py::bind_results(m);
    indoormap::py::bind_stages(m);
}
