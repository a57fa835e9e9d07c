/// @file planner_kernels_avx2.cpp
/// The planner kernels compiled with AVX2 (CMake adds -mavx2 to this file on x86-64 GCC/Clang
/// and defines STRIDEPLAN_AVX2_KERNEL); chosen at run time when the CPU has AVX2. Elsewhere
/// the entry points forward to the baseline kernels and available() is false.
#include "planner_kernels.hpp"

#if defined(STRIDEPLAN_AVX2_KERNEL) && defined(__AVX2__)
#define STRIDEPLAN_KERNEL_NS kernel_avx2
#include "planner_kernels.inl"

namespace strideplan::detail::kernel_avx2 {
bool available() noexcept { return __builtin_cpu_supports("avx2"); }
}  // namespace strideplan::detail::kernel_avx2

#else

namespace strideplan::detail::kernel_avx2 {
bool available() noexcept { return false; }
ScanResult scan(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
                std::int32_t* passed, int peak, Scalar* band, int* live) noexcept {
  return kernel_base::scan(m, p, s, fx, fy, L, passed, peak, band, live);
}
void fill_rows(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
               std::uint8_t* R) noexcept {
  kernel_base::fill_rows(m, p, s, fx, fy, L, R);
}
void affine_v2x4(Scalar* o0, Scalar* o1, Scalar* o2, Scalar* o3, const Scalar* a0, const Scalar* a1,
                 const Scalar* a2, const Scalar* a3, const Scalar* b0, const Scalar* b1,
                 const Scalar* b2, const Scalar* b3, Scalar v2, int p) noexcept {
  kernel_base::affine_v2x4(o0, o1, o2, o3, a0, a1, a2, a3, b0, b1, b2, b3, v2, p);
}
void blend(Scalar* out, const Scalar* a, const Scalar* b, Scalar wa, Scalar wb, int p) noexcept {
  kernel_base::blend(out, a, b, wa, wb, p);
}
void blend_v2(Scalar* out, const Scalar* a, const Scalar* b, const Scalar* axx, const Scalar* bxx,
              Scalar wa, Scalar wb, Scalar v2, int p) noexcept {
  kernel_base::blend_v2(out, a, b, axx, bxx, wa, wb, v2, p);
}
void offsets(Scalar* c0, Scalar* c1, const Scalar* a00, const Scalar* a01, const Scalar* a10,
             const Scalar* a11, const Scalar* fax, const Scalar* fay, int p) noexcept {
  kernel_base::offsets(c0, c1, a00, a01, a10, a11, fax, fay, p);
}
bool load_forces(const Scalar* forces, int s, std::ptrdiff_t stride, Scalar* fx, Scalar* fy,
                 int* peak) noexcept {
  return kernel_base::load_forces(forces, s, stride, fx, fy, peak);
}
Scalar finish(const Map& m, int best, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
              Scalar* scratch, Scalar* torques, Scalar* margins, Constraint* binding) noexcept {
  return kernel_base::finish(m, best, s, fx, fy, L, scratch, torques, margins, binding);
}
void supply_intervals(Scalar* lo, Scalar* hi, const Scalar* g, Scalar v, const DriveBounds& d,
                      Scalar tau_max, int p) noexcept {
  kernel_base::supply_intervals(lo, hi, g, v, d, tau_max, p);
}
}  // namespace strideplan::detail::kernel_avx2

#endif
