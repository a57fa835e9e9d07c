/// @file envelope.hpp
/// State dependent force production envelope (SDFE) of one leg state (thesis 5.2.2) and the
/// point-in-envelope test of thesis 5.2.3.
#pragma once

#include <cmath>
#include <limits>

#include "strideplan/detail/sdfe_test.hpp"
#include "strideplan/types.hpp"

namespace strideplan {

/// The SDFE of one shoulder state: four points in the body-force plane plus the limits.
///
/// Body force is affine in the actuator torques, `F = F_za + T tau` (eq. 5.1, 5.2), so
/// `F_10 = F_za + T[:,0]`, `F_01 = F_za + T[:,1]` and `tau = Tinv (F - F_za)`. A force is inside
/// when `|tau_s| <= ts_max`, `|tau_k| <= tk_max` and the foot force `d = F - F_zf` has `d_y > 0`
/// and `|d_x| <= mu d_y` (docs/design.md, SDFE). An invalid (unreachable) state has
/// `valid == false`, all points zero, contains nothing and has margin `-inf`.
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
  /// Structural load limit on the vertical foot force, `d_y <= load_max` [N] (the leg's rated
  /// force, docs/structural-load.md); +inf (the default): no limit.
  Scalar load_max = std::numeric_limits<Scalar>::infinity();
  bool valid = false;  ///< false when the state is outside the leg's workspace

  /// Actuator torques (shoulder, knee) [N m] that produce body force `F` [N] (thesis 5.2.4).
  /// \param[in] F demanded body force [N]
  [[nodiscard]] Vec2 torques(const Vec2& F) const noexcept { return Tinv * (F - F_za); }

  /// True when body force `F` [N] is inside the SDFE: the test of thesis 5.2.3 in its order
  /// (torque box, then contact, then friction, then the load limit; detail::sdfe_inside, which
  /// the planner's kernels share). NaN forces are never inside.
  /// \param[in] F demanded body force [N]
  [[nodiscard]] bool contains(const Vec2& F) const noexcept {
    if (!valid) return false;
    const Vec2 tau = torques(F);
    const Vec2 d = F - F_zf;
    return detail::sdfe_inside(tau.x(), tau.y(), d.x(), d.y(),
                               detail::SdfeBounds<Scalar>{ts_max, tk_max, mu, load_max});
  }

  /// Signed distance [N] from `F` to the nearest constraint of the SDFE in force space
  /// (positive inside), and which constraint that is. Per constraint: torque limits
  /// `(ts_max - |tau_s|) / ||Tinv row 0||`, `(tk_max - |tau_k|) / ||Tinv row 1||`, contact
  /// `d_y`, friction `(mu d_y - |d_x|) / sqrt(1 + mu^2)`, load `load_max - d_y`; ties go to the
  /// earlier one in that order. An invalid state gives `-inf` and `Constraint::Unreachable`.
  /// \param[in] F demanded body force [N]
  /// \param[out] binding the minimising constraint (may be nullptr)
  [[nodiscard]] Scalar margin(const Vec2& F, Constraint* binding = nullptr) const noexcept {
    if (!valid) {
      if (binding != nullptr) *binding = Constraint::Unreachable;
      return -std::numeric_limits<Scalar>::infinity();
    }
    const Vec2 tau = torques(F);
    const Vec2 d = F - F_zf;
    const Scalar m[5] = {
        (ts_max - std::abs(tau.x())) / Tinv.row(0).norm(),
        (tk_max - std::abs(tau.y())) / Tinv.row(1).norm(),
        d.y(),
        (mu * d.y() - std::abs(d.x())) / std::sqrt(1.0 + mu * mu),
        load_max - d.y(),
    };
    int arg = 0;
    for (int c = 1; c < 5; ++c) {
      if (m[c] < m[arg]) arg = c;
    }
    if (binding != nullptr) *binding = arg == 4 ? Constraint::Load : static_cast<Constraint>(arg);
    return m[arg];
  }
};

}  // namespace strideplan
