/// @file detail/drive.hpp
/// One actuator's torque interval under the supply limit (supply.hpp, docs/supply.md), not API:
/// the interval constants of a drive, the check of a Supply that derives them, and the interval
/// at a joint rate, written once for one position (`Scalar`) and for the four lanes of
/// detail/lanes.hpp, so the planner's maps and the constraint rows decide alike.
#pragma once

#include <type_traits>

#include "strideplan/detail/lanes.hpp"
#include "strideplan/status.hpp"
#include "strideplan/supply.hpp"
#include "strideplan/types.hpp"

namespace strideplan {

namespace detail {

/// The constants of one actuator's torque interval (see supply.hpp's file comment).
struct DriveBounds {
  Scalar ic = 0.0;  ///< N k_t i_max [N m]
  Scalar av = 0.0;  ///< N k_t V_bus / R [N m]
  Scalar kv = 0.0;  ///< b + N^2 k_t k_e / R [N m s/rad]
  Scalar b = 0.0;   ///< viscous friction [N m s/rad]
};

/// `x` in every lane of V (V = Scalar: `x`).
template <class V>
[[nodiscard]] inline V lanes_of(Scalar x) noexcept {
  if constexpr (std::is_same_v<V, Scalar>) {
    return x;
  } else {
    return splat(x);
  }
}

/// `a` where `m`, else `b`, for one value (the lane types' select is in detail/lanes.hpp).
[[nodiscard]] inline Scalar select(bool m, Scalar a, Scalar b) noexcept { return m ? a : b; }

/// `select(a > b, a, b)`: the larger, `b` when they compare false (equal, or a NaN).
template <class V>
[[nodiscard]] inline V larger(V a, V b) noexcept {
  return select(a > b, a, b);
}
/// `select(b > a, a, b)`: the smaller, `b` when they compare false (equal, or a NaN).
template <class V>
[[nodiscard]] inline V smaller(V a, V b) noexcept {
  return select(b > a, a, b);
}
// On x86 the lanes' maxpd / minpd are these selects exactly (the second operand when the
// comparison is false), one instruction instead of a compare and a blend.
#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__AVX__)
template <>
[[nodiscard]] inline V4 larger<V4>(V4 a, V4 b) noexcept {
  return _mm256_max_pd(a, b);
}
template <>
[[nodiscard]] inline V4 smaller<V4>(V4 a, V4 b) noexcept {
  return _mm256_min_pd(a, b);
}
#elif defined(STRIDEPLAN_VECTOR_LANES) && defined(__SSE2__)
template <>
[[nodiscard]] inline V4 larger<V4>(V4 a, V4 b) noexcept {
  return {_mm_max_pd(a.lo, b.lo), _mm_max_pd(a.hi, b.hi)};
}
template <>
[[nodiscard]] inline V4 smaller<V4>(V4 a, V4 b) noexcept {
  return {_mm_min_pd(a.lo, b.lo), _mm_min_pd(a.hi, b.hi)};
}
#endif

/// The joint torque interval [lo, hi] at joint rate `qd` [rad/s] within `|tau| <= tau_max`.
/// Empty (lo > hi) when no torque is available. One expression order for every caller (planner
/// maps, constraint rows, and strideplan.supply in Python), so all decide the same; a < b is
/// written b > a (the lane types compare with > and <=).
template <class V>
inline void drive_interval(const DriveBounds& d, V tau_max, V qd, V& lo, V& hi) noexcept {
  const V fr = lanes_of<V>(d.b) * qd;
  const V emf = lanes_of<V>(d.kv) * qd;
  const V lo_i = lanes_of<V>(-d.ic) - fr;
  const V lo_v = lanes_of<V>(-d.av) - emf;
  const V hi_i = lanes_of<V>(d.ic) - fr;
  const V hi_v = lanes_of<V>(d.av) - emf;
  const V n_tmax = -tau_max;
  const V l1 = larger(lo_i, n_tmax);
  const V h1 = smaller(hi_i, tau_max);
  lo = larger(lo_v, l1);
  hi = smaller(hi_v, h1);
}

/// A Planner's copy of DriveBounds (planner.hpp keeps the four constants as ic, av, kv, b).
[[nodiscard]] inline DriveBounds drive_bounds(const Scalar (&c)[4]) noexcept {
  return {c[0], c[1], c[2], c[3]};
}
/// The four constants of `d` into `c` (ic, av, kv, b).
inline void store_drive_bounds(const DriveBounds& d, Scalar (&c)[4]) noexcept {
  c[0] = d.ic;
  c[1] = d.av;
  c[2] = d.kv;
  c[3] = d.b;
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

}  // namespace strideplan
