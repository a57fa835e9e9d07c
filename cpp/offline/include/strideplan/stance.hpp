/// @file stance.hpp
/// The stance model for the offline tabulation (thesis 4.2.2, 5.2.2): inverse kinematics of a
/// two-link-equivalent leg, the SDFE parameters of stance states and a table's cell coefficients,
/// on the chain dynamics of chain_dynamics.hpp. These calls allocate scratch memory; they never
/// throw and report bad sizes through Status::ErrorInvalidArgument.
#pragma once

#include <cstddef>

#include "strideplan/chain_dynamics.hpp"
#include "strideplan/status.hpp"

namespace strideplan {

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

/// The SDFE parameters of stance states (the compiled path of python/strideplan/envelope.py
/// sdfe_points after the inverse kinematics; the numpy reference is stance_sdfe in
/// python/strideplan/reference/stance.py): the chain's first two joints are the shoulder
/// carriers, `coupling` is B (nq, 4) row-major with Q = B U, U = (sx, sy, u1, u2), the foot is the
/// point `offset` along `link`, `drive_inertia` (2) is added to the actuated diagonal of B^T M B.
/// Inputs: `q` (n_states, nq) configurations, `valid` (n_states) 0/1 (invalid configurations
/// give zeros everywhere), shoulder velocity `sd` and acceleration `sdd` (n_rates, n_states, 2).
Status stance_sdfe(const PlanarChain& chain, const double* coupling, std::size_t link,
                   double offset, const double* drive_inertia, std::size_t n_states,
                   const double* q, const unsigned char* valid, std::size_t n_rates,
                   const double* sd, const double* sdd, const StanceSdfeOut& out) noexcept;

/// A table's cell coefficients (tables/README.md cell layout, kCellCoeffs doubles per state) of
/// stance configurations: the SDFE of six basis states per configuration (rest, vx = 1, vy = 1,
/// vx = vy = 1, ax = 1, ay = 1) and from them T, Tinv and the P0, xx, xy, yy, ax, ay coefficient
/// vectors of F_za and F_zf, bit for bit those of stance_sdfe at the basis states with the
/// subtractions of basis_coefficients in python/strideplan/reference/stance.py (the compiled path
/// of python/strideplan/tabulate.py _cell_coefficients; the numpy reference is cell_coefficients
/// there).
/// Arguments as stance_sdfe; `coeffs` (n_states, kCellCoeffs); invalid configurations give zeros.
Status stance_coefficients(const PlanarChain& chain, const double* coupling, std::size_t link,
                           double offset, const double* drive_inertia, std::size_t n_states,
                           const double* q, const unsigned char* valid, double* coeffs) noexcept;

/// Closed-form stance inverse kinematics of a two-link-equivalent leg (the compiled path of
/// python/strideplan/stance.py solve_ik; the numpy reference is closed_form_ik in
/// python/strideplan/reference/stance.py): the foot is l1 e(u1) + l2 e(u1 + u2) relative to the
/// shoulder.
/// `target` (n, 2) foot positions relative to the shoulder; the chain, `coupling` B (nq, 4) and the
/// foot point as in stance_sdfe; `knee_link` is the chain link whose distal end is the knee;
/// `limits` (lo1, hi1, lo2, hi2). Outputs `u` (n, 2) and `valid` (n) 0/1 (the validity rule of
/// stance.py newton_ik: residual, joint limits, Jacobian condition, knee branch, finiteness).
Status stance_ik_two_link(const PlanarChain& chain, const double* coupling, std::size_t link,
                          double offset, std::size_t knee_link, double l1, double l2,
                          int knee_direction, const double* limits, double singularity_tol,
                          std::size_t n, const double* target, double* u,
                          unsigned char* valid) noexcept;

}  // namespace strideplan
