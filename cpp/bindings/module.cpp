/// @file module.cpp
/// strideplan._core: the thin pybind11 layer. Each concept binds itself in bind_<concept>.cpp.
#include <pybind11/pybind11.h>

#include "strideplan/status.hpp"

namespace py = pybind11;

void bind_status(py::module_& m);
void bind_envelope(py::module_& m);
void bind_constraints(py::module_& m);
void bind_table(py::module_& m);
void bind_planner(py::module_& m);
void bind_thermal(py::module_& m);
void bind_supply(py::module_& m);
void bind_forcemap(py::module_& m);
void bind_offline(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "strideplan C++ core (real-time envelope test, capability matrix, planner)";
  m.attr("__version__") = STRIDEPLAN_VERSION_INFO;
  bind_status(m);
  bind_envelope(m);
  bind_constraints(m);
  bind_table(m);
  bind_supply(m);  // before the planner, whose set_supply takes a Supply
  bind_planner(m);
  bind_thermal(m);
  bind_forcemap(m);
  bind_offline(m);
}
