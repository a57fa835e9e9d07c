/// @file bind_planner.cpp
/// Capacity, PlanOptions, PlanResult, Planner. plan() takes forces as a C-contiguous float64
/// (s, 2) array without conversion (never a hidden copy) and releases the GIL for the C++ call
/// (a small early-exit search keeps it: kReleaseGilEntries).
///
/// PlanMaker makes the Python Plan itself in the one call that plans: its slots filled here, the
/// numbers, arrays and bytes created directly (no tuple for Python to unpack and re-pack).
///
/// Threads: the Python Planner wraps the C++ Planner with a mutex (SharedPlanner), so one planner
/// shared by threads serialises its calls instead of racing on the workspace; PlanMaker and
/// plan_unpacked copy the results out before they let the next call in, so each call's results
/// are its own.
/// A thread blocks on that mutex only with the GIL released (lock_with_gil_released), so a
/// thread holding the mutex and waiting for the GIL never deadlocks with one holding the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <structmember.h>

#include <algorithm>
#include <array>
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
// `f8`: numpy's float64 descriptor, compared by identity first (the arrays numpy makes share it).
ForceArray check_forces(const py::array& f, const py::dtype& f8) {
  const bool shaped = f.ndim() == 2 && f.shape(1) == 2;
  const bool laid_out = (f.flags() & py::array::c_style) != 0 &&
                        reinterpret_cast<std::uintptr_t>(f.data()) % alignof(double) == 0;
  const bool f64 = py::detail::array_proxy(f.ptr())->descr == f8.ptr() || f.dtype().equal(f8);
  if (!shaped || !laid_out || !f64) {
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

// A new C-contiguous numpy array of `dtype` and shape `dims`, uninitialised: numpy's constructor
// called with the dimensions on the stack (py::array_t's shape and strides are heap vectors).
template <std::size_t N>
py::array new_array(const py::dtype& dtype, const std::array<Py_intptr_t, N>& dims) {
  const auto& api = py::detail::npy_api::get();
  // The descriptor's reference is stolen, on failure too.
  PyObject* a =
      api.PyArray_NewFromDescr_(api.PyArray_Type_, dtype.inc_ref().ptr(), static_cast<int>(N),
                                dims.data(), nullptr, nullptr, 0, nullptr);
  if (a == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::array>(a);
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
// `bool_`: numpy's bool descriptor.
py::array feasible_mask(const PlanResult& r, const py::dtype& bool_) {
  const auto& R = r.capability;
  const int np = R.positions();
  const int ns = R.samples();
  py::array a = new_array<2>(bool_, {np, ns});
  bool* dst = static_cast<bool*>(a.mutable_data());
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

// The results of a feasible plan as Python objects: torques (s, 2) and margins (s,) as float64
// arrays, the binding constraints' codes as bytes (strideplan::Constraint values).
struct StrideObjects {
  py::object torques;
  py::object margins;
  py::object codes;
};
// `f8`: numpy's float64 descriptor.
StrideObjects stride_objects(const PlanResult& r, const py::dtype& f8) {
  const Py_intptr_t s = r.n_samples;
  py::array t = new_array<2>(f8, {s, 2});
  py::array m = new_array<1>(f8, {s});
  std::copy(r.torques.data(), r.torques.data() + 2 * s, static_cast<double*>(t.mutable_data()));
  std::copy(r.margins.data(), r.margins.data() + s, static_cast<double*>(m.mutable_data()));
  // The bytes object filled in place (the CPython idiom for a new bytes of known size).
  PyObject* b = PyBytes_FromStringAndSize(nullptr, s);
  if (b == nullptr) throw py::error_already_set();
  py::object codes = py::reinterpret_steal<py::object>(b);
  char* c = PyBytes_AS_STRING(b);
  for (Py_intptr_t j = 0; j < s; ++j)
    c[j] = static_cast<char>(r.binding[static_cast<std::size_t>(j)]);
  return {std::move(t), std::move(m), std::move(codes)};
}

// The bytes of `forces` (s x 2 float64, a copy: the caller may reuse the array), which a lazy
// Plan re-plans from when its capability matrix is first read.
py::bytes force_bytes(const ForceArray& forces) {
  return {reinterpret_cast<const char*>(forces.data),
          static_cast<std::size_t>(forces.samples) * 2 * sizeof(double)};
}

// Everything of a plan in one tuple, for plan_unpacked: (status, feasible, touchdown,
// touchdown_x, effort, torques, margins, binding codes, R). Torques, margins and codes only for a
// feasible plan (else None). R: the bool capability mask with the full matrix, else the bytes of
// `forces`.
py::tuple unpack_result(const PlanResult& r, Status status, bool with_capability,
                        const ForceArray& forces) {
  StrideObjects stride{py::none(), py::none(), py::none()};
  if (r.feasible) stride = stride_objects(r, py::dtype::of<double>());
  py::object cap = py::none();
  if (status == Status::Ok) {
    if (with_capability) {
      cap = feasible_mask(r, py::dtype::of<bool>());
    } else {
      cap = force_bytes(forces);
    }
  }
  return py::make_tuple(static_cast<int>(status), r.feasible, r.touchdown, r.touchdown_x, r.effort,
                        stride.torques, stride.margins, stride.codes, cap);
}

// _core.PlanError, a failed plan of PlanMaker (args[0]: its Status as an int), for the Python
// layer to raise the matching strideplan.errors exception with the inputs it names. Made by
// bind_planner; the module holds it.
PyObject* plan_error = nullptr;

[[noreturn]] void throw_plan_error(Status st) {
  const py::int_ code(static_cast<int>(st));
  PyErr_SetObject(plan_error, code.ptr());
  throw py::error_already_set();
}

// Makes the Python Plan records (python/strideplan/planner.py) of one planner: plans into its own
// PlanResult and stores the results straight into a new Plan's slots (their member descriptors'
// offsets), so the public call is one binding call and no Python code runs per field. The
// slots, in the order of `kSlotNames`:
enum PlanSlot : std::size_t {
  kFeasible,
  kTouchdown,
  kTouchdownX,
  kTorques,
  kEffort,
  kMargins,
  kVelocity,
  kHeight,
  kDt,
  kCapability,
  kCodes,
  kPlanner,
  kSettings,
  kPlanSlots
};
constexpr std::array<const char*, kPlanSlots> kSlotNames = {
    "feasible", "touchdown", "touchdown_x", "torques", "effort",   "margins",  "velocity",
    "height",   "dt",        "_capability", "_codes",  "_planner", "_settings"};

class PlanMaker {
 public:
  // `planner`: a _core.Planner (kept alive); `plan_type`: the Plan class, whose __slots__ must be
  // exactly kSlotNames, plain object slots (else TypeError: a slot this code does not fill would
  // read as unset).
  PlanMaker(const py::object& planner, const py::object& plan_type)
      : core_(planner),
        planner_(&planner.cast<SharedPlanner&>()),
        out_(planner_->capacity()),
        dx_(planner_->table().dx()),
        f8_(py::dtype::of<double>()),
        bool_(py::dtype::of<bool>()) {
    if (!PyType_Check(plan_type.ptr())) throw py::type_error("plan_type must be a class");
    type_ = plan_type;
    const py::object slots = py::getattr(plan_type, "__slots__", py::none());
    if (slots.is_none() || py::len(slots) != kPlanSlots) {
      throw py::type_error("plan_type must have the slots " + names());
    }
    const py::object attrs = plan_type.attr("__dict__");
    for (std::size_t i = 0; i < kPlanSlots; ++i) {
      const py::object d = attrs.attr("get")(kSlotNames[i]);
      if (!PyObject_TypeCheck(d.ptr(), &PyMemberDescr_Type) ||
          PyDescr_TYPE(d.ptr()) != reinterpret_cast<PyTypeObject*>(plan_type.ptr())) {
        throw py::type_error("plan_type must have the slots " + names());
      }
      const PyMemberDef* member = reinterpret_cast<PyMemberDescrObject*>(d.ptr())->d_member;
      if (member->type != T_OBJECT_EX || (member->flags & READONLY) != 0) {
        throw py::type_error("plan_type's slots must be plain __slots__ entries");
      }
      offsets_[i] = member->offset;
    }
  }

  // plan() on `forces` (C-contiguous float64 (s, 2)) at `height` and `velocity` (floats, stored
  // as given) with the planner's settings in use; `capability` True: with the full matrix,
  // False: none, None: the bytes of `forces` for a first read; any other input: TypeError (the
  // Python layer checks and converts). `owner` (the Python Planner) and `settings` (its settings
  // of this call) go into the Plan as they are. Returns the Plan; PlanError when it fails.
  py::object plan(py::handle forces, py::handle height, py::handle velocity, py::handle capability,
                  py::handle owner, py::handle settings) {
    if (!py::isinstance<py::array>(forces)) {
      throw py::type_error("forces must be a C-contiguous float64 array of shape (s, 2)");
    }
    const ForceArray f = check_forces(py::reinterpret_borrow<py::array>(forces), f8_);
    if (!PyFloat_CheckExact(height.ptr()) || !PyFloat_CheckExact(velocity.ptr())) {
      throw py::type_error("height and velocity must be floats");
    }
    const bool full = capability.ptr() == Py_True;
    if (!full && capability.ptr() != Py_False && !capability.is_none()) {
      throw py::type_error("capability must be True, False or None");
    }
    const double v = PyFloat_AS_DOUBLE(velocity.ptr());
    py::object touchdown = py::none();
    py::object touchdown_x = py::none();
    py::object effort = py::none();
    StrideObjects stride{py::none(), py::none(), py::none()};
    py::object cap = py::none();
    bool feasible = false;
    {
      std::unique_lock<std::mutex> lock(planner_->mutex(), std::defer_lock);
      const Status st = plan_locked(*planner_, f, PyFloat_AS_DOUBLE(height.ptr()), v, out_,
                                    PlanOptions{full}, lock);
      if (st != Status::Ok) throw_plan_error(st);
      // Copied out under the lock: numbers, arrays and bytes, none tracked by the garbage
      // collector, so no collection (and no finaliser's code) runs while it is held.
      feasible = out_.feasible;
      if (feasible) {
        touchdown = py::int_(out_.touchdown);
        touchdown_x = py::float_(out_.touchdown_x);
        effort = py::float_(out_.effort);
        stride = stride_objects(out_, f8_);
      }
      if (full) cap = feasible_mask(out_, bool_);
    }
    if (capability.is_none()) cap = force_bytes(f);
    auto* type = reinterpret_cast<PyTypeObject*>(type_.ptr());
    // object.__new__(Plan) (Plan.__init__ refuses): every slot empty.
    py::object plan = py::reinterpret_steal<py::object>(type->tp_alloc(type, 0));
    if (!plan) throw py::error_already_set();
    PyObject* raw = plan.ptr();
    store(raw, kFeasible, py::bool_(feasible));
    store(raw, kTouchdown, std::move(touchdown));
    store(raw, kTouchdownX, std::move(touchdown_x));
    store(raw, kTorques, std::move(stride.torques));
    store(raw, kEffort, std::move(effort));
    store(raw, kMargins, std::move(stride.margins));
    store(raw, kVelocity, py::reinterpret_borrow<py::object>(velocity));
    store(raw, kHeight, py::reinterpret_borrow<py::object>(height));
    store(raw, kDt, py::float_(dx_ / v));  // as the Python dx / v
    store(raw, kCapability, std::move(cap));
    store(raw, kCodes, std::move(stride.codes));
    store(raw, kPlanner, py::reinterpret_borrow<py::object>(owner));
    store(raw, kSettings, py::reinterpret_borrow<py::object>(settings));
    return plan;
  }

  // The full capability matrix, as a (p, s) bool mask (true: Feasible), of the forces a lazy Plan
  // kept (the bytes plan() stored) at its height and speed with its `settings`, through this
  // maker's result; PlanError when the plan fails.
  py::object full_capability(const py::bytes& forces, double height, double velocity,
                             const PlannerSettings& settings) {
    const char* data = PyBytes_AS_STRING(forces.ptr());
    if (reinterpret_cast<std::uintptr_t>(data) % alignof(double) != 0) {
      throw py::value_error("the forces' bytes are not aligned for float64");
    }
    const ForceArray f{
        reinterpret_cast<const double*>(data),
        PyBytes_GET_SIZE(forces.ptr()) / static_cast<py::ssize_t>(2 * sizeof(double))};
    std::unique_lock<std::mutex> lock(planner_->mutex(), std::defer_lock);
    const Status st =
        plan_locked(*planner_, f, height, velocity, out_, PlanOptions{true}, lock, &settings);
    if (st != Status::Ok) throw_plan_error(st);
    return feasible_mask(out_, bool_);
  }

 private:
  static std::string names() {
    std::string out;
    for (const char* n : kSlotNames) out += (out.empty() ? "" : ", ") + std::string(n);
    return out;
  }

  // Moves `value` into an empty slot of a new plan: what the slot's descriptor would store, as
  // object.__setattr__ does, without the type checks and the swap of an old value.
  void store(PyObject* plan, PlanSlot slot, py::object value) const {
    *reinterpret_cast<PyObject**>(reinterpret_cast<char*>(plan) + offsets_[slot]) =
        value.release().ptr();
  }

  py::object core_;  // the _core.Planner planner_ points into
  SharedPlanner* planner_;
  PlanResult out_;
  double dx_;
  py::dtype f8_;
  py::dtype bool_;
  py::object type_;
  std::array<Py_ssize_t, kPlanSlots> offsets_{};
};

// PlanMaker.plan as a METH_FASTCALL builtin whose `self` is a capsule of the maker (holding the
// maker's Python object): pybind11's dispatch (argument vectors, the type lookup of `self`) costs
// about 0.25 us a call, as much as making the Plan.
constexpr const char* kMakerCapsule = "strideplan.PlanMaker";

PyObject* plan_fastcall(PyObject* capsule, PyObject* const* args, Py_ssize_t nargs) {
  if (nargs != 6) {
    PyErr_SetString(PyExc_TypeError,
                    "plan(forces, height, velocity, capability, owner, settings) takes 6 "
                    "positional arguments");
    return nullptr;
  }
  auto* maker = static_cast<PlanMaker*>(PyCapsule_GetPointer(capsule, kMakerCapsule));
  if (maker == nullptr) return nullptr;
  try {
    return maker->plan(args[0], args[1], args[2], args[3], args[4], args[5]).release().ptr();
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (const py::builtin_exception& e) {
    e.set_error();
  } catch (const std::bad_alloc&) {
    PyErr_NoMemory();
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
  return nullptr;
}

PyMethodDef plan_fastcall_def = {
    "plan", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&plan_fastcall)),
    METH_FASTCALL,
    "plan(forces, height, velocity, capability, owner, settings) -> Plan: see PlanMaker.plan."};

// The capsule's destructor: it held a reference to the maker's Python object.
void release_maker(PyObject* capsule) {
  Py_XDECREF(static_cast<PyObject*>(PyCapsule_GetContext(capsule)));
}

// The fast `plan` of the maker `self`, bound to a capsule that keeps `self` alive.
py::object maker_plan_function(const py::object& self) {
  auto* maker = &self.cast<PlanMaker&>();
  py::object capsule =
      py::reinterpret_steal<py::object>(PyCapsule_New(maker, kMakerCapsule, &release_maker));
  if (!capsule) throw py::error_already_set();
  if (PyCapsule_SetContext(capsule.ptr(), self.inc_ref().ptr()) != 0) {
    self.dec_ref();
    throw py::error_already_set();
  }
  py::object fn = py::reinterpret_steal<py::object>(
      PyCFunction_NewEx(&plan_fastcall_def, capsule.ptr(), nullptr));
  if (!fn) throw py::error_already_set();
  return fn;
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
          "load"_a,
          "Add the structural load limit along the leg u . (F - F_zf) <= load [N] (u the unit "
          "vector from the foot to the shoulder of each position's state); returns a Status.")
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
            const ForceArray f = check_forces(forces, py::dtype::of<double>());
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
            const ForceArray f = check_forces(forces, py::dtype::of<double>());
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

  plan_error = PyErr_NewExceptionWithDoc(
      "strideplan._core.PlanError", "A failed plan of PlanMaker: args[0] is its Status as an int.",
      PyExc_Exception, nullptr);
  if (plan_error == nullptr) throw py::error_already_set();
  m.add_object("PlanError", py::reinterpret_steal<py::object>(plan_error));
  py::class_<PlanMaker>(m, "PlanMaker",
                        "Makes the Python Plan records of one Planner in the call that plans "
                        "(its own PlanResult; calls take turns with the planner's).")
      .def(py::init<const py::object&, const py::object&>(), "planner"_a, "plan_type"_a)
      .def_property_readonly(
          "plan", &maker_plan_function,
          "The callable plan(forces, height, velocity, capability, owner, settings): a Plan of "
          "forces (C-contiguous float64 (s, 2) [N]) at height and velocity [m, m/s; floats] "
          "with the settings in use, capability True (the full matrix), False (none) or None "
          "(the bytes of forces, for a first read), owner and settings stored as given; "
          "TypeError for any other input, PlanError when the plan fails. A builtin taking its "
          "arguments as they are (no pybind11 dispatch): bind it once.")
      .def("full_capability", &PlanMaker::full_capability, "forces"_a, "height"_a, "velocity"_a,
           "settings"_a,
           "The (p, s) bool capability mask (true: Feasible) of a lazy Plan's forces (its bytes) "
           "with kept settings; PlanError when the plan fails.");
}
