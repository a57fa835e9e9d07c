/// @file offline.hpp
/// Offline (tabulation-time) planar serial-chain dynamics by screw theory (thesis 4.2.1,
/// eq. 4.4-4.32): the compiled twin of python/strideplan/dynamics.py, evaluated for many states.
/// Offline: these calls allocate scratch memory; they never throw and report bad sizes through
/// Status::ErrorInvalidArgument.
#pragma once

#include <cstddef>
#include <vector>

#include "strideplan/status.hpp"

namespace strideplan {

/// Joint kind of a PlanarChain joint.
enum class JointKind : int { Revolute = 0, Prismatic = 1 };

/// A planar serial chain rooted at the origin (see strideplan.dynamics.Chain for conventions).
/// Every per-joint vector has one value per joint.
struct PlanarChain {
  std::vector<JointKind> kinds;    ///< joint kinds
  std::vector<double> axis_angle;  ///< prismatic axis relative to the previous link [rad]
  std::vector<double> length;      ///< link lengths [m]
  std::vector<double> com;         ///< centre of mass distance from the proximal joint [m]
  std::vector<double> mass;        ///< link masses [kg]
  std::vector<double> inertia;     ///< link inertias about the COM [kg m^2]
  std::vector<double> armature;    ///< rotor inertia added to M's diagonal [kg m^2 or kg]
  double gravity = 9.81;           ///< gravity along -y [m/s^2]

  /// Number of joints.
  std::size_t n() const noexcept { return kinds.size(); }
  /// Whether every per-joint vector has n() entries.
  bool consistent() const noexcept;
};

/// Configuration and velocity-product terms of `n_states` states.
///
/// Inputs: `q` (n_states, nq) row-major; `qd` (n_rates, n_states, nq): `n_rates` blocks of rates
/// over the same configurations (may be null when n_rates == 0).
/// Outputs (each may be null to skip it): `mass_matrix` (n_states, nq, nq) (eq. 4.27, armature
/// included), `gravity_torques` (n_states, nq) = sum_k G_k^T F^g_k (eq. 4.30), `bias`
/// (n_rates, n_states, nq) = qd^T H qd (eq. 4.28).
Status chain_dynamics(const PlanarChain& chain, std::size_t n_states, const double* q,
                      std::size_t n_rates, const double* qd, double* mass_matrix,
                      double* gravity_torques, double* bias) noexcept;

/// Translational Jacobian and its bias of the point `offset` along link `link`.
///
/// Inputs as chain_dynamics. Outputs (each may be null): `position` (n_states, 2) of the point,
/// `jacobian` (n_states, 2, nq) and `jacobian_bias` (n_rates, n_states, 2) = J-dot qd.
Status chain_point(const PlanarChain& chain, std::size_t link, double offset, std::size_t n_states,
                   const double* q, std::size_t n_rates, const double* qd, double* position,
                   double* jacobian, double* jacobian_bias) noexcept;

/// Outputs of stance_sdfe; each pointer may be null to skip it. Per state (n_rates, n_states, 2):
/// `ud`, `udd` actuated rates and accelerations, `f_zf`, `f_za` SDFE points, `tau_zf` actuator
/// torques at zero foot force. Per configuration: `T`, `Tinv` (n_states, 2, 2), `jac_u`
/// (n_states, 2, 2) the foot Jacobian with respect to the actuated coordinates.
struct StanceSdfeOut {
  double* ud = nullptr;
  double* udd = nullptr;
  double* f_zf = nullptr;
  double* f_za = nullptr;
  double* tau_zf = nullptr;
  double* T = nullptr;
  double* Tinv = nullptr;
  double* jac_u = nullptr;
};

/// The SDFE parameters of stance states (python/strideplan/envelope.py sdfe_points after the
/// inverse kinematics): the chain's first two joints are the shoulder carriers, `coupling` is B
/// (nq, 4) row-major with Q = B U, U = (sx, sy, u1, u2), the foot is the point `offset` along
/// `link`, `drive_inertia` (2) is added to the actuated diagonal of B^T M B.
/// Inputs: `q` (n_states, nq) configurations, `valid` (n_states) 0/1 (invalid configurations
/// give zeros everywhere), shoulder velocity `sd` and acceleration `sdd` (n_rates, n_states, 2).
Status stance_sdfe(const PlanarChain& chain, const double* coupling, std::size_t link,
                   double offset, const double* drive_inertia, std::size_t n_states,
                   const double* q, const unsigned char* valid, std::size_t n_rates,
                   const double* sd, const double* sdd, const StanceSdfeOut& out) noexcept;

/// A table's cell coefficients (tables/README.md cell layout, kCellCoeffs doubles per state) of
/// stance configurations: the SDFE of six basis states per configuration (rest, vx = 1, vy = 1,
/// vx = vy = 1, ax = 1, ay = 1) and from them T, Tinv and the P0, xx, xy, yy, ax, ay coefficient
/// vectors of F_za and F_zf (python/strideplan/tabulate.py _cell_coefficients, bit for bit).
/// Arguments as stance_sdfe; `coeffs` (n_states, kCellCoeffs); invalid configurations give zeros.
Status stance_coefficients(const PlanarChain& chain, const double* coupling, std::size_t link,
                           double offset, const double* drive_inertia, std::size_t n_states,
                           const double* q, const unsigned char* valid, double* coeffs) noexcept;

/// Closed-form stance inverse kinematics of a two-link-equivalent leg (python/strideplan/
/// kinematics.py solve_ik: the foot is l1 e(u1) + l2 e(u1 + u2) relative to the shoulder).
/// `target` (n, 2) foot positions relative to the shoulder; the chain, `coupling` B (nq, 4) and the
/// foot point as in stance_sdfe; `knee_link` is the chain link whose distal end is the knee;
/// `limits` (lo1, hi1, lo2, hi2). Outputs `u` (n, 2) and `valid` (n) 0/1 (same validity rule:
/// residual, joint limits, Jacobian condition, knee branch, finiteness).
Status stance_ik_two_link(const PlanarChain& chain, const double* coupling, std::size_t link,
                          double offset, std::size_t knee_link, double l1, double l2,
                          int knee_direction, const double* limits, double singularity_tol,
                          std::size_t n, const double* target, double* u,
                          unsigned char* valid) noexcept;

}  // namespace strideplan
