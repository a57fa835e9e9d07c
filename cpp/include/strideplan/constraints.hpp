/// @file constraints.hpp
/// The SDFE as halfspaces `A F <= b` in body-force space (thesis 5.2.2, 5.2.3): eight rows per
/// state, for one Envelope and for every sample of a stride at a touchdown, so that a model
/// predictive controller can keep a force sequence inside the envelopes the planner tests.
///
/// The rows are exactly the envelope test (detail::sdfe_inside): the torque box, contact,
/// friction and the structural load along the leg `u . d <= load_max` (`u` the state's
/// leg_axis), whatever limits are set. The row count and names never change: without a load
/// limit (`load_max = +inf`) the load row is `u . F <= +inf` (`A` row `u`, `b = +inf`), which
/// every force meets, as the test's load comparison is true for every force without a limit. A QP
/// solver takes `+inf` as "no upper bound" (OSQP clips bounds at OSQP_INFTY); a controller's
/// sparsity pattern and `A` stay the same when a load limit is set or cleared, only that row's `b`
/// changes.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "strideplan/envelope.hpp"
#include "strideplan/status.hpp"
#include "strideplan/types.hpp"

namespace strideplan {

/// Rows `m` of one state's halfspace description.
inline constexpr int kConstraintRows = 8;

/// One row of `A F <= b` (thesis 5.2.2: the torque parallelogram from the affine map
/// `tau = Tinv (F - F_za)`, then the foot force `d = F - F_zf` on the ground and in the friction
/// cone, then the structural load limit on the foot force). The row order is the order of the
/// test of thesis 5.2.3 (detail::sdfe_inside).
enum class ConstraintRow : std::int8_t {
  ShoulderTorqueMax = 0,  ///< tau_s <= ts_max
  ShoulderTorqueMin = 1,  ///< -tau_s <= ts_max
  KneeTorqueMax = 2,      ///< tau_k <= tk_max
  KneeTorqueMin = 3,      ///< -tau_k <= tk_max
  Contact = 4,            ///< -F_y <= -F_zf_y: d_y >= 0 (the strict d_y > 0 made non-strict)
  FrictionForward = 5,    ///< d_x - mu d_y <= 0
  FrictionBackward = 6,   ///< -d_x - mu d_y <= 0
  Load = 7,  ///< u . F <= u . F_zf + load_max: u . d <= load_max along the leg (b = +inf: none)
};

/// The constraint of the SDFE a row comes from (the vocabulary of Envelope::margin and
/// PlanResult::binding).
[[nodiscard]] constexpr Constraint constraint_of(ConstraintRow r) noexcept {
  switch (r) {
    case ConstraintRow::ShoulderTorqueMax:
    case ConstraintRow::ShoulderTorqueMin:
      return Constraint::ShoulderTorque;
    case ConstraintRow::KneeTorqueMax:
    case ConstraintRow::KneeTorqueMin:
      return Constraint::KneeTorque;
    case ConstraintRow::Contact:
      return Constraint::Contact;
    case ConstraintRow::FrictionForward:
    case ConstraintRow::FrictionBackward:
      return Constraint::Friction;
    case ConstraintRow::Load:
      return Constraint::Load;
  }
  return Constraint::Unreachable;
}

/// Name of a row (static storage): the snake_case of the enumerator, as the Python names
/// (strideplan.constraints.ROW_NAMES).
[[nodiscard]] constexpr const char* to_string(ConstraintRow r) noexcept {
  switch (r) {
    case ConstraintRow::ShoulderTorqueMax:
      return "shoulder_torque_max";
    case ConstraintRow::ShoulderTorqueMin:
      return "shoulder_torque_min";
    case ConstraintRow::KneeTorqueMax:
      return "knee_torque_max";
    case ConstraintRow::KneeTorqueMin:
      return "knee_torque_min";
    case ConstraintRow::Contact:
      return "contact";
    case ConstraintRow::FrictionForward:
      return "friction_forward";
    case ConstraintRow::FrictionBackward:
      return "friction_backward";
    case ConstraintRow::Load:
      return "load";
  }
  return "unknown";
}

/// `A` of one state: row r is the outward normal of ConstraintRow r in force space [-].
using HalfspaceMatrix = Eigen::Matrix<Scalar, kConstraintRows, 2, Eigen::RowMajor>;
/// `b` of one state [N m] for the torque rows, [N] for the others.
using HalfspaceVector = Eigen::Matrix<Scalar, kConstraintRows, 1>;

/// The SDFE of one state as `A F <= b`. A force is inside the envelope exactly when every row
/// holds (up to rounding, and the contact row also admits `d_y = 0`, which Envelope::contains
/// rejects). An unreachable state has `A = 0`, `b = -1`: no force meets any row.
///
/// Scaled like Envelope::margin: `(b_r - A_r F) / ||A_r||` is the signed distance [N] to row r's
/// line (the torque rows' `A_r` are rows of `Tinv`; +inf for the load row without a limit), and
/// the margin is its minimum over r.
struct Halfspaces {
  HalfspaceMatrix A = HalfspaceMatrix::Zero();  ///< row normals, one per ConstraintRow
  HalfspaceVector b = HalfspaceVector::Zero();  ///< right-hand sides
};

/// Halfspaces of one Envelope with its own limits and load limit (thesis 5.2.2).
/// \param[in] e the envelope
/// \param[out] out its rows (unreachable state: `A = 0`, `b = -1`)
/// \return Ok, or ErrorInvalidArgument (a valid envelope with a non-finite map or point, limits
///         not finite and > 0, mu not finite and >= 0, or load_max not > 0: NaN, zero or
///         negative; +inf is no limit); `out` is then the unreachable rows
[[nodiscard]] Status halfspaces(const Envelope& e, Halfspaces& out) noexcept;

/// Matrix of stacked rows: sample j, row r at `kConstraintRows j + r`; row-major, so a numpy
/// (s, m, 2) array maps onto it.
using ConstraintMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// Caller-owned halfspaces of a stride (thesis 5.2.3: sample j at position x_{k+j}), sized once
///; Planner::constraints fills the first `n_samples` samples.
struct ConstraintRows {
  ConstraintRows() = default;
  /// Allocates storage for up to `max_samples` samples (kConstraintRows rows each).
  explicit ConstraintRows(int max_samples);

  /// Most samples this storage holds.
  [[nodiscard]] int capacity() const noexcept { return capacity_; }

  int touchdown = -1;  ///< touchdown index k of the last fill (-1 if none)
  int n_samples = 0;   ///< s of the last fill (0 after an error)
  ConstraintMatrix A;  ///< (capacity * m, 2) row normals, sample j row r at m j + r
  Eigen::VectorXd b;   ///< (capacity * m) right-hand sides

 private:
  int capacity_ = 0;
};

}  // namespace strideplan
