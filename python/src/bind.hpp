// The pieces of the Python module: each bind_* adds its classes and functions to the module.
#pragma once

#include "indoormap/core/scan_set.hpp"
#include "indoormap/pipeline/run.hpp"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

namespace indoormap::py {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_scan_set(py::module_& m);
void bind_results(py::module_& m);
void bind_stages(py::module_& m);

/// A scan set as Python holds it: shared, so results and numpy views keep it alive.
using ScanSetPtr = std::shared_ptr<ScanSet>;

/// JSON to Python objects (dict, list, float, int, str), through the json module: numbers as they would be
/// read back from the file the CLI writes.
py::object to_python(const nlohmann::json& j);

/// A read-only numpy view of `n` values at `data` (rows of `cols` when cols > 0), kept alive by `owner`.
template <class T>
py::array view(const T* data, std::size_t n, py::handle owner, std::size_t cols = 0) {
    py::array a = cols ? py::array_t<T>({py::ssize_t(n), py::ssize_t(cols)}, data, owner) : py::array_t<T>({py::ssize_t(n)}, data, owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

/// A numpy array that owns `v` (moved in), no copy.
template <class V>
py::array adopt(V&& v) {
    auto* heap = new std::decay_t<V>(std::move(v));
    py::capsule free(heap, [](void* p) { delete static_cast<std::decay_t<V>*>(p); });
    using T = typename std::decay_t<V>::value_type;
    return py::array_t<T>({py::ssize_t(heap->size())}, heap->data(), free);
}

/// The world coordinates of a cloud as a new N×3 float64 array.
py::array world_points(const PointCloud& cloud);

}  // namespace indoormap::py
