/// @file bind_supply.cpp
/// MotorDrive, Supply, supply_bounds and the torque interval at joint rates (supply.hpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "../src/detail/drive.hpp"
#include "strideplan/supply.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::MotorDrive;
using strideplan::Supply;

namespace {
py::tuple bounds_tuple(const strideplan::detail::DriveBounds& d) {
  return py::make_tuple(d.ic, d.av, d.kv, d.b);
}
}  // namespace

void bind_supply(py::module_& m) {
  py::class_<MotorDrive>(m, "MotorDrive", "One actuator's motor, gear and drive (supply.hpp).")
      .def(py::init([](double kt, double ke, double resistance, double gear_ratio, double i_max,
                       double friction) {
             return MotorDrive{kt, ke, resistance, gear_ratio, i_max, friction};
           }),
           "kt"_a, "ke"_a, "resistance"_a, "gear_ratio"_a, "i_max"_a, "friction"_a = 0.0)
      .def_readwrite("kt", &MotorDrive::kt)
      .def_readwrite("ke", &MotorDrive::ke)
      .def_readwrite("resistance", &MotorDrive::resistance)
      .def_readwrite("gear_ratio", &MotorDrive::gear_ratio)
      .def_readwrite("i_max", &MotorDrive::i_max)
      .def_readwrite("friction", &MotorDrive::friction);
  py::class_<Supply>(m, "Supply", "Bus voltage and both actuators' drives (supply.hpp).")
      .def(py::init([](double bus_voltage, const MotorDrive& shoulder, const MotorDrive& knee) {
             return Supply{bus_voltage, shoulder, knee};
           }),
           "bus_voltage"_a, "shoulder"_a, "knee"_a)
      .def_readwrite("bus_voltage", &Supply::bus_voltage)
      .def_readwrite("shoulder", &Supply::shoulder)
      .def_readwrite("knee", &Supply::knee);
  m.def(
      "supply_bounds",
      [](const Supply& s, const strideplan::TorqueLimits& limits) {
        strideplan::detail::DriveBounds sh, kn;
        const strideplan::Status st = strideplan::supply_bounds(s, limits, sh, kn);
        return py::make_tuple(st, bounds_tuple(sh), bounds_tuple(kn));
      },
      "supply"_a, "limits"_a,
      "(status, shoulder, knee): each actuator's interval constants (ic, av, kv, b) = "
      "(N kt i_max, N kt V_bus / R, b + N^2 kt ke / R, b).");
  m.def(
      "torque_interval",
      [](const Supply& s, const strideplan::TorqueLimits& table_limits,
         const strideplan::TorqueLimits& limits,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& rates) {
        if (rates.ndim() != 2 || rates.shape(1) != 2) {
          throw py::value_error("rates must have shape (n, 2)");
        }
        const py::ssize_t n = rates.shape(0);
        strideplan::detail::DriveBounds sh, kn;
        const strideplan::Status st = strideplan::supply_bounds(s, table_limits, sh, kn);
        const py::ssize_t rows = st == strideplan::Status::Ok ? n : 0;
        py::array_t<double> lo({rows, static_cast<py::ssize_t>(2)});
        py::array_t<double> hi({rows, static_cast<py::ssize_t>(2)});
        const double* qd = rates.data();
        double* l = lo.mutable_data();
        double* h = hi.mutable_data();
        for (py::ssize_t j = 0; j < rows; ++j) {
          strideplan::detail::drive_interval(sh, limits.ts_max, qd[2 * j], l[2 * j], h[2 * j]);
          strideplan::detail::drive_interval(kn, limits.tk_max, qd[2 * j + 1], l[2 * j + 1],
                                             h[2 * j + 1]);
        }
        return py::make_tuple(st, lo, hi);
      },
      "supply"_a, "table_limits"_a, "limits"_a, "rates"_a,
      "(status, lo (n, 2), hi (n, 2)) [N m]: each actuator's torque interval at joint rates "
      "(n, 2) [rad/s] within the torque limits in use, the supply checked against the table's "
      "limits (supply_bounds, then detail::drive_interval per actuator; empty where lo > hi).");
  m.attr("SUPPLY_CURRENT_TOLERANCE") = strideplan::kSupplyCurrentTolerance;
}
