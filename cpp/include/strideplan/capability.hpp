/// @file capability.hpp
/// CapabilityMatrix R (thesis 5.2.3): p positions x s samples, entry (i, j) says whether force
/// sample j is inside the SDFE at position x_i. Touchdown k is feasible when its diagonal
/// R(k + j, j), j = 0..s-1, is all feasible. Storage is sized once (fixed capacity).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "strideplan/types.hpp"

namespace strideplan {

namespace detail {
struct CapabilityAccess;  // the planner writes the entries through this
}  // namespace detail

/// Entry values of the capability matrix.
enum class Capability : std::uint8_t {
  Infeasible = 0,    ///< the sample is outside the SDFE at that position
  Feasible = 1,      ///< the sample is inside the SDFE at that position
  NotEvaluated = 2,  ///< skipped by the early-exit search (PlanOptions::full_capability = false)
};

/// Storage order of the entries.
enum class CapabilityLayout : std::uint8_t {
  Rows = 0,  ///< entry (i, j) at i*s + j: every entry stored (full capability)
  Band = 2,  ///< the band search's record (the planner's fast path): per touchdown k the
             ///< number of samples it passed in the search's test order (band_peak() first,
             ///< then the others in order); at() derives entry (k + j, j): Feasible if
             ///< passed, Infeasible for the sample that failed, NotEvaluated otherwise
};

/// The p x s capability matrix with fixed capacity. Read it with at(i, j) (any layout).
class CapabilityMatrix {
 public:
  CapabilityMatrix() = default;
  /// Storage for up to `cap.positions` x `cap.samples` entries (allocates, once).
  explicit CapabilityMatrix(Capacity cap)
      : data_(static_cast<std::size_t>(cap.positions > 0 ? cap.positions : 0) *
                  static_cast<std::size_t>(cap.samples > 0 ? cap.samples : 0),
              static_cast<std::uint8_t>(Capability::NotEvaluated)),
        passed_(static_cast<std::size_t>(cap.positions > 0 ? cap.positions : 0), 0) {}

  /// Number of positions p of the last plan.
  [[nodiscard]] int positions() const noexcept { return positions_; }
  /// Number of samples s of the last plan.
  [[nodiscard]] int samples() const noexcept { return samples_; }
  /// Storage order of the last plan.
  [[nodiscard]] CapabilityLayout layout() const noexcept { return layout_; }
  /// Entries the storage holds.
  [[nodiscard]] std::size_t storage() const noexcept { return data_.size(); }
  /// Touchdowns the Band record holds.
  [[nodiscard]] std::size_t band_storage() const noexcept { return passed_.size(); }
  /// Entry (i, j), 0 <= i < positions(), 0 <= j < samples().
  [[nodiscard]] Capability at(int i, int j) const noexcept {
    if (layout_ == CapabilityLayout::Rows) {
      return static_cast<Capability>(data_[offset(i, j)]);
    }
    const int k = i - j;
    if (k < 0 || k > positions_ - samples_) return Capability::NotEvaluated;
    // Band: sample j's place in the test order against the samples touchdown k passed.
    const int rank = j == peak_ ? 0 : (j < peak_ ? j + 1 : j);
    const int passed = passed_[static_cast<std::size_t>(k)];
    if (rank < passed) return Capability::Feasible;
    return rank == passed ? Capability::Infeasible : Capability::NotEvaluated;
  }
  /// True when every sample of touchdown k's diagonal is Feasible.
  [[nodiscard]] bool diagonal_feasible(int k) const noexcept {
    for (int j = 0; j < samples_; ++j) {
      if (at(k + j, j) != Capability::Feasible) return false;
    }
    return samples_ > 0;
  }
  /// Raw entries, row by row (values of Capability; Rows layout).
  [[nodiscard]] const std::uint8_t* data() const noexcept { return data_.data(); }
  /// Band layout: samples passed per touchdown k = 0..p-s, in the test order.
  [[nodiscard]] const std::int32_t* band_passed() const noexcept { return passed_.data(); }
  /// Band layout: the sample tested first (the others follow in order).
  [[nodiscard]] int band_peak() const noexcept { return peak_; }

 private:
  friend struct detail::CapabilityAccess;

  // Set the view to p x s in the Rows layout and mark every entry NotEvaluated.
  // Precondition: p * s <= storage() and s <= p.
  void reset(int p, int s) noexcept {
    positions_ = p;
    samples_ = s;
    layout_ = CapabilityLayout::Rows;
    const std::size_t n = static_cast<std::size_t>(p) * static_cast<std::size_t>(s);
    std::memset(data_.data(), static_cast<int>(Capability::NotEvaluated), n);
  }
  // Writable entries, row by row (for the planner).
  [[nodiscard]] std::uint8_t* mutable_data() noexcept { return data_.data(); }
  // Set the view to p x s in the Band layout with test order `peak` first (for the planner,
  // which then writes p - s + 1 counts to mutable_band_passed()).
  // Precondition: p <= band_storage(), s <= p, 0 <= peak < s.
  void reset_band(int p, int s, int peak) noexcept {
    positions_ = p;
    samples_ = s;
    layout_ = CapabilityLayout::Band;
    peak_ = peak;
  }
  // Writable Band record (for the planner).
  [[nodiscard]] std::int32_t* mutable_band_passed() noexcept { return passed_.data(); }
  [[nodiscard]] std::size_t offset(int row, int j) const noexcept {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(samples_) +
           static_cast<std::size_t>(j);
  }
  std::vector<std::uint8_t> data_;
  std::vector<std::int32_t> passed_;
  int peak_ = 0;
  int positions_ = 0;
  int samples_ = 0;
  CapabilityLayout layout_ = CapabilityLayout::Rows;
};

}  // namespace strideplan
