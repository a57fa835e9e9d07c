/// @file bind_planner.cpp
/// Capacity, PlanOptions, PlanResult, Planner. plan() takes forces with noconvert (so Eigen::Ref
/// never builds a hidden copy) and releases the GIL for the C++ call.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <vector>

#include "strideplan/planner.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::Capacity;
using strideplan::Constraint;
using strideplan::ConstraintRows;
using strideplan::EnvelopeTable;
using strideplan::Forces;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::TorqueLimits;

namespace {
// Everything the Python Plan needs in one call (each attribute access costs ~0.1 us):
// (status, feasible, ...) for plan_unpacked.
py::tuple unpack_result(const PlanResult& r, Status status) {
  const py::ssize_t s = r.n_samples;
  py::array_t<double> tq({s, py::ssize_t{2}});
  py::array_t<double> mg(s);
  py::bytes codes;
  if (r.feasible) {
    std::copy(r.torques.data(), r.torques.data() + 2 * s, tq.mutable_data());  // row-major
    std::copy(r.margins.data(), r.margins.data() + s, mg.mutable_data());
    std::string c(static_cast<std::size_t>(s), '\0');
    for (py::ssize_t j = 0; j < s; ++j) {
      c[static_cast<std::size_t>(j)] = static_cast<char>(r.binding[static_cast<std::size_t>(j)]);
    }
    codes = py::bytes(c);
  }
  return py::make_tuple(static_cast<int>(status), r.feasible, r.touchdown, r.touchdown_x, r.effort,
                        tq, mg, codes);
}
}  // namespace

void bind_planner(py::module_& m) {
  py::class_<Capacity>(m, "Capacity", "Sizes of a planner's workspace and results.")
      .def(py::init<>())
      .def(py::init([](int positions, int samples) { return Capacity{positions, samples}; }),
           "positions"_a, "samples"_a)
      .def_readwrite("positions", &Capacity::positions)
      .def_readwrite("samples", &Capacity::samples)
      .def("__repr__", [](const Capacity& c) {
        return py::str("Capacity(positions={}, samples={})").format(c.positions, c.samples);
      });

  py::class_<PlanOptions>(m, "PlanOptions", "Options of Planner.plan.")
      .def(py::init<>())
      .def(py::init([](bool full_capability) { return PlanOptions{full_capability}; }),
           "full_capability"_a)
      .def_readwrite("full_capability", &PlanOptions::full_capability);

  py::class_<PlanResult>(m, "PlanResult", "Caller-owned result of Planner.plan (copies out).")
      .def(py::init<Capacity>(), "capacity"_a)
      .def_property_readonly("capacity", &PlanResult::capacity)
      .def_readonly("feasible", &PlanResult::feasible)
      .def_readonly("touchdown", &PlanResult::touchdown)
      .def_readonly("touchdown_x", &PlanResult::touchdown_x)
      .def_readonly("n_samples", &PlanResult::n_samples)
      .def_readonly("n_positions", &PlanResult::n_positions)
      .def_readonly("effort", &PlanResult::effort)
      .def_readonly("n_tests", &PlanResult::n_tests)
      .def_property_readonly("torques",
                             [](const PlanResult& r) {
                               py::array_t<double> a({r.n_samples, 2});
                               auto v = a.mutable_unchecked<2>();
                               for (int j = 0; j < r.n_samples; ++j) {
                                 v(j, 0) = r.torques(j, 0);
                                 v(j, 1) = r.torques(j, 1);
                               }
                               return a;
                             })
      .def_property_readonly("margins",
                             [](const PlanResult& r) {
                               py::array_t<double> a(r.n_samples);
                               std::copy(r.margins.data(), r.margins.data() + r.n_samples,
                                         a.mutable_data());
                               return a;
                             })
      .def_property_readonly("binding",
                             [](const PlanResult& r) {
                               return std::vector<Constraint>(r.binding.begin(),
                                                              r.binding.begin() + r.n_samples);
                             })
      .def_property_readonly("binding_codes",
                             [](const PlanResult& r) {
                               py::array_t<std::int8_t> a(r.n_samples);
                               for (int j = 0; j < r.n_samples; ++j) {
                                 a.mutable_data()[j] = static_cast<std::int8_t>(
                                     r.binding[static_cast<std::size_t>(j)]);
                               }
                               return a;
                             })
      .def_property_readonly("capability", [](const PlanResult& r) {
        const auto& R = r.capability;
        py::array_t<std::uint8_t> a({R.positions(), R.samples()});
        auto v = a.mutable_unchecked<2>();
        for (int i = 0; i < R.positions(); ++i) {
          for (int j = 0; j < R.samples(); ++j) v(i, j) = static_cast<std::uint8_t>(R.at(i, j));
        }
        return a;
      });

  py::class_<Planner>(m, "Planner", "Stride planner over one EnvelopeTable (thesis 5.2.3).")
      .def(py::init<const EnvelopeTable&, Capacity>(), "table"_a, "capacity"_a,
           py::keep_alive<1, 2>())
      .def(py::init<const EnvelopeTable&, Capacity, TorqueLimits>(), "table"_a, "capacity"_a,
           "limits"_a, py::keep_alive<1, 2>())
      .def_property_readonly("capacity", &Planner::capacity)
      .def_property_readonly("limits", &Planner::limits)
      .def_property_readonly("kernel", &Planner::kernel,
                             "Inner-loop kernel chosen for this CPU: 'avx2' or 'baseline'.")
      .def("set_limits", &Planner::set_limits, "limits"_a)
      .def("reset_limits", &Planner::reset_limits)
      .def("set_supply", &Planner::set_supply, "supply"_a,
           "Add the supply limit (needs a version-2 table); returns a Status.")
      .def("clear_supply", &Planner::clear_supply)
      .def_property_readonly("has_supply", &Planner::has_supply)
      .def(
          "plan",
          [](Planner& p, const Eigen::Ref<const Forces>& forces, double height, double velocity,
             PlanResult& out,
             const PlanOptions& opt) { return p.plan(forces, height, velocity, out, opt); },
          "forces"_a.noconvert(), "height"_a, "velocity"_a, "out"_a,
          py::arg_v("opt", PlanOptions{}, "PlanOptions()"),
          py::call_guard<py::gil_scoped_release>(),
          "Feasible touchdown of least effort and its torque profile (thesis 5.2.3-5.2.4) "
          "into `out`. forces: C-contiguous float64 (s, 2) [N]. Returns a Status; never throws.")
      .def(
          "plan_unpacked",
          [](Planner& p, const Eigen::Ref<const Forces>& forces, double height, double velocity,
             PlanResult& out, const PlanOptions& opt) {
            const Status st = p.plan(forces, height, velocity, out, opt);
            return unpack_result(out, st);
          },
          "forces"_a.noconvert(), "height"_a, "velocity"_a, "out"_a,
          py::arg_v("opt", PlanOptions{}, "PlanOptions()"),
          "plan() and its results in one call, the GIL held (the call is shorter than a GIL "
          "hand-off): (status as int, feasible, touchdown, touchdown_x, effort, torques (s, 2), "
          "margins (s,), binding codes as bytes).")
      .def("constraints", &Planner::constraints, "k"_a, "n_samples"_a, "height"_a, "velocity"_a,
           "out"_a,
           "Halfspaces A F <= b of samples 0..s-1 of the stride at touchdown k (sample j at "
           "x_{k+j}) into `out`, the numbers plan() tests (thesis 5.2.2-5.2.3). Returns a "
           "Status; never throws.")
      .def(
          "constraints_arrays",
          [](const Planner& p, int k, int n_samples, double height, double velocity,
             ConstraintRows& out) {
            const Status st = p.constraints(k, n_samples, height, velocity, out);
            const py::ssize_t s = out.n_samples;
            constexpr py::ssize_t rows = strideplan::kConstraintRows;
            py::array_t<double> A({s, rows, py::ssize_t{2}});
            py::array_t<double> b({s, rows});
            std::copy(out.A.data(), out.A.data() + 2 * rows * s, A.mutable_data());  // row-major
            std::copy(out.b.data(), out.b.data() + rows * s, b.mutable_data());
            return py::make_tuple(static_cast<int>(st), A, b);
          },
          "k"_a, "n_samples"_a, "height"_a, "velocity"_a, "out"_a,
          "constraints() and its rows in one call: (status as int, A (s, m, 2), b (s, m)); "
          "s = 0 on error.");
}
