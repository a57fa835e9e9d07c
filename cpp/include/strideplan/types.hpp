/// @file types.hpp
/// Scalar and fixed-size Eigen types, capacities, torque limits and constraint names of the core.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace strideplan {

/// The one scalar type of the core.
using Scalar = double;
/// A force [N] or a torque pair (shoulder, knee) [N m] in the sagittal plane.
using Vec2 = Eigen::Matrix<Scalar, 2, 1>;
/// A 2x2 map, e.g. `T` (torque -> body force) or `Tinv` (thesis eq. 5.1).
using Mat2 = Eigen::Matrix<Scalar, 2, 2>;
/// An affine 2x3 map `[A | c]`: `tau = A F + c` (six multiplies, thesis 5.2.3).
using Mat2x3 = Eigen::Matrix<Scalar, 2, 3>;
/// A demanded body force profile, one row `(F_x, F_y)` [N] per sample; row-major so that a
/// C-contiguous float64 numpy array of shape (s, 2) maps onto it without a copy.
using Forces = Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor>;
/// Actuator torques of a profile, one row `(tau_s, tau_k)` [N m] per sample.
using Torques = Eigen::Matrix<Scalar, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// Coefficients per table cell in format version 1 (tables/README.md, "One cell").
inline constexpr int kCellCoeffs = 32;
/// Coefficients per table cell in format version 2: version 1's 32, then the actuated joint rates
/// per unit forward shoulder speed (tables/README.md, "Version 2").
inline constexpr int kCellCoeffsV2 = 34;
/// Coefficients of a cell the stride primitive (`vy = ax = ay = 0`) needs: the first 12.
inline constexpr int kStrideCoeffs = 12;
/// A height within this distance of a table row uses that row alone [m].
inline constexpr Scalar kHeightTolerance = 1e-9;

/// Symmetric actuator torque limits [N m] (the SDFE's parallelogram, thesis 5.2.2). The table
/// carries its own; a planner may be given lower ones, e.g. a thermal budget (thesis 4.1).
struct TorqueLimits {
  Scalar ts_max = 0.0;  ///< shoulder actuator torque limit [N m], in the physical range below
  Scalar tk_max = 0.0;  ///< knee actuator torque limit [N m], in the physical range below
};

/// Physical range of an actuator torque limit [N m], for every limit the core accepts (tables,
/// planners, force maps): a micro-actuator's 1 uN m to a joint of 1 MN m. Inside it the effort
/// `e` (planner.hpp) and the SDFE arithmetic cannot overflow or lose all precision: a feasible
/// torque is at most its limit, so `tau^2 / limit^2 <= 1` with both factors far from the
/// double range's ends (a denormal or 1e200 limit made the effort `0 * inf`).
inline constexpr Scalar kMinTorqueLimit = 1e-6;
/// Upper end of the physical torque-limit range [N m] (see kMinTorqueLimit).
inline constexpr Scalar kMaxTorqueLimit = 1e6;

/// True when `limit` [N m] lies in [kMinTorqueLimit, kMaxTorqueLimit] (NaN does not).
[[nodiscard]] constexpr bool torque_limit_valid(Scalar limit) noexcept {
  return limit >= kMinTorqueLimit && limit <= kMaxTorqueLimit;
}

/// True when both limits are in the physical range (torque_limit_valid).
[[nodiscard]] constexpr bool torque_limits_valid(const TorqueLimits& l) noexcept {
  return torque_limit_valid(l.ts_max) && torque_limit_valid(l.tk_max);
}

/// Sizes a planner and its results are built for: nothing is resized in `plan()`.
struct Capacity {
  /// Most table positions `p` a plan may use; 0 (the default): the table's, taken when a Planner
  /// is built (size its PlanResult from Planner::capacity()).
  int positions = 0;
  int samples = 0;  ///< most force samples `s` per profile
};

/// Rated structural loads of the thesis's legs [N] (Tables 3.2, 3.4): the largest axial force
/// (along the shoulder-foot line) each leg is built to carry, for Planner::set_load_limit and
/// Envelope::load_max.
inline constexpr Scalar kRatedLoadFront = 1000.0;
inline constexpr Scalar kRatedLoadRear = 1250.0;

/// The constraint of the SDFE that limits a force most (the argmin of the signed margin).
enum class Constraint : std::int8_t {
  ShoulderTorque = 0,  ///< |tau_s| <= ts_max
  KneeTorque = 1,      ///< |tau_k| <= tk_max
  Contact = 2,         ///< foot force pushes on the ground: d_y > 0
  Friction = 3,        ///< foot force inside the friction cone: |d_x| <= mu d_y
  Unreachable = 4,     ///< the state is outside the leg's workspace (invalid cell)
  Load = 5,            ///< structural load: foot force along the leg <= the leg's rated force
};

/// Name of a constraint (static storage): the snake_case of the enumerator, as the Python names
/// (strideplan.envelope.CONSTRAINTS, Plan.binding, Envelope.margin).
[[nodiscard]] constexpr const char* to_string(Constraint c) noexcept {
  switch (c) {
    case Constraint::ShoulderTorque:
      return "shoulder_torque";
    case Constraint::KneeTorque:
      return "knee_torque";
    case Constraint::Contact:
      return "contact";
    case Constraint::Friction:
      return "friction";
    case Constraint::Unreachable:
      return "unreachable";
    case Constraint::Load:
      return "load";
  }
  return "unknown";
}

}  // namespace strideplan
