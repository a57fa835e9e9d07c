/// @file planner_kernels_avx2.cpp
/// The planner kernels compiled with AVX2 (CMake adds -mavx2 to this file on x86-64 GCC/Clang
/// and defines STRIDEPLAN_AVX2_KERNEL); chosen at run time when the CPU has AVX2. Elsewhere
/// the entry points forward to the baseline kernels and available() is false.
#include "planner_kernels.hpp"

#if defined(STRIDEPLAN_AVX2_KERNEL) && defined(__AVX2__)
#define STRIDEPLAN_KERNEL_NS kernel_avx2
#include "planner_kernels.inl"

namespace strideplan::detail::kernel_avx2 {
bool available() noexcept { return __builtin_cpu_supports("avx2") != 0; }
}  // namespace strideplan::detail::kernel_avx2

#else

namespace strideplan::detail::kernel_avx2 {
bool available() noexcept { return false; }
ScanResult scan(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
                std::uint8_t* R, int first, bool write_r) noexcept {
  return kernel_base::scan(m, p, s, fx, fy, L, R, first, write_r);
}
void fill_rows(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
               std::uint8_t* R) noexcept {
  kernel_base::fill_rows(m, p, s, fx, fy, L, R);
}
}  // namespace strideplan::detail::kernel_avx2

#endif
