/// @file bind_envelope.cpp
/// Envelope (one state's SDFE, thesis 5.2.2) and Constraint; numpy (2,) arrays, no logic.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <utility>

#include "strideplan/envelope.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::Constraint;
using strideplan::Envelope;
using strideplan::Mat2;
using strideplan::Vec2;

void bind_envelope(py::module_& m) {
  py::enum_<Constraint>(m, "Constraint", "SDFE constraint that limits a force most.")
      .value("ShoulderTorque", Constraint::ShoulderTorque)
      .value("KneeTorque", Constraint::KneeTorque)
      .value("Contact", Constraint::Contact)
      .value("Friction", Constraint::Friction)
      .value("Unreachable", Constraint::Unreachable)
      .value("Load", Constraint::Load);
  m.attr("RATED_LOAD_FRONT") = strideplan::kRatedLoadFront;
  m.attr("RATED_LOAD_REAR") = strideplan::kRatedLoadRear;

  py::class_<Envelope>(m, "Envelope",
                       "SDFE of one shoulder state (thesis 5.2.2): F_zf, F_za, F_10, F_01 [N], "
                       "T, Tinv, torque limits [N m], friction mu; valid=False if unreachable.")
      .def(py::init<>())
      .def_readwrite("F_zf", &Envelope::F_zf, "Body force with zero foot force [N].")
      .def_readwrite("F_za", &Envelope::F_za, "Body force with zero actuator torque [N].")
      .def_readwrite("F_10", &Envelope::F_10, "Body force with tau = (1, 0) N m [N].")
      .def_readwrite("F_01", &Envelope::F_01, "Body force with tau = (0, 1) N m [N].")
      .def_readwrite("T", &Envelope::T, "Torque -> body force map (eq. 5.1).")
      .def_readwrite("Tinv", &Envelope::Tinv, "Body force -> torque map.")
      .def_readwrite("ts_max", &Envelope::ts_max, "Shoulder torque limit [N m].")
      .def_readwrite("tk_max", &Envelope::tk_max, "Knee torque limit [N m].")
      .def_readwrite("mu", &Envelope::mu, "Friction coefficient.")
      .def_readwrite("load_max", &Envelope::load_max,
                     "Structural load limit on the vertical foot force d_y [N] (inf: none).")
      .def_readwrite("valid", &Envelope::valid, "False when the state is unreachable.")
      .def("torques", &Envelope::torques, "F"_a,
           "Actuator torques (shoulder, knee) [N m] for body force F [N] (thesis 5.2.4).")
      .def("contains", &Envelope::contains, "F"_a,
           "True when body force F [N] is inside the SDFE (thesis 5.2.3 test order).")
      .def(
          "margin",
          [](const Envelope& e, const Vec2& F) {
            Constraint c = Constraint::Unreachable;
            const double mg = e.margin(F, &c);
            return std::make_pair(mg, c);
          },
          "F"_a, "(signed margin [N], binding Constraint) of body force F.")
      .def("__repr__", [](const Envelope& e) {
        return py::str("Envelope(valid={}, F_zf=({:.6g}, {:.6g}), F_za=({:.6g}, {:.6g}))")
            .format(e.valid, e.F_zf.x(), e.F_zf.y(), e.F_za.x(), e.F_za.y());
      });
}
