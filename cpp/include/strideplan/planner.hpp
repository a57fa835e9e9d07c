/// @file planner.hpp
/// Touchdown selection and torque profile (thesis 5.2.3, 5.2.4): the Planner owns a workspace
/// sized once; plan() is noexcept, allocation-free, lock-free and writes a caller-owned
/// PlanResult.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "strideplan/capability.hpp"
#include "strideplan/constraints.hpp"
#include "strideplan/status.hpp"
#include "strideplan/supply.hpp"
#include "strideplan/table.hpp"
#include "strideplan/types.hpp"

namespace strideplan {

/// Options of one plan() call.
struct PlanOptions {
  /// Evaluate all p x s entries of R (for display/analysis; CapabilityLayout::Rows). Off: R is
  /// the band search's record (CapabilityLayout::Band, p - s + 1 counts): the entries it did not
  /// need read NotEvaluated (entries off every diagonal included).
  bool full_capability = false;
};

/// Result of one plan() call, owned by the caller and sized once from a Capacity.
/// Only the first `n_samples` rows of `torques`, `margins`, `binding` are meaningful, and only
/// when `feasible`.
struct PlanResult {
  PlanResult() = default;
  /// Allocates storage for up to `cap.samples` samples and `cap.positions` positions.
  explicit PlanResult(Capacity cap);

  /// The capacity this result was built for.
  [[nodiscard]] Capacity capacity() const noexcept { return capacity_; }

  bool feasible = false;     ///< some touchdown has its whole diagonal inside the SDFEs
  int touchdown = -1;        ///< chosen touchdown index k into the table's x grid, -1 if none
  Scalar touchdown_x = 0.0;  ///< shoulder position at touchdown x_k [m] (0 if none)
  int n_samples = 0;         ///< s of the last call
  int n_positions = 0;       ///< p of the last call (the table's positions)
  Scalar effort = 0.0;       ///< summed effort e over the chosen stride [-] (thesis 5.2.3)
                             ///< (e = 1 at zero torque, 0 at both limits: larger, less torque)
  Torques torques;           ///< (tau_s, tau_k) per sample of the chosen stride [N m]
  Eigen::VectorXd margins;   ///< signed SDFE margin per sample of the chosen stride [N]
  std::vector<Constraint> binding;  ///< constraint giving each margin
  CapabilityMatrix capability;      ///< R, p x s (read with capability.at(i, j))
  /// Capability entries the search decided (work measure: per touchdown the samples it passed
  /// plus the one it failed; with full capability the p x s entries are added).
  std::int64_t n_tests = 0;

 private:
  Capacity capacity_{};
};

/// The settings plan() and constraints() depend on besides their arguments: the torque limits,
/// the supply limit and the structural load limit of a Planner (Planner::settings). A value
/// (no allocation, trivially copyable): keep a copy to plan or write rows later with the
/// settings of now, whatever the planner is set to by then (e.g. a lazily evaluated result of
/// an earlier plan).
class PlannerSettings {
 public:
  /// Torque limits [N m].
  [[nodiscard]] TorqueLimits limits() const noexcept { return limits_; }
  /// True while a supply limit is set.
  [[nodiscard]] bool has_supply() const noexcept { return supply_on_; }
  /// The supply limit (meaningful when has_supply()).
  [[nodiscard]] const Supply& supply() const noexcept { return supply_; }
  /// The structural load limit on the foot force along the leg [N], +inf when none.
  [[nodiscard]] Scalar load_limit() const noexcept { return load_max_; }

 private:
  friend class Planner;
  TorqueLimits limits_{};
  bool limits_ok_ = true;   // limits_ in the physical range (else plans are refused)
  bool supply_on_ = false;  // supply limit set (Planner::set_supply)
  Supply supply_{};
  Scalar drive_[2][4] = {};  // shoulder, knee: supply_'s interval constants ic, av, kv, b
  Scalar load_max_ = std::numeric_limits<Scalar>::infinity();  // axial foot force limit
};

/// Stride planner over one table (thesis 5.2.3): a loaded EnvelopeTable or a TableView over
/// caller-owned bytes; both are planned on with the same code, bit for bit.
///
/// For a profile of `s` body-force samples taken every `dt = dx / v` along the stride primitive
/// (shoulder on the line at height h, forward speed v), touchdown k applies sample j at
/// position x_{k+j}. A touchdown is feasible when every sample is inside its SDFE; among the
/// feasible ones the planner picks the largest summed effort
/// `e = (ts_max^2 - ts^2)/(2 ts_max^2) + (tk_max^2 - tk^2)/(2 tk_max^2)` (ties: smallest k) and
/// returns its torque profile (thesis 5.2.4): `e` is 1 at zero torque and 0 with both torques at
/// their limits, so a larger effort means less torque.
///
/// Work (thesis 5.2.3, lines 1152-1153): per call one affine map per position for (h, v), then
/// a band search of the diagonals, four touchdowns per vector: every touchdown is tested on the
/// sample of largest demanded force first (the stride's peak, where the envelope binds), then on
/// the others in order, and leaves the search at its first failing sample. R entries the search
/// did not need are NotEvaluated (fast path) or all computed (PlanOptions::full_capability).
///
/// Thread safety: plan() writes the planner's workspace and the PlanResult, so a Planner and a
/// PlanResult belong to one thread at a time (no locks on the real-time path); the table is only
/// read, so any number of planners on any threads may share one table (or view). constraints()
/// and the accessors only read: concurrent with each other they are safe, concurrent with
/// plan(), set_limits() or reset_limits() on the same planner they are not.
class Planner {
 public:
  /// Sizes the workspace (allocates, once); a capacity without positions (0) takes the table's
  /// n_positions(). Keeps a copy of the view, so the memory it reads
  /// (an EnvelopeTable, or the bytes of view_table) must outlive the planner, unchanged. A view
  /// without a planner layout gets one built in the workspace here. Uses the table's torque
  /// limits.
  Planner(const TableView& table, Capacity capacity);
  /// As above with other torque limits, e.g. a thermal budget (thesis 4.1). Limits outside the
  /// physical range [kMinTorqueLimit, kMaxTorqueLimit] (types.hpp; NaN included) make every
  /// plan() return ErrorInvalidArgument.
  Planner(const TableView& table, Capacity capacity, TorqueLimits limits);
  Planner(const Planner& other);
  /// Takes `other`'s workspace; `other` is left without a table, so every call on it returns
  /// ErrorNoTable (plan(), constraints(); set_supply() ErrorTableNoJointRates) until a planner
  /// is assigned to it.
  Planner(Planner&& other) noexcept;
  Planner& operator=(const Planner& other);
  /// As the move constructor: `other` is left without a table.
  Planner& operator=(Planner&& other) noexcept;
  ~Planner() = default;

  /// Capacity the planner was built for.
  [[nodiscard]] Capacity capacity() const noexcept { return capacity_; }
  /// The table planned on.
  [[nodiscard]] const TableView& table() const noexcept { return table_; }
  /// Torque limits in use [N m].
  [[nodiscard]] TorqueLimits limits() const noexcept { return settings_.limits_; }
  /// Replace the torque limits [N m] (e.g. each cycle from a thermal budget).
  /// \return Ok, or ErrorInvalidArgument (limits unchanged) if either is outside
  ///         [kMinTorqueLimit, kMaxTorqueLimit] (types.hpp)
  [[nodiscard]] Status set_limits(TorqueLimits limits) noexcept;
  /// Go back to the table's torque limits.
  void reset_limits() noexcept;
  /// Add the supply limit (supply.hpp, docs/supply.md): at forward speed v each position's joint
  /// rates qd = g v (g per unit speed, from a version-2 table) give each actuator the torque
  /// interval of its drive at the bus voltage, intersected with the torque limits in use (peak
  /// or thermal budget, set_limits). plan() and constraints() then test that interval; with no
  /// supply (the default) they are unchanged, bit for bit.
  /// \return Ok; ErrorTableNoJointRates (a version-1 table or no table); ErrorSupplyInvalid (a
  ///         parameter not finite, or not > 0, or friction < 0); ErrorSupplyCurrent (a current
  ///         limit above what the table's torque limit implies: N k_t i_max >
  ///         (1 + kSupplyCurrentTolerance) tau_max). On error the supply in use (or none) is
  ///         unchanged.
  [[nodiscard]] Status set_supply(const Supply& supply) noexcept;
  /// Remove the supply limit.
  void clear_supply() noexcept;
  /// True while a supply limit is set.
  [[nodiscard]] bool has_supply() const noexcept { return settings_.supply_on_; }
  /// The supply limit in use (meaningful when has_supply()).
  [[nodiscard]] const Supply& supply() const noexcept { return settings_.supply_; }
  /// Add the structural load limit (docs/structural-load.md): plan() then also requires each
  /// sample's foot force along the leg `u . (F - F_zf) <= load` (`u` = leg_axis(x, h) of its
  /// state; the leg's rated force, e.g.
  /// kRatedLoadFront), binding Constraint::Load where it is the nearest constraint. Without one
  /// (the default) plans are unchanged, bit for bit.
  /// \return Ok, or ErrorLoadInvalid (load not finite or not > 0; the limit in use unchanged)
  [[nodiscard]] Status set_load_limit(Scalar load) noexcept;
  /// Remove the structural load limit.
  void clear_load_limit() noexcept;
  /// The load limit in use [N], +inf when none.
  [[nodiscard]] Scalar load_limit() const noexcept { return settings_.load_max_; }
  /// The torque limits, supply limit and load limit in use, as one value (PlannerSettings).
  [[nodiscard]] const PlannerSettings& settings() const noexcept { return settings_; }
  /// Inner-loop kernel chosen for this CPU at construction: "avx2" or "baseline" (both decide
  /// every entry identically; AVX2 tests four samples per instruction).
  [[nodiscard]] const char* kernel() const noexcept;

  /// Plan one stride.
  /// \param[in] forces (s, 2) demanded body forces (F_x, F_y) [N], one row per sample
  /// \param[in] height shoulder height h [m], on or between the table's rows
  /// \param[in] velocity forward speed v [m/s], in [v_min, v_max], > 0, dx / v finite
  /// \param[out] out result (its capacity must be at least the planner's)
  /// \param[in] opt options
  /// \return Ok (see out.feasible) or, checked in this order: ErrorNoTable,
  ///         ErrorResultCapacity, ErrorEmptyProfile, ErrorCapacity, ErrorTooManySamples,
  ///         ErrorHeightOutOfRange, ErrorVelocityOutOfRange, ErrorNonFiniteForce,
  ///         ErrorInvalidArgument (bad torque limits). On error `out` says infeasible.
  [[nodiscard]] Status plan(const Eigen::Ref<const Forces>& forces, Scalar height, Scalar velocity,
                            PlanResult& out, const PlanOptions& opt = PlanOptions{}) noexcept;

  /// Same, forces as `s` rows of (F_x, F_y) at `forces[2 j]`, `forces[2 j + 1]` [N].
  [[nodiscard]] Status plan(const Scalar* forces, int s, Scalar height, Scalar velocity,
                            PlanResult& out, const PlanOptions& opt = PlanOptions{}) noexcept;

  /// Plan one stride with `settings` (a settings() of this planner kept from earlier) instead of
  /// the settings in use, which stay unchanged: the same plan as plan() made while they were in
  /// use, bit for bit. Returns as plan(), and ErrorTableNoJointRates (just before
  /// ErrorInvalidArgument) for settings with a supply limit on a table without joint rates.
  [[nodiscard]] Status plan(const Eigen::Ref<const Forces>& forces, Scalar height, Scalar velocity,
                            const PlannerSettings& settings, PlanResult& out,
                            const PlanOptions& opt = PlanOptions{}) noexcept;

  /// The halfspaces `A F <= b` of every sample of the stride at touchdown k (thesis 5.2.2,
  /// 5.2.3): sample j at x_{k+j}, at (h, v), with this planner's settings (torque limits, supply
  /// limit, load limit) and the table's friction: kConstraintRows rows per sample, the load row
  /// included whether a load limit is set or not (`b = +inf` without one, constraints.hpp).
  /// The numbers are the ones plan() tests: the same table rows, height blend and v^2 terms, so
  /// a force sequence meets every row exactly when plan() finds touchdown k feasible for it (up
  /// to rounding and the non-strict contact row). Does not touch the workspace (const).
  /// \param[in] k touchdown index, 0 <= k and k + n_samples <= p
  /// \param[in] n_samples stride samples s, >= 1
  /// \param[in] height shoulder height h [m], on or between the table's rows
  /// \param[in] velocity forward speed v [m/s], in [v_min, v_max], > 0, dx / v finite
  /// \param[out] out rows of samples 0..s-1 (see ConstraintRows); its capacity must be >= s
  /// \return Ok or, checked in this order: ErrorNoTable, ErrorEmptyProfile,
  ///         ErrorTouchdownOutOfRange, ErrorRowsCapacity, ErrorHeightOutOfRange,
  ///         ErrorVelocityOutOfRange, ErrorInvalidArgument (bad torque limits). On error
  ///         `out.n_samples == 0` and `out.touchdown == -1`.
  [[nodiscard]] Status constraints(int k, int n_samples, Scalar height, Scalar velocity,
                                   ConstraintRows& out) const noexcept;

  /// Same with `settings` (a settings() of this planner kept from earlier) instead of the
  /// settings in use: the rows that go with a plan made under them. Returns as above, and
  /// ErrorTableNoJointRates (just before ErrorInvalidArgument) for settings with a supply limit
  /// on a table without joint rates.
  [[nodiscard]] Status constraints(int k, int n_samples, Scalar height, Scalar velocity,
                                   const PlannerSettings& settings,
                                   ConstraintRows& out) const noexcept;

 private:
  [[nodiscard]] Status plan_strided(const Scalar* forces, Eigen::Index s, Eigen::Index stride,
                                    Scalar height, Scalar velocity, const PlannerSettings& st,
                                    PlanResult& out, const PlanOptions& opt) noexcept;
  void build_maps(const HeightBlend& hb, Scalar v2, int p) noexcept;
  void build_supply(const HeightBlend& hb, Scalar v, int p, const PlannerSettings& st) noexcept;
  // The supply rows `st` needs exist (no supply limit, or a table with joint rates).
  [[nodiscard]] bool supply_usable(const PlannerSettings& st) const noexcept;
  // Empties a moved-from planner: no table, no capacity, no workspace.
  void release() noexcept;

  TableView table_;        // the table (its planner layout in layout_ if it had none)
  AlignedScalars layout_;  // planner layout built here for a view that had none
  Capacity capacity_;
  PlannerSettings settings_;   // torque, supply and load limits in use
  std::size_t stride_ = 0;     // doubles per workspace array (padded for 4-wide loads)
  std::size_t fstride_ = 0;    // doubles per force array (padded)
  AlignedScalars work_;        // SoA: a00 a01 a10 a11 c0 c1 zx zy ux uy (positions), fx fy
  const Scalar* map_[8] = {};  // this call's a00 a01 a10 a11 c0 c1 zx zy (table or work_)
  AlignedScalars band_;        // band search state, kBandDoublesPerBlock per 4 touchdowns
  std::vector<int> live_;      // band search: blocks with a live touchdown
  bool use_avx2_ = false;      // AVX2 kernel (CPU has it and the build includes it)
  AlignedScalars bounds_;      // this call's torque intervals ts_lo ts_hi tk_lo tk_hi (positions);
                               // sized only for a table with joint rates
};

}  // namespace strideplan
