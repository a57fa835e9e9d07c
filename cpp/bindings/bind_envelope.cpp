/// @file bind_envelope.cpp
/// Envelope (one state's SDFE, thesis 5.2.2) and Constraint; numpy (2,) arrays, no logic. The
/// batch forms (sdfe_torques, sdfe_contains, sdfe_margins) apply Envelope's own member functions
/// to n states in one call, for strideplan.envelope's vectorised callers.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <utility>

#include "strideplan/detail/sdfe_test.hpp"
#include "strideplan/envelope.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using strideplan::Constraint;
using strideplan::Envelope;
using strideplan::Mat2;
using strideplan::Vec2;

namespace {
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Shape of a batch of n forces F (n, 2) in their states F_zf, F_za (m, 2), Tinv (m, 2, 2), with
/// m == n (a state per force) or m == 1 (one state for every force); ValueError otherwise.
struct Batch {
  py::ssize_t n;     ///< forces
  py::ssize_t step;  ///< 1: state j for force j; 0: state 0 for every force
  /// Row of the state (or interval) of force j.
  [[nodiscard]] py::ssize_t row(py::ssize_t j) const noexcept { return j * step; }
};

Batch batch_of(const Doubles& F, const Doubles& F_zf, const Doubles& F_za, const Doubles& Tinv) {
  const py::ssize_t n = F.ndim() == 2 && F.shape(1) == 2 ? F.shape(0) : -1;
  const py::ssize_t m = Tinv.ndim() == 3 ? Tinv.shape(0) : -1;
  const auto pairs = [m](const Doubles& a) {
    return a.ndim() == 2 && a.shape(0) == m && a.shape(1) == 2;
  };
  if (n < 0 || (m != n && m != 1) || !pairs(F_zf) || !pairs(F_za) || Tinv.shape(1) != 2 ||
      Tinv.shape(2) != 2) {
    throw py::value_error(
        "F must have shape (n, 2), F_zf and F_za (m, 2), Tinv (m, 2, 2), with m = n or 1");
  }
  return Batch{n, m == 1 && n != 1 ? 0 : 1};
}

/// The axes (m, 2) of a batch's states, or none (null) when load_max is +inf; ValueError for a
/// wrong shape or a load limit without them.
const double* axes_of(const std::optional<Doubles>& axis, py::ssize_t m, double load_max) {
  if (!axis) {
    if (load_max < std::numeric_limits<double>::infinity()) {
      throw py::value_error("a load limit needs axis (m, 2): the unit vectors along the leg");
    }
    return nullptr;
  }
  if (axis->ndim() != 2 || axis->shape(0) != m || axis->shape(1) != 2) {
    throw py::value_error("axis must have shape (m, 2) as F_zf");
  }
  return axis->data();
}

/// The Envelope of state j of a batch (valid; limits, friction and load limit shared; the axis
/// of state j, or (0, 0) without one: no load limit then).
Envelope state(const double* F_zf, const double* F_za, const double* Tinv, py::ssize_t j,
               double ts_max, double tk_max, double mu, double load_max,
               const double* axis = nullptr) noexcept {
  Envelope e;
  e.axis = axis == nullptr ? Vec2(0.0, 0.0) : Vec2(axis[2 * j], axis[2 * j + 1]);
  e.F_zf << F_zf[2 * j], F_zf[2 * j + 1];
  e.F_za << F_za[2 * j], F_za[2 * j + 1];
  e.Tinv << Tinv[4 * j], Tinv[4 * j + 1], Tinv[4 * j + 2], Tinv[4 * j + 3];
  e.ts_max = ts_max;
  e.tk_max = tk_max;
  e.mu = mu;
  e.load_max = load_max;
  e.valid = true;
  return e;
}

Vec2 force(const double* F, py::ssize_t j) noexcept { return Vec2(F[2 * j], F[2 * j + 1]); }
}  // namespace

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
                     "Structural load limit on the foot force along the leg, axis . d [N] "
                     "(inf: none).")
      .def_readwrite("axis", &Envelope::axis,
                     "Unit vector along the leg, foot to shoulder (leg_axis(x, h)).")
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

  m.def(
      "sdfe_torques",
      [](const Doubles& F, const Doubles& F_za, const Doubles& Tinv) {
        const Batch b = batch_of(F, F_za, F_za, Tinv);
        py::array_t<double> tau({b.n, static_cast<py::ssize_t>(2)});
        double* out = tau.mutable_data();
        const double *f = F.data(), *za = F_za.data(), *ti = Tinv.data();
        {
          py::gil_scoped_release release;
          for (py::ssize_t j = 0; j < b.n; ++j) {
            const Vec2 t = state(za, za, ti, b.row(j), 0.0, 0.0, 0.0, 0.0).torques(force(f, j));
            out[2 * j] = t.x();
            out[2 * j + 1] = t.y();
          }
        }
        return tau;
      },
      "F"_a, "F_za"_a, "Tinv"_a,
      "Actuator torques (n, 2) [N m] of n body forces F (n, 2) [N]: Envelope.torques of each "
      "force's state, Tinv (m, 2, 2), F_za (m, 2), m = n or 1 (one state for all) (eq. 5.2).");
  m.def(
      "sdfe_contains",
      [](const Doubles& F, const Doubles& F_zf, const Doubles& F_za, const Doubles& Tinv,
         double ts_max, double tk_max, double mu, double load_max, const std::optional<Doubles>& lo,
         const std::optional<Doubles>& hi, const std::optional<Doubles>& axis) {
        const Batch b = batch_of(F, F_zf, F_za, Tinv);
        const py::ssize_t m = Tinv.shape(0);
        const double* u = axes_of(axis, m, load_max);
        if (lo.has_value() != hi.has_value() ||
            (lo && (lo->ndim() != 2 || lo->shape(0) != m || lo->shape(1) != 2 || hi->ndim() != 2 ||
                    hi->shape(0) != m || hi->shape(1) != 2))) {
          throw py::value_error("lo and hi must both be given, each of shape (m, 2) as F_zf");
        }
        const py::ssize_t n = b.n;
        py::array_t<bool> inside(n);
        bool* out = inside.mutable_data();
        const double *f = F.data(), *zf = F_zf.data(), *za = F_za.data(), *ti = Tinv.data();
        const double* l = lo ? lo->data() : nullptr;
        const double* h = hi ? hi->data() : nullptr;
        {
          py::gil_scoped_release release;
          for (py::ssize_t j = 0; j < n; ++j) {
            const py::ssize_t r = b.row(j);
            const Envelope e = state(zf, za, ti, r, ts_max, tk_max, mu, load_max, u);
            const Vec2 Fj = force(f, j);
            if (l == nullptr) {
              out[j] = e.contains(Fj);
              continue;
            }
            // The supply limit's asymmetric torque box, the planner's test of it.
            const Vec2 tau = e.torques(Fj);
            const Vec2 d = Fj - e.F_zf;
            out[j] = strideplan::detail::sdfe_inside_interval(
                tau.x(), tau.y(), d.x(), d.y(), e.axis.x(), e.axis.y(), l[2 * r], h[2 * r],
                l[2 * r + 1], h[2 * r + 1], mu, load_max);
          }
        }
        return inside;
      },
      "F"_a, "F_zf"_a, "F_za"_a, "Tinv"_a, "ts_max"_a, "tk_max"_a, "mu"_a,
      "load_max"_a = std::numeric_limits<double>::infinity(), "lo"_a = py::none(),
      "hi"_a = py::none(), "axis"_a = py::none(),
      "Whether n body forces F (n, 2) [N] are inside their SDFEs (n,): Envelope.contains of "
      "each force's state (F_zf, F_za (m, 2), Tinv (m, 2, 2), m = n or 1; thesis 5.2.3); with "
      "lo, hi (m, 2) [N m] the torque test is lo <= tau <= hi per actuator instead "
      "(detail::sdfe_inside_interval, a supply limit). axis (m, 2): the unit vectors along the "
      "leg of the load limit axis . d <= load_max (needed with a finite load_max).");
  m.def(
      "sdfe_margins",
      [](const Doubles& F, const Doubles& F_zf, const Doubles& F_za, const Doubles& Tinv,
         double ts_max, double tk_max, double mu, double load_max,
         const std::optional<Doubles>& axis) {
        const Batch b = batch_of(F, F_zf, F_za, Tinv);
        const double* u = axes_of(axis, Tinv.shape(0), load_max);
        const py::ssize_t n = b.n;
        py::array_t<double> margin(n);
        py::array_t<std::int8_t> binding(n);
        double* mg = margin.mutable_data();
        std::int8_t* code = binding.mutable_data();
        const double *f = F.data(), *zf = F_zf.data(), *za = F_za.data(), *ti = Tinv.data();
        {
          py::gil_scoped_release release;
          for (py::ssize_t j = 0; j < n; ++j) {
            Constraint c = Constraint::Unreachable;
            mg[j] = state(zf, za, ti, b.row(j), ts_max, tk_max, mu, load_max, u)
                        .margin(force(f, j), &c);
            code[j] = static_cast<std::int8_t>(c);
          }
        }
        return py::make_tuple(margin, binding);
      },
      "F"_a, "F_zf"_a, "F_za"_a, "Tinv"_a, "ts_max"_a, "tk_max"_a, "mu"_a,
      "load_max"_a = std::numeric_limits<double>::infinity(), "axis"_a = py::none(),
      "(margin (n,) [N], binding constraint codes (n,) int8): Envelope.margin of each of n "
      "body forces F (n, 2) in its state's SDFE (F_zf, F_za (m, 2), Tinv (m, 2, 2), m = n or 1; "
      "axis (m, 2) as in sdfe_contains).");
  m.def(
      "leg_axis",
      [](double x, double h) {
        const Vec2 u = strideplan::leg_axis(x, h);
        return std::make_pair(u.x(), u.y());
      },
      "x"_a, "h"_a,
      "Unit vector (ux, uy) along the leg of the stance state with the shoulder at (x, h) "
      "relative to the foot: (x, h) / sqrt(x^2 + h^2), foot to shoulder.");
}
