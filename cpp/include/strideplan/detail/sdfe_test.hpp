/// @file detail/sdfe_test.hpp
/// The point-in-SDFE decision of thesis 5.2.3, written once for one state (`double`) and for the
/// four lanes of detail/lanes.hpp (not API). Envelope::contains, sdfe_contains (forcemap.hpp) and
/// the planner kernels' row and band tests all instantiate it, so every path decides a force on
/// a boundary the same way.
#pragma once

#include <cmath>

#include "strideplan/detail/lanes.hpp"

namespace strideplan::detail {

/// |x| of one value (the lane types have their own vabs in detail/lanes.hpp).
[[nodiscard]] inline double vabs(double x) noexcept { return std::abs(x); }

/// The limits of the SDFE test: one value each (T = double) or the same value in every lane.
template <class T>
struct SdfeBounds {
  T ts_max;    ///< shoulder actuator torque limit [N m]
  T tk_max;    ///< knee actuator torque limit [N m]
  T mu;        ///< foot friction coefficient [-]
  T load_max;  ///< structural load limit on the axial foot force a = u . d [N] (+inf: none)
};

/// The axial foot force `a = u . d = ux dx + uy dy` [N]: the component of the foot force
/// `d = F - F_zf` along the leg, `u` the unit vector from the foot to the shoulder (the stance
/// state's `(x, h) / |(x, h)|`, leg_axis in envelope.hpp). Positive when the ground pushes the
/// foot towards the shoulder: the compression the leg's rating limits (thesis Tables 3.2, 3.4).
template <class T>
[[nodiscard]] inline T axial_force(T ux, T uy, T dx, T dy) noexcept {
  return ux * dx + uy * dy;
}

/// The first four tests of sdfe_inside (torque box, contact, friction), without the load row:
/// the whole decision when there is no load limit, since `u . d <= +inf` holds for every force
/// that passes the contact row (a NaN fails that row too). The planner's kernels call it for a
/// call without a limit (the same decisions, without the axial force).
template <class T>
[[nodiscard]] inline auto sdfe_inside_unloaded(T ts, T tk, T dx, T dy,
                                               const SdfeBounds<T>& b) noexcept
    -> decltype(T{} <= T{}) {
  using Mask = decltype(T{} <= T{});
  const Mask shoulder = vabs(ts) <= b.ts_max;
  const Mask knee = vabs(tk) <= b.tk_max;
  const Mask contact = dy > T{};
  const Mask friction = vabs(dx) <= b.mu * dy;
  return static_cast<Mask>(shoulder & knee & contact & friction);
}

/// sdfe_inside_interval's first four tests (see sdfe_inside_unloaded).
template <class T>
[[nodiscard]] inline auto sdfe_inside_interval_unloaded(T ts, T tk, T dx, T dy, T ts_lo, T ts_hi,
                                                        T tk_lo, T tk_hi, T mu) noexcept
    -> decltype(T{} <= T{}) {
  using Mask = decltype(T{} <= T{});
  const Mask shoulder = static_cast<Mask>((ts_lo <= ts) & (ts <= ts_hi));
  const Mask knee = static_cast<Mask>((tk_lo <= tk) & (tk <= tk_hi));
  const Mask contact = dy > T{};
  const Mask friction = vabs(dx) <= mu * dy;
  return static_cast<Mask>(shoulder & knee & contact & friction);
}

/// True (per lane: all bits set) when a body force is inside the SDFE (thesis 5.2.3), given the
/// force already transformed into torque coordinates (the six multiplications; how depends on
/// the caller's storage: `Tinv (F - F_za)` for an Envelope, `A F + c` for the planner's maps) and
/// its foot force `d = F - F_zf`. The tests in the thesis's order: the rectangular torque box
/// (shoulder, knee), which rejects most points, then ground contact `d_y > 0` (strict), then
/// the friction cone `|d_x| <= mu d_y`, then the structural load along the leg
/// `ux d_x + uy d_y <= load_max` (axial_force; the leg's rated force, +inf when none: then it
/// holds for every finite force and any `|u| <= 1`, so the decision is the one without it, bit
/// for bit). Every comparison is false for NaN, so a NaN force
/// is never inside. Per lane the five tests are all evaluated (masks, no branches); on one state
/// the compiler may stop at the first false one, with the same result.
/// \param[in] ts, tk actuator torques (shoulder, knee) the force needs [N m]
/// \param[in] dx, dy foot force d = F - F_zf [N]
/// \param[in] ux, uy unit vector along the leg, foot to shoulder
/// \param[in] b torque limits [N m], friction coefficient and load limit [N]
template <class T>
[[nodiscard]] inline auto sdfe_inside(T ts, T tk, T dx, T dy, T ux, T uy,
                                      const SdfeBounds<T>& b) noexcept -> decltype(T{} <= T{}) {
  using Mask = decltype(T{} <= T{});
  const Mask load = axial_force(ux, uy, dx, dy) <= b.load_max;
  return static_cast<Mask>(sdfe_inside_unloaded(ts, tk, dx, dy, b) & load);
}

/// The same decision with a torque interval per actuator instead of the symmetric box: the
/// supply limit (supply.hpp) makes the interval at a joint rate asymmetric, `lo <= tau <= hi`
/// (empty when lo > hi). Same operations otherwise, in the same order (torque box first); with
/// `lo = -max`, `hi = max` it decides every force as sdfe_inside does (NaN and inf included).
/// \param[in] ts, tk actuator torques (shoulder, knee) the force needs [N m]
/// \param[in] dx, dy foot force d = F - F_zf [N]
/// \param[in] ux, uy unit vector along the leg, foot to shoulder
/// \param[in] ts_lo, ts_hi, tk_lo, tk_hi torque intervals [N m]
/// \param[in] mu friction coefficient
/// \param[in] load_max load limit on the axial foot force [N] (+inf: none)
template <class T>
[[nodiscard]] inline auto sdfe_inside_interval(T ts, T tk, T dx, T dy, T ux, T uy, T ts_lo, T ts_hi,
                                               T tk_lo, T tk_hi, T mu, T load_max) noexcept
    -> decltype(T{} <= T{}) {
  using Mask = decltype(T{} <= T{});
  const Mask load = axial_force(ux, uy, dx, dy) <= load_max;
  return static_cast<Mask>(
      sdfe_inside_interval_unloaded(ts, tk, dx, dy, ts_lo, ts_hi, tk_lo, tk_hi, mu) & load);
}

}  // namespace strideplan::detail
