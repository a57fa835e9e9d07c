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

/// Relative tolerance of Planner::set_supply's current-limit check: the thesis rounds 0.334 N m/A
/// x 69.5 A = 23.213 N m to 23.2 N m.
inline constexpr Scalar kSupplyCurrentTolerance = 1e-3;

}  // namespace strideplan
