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
void stride_maps(const Scalar* lo, const Scalar* hi, std::size_t stride, Scalar wa, Scalar wb,
                 Scalar v2, Scalar* out, std::size_t out_stride, int p) noexcept {
  kernel_base::stride_maps(lo, hi, stride, wa, wb, v2, out, out_stride, p);
}
bool load_forces(const Scalar* forces, int s, std::ptrdiff_t stride, Scalar* fx, Scalar* fy,
                 int* peak) noexcept {
  return kernel_base::load_forces(forces, s, stride, fx, fy, peak);
}
Scalar finish(const Map& m, int best, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
              Scalar* scratch, Scalar* torques, Scalar* margins, Constraint* binding) noexcept {
  return kernel_base::finish(m, best, s, fx, fy, L, scratch, torques, margins, binding);
}
void torque_boxes(const Scalar* lo, const Scalar* hi, std::size_t stride, Scalar wa, Scalar wb,
                  Scalar v, const DriveBounds& shoulder, const DriveBounds& knee, Scalar ts_max,
                  Scalar tk_max, Scalar* out, std::size_t out_stride, int p) noexcept {
  kernel_base::torque_boxes(lo, hi, stride, wa, wb, v, shoulder, knee, ts_max, tk_max, out,
                            out_stride, p);
}
void leg_axes(Scalar x0, Scalar dx, Scalar h, Scalar* ux, Scalar* uy, int p) noexcept {
  kernel_base::leg_axes(x0, dx, h, ux, uy, p);
}
}  // namespace strideplan::detail::kernel_avx2

#endif
