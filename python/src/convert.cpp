#include "bind.hpp"

#include <tbb/parallel_for.h>

namespace indoormap::py {

py::object to_python(const nlohmann::json& j) {
    // Never destroyed: a Python object must not be released after the interpreter has finalised.
    static const auto* loads = new py::object(py::module_::import("json").attr("loads"));
    return (*loads)(j.dump());
}

py::array world_points(const PointCloud& c) {
    py::array_t<double> a({py::ssize_t(c.size()), py::ssize_t(3)});
    double* out = a.mutable_data();
    const Eigen::Vector3d o = c.origin;
    py::gil_scoped_release release;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, c.size(), 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            out[3 * i] = o.x() + double(c.x[i]);
            out[3 * i + 1] = o.y() + double(c.y[i]);
            out[3 * i + 2] = o.z() + double(c.z[i]);
        }
    });
    return a;
}

}  // namespace indoormap::py
