/// @file planner_kernels.inl
/// Body of the planner kernels, compiled by planner_kernels_base.cpp and
/// planner_kernels_avx2.cpp with STRIDEPLAN_KERNEL_NS naming the namespace (see
/// planner_kernels.hpp). Include only from those two files.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "detail/stride_map.hpp"
#include "planner_kernels.hpp"
#include "strideplan/capability.hpp"
#include "strideplan/detail/lanes.hpp"
#include "strideplan/detail/sdfe_test.hpp"

namespace strideplan::detail::STRIDEPLAN_KERNEL_NS {
namespace {

// The lanes of the map loops (stride_maps, torque_boxes): four positions per vector where the
// ISA has vector registers (x86-64's SSE2 and AVX, NEON), one position per step elsewhere (e.g.
// Cortex-M7, where four lanes are four times the code for no speed). The same expressions either
// way (detail/stride_map.hpp), so the same bits.
#if defined(__SSE2__) || defined(__ARM_NEON)
using MapLane = V4;
constexpr int kMapWidth = 4;
inline MapLane map_load(const Scalar* p) noexcept { return detail::load4(p); }
inline MapLane map_splat(Scalar x) noexcept { return detail::splat(x); }
inline void map_store(Scalar* dst, MapLane x) noexcept { std::memcpy(dst, &x, sizeof x); }
inline MapLane map_sqrt(MapLane x) noexcept { return detail::vsqrt(x); }
inline MapLane map_div(MapLane a, MapLane b) noexcept { return detail::vdiv(a, b); }
#else
using MapLane = Scalar;
constexpr int kMapWidth = 1;
inline MapLane map_load(const Scalar* p) noexcept { return *p; }
inline MapLane map_splat(Scalar x) noexcept { return x; }
inline void map_store(Scalar* dst, MapLane x) noexcept { *dst = x; }
inline MapLane map_sqrt(MapLane x) noexcept { return std::sqrt(x); }
inline MapLane map_div(MapLane a, MapLane b) noexcept { return a / b; }
#endif

// The point-in-SDFE test of thesis 5.2.3 on four lanes: the maps' torque coordinates
// tau = A F + c (the six multiplications), then detail::sdfe_inside (torque box, contact,
// friction, structural load). The row fill and the band search differ only in which operand is
// broadcast, so every path decides every entry identically.

static_assert(static_cast<int>(Capability::Feasible) == 1 &&
                  static_cast<int>(Capability::Infeasible) == 0,
              "fill_rows writes Capability values");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "fill_rows stores four entries as one little-endian word"
#endif

// Per-lane counts kept as 64-bit integers in a mask's lanes: `n - m` adds 1 where the mask m is
// set (all bits: -1), one operation per test.
inline M4 count_set(M4 n, M4 m) noexcept {
#if defined(STRIDEPLAN_VECTOR_LANES) && defined(__AVX__)
  return n - m;
#elif defined(STRIDEPLAN_VECTOR_LANES)
  return {n.lo - m.lo, n.hi - m.hi};
#else
  for (int u = 0; u < 4; ++u) n[u] -= m[u];
  return n;
#endif
}

// The counts of count_set as doubles, exactly (0 <= n < 2^52: 2^52 + n has n as its mantissa).
inline V4 counts_as_doubles(M4 n) noexcept {
  const V4 two52 = detail::splat(0x1p52);
  M4 bits;
  std::memcpy(&bits, &two52, sizeof bits);
  bits |= n;
  V4 x;
  std::memcpy(&x, &bits, sizeof x);
  return x - two52;
}

// Band search (thesis 5.2.3): touchdown k is feasible when all R(k+j, j) hold; the choice is
// the smallest summed term (= the largest summed effort), ties to the smallest k.
// Four touchdowns per vector: for sample j the positions k + j of touchdowns 4b..4b+3 are
// contiguous in the maps, so one load per map serves a block of four diagonals. Each block keeps
// per lane an alive mask, the number of samples passed and the summed term. Test order: `peak`
// (the largest demanded force: the stride's peak is where the envelope binds, so it ends most
// touchdowns at the first test) against every block, then the other samples in order, one side
// of the peak per pass over the live blocks, each block visit leaving once its lanes all died
// (tested every second sample after the fourth); blocks whose lanes all died leave the live list,
// and the search ends when it is empty. A lane that dies inside a visit is masked: the visit's
// remaining tests of it are wasted work, never a different answer (its count and sum no longer
// change or are never read). Every lane sums its terms in the test order, so the choice does
// not depend on the ISA or on which blocks were still alive.
template <bool kSupply, bool kLoad>
ScanResult scan_band(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy,
                     const Limits& L, std::int32_t* passed, int peak, Scalar* band,
                     int* live) noexcept {
  using detail::clear_lanes;
  using detail::keep_lanes;
  using detail::lane_bits;
  using detail::load4;
  using detail::splat;
  const int ntd = p - s + 1;
  const int nb = (ntd + 3) / 4;
  const SdfeBounds<V4> bounds{splat(L.tsm), splat(L.tkm), splat(L.mu), splat(L.load_max)};
  const V4 its2 = splat(L.its2), itk2 = splat(L.itk2), zero = splat(0.0), one = splat(1.0);
  [[maybe_unused]] const Scalar* const ux = kLoad ? L.ux : nullptr;
  [[maybe_unused]] const Scalar* const uy = kLoad ? L.uy : nullptr;
  // The intervals' arrays in locals: the band state's stores cannot alias them then.
  [[maybe_unused]] const Scalar* const ts_lo = L.ts_lo;
  [[maybe_unused]] const Scalar* const ts_hi = L.ts_hi;
  [[maybe_unused]] const Scalar* const tk_lo = L.tk_lo;
  [[maybe_unused]] const Scalar* const tk_hi = L.tk_hi;
  // Block b's state: band[12 b ..] = alive mask (4 lanes), samples passed, summed term.
  const auto state = [band](int b) noexcept { return band + 12 * static_cast<std::ptrdiff_t>(b); };
  struct Lanes {
    M4 alive;
    M4 passed;  // count_set
    V4 sum;
  };
  const auto load_state = [&](int b) noexcept {
    Lanes x;
    std::memcpy(&x.alive, state(b), sizeof x.alive);
    std::memcpy(&x.passed, state(b) + 4, sizeof x.passed);
    x.sum = load4(state(b) + 8);
    return x;
  };
  const auto passed_of = [&](int b) noexcept {
    M4 n;
    std::memcpy(&n, state(b) + 4, sizeof n);
    return counts_as_doubles(n);
  };
  const auto store_state = [&](int b, const Lanes& x) noexcept {
    std::memcpy(state(b), &x.alive, sizeof x.alive);
    std::memcpy(state(b) + 4, &x.passed, sizeof x.passed);
    std::memcpy(state(b) + 8, &x.sum, sizeof x.sum);
  };
  // The maps in locals: the band state's stores (memcpy) could alias the Map's members.
  const Scalar* const a00 = m.a00;
  const Scalar* const a01 = m.a01;
  const Scalar* const a10 = m.a10;
  const Scalar* const a11 = m.a11;
  const Scalar* const c0 = m.c0;
  const Scalar* const c1 = m.c1;
  const Scalar* const zx = m.zx;
  const Scalar* const zy = m.zy;
  // Sample j on touchdowns 4b..4b+3 (positions i = 4b + j ..): the expressions of fill_rows (the
  // torque box as |tau| <= max without a supply: the same decisions, fewer operations on the hot
  // path).
  const auto test = [&](std::ptrdiff_t i, const Scalar& fxj, const Scalar& fyj, Lanes& x) noexcept {
    const V4 Fx = splat(fxj);
    const V4 Fy = splat(fyj);
    const V4 ts = load4(a00 + i) * Fx + load4(a01 + i) * Fy + load4(c0 + i);
    const V4 tk = load4(a10 + i) * Fx + load4(a11 + i) * Fy + load4(c1 + i);
    const V4 dx = Fx - load4(zx + i);
    const V4 dy = Fy - load4(zy + i);
    M4 ok;
    if constexpr (!kLoad && kSupply) {
      ok = detail::sdfe_inside_interval_unloaded(ts, tk, dx, dy, load4(ts_lo + i), load4(ts_hi + i),
                                                 load4(tk_lo + i), load4(tk_hi + i), bounds.mu);
    } else if constexpr (!kLoad) {
      ok = detail::sdfe_inside_unloaded(ts, tk, dx, dy, bounds);
    } else if constexpr (kSupply) {
      ok = detail::sdfe_inside_interval(ts, tk, dx, dy, load4(ux + i), load4(uy + i),
                                        load4(ts_lo + i), load4(ts_hi + i), load4(tk_lo + i),
                                        load4(tk_hi + i), bounds.mu, bounds.load_max);
    } else {
      ok = detail::sdfe_inside(ts, tk, dx, dy, load4(ux + i), load4(uy + i), bounds);
    }
    x.alive = x.alive & ok;
    x.passed = count_set(x.passed, x.alive);
    x.sum += ts * ts * its2 + tk * tk * itk2;  // read only for lanes alive at the end
  };
  int nlive = 0;
  const M4 all_lanes = detail::head_mask(4);
  const M4 last_lanes = detail::head_mask(ntd - 4 * (nb - 1));  // lanes past ntd start dead
  for (int b = 0; b < nb; ++b) {
    Lanes x{b + 1 < nb ? all_lanes : last_lanes, M4{}, zero};
    test(4 * b + peak, fx[peak], fy[peak], x);
    store_state(b, x);
    live[nlive] = b;
    nlive += lane_bits(x.alive) != 0 ? 1 : 0;
  }
  // The other samples in order, one side of the peak per pass over the live blocks (0..peak-1,
  // then peak+1..s-1; up to 32 samples per pass: GCC's code for the supply's search is ~5 %
  // shorter with the bound): a block visit tests the pass's samples in order with the block's
  // state in registers, the first four, then two at a time while a lane lives (a block leaves the
  // visit once its lanes all died). One index per visit serves its tests.
  for (int j0 = peak == 0 ? 1 : 0; j0 < s && nlive > 0;) {
    const int end = j0 < peak ? peak : s;
    const int g = end - j0 < 32 ? end - j0 : 32;
    const Scalar* const gx = fx + j0;
    const Scalar* const gy = fy + j0;
    int n2 = 0;
    for (int q = 0; q < nlive; ++q) {
      const int b = live[q];
      const std::ptrdiff_t i = 4 * static_cast<std::ptrdiff_t>(b) + j0;
      Lanes x = load_state(b);
      if constexpr (kMapWidth == 4) {
        test(i, gx[0], gy[0], x);
        if (g > 1) test(i + 1, gx[1], gy[1], x);
        if (g > 2) test(i + 2, gx[2], gy[2], x);
        if (g > 3) test(i + 3, gx[3], gy[3], x);
        for (int t = 4; t < g && lane_bits(x.alive) != 0; t += 2) {
          test(i + t, gx[t], gy[t], x);
          if (g > t + 1) test(i + t + 1, gx[t + 1], gy[t + 1], x);
        }
      } else {  // without vector registers one test per step (less code)
        for (int t = 0; t < g && (t < 4 || lane_bits(x.alive) != 0); ++t) {
          test(i + t, gx[t], gy[t], x);
        }
      }
      store_state(b, x);
      live[n2] = b;
      n2 += lane_bits(x.alive) != 0 ? 1 : 0;
    }
    nlive = n2;
    j0 += g;
    if (j0 == peak) ++j0;
  }
  ScanResult res;
  // The entries the search decided: per touchdown the samples it passed and the one it failed,
  // min(passed + 1, s) (lanes past the last touchdown passed 0: they count 1, taken off below).
  const V4 vs = splat(static_cast<Scalar>(s));
  V4 decided = zero;
  for (int b = 0; b < nb; ++b) {
    const V4 pb = passed_of(b);
    const V4 n1 = pb + one;
    decided += smaller(n1, vs);
    // The Band record: samples passed per touchdown (CapabilityMatrix derives the entries).
    if (passed != nullptr && b + 1 < nb) detail::store_int4(passed + 4 * b, pb);
  }
  res.tests = static_cast<std::int64_t>((decided[0] + decided[1]) + (decided[2] + decided[3])) -
              (4 * nb - ntd);
  if (passed != nullptr) {
    std::int32_t last[4];
    detail::store_int4(last, passed_of(nb - 1));
    for (int u = 0; u < ntd - 4 * (nb - 1); ++u) passed[4 * (nb - 1) + u] = last[u];
  }
  Scalar best_term = 0.0;
  for (int q = 0; q < nlive; ++q) {
    const int b = live[q];
    const Lanes x = load_state(b);
    const unsigned bits = lane_bits(x.alive);
    for (int u = 0; u < 4; ++u) {
      if ((bits >> u & 1U) == 0) continue;
      const Scalar t = x.sum[u];
      if (res.best < 0 || t < best_term) {
        res.best = 4 * b + u;
        best_term = t;
      }
    }
  }
  return res;
}

// The row fill with the torque test as an interval per position (kInterval: the supply's, or
// (-max, max) without one, which decides every value as |tau| <= max does, NaN included) or as
// the symmetric box |tau| <= max (two operations fewer per actuator and group); kLoad false: a
// call without a load limit, the test without the load row (sdfe_inside_unloaded, same entries).
template <bool kInterval, bool kLoad>
void fill_rows_impl(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
                    std::uint8_t* R) noexcept {
  using detail::lane_bits;
  using detail::splat;
  const bool supply = L.ts_lo != nullptr;
  const SdfeBounds<V4> bounds{splat(L.tsm), splat(L.tkm), splat(L.mu), splat(L.load_max)};
  const int full = s / 4 * 4;  // samples in whole groups of four
  for (int i = 0; i < p; ++i) {
    std::uint8_t* const row = R + static_cast<std::size_t>(i) * static_cast<std::size_t>(s);
    [[maybe_unused]] V4 ts_lo, ts_hi, tk_lo, tk_hi;
    if constexpr (kInterval) {
      ts_lo = splat(supply ? L.ts_lo[i] : -L.tsm);
      ts_hi = splat(supply ? L.ts_hi[i] : L.tsm);
      tk_lo = splat(supply ? L.tk_lo[i] : -L.tkm);
      tk_hi = splat(supply ? L.tk_hi[i] : L.tkm);
    }
    const V4 a00 = splat(m.a00[i]), a01 = splat(m.a01[i]), c0 = splat(m.c0[i]);
    const V4 a10 = splat(m.a10[i]), a11 = splat(m.a11[i]), c1 = splat(m.c1[i]);
    const V4 zx = splat(m.zx[i]), zy = splat(m.zy[i]);
    [[maybe_unused]] V4 ux, uy;
    if constexpr (kLoad) {
      ux = splat(L.ux[i]);
      uy = splat(L.uy[i]);
    }
    const auto test = [&](int j0) noexcept {
      const V4 Fx = detail::load4(fx + j0);
      const V4 Fy = detail::load4(fy + j0);
      const V4 ts = a00 * Fx + a01 * Fy + c0;
      const V4 tk = a10 * Fx + a11 * Fy + c1;
      if constexpr (kInterval && !kLoad) {
        return lane_bits(detail::sdfe_inside_interval_unloaded(ts, tk, Fx - zx, Fy - zy, ts_lo,
                                                               ts_hi, tk_lo, tk_hi, bounds.mu));
      } else if constexpr (!kLoad) {
        return lane_bits(detail::sdfe_inside_unloaded(ts, tk, Fx - zx, Fy - zy, bounds));
      } else if constexpr (kInterval) {
        return lane_bits(detail::sdfe_inside_interval(ts, tk, Fx - zx, Fy - zy, ux, uy, ts_lo,
                                                      ts_hi, tk_lo, tk_hi, bounds.mu,
                                                      bounds.load_max));
      } else {
        return lane_bits(detail::sdfe_inside(ts, tk, Fx - zx, Fy - zy, ux, uy, bounds));
      }
    };
    for (int j0 = 0; j0 < full; j0 += 4) {
      // Lane u's bit to byte u (little-endian): bits 0..3 land on bits 0, 8, 16, 24.
      const std::uint32_t word = (test(j0) * 0x00204081U) & 0x01010101U;
      std::memcpy(row + j0, &word, sizeof word);
    }
    if (full < s) {
      const unsigned bits = test(full);
      for (int u = 0; u < s - full; ++u) row[full + u] = static_cast<std::uint8_t>(bits >> u & 1U);
    }
  }
}

}  // namespace

ScanResult scan(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
                std::int32_t* passed, int peak, Scalar* band, int* live) noexcept {
  // One instantiation per torque test (the record is written, or not, after the search), and
  // where the lanes are vector registers one more pair without the load row when there is no
  // load limit (without them: less code).
  const bool supply = L.ts_lo != nullptr;
  if constexpr (kMapWidth == 4) {
    if (!(L.load_max < std::numeric_limits<Scalar>::infinity())) {
      return supply ? scan_band<true, false>(m, p, s, fx, fy, L, passed, peak, band, live)
                    : scan_band<false, false>(m, p, s, fx, fy, L, passed, peak, band, live);
    }
  }
  return supply ? scan_band<true, true>(m, p, s, fx, fy, L, passed, peak, band, live)
                : scan_band<false, true>(m, p, s, fx, fy, L, passed, peak, band, live);
}

void stride_maps(const Scalar* lo, const Scalar* hi, std::size_t stride, Scalar wa, Scalar wb,
                 Scalar v2, Scalar* out, std::size_t out_stride, int p) noexcept {
  // detail/stride_map.hpp kMapWidth positions at a time (Planner::constraints: one at a time).
  Scalar* const a00 = out;
  Scalar* const a01 = a00 + out_stride;
  Scalar* const a10 = a01 + out_stride;
  Scalar* const a11 = a10 + out_stride;
  Scalar* const c0 = a11 + out_stride;
  Scalar* const c1 = c0 + out_stride;
  Scalar* const zx = c1 + out_stride;
  Scalar* const zy = zx + out_stride;
  const MapLane vv2 = map_splat(v2);
  if (hi == nullptr) {
    for (int i = 0; i < p; i += kMapWidth) {
      const auto at = [&](int a) noexcept {
        return map_load(lo + static_cast<std::size_t>(a) * stride + i);
      };
      const StrideMap<MapLane> m = stride_map_on_row(at, vv2);
      map_store(c0 + i, m.c0);
      map_store(c1 + i, m.c1);
      map_store(zx + i, m.zx);
      map_store(zy + i, m.zy);
    }
    return;
  }
  const MapLane vwa = map_splat(wa), vwb = map_splat(wb);
  for (int i = 0; i < p; i += kMapWidth) {
    const auto at_lo = [&](int a) noexcept {
      return map_load(lo + static_cast<std::size_t>(a) * stride + i);
    };
    const auto at_hi = [&](int a) noexcept {
      return map_load(hi + static_cast<std::size_t>(a) * stride + i);
    };
    const StrideMap<MapLane> m = stride_map_between(at_lo, at_hi, vwa, vwb, vv2);
    map_store(a00 + i, m.a00);
    map_store(a01 + i, m.a01);
    map_store(a10 + i, m.a10);
    map_store(a11 + i, m.a11);
    map_store(c0 + i, m.c0);
    map_store(c1 + i, m.c1);
    map_store(zx + i, m.zx);
    map_store(zy + i, m.zy);
  }
}

bool load_forces(const Scalar* forces, int s, std::ptrdiff_t stride, Scalar* fx, Scalar* fy,
                 int* peak) noexcept {
  using detail::lane_bits;
  using detail::load4;
  using detail::select;
  using detail::splat;
  using detail::vabs;
  // Finite: x * 0 + y * 0 stays 0 unless x or y is infinite or NaN. Peak: the first sample of
  // largest |F|^2 (each lane keeps its first maximum; the lanes' ties go to the smaller index).
  // Both over groups of four samples in order, contiguous rows while they are copied.
  const V4 zero = splat(0.0);
  constexpr double kLane[4] = {0.0, 1.0, 2.0, 3.0};
  V4 zeros = zero, best = splat(-1.0), best_j = zero, j4 = load4(kLane);
  const V4 four = splat(4.0);
  const auto group = [&](V4 x, V4 y) noexcept {
    zeros += x * zero + y * zero;
    const V4 f2 = x * x + y * y;
    best_j = select(f2 > best, j4, best_j);
    best = larger(f2, best);
    j4 += four;
  };
  int done = 0;
  if (kMapWidth == 4 && stride == 2) {  // contiguous rows: four samples per pair of loads
    for (; done + 4 <= s; done += 4) {
      V4 x, y;
      detail::deinterleave4(forces + 2 * done, x, y);
      std::memcpy(fx + done, &x, sizeof x);
      std::memcpy(fy + done, &y, sizeof y);
      group(x, y);
    }
  }
  for (int j = done; j < s; ++j) {
    fx[j] = forces[j * stride];
    fy[j] = forces[j * stride + 1];
  }
  std::memcpy(fx + s, &zero, sizeof zero);  // padding lanes
  std::memcpy(fy + s, &zero, sizeof zero);
  for (int j = done; j < s; j += 4) group(load4(fx + j), load4(fy + j));
  if (lane_bits(vabs(zeros) <= zero) != 0xFU) return false;
  int p = static_cast<int>(best_j[0]);
  Scalar f = best[0];
  for (int u = 1; u < 4; ++u) {
    const int ju = static_cast<int>(best_j[u]);
    if (best[u] > f || (best[u] == f && ju < p)) {
      f = best[u];
      p = ju;
    }
  }
  *peak = p;
  return true;
}

namespace {

// The torque test of finish's margins: the supply's intervals, (-max, max), or either as the
// call's Limits say.
enum class TorqueTest { Interval, Box, Either };
// The load row's margin: computed (a load limit), +inf without computing it (none), or as the
// call's Limits say.
enum class LoadRow { Limit, None, Either };

// finish's body for one torque test and load row.
template <TorqueTest kTest, LoadRow kLoad>
Scalar finish_impl(const Map& m, int best, int s, const Scalar* fx, const Scalar* fy,
                   const Limits& L, Scalar* scratch, Scalar* torques, Scalar* margins,
                   Constraint* binding) noexcept {
  using detail::load4;
  using detail::select;
  using detail::splat;
  using detail::vabs;
  using detail::vdiv;
  using detail::vsqrt;
  const Scalar mu = L.mu;
  const Scalar mu_norm = 1.0 / std::sqrt(1.0 + mu * mu);
  const Scalar* const a00 = m.a00 + best;
  const Scalar* const a01 = m.a01 + best;
  const Scalar* const a10 = m.a10 + best;
  const Scalar* const a11 = m.a11 + best;
  const Scalar* const c0 = m.c0 + best;
  const Scalar* const c1 = m.c1 + best;
  const Scalar* const zx = m.zx + best;
  const Scalar* const zy = m.zy + best;
  [[maybe_unused]] const Scalar* const ux = kLoad == LoadRow::None ? nullptr : L.ux + best;
  [[maybe_unused]] const Scalar* const uy = kLoad == LoadRow::None ? nullptr : L.uy + best;
  const V4 vtsm = splat(L.tsm), vtkm = splat(L.tkm), vmu = splat(mu), vmn = splat(mu_norm);
  const V4 its2 = splat(L.its2), itk2 = splat(L.itk2), one = splat(1.0), half = splat(0.5);
  const bool supply = kTest == TorqueTest::Interval || (kTest == TorqueTest::Either && L.ts_lo);
  const V4 n_tsm = splat(-L.tsm), n_tkm = splat(-L.tkm), vlm = splat(L.load_max);
  const bool limited =
      kLoad == LoadRow::Limit ||
      (kLoad == LoadRow::Either && L.load_max < std::numeric_limits<Scalar>::infinity());
  // Four samples at a time; lanes past s read the padding (forces 0, maps in bounds) and are
  // masked out of the effort and never stored.
  const M4 all = detail::head_mask(4), last = detail::head_mask(s - (s - 1) / 4 * 4);
  V4 effort4 = splat(0.0);
  for (int j = 0; j < s; j += 4) {
    const V4 Fx = load4(fx + j), Fy = load4(fy + j);
    const V4 b00 = load4(a00 + j), b01 = load4(a01 + j), b10 = load4(a10 + j), b11 = load4(a11 + j);
    const V4 ts = b00 * Fx + b01 * Fy + load4(c0 + j);
    const V4 tk = b10 * Fx + b11 * Fy + load4(c1 + j);
    effort4 +=
        detail::keep_lanes(one - half * (ts * ts * its2 + tk * tk * itk2), j + 4 <= s ? all : last);
    // Margin candidates in Envelope::margin's order (shoulder, knee, contact, friction, load):
    // the smallest wins, ties to the first (the load's load_max - u . d is +inf without a limit).
    const V4 dyf = Fy - load4(zy + j);
    const V4 dxf = Fx - load4(zx + j);
    const V4 m_friction = (vmu * dyf - vabs(dxf)) * vmn;
    // Distance to the nearer end of each torque interval, min(hi - tau, tau - lo) (negative
    // outside it): the supply's intervals, or (-max, max), where it is max - |tau| bit for bit
    // (tau - (-max) is tau + max, and rounding keeps the smaller of the two the smaller).
    const int at = best + j;
    const V4 s_hi = (supply ? load4(L.ts_hi + at) : vtsm) - ts;
    const V4 s_lo = ts - (supply ? load4(L.ts_lo + at) : n_tsm);
    const V4 k_hi = (supply ? load4(L.tk_hi + at) : vtkm) - tk;
    const V4 k_lo = tk - (supply ? load4(L.tk_lo + at) : n_tkm);
    const V4 m_knee = vdiv(smaller(k_lo, k_hi), vsqrt(b10 * b10 + b11 * b11));
    V4 v = vdiv(smaller(s_lo, s_hi), vsqrt(b00 * b00 + b01 * b01));
    V4 code = splat(0.0);
    M4 lt = v > m_knee;
    v = select(lt, m_knee, v);
    code = select(lt, one, code);
    lt = v > dyf;
    v = select(lt, dyf, v);
    code = select(lt, splat(2.0), code);
    lt = v > m_friction;
    v = select(lt, m_friction, v);
    code = select(lt, splat(3.0), code);
    // Without a limit the candidate is +inf whatever u . d (finite): not computed.
    const V4 m_load =
        limited ? vlm - detail::axial_force(load4(ux + j), load4(uy + j), dxf, dyf) : vlm;
    lt = v > m_load;
    v = select(lt, m_load, v);
    code = select(lt, splat(static_cast<double>(Constraint::Load)), code);
    std::int8_t codes[4];
    detail::store_int8x4(codes, code);
    // A whole group straight into the results where the lanes are vector registers; the last
    // group's lanes below s (every group without vector registers: less code) through the
    // scratch buffer.
    if (kMapWidth == 4 && s - j >= 4) {
      detail::interleave4(torques + 2 * j, ts, tk);
      std::memcpy(margins + j, &v, sizeof v);
      std::memcpy(binding + j, codes, sizeof codes);
    } else {
      detail::interleave4(scratch, ts, tk);
      std::memcpy(scratch + 8, &v, sizeof v);
      for (int u = 0; u < (s - j < 4 ? s - j : 4); ++u) {
        torques[2 * (j + u)] = scratch[2 * u];
        torques[2 * (j + u) + 1] = scratch[2 * u + 1];
        margins[j + u] = scratch[8 + u];
        binding[j + u] = static_cast<Constraint>(codes[u]);
      }
    }
  }
  // Summed effort: four lane sums, then pairwise (the same on every ISA).
  const Scalar effort = (effort4[0] + effort4[1]) + (effort4[2] + effort4[3]);
  return effort;
}

}  // namespace

Scalar finish(const Map& m, int best, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
              Scalar* scratch, Scalar* torques, Scalar* margins, Constraint* binding) noexcept {
  // The expressions of the search (torques, terms) and of Envelope::margin, four samples per
  // vector (sqrt and division included: correctly rounded, so every ISA gives the same bits).
  // One body per torque test and load row where the lanes are vector registers (no test of the
  // supply or the limit per group), one for all without them (less code).
  if constexpr (kMapWidth == 4) {
    const bool load = L.load_max < std::numeric_limits<Scalar>::infinity();
    if (L.ts_lo != nullptr) {
      return load ? finish_impl<TorqueTest::Interval, LoadRow::Limit>(
                        m, best, s, fx, fy, L, scratch, torques, margins, binding)
                  : finish_impl<TorqueTest::Interval, LoadRow::None>(m, best, s, fx, fy, L, scratch,
                                                                     torques, margins, binding);
    }
    return load ? finish_impl<TorqueTest::Box, LoadRow::Limit>(m, best, s, fx, fy, L, scratch,
                                                               torques, margins, binding)
                : finish_impl<TorqueTest::Box, LoadRow::None>(m, best, s, fx, fy, L, scratch,
                                                              torques, margins, binding);
  }
  return finish_impl<TorqueTest::Either, LoadRow::Either>(m, best, s, fx, fy, L, scratch, torques,
                                                          margins, binding);
}

void leg_axes(Scalar x0, Scalar dx, Scalar h, Scalar* ux, Scalar* uy, int p) noexcept {
  // detail/leg_axis.hpp's expressions on x_i = x0 + i dx (detail::position_x) kMapWidth positions
  // at a time: sqrt and division correctly rounded, so the bits of leg_axis on every ISA.
  static constexpr Scalar kLane[4] = {0.0, 1.0, 2.0, 3.0};
  const MapLane vx0 = map_splat(x0), vdx = map_splat(dx), vh = map_splat(h), hh = vh * vh;
  for (int i = 0; i < p; i += kMapWidth) {
    const MapLane x = vx0 + (map_splat(static_cast<Scalar>(i)) + map_load(kLane)) * vdx;
    const MapLane r = map_sqrt(x * x + hh);
    map_store(ux + i, map_div(x, r));
    map_store(uy + i, map_div(vh, r));
  }
}

void torque_boxes(const Scalar* lo, const Scalar* hi, std::size_t stride, Scalar wa, Scalar wb,
                  Scalar v, const DriveBounds& shoulder, const DriveBounds& knee, Scalar ts_max,
                  Scalar tk_max, Scalar* out, std::size_t out_stride, int p) noexcept {
  // detail/stride_map.hpp's rate_interval kMapWidth positions at a time (Planner::constraints:
  // one), one actuator per loop (its constants stay in registers).
  const MapLane vv = map_splat(v), vwa = map_splat(wa), vwb = map_splat(wb);
  const auto actuator = [&](int rate, const DriveBounds& d, Scalar tau_max, Scalar* __restrict i_lo,
                            Scalar* __restrict i_hi) noexcept {
    const MapLane tmax = map_splat(tau_max);
    for (int i = 0; i < p; i += kMapWidth) {
      const auto at_lo = [&](int a) noexcept {
        return map_load(lo + static_cast<std::size_t>(a) * stride + i);
      };
      const auto at_hi = [&](int a) noexcept {
        return map_load(hi + static_cast<std::size_t>(a) * stride + i);
      };
      const MapLane g = hi == nullptr ? at_lo(rate) : blend_rows(at_lo, at_hi, vwa, vwb, rate);
      MapLane l, h;
      rate_interval(d, tmax, g, vv, l, h);
      map_store(i_lo + i, l);
      map_store(i_hi + i, h);
    }
  };
  actuator(kRowRateS, shoulder, ts_max, out, out + out_stride);
  actuator(kRowRateK, knee, tk_max, out + 2 * out_stride, out + 3 * out_stride);
}

void fill_rows(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
               std::uint8_t* R) noexcept {
  // Every entry of R, row by row (contiguous writes), same arithmetic as the diagonal search.
  // Each row's coefficients are splatted once (the byte stores into R may alias the maps, so
  // they would be reloaded per group), and four entries go out as one 32-bit word. With vector
  // registers the symmetric box without a supply; without them the interval body serves both
  // (code size over a few instructions per group), and with vector registers a body without the
  // load row for a call without a load limit (as scan).
  if constexpr (kMapWidth == 4) {
    const bool load = L.load_max < std::numeric_limits<Scalar>::infinity();
    if (L.ts_lo == nullptr) {
      load ? fill_rows_impl<false, true>(m, p, s, fx, fy, L, R)
           : fill_rows_impl<false, false>(m, p, s, fx, fy, L, R);
    } else {
      load ? fill_rows_impl<true, true>(m, p, s, fx, fy, L, R)
           : fill_rows_impl<true, false>(m, p, s, fx, fy, L, R);
    }
  } else {
    fill_rows_impl<true, true>(m, p, s, fx, fy, L, R);
  }
}

}  // namespace strideplan::detail::STRIDEPLAN_KERNEL_NS
