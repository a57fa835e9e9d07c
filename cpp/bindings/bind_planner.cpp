/// @file bind_planner.cpp
/// Capacity, PlanOptions, PlanResult, Planner. plan() takes forces as a C-contiguous float64
/// (s, 2) array without conversion (never a hidden copy) and releases the GIL for the C++ call
/// (a small early-exit search keeps it: kReleaseGilEntries).
///
/// Threads: the Python Planner wraps the C++ Planner with a mutex (SharedPlanner), so one planner
/// shared by threads serialises its calls instead of racing on the workspace; plan_unpacked
/// copies the results out before it lets the next call in, so each call's results are its own.
/// A thread blocks on that mutex only with the GIL released (lock_with_gil_released), so a
/// thread holding the mutex and waiting for the GIL never deadlocks with one holding the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <optional>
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
using strideplan::PlannerSettings;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::Supply;
using strideplan::TorqueLimits;

namespace {

// The C++ Planner and the mutex serialising Python calls on it.
class SharedPlanner : public Planner {
 public:
  using Planner::Planner;
  std::mutex& mutex() const { return mutex_; }

 private:
  mutable std::mutex mutex_;
};

// The planner's mutex, waited for with the GIL released (the GIL is held again on return).
std::unique_lock<std::mutex> lock_with_gil_released(const SharedPlanner& p) {
  std::unique_lock<std::mutex> lock(p.mutex(), std::try_to_lock);
  if (!lock.owns_lock()) {
    const py::gil_scoped_release nogil;
    lock.lock();
  }
  return lock;
}

// The forces of plan(): a numpy float64 array (native byte order) of shape (s, 2), C-contiguous
// and aligned, else TypeError (the Python layer converts or raises ShapeError): a 1-D (2,) array
// is not a one-sample profile. Read field by field from the array itself, never converted:
// pybind11's array_t caster passes every argument through PyArray_FromAny, about 1,500
// instructions per call (0.3 us) for an array that is already right.
struct ForceArray {
  const double* data;
  py::ssize_t samples;
};
ForceArray check_forces(const py::array& f) {
  const bool shaped = f.ndim() == 2 && f.shape(1) == 2;
  const bool laid_out = (f.flags() & py::array::c_style) != 0 &&
                        reinterpret_cast<std::uintptr_t>(f.data()) % alignof(double) == 0;
  if (!shaped || !laid_out || !f.dtype().equal(py::dtype::of<double>())) {
    throw py::type_error("forces must be a C-contiguous float64 array of shape (s, 2)");
  }
  return {static_cast<const double*>(f.data()), f.shape(0)};
}

// plan() on `forces` with the planner's mutex held and the GIL released for the C++ work.
// A call whose search covers fewer entries (positions x samples) than this keeps the GIL when the
// planner is free: releasing and taking it back costs about as much as such a plan (thesis case:
// 1,000 entries, 0.5 us), and other threads could not run Python in that time anyway.
constexpr py::ssize_t kReleaseGilEntries = 4096;

// `settings` null: the planner's own settings; else the kept ones (Planner::plan's overload).
Status plan_locked(SharedPlanner& p, const ForceArray& forces, double height, double velocity,
                   PlanResult& out, const PlanOptions& opt, std::unique_lock<std::mutex>& lock,
                   const PlannerSettings* settings = nullptr) {
  const Eigen::Map<const Forces> map(forces.data, static_cast<Eigen::Index>(forces.samples), 2);
  const auto run = [&] {
    return settings == nullptr ? p.plan(map, height, velocity, out, opt)
                               : p.plan(map, height, velocity, *settings, out, opt);
  };
  const py::ssize_t entries = static_cast<py::ssize_t>(p.table().n_positions()) * forces.samples;
  if (entries < kReleaseGilEntries && !opt.full_capability && lock.try_lock()) {
    return run();  // the GIL held: no thread waits on it long
  }
  const py::gil_scoped_release nogil;
  if (!lock.owns_lock()) lock.lock();
  return run();
}

// constraints() (with kept settings when given) and its rows as numpy arrays.
py::tuple constraints_arrays(const SharedPlanner& p, int k, int n_samples, double height,
                             double velocity, ConstraintRows& out,
                             const PlannerSettings* settings) {
  const auto lock = lock_with_gil_released(p);
  const Status st = settings == nullptr
                        ? p.constraints(k, n_samples, height, velocity, out)
                        : p.constraints(k, n_samples, height, velocity, *settings, out);
  const py::ssize_t s = out.n_samples;
  constexpr py::ssize_t rows = strideplan::kConstraintRows;
  py::array_t<double> A({s, rows, py::ssize_t{2}});
  py::array_t<double> b({s, rows});
  std::copy(out.A.data(), out.A.data() + 2 * rows * s, A.mutable_data());  // row-major
  std::copy(out.b.data(), out.b.data() + rows * s, b.mutable_data());
  return py::make_tuple(static_cast<int>(st), A, b);
}

// The capability matrix of a result as a (p, s) uint8 array, filled with the GIL released (p x s
// entries: as long as a plan with the full matrix).
py::array_t<std::uint8_t> capability_array(const PlanResult& r) {
  const auto& R = r.capability;
  const int np = R.positions();
  const int ns = R.samples();
  py::array_t<std::uint8_t> a({np, ns});
  std::uint8_t* dst = a.mutable_data();
  {
    const py::gil_scoped_release nogil;
    for (int i = 0; i < np; ++i) {
      for (int j = 0; j < ns; ++j) *dst++ = static_cast<std::uint8_t>(R.at(i, j));
    }
  }
  return a;
}

// The capability matrix of a result as a (p, s) bool array, true where the entry is Feasible,
// filled with the GIL released: the Python Plan's matrix without a second (p, s) pass and array
// (a fresh 0.5 MB array per call costs page faults that two threads pay in turn).
py::array_t<bool> feasible_mask(const PlanResult& r) {
  const auto& R = r.capability;
  const int np = R.positions();
  const int ns = R.samples();
  py::array_t<bool> a({np, ns});
  bool* dst = a.mutable_data();
  {
    const py::gil_scoped_release nogil;
    if (R.layout() == strideplan::CapabilityLayout::Rows) {  // one pass over the raw entries
      const std::uint8_t* src = R.data();
      const std::size_t n = static_cast<std::size_t>(np) * static_cast<std::size_t>(ns);
      constexpr auto feasible = static_cast<std::uint8_t>(strideplan::Capability::Feasible);
      std::transform(src, src + n, dst, [](std::uint8_t c) { return c == feasible; });
    } else {
      for (int i = 0; i < np; ++i) {
        for (int j = 0; j < ns; ++j) *dst++ = R.at(i, j) == strideplan::Capability::Feasible;
      }
    }
  }
  return a;
}

// Everything the Python Plan needs in one call (each attribute access costs ~0.1 us):
// (status, feasible, touchdown, touchdown_x, effort, torques, margins, binding codes, R) for
// plan_unpacked. Torques, margins and codes only for a feasible plan (else None). R: the bool
// capability mask with the full matrix; without it the bytes of `forces` (s x 2 float64, a
// copy: the caller may reuse the array), which the Python Plan re-plans from when its matrix is
// first read.
py::tuple unpack_result(const PlanResult& r, Status status, bool with_capability,
                        const ForceArray& forces) {
  const py::ssize_t s = r.n_samples;
  py::object tq = py::none();
  py::object mg = py::none();
  py::object codes = py::none();
  if (r.feasible) {
    py::array_t<double> t({s, py::ssize_t{2}});
    py::array_t<double> m(s);
    std::copy(r.torques.data(), r.torques.data() + 2 * s, t.mutable_data());  // row-major
    std::copy(r.margins.data(), r.margins.data() + s, m.mutable_data());
    // The bytes object filled in place (the CPython idiom for a new bytes of known size).
    PyObject* b = PyBytes_FromStringAndSize(nullptr, s);
    if (b == nullptr) throw py::error_already_set();
    codes = py::reinterpret_steal<py::object>(b);
    char* c = PyBytes_AS_STRING(b);
    for (py::ssize_t j = 0; j < s; ++j) {
      c[j] = static_cast<char>(r.binding[static_cast<std::size_t>(j)]);
    }
    tq = std::move(t);
    mg = std::move(m);
  }
  py::object cap = py::none();
  if (status == Status::Ok) {
    if (with_capability) {
      cap = feasible_mask(r);
    } else {
      cap = py::bytes(reinterpret_cast<const char*>(forces.data),
                      static_cast<std::size_t>(forces.samples) * 2 * sizeof(double));
    }
  }
  return py::make_tuple(static_cast<int>(status), r.feasible, r.touchdown, r.touchdown_x, r.effort,
                        tq, mg, codes, cap);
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
      .def_property_readonly("capability", &capability_array);

  py::class_<PlannerSettings>(
      m, "PlannerSettings",
      "A planner's torque limits, supply limit and load limit as one value (Planner.settings): "
      "plan or write rows later with the settings of now.")
      .def_property_readonly("limits", &PlannerSettings::limits)
      .def_property_readonly("has_supply", &PlannerSettings::has_supply)
      .def_property_readonly("load_limit", &PlannerSettings::load_limit);

  py::class_<SharedPlanner>(
      m, "Planner",
      "Stride planner over one EnvelopeTable (thesis 5.2.3). Safe to share between threads: "
      "calls on one planner take turns (a mutex), calls on different planners run in parallel "
      "(plan releases the GIL).")
      .def(py::init<const EnvelopeTable&, Capacity>(), "table"_a, "capacity"_a,
           py::keep_alive<1, 2>())
      .def(py::init<const EnvelopeTable&, Capacity, TorqueLimits>(), "table"_a, "capacity"_a,
           "limits"_a, py::keep_alive<1, 2>())
      .def_property_readonly("capacity", &Planner::capacity)
      .def_property_readonly("limits",
                             [](const SharedPlanner& p) {
                               const auto lock = lock_with_gil_released(p);
                               return p.limits();
                             })
      .def_property_readonly("kernel", &Planner::kernel,
                             "Inner-loop kernel chosen for this CPU: 'avx2' or 'baseline'.")
      .def(
          "set_limits",
          [](SharedPlanner& p, const TorqueLimits& limits) {
            const auto lock = lock_with_gil_released(p);
            return p.set_limits(limits);
          },
          "limits"_a)
      .def("reset_limits",
           [](SharedPlanner& p) {
             const auto lock = lock_with_gil_released(p);
             p.reset_limits();
           })
      .def(
          "set_supply",
          [](SharedPlanner& p, const Supply& supply) {
            const auto lock = lock_with_gil_released(p);
            return p.set_supply(supply);
          },
          "supply"_a, "Add the supply limit (needs a version-2 table); returns a Status.")
      .def("clear_supply",
           [](SharedPlanner& p) {
             const auto lock = lock_with_gil_released(p);
             p.clear_supply();
           })
      .def(
          "set_load_limit",
          [](SharedPlanner& p, double load) {
            const auto lock = lock_with_gil_released(p);
            return p.set_load_limit(load);
          },
          "load"_a, "Add the structural load limit d_y <= load [N]; returns a Status.")
      .def("clear_load_limit",
           [](SharedPlanner& p) {
             const auto lock = lock_with_gil_released(p);
             p.clear_load_limit();
           })
      .def_property_readonly("load_limit",
                             [](const SharedPlanner& p) {
                               const auto lock = lock_with_gil_released(p);
                               return p.load_limit();
                             })
      .def_property_readonly("has_supply",
                             [](const SharedPlanner& p) {
                               const auto lock = lock_with_gil_released(p);
                               return p.has_supply();
                             })
      .def_property_readonly(
          "settings",
          [](const SharedPlanner& p) {
            const auto lock = lock_with_gil_released(p);
            return p.settings();
          },
          "A copy of the settings in use (torque, supply and load limits).")
      .def(
          "plan",
          [](SharedPlanner& p, const py::array& forces, double height, double velocity,
             PlanResult& out, const PlanOptions& opt) {
            const ForceArray f = check_forces(forces);
            std::unique_lock<std::mutex> lock(p.mutex(), std::defer_lock);
            return plan_locked(p, f, height, velocity, out, opt, lock);
          },
          "forces"_a.noconvert(), "height"_a, "velocity"_a, "out"_a,
          py::arg_v("opt", PlanOptions{}, "PlanOptions()"),
          "Feasible touchdown of largest effort (least torque for the limits) and its torque "
          "profile (thesis 5.2.3-5.2.4) into `out`, the GIL released. forces: C-contiguous "
          "float64 (s, 2) [N]. Returns a Status; never throws. Calls on one planner take turns; "
          "`out` belongs to the caller.")
      .def(
          "plan_unpacked",
          [](SharedPlanner& p, const py::array& forces, double height, double velocity,
             PlanResult& out, const PlanOptions& opt) {
            const ForceArray f = check_forces(forces);
            std::unique_lock<std::mutex> lock(p.mutex(), std::defer_lock);
            const Status st = plan_locked(p, f, height, velocity, out, opt, lock);
            return unpack_result(out, st, opt.full_capability, f);  // still under the mutex
          },
          "forces"_a.noconvert(), "height"_a, "velocity"_a, "out"_a,
          py::arg_v("opt", PlanOptions{}, "PlanOptions()"),
          "plan() and its results in one call, copied out before the next call on this planner "
          "may start (the GIL released for the C++ work): (status as int, feasible, touchdown, "
          "touchdown_x, effort, torques (s, 2), margins (s,), binding codes as bytes (these "
          "three None unless feasible), then with opt.full_capability the capability matrix "
          "as a (p, s) bool mask (true: Feasible), else the bytes of forces; None on error).")
      .def(
          "plan_unpacked_with",
          [](SharedPlanner& p, const py::array& forces, double height, double velocity,
             const PlannerSettings& settings, PlanResult& out, const PlanOptions& opt) {
            const ForceArray f = check_forces(forces);
            std::unique_lock<std::mutex> lock(p.mutex(), std::defer_lock);
            const Status st = plan_locked(p, f, height, velocity, out, opt, lock, &settings);
            return unpack_result(out, st, opt.full_capability, f);  // still under the mutex
          },
          "forces"_a.noconvert(), "height"_a, "velocity"_a, "settings"_a, "out"_a,
          py::arg_v("opt", PlanOptions{}, "PlanOptions()"),
          "plan_unpacked with kept settings (a Planner.settings of this planner) instead of "
          "those in use, which stay unchanged: the plan made while they were in use.")
      .def(
          "constraints",
          [](const SharedPlanner& p, int k, int n_samples, double height, double velocity,
             ConstraintRows& out) {
            const auto lock = lock_with_gil_released(p);
            return p.constraints(k, n_samples, height, velocity, out);
          },
          "k"_a, "n_samples"_a, "height"_a, "velocity"_a, "out"_a,
          "Halfspaces A F <= b of samples 0..s-1 of the stride at touchdown k (sample j at "
          "x_{k+j}) into `out`, the numbers plan() tests (thesis 5.2.2-5.2.3). Returns a "
          "Status; never throws.")
      .def(
          "constraints_arrays",
          [](const SharedPlanner& p, int k, int n_samples, double height, double velocity,
             ConstraintRows& out, const std::optional<PlannerSettings>& settings) {
            return constraints_arrays(p, k, n_samples, height, velocity, out,
                                      settings ? &*settings : nullptr);
          },
          "k"_a, "n_samples"_a, "height"_a, "velocity"_a, "out"_a, "settings"_a = py::none(),
          "constraints() and its rows in one call: (status as int, A (s, m, 2), b (s, m)); "
          "s = 0 on error. settings: kept settings (Planner.settings) instead of those in use.");
}
