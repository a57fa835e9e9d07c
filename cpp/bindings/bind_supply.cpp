/// @file bind_supply.cpp
/// MotorDrive, Supply, supply_bounds and the torque interval at joint rates (supply.hpp); the
/// bus voltage a planned stride needs (Plan.required_bus_voltage).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "../src/detail/drive.hpp"
#include "strideplan/supply.hpp"
#include "strideplan/table.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::MotorDrive;
using strideplan::Supply;

namespace {
py::tuple bounds_tuple(const strideplan::detail::DriveBounds& d) {
  return py::make_tuple(d.ic, d.av, d.kv, d.b);
}

// One actuator's current i = (tau + b qd) / (N k_t) and terminal voltage R i + k_e N qd [A, V]
// at joint torque tau and rate qd: the products and sums of strideplan.supply.Drive.current and
// voltage, in their order, so the bits are the Python reference's.
struct DriveState {
  double current;
  double voltage;
};
DriveState drive_state(const strideplan::MotorDrive& d, double tau, double qd) {
  const double i = (tau + d.friction * qd) / (d.gear_ratio * d.kt);
  return {i, d.resistance * i + d.ke * d.gear_ratio * qd};
}

// strideplan.supply.required_bus_voltage of `torques` (s, 2) at the joint rates of the stride at
// touchdown k (positions k..k+s-1 of the table at `height` and `velocity`, as
// EnvelopeTable.joint_rates: the rows' rates per unit speed blended, times the speed, zero at an
// unreachable cell): max |V| over samples and actuators, inf when a current exceeds its drive's
// i_max. Returns (Status, volts): ErrorTableNoJointRates, ErrorHeightOutOfRange or
// ErrorTouchdownOutOfRange (volts NaN) when the rates cannot be read.
py::tuple stride_bus_voltage(const strideplan::EnvelopeTable& t, const Supply& supply, int k,
                             const py::array& torques, double height, double velocity) {
  const bool laid_out = (torques.flags() & py::array::c_style) != 0 &&
                        reinterpret_cast<std::uintptr_t>(torques.data()) % alignof(double) == 0;
  if (torques.ndim() != 2 || torques.shape(1) != 2 || !laid_out ||
      !torques.dtype().equal(py::dtype::of<double>())) {
    throw py::type_error("torques must be a C-contiguous float64 array of shape (s, 2)");
  }
  const auto s = static_cast<int>(torques.shape(0));
  strideplan::HeightBlend hb;
  strideplan::Status st = t.has_joint_rates() ? t.locate_height(height, hb)
                                              : strideplan::Status::ErrorTableNoJointRates;
  if (st == strideplan::Status::Ok && (k < 0 || s < 1 || k > t.n_positions() - s)) {
    st = strideplan::Status::ErrorTouchdownOutOfRange;
  }
  if (st != strideplan::Status::Ok) return py::make_tuple(static_cast<int>(st), std::nan(""));
  const double* tau = static_cast<const double*>(torques.data());
  const strideplan::MotorDrive* drives[2] = {&supply.shoulder, &supply.knee};
  double most = 0.0;  // np.max(..., initial=0.0): NaN if any voltage is
  bool over = false;
  for (int j = 0; j < s; ++j) {
    const int i = k + j;
    const bool valid = t.valid(hb.row, i) && (hb.w == 0.0 || t.valid(hb.row + 1, i));
    const double* c0 = t.cell(hb.row, i) + strideplan::kCellCoeffs;
    const double* c1 = hb.w == 0.0 ? c0 : t.cell(hb.row + 1, i) + strideplan::kCellCoeffs;
    for (int a = 0; a < 2; ++a) {
      const double per_speed = hb.w == 0.0 ? c0[a] : (1.0 - hb.w) * c0[a] + hb.w * c1[a];
      const double qd = valid ? per_speed * velocity : 0.0;
      const DriveState d = drive_state(*drives[a], tau[2 * j + a], qd);
      over = over || std::abs(d.current) > drives[a]->i_max;
      const double v = std::abs(d.voltage);
      if (std::isnan(v) || v > most) most = std::isnan(most) ? most : v;
    }
  }
  return py::make_tuple(0, over ? std::numeric_limits<double>::infinity() : most);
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
  m.def("stride_bus_voltage", &stride_bus_voltage, "table"_a, "supply"_a, "k"_a,
        "torques"_a.noconvert(), "height"_a, "velocity"_a,
        "(status as int, volts): strideplan.supply.required_bus_voltage of torques (s, 2) "
        "(C-contiguous float64 [N m]) at the table's joint rates of positions k..k+s-1 at the "
        "height [m] and speed [m/s], bit for bit; NaN volts unless the status is Ok.");
  m.attr("SUPPLY_CURRENT_TOLERANCE") = strideplan::kSupplyCurrentTolerance;
}
