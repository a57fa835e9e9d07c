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

/// Entry values of the capability matrix.
enum class Capability : std::uint8_t {
  Infeasible = 0,    ///< the sample is outside the SDFE at that position
  Feasible = 1,      ///< the sample is inside the SDFE at that position
  NotEvaluated = 2,  ///< skipped by the early-exit search (PlanOptions::full_capability = false)
};

/// Storage order of the entries.
enum class CapabilityLayout : std::uint8_t {
  Rows = 0,       ///< entry (i, j) at i*s + j: every entry stored (full capability)
  Diagonals = 1,  ///< entry (k + j, j) at k*s + j for touchdowns k = 0..p-s: the early-exit
                  ///< search writes each diagonal contiguously; entries off every diagonal are
                  ///< NotEvaluated
};

/// The p x s capability matrix with fixed capacity. Read it with at(i, j) (any layout).
class CapabilityMatrix {
 public:
  CapabilityMatrix() = default;
  /// Storage for up to `cap.positions` x `cap.samples` entries (allocates, once).
  explicit CapabilityMatrix(Capacity cap)
      : data_(static_cast<std::size_t>(cap.positions > 0 ? cap.positions : 0) *
                  static_cast<std::size_t>(cap.samples > 0 ? cap.samples : 0),
              static_cast<std::uint8_t>(Capability::NotEvaluated)) {}

  /// Number of positions p of the last plan.
  [[nodiscard]] int positions() const noexcept { return positions_; }
  /// Number of samples s of the last plan.
  [[nodiscard]] int samples() const noexcept { return samples_; }
  /// Storage order of the last plan.
  [[nodiscard]] CapabilityLayout layout() const noexcept { return layout_; }
  /// Entries the storage holds.
  [[nodiscard]] std::size_t storage() const noexcept { return data_.size(); }
  /// Entry (i, j), 0 <= i < positions(), 0 <= j < samples().
  [[nodiscard]] Capability at(int i, int j) const noexcept {
    if (layout_ == CapabilityLayout::Rows) {
      return static_cast<Capability>(data_[offset(i, j)]);
    }
    const int k = i - j;
    if (k < 0 || k > positions_ - samples_) return Capability::NotEvaluated;
    return static_cast<Capability>(data_[offset(k, j)]);
  }
  /// True when every sample of touchdown k's diagonal is Feasible.
  [[nodiscard]] bool diagonal_feasible(int k) const noexcept {
    for (int j = 0; j < samples_; ++j) {
      if (at(k + j, j) != Capability::Feasible) return false;
    }
    return samples_ > 0;
  }
  /// Raw entries in layout() order (values of Capability).
  [[nodiscard]] const std::uint8_t* data() const noexcept { return data_.data(); }

  /// Set the view to p x s in `layout` and mark every stored entry NotEvaluated.
  /// Precondition: p * s <= storage() and s <= p.
  void reset(int p, int s, CapabilityLayout layout) noexcept {
    positions_ = p;
    samples_ = s;
    layout_ = layout;
    const int rows = layout == CapabilityLayout::Rows ? p : p - s + 1;
    const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(s);
    std::memset(data_.data(), static_cast<int>(Capability::NotEvaluated), n);
  }
  /// Writable entries in layout() order (for the planner).
  [[nodiscard]] std::uint8_t* mutable_data() noexcept { return data_.data(); }

 private:
  [[nodiscard]] std::size_t offset(int row, int j) const noexcept {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(samples_) +
           static_cast<std::size_t>(j);
  }
  std::vector<std::uint8_t> data_;
  int positions_ = 0;
  int samples_ = 0;
  CapabilityLayout layout_ = CapabilityLayout::Rows;
};

}  // namespace strideplan
