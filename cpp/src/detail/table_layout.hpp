/// @file detail/table_layout.hpp
/// Inside a table (not API): the names of a cell's coefficients (tables/README.md, "One cell"),
/// the per-row arrays of the planner layout derived from them at load time, and the planner's
/// read of those arrays (TableRows, TableView's friend).
#pragma once

#include <cstddef>

#include "strideplan/table.hpp"
#include "strideplan/types.hpp"

namespace strideplan::detail {

/// The position `x_i = x0 + i dx` [m], TableView::x's one formula, inline for the core's own
/// loops (its sources compile with -ffp-contract=off: the product rounded before the sum).
[[nodiscard]] inline Scalar position_x(const TableView& t, int i) noexcept {
  return t.x0() + static_cast<Scalar>(i) * t.dx();
}

/// Index of a coefficient inside a cell (tables/README.md, "One cell").
enum CellCoeff : int {
  kTinv00 = 0,
  kTinv01 = 1,
  kTinv10 = 2,
  kTinv11 = 3,
  kFzaP0x = 4,
  kFzaP0y = 5,
  kFzaPxxX = 6,
  kFzaPxxY = 7,
  kFzfP0x = 8,
  kFzfP0y = 9,
  kFzfPxxX = 10,
  kFzfPxxY = 11,
  kT00 = 12,
  kT01 = 13,
  kT10 = 14,
  kT11 = 15,
  kFzaPxyX = 16,
  kFzaPxyY = 17,
  kFzaPyyX = 18,
  kFzaPyyY = 19,
  kFzaPaxX = 20,
  kFzaPaxY = 21,
  kFzaPayX = 22,
  kFzaPayY = 23,
  kFzfPxyX = 24,
  kFzfPxyY = 25,
  kFzfPyyX = 26,
  kFzfPyyY = 27,
  kFzfPaxX = 28,
  kFzfPaxY = 29,
  kFzfPayX = 30,
  kFzfPayY = 31,
};

/// Per-row arrays of the planner layout, derived at load time from the stride-primitive
/// coefficients (first 12 of a cell). With them the per-call map for an on-row height is four
/// multiply-adds per position: c = C + v^2 Cxx, z = Z + v^2 Zxx (tables/README.md: P0 + P_xx v^2).
/// An unreachable cell has all zeros except Zy = +inf, so that its contact test
/// d_y = F_y - inf > 0 fails without a branch; blends keep the +inf (both weights are > 0).
enum RowArray : int {
  kRowT00 = 0,
  kRowT01,
  kRowT10,
  kRowT11,  ///< Tinv
  kRowC0,
  kRowC1,  ///< -Tinv F_za,P0
  kRowC0xx,
  kRowC1xx,  ///< -Tinv F_za,Pxx
  kRowZx,
  kRowZy,  ///< F_zf,P0 (Zy = +inf if unreachable)
  kRowZxxx,
  kRowZyxx,  ///< F_zf,Pxx
  kRowFax,
  kRowFay,
  kRowFaxx,
  kRowFayxx,  ///< F_za,P0 and F_za,Pxx (for height blends)
  kRowArrays  ///< arrays per row of a version-1 table's layout
};
/// The arrays a version-2 table adds after those of RowArray: the actuated joint rates per unit
/// forward speed (shoulder, knee) [rad/m], for the supply limit.
enum RowArrayV2 : int {
  kRowRateS = kRowArrays,
  kRowRateK,
  kRowArraysV2  ///< arrays per row of a version-2 table's layout
};

static_assert(planner_layout_doubles(1, 1, 1) == kRowArrays * 8U &&
                  planner_layout_doubles(1, 1, 2) == kRowArraysV2 * 8U,
              "planner_layout_doubles (table.hpp) counts the arrays of RowArray and RowArrayV2");

/// The planner layout of a view (has_planner_layout() must hold).
struct TableRows {
  /// Array `a` (RowArray, RowArrayV2) of row `r`: stride(t) contiguous doubles, positions 0..P-1
  /// then zero padding, so that 4-wide loads starting at any position stay inside it.
  [[nodiscard]] static const Scalar* array(const TableView& t, int r, int a) noexcept {
    return t.rows_ + (static_cast<std::size_t>(r) * static_cast<std::size_t>(t.n_arrays()) +
                      static_cast<std::size_t>(a)) *
                         t.row_stride_;
  }
  /// Doubles per array: P rounded up to 4, plus 4.
  [[nodiscard]] static std::size_t stride(const TableView& t) noexcept { return t.row_stride_; }
};

}  // namespace strideplan::detail
