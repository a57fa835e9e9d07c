/// @file proto_plan.cpp
/// Prototype of a faster Planner::plan (issue 4), for the core engineer to adopt or not: the
/// library's algorithm with its results unchanged (same touchdown, effort, torques, margins,
/// binding, n_tests and capability entries, bit for bit) but
///   1. the diagonal search run over 4 (AVX2) or 8 (AVX-512) touchdowns at once: for sample j
///      the positions k + j of consecutive touchdowns k are contiguous in the SoA maps, so one
///      vector load per map serves 4/8 diagonals; a bit mask per block of touchdowns keeps the
///      early exit (dead blocks are dropped from a live list, the search stops when none is
///      left);
///   2. the capability matrix written once at the end from each touchdown's first failing
///      sample (the entries the scalar early-exit search writes), not one byte per test;
///   3. the per-call maps and the output stage (torques, margins, binding) vectorised;
///   4. an option to build the maps lazily, only up to the last position a live diagonal needs.
/// Each ISA variant is compiled with __attribute__((target(...))) so that the library could
/// ship it with runtime dispatch (target_clones / __builtin_cpu_supports) without -march=native.
///
/// Usage: strideplan_proto_plan --cases build/bench/cases.txt [--iters N] [--json PATH]
///        strideplan_proto_plan --cases FILE --count-calls N --variant NAME [--case NAME]
/// Exit status 2 if a variant's results differ from the library planner's.
#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <strideplan/strideplan.hpp>

#define PROTO_NOINLINE __attribute__((noinline))

namespace sp = strideplan;

namespace {

template <class T>
inline void do_not_optimize(const T& v) {
  asm volatile("" : : "r,m"(v) : "memory");
}

enum Slot : int { kA00 = 0, kA01, kA10, kA11, kC0, kC1, kZx, kZy, kSlots };
constexpr double kInf = std::numeric_limits<double>::infinity();

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

// ----------------------------------------------------------------------------- the prototype
class ProtoPlanner {
 public:
  enum class Isa { Avx2, Avx512 };

  ProtoPlanner(const sp::EnvelopeTable& t, sp::Capacity cap, Isa isa, bool lazy)
      : t_(&t), cap_(cap), isa_(isa), lazy_(lazy), limits_(t.limits()) {
    // Each map holds P positions plus one vector of padding (positions >= P fail: zy = inf).
    stride_ = round_up(static_cast<std::size_t>(cap.positions) + 8U, 8U);
    maps_.assign(stride_ * kSlots + 8U, 0.0);
    fx_.assign(round_up(static_cast<std::size_t>(cap.samples), 8U) + 8U, 0.0);
    fy_.assign(fx_.size(), 0.0);
    exit_.assign(static_cast<std::size_t>(cap.positions) + 8U, 0);
    terms_.assign(fx_.size(), 0.0);
  }

  sp::Status plan(const double* forces, int s, double height, double velocity,
                  sp::PlanResult& out) noexcept;

 private:
  double* map(int slot) noexcept { return maps_.data() + static_cast<std::size_t>(slot) * stride_; }
  void build_avx2(const sp::HeightBlend& hb, double v2, int from, int to) noexcept;
  int search_avx2(int p, int s, std::int64_t& tests, const sp::HeightBlend& hb, double v2) noexcept;
  int search_avx512(int p, int s, std::int64_t& tests, const sp::HeightBlend& hb, double v2) noexcept;
  void output_avx2(int best, int s, sp::PlanResult& out) noexcept;

  const sp::EnvelopeTable* t_;
  sp::Capacity cap_;
  Isa isa_;
  bool lazy_;
  sp::TorqueLimits limits_;
  std::size_t stride_ = 0;
  int built_ = 0;  // maps valid for positions [0, built_)
  int p_ = 0;
  std::vector<double, sp::AlignedScalars::allocator_type> maps_, fx_, fy_, terms_;
  std::vector<std::int16_t> exit_;  // per touchdown: first failing sample, s if none
};

void mark_infeasible(sp::PlanResult& out, int p, int s) noexcept {
  out.feasible = false;
  out.touchdown = -1;
  out.touchdown_x = 0.0;
  out.effort = 0.0;
  out.n_tests = 0;
  out.n_samples = s;
  out.n_positions = p;
}

__attribute__((target("avx2"))) inline __m256d load_blend(const double* q, const double* u, int i,
                                                          bool blend, __m256d wa, __m256d wb) {
  const __m256d x = _mm256_loadu_pd(q + i);
  if (!blend) return x;
  return _mm256_add_pd(_mm256_mul_pd(wa, x), _mm256_mul_pd(wb, _mm256_loadu_pd(u + i)));
}

/// Maps of positions [from, to) (to rounded up to 4; positions >= P get zy = inf).
__attribute__((target("avx2"))) void ProtoPlanner::build_avx2(const sp::HeightBlend& hb,
                                                               double v2, int from,
                                                               int to) noexcept {
  const sp::EnvelopeTable& t = *t_;
  const int p = p_;
  const int r = hb.row;
  const std::uint8_t* va = t.valid_row(r);
  const std::uint8_t* vb = hb.w == 0.0 ? va : t.valid_row(r + 1);
  const double* q[sp::kStrideCoeffs];
  const double* u[sp::kStrideCoeffs];
  for (int c = 0; c < sp::kStrideCoeffs; ++c) {
    q[c] = t.stride_coeff(r, c);
    u[c] = hb.w == 0.0 ? q[c] : t.stride_coeff(r + 1, c);
  }
  const __m256d vv2 = _mm256_set1_pd(v2);
  const __m256d wa = _mm256_set1_pd(1.0 - hb.w), wb = _mm256_set1_pd(hb.w);
  const __m256d sign = _mm256_set1_pd(-0.0), inf = _mm256_set1_pd(kInf);
  const bool blend = hb.w != 0.0;
  double* a00 = map(kA00);
  double* a01 = map(kA01);
  double* a10 = map(kA10);
  double* a11 = map(kA11);
  double* c0 = map(kC0);
  double* c1 = map(kC1);
  double* zx = map(kZx);
  double* zy = map(kZy);
  const int pv = p & ~3;  // table rows are padded to 4 doubles: loads below P are in bounds
  for (int i = from & ~3; i < to; i += 4) {
    if (i >= (p + 3) / 4 * 4) {  // beyond the table: padding that fails every test
      _mm256_storeu_pd(zy + i, inf);
      _mm256_storeu_pd(zx + i, _mm256_setzero_pd());
      for (int s = kA00; s <= kC1; ++s) _mm256_storeu_pd(map(s) + i, _mm256_setzero_pd());
      continue;
    }
#define ld(c) load_blend(q[c], u[c], i, blend, wa, wb)
    const __m256d t00 = ld(sp::kTinv00), t01 = ld(sp::kTinv01);
    const __m256d t10 = ld(sp::kTinv10), t11 = ld(sp::kTinv11);
    // Same expressions (and rounding) as Planner::build_maps.
    const __m256d fax = blend ? _mm256_add_pd(ld(sp::kFzaP0x), _mm256_mul_pd(ld(sp::kFzaPxxX), vv2))
                              : _mm256_add_pd(ld(sp::kFzaP0x), _mm256_mul_pd(vv2, ld(sp::kFzaPxxX)));
    const __m256d fay = blend ? _mm256_add_pd(ld(sp::kFzaP0y), _mm256_mul_pd(ld(sp::kFzaPxxY), vv2))
                              : _mm256_add_pd(ld(sp::kFzaP0y), _mm256_mul_pd(vv2, ld(sp::kFzaPxxY)));
    _mm256_storeu_pd(a00 + i, t00);
    _mm256_storeu_pd(a01 + i, t01);
    _mm256_storeu_pd(a10 + i, t10);
    _mm256_storeu_pd(a11 + i, t11);
    _mm256_storeu_pd(c0 + i, _mm256_xor_pd(sign, _mm256_add_pd(_mm256_mul_pd(t00, fax), _mm256_mul_pd(t01, fay))));
    _mm256_storeu_pd(c1 + i, _mm256_xor_pd(sign, _mm256_add_pd(_mm256_mul_pd(t10, fax), _mm256_mul_pd(t11, fay))));
    _mm256_storeu_pd(zx + i, blend ? _mm256_add_pd(ld(sp::kFzfP0x), _mm256_mul_pd(ld(sp::kFzfPxxX), vv2))
                                   : _mm256_add_pd(ld(sp::kFzfP0x), _mm256_mul_pd(vv2, ld(sp::kFzfPxxX))));
    const __m256d y = blend ? _mm256_add_pd(ld(sp::kFzfP0y), _mm256_mul_pd(ld(sp::kFzfPxxY), vv2))
                            : _mm256_add_pd(ld(sp::kFzfP0y), _mm256_mul_pd(vv2, ld(sp::kFzfPxxY)));
    // Valid flags: 4 bytes (fewer at the row's end: the valid array is not padded).
    std::uint32_t vbits = 0, wbits = 0;
    if (i < pv) {
      std::memcpy(&vbits, va + i, 4);
      std::memcpy(&wbits, vb + i, 4);
    } else {
      for (int l = 0; l < p - i; ++l) {
        vbits |= static_cast<std::uint32_t>(va[i + l]) << (8 * l);
        wbits |= static_cast<std::uint32_t>(vb[i + l]) << (8 * l);
      }
    }
    const __m256i ok8 = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(static_cast<int>(vbits & wbits)));
    const __m256d bad = _mm256_castsi256_pd(_mm256_cmpeq_epi64(ok8, _mm256_setzero_si256()));
    _mm256_storeu_pd(zy + i, _mm256_blendv_pd(y, inf, bad));
#undef ld
  }
}

/// Diagonal search, 4 touchdowns per AVX2 vector, early exit per lane.
__attribute__((target("avx2"))) int ProtoPlanner::search_avx2(int p, int s, std::int64_t& tests,
                                                               const sp::HeightBlend& hb,
                                                               double v2) noexcept {
  const int ntd = p - s + 1;
  const int nb = (ntd + 3) / 4;
  std::uint32_t alive[64];
  int live[64];
  alignas(32) double acc[64 * 4];
  int nlive = nb;
  for (int b = 0; b < nb; ++b) {
    alive[b] = 0xFU;
    live[b] = b;
    _mm256_store_pd(acc + 4 * b, _mm256_setzero_pd());
  }
  if (ntd % 4 != 0) alive[nb - 1] = (1U << (ntd % 4)) - 1U;
  for (int k = 0; k < ntd; ++k) exit_[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(s);
  const double tsm = limits_.ts_max, tkm = limits_.tk_max, mu = t_->mu();
  const __m256d vtsm = _mm256_set1_pd(tsm), vtkm = _mm256_set1_pd(tkm), vmu = _mm256_set1_pd(mu);
  const __m256d its2 = _mm256_set1_pd(1.0 / (tsm * tsm)), itk2 = _mm256_set1_pd(1.0 / (tkm * tkm));
  const __m256d absm = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  const __m256d zero = _mm256_setzero_pd();
  const double* a00 = map(kA00);
  const double* a01 = map(kA01);
  const double* a10 = map(kA10);
  const double* a11 = map(kA11);
  const double* c0 = map(kC0);
  const double* c1 = map(kC1);
  const double* zx = map(kZx);
  const double* zy = map(kZy);
  std::int64_t n = 0;
  for (int j = 0; j < s; ++j) {
    if (lazy_) {
      const int need = 4 * live[nlive - 1] + 4 + j;  // last position a live lane reads, + 1
      if (need > built_) {
        const int to = std::min(static_cast<int>(stride_), std::max(need, built_ + 16));
        build_avx2(hb, v2, built_, to);
        built_ = (to + 3) & ~3;
      }
    }
    const __m256d fx = _mm256_set1_pd(fx_[static_cast<std::size_t>(j)]);
    const __m256d fy = _mm256_set1_pd(fy_[static_cast<std::size_t>(j)]);
    int n2 = 0;
    for (int q = 0; q < nlive; ++q) {
      const int b = live[q];
      const int i = 4 * b + j;
      const __m256d ts = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(a00 + i), fx), _mm256_mul_pd(_mm256_loadu_pd(a01 + i), fy)),
          _mm256_loadu_pd(c0 + i));
      const __m256d tk = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(a10 + i), fx), _mm256_mul_pd(_mm256_loadu_pd(a11 + i), fy)),
          _mm256_loadu_pd(c1 + i));
      const __m256d dxf = _mm256_sub_pd(fx, _mm256_loadu_pd(zx + i));
      const __m256d dyf = _mm256_sub_pd(fy, _mm256_loadu_pd(zy + i));
      __m256d ok = _mm256_and_pd(_mm256_cmp_pd(_mm256_and_pd(ts, absm), vtsm, _CMP_LE_OQ),
                                 _mm256_cmp_pd(_mm256_and_pd(tk, absm), vtkm, _CMP_LE_OQ));
      ok = _mm256_and_pd(ok, _mm256_cmp_pd(dyf, zero, _CMP_GT_OQ));
      ok = _mm256_and_pd(ok, _mm256_cmp_pd(_mm256_and_pd(dxf, absm), _mm256_mul_pd(vmu, dyf), _CMP_LE_OQ));
      const std::uint32_t was = alive[b];
      const std::uint32_t m = static_cast<std::uint32_t>(_mm256_movemask_pd(ok)) & was;
      n += __builtin_popcount(was);
      const __m256d e = _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(ts, ts), its2),
                                      _mm256_mul_pd(_mm256_mul_pd(tk, tk), itk2));
      _mm256_store_pd(acc + 4 * b, _mm256_add_pd(_mm256_load_pd(acc + 4 * b), e));
      for (std::uint32_t dead = was & ~m; dead != 0U; dead &= dead - 1U) {
        exit_[static_cast<std::size_t>(4 * b + __builtin_ctz(dead))] = static_cast<std::int16_t>(j);
      }
      alive[b] = m;
      live[n2] = b;
      n2 += m != 0U ? 1 : 0;
    }
    nlive = n2;
    if (nlive == 0) break;
  }
  tests = n;
  int best = -1;
  double best_acc = 0.0;
  for (int q = 0; q < nlive; ++q) {
    const int b = live[q];
    for (std::uint32_t m = alive[b]; m != 0U; m &= m - 1U) {
      const int l = __builtin_ctz(m);
      const double a = acc[4 * b + l];
      if (best < 0 || a < best_acc) {
        best = 4 * b + l;
        best_acc = a;
      }
    }
  }
  return best;
}

/// Same search, 8 touchdowns per AVX-512 vector (mask registers instead of compare vectors).
__attribute__((target("avx512f,avx2"))) int ProtoPlanner::search_avx512(
    int p, int s, std::int64_t& tests, const sp::HeightBlend& hb, double v2) noexcept {
  const int ntd = p - s + 1;
  const int nb = (ntd + 7) / 8;
  std::uint32_t alive[32];
  int live[32];
  alignas(64) double acc[32 * 8];
  int nlive = nb;
  for (int b = 0; b < nb; ++b) {
    alive[b] = 0xFFU;
    live[b] = b;
    _mm512_store_pd(acc + 8 * b, _mm512_setzero_pd());
  }
  if (ntd % 8 != 0) alive[nb - 1] = (1U << (ntd % 8)) - 1U;
  for (int k = 0; k < ntd; ++k) exit_[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(s);
  const double tsm = limits_.ts_max, tkm = limits_.tk_max, mu = t_->mu();
  const __m512d vtsm = _mm512_set1_pd(tsm), vtkm = _mm512_set1_pd(tkm), vmu = _mm512_set1_pd(mu);
  const __m512d its2 = _mm512_set1_pd(1.0 / (tsm * tsm)), itk2 = _mm512_set1_pd(1.0 / (tkm * tkm));
  const __m512d zero = _mm512_setzero_pd();
  const double* a00 = map(kA00);
  const double* a01 = map(kA01);
  const double* a10 = map(kA10);
  const double* a11 = map(kA11);
  const double* c0 = map(kC0);
  const double* c1 = map(kC1);
  const double* zx = map(kZx);
  const double* zy = map(kZy);
  std::int64_t n = 0;
  for (int j = 0; j < s; ++j) {
    if (lazy_) {
      const int need = 8 * live[nlive - 1] + 8 + j;
      if (need > built_) {
        const int to = std::min(static_cast<int>(stride_), std::max(need, built_ + 16));
        build_avx2(hb, v2, built_, to);
        built_ = (to + 3) & ~3;
      }
    }
    const __m512d fx = _mm512_set1_pd(fx_[static_cast<std::size_t>(j)]);
    const __m512d fy = _mm512_set1_pd(fy_[static_cast<std::size_t>(j)]);
    int n2 = 0;
    for (int q = 0; q < nlive; ++q) {
      const int b = live[q];
      const int i = 8 * b + j;
      const __m512d ts = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(_mm512_loadu_pd(a00 + i), fx), _mm512_mul_pd(_mm512_loadu_pd(a01 + i), fy)),
          _mm512_loadu_pd(c0 + i));
      const __m512d tk = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(_mm512_loadu_pd(a10 + i), fx), _mm512_mul_pd(_mm512_loadu_pd(a11 + i), fy)),
          _mm512_loadu_pd(c1 + i));
      const __m512d dxf = _mm512_sub_pd(fx, _mm512_loadu_pd(zx + i));
      const __m512d dyf = _mm512_sub_pd(fy, _mm512_loadu_pd(zy + i));
      const __mmask8 was = static_cast<__mmask8>(alive[b]);
      __mmask8 m = _mm512_mask_cmp_pd_mask(was, _mm512_abs_pd(ts), vtsm, _CMP_LE_OQ);
      m = _mm512_mask_cmp_pd_mask(m, _mm512_abs_pd(tk), vtkm, _CMP_LE_OQ);
      m = _mm512_mask_cmp_pd_mask(m, dyf, zero, _CMP_GT_OQ);
      m = _mm512_mask_cmp_pd_mask(m, _mm512_abs_pd(dxf), _mm512_mul_pd(vmu, dyf), _CMP_LE_OQ);
      n += __builtin_popcount(alive[b]);
      const __m512d e = _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(ts, ts), its2),
                                      _mm512_mul_pd(_mm512_mul_pd(tk, tk), itk2));
      _mm512_store_pd(acc + 8 * b, _mm512_add_pd(_mm512_load_pd(acc + 8 * b), e));
      for (std::uint32_t dead = alive[b] & ~static_cast<std::uint32_t>(m); dead != 0U; dead &= dead - 1U) {
        exit_[static_cast<std::size_t>(8 * b + __builtin_ctz(dead))] = static_cast<std::int16_t>(j);
      }
      alive[b] = m;
      live[n2] = b;
      n2 += m != 0 ? 1 : 0;
    }
    nlive = n2;
    if (nlive == 0) break;
  }
  tests = n;
  int best = -1;
  double best_acc = 0.0;
  for (int q = 0; q < nlive; ++q) {
    const int b = live[q];
    for (std::uint32_t m = alive[b]; m != 0U; m &= m - 1U) {
      const int l = __builtin_ctz(m);
      const double a = acc[8 * b + l];
      if (best < 0 || a < best_acc) {
        best = 8 * b + l;
        best_acc = a;
      }
    }
  }
  return best;
}

/// Torques, effort, margins and binding of the chosen stride, 4 samples per vector (same
/// expressions as Planner::plan_strided; the effort is summed in sample order).
__attribute__((target("avx2"))) void ProtoPlanner::output_avx2(int best, int s,
                                                                sp::PlanResult& out) noexcept {
  const double tsm = limits_.ts_max, tkm = limits_.tk_max, mu = t_->mu();
  const double mu_norm = 1.0 / std::sqrt(1.0 + mu * mu);
  const __m256d vtsm = _mm256_set1_pd(tsm), vtkm = _mm256_set1_pd(tkm), vmu = _mm256_set1_pd(mu);
  const __m256d vts2 = _mm256_set1_pd(tsm * tsm), vtk2 = _mm256_set1_pd(tkm * tkm);
  const __m256d vts22 = _mm256_set1_pd(2.0 * tsm * tsm), vtk22 = _mm256_set1_pd(2.0 * tkm * tkm);
  const __m256d absm = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  const __m256d vmn = _mm256_set1_pd(mu_norm);
  const double* a00 = map(kA00) + best;
  const double* a01 = map(kA01) + best;
  const double* a10 = map(kA10) + best;
  const double* a11 = map(kA11) + best;
  const double* c0 = map(kC0) + best;
  const double* c1 = map(kC1) + best;
  const double* zx = map(kZx) + best;
  const double* zy = map(kZy) + best;
  double* tq = out.torques.data();
  double* mg = out.margins.data();
  alignas(32) double arg4[4];
  for (int j = 0; j < s; j += 4) {  // samples past s are computed on padding and not stored
    const __m256d fx = _mm256_loadu_pd(fx_.data() + j), fy = _mm256_loadu_pd(fy_.data() + j);
    const __m256d b00 = _mm256_loadu_pd(a00 + j), b01 = _mm256_loadu_pd(a01 + j);
    const __m256d b10 = _mm256_loadu_pd(a10 + j), b11 = _mm256_loadu_pd(a11 + j);
    const __m256d ts = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(b00, fx), _mm256_mul_pd(b01, fy)), _mm256_loadu_pd(c0 + j));
    const __m256d tk = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(b10, fx), _mm256_mul_pd(b11, fy)), _mm256_loadu_pd(c1 + j));
    const __m256d e = _mm256_add_pd(_mm256_div_pd(_mm256_sub_pd(vts2, _mm256_mul_pd(ts, ts)), vts22),
                                    _mm256_div_pd(_mm256_sub_pd(vtk2, _mm256_mul_pd(tk, tk)), vtk22));
    _mm256_storeu_pd(terms_.data() + j, e);
    const __m256d dxf = _mm256_sub_pd(fx, _mm256_loadu_pd(zx + j));
    const __m256d dyf = _mm256_sub_pd(fy, _mm256_loadu_pd(zy + j));
    const __m256d m0 = _mm256_div_pd(_mm256_sub_pd(vtsm, _mm256_and_pd(ts, absm)),
                                     _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(b00, b00), _mm256_mul_pd(b01, b01))));
    const __m256d m1 = _mm256_div_pd(_mm256_sub_pd(vtkm, _mm256_and_pd(tk, absm)),
                                     _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(b10, b10), _mm256_mul_pd(b11, b11))));
    const __m256d m3 = _mm256_mul_pd(_mm256_sub_pd(_mm256_mul_pd(vmu, dyf), _mm256_and_pd(dxf, absm)), vmn);
    __m256d mn = m0, arg = _mm256_setzero_pd();
    __m256d lt = _mm256_cmp_pd(m1, mn, _CMP_LT_OQ);
    mn = _mm256_blendv_pd(mn, m1, lt);
    arg = _mm256_blendv_pd(arg, _mm256_set1_pd(1.0), lt);
    lt = _mm256_cmp_pd(dyf, mn, _CMP_LT_OQ);
    mn = _mm256_blendv_pd(mn, dyf, lt);
    arg = _mm256_blendv_pd(arg, _mm256_set1_pd(2.0), lt);
    lt = _mm256_cmp_pd(m3, mn, _CMP_LT_OQ);
    mn = _mm256_blendv_pd(mn, m3, lt);
    arg = _mm256_blendv_pd(arg, _mm256_set1_pd(3.0), lt);
    _mm256_store_pd(arg4, arg);
    const __m256d lo = _mm256_unpacklo_pd(ts, tk), hi = _mm256_unpackhi_pd(ts, tk);
    const int rem = s - j;
    if (rem >= 4) {
      _mm256_storeu_pd(mg + j, mn);
      _mm256_storeu_pd(tq + 2 * j, _mm256_permute2f128_pd(lo, hi, 0x20));
      _mm256_storeu_pd(tq + 2 * j + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
    } else {
      alignas(32) double mm[4], tt[8];
      _mm256_store_pd(mm, mn);
      _mm256_store_pd(tt, _mm256_permute2f128_pd(lo, hi, 0x20));
      _mm256_store_pd(tt + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
      for (int l = 0; l < rem; ++l) {
        mg[j + l] = mm[l];
        tq[2 * (j + l)] = tt[2 * l];
        tq[2 * (j + l) + 1] = tt[2 * l + 1];
      }
    }
    for (int l = 0; l < std::min(4, rem); ++l) {
      out.binding[static_cast<std::size_t>(j + l)] = static_cast<sp::Constraint>(static_cast<int>(arg4[l]));
    }
  }
  double effort = 0.0;
  for (int j = 0; j < s; ++j) effort += terms_[static_cast<std::size_t>(j)];
  out.effort = effort;
}

PROTO_NOINLINE sp::Status ProtoPlanner::plan(const double* forces, int s_in, double height,
                                             double velocity, sp::PlanResult& out) noexcept {
  // Input checks in the library's order (abridged: capacity of `out` as in the library).
  const sp::EnvelopeTable& t = *t_;
  if (!t.loaded()) {
    mark_infeasible(out, 0, 0);
    return sp::Status::ErrorNoTable;
  }
  const int p = t.n_positions();
  const sp::Capacity oc = out.capacity();
  if (oc.positions < cap_.positions || oc.samples < cap_.samples ||
      out.torques.rows() < cap_.samples || out.margins.size() < cap_.samples ||
      out.binding.size() < static_cast<std::size_t>(cap_.samples) ||
      out.capability.storage() < static_cast<std::size_t>(cap_.positions) *
                                     static_cast<std::size_t>(cap_.samples)) {
    mark_infeasible(out, 0, 0);
    return sp::Status::ErrorResultCapacity;
  }
  if (s_in <= 0) {
    mark_infeasible(out, p, 0);
    return sp::Status::ErrorEmptyProfile;
  }
  if (s_in > cap_.samples || p > cap_.positions) {
    mark_infeasible(out, p, 0);
    return sp::Status::ErrorCapacity;
  }
  const int s = s_in;
  mark_infeasible(out, p, s);
  if (s > p) return sp::Status::ErrorTooManySamples;
  sp::HeightBlend hb;
  if (t.locate_height(height, hb) != sp::Status::Ok) return sp::Status::ErrorHeightOutOfRange;
  if (!std::isfinite(velocity) || !(velocity > 0.0) || velocity < t.v_min() ||
      velocity > t.v_max()) {
    return sp::Status::ErrorVelocityOutOfRange;
  }
  if (forces == nullptr) return sp::Status::ErrorInvalidArgument;
  bool finite = true;
  for (int j = 0; j < s; ++j) {
    const double x = forces[2 * j];
    const double y = forces[2 * j + 1];
    fx_[static_cast<std::size_t>(j)] = x;
    fy_[static_cast<std::size_t>(j)] = y;
    finite &= std::isfinite(x) & std::isfinite(y);
  }
  if (!finite) return sp::Status::ErrorNonFiniteForce;
  p_ = p;
  const double v2 = velocity * velocity;
  built_ = 0;
  if (!lazy_) {
    build_avx2(hb, v2, 0, p + 8);
    built_ = p + 8;
  }
  std::int64_t tests = 0;
  const int best = isa_ == Isa::Avx512 ? search_avx512(p, s, tests, hb, v2)
                                       : search_avx2(p, s, tests, hb, v2);
  // Capability entries the scalar early-exit search visits, from each touchdown's exit sample.
  sp::CapabilityMatrix& R = out.capability;
  R.reset(p, s);
  std::uint8_t* rd = R.mutable_data();
  const auto su = static_cast<std::size_t>(s);
  for (int k = 0; k + s <= p; ++k) {
    const int e = exit_[static_cast<std::size_t>(k)];
    std::uint8_t* d = rd + static_cast<std::size_t>(k) * su;
    for (int j = 0; j < e; ++j) d[static_cast<std::size_t>(j) * (su + 1U)] = 1;
    if (e < s) d[static_cast<std::size_t>(e) * (su + 1U)] = 0;
  }
  out.n_tests = tests;
  if (best < 0) return sp::Status::Ok;
  if (lazy_ && built_ < best + s + 4) build_avx2(hb, v2, built_, best + s + 4);
  out.feasible = true;
  out.touchdown = best;
  out.touchdown_x = t.x(best);
  output_avx2(best, s, out);
  return sp::Status::Ok;
}

// ----------------------------------------------------------------------------- harness
struct Demand {
  double h = 0, v = 0;
  std::vector<double> f;
};
struct CaseIn {
  std::string name, table;
  int p = 0, s = 0;
  std::vector<Demand> demands;
};

bool read_cases(const std::string& path, std::vector<CaseIn>& out) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "case") {
      CaseIn c;
      int n = 0;
      ls >> c.name >> c.table >> c.p >> c.s >> n;
      out.push_back(c);
    } else if (tag == "demand" && !out.empty()) {
      Demand d;
      ls >> d.h >> d.v;
      double x = 0;
      while (ls >> x) d.f.push_back(x);
      out.back().demands.push_back(std::move(d));
    }
  }
  return !out.empty();
}

struct Variant {
  const char* name;
  bool library;
  ProtoPlanner::Isa isa;
  bool lazy;
};
const Variant kVariants[] = {
    {"library", true, ProtoPlanner::Isa::Avx2, false},
    {"band_avx2", false, ProtoPlanner::Isa::Avx2, false},
    {"band_avx2_lazy", false, ProtoPlanner::Isa::Avx2, true},
    {"band_avx512", false, ProtoPlanner::Isa::Avx512, false},
    {"band_avx512_lazy", false, ProtoPlanner::Isa::Avx512, true},
};

PROTO_NOINLINE sp::Status call_library(sp::Planner& p, const Demand& d, int s, sp::PlanResult& out) {
  return p.plan(d.f.data(), s, d.h, d.v, out, sp::PlanOptions{false});
}
PROTO_NOINLINE sp::Status call_proto(ProtoPlanner& p, const Demand& d, int s, sp::PlanResult& out) {
  return p.plan(d.f.data(), s, d.h, d.v, out);
}

/// Every output field equal, bit for bit, to the library's (n_tests and R entries included).
long compare(const sp::PlanResult& a, const sp::PlanResult& b, int p, int s) {
  long bad = 0;
  bad += a.feasible != b.feasible || a.touchdown != b.touchdown || a.n_tests != b.n_tests;
  bad += a.effort != b.effort;
  if (a.feasible && b.feasible) {
    for (int j = 0; j < s; ++j) {
      bad += a.torques(j, 0) != b.torques(j, 0) || a.torques(j, 1) != b.torques(j, 1);
      bad += a.margins[j] != b.margins[j];
      bad += a.binding[static_cast<std::size_t>(j)] != b.binding[static_cast<std::size_t>(j)];
    }
  }
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < s; ++j) bad += a.capability.at(i, j) != b.capability.at(i, j);
  return bad;
}

double median_of(std::vector<double>& v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  std::string cases_path, json_path, variant = "band_avx2", case_name = "thesis";
  int iters = 100000, count = -1;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--cases") cases_path = argv[a + 1];
    else if (k == "--iters") iters = std::atoi(argv[a + 1]);
    else if (k == "--json") json_path = argv[a + 1];
    else if (k == "--count-calls") count = std::atoi(argv[a + 1]);
    else if (k == "--variant") variant = argv[a + 1];
    else if (k == "--case") case_name = argv[a + 1];
    else return std::fprintf(stderr, "unknown option %s\n", k.c_str()), 2;
  }
  std::vector<CaseIn> cases;
  if (!read_cases(cases_path, cases)) return std::fprintf(stderr, "no cases\n"), 2;
  const bool has512 = __builtin_cpu_supports("avx512f");
  if (!__builtin_cpu_supports("avx2")) return std::fprintf(stderr, "needs AVX2\n"), 2;

  if (count >= 0) {  // untimed calls for callgrind
    for (const CaseIn& c : cases) {
      if (c.name != case_name) continue;
      sp::EnvelopeTable t;
      if (sp::load_table(c.table.c_str(), t) != sp::Status::Ok) return 2;
      for (const Variant& v : kVariants) {
        if (variant != v.name) continue;
        sp::Planner lib(t, sp::Capacity{t.n_positions(), c.s});
        ProtoPlanner pr(t, sp::Capacity{t.n_positions(), c.s}, v.isa, v.lazy);
        sp::PlanResult out(lib.capacity());
        for (int i = 0; i < count; ++i) {
          const Demand& d = c.demands[static_cast<std::size_t>(i) % c.demands.size()];
          do_not_optimize(v.library ? call_library(lib, d, c.s, out) : call_proto(pr, d, c.s, out));
        }
        std::printf("%d calls of %s on %s\n", count, v.name, c.name.c_str());
        return 0;
      }
    }
    return 2;
  }

  std::FILE* js = json_path.empty() ? nullptr : std::fopen(json_path.c_str(), "w");
  if (js) std::fprintf(js, "{\"results\": [\n");
  bool first = true, all_equal = true;
  for (const CaseIn& c : cases) {
    sp::EnvelopeTable t;
    if (sp::load_table(c.table.c_str(), t) != sp::Status::Ok) return 2;
    const sp::Capacity cap{t.n_positions(), c.s};
    sp::Planner lib(t, cap);
    sp::PlanResult ref(cap), out(cap);
    double lib_med = 0;
    for (const Variant& v : kVariants) {
      if (v.isa == ProtoPlanner::Isa::Avx512 && !has512) continue;
      ProtoPlanner pr(t, cap, v.isa, v.lazy);
      long bad = 0;
      for (const Demand& d : c.demands) {
        if (call_library(lib, d, c.s, ref) != sp::Status::Ok) return 2;
        const sp::Status st = v.library ? call_library(lib, d, c.s, out) : call_proto(pr, d, c.s, out);
        if (st != sp::Status::Ok) return 2;
        bad += compare(ref, out, t.n_positions(), c.s);
      }
      all_equal &= bad == 0;
      for (int i = 0; i < iters / 10; ++i) {
        const Demand& d = c.demands[static_cast<std::size_t>(i) % c.demands.size()];
        do_not_optimize(v.library ? call_library(lib, d, c.s, out) : call_proto(pr, d, c.s, out));
      }
      std::vector<double> ns(static_cast<std::size_t>(iters));
      for (int i = 0; i < iters; ++i) {
        const Demand& d = c.demands[static_cast<std::size_t>(i) % c.demands.size()];
        const auto t0 = std::chrono::steady_clock::now();
        const sp::Status st = v.library ? call_library(lib, d, c.s, out) : call_proto(pr, d, c.s, out);
        const auto t1 = std::chrono::steady_clock::now();
        do_not_optimize(st);
        ns[static_cast<std::size_t>(i)] = static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
      }
      const double med = median_of(ns, 0.5) * 1e-3, p99 = median_of(ns, 0.99) * 1e-3;
      if (v.library) lib_med = med;
      std::printf("%-14s %-18s median %7.3f us  p99 %7.3f us  speed-up %5.2fx  mismatches %ld\n",
                  c.name.c_str(), v.name, med, p99, lib_med / med, bad);
      if (js) {
        std::fprintf(js, "%s  {\"case\": \"%s\", \"variant\": \"%s\", \"median_us\": %.4f, \"p99_us\": %.4f, \"speedup\": %.3f, \"mismatches\": %ld}",
                     first ? "" : ",\n", c.name.c_str(), v.name, med, p99, lib_med / med, bad);
        first = false;
      }
    }
  }
  if (js) {
    std::fprintf(js, "\n], \"all_equal\": %s}\n", all_equal ? "true" : "false");
    std::fclose(js);
  }
  return all_equal ? 0 : 2;
}
