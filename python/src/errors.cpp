// indoormap.InputError (bad input data: the CLI's exit code 1) and indoormap.UsageError (bad parameters: exit
// code 2), with the CLI's one-line messages; a cancelled stage is a KeyboardInterrupt.
#include "bind.hpp"

#include "indoormap/core/error.hpp"

namespace indoormap::py {

void bind_errors(py::module_& m) {
    // Never destroyed: a Python object must not be released after the interpreter has finalised.
    static auto& input = *new py::exception<InputError>(m, "InputError", PyExc_ValueError);
    static auto& usage = *new py::exception<UsageError>(m, "UsageError", PyExc_ValueError);
    input.doc() = "Input data that cannot be used (a missing or malformed file, NaN points, no floor): the CLI's exit code 1";
    usage.doc() = "Parameters out of range or unknown: the CLI's exit code 2";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InputError& e) {
            PyErr_SetString(input.ptr(), e.what());
        } catch (const UsageError& e) {
            PyErr_SetString(usage.ptr(), e.what());
        } catch (const Cancelled& e) {
            PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
        }
    });
}

}  // namespace indoormap::py
