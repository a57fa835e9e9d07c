/// @file supply.hpp
/// Supply (bus voltage) and back-EMF limits on the actuator torques (thesis 4.1, 4.2.2; model and
/// conventions in docs/supply.md). Each actuator is a motor behind a gear, modelled as the
/// equivalent DC motor seen between two terminals: `V = R i + k_e w_m`, motor torque `k_t i`,
/// joint torque `tau = N k_t i - b qd` (N gear ratio, w_m = N qd, b viscous drive friction at the
/// joint). The drive can apply `|V| <= V_bus` and `|i| <= i_max`, so at joint rate qd the joint
/// torque lies in the interval
///
///     max(-ic - b qd, -av - kv qd) <= tau <= min(ic - b qd, av - kv qd)
///     ic = N k_t i_max,  av = N k_t V_bus / R,  kv = b + N^2 k_t k_e / R
///
/// intersected with the planner's torque limits `|tau| <= tau_max` (peak or thermal budget).
/// When moving, motoring (tau qd > 0) is limited by the back-EMF, braking is not.
#pragma once

#include "strideplan/status.hpp"
#include "strideplan/types.hpp"

namespace strideplan {

/// One actuator's drive. `resistance` is the winding resistance between the two terminals the
/// current flows through (the thesis's 0.791 ohm for the HT05001 is terminal to terminal).
struct MotorDrive {
  Scalar kt = 0.0;          ///< torque constant [N m/A], > 0
  Scalar ke = 0.0;          ///< back-EMF constant [V s/rad], > 0 (equals kt in SI units)
  Scalar resistance = 0.0;  ///< terminal-to-terminal winding resistance [ohm], > 0
  Scalar gear_ratio = 1.0;  ///< motor turns per joint turn [-], > 0
  Scalar i_max = 0.0;       ///< current limit of the drive [A], > 0
  Scalar friction = 0.0;    ///< viscous drive friction at the joint [N m s/rad], >= 0
};

/// The supply of both actuators of a leg.
struct Supply {
  Scalar bus_voltage = 0.0;  ///< V_bus [V], > 0
  MotorDrive shoulder;       ///< shoulder actuator
  MotorDrive knee;           ///< knee actuator
};

namespace detail {

/// The constants of one actuator's torque interval (see the file comment).
struct DriveBounds {
  Scalar ic = 0.0;  ///< N k_t i_max [N m]
  Scalar av = 0.0;  ///< N k_t V_bus / R [N m]
  Scalar kv = 0.0;  ///< b + N^2 k_t k_e / R [N m s/rad]
  Scalar b = 0.0;   ///< viscous friction [N m s/rad]
};

/// The joint torque interval [lo, hi] at joint rate `qd` [rad/s] within `|tau| <= tau_max`.
/// Empty (lo > hi) when no torque is available. One expression order for every caller (planner
/// maps, constraint rows, and strideplan.supply in Python), so all decide the same.
inline void drive_interval(const DriveBounds& d, Scalar tau_max, Scalar qd, Scalar& lo,
                           Scalar& hi) noexcept {
  const Scalar fr = d.b * qd;
  const Scalar emf = d.kv * qd;
  const Scalar lo_i = -d.ic - fr;
  const Scalar lo_v = -d.av - emf;
  const Scalar hi_i = d.ic - fr;
  const Scalar hi_v = d.av - emf;
  const Scalar l1 = lo_i > -tau_max ? lo_i : -tau_max;
  const Scalar h1 = hi_i < tau_max ? hi_i : tau_max;
  lo = lo_v > l1 ? lo_v : l1;
  hi = hi_v < h1 ? hi_v : h1;
}

}  // namespace detail

/// Check a supply against a table's (peak) torque limits and derive its interval constants.
/// \param[in] supply the supply
/// \param[in] limits the torque limits the table was made with [N m]
/// \param[out] shoulder, knee interval constants (unchanged on error)
/// \return Ok; ErrorSupplyInvalid (a parameter not finite, or not > 0 / friction < 0);
///         ErrorSupplyCurrent (a current limit above what the torque limit implies:
///         N k_t i_max > (1 + kSupplyCurrentTolerance) tau_max)
[[nodiscard]] Status supply_bounds(const Supply& supply, TorqueLimits limits,
                                   detail::DriveBounds& shoulder,
                                   detail::DriveBounds& knee) noexcept;

/// Relative tolerance of the current-limit check: the thesis rounds 0.334 N m/A x 69.5 A =
/// 23.213 N m to 23.2 N m.
inline constexpr Scalar kSupplyCurrentTolerance = 1e-3;

}  // namespace strideplan
