/// @file detail/capability_access.hpp
/// The planner's writes into a CapabilityMatrix (its friend; not API): the view's shape and
/// layout, then the entries (Rows) or the band search's record (Band).
#pragma once

#include <cstdint>

#include "strideplan/capability.hpp"

namespace strideplan::detail {

struct CapabilityAccess {
  /// p x s in the Rows layout, every entry NotEvaluated (p * s <= storage(), s <= p).
  static void reset_rows(CapabilityMatrix& R, int p, int s) noexcept { R.reset(p, s); }
  /// Writable entries, row by row.
  [[nodiscard]] static std::uint8_t* rows(CapabilityMatrix& R) noexcept { return R.mutable_data(); }
  /// p x s in the Band layout, test order `peak` first (p <= band_storage(), s <= p,
  /// 0 <= peak < s); the planner then writes p - s + 1 counts to band_passed(R).
  static void reset_band(CapabilityMatrix& R, int p, int s, int peak) noexcept {
    R.reset_band(p, s, peak);
  }
  /// Writable Band record: samples passed per touchdown.
  [[nodiscard]] static std::int32_t* band_passed(CapabilityMatrix& R) noexcept {
    return R.mutable_band_passed();
  }
};

}  // namespace strideplan::detail
