/// @file planner_kernels.hpp
/// The planner's inner loops (not API): the point-in-SDFE tests along diagonals and rows of the
/// capability matrix (thesis 5.2.3), compiled once for baseline x86-64/any ISA (kernel_base) and,
/// on x86-64 with GCC/Clang, once more with AVX2 (kernel_avx2), chosen at run time by the CPU.
/// Both compile the same source (planner_kernels.inl) with IEEE lane arithmetic and no FMA
/// contraction (ISO C++ mode), so they decide every entry identically (tests/cpp/test_kernels).
#pragma once

#include <cstdint>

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

struct Limits {
  Scalar tsm, tkm, mu, its2, itk2;
};

struct ScanResult {
  int best = -1;
  std::int64_t tests = 0;
};

/// Signature shared by the kernels: the diagonal search (R in diagonal layout when `write_r`).
#define STRIDEPLAN_KERNEL_DECLS                                                                \
  ScanResult scan(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy,              \
                  const Limits& L, std::uint8_t* R, int first, bool write_r) noexcept;          \
  void fill_rows(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy,               \
                 const Limits& L, std::uint8_t* R) noexcept;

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
