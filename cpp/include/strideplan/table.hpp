/// @file table.hpp
/// The SDFE coefficient sets of a leg over its stride workspace (thesis 5.2.2), read from the
/// `.sptable` format (tables/README.md) and answering any state exactly in speed: TableView reads
/// a validated table where it lies, EnvelopeTable is a TableView over storage it owns.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "strideplan/envelope.hpp"
#include "strideplan/status.hpp"
#include "strideplan/types.hpp"

namespace strideplan {

namespace detail {
struct TableAccess;  // table_io.cpp fills views and tables through this
struct TableRows;    // the planner reads a view's planner layout through this
}  // namespace detail

/// Doubles of the planner layout (the per-row arrays a Planner reads each call, derived from the
/// cells at load time) of a table of `n_heights` rows by `n_positions` positions in format
/// version `format_version` (1 or 2): what attach_planner_layout needs, e.g. to size a static
/// buffer from a table's header. 16 arrays per row (18 with version 2's joint rates), each of
/// `n_positions` rounded up to 4, plus 4 doubles.
[[nodiscard]] constexpr std::size_t planner_layout_doubles(std::size_t n_heights,
                                                           std::size_t n_positions,
                                                           int format_version) noexcept {
  return n_heights * (format_version == 2 ? 18U : 16U) * ((n_positions + 3U) / 4U * 4U + 4U);
}

/// Aligned contiguous storage of doubles (16-byte alignment for Eigen/SIMD loads).
using AlignedScalars = std::vector<Scalar, Eigen::aligned_allocator<Scalar>>;

/// Row of a height lookup: use row `row` alone (`w == 0`) or blend `(1-w) row + w (row+1)`.
struct HeightBlend {
  int row = 0;     ///< lower row index
  Scalar w = 0.0;  ///< weight of row `row + 1`, in [0, 1); exactly 0 when on a row
};

/// Alignment a table buffer needs to be used in place (TableView): the f64 fields of the format
/// start at multiples of 8 bytes from the buffer's start (tables/README.md, "Layout").
inline constexpr std::size_t kTableAlignment = 8;

/// A validated table read where it lies: a grid of `H` shoulder heights by `P` shoulder
/// positions `x_i = x0 + i dx`; per cell 32 coefficients from which `F_za`, `F_zf` follow
/// exactly for any shoulder velocity and acceleration, plus `T` and `Tinv` (thesis eq. 5.1, 5.2).
///
/// Non-owning and trivially copyable: the heights, valid flags, coefficients and leg description
/// are read in the memory it was made over (a loaded EnvelopeTable's storage, or caller-owned
/// const bytes: flash, a memory-mapped file, a static array; see `view_table`), which must
/// outlive the view and every Planner over it, unchanged. Also carries, when it has one, the
/// planner layout the Planner reads per call: an EnvelopeTable always has it;
/// a view over bytes has it once `attach_planner_layout` gave it memory, else the Planner builds
/// it into its own workspace at construction. A default-constructed view is empty.
///
/// Threads: a validated view is only read (by planners, envelope(), the accessors), so one view
/// and its attached layout may be shared by any number of threads and planners without locks.
class TableView {
 public:
  TableView() = default;

  /// True once a table has been validated (loaded or viewed) successfully.
  [[nodiscard]] bool loaded() const noexcept { return n_positions_ >= 2 && n_heights_ >= 1; }
  /// Number of height rows `H`.
  [[nodiscard]] int n_heights() const noexcept { return n_heights_; }
  /// Number of positions `P` per row.
  [[nodiscard]] int n_positions() const noexcept { return n_positions_; }
  /// First shoulder position x_0 [m] (shoulder relative to the foot; < 0 behind it).
  [[nodiscard]] Scalar x0() const noexcept { return x0_; }
  /// Position spacing dx [m].
  [[nodiscard]] Scalar dx() const noexcept { return dx_; }
  /// Shoulder position x_i = x0 + i dx [m], rounded after the product (table.cpp: not inline, so
  /// a caller's -ffp-contract cannot fuse it and every caller gets the planner's bits).
  [[nodiscard]] Scalar x(int i) const noexcept;
  /// Lowest forward speed the table answers [m/s].
  [[nodiscard]] Scalar v_min() const noexcept { return v_min_; }
  /// Highest forward speed the table answers [m/s].
  [[nodiscard]] Scalar v_max() const noexcept { return v_max_; }
  /// Shoulder actuator torque limit [N m].
  [[nodiscard]] Scalar ts_max() const noexcept { return ts_max_; }
  /// Knee actuator torque limit [N m].
  [[nodiscard]] Scalar tk_max() const noexcept { return tk_max_; }
  /// The table's torque limits [N m].
  [[nodiscard]] TorqueLimits limits() const noexcept { return {ts_max_, tk_max_}; }
  /// Foot friction coefficient [-].
  [[nodiscard]] Scalar mu() const noexcept { return mu_; }
  /// Gravitational acceleration used offline [m/s^2].
  [[nodiscard]] Scalar gravity() const noexcept { return gravity_; }
  /// Shoulder height of row r [m].
  [[nodiscard]] Scalar height(int r) const noexcept {
    return heights_[static_cast<std::size_t>(r)];
  }
  /// All row heights [m], `n_heights()` values, strictly increasing.
  [[nodiscard]] const Scalar* heights() const noexcept { return heights_; }
  /// True when cell (r, i) is a reachable state.
  [[nodiscard]] bool valid(int r, int i) const noexcept { return valid_[index(r, i)] != 0; }
  /// Valid flags of row r (`n_positions()` bytes, 0 or 1).
  [[nodiscard]] const std::uint8_t* valid_row(int r) const noexcept { return valid_ + index(r, 0); }
  /// The coefficients of cell (r, i) in the file's cell layout (tables/README.md): 32 in
  /// version 1, 34 in version 2 (`n_coeffs()`).
  [[nodiscard]] const Scalar* cell(int r, int i) const noexcept {
    return coeffs_ + index(r, i) * static_cast<std::size_t>(n_coeffs_);
  }
  /// Format version of the table's bytes (1 or 2).
  [[nodiscard]] int format_version() const noexcept { return n_coeffs_ == kCellCoeffsV2 ? 2 : 1; }
  /// Coefficients per cell `NC` (32 in version 1, 34 in version 2).
  [[nodiscard]] int n_coeffs() const noexcept { return n_coeffs_; }
  /// True when the cells carry the joint rates per unit speed (version 2) a supply limit needs.
  [[nodiscard]] bool has_joint_rates() const noexcept { return n_coeffs_ == kCellCoeffsV2; }
  /// All coefficients, H*P*NC doubles, cell (r, i) at offset NC*(r*P + i).
  [[nodiscard]] const Scalar* coeffs() const noexcept { return coeffs_; }
  /// True when the planner layout is attached (planner_layout_size() doubles).
  [[nodiscard]] bool has_planner_layout() const noexcept { return rows_ != nullptr; }
  /// Doubles of the planner layout (planner_layout_doubles of this table); 0 when empty.
  [[nodiscard]] std::size_t planner_layout_size() const noexcept {
    return static_cast<std::size_t>(n_heights_) * static_cast<std::size_t>(n_arrays()) *
           row_stride_;
  }
  /// UTF-8 JSON description of the leg (`leg_json_size()` bytes, not NUL-terminated).
  [[nodiscard]] const char* leg_json_data() const noexcept { return leg_json_; }
  /// Bytes of the leg description.
  [[nodiscard]] std::size_t leg_json_size() const noexcept { return leg_json_size_; }
  /// SHA-256 of the leg description as stored in the table (32 bytes).
  [[nodiscard]] const std::uint8_t* leg_sha256_data() const noexcept { return sha_; }
  /// The table's bytes as validated (`file_size` bytes: the header's own size).
  [[nodiscard]] const std::uint8_t* bytes() const noexcept { return bytes_; }
  /// The header's `file_size` [bytes]; a view may sit in a larger region.
  [[nodiscard]] std::size_t file_size() const noexcept { return file_size_; }

  /// Row(s) to use for shoulder height `h` [m] (tables/README.md, "Heights between rows").
  /// \param[in] h shoulder height [m]
  /// \param[out] out lower row and blend weight
  /// \return Ok, ErrorNoTable, or ErrorHeightOutOfRange (not finite or outside the rows by more
  ///         than kHeightTolerance)
  [[nodiscard]] Status locate_height(Scalar h, HeightBlend& out) const noexcept {
    if (!loaded()) return Status::ErrorNoTable;
    // One rule, in this order (tables/README.md, "Heights between rows"; Table.row_blend in
    // Python computes the same): the first row with |h - h_r| <= kHeightTolerance alone, else
    // the blend of the rows strictly around h, else out of range. Range and row are decided by
    // the same subtraction, so no height passes one test and fails the other.
    if (!std::isfinite(h)) return Status::ErrorHeightOutOfRange;
    const int last = n_heights_ - 1;
    for (int r = 0; r <= last; ++r) {
      if (std::abs(h - heights_[static_cast<std::size_t>(r)]) <= kHeightTolerance) {
        out = HeightBlend{r, 0.0};
        return Status::Ok;
      }
    }
    for (int r = 0; r < last; ++r) {
      const Scalar lo = heights_[static_cast<std::size_t>(r)];
      const Scalar hi = heights_[static_cast<std::size_t>(r) + 1];
      if (h > lo && h < hi) {
        out = HeightBlend{r, (h - lo) / (hi - lo)};
        return Status::Ok;
      }
    }
    return Status::ErrorHeightOutOfRange;  // below the first row or above the last
  }

  /// The SDFE of one general shoulder state at position index i (thesis 5.2.2): exact for any
  /// velocity/acceleration, heights between rows blended linearly (tables/README.md).
  /// \param[in] height shoulder height [m]
  /// \param[in] i position index into x_i, 0 <= i < P
  /// \param[in] vx, vy shoulder velocity [m/s]
  /// \param[in] ax, ay shoulder acceleration [m/s^2]
  /// \param[out] out the envelope; `out.valid == false` (all points zero, never NaN) when the
  ///             state is outside the leg's workspace
  /// \return Ok, ErrorNoTable, ErrorHeightOutOfRange, or ErrorInvalidArgument (i out of range,
  ///         non-finite velocity/acceleration, or one so large that a point of the envelope
  ///         overflows: `out` is then empty, never a point of NaN or inf)
  [[nodiscard]] Status envelope(Scalar height, int i, Scalar vx, Scalar vy, Scalar ax, Scalar ay,
                                Envelope& out) const noexcept;

 private:
  friend struct detail::TableAccess;
  friend struct detail::TableRows;

  // Arrays per row of the planner layout: 16 (version 1), 18 with the joint rates (version 2).
  [[nodiscard]] int n_arrays() const noexcept { return has_joint_rates() ? 18 : 16; }
  [[nodiscard]] std::size_t index(int r, int i) const noexcept {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(n_positions_) +
           static_cast<std::size_t>(i);
  }

  int n_heights_ = 0;
  int n_positions_ = 0;
  int n_coeffs_ = kCellCoeffs;
  Scalar x0_ = 0.0;
  Scalar dx_ = 0.0;
  Scalar v_min_ = 0.0;
  Scalar v_max_ = 0.0;
  Scalar ts_max_ = 0.0;
  Scalar tk_max_ = 0.0;
  Scalar mu_ = 0.0;
  Scalar gravity_ = 0.0;
  std::size_t row_stride_ = 0;
  const Scalar* heights_ = nullptr;
  const std::uint8_t* valid_ = nullptr;
  const Scalar* coeffs_ = nullptr;
  const Scalar* rows_ = nullptr;  // planner layout: planner_layout_size() doubles, or none
  const char* leg_json_ = nullptr;
  std::size_t leg_json_size_ = 0;
  const std::uint8_t* sha_ = nullptr;
  const std::uint8_t* bytes_ = nullptr;
  std::size_t file_size_ = 0;
};

/// The loaded table: a TableView over storage it owns (an 8-byte aligned copy of the file's
/// `file_size` bytes, the planner layout, and the leg description as a string).
///
/// Read-only after loading: one table may be shared by many planners on many threads. Built
/// only by `load_table` / `load_table_from_memory` (table_io.hpp); a default-constructed table is
/// empty (`loaded() == false`). Copies own their storage; a moved-from table is empty.
class EnvelopeTable : public TableView {
 public:
  EnvelopeTable() = default;
  EnvelopeTable(const EnvelopeTable& other);
  EnvelopeTable(EnvelopeTable&& other) noexcept;
  EnvelopeTable& operator=(const EnvelopeTable& other);
  EnvelopeTable& operator=(EnvelopeTable&& other) noexcept;
  ~EnvelopeTable() = default;

  /// The table as a view (what a Planner reads); valid while this table lives, unchanged.
  [[nodiscard]] const TableView& view() const noexcept { return *this; }
  /// UTF-8 JSON description of the leg the table was built for.
  [[nodiscard]] const std::string& leg_json() const noexcept { return leg_json_str_; }
  /// SHA-256 of leg_json() as stored in the file.
  [[nodiscard]] const std::array<std::uint8_t, 32>& leg_sha256() const noexcept { return sha_arr_; }

 private:
  friend struct detail::TableAccess;

  AlignedScalars storage_;  // the file's bytes, f64 fields in host order (8-byte aligned)
  AlignedScalars layout_;   // planner layout: planner_layout_size() doubles
  std::string leg_json_str_;
  std::array<std::uint8_t, 32> sha_arr_{};
};

}  // namespace strideplan
