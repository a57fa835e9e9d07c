/// @file proto_plan.cpp
/// Prototype of a faster Planner::plan (issue 4). The library adopted its band search, peak-first
/// order and groups of four (cpp/src/planner_kernels.inl) and is now faster than every variant
/// here; the prototype stays as the same-run measurement of the alternatives (group sizes,
/// AVX-512, SSE2 pairs, pattern-copied R rows) and as a second implementation. Outputs
/// are the library's: same touchdown and, bit for bit, the same effort, torques, margins and
/// binding; every capability entry both evaluate agrees (checked on every demand: `mismatches`).
/// Changes, each a variant so that its gain is measured on its own:
///   1. Band search: the diagonals are searched 4 (AVX2, SSE2 pairs) or 8 (AVX-512) touchdowns at
///      once. For sample j the positions k + j of consecutive touchdowns k are contiguous in the
///      SoA maps, so one vector load per map serves 4/8 diagonals. Per lane an alive mask and a
///      "samples passed" counter keep the early exit without branches; blocks whose lanes all
///      died leave a live list; the search stops when it is empty.
///   2. Peak first (`_peak`): the sample of largest |F| is tested first (the stride's peak is
///      where the envelope binds: it fails most touchdowns), then the others in order. Tests per
///      plan 188 -> 126 (thesis), 1206 -> 605 (P = 200); the library's own "hint" gets 164/759.
///   3. Groups (`_g2/_g4/_g8`): after the first sample, G samples per block visit with the
///      block's state in registers, the live list compacted once per group. Without it each
///      sample's block list depends on the previous sample's compares through memory (a ~35-cycle
///      chain per sample) and the search runs at ~27 cycles per 4-lane block visit; with G = 4 the
///      visits overlap.
///   4. Capability entries written at the end from each touchdown's samples-passed count: one
///      precomputed 32-byte row pattern per count, copied (no per-test byte stores).
///   5. Maps and output stage (torques, margins, binding) 4 lanes wide (AVX2).
/// The AVX2/AVX-512 code is compiled with __attribute__((target(...))): the library could ship it
/// behind runtime dispatch (target_clones / __builtin_cpu_supports) and keep the x86-64 baseline
/// for the wheel. `band_sse2_peak_g4_search` runs changes 1-3 on SSE2 pairs (baseline ISA; its
/// maps/output stage are still the AVX2 ones), to show the gain without any dispatch.
/// --stop-after N times the stages: 1 input checks, 2 + maps, 3 + search, 4 + capability entries.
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

// --stop-after N (time breakdown): 1 after the input checks, 2 after the maps, 3 after the
// search, 4 after the capability entries; 0 runs the whole plan.
int g_stop_after = 0;

namespace sp = strideplan;

namespace {

template <class T>
inline void do_not_optimize(const T& v) {
  asm volatile("" : : "r,m"(v) : "memory");
}

enum Slot : int { kA00 = 0, kA01, kA10, kA11, kC0, kC1, kZx, kZy, kSlots };

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

// ----------------------------------------------------------------------------- the prototype
class ProtoPlanner {
 public:
  enum class Isa { Avx2, Avx2AllBlocks, Avx2Group2, Avx2Group4, Avx2Group8, Avx512, Avx512Group4,
                   Sse2Group4 };

  ProtoPlanner(const sp::EnvelopeTable& t, sp::Capacity cap, Isa isa, bool peak_first)
      : t_(&t), cap_(cap), isa_(isa), limits_(t.limits()) {
    peak_first_ = peak_first;
    // Each map holds P positions plus one vector of padding (positions >= P fail: zy = inf).
    stride_ = round_up(static_cast<std::size_t>(cap.positions) + 8U, 8U);
    maps_.assign(stride_ * kSlots + 8U, 0.0);
    for (int a = 0; a < kSlots; ++a) map_[a] = work(a);
    fx_.assign(round_up(static_cast<std::size_t>(cap.samples), 8U) + 8U, 0.0);
    fy_.assign(fx_.size(), 0.0);
    exit_.assign(static_cast<std::size_t>(cap.positions) + 16U, 0);
    order_.assign(static_cast<std::size_t>(cap.samples) + 1U, 0);
    rank_.assign(round_up(static_cast<std::size_t>(cap.samples), 64U) + 64U, 0x7F);
    patterns_.assign(64U * (static_cast<std::size_t>(cap.samples) + 1U) + 64U, 0);
    terms_.assign(fx_.size(), 0.0);
  }

  sp::Status plan(const double* forces, int s, double height, double velocity,
                  sp::PlanResult& out) noexcept;

 private:
  double* work(int slot) noexcept { return maps_.data() + static_cast<std::size_t>(slot) * stride_; }
  const double* map(int slot) const noexcept { return map_[slot]; }
  void build_avx2(const sp::HeightBlend& hb, double v2, int from, int to) noexcept;
  void output_avx2(int best, int s, sp::PlanResult& out) noexcept;

  const sp::EnvelopeTable* t_;
  sp::Capacity cap_;
  Isa isa_;
  sp::TorqueLimits limits_;
  std::size_t stride_ = 0;
  const double* map_[kSlots] = {};  // this call's maps (table arrays or work)
  std::vector<double, sp::AlignedScalars::allocator_type> maps_, fx_, fy_, terms_;
  std::vector<std::int64_t> exit_;  // per touchdown: samples passed (in test order)
  std::vector<int> order_;          // test order of the samples
  std::vector<std::uint8_t> rank_;  // position of each sample in order_ (64-byte padded)
  std::vector<std::uint8_t> patterns_;  // row pattern per number of samples passed
  bool peak_first_ = false;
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

/// This call's maps for positions [from, to) (from, to multiples of 4): same expressions as
/// Planner::build_maps. On a row the Tinv arrays are the table's own (map_[kA..] point there).
__attribute__((target("avx2"))) void ProtoPlanner::build_avx2(const sp::HeightBlend& hb,
                                                               double v2, int from,
                                                               int to) noexcept {
  using namespace sp::detail;  // RowArray names
  const sp::EnvelopeTable& t = *t_;
  const int r = hb.row;
  const auto row = [&](int rr, int a) noexcept { return t.row_array(rr, a); };
  const __m256d vv2 = _mm256_set1_pd(v2);
  double* c0 = work(kC0);
  double* c1 = work(kC1);
  double* zx = work(kZx);
  double* zy = work(kZy);
  to = std::min(to, static_cast<int>(t.row_stride()));  // table arrays end there
  if (hb.w == 0.0) {
    const double* C0 = row(r, kRowC0);
    const double* C1 = row(r, kRowC1);
    const double* C0xx = row(r, kRowC0xx);
    const double* C1xx = row(r, kRowC1xx);
    const double* Zx = row(r, kRowZx);
    const double* Zy = row(r, kRowZy);
    const double* Zxxx = row(r, kRowZxxx);
    const double* Zyxx = row(r, kRowZyxx);
#define AFF(P, Q) _mm256_add_pd(_mm256_loadu_pd(P + i), _mm256_mul_pd(vv2, _mm256_loadu_pd(Q + i)))
    for (int i = from; i < to; i += 4) {
      _mm256_storeu_pd(c0 + i, AFF(C0, C0xx));
      _mm256_storeu_pd(c1 + i, AFF(C1, C1xx));
      _mm256_storeu_pd(zx + i, AFF(Zx, Zxxx));
      _mm256_storeu_pd(zy + i, AFF(Zy, Zyxx));
    }
#undef AFF
    return;
  }
  const __m256d wa = _mm256_set1_pd(1.0 - hb.w), wb = _mm256_set1_pd(hb.w);
  const __m256d sign = _mm256_set1_pd(-0.0);
#define BL(A) _mm256_add_pd(_mm256_mul_pd(wa, _mm256_loadu_pd(row(r, A) + i)), \
                            _mm256_mul_pd(wb, _mm256_loadu_pd(row(r + 1, A) + i)))
  for (int i = from; i < to; i += 4) {
    const __m256d t00 = BL(kRowT00), t01 = BL(kRowT01), t10 = BL(kRowT10), t11 = BL(kRowT11);
    const __m256d fax = _mm256_add_pd(BL(kRowFax), _mm256_mul_pd(vv2, BL(kRowFaxx)));
    const __m256d fay = _mm256_add_pd(BL(kRowFay), _mm256_mul_pd(vv2, BL(kRowFayxx)));
    _mm256_storeu_pd(work(kA00) + i, t00);
    _mm256_storeu_pd(work(kA01) + i, t01);
    _mm256_storeu_pd(work(kA10) + i, t10);
    _mm256_storeu_pd(work(kA11) + i, t11);
    _mm256_storeu_pd(c0 + i, _mm256_xor_pd(sign, _mm256_add_pd(_mm256_mul_pd(t00, fax), _mm256_mul_pd(t01, fay))));
    _mm256_storeu_pd(c1 + i, _mm256_xor_pd(sign, _mm256_add_pd(_mm256_mul_pd(t10, fax), _mm256_mul_pd(t11, fay))));
    _mm256_storeu_pd(zx + i, _mm256_add_pd(BL(kRowZx), _mm256_mul_pd(vv2, BL(kRowZxxx))));
    _mm256_storeu_pd(zy + i, _mm256_add_pd(BL(kRowZy), _mm256_mul_pd(vv2, BL(kRowZyxx))));
  }
#undef BL
}

/// Diagonal search, 4 touchdowns per AVX2 vector, early exit per lane and per block. Branch-free
/// inside a block visit: the lanes' alive masks and "samples passed" counters (= the first
/// failing sample, or s) are vectors; blocks whose lanes are all dead leave the live list.
/// With kAllBlocks every block is visited for every sample (fixed trip count, no live list).
template <bool kAllBlocks>
__attribute__((target("avx2"))) int search_avx2_impl(const double* const* mp, const double* fxa,
                                                      const double* fya, const int* order, int p,
                                                      int s, double tsm, double tkm, double mu,
                                                      std::int64_t* exit_out) noexcept {
  const int ntd = p - s + 1;
  const int nb = (ntd + 3) / 4;
  __m256d alive[64], acc[64];
  __m256i cnt[64];
  int live[64];
  int nlive = nb;
  for (int b = 0; b < nb; ++b) {
    const __m256i lane = _mm256_add_epi64(_mm256_set1_epi64x(4 * b), _mm256_setr_epi64x(0, 1, 2, 3));
    alive[b] = _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(ntd), lane));
    acc[b] = _mm256_setzero_pd();
    cnt[b] = _mm256_setzero_si256();
    live[b] = b;
  }
  const __m256d vtsm = _mm256_set1_pd(tsm), vtkm = _mm256_set1_pd(tkm), vmu = _mm256_set1_pd(mu);
  const __m256d its2 = _mm256_set1_pd(1.0 / (tsm * tsm)), itk2 = _mm256_set1_pd(1.0 / (tkm * tkm));
  const __m256d absm = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  const __m256d zero = _mm256_setzero_pd();
  const double *a00 = mp[kA00], *a01 = mp[kA01], *a10 = mp[kA10], *a11 = mp[kA11];
  const double *c0 = mp[kC0], *c1 = mp[kC1], *zx = mp[kZx], *zy = mp[kZy];
  for (int t = 0; t < s; ++t) {
    const int j = order[t];
    const __m256d fx = _mm256_set1_pd(fxa[j]);
    const __m256d fy = _mm256_set1_pd(fya[j]);
    int n2 = 0;
    int any = 0;
    const int nvisit = kAllBlocks ? nb : nlive;
    for (int q = 0; q < nvisit; ++q) {
      const int b = kAllBlocks ? q : live[q];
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
      ok = _mm256_and_pd(ok, alive[b]);
      alive[b] = ok;
      cnt[b] = _mm256_sub_epi64(cnt[b], _mm256_castpd_si256(ok));  // +1 where still alive
      acc[b] = _mm256_add_pd(acc[b], _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(ts, ts), its2),
                                                   _mm256_mul_pd(_mm256_mul_pd(tk, tk), itk2)));
      const int m = _mm256_movemask_pd(ok);
      any |= m;
      if (!kAllBlocks) {
        live[n2] = b;
        n2 += m != 0 ? 1 : 0;
      }
    }
    if (!kAllBlocks) nlive = n2;
    if (any == 0) break;
  }
  for (int b = 0; b < nb; ++b) _mm256_storeu_si256(reinterpret_cast<__m256i*>(exit_out + 4 * b), cnt[b]);
  int best = -1;
  double best_acc = 0.0;
  for (int b = 0; b < nb; ++b) {
    alignas(32) double a[4];
    _mm256_store_pd(a, acc[b]);
    for (int m = _mm256_movemask_pd(alive[b]); m != 0; m &= m - 1) {
      const int l = __builtin_ctz(static_cast<unsigned>(m));
      if (best < 0 || a[l] < best_acc) {
        best = 4 * b + l;
        best_acc = a[l];
      }
    }
  }
  return best;
}

/// Grouped variant: the first sample of the test order against every block, then groups of G
/// samples per block visit with the block's state in registers (no loop-carried dependence
/// through the live list from one sample to the next: it is compacted once per group). Lanes
/// dying inside a group are masked; the group's remaining tests are wasted, never wrong.
template <int G>
__attribute__((target("avx2"))) int search_avx2_grouped(const double* const* mp,
                                                         const double* fxa, const double* fya,
                                                         const int* order, int p, int s,
                                                         double tsm, double tkm, double mu,
                                                         std::int64_t* exit_out) noexcept {
  const int ntd = p - s + 1;
  const int nb = (ntd + 3) / 4;
  __m256d alive[64], acc[64];
  __m256i cnt[64];
  int live[64];
  const __m256d vtsm = _mm256_set1_pd(tsm), vtkm = _mm256_set1_pd(tkm), vmu = _mm256_set1_pd(mu);
  const __m256d its2 = _mm256_set1_pd(1.0 / (tsm * tsm)), itk2 = _mm256_set1_pd(1.0 / (tkm * tkm));
  const __m256d absm = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  const __m256d zero = _mm256_setzero_pd();
  const double *a00 = mp[kA00], *a01 = mp[kA01], *a10 = mp[kA10], *a11 = mp[kA11];
  const double *c0 = mp[kC0], *c1 = mp[kC1], *zx = mp[kZx], *zy = mp[kZy];
  // One test of sample j on the 4 touchdowns 4b..4b+3: updates the lanes' state in registers.
  const auto test = [&](int b, int j, __m256d& al, __m256d& ac, __m256i& cn)
      __attribute__((always_inline, target("avx2"))) {
    const __m256d fx = _mm256_set1_pd(fxa[j]);
    const __m256d fy = _mm256_set1_pd(fya[j]);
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
    al = _mm256_and_pd(al, ok);
    cn = _mm256_sub_epi64(cn, _mm256_castpd_si256(al));
    ac = _mm256_add_pd(ac, _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(ts, ts), its2),
                                         _mm256_mul_pd(_mm256_mul_pd(tk, tk), itk2)));
  };
  int nlive = 0;
  for (int b = 0; b < nb; ++b) {
    const __m256i lane = _mm256_add_epi64(_mm256_set1_epi64x(4 * b), _mm256_setr_epi64x(0, 1, 2, 3));
    __m256d al = _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(ntd), lane));
    __m256d ac = _mm256_setzero_pd();
    __m256i cn = _mm256_setzero_si256();
    test(b, order[0], al, ac, cn);
    alive[b] = al;
    acc[b] = ac;
    cnt[b] = cn;
    live[nlive] = b;
    nlive += _mm256_movemask_pd(al) != 0 ? 1 : 0;
  }
  for (int t = 1; t < s && nlive > 0; t += G) {
    int n2 = 0;
    for (int q = 0; q < nlive; ++q) {
      const int b = live[q];
      __m256d al = alive[b], ac = acc[b];
      __m256i cn = cnt[b];
      for (int g = 0; g < G; ++g) {
        if (t + g < s) test(b, order[t + g], al, ac, cn);
      }
      alive[b] = al;
      acc[b] = ac;
      cnt[b] = cn;
      live[n2] = b;
      n2 += _mm256_movemask_pd(al) != 0 ? 1 : 0;
    }
    nlive = n2;
  }
  for (int b = 0; b < nb; ++b) _mm256_storeu_si256(reinterpret_cast<__m256i*>(exit_out + 4 * b), cnt[b]);
  int best = -1;
  double best_acc = 0.0;
  for (int q = 0; q < nlive; ++q) {
    const int b = live[q];
    alignas(32) double a[4];
    _mm256_store_pd(a, acc[b]);
    for (int m = _mm256_movemask_pd(alive[b]); m != 0; m &= m - 1) {
      const int l = __builtin_ctz(static_cast<unsigned>(m));
      if (best < 0 || a[l] < best_acc) {
        best = 4 * b + l;
        best_acc = a[l];
      }
    }
  }
  return best;
}

// Baseline x86-64 (SSE2) pairs: 4 touchdowns per block as two 2-lane vectors, so that the same
// algorithm runs without any runtime dispatch (what the library is built for today).
struct P4 {
  __m128d lo, hi;
};
inline P4 p4_load(const double* q) { return {_mm_loadu_pd(q), _mm_loadu_pd(q + 2)}; }
inline P4 p4_splat(double x) { return {_mm_set1_pd(x), _mm_set1_pd(x)}; }
inline P4 operator+(P4 a, P4 b) { return {_mm_add_pd(a.lo, b.lo), _mm_add_pd(a.hi, b.hi)}; }
inline P4 operator-(P4 a, P4 b) { return {_mm_sub_pd(a.lo, b.lo), _mm_sub_pd(a.hi, b.hi)}; }
inline P4 operator*(P4 a, P4 b) { return {_mm_mul_pd(a.lo, b.lo), _mm_mul_pd(a.hi, b.hi)}; }
inline P4 operator&(P4 a, P4 b) { return {_mm_and_pd(a.lo, b.lo), _mm_and_pd(a.hi, b.hi)}; }
inline P4 p4_le(P4 a, P4 b) { return {_mm_cmple_pd(a.lo, b.lo), _mm_cmple_pd(a.hi, b.hi)}; }
inline P4 p4_gt(P4 a, P4 b) { return {_mm_cmpgt_pd(a.lo, b.lo), _mm_cmpgt_pd(a.hi, b.hi)}; }
inline int p4_bits(P4 m) { return _mm_movemask_pd(m.lo) | (_mm_movemask_pd(m.hi) << 2); }
struct I4 {
  __m128i lo, hi;
};

/// search_avx2_grouped on SSE2 pairs.
template <int G>
int search_sse2_grouped(const double* const* mp, const double* fxa, const double* fya,
                        const int* order, int p, int s, double tsm, double tkm, double mu,
                        std::int64_t* exit_out) noexcept {
  const int ntd = p - s + 1;
  const int nb = (ntd + 3) / 4;
  P4 alive[64], acc[64];
  I4 cnt[64];
  int live[64];
  const P4 vtsm = p4_splat(tsm), vtkm = p4_splat(tkm), vmu = p4_splat(mu);
  const P4 its2 = p4_splat(1.0 / (tsm * tsm)), itk2 = p4_splat(1.0 / (tkm * tkm));
  const __m128d am = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  const P4 absm{am, am};
  const P4 zero = p4_splat(0.0);
  const double *a00 = mp[kA00], *a01 = mp[kA01], *a10 = mp[kA10], *a11 = mp[kA11];
  const double *c0 = mp[kC0], *c1 = mp[kC1], *zx = mp[kZx], *zy = mp[kZy];
  const auto test = [&](int b, int j, P4& al, P4& ac, I4& cn) __attribute__((always_inline)) {
    const P4 fx = p4_splat(fxa[j]);
    const P4 fy = p4_splat(fya[j]);
    const int i = 4 * b + j;
    const P4 ts = p4_load(a00 + i) * fx + p4_load(a01 + i) * fy + p4_load(c0 + i);
    const P4 tk = p4_load(a10 + i) * fx + p4_load(a11 + i) * fy + p4_load(c1 + i);
    const P4 dxf = fx - p4_load(zx + i);
    const P4 dyf = fy - p4_load(zy + i);
    const P4 ok = p4_le(ts & absm, vtsm) & p4_le(tk & absm, vtkm) & p4_gt(dyf, zero) &
                  p4_le(dxf & absm, vmu * dyf);
    al = al & ok;
    cn.lo = _mm_sub_epi64(cn.lo, _mm_castpd_si128(al.lo));
    cn.hi = _mm_sub_epi64(cn.hi, _mm_castpd_si128(al.hi));
    ac = ac + (ts * ts * its2 + tk * tk * itk2);
  };
  int nlive = 0;
  for (int b = 0; b < nb; ++b) {
    const auto lane = [&](int u) { return 4 * b + u < ntd ? -1LL : 0LL; };
    P4 al{_mm_castsi128_pd(_mm_set_epi64x(lane(1), lane(0))),
          _mm_castsi128_pd(_mm_set_epi64x(lane(3), lane(2)))};
    P4 ac = zero;
    I4 cn{_mm_setzero_si128(), _mm_setzero_si128()};
    test(b, order[0], al, ac, cn);
    alive[b] = al;
    acc[b] = ac;
    cnt[b] = cn;
    live[nlive] = b;
    nlive += p4_bits(al) != 0 ? 1 : 0;
  }
  for (int t = 1; t < s && nlive > 0; t += G) {
    int n2 = 0;
    for (int q = 0; q < nlive; ++q) {
      const int b = live[q];
      P4 al = alive[b], ac = acc[b];
      I4 cn = cnt[b];
      for (int g = 0; g < G; ++g) {
        if (t + g < s) test(b, order[t + g], al, ac, cn);
      }
      alive[b] = al;
      acc[b] = ac;
      cnt[b] = cn;
      live[n2] = b;
      n2 += p4_bits(al) != 0 ? 1 : 0;
    }
    nlive = n2;
  }
  for (int b = 0; b < nb; ++b) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(exit_out + 4 * b), cnt[b].lo);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(exit_out + 4 * b + 2), cnt[b].hi);
  }
  int best = -1;
  double best_acc = 0.0;
  for (int q = 0; q < nlive; ++q) {
    const int b = live[q];
    alignas(16) double a[4];
    _mm_store_pd(a, acc[b].lo);
    _mm_store_pd(a + 2, acc[b].hi);
    for (int m = p4_bits(alive[b]); m != 0; m &= m - 1) {
      const int l = __builtin_ctz(static_cast<unsigned>(m));
      if (best < 0 || a[l] < best_acc) {
        best = 4 * b + l;
        best_acc = a[l];
      }
    }
  }
  return best;
}

/// Grouped search (as search_avx2_grouped) with 8 touchdowns per AVX-512 vector.
template <int G>
__attribute__((target("avx512f,avx2"))) int search_avx512_grouped(
    const double* const* mp, const double* fxa, const double* fya, const int* order, int p, int s,
    double tsm, double tkm, double mu, std::int64_t* exit_out) noexcept {
  const int ntd = p - s + 1;
  const int nb = (ntd + 7) / 8;
  __mmask8 alive[32];
  __m512d acc[32];
  __m512i cnt[32];
  int live[32];
  const __m512d vtsm = _mm512_set1_pd(tsm), vtkm = _mm512_set1_pd(tkm), vmu = _mm512_set1_pd(mu);
  const __m512d its2 = _mm512_set1_pd(1.0 / (tsm * tsm)), itk2 = _mm512_set1_pd(1.0 / (tkm * tkm));
  const __m512d zero = _mm512_setzero_pd();
  const __m512i one = _mm512_set1_epi64(1);
  const double *a00 = mp[kA00], *a01 = mp[kA01], *a10 = mp[kA10], *a11 = mp[kA11];
  const double *c0 = mp[kC0], *c1 = mp[kC1], *zx = mp[kZx], *zy = mp[kZy];
  const auto test = [&](int b, int j, __mmask8& al, __m512d& ac, __m512i& cn)
      __attribute__((always_inline, target("avx512f,avx2"))) {
    const __m512d fx = _mm512_set1_pd(fxa[j]);
    const __m512d fy = _mm512_set1_pd(fya[j]);
    const int i = 8 * b + j;
    const __mmask8 was = al;
#define LD(P) _mm512_maskz_loadu_pd(was, P + i)
    const __m512d ts = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(LD(a00), fx), _mm512_mul_pd(LD(a01), fy)), LD(c0));
    const __m512d tk = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(LD(a10), fx), _mm512_mul_pd(LD(a11), fy)), LD(c1));
    const __m512d dxf = _mm512_sub_pd(fx, LD(zx));
    const __m512d dyf = _mm512_sub_pd(fy, LD(zy));
#undef LD
    __mmask8 m = _mm512_mask_cmp_pd_mask(was, _mm512_abs_pd(ts), vtsm, _CMP_LE_OQ);
    m = _mm512_mask_cmp_pd_mask(m, _mm512_abs_pd(tk), vtkm, _CMP_LE_OQ);
    m = _mm512_mask_cmp_pd_mask(m, dyf, zero, _CMP_GT_OQ);
    m = _mm512_mask_cmp_pd_mask(m, _mm512_abs_pd(dxf), _mm512_mul_pd(vmu, dyf), _CMP_LE_OQ);
    cn = _mm512_mask_add_epi64(cn, m, cn, one);
    ac = _mm512_add_pd(ac, _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(ts, ts), its2),
                                         _mm512_mul_pd(_mm512_mul_pd(tk, tk), itk2)));
    al = m;
  };
  int nlive = 0;
  for (int b = 0; b < nb; ++b) {
    const int n = ntd - 8 * b;
    __mmask8 al = static_cast<__mmask8>(n >= 8 ? 0xFF : (1U << n) - 1U);
    __m512d ac = _mm512_setzero_pd();
    __m512i cn = _mm512_setzero_si512();
    test(b, order[0], al, ac, cn);
    alive[b] = al;
    acc[b] = ac;
    cnt[b] = cn;
    live[nlive] = b;
    nlive += al != 0 ? 1 : 0;
  }
  for (int t = 1; t < s && nlive > 0; t += G) {
    int n2 = 0;
    for (int q = 0; q < nlive; ++q) {
      const int b = live[q];
      __mmask8 al = alive[b];
      __m512d ac = acc[b];
      __m512i cn = cnt[b];
      for (int g = 0; g < G; ++g) {
        if (t + g < s) test(b, order[t + g], al, ac, cn);
      }
      alive[b] = al;
      acc[b] = ac;
      cnt[b] = cn;
      live[n2] = b;
      n2 += al != 0 ? 1 : 0;
    }
    nlive = n2;
  }
  for (int b = 0; b < nb; ++b) _mm512_storeu_si512(exit_out + 8 * b, cnt[b]);
  int best = -1;
  double best_acc = 0.0;
  for (int q = 0; q < nlive; ++q) {
    const int b = live[q];
    alignas(64) double a[8];
    _mm512_store_pd(a, acc[b]);
    for (unsigned m = alive[b]; m != 0U; m &= m - 1U) {
      const int l = __builtin_ctz(m);
      if (best < 0 || a[l] < best_acc) {
        best = 8 * b + l;
        best_acc = a[l];
      }
    }
  }
  return best;
}

/// Same search, 8 touchdowns per AVX-512 vector (mask registers; masked loads, so dead lanes and
/// lanes past the last touchdown never read memory).
__attribute__((target("avx512f,avx2"))) int search_avx512_impl(
    const double* const* mp, const double* fxa, const double* fya, const int* order, int p, int s,
    double tsm, double tkm, double mu, std::int64_t* exit_out) noexcept {
  const int ntd = p - s + 1;
  const int nb = (ntd + 7) / 8;
  __mmask8 alive[32];
  __m512d acc[32];
  __m512i cnt[32];
  int live[32];
  int nlive = nb;
  for (int b = 0; b < nb; ++b) {
    const int n = ntd - 8 * b;
    alive[b] = static_cast<__mmask8>(n >= 8 ? 0xFF : (1U << n) - 1U);
    acc[b] = _mm512_setzero_pd();
    cnt[b] = _mm512_setzero_si512();
    live[b] = b;
  }
  const __m512d vtsm = _mm512_set1_pd(tsm), vtkm = _mm512_set1_pd(tkm), vmu = _mm512_set1_pd(mu);
  const __m512d its2 = _mm512_set1_pd(1.0 / (tsm * tsm)), itk2 = _mm512_set1_pd(1.0 / (tkm * tkm));
  const __m512d zero = _mm512_setzero_pd();
  const __m512i one = _mm512_set1_epi64(1);
  const double *a00 = mp[kA00], *a01 = mp[kA01], *a10 = mp[kA10], *a11 = mp[kA11];
  const double *c0 = mp[kC0], *c1 = mp[kC1], *zx = mp[kZx], *zy = mp[kZy];
  for (int t = 0; t < s; ++t) {
    const int j = order[t];
    const __m512d fx = _mm512_set1_pd(fxa[j]);
    const __m512d fy = _mm512_set1_pd(fya[j]);
    int n2 = 0;
    for (int q = 0; q < nlive; ++q) {
      const int b = live[q];
      const int i = 8 * b + j;
      const __mmask8 was = alive[b];
#define LD(P) _mm512_maskz_loadu_pd(was, P + i)
      const __m512d ts = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(LD(a00), fx), _mm512_mul_pd(LD(a01), fy)), LD(c0));
      const __m512d tk = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(LD(a10), fx), _mm512_mul_pd(LD(a11), fy)), LD(c1));
      const __m512d dxf = _mm512_sub_pd(fx, LD(zx));
      const __m512d dyf = _mm512_sub_pd(fy, LD(zy));
#undef LD
      __mmask8 m = _mm512_mask_cmp_pd_mask(was, _mm512_abs_pd(ts), vtsm, _CMP_LE_OQ);
      m = _mm512_mask_cmp_pd_mask(m, _mm512_abs_pd(tk), vtkm, _CMP_LE_OQ);
      m = _mm512_mask_cmp_pd_mask(m, dyf, zero, _CMP_GT_OQ);
      m = _mm512_mask_cmp_pd_mask(m, _mm512_abs_pd(dxf), _mm512_mul_pd(vmu, dyf), _CMP_LE_OQ);
      cnt[b] = _mm512_mask_add_epi64(cnt[b], m, cnt[b], one);
      acc[b] = _mm512_add_pd(acc[b], _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(ts, ts), its2),
                                                   _mm512_mul_pd(_mm512_mul_pd(tk, tk), itk2)));
      alive[b] = m;
      live[n2] = b;
      n2 += m != 0 ? 1 : 0;
    }
    nlive = n2;
    if (nlive == 0) break;
  }
  for (int b = 0; b < nb; ++b) _mm512_storeu_si512(exit_out + 8 * b, cnt[b]);
  int best = -1;
  double best_acc = 0.0;
  for (int q = 0; q < nlive; ++q) {
    const int b = live[q];
    alignas(64) double a[8];
    _mm512_store_pd(a, acc[b]);
    for (unsigned m = alive[b]; m != 0U; m &= m - 1U) {
      const int l = __builtin_ctz(m);
      if (best < 0 || a[l] < best_acc) {
        best = 8 * b + l;
        best_acc = a[l];
      }
    }
  }
  return best;
}

/// The capability entries the early-exit search evaluated, in the diagonal layout (row k =
/// touchdown k): with rank[j] the position of sample j in the test order and e_k the number of
/// samples touchdown k passed, Feasible where rank < e_k, Infeasible where rank == e_k,
/// NotEvaluated after. The row for each e (0..s) is built once (s+1 patterns of up to 64 bytes),
/// then each touchdown's row is one or two 32-byte copies. Returns the number of tests made,
/// sum of min(e_k + 1, s).
__attribute__((target("avx2"))) std::int64_t write_diagonals_avx2(
    std::uint8_t* rd, std::size_t storage, const std::int64_t* ex, const std::uint8_t* rank,
    int ntd, int s, std::uint8_t* patterns) noexcept {
  const __m256i yes = _mm256_set1_epi8(1), no = _mm256_setzero_si256(), skip = _mm256_set1_epi8(2);
  const int chunks = (s + 31) / 32;  // s <= 64 in this prototype
  const __m256i rk0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rank));
  const __m256i rk1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rank + 32));
  for (int e = 0; e <= s; ++e) {
    const __m256i ev = _mm256_set1_epi8(static_cast<char>(e));
    __m256i* pat = reinterpret_cast<__m256i*>(patterns + 64 * e);
    __m256i v = _mm256_blendv_epi8(skip, yes, _mm256_cmpgt_epi8(ev, rk0));
    _mm256_storeu_si256(pat, _mm256_blendv_epi8(v, no, _mm256_cmpeq_epi8(ev, rk0)));
    v = _mm256_blendv_epi8(skip, yes, _mm256_cmpgt_epi8(ev, rk1));
    _mm256_storeu_si256(pat + 1, _mm256_blendv_epi8(v, no, _mm256_cmpeq_epi8(ev, rk1)));
  }
  const auto su = static_cast<std::size_t>(s);
  std::int64_t tests = 0;
  // Rows whose 32/64-byte store stays inside the storage (it spills into the next row, which is
  // written after it); the last rows are copied exactly.
  const std::size_t span = 32U * static_cast<std::size_t>(chunks);
  int k = 0;
  for (; k < ntd && static_cast<std::size_t>(k) * su + span <= storage; ++k) {
    const std::int64_t e = ex[k];
    tests += e < s ? e + 1 : s;
    const __m256i* pat = reinterpret_cast<const __m256i*>(patterns + 64 * e);
    __m256i* d = reinterpret_cast<__m256i*>(rd + static_cast<std::size_t>(k) * su);
    _mm256_storeu_si256(d, _mm256_loadu_si256(pat));
    if (chunks > 1) _mm256_storeu_si256(d + 1, _mm256_loadu_si256(pat + 1));
  }
  for (; k < ntd; ++k) {
    const std::int64_t e = ex[k];
    tests += e < s ? e + 1 : s;
    std::memcpy(rd + static_cast<std::size_t>(k) * su, patterns + 64 * e, su);
  }
  return tests;
}

/// Torques, effort, margins and binding of the chosen stride, 4 samples per vector (same
/// expressions and effort summation order as the library's finish()).
__attribute__((target("avx2"))) void ProtoPlanner::output_avx2(int best, int s,
                                                                sp::PlanResult& out) noexcept {
  const double tsm = limits_.ts_max, tkm = limits_.tk_max, mu = t_->mu();
  const double mu_norm = 1.0 / std::sqrt(1.0 + mu * mu);
  const __m256d vtsm = _mm256_set1_pd(tsm), vtkm = _mm256_set1_pd(tkm), vmu = _mm256_set1_pd(mu);
  const __m256d its2 = _mm256_set1_pd(1.0 / (tsm * tsm)), itk2 = _mm256_set1_pd(1.0 / (tkm * tkm));
  const __m256d one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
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
    // Planner's expression: 1 - 0.5 (ts^2 / ts_max^2 + tk^2 / tk_max^2)
    const __m256d e = _mm256_sub_pd(one, _mm256_mul_pd(half, _mm256_add_pd(
        _mm256_mul_pd(_mm256_mul_pd(ts, ts), its2), _mm256_mul_pd(_mm256_mul_pd(tk, tk), itk2))));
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
  // The library's order: four lane sums (sample j in lane j % 4), then pairwise.
  double lane[4] = {0.0, 0.0, 0.0, 0.0};
  for (int j = 0; j < s; ++j) lane[j % 4] += terms_[static_cast<std::size_t>(j)];
  effort = (lane[0] + lane[1]) + (lane[2] + lane[3]);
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
  if (s_in > cap_.samples || p > cap_.positions || s_in > 64) {  // prototype: s <= 64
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
  if (g_stop_after == 1) return sp::Status::Ok;
  const double v2 = velocity * velocity;
  for (int a = 0; a < 4; ++a) {  // on a row, A_i straight from the table's planner layout
    map_[a] = hb.w == 0.0 ? t.row_array(hb.row, sp::detail::kRowT00 + a) : work(kA00 + a);
  }
  build_avx2(hb, v2, 0, p + 8);
  if (g_stop_after == 2) return sp::Status::Ok;
  const double tsm = limits_.ts_max, tkm = limits_.tk_max, mu = t.mu();
  // Test order: natural, or the largest demanded force first (it fails most touchdowns: the
  // peak of the stride is where the envelope binds), then the others in natural order.
  int jp = 0;
  if (peak_first_) {
    double f2 = -1.0;
    for (int j = 0; j < s; ++j) {
      const double v = fx_[static_cast<std::size_t>(j)] * fx_[static_cast<std::size_t>(j)] +
                       fy_[static_cast<std::size_t>(j)] * fy_[static_cast<std::size_t>(j)];
      if (v > f2) {
        f2 = v;
        jp = j;
      }
    }
  }
  order_[0] = jp;
  rank_[static_cast<std::size_t>(jp)] = 0;
  for (int j = 0, n = 1; j < s; ++j) {
    if (j == jp) continue;
    rank_[static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(n);
    order_[static_cast<std::size_t>(n++)] = j;
  }
  const int* od = order_.data();
  const int best =
      isa_ == Isa::Avx512 ? search_avx512_impl(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data())
      : isa_ == Isa::Sse2Group4 ? search_sse2_grouped<4>(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data())
      : isa_ == Isa::Avx512Group4 ? search_avx512_grouped<4>(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data())
      : isa_ == Isa::Avx2Group8 ? search_avx2_grouped<8>(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data())
      : isa_ == Isa::Avx2Group2 ? search_avx2_grouped<2>(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data())
      : isa_ == Isa::Avx2Group4 ? search_avx2_grouped<4>(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data())
      : isa_ == Isa::Avx2AllBlocks
          ? search_avx2_impl<true>(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data())
          : search_avx2_impl<false>(map_, fx_.data(), fy_.data(), od, p, s, tsm, tkm, mu, exit_.data());
  if (g_stop_after == 3) return sp::Status::Ok;
  // Capability entries and test count of the scalar early-exit search, from each touchdown's
  // first failing sample.
  const int ntd = p - s + 1;
  sp::CapabilityMatrix& R = out.capability;
  R.reset(p, s, sp::CapabilityLayout::Diagonals);
  const std::int64_t tests = write_diagonals_avx2(R.mutable_data(), R.storage(), exit_.data(),
                                                  rank_.data(), ntd, s, patterns_.data());
  out.n_tests = tests;
  if (g_stop_after == 4) return sp::Status::Ok;
  if (best < 0) return sp::Status::Ok;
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
  bool peak_first;
};
const Variant kVariants[] = {
    {"library", true, ProtoPlanner::Isa::Avx2, false},
    {"band_avx2", false, ProtoPlanner::Isa::Avx2, false},
    {"band_avx2_peak", false, ProtoPlanner::Isa::Avx2, true},
    {"band_avx2_peak_g2", false, ProtoPlanner::Isa::Avx2Group2, true},
    {"band_avx2_peak_g4", false, ProtoPlanner::Isa::Avx2Group4, true},
    {"band_avx2_peak_g8", false, ProtoPlanner::Isa::Avx2Group8, true},
    {"band_avx2_g4", false, ProtoPlanner::Isa::Avx2Group4, false},
    {"band_sse2_peak_g4_search", false, ProtoPlanner::Isa::Sse2Group4, true},
    {"band_avx512", false, ProtoPlanner::Isa::Avx512, false},
    {"band_avx512_peak", false, ProtoPlanner::Isa::Avx512, true},
    {"band_avx512_peak_g4", false, ProtoPlanner::Isa::Avx512Group4, true},
};

PROTO_NOINLINE sp::Status call_library(sp::Planner& p, const Demand& d, int s, sp::PlanResult& out) {
  return p.plan(d.f.data(), s, d.h, d.v, out, sp::PlanOptions{false});
}
PROTO_NOINLINE sp::Status call_proto(ProtoPlanner& p, const Demand& d, int s, sp::PlanResult& out) {
  return p.plan(d.f.data(), s, d.h, d.v, out);
}

/// Differences from the library's result: touchdown, effort, torques, margins, binding must be
/// bit for bit equal; capability entries evaluated by both must agree.
long compare(const sp::PlanResult& a, const sp::PlanResult& b, int p, int s) {
  long bad = 0;
  bad += a.feasible != b.feasible || a.touchdown != b.touchdown;
  bad += a.effort != b.effort;
  if (a.feasible && b.feasible) {
    for (int j = 0; j < s; ++j) {
      bad += a.torques(j, 0) != b.torques(j, 0) || a.torques(j, 1) != b.torques(j, 1);
      bad += a.margins[j] != b.margins[j];
      bad += a.binding[static_cast<std::size_t>(j)] != b.binding[static_cast<std::size_t>(j)];
    }
  }
  constexpr auto kNot = sp::Capability::NotEvaluated;
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < s; ++j) {
      const auto x = a.capability.at(i, j), y = b.capability.at(i, j);
      bad += x != kNot && y != kNot && x != y;
    }
  }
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
    else if (k == "--stop-after") g_stop_after = std::atoi(argv[a + 1]);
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
        ProtoPlanner pr(t, sp::Capacity{t.n_positions(), c.s}, v.isa, v.peak_first);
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

  {  // Warm-up (clock ramp, page faults) before the first timed variant: 0.3 s of library calls.
    const CaseIn& c = cases.front();
    sp::EnvelopeTable t;
    if (sp::load_table(c.table.c_str(), t) != sp::Status::Ok) return 2;
    sp::Planner lib(t, sp::Capacity{t.n_positions(), c.s});
    sp::PlanResult out(lib.capacity());
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(300); ++i) {
      do_not_optimize(call_library(lib, c.demands[i % c.demands.size()], c.s, out));
    }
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
      ProtoPlanner pr(t, cap, v.isa, v.peak_first);
      long bad = 0;
      double tests = 0;
      for (const Demand& d : c.demands) {
        if (call_library(lib, d, c.s, ref) != sp::Status::Ok) return 2;
        const sp::Status st = v.library ? call_library(lib, d, c.s, out) : call_proto(pr, d, c.s, out);
        if (st != sp::Status::Ok) return 2;
        if (g_stop_after == 0) bad += compare(ref, out, t.n_positions(), c.s);
        tests += static_cast<double>(out.n_tests) / static_cast<double>(c.demands.size());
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
      std::printf("%-14s %-18s median %7.3f us  p99 %7.3f us  speed-up %5.2fx  tests %6.1f  "
                  "mismatches %ld\n", c.name.c_str(), v.name, med, p99, lib_med / med, tests, bad);
      if (js) {
        std::fprintf(js, "%s  {\"case\": \"%s\", \"variant\": \"%s\", \"median_us\": %.4f, \"p99_us\": %.4f, \"speedup\": %.3f, \"tests_mean\": %.1f, \"mismatches\": %ld}",
                     first ? "" : ",\n", c.name.c_str(), v.name, med, p99, lib_med / med, tests, bad);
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
