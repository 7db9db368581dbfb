// The omniloc extension module (_omniloc); the package's __init__.py wraps it (docs/python.md).

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "omniloc/io/input_error.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_omniloc, m) {
  m.doc() = "omniloc's estimator, simulator, run-directory reader and metrics (C++ core)";
  m.attr("__version__") = OMNILOC_VERSION;
  // Bad input keeps the C++ message; both are ValueErrors, so `except ValueError` catches them.
  py::register_exception<omniloc::io::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<omniloc::io::ConfigError>(m, "ConfigError", PyExc_ValueError);
  omniloc::python::registerEstimate(m);
  omniloc::python::registerRun(m);
}
