/// @file envelope.hpp
/// State dependent force production envelope (SDFE) of one leg state (thesis 5.2.2) and the
/// point-in-envelope test of thesis 5.2.3.
#pragma once

#include <limits>

#include "strideplan/detail/sdfe_test.hpp"  // the decision contains() makes, for callers
#include "strideplan/types.hpp"

namespace strideplan {

/// The SDFE of one shoulder state: four points in the body-force plane plus the limits.
///
/// Body force is affine in the actuator torques, `F = F_za + T tau` (eq. 5.1, 5.2), so
/// `F_10 = F_za + T[:,0]`, `F_01 = F_za + T[:,1]` and `tau = Tinv (F - F_za)`. A force is inside
/// when `|tau_s| <= ts_max`, `|tau_k| <= tk_max` and the foot force `d = F - F_zf` has `d_y > 0`,
/// `|d_x| <= mu d_y` and `axis . d <= load_max` (docs/design.md, SDFE). An invalid (unreachable)
/// state has `valid == false`, all points zero, contains nothing and has margin `-inf`.
struct Envelope {
  Vec2 F_zf = Vec2::Zero();  ///< body force with zero foot force [N]
  Vec2 F_za = Vec2::Zero();  ///< body force with zero actuator torque [N]
  Vec2 F_10 = Vec2::Zero();  ///< body force with tau = (1, 0) N m [N]
  Vec2 F_01 = Vec2::Zero();  ///< body force with tau = (0, 1) N m [N]
  Mat2 T = Mat2::Zero();     ///< torque -> body force map [N / (N m)] (eq. 5.1)
  Mat2 Tinv = Mat2::Zero();  ///< body force -> torque map [N m / N]
  Scalar ts_max = 0.0;       ///< shoulder actuator torque limit [N m]
  Scalar tk_max = 0.0;       ///< knee actuator torque limit [N m]
  Scalar mu = 0.0;           ///< foot friction coefficient [-]
  /// Structural load limit on the foot force along the leg, `axis . d <= load_max` [N] (the
  /// leg's rated force, docs/structural-load.md); +inf (the default): no limit.
  Scalar load_max = std::numeric_limits<Scalar>::infinity();
  /// Unit vector along the leg, from the foot to the shoulder: leg_axis(x, h) of the state
  /// (TableView::envelope sets it); the default (0, 1) is a straight leg.
  Vec2 axis = Vec2(0.0, 1.0);
  bool valid = false;  ///< false when the state is outside the leg's workspace

  // torques, contains and margin are defined in the library (envelope.cpp), not here: inline
  // code is compiled with the consumer's flags, and GCC's default -ffp-contract=fast (Clang's
  // =on) fuses `a * b + c` into one multiply-add wherever the target has one (aarch64, the
  // Cortex-M7's FPv5, x86 with -mfma), so the same call would round differently per machine and
  // per caller. The library is built with -ffp-contract=off and writes the products as scalar
  // code (Eigen's NEON packets fuse whatever the flags): the same bits for every caller.

  /// Actuator torques (shoulder, knee) [N m] that produce body force `F` [N] (thesis 5.2.4):
  /// `tau = Tinv (F - F_za)`, each row `Tinv(r, 0) (F_x - F_za_x) + Tinv(r, 1) (F_y - F_za_y)`
  /// rounded after every operation (no fused multiply-add).
  /// \param[in] F demanded body force [N]
  [[nodiscard]] Vec2 torques(const Vec2& F) const noexcept;

  /// True when body force `F` [N] is inside the SDFE: the test of thesis 5.2.3 in its order
  /// (torque box, then contact, then friction, then the load limit along `axis`;
  /// detail::sdfe_inside, which the planner's kernels share). NaN forces are never inside.
  /// \param[in] F demanded body force [N]
  [[nodiscard]] bool contains(const Vec2& F) const noexcept;

  /// Signed distance [N] from `F` to the nearest constraint of the SDFE in force space
  /// (positive inside), and which constraint that is. Per constraint: torque limits
  /// `(ts_max - |tau_s|) / ||Tinv row 0||`, `(tk_max - |tau_k|) / ||Tinv row 1||`, contact
  /// `d_y`, friction `(mu d_y - |d_x|) / sqrt(1 + mu^2)`, load `load_max - axis . d` (`axis` a
  /// unit vector: a distance); ties go to the
  /// earlier one in that order. An invalid state gives `-inf` and `Constraint::Unreachable`.
  /// \param[in] F demanded body force [N]
  /// \param[out] binding the minimising constraint (may be nullptr)
  [[nodiscard]] Scalar margin(const Vec2& F, Constraint* binding = nullptr) const noexcept;
};

/// The unit vector along the leg of the stance state with the shoulder at `(x, h)` relative to
/// the foot (docs/design.md, conventions): `(x, h) / sqrt(x^2 + h^2)`, from the foot to the
/// shoulder, the direction of the axial load the leg's rating limits. In the library (no fused
/// multiply-add): the same bits on every target and for every caller (Planner, TableView,
/// Python's `leg_axis`, which computes the same correctly rounded operations).
/// \param[in] x shoulder position ahead of the foot [m]
/// \param[in] h shoulder height above the foot [m], > 0
[[nodiscard]] Vec2 leg_axis(Scalar x, Scalar h) noexcept;

}  // namespace strideplan
