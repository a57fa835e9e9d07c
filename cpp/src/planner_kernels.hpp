/// @file planner_kernels.hpp
/// The planner's inner loops (not API): the point-in-SDFE tests along diagonals and rows of the
/// capability matrix (thesis 5.2.3), compiled once for baseline x86-64/any ISA (kernel_base) and,
/// on x86-64 with GCC/Clang, once more with AVX2 (kernel_avx2), chosen at run time by the CPU.
/// Both compile the same source (planner_kernels.inl) with IEEE lane arithmetic and no FMA
/// contraction (ISO C++ mode), so they decide every entry identically (tests/cpp/test_kernels).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "detail/drive.hpp"
#include "strideplan/types.hpp"

namespace strideplan::detail {

// The affine maps of one call, per position i: tau = A_i F + c_i, foot force d = F - z_i.
struct Map {
  const Scalar* a00;
  const Scalar* a01;
  const Scalar* a10;
  const Scalar* a11;
  const Scalar* c0;
  const Scalar* c1;
  const Scalar* zx;
  const Scalar* zy;
};

// Torque limits, friction and effort weights; with a supply limit (supply.hpp) also this call's
// torque interval per position (null without one: the symmetric box |tau| <= tsm, tkm); the
// structural load limit on the foot force along the leg, ux d_x + uy d_y <= load_max (+inf:
// none), with the unit vector along the leg per position (ux, uy: finite, |u| <= 1 at every
// position and padding lane, whatever the limit; without a limit any such values decide alike).
struct Limits {
  Scalar tsm, tkm, mu, its2, itk2;
  const Scalar* ts_lo = nullptr;
  const Scalar* ts_hi = nullptr;
  const Scalar* tk_lo = nullptr;
  const Scalar* tk_hi = nullptr;
  Scalar load_max = std::numeric_limits<Scalar>::infinity();
  const Scalar* ux = nullptr;
  const Scalar* uy = nullptr;
};

struct ScanResult {
  int best = -1;
  std::int64_t tests = 0;
};

/// Workspace of the band search: doubles per block of four touchdowns (alive mask, samples
/// passed, summed term), and one int per block (the live list).
inline constexpr int kBandDoublesPerBlock = 12;

/// Signature shared by the kernels. `stride_maps`: the maps of this call (detail/stride_map.hpp)
/// at positions 0..p-1, four at a time with vector registers (one without), into the arrays
/// a00 a01 a10 a11 c0 c1 zx zy at `out` + k `out_stride` (padded to a multiple of 4); `lo` is row
/// r's planner layout (array a at lo + a stride), `hi` row r + 1's, or null on a row, where only
/// c0 c1 zx zy are written (A is the table's own arrays). `torque_boxes`: the torque intervals
/// under the supply limit at each position (same rows), into ts_lo ts_hi tk_lo tk_hi at `out` +
/// k `out_stride`. `leg_axes`: the unit vector along the leg (leg_axis) at x_i = x0 + i dx and
/// height h, i = 0..p-1 (rounded up to the lanes: the arrays are padded), into ux, uy.
/// `load_forces`: forces (s rows
/// `stride` apart) into fx, fy (padded with 4 zeros); false if one is not finite, else `peak` = the
/// first sample of largest |F|. The band search of the diagonals: the samples are tested `peak`
/// first, then the others in order; `band` and `live` are the workspace for ceil((p - s + 1) / 4)
/// blocks; when `passed` is not null it gets, per touchdown, the samples passed in that order
/// (CapabilityLayout::Band).
#define STRIDEPLAN_KERNEL_DECLS                                                                    \
  ScanResult scan(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L, \
                  std::int32_t* passed, int peak, Scalar* band, int* live) noexcept;               \
  void fill_rows(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,  \
                 std::uint8_t* R) noexcept;                                                        \
  void stride_maps(const Scalar* lo, const Scalar* hi, std::size_t stride, Scalar wa, Scalar wb,   \
                   Scalar v2, Scalar* out, std::size_t out_stride, int p) noexcept;                \
  bool load_forces(const Scalar* forces, int s, std::ptrdiff_t stride, Scalar* fx, Scalar* fy,     \
                   int* peak) noexcept;                                                            \
  Scalar finish(const Map& m, int best, int s, const Scalar* fx, const Scalar* fy,                 \
                const Limits& L, Scalar* scratch, Scalar* torques, Scalar* margins,                \
                Constraint* binding) noexcept;                                                     \
  void torque_boxes(const Scalar* lo, const Scalar* hi, std::size_t stride, Scalar wa, Scalar wb,  \
                    Scalar v, const DriveBounds& shoulder, const DriveBounds& knee, Scalar ts_max, \
                    Scalar tk_max, Scalar* out, std::size_t out_stride, int p) noexcept;           \
  void leg_axes(Scalar x0, Scalar dx, Scalar h, Scalar* ux, Scalar* uy, int p) noexcept;

namespace kernel_base {
STRIDEPLAN_KERNEL_DECLS
}  // namespace kernel_base

namespace kernel_avx2 {
STRIDEPLAN_KERNEL_DECLS
/// True when this build has the AVX2 kernel and the CPU runs it.
bool available() noexcept;
}  // namespace kernel_avx2

#undef STRIDEPLAN_KERNEL_DECLS

}  // namespace strideplan::detail
