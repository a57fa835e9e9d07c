/// @file chain_dynamics.hpp
/// Planar serial-chain dynamics by screw theory (thesis 4.2.1, eq. 4.4-4.32) for the offline
/// tabulation, evaluated for many states: the compiled path of python/strideplan/chain.py (the
/// numpy reference is python/strideplan/reference/dynamics.py). These calls allocate scratch
/// memory; they never throw and report bad sizes through Status::ErrorInvalidArgument.
#pragma once

#include <cstddef>
#include <vector>

#include "strideplan/status.hpp"

namespace strideplan {

/// Joint kind of a PlanarChain joint.
enum class JointKind : int { Revolute = 0, Prismatic = 1 };

/// A planar serial chain rooted at the origin (see strideplan.chain.Chain for conventions).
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

}  // namespace strideplan
