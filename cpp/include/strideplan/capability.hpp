/// @file capability.hpp
/// CapabilityMatrix R (thesis 5.2.3): p positions x s samples, entry (i, j) says whether force
/// sample j is inside the SDFE at position x_i. Touchdown k is feasible when its diagonal
/// R(k + j, j), j = 0..s-1, is all feasible. Storage is sized once (fixed capacity).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "strideplan/types.hpp"

namespace strideplan {

/// Entry values of the capability matrix.
enum class Capability : std::uint8_t {
  Infeasible = 0,    ///< the sample is outside the SDFE at that position
  Feasible = 1,      ///< the sample is inside the SDFE at that position
  NotEvaluated = 2,  ///< skipped by the early-exit search (PlanOptions::full_capability = false)
};

/// The p x s capability matrix with fixed capacity; row-major with row stride `samples()`.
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
  /// Entries the storage holds.
  [[nodiscard]] std::size_t storage() const noexcept { return data_.size(); }
  /// Entry (i, j), 0 <= i < positions(), 0 <= j < samples().
  [[nodiscard]] Capability at(int i, int j) const noexcept {
    return static_cast<Capability>(data_[offset(i, j)]);
  }
  /// Raw entries (positions() x samples(), row-major), values of Capability.
  [[nodiscard]] const std::uint8_t* data() const noexcept { return data_.data(); }
  /// True when every sample of touchdown k's diagonal is Feasible.
  [[nodiscard]] bool diagonal_feasible(int k) const noexcept {
    for (int j = 0; j < samples_; ++j) {
      if (at(k + j, j) != Capability::Feasible) return false;
    }
    return samples_ > 0;
  }

  /// Resize the view to p x s within the storage and mark every entry NotEvaluated.
  /// Precondition: p * s <= storage().
  void reset(int p, int s) noexcept {
    positions_ = p;
    samples_ = s;
    const std::size_t n = static_cast<std::size_t>(p) * static_cast<std::size_t>(s);
    std::uint8_t* d = data_.data();
    for (std::size_t k = 0; k < n; ++k) d[k] = static_cast<std::uint8_t>(Capability::NotEvaluated);
  }
  /// Writable entries (for the planner).
  [[nodiscard]] std::uint8_t* mutable_data() noexcept { return data_.data(); }
  /// Set entry (i, j).
  void set(int i, int j, Capability c) noexcept { data_[offset(i, j)] = static_cast<std::uint8_t>(c); }

 private:
  [[nodiscard]] std::size_t offset(int i, int j) const noexcept {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(samples_) +
           static_cast<std::size_t>(j);
  }
  std::vector<std::uint8_t> data_;
  int positions_ = 0;
  int samples_ = 0;
};

}  // namespace strideplan
