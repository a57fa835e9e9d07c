/// @file bind_thermal.cpp
/// ThermalEstimator (thesis eq. 4.2, stepped exactly). Names only; the Python wrapper in
/// strideplan/thermal/estimator.py validates and raises.
#include <pybind11/pybind11.h>

#include "strideplan/thermal.hpp"

namespace py = pybind11;
using strideplan::ThermalEstimator;

void bind_thermal(py::module_& m) {
  m.attr("MAX_CURRENT") = strideplan::kMaxCurrent;
  py::class_<ThermalEstimator>(m, "ThermalEstimator",
                               "Online winding temperature, one time constant model (thesis 4.1, "
                               "eq. 4.2). Updates return a Status; never throw.")
      .def(py::init<double, double, double, double, double>(), py::arg("C"), py::arg("H"),
           py::arg("R"), py::arg("T_ambient"), py::arg("dt"))
      .def(
          "update",
          [](ThermalEstimator& e, double current) {
            double t = 0.0;
            return e.update(current, t);
          },
          py::arg("current"), "Fixed-period step with current [A] held over dt.")
      .def(
          "update",
          [](ThermalEstimator& e, double current, double dt) {
            double t = 0.0;
            return e.update(current, dt, t);
          },
          py::arg("current"), py::arg("dt"), "Variable-period step [A], [s].")
      .def("reset", &ThermalEstimator::reset, py::arg("temperature"))
      .def_property_readonly("temperature", &ThermalEstimator::temperature)
      .def_property_readonly("rise", &ThermalEstimator::rise)
      .def_property_readonly("valid", &ThermalEstimator::valid)
      .def_property_readonly("decay", &ThermalEstimator::decay)
      .def_property_readonly("dt", &ThermalEstimator::dt)
      .def_property_readonly("C", &ThermalEstimator::C)
      .def_property_readonly("H", &ThermalEstimator::H)
      .def_property_readonly("R", &ThermalEstimator::R)
      .def_property_readonly("T_ambient", &ThermalEstimator::T_ambient);
}
