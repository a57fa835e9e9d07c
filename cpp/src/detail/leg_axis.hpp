/// @file detail/leg_axis.hpp
/// The unit vector along the leg, written once for the library's own translation units (not
/// API): leg_axis (envelope.hpp) and the constraint rows call it inline; the planner kernels'
/// leg_axes writes the same operations four positions per vector (its bits tested equal). Only
/// for sources the core compiles with -ffp-contract=off (cpp/CMakeLists.txt): `x x + h h` must
/// stay two roundings and an addition for the bits to match every target.
#pragma once

#include <cmath>

#include "strideplan/types.hpp"

namespace strideplan::detail {

/// `(x, h) / sqrt(x^2 + h^2)`: from the foot to the shoulder at `(x, h)` (sqrt and division
/// correctly rounded: the same on every ISA).
inline void leg_axis_of(Scalar x, Scalar h, Scalar& ux, Scalar& uy) noexcept {
  const Scalar r = std::sqrt(x * x + h * h);
  ux = x / r;
  uy = h / r;
}

}  // namespace strideplan::detail
