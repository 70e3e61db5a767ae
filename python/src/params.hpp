// Keyword parameters of the Python stages: the names of `indoormap config --defaults`.
#pragma once

#include "bind.hpp"

namespace indoormap::py {

/// The run configuration with `params` applied. A key is "section.key", a section name holding a dict of its
/// keys, or a bare key of `section` (the stage's own; empty for run(), where every key needs its section).
/// Unknown names, values of the wrong type and non-finite numbers are a UsageError naming `function`.
pipeline::RunConfig make_config(const py::kwargs& params, const std::string& section, const std::string& function);

/// Every parameter and its default, {"section": {"key": value}}.
py::dict defaults();

}  // namespace indoormap::py
