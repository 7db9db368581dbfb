#pragma once
// The parts of the omniloc module, each registered by its own file.

#include <pybind11/pybind11.h>

#include "omniloc/estimator/estimator.hpp"

namespace omniloc::python {

namespace py = pybind11;

void registerEstimate(py::module_& m);  // estimate_bindings.cpp
void registerRun(py::module_& m);       // run_bindings.cpp: simulate, read_run, evaluate

/// The estimator's counters as a dict (per sensor a dict of its counts).
py::dict countersDict(const EstimatorCounters& c);

}  // namespace omniloc::python
