/// @file bind_thermal.cpp
/// ThermalEstimator (thesis eq. 4.2, stepped exactly) and the supply at winding temperatures
/// (eq. 4.1). Names only; the Python wrappers in strideplan/thermal/estimator.py and
/// strideplan/supply.py validate and raise.
#include <pybind11/pybind11.h>

#include "strideplan/thermal.hpp"

namespace py = pybind11;
using strideplan::Supply;
using strideplan::ThermalEstimator;

void bind_thermal(py::module_& m) {
  m.attr("MAX_CURRENT") = strideplan::kMaxCurrent;
  m.attr("COPPER_ALPHA") = strideplan::kCopperAlpha;
  m.attr("HT05001_REFERENCE_TEMPERATURE") = strideplan::kHt05001ReferenceTemperature;
  m.attr("WINDING_TEMPERATURE_MIN") = strideplan::kWindingTemperatureMin;
  m.attr("WINDING_TEMPERATURE_MAX") = strideplan::kWindingTemperatureMax;
  m.def(
      "supply_at_winding_temperature",
      [](const Supply& reference, double shoulder_temperature, double knee_temperature,
         double reference_temperature, double alpha) {
        Supply out = reference;
        const auto status = strideplan::supply_at_winding_temperature(
            reference, shoulder_temperature, knee_temperature, out, reference_temperature, alpha);
        return py::make_tuple(status, out);
      },
      py::arg("reference"), py::arg("shoulder_temperature"), py::arg("knee_temperature"),
      py::arg("reference_temperature") = strideplan::kHt05001ReferenceTemperature,
      py::arg("alpha") = strideplan::kCopperAlpha,
      "(Status, Supply): the supply with each winding's resistance at its temperature [deg C], "
      "R_ref (1 + alpha (T - T_ref)) (thesis eq. 4.1); the reference itself on error.");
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
