/// @file envelope.cpp
/// Envelope::torques, contains and margin (thesis 5.2.3, 5.2.4): compiled with the core's
/// -ffp-contract=off (cpp/CMakeLists.txt) and written as scalar code, one rounding per operation
/// in the order of `Tinv (F - F_za)`, so the bits are the same on x86-64, aarch64 and the
/// Cortex-M7 and whatever flags the caller uses (envelope.hpp).
#include "strideplan/envelope.hpp"

#include <cmath>
#include <limits>

#include "detail/leg_axis.hpp"
#include "strideplan/detail/sdfe_test.hpp"

namespace strideplan {

Vec2 Envelope::torques(const Vec2& F) const noexcept {
  const Scalar fx = F.x() - F_za.x();
  const Scalar fy = F.y() - F_za.y();
  return Vec2(Tinv(0, 0) * fx + Tinv(0, 1) * fy, Tinv(1, 0) * fx + Tinv(1, 1) * fy);
}

bool Envelope::contains(const Vec2& F) const noexcept {
  if (!valid) return false;
  const Vec2 tau = torques(F);
  const Scalar dx = F.x() - F_zf.x();
  const Scalar dy = F.y() - F_zf.y();
  return detail::sdfe_inside(tau.x(), tau.y(), dx, dy, axis.x(), axis.y(),
                             detail::SdfeBounds<Scalar>{ts_max, tk_max, mu, load_max});
}

Scalar Envelope::margin(const Vec2& F, Constraint* binding) const noexcept {
  if (!valid) {
    if (binding != nullptr) *binding = Constraint::Unreachable;
    return -std::numeric_limits<Scalar>::infinity();
  }
  const Vec2 tau = torques(F);
  const Scalar dx = F.x() - F_zf.x();
  const Scalar dy = F.y() - F_zf.y();
  // ||Tinv row r||: sqrt(a^2 + b^2), the two squares summed in row order.
  const Scalar n0 = std::sqrt(Tinv(0, 0) * Tinv(0, 0) + Tinv(0, 1) * Tinv(0, 1));
  const Scalar n1 = std::sqrt(Tinv(1, 0) * Tinv(1, 0) + Tinv(1, 1) * Tinv(1, 1));
  const Scalar m[5] = {
      (ts_max - std::abs(tau.x())) / n0,
      (tk_max - std::abs(tau.y())) / n1,
      dy,
      (mu * dy - std::abs(dx)) / std::sqrt(1.0 + mu * mu),
      load_max - detail::axial_force(axis.x(), axis.y(), dx, dy),
  };
  int arg = 0;
  for (int c = 1; c < 5; ++c) {
    if (m[c] < m[arg]) arg = c;
  }
  if (binding != nullptr) *binding = arg == 4 ? Constraint::Load : static_cast<Constraint>(arg);
  return m[arg];
}

Vec2 leg_axis(Scalar x, Scalar h) noexcept {
  Vec2 u;
  detail::leg_axis_of(x, h, u.x(), u.y());
  return u;
}

}  // namespace strideplan
