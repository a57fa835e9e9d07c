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

#include "strideplan/supply.hpp"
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
// structural load limit on the vertical foot force d_y (+inf: none).
struct Limits {
  Scalar tsm, tkm, mu, its2, itk2;
  const Scalar* ts_lo = nullptr;
  const Scalar* ts_hi = nullptr;
  const Scalar* tk_lo = nullptr;
  const Scalar* tk_hi = nullptr;
  Scalar dy_max = std::numeric_limits<Scalar>::infinity();
};

struct ScanResult {
  int best = -1;
  std::int64_t tests = 0;
};

/// Workspace of the band search: doubles per block of four touchdowns (alive mask, samples
/// passed, summed term), and one int per block (the live list).
inline constexpr int kBandDoublesPerBlock = 12;

/// Signature shared by the kernels. The map helpers: o_n = a_n + v2 b_n (four coefficients at
/// speed v),
/// out = wa a + wb b and (wa a + wb b) + v2 (wa axx + wb bxx) (between two height rows),
/// c = -(A fa) (torque offsets). `finish`: the torques (s, 2) row-major, margins (s) and binding
/// constraints (s) of touchdown `best`, its summed effort returned; `scratch` holds 4
/// arrays of (s rounded up to 4) + 4 doubles.
/// `supply_intervals`: the torque interval [lo, hi] of one actuator at each position, joint rate
/// qd = g v (g the rates per unit speed of a row, or blended), detail::drive_interval's
/// expressions four positions at a time.
/// `load_forces`: forces (s rows `stride` apart) into fx, fy (padded with 4 zeros); false if one
/// is not finite, else `peak` = the first sample of largest |F|.
/// The band search of the diagonals: the samples are tested `peak` first, then the others in
/// order; `band` and `live` are the workspace for ceil((p - s + 1) / 4) blocks; when `passed`
/// is not null it gets, per touchdown, the samples passed in that order (CapabilityLayout::Band).
#define STRIDEPLAN_KERNEL_DECLS                                                                    \
  ScanResult scan(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L, \
                  std::int32_t* passed, int peak, Scalar* band, int* live) noexcept;               \
  void fill_rows(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,  \
                 std::uint8_t* R) noexcept;                                                        \
  void affine_v2x4(Scalar* o0, Scalar* o1, Scalar* o2, Scalar* o3, const Scalar* a0,               \
                   const Scalar* a1, const Scalar* a2, const Scalar* a3, const Scalar* b0,         \
                   const Scalar* b1, const Scalar* b2, const Scalar* b3, Scalar v2,                \
                   int p) noexcept;                                                                \
  void blend(Scalar* out, const Scalar* a, const Scalar* b, Scalar wa, Scalar wb, int p) noexcept; \
  void blend_v2(Scalar* out, const Scalar* a, const Scalar* b, const Scalar* axx,                  \
                const Scalar* bxx, Scalar wa, Scalar wb, Scalar v2, int p) noexcept;               \
  void offsets(Scalar* c0, Scalar* c1, const Scalar* a00, const Scalar* a01, const Scalar* a10,    \
               const Scalar* a11, const Scalar* fax, const Scalar* fay, int p) noexcept;           \
  bool load_forces(const Scalar* forces, int s, std::ptrdiff_t stride, Scalar* fx, Scalar* fy,     \
                   int* peak) noexcept;                                                            \
  Scalar finish(const Map& m, int best, int s, const Scalar* fx, const Scalar* fy,                 \
                const Limits& L, Scalar* scratch, Scalar* torques, Scalar* margins,                \
                Constraint* binding) noexcept;                                                     \
  void supply_intervals(Scalar* lo, Scalar* hi, const Scalar* g, Scalar v, const DriveBounds& d,   \
                        Scalar tau_max, int p) noexcept;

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
