#include "params.hpp"

#include "indoormap/core/error.hpp"

#include <fmt/format.h>

#include <cmath>

namespace indoormap::py {

namespace {

nlohmann::json value_json(const py::handle& v, const std::string& name, const std::string& where) {
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
    if (py::isinstance<py::float_>(v)) {
        const double d = v.cast<double>();
        if (!std::isfinite(d)) throw UsageError(fmt::format("{}: {} must be a finite number (got {})", where, name, d));
        return d;
    }
    if (py::isinstance<py::int_>(v) || py::hasattr(v, "__index__")) return v.attr("__index__")().cast<long long>();
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    throw UsageError(fmt::format("{}: {} must be a number, true or false (got {})", where, name, std::string(py::repr(v))));
}

void put(nlohmann::json& j, const std::string& section, const std::string& key, const py::handle& v, const std::string& where) {
    j[section][key] = value_json(v, section + "." + key, where);
}

}  // namespace

pipeline::RunConfig make_config(const py::kwargs& params, const std::string& section, const std::string& function) {
    const std::string where = "indoormap." + function + "()";
    pipeline::RunConfig cfg;
    const nlohmann::json known = pipeline::config_to_json(cfg);
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : params) {
        const std::string key = py::str(k);
        if (const auto dot = key.find('.'); dot != std::string::npos) {
            put(j, key.substr(0, dot), key.substr(dot + 1), v, where);
        } else if (known.contains(key) && py::isinstance<py::dict>(v)) {
            for (const auto& [kk, vv] : v.cast<py::dict>()) put(j, key, py::str(kk), vv, where);
        } else if (!section.empty()) {
            put(j, section, key, v, where);
        } else {
            throw UsageError(fmt::format("{}: parameter '{}' needs its section, as section.key or section={{key: value}} (see indoormap config --defaults)",
                                         where, key));
        }
    }
    try {
        pipeline::apply_config_json(cfg, j, where);
    } catch (const InputError& e) {
        throw UsageError(e.what());
    }
    return cfg;
}

py::dict defaults() {
    pipeline::RunConfig cfg;
    return to_python(pipeline::config_to_json(cfg));
}

}  // namespace indoormap::py
