/// @file detail/stride_map.hpp
/// The affine maps of a stride at one position (thesis 5.2.3), not API: `tau = A F + c` with
/// `A = Tinv`, `c = -Tinv F_za`, and the foot force `d = F - z`, `z = F_zf`, at speed v from the
/// table's planner layout (detail/table_layout.hpp), and the torque interval of each actuator
/// under a supply limit. Written once for one position (`V = Scalar`: Planner::constraints) and
/// for four positions in the lanes of detail/lanes.hpp (the planner kernels), in one expression
/// order, so the constraint rows hold the numbers plan() tests, bit for bit.
#pragma once

#include "drive.hpp"
#include "strideplan/types.hpp"
#include "table_layout.hpp"

namespace strideplan::detail {

/// The map of one position (or of the lanes' positions).
template <class V>
struct StrideMap {
  V a00, a01, a10, a11;  ///< Tinv [N m / N]
  V c0, c1;              ///< -Tinv F_za [N m]
  V zx, zy;              ///< F_zf [N] (zy = +inf where unreachable)
};

/// On a height row: A straight from the table, c and z affine in v^2 (`c = C + v^2 Cxx`,
/// `z = Z + v^2 Zxx`). `at(a)` reads array `a` (RowArray) of the row at the position(s).
template <class V, class At>
[[nodiscard]] inline StrideMap<V> stride_map_on_row(const At& at, V v2) noexcept {
  StrideMap<V> m;
  m.a00 = at(kRowT00);
  m.a01 = at(kRowT01);
  m.a10 = at(kRowT10);
  m.a11 = at(kRowT11);
  m.c0 = at(kRowC0) + v2 * at(kRowC0xx);
  m.c1 = at(kRowC1) + v2 * at(kRowC1xx);
  m.zx = at(kRowZx) + v2 * at(kRowZxxx);
  m.zy = at(kRowZy) + v2 * at(kRowZyxx);  // +inf (unreachable) stays +inf
  return m;
}

/// `wa lo(a) + wb hi(a)`: array `a` (`lo`, `hi` read it in the two rows) blended between the rows
/// around the height (tables/README.md, "Heights between rows"; wa = 1 - wb).
template <class V, class Lo, class Hi>
[[nodiscard]] inline V blend_rows(const Lo& lo, const Hi& hi, V wa, V wb, int a) noexcept {
  return wa * lo(a) + wb * hi(a);
}

/// Between two height rows: every coefficient blended, `(1-w) c_r + w c_{r+1}`, then
/// `c = -Tinv F_za` of the blended cell. An unreachable row has Zy = +inf: (both weights > 0)
/// the blend is unreachable too.
template <class V, class Lo, class Hi>
[[nodiscard]] inline StrideMap<V> stride_map_between(const Lo& lo, const Hi& hi, V wa, V wb,
                                                     V v2) noexcept {
  const auto blend = [&](int a) noexcept { return blend_rows(lo, hi, wa, wb, a); };
  const auto blend_v2 = [&](int a, int axx) noexcept { return blend(a) + v2 * blend(axx); };
  StrideMap<V> m;
  m.a00 = blend(kRowT00);
  m.a01 = blend(kRowT01);
  m.a10 = blend(kRowT10);
  m.a11 = blend(kRowT11);
  const V fax = blend_v2(kRowFax, kRowFaxx);
  const V fay = blend_v2(kRowFay, kRowFayxx);
  m.c0 = -(m.a00 * fax + m.a01 * fay);
  m.c1 = -(m.a10 * fax + m.a11 * fay);
  m.zx = blend_v2(kRowZx, kRowZxxx);
  m.zy = blend_v2(kRowZy, kRowZyxx);
  return m;
}

/// One actuator's torque interval [lo, hi] under a supply limit (supply.hpp) at speed `v`: its
/// joint rate `qd = g v` from its rate row (`g` [rad/m]: kRowRateS or kRowRateK on a row, blended
/// between rows), within the torque limit in use `tau_max`.
template <class V>
inline void rate_interval(const DriveBounds& d, V tau_max, V g, V v, V& lo, V& hi) noexcept {
  drive_interval(d, tau_max, g * v, lo, hi);
}

}  // namespace strideplan::detail
