/// @file bind_offline.cpp
/// Offline planar chain dynamics and stance model (chain_dynamics.hpp, stance.hpp): numpy in,
/// (Status, arrays) out; shapes checked here, the mathematics in the core. Used by
/// strideplan/chain.py, strideplan/stance.py, strideplan/envelope.py and strideplan/tabulate.py
/// (the numpy references are strideplan/reference/dynamics.py and strideplan/reference/stance.py).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <utility>
#include <vector>

#include "strideplan/chain_dynamics.hpp"
#include "strideplan/stance.hpp"
#include "strideplan/types.hpp"

namespace py = pybind11;
using strideplan::JointKind;
using strideplan::PlanarChain;
using strideplan::Status;

namespace {
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Bytes = py::array_t<unsigned char, py::array::c_style | py::array::forcecast>;

/// (n_states, n_rates) if q is (N, nq) and qd is (R, N, nq); (-1, -1) otherwise.
std::pair<py::ssize_t, py::ssize_t> batch_of(const PlanarChain& c, const Doubles& q,
                                             const Doubles& qd) {
  const auto nq = static_cast<py::ssize_t>(c.n());
  if (q.ndim() != 2 || q.shape(1) != nq || qd.ndim() != 3 || qd.shape(1) != q.shape(0) ||
      qd.shape(2) != nq)
    return {-1, -1};
  return {q.shape(0), qd.shape(0)};
}
}  // namespace

void bind_offline(py::module_& m) {
  py::class_<PlanarChain>(m, "PlanarChain",
                          "A planar serial chain for the offline dynamics (see "
                          "strideplan.chain.Chain); kinds: 0 revolute, 1 prismatic.")
      .def(
          py::init([](const std::vector<int>& kinds, std::vector<double> axis_angle,
                      std::vector<double> length, std::vector<double> com, std::vector<double> mass,
                      std::vector<double> inertia, std::vector<double> armature, double gravity) {
            PlanarChain c;
            for (int k : kinds) {
              if (k != 0 && k != 1) throw py::value_error("joint kind must be 0 or 1");
              c.kinds.push_back(k == 0 ? JointKind::Revolute : JointKind::Prismatic);
            }
            c.axis_angle = std::move(axis_angle);
            c.length = std::move(length);
            c.com = std::move(com);
            c.mass = std::move(mass);
            c.inertia = std::move(inertia);
            c.armature = std::move(armature);
            c.gravity = gravity;
            if (!c.consistent()) throw py::value_error("every per-joint list needs n values");
            return c;
          }),
          py::arg("kinds"), py::arg("axis_angle"), py::arg("length"), py::arg("com"),
          py::arg("mass"), py::arg("inertia"), py::arg("armature"), py::arg("gravity"))
      .def_property_readonly("n", &PlanarChain::n);

  m.def(
      "chain_dynamics",
      [](const PlanarChain& c, const Doubles& q, const Doubles& qd) -> py::tuple {
        const auto [nb, nr] = batch_of(c, q, qd);
        const auto nq = static_cast<py::ssize_t>(c.n());
        const py::ssize_t b = nb < 0 ? 0 : nb;
        const py::ssize_t r = nr < 0 ? 0 : nr;
        py::array_t<double> mm({b, nq, nq});
        py::array_t<double> tg({b, nq});
        py::array_t<double> bias({r, b, nq});
        if (nb < 0) return py::make_tuple(Status::ErrorInvalidArgument, mm, tg, bias);
        Status s;
        {
          py::gil_scoped_release release;
          s = strideplan::chain_dynamics(c, static_cast<std::size_t>(b), q.data(),
                                         static_cast<std::size_t>(r), qd.data(), mm.mutable_data(),
                                         tg.mutable_data(), bias.mutable_data());
        }
        return py::make_tuple(s, mm, tg, bias);
      },
      py::arg("chain"), py::arg("q"), py::arg("qd"),
      "(Status, M (N, n, n), gravity torques (N, n), qd^T H qd (R, N, n)) for q (N, n) and qd "
      "(R, N, n): R rate blocks over the same configurations (eq. 4.27, 4.28, 4.30).");

  m.def(
      "chain_point",
      [](const PlanarChain& c, int link, double offset, const Doubles& q,
         const Doubles& qd) -> py::tuple {
        const auto [nb, nr] = batch_of(c, q, qd);
        const auto nq = static_cast<py::ssize_t>(c.n());
        const py::ssize_t b = nb < 0 ? 0 : nb;
        const py::ssize_t r = nr < 0 ? 0 : nr;
        py::array_t<double> pos({b, py::ssize_t{2}});
        py::array_t<double> jac({b, py::ssize_t{2}, nq});
        py::array_t<double> jb({r, b, py::ssize_t{2}});
        if (nb < 0 || link < 0) return py::make_tuple(Status::ErrorInvalidArgument, pos, jac, jb);
        Status s;
        {
          py::gil_scoped_release release;
          s = strideplan::chain_point(c, static_cast<std::size_t>(link), offset,
                                      static_cast<std::size_t>(b), q.data(),
                                      static_cast<std::size_t>(r), qd.data(), pos.mutable_data(),
                                      jac.mutable_data(), jb.mutable_data());
        }
        return py::make_tuple(s, pos, jac, jb);
      },
      py::arg("chain"), py::arg("link"), py::arg("offset"), py::arg("q"), py::arg("qd"),
      "(Status, position (N, 2), J (N, 2, n), J-dot qd (R, N, 2)) of the point `offset` along "
      "`link` for q (N, n) "
      "and qd (R, N, n).");

  m.def(
      "stance_sdfe",
      [](const PlanarChain& c, const Doubles& coupling, int link, double offset,
         const Doubles& drive_inertia, const Doubles& q, const Bytes& valid, const Doubles& sd,
         const Doubles& sdd) -> py::tuple {
        const auto nq = static_cast<py::ssize_t>(c.n());
        const bool ok = q.ndim() == 2 && q.shape(1) == nq && coupling.ndim() == 2 &&
                        coupling.shape(0) == nq && coupling.shape(1) == 4 &&
                        drive_inertia.ndim() == 1 && drive_inertia.shape(0) == 2 &&
                        valid.ndim() == 1 && valid.shape(0) == q.shape(0) && sd.ndim() == 3 &&
                        sd.shape(1) == q.shape(0) && sd.shape(2) == 2 && sdd.ndim() == 3 &&
                        sdd.shape(0) == sd.shape(0) && sdd.shape(1) == q.shape(0) &&
                        sdd.shape(2) == 2 && link >= 0;
        const py::ssize_t b = ok ? q.shape(0) : 0;
        const py::ssize_t r = ok ? sd.shape(0) : 0;
        const py::ssize_t two = 2;
        py::array_t<double> ud({r, b, two}), udd({r, b, two}), f_zf({r, b, two}), f_za({r, b, two}),
            tau_zf({r, b, two}), t_mat({b, two, two}), tinv({b, two, two}), jac_u({b, two, two});
        Status s = Status::ErrorInvalidArgument;
        if (ok) {
          strideplan::StanceSdfeOut out;
          out.ud = ud.mutable_data();
          out.udd = udd.mutable_data();
          out.f_zf = f_zf.mutable_data();
          out.f_za = f_za.mutable_data();
          out.tau_zf = tau_zf.mutable_data();
          out.T = t_mat.mutable_data();
          out.Tinv = tinv.mutable_data();
          out.jac_u = jac_u.mutable_data();
          py::gil_scoped_release release;
          s = strideplan::stance_sdfe(c, coupling.data(), static_cast<std::size_t>(link), offset,
                                      drive_inertia.data(), static_cast<std::size_t>(b), q.data(),
                                      valid.data(), static_cast<std::size_t>(r), sd.data(),
                                      sdd.data(), out);
        }
        return py::make_tuple(s, ud, udd, f_zf, f_za, tau_zf, t_mat, tinv, jac_u);
      },
      py::arg("chain"), py::arg("coupling"), py::arg("link"), py::arg("offset"),
      py::arg("drive_inertia"), py::arg("q"), py::arg("valid"), py::arg("sd"), py::arg("sdd"),
      "SDFE parameters of stance states: (Status, ud, udd, F_zf, F_za, tau_zf (R, N, 2), T, "
      "Tinv, jac_u (N, 2, 2)) for configurations q (N, n), valid (N) uint8, shoulder velocity sd "
      "and acceleration sdd (R, N, 2); coupling B (n, 4), foot at `offset` along `link`. Invalid "
      "configurations give zeros.");

  m.def(
      "stance_coefficients",
      [](const PlanarChain& c, const Doubles& coupling, int link, double offset,
         const Doubles& drive_inertia, const Doubles& q, const Bytes& valid) -> py::tuple {
        const auto nq = static_cast<py::ssize_t>(c.n());
        const bool ok = q.ndim() == 2 && q.shape(1) == nq && coupling.ndim() == 2 &&
                        coupling.shape(0) == nq && coupling.shape(1) == 4 &&
                        drive_inertia.ndim() == 1 && drive_inertia.shape(0) == 2 &&
                        valid.ndim() == 1 && valid.shape(0) == q.shape(0) && link >= 0;
        const py::ssize_t b = ok ? q.shape(0) : 0;
        py::array_t<double> coeffs({b, py::ssize_t{strideplan::kCellCoeffs}});
        Status s = Status::ErrorInvalidArgument;
        if (ok) {
          py::gil_scoped_release release;
          s = strideplan::stance_coefficients(
              c, coupling.data(), static_cast<std::size_t>(link), offset, drive_inertia.data(),
              static_cast<std::size_t>(b), q.data(), valid.data(), coeffs.mutable_data());
        }
        return py::make_tuple(s, coeffs);
      },
      py::arg("chain"), py::arg("coupling"), py::arg("link"), py::arg("offset"),
      py::arg("drive_inertia"), py::arg("q"), py::arg("valid"),
      "A table's cell coefficients (Status, coeffs (N, 32)) of configurations q (N, n), valid (N) "
      "uint8: six basis states per configuration (tables/README.md cell layout); invalid "
      "configurations give zeros.");

  m.def(
      "stance_ik_two_link",
      [](const PlanarChain& c, const Doubles& coupling, int link, double offset, int knee_link,
         double l1, double l2, int knee_direction, const Doubles& limits, double singularity_tol,
         const Doubles& target) -> py::tuple {
        const auto nq = static_cast<py::ssize_t>(c.n());
        const bool ok = coupling.ndim() == 2 && coupling.shape(0) == nq && coupling.shape(1) == 4 &&
                        limits.ndim() == 2 && limits.shape(0) == 2 && limits.shape(1) == 2 &&
                        target.ndim() == 2 && target.shape(1) == 2 && link >= 0 && knee_link >= 0;
        const py::ssize_t n = ok ? target.shape(0) : 0;
        py::array_t<double> u({n, py::ssize_t{2}});
        py::array_t<bool> valid(n);
        Status s = Status::ErrorInvalidArgument;
        if (ok) {
          static_assert(sizeof(bool) == sizeof(unsigned char), "bool must be one byte");
          py::gil_scoped_release release;
          s = strideplan::stance_ik_two_link(
              c, coupling.data(), static_cast<std::size_t>(link), offset,
              static_cast<std::size_t>(knee_link), l1, l2, knee_direction, limits.data(),
              singularity_tol, static_cast<std::size_t>(n), target.data(), u.mutable_data(),
              reinterpret_cast<unsigned char*>(valid.mutable_data()));
        }
        return py::make_tuple(s, u, valid);
      },
      py::arg("chain"), py::arg("coupling"), py::arg("link"), py::arg("offset"),
      py::arg("knee_link"), py::arg("l1"), py::arg("l2"), py::arg("knee_direction"),
      py::arg("limits"), py::arg("singularity_tol"), py::arg("target"),
      "Closed-form stance IK of a two-link-equivalent leg: (Status, u (n, 2), valid (n) bool) for "
      "foot targets (n, 2) relative to the shoulder; limits (2, 2) rows (lo, hi).");
}
