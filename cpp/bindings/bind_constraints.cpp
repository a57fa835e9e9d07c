/// @file bind_constraints.cpp
/// ConstraintRow, halfspaces of an Envelope and ConstraintRows (thesis 5.2.2); numpy arrays out,
/// no logic. Planner.constraints is bound with the Planner (bind_planner.cpp).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>

#include "strideplan/constraints.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::ConstraintRow;
using strideplan::ConstraintRows;
using strideplan::Envelope;
using strideplan::Halfspaces;
using strideplan::kConstraintRows;
using strideplan::Status;

void bind_constraints(py::module_& m) {
  py::enum_<ConstraintRow>(m, "ConstraintRow",
                           "One row of an SDFE's halfspaces A F <= b (thesis 5.2.2).")
      .value("ShoulderTorqueMax", ConstraintRow::ShoulderTorqueMax)
      .value("ShoulderTorqueMin", ConstraintRow::ShoulderTorqueMin)
      .value("KneeTorqueMax", ConstraintRow::KneeTorqueMax)
      .value("KneeTorqueMin", ConstraintRow::KneeTorqueMin)
      .value("Contact", ConstraintRow::Contact)
      .value("FrictionForward", ConstraintRow::FrictionForward)
      .value("FrictionBackward", ConstraintRow::FrictionBackward)
      .value("Load", ConstraintRow::Load);
  m.attr("CONSTRAINT_ROWS") = kConstraintRows;
  m.def("constraint_of", &strideplan::constraint_of, "row"_a,
        "The SDFE constraint (Constraint) a halfspace row comes from.");
  m.def(
      "halfspaces",
      [](const Envelope& e) {
        Halfspaces h;
        const Status st = strideplan::halfspaces(e, h);
        py::array_t<double> A({py::ssize_t{kConstraintRows}, py::ssize_t{2}});
        py::array_t<double> b(py::ssize_t{kConstraintRows});
        std::copy(h.A.data(), h.A.data() + 2 * kConstraintRows, A.mutable_data());  // row-major
        std::copy(h.b.data(), h.b.data() + kConstraintRows, b.mutable_data());
        return py::make_tuple(st, A, b);
      },
      "envelope"_a,
      "(Status, A (8, 2), b (8,)): the SDFE of one state as A F <= b, one row per "
      "ConstraintRow (thesis 5.2.2), the load row b = +inf without a load limit; an unreachable "
      "state gives A = 0, b = -1.");

  py::class_<ConstraintRows>(m, "ConstraintRows",
                             "Caller-owned halfspaces of a stride's samples (copies out).")
      .def(py::init<int>(), "max_samples"_a)
      .def_property_readonly("capacity", &ConstraintRows::capacity)
      .def_readonly("touchdown", &ConstraintRows::touchdown)
      .def_readonly("n_samples", &ConstraintRows::n_samples)
      .def_property_readonly(
          "A",
          [](const ConstraintRows& r) {
            const py::ssize_t s = r.n_samples;
            py::array_t<double> a({s, py::ssize_t{kConstraintRows}, py::ssize_t{2}});
            std::copy(r.A.data(), r.A.data() + 2 * kConstraintRows * s, a.mutable_data());
            return a;
          },
          "(s, m, 2) row normals of the last fill.")
      .def_property_readonly(
          "b",
          [](const ConstraintRows& r) {
            const py::ssize_t s = r.n_samples;
            py::array_t<double> a({s, py::ssize_t{kConstraintRows}});
            std::copy(r.b.data(), r.b.data() + kConstraintRows * s, a.mutable_data());
            return a;
          },
          "(s, m) right-hand sides of the last fill.");
}
