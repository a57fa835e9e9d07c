/// @file planner_kernels.inl
/// Body of the planner kernels, compiled by planner_kernels_base.cpp and
/// planner_kernels_avx2.cpp with STRIDEPLAN_KERNEL_NS naming the namespace (see
/// planner_kernels.hpp). Include only from those two files.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "planner_kernels.hpp"
#include "strideplan/capability.hpp"
#include "strideplan/detail/lanes.hpp"

namespace strideplan::detail::STRIDEPLAN_KERNEL_NS {
namespace {

// One point-in-SDFE test, early-exit order of thesis 5.2.3 (torque box, contact, friction).
// The expressions are the lane expressions of test_diagonal4/test_row4, so every path decides
// every entry identically.
inline bool test_cell(const Map& m, int i, Scalar fx, Scalar fy, const Limits& L) noexcept {
  const Scalar ts = m.a00[i] * fx + m.a01[i] * fy + m.c0[i];
  if (!(std::abs(ts) <= L.tsm)) return false;
  const Scalar tk = m.a10[i] * fx + m.a11[i] * fy + m.c1[i];
  if (!(std::abs(tk) <= L.tkm)) return false;
  const Scalar dy = fy - m.zy[i];
  if (!(dy > 0.0)) return false;
  return std::abs(fx - m.zx[i]) <= L.mu * dy;
}

// Samples j0..j0+3 at positions i0..i0+3 (one diagonal): all four tests, branch-free; `term`
// gets (ts/ts_max)^2 + (tk/tk_max)^2 per lane (effort e = 1 - term/2).
inline M4 test_diagonal4(const Map& m, int i0, const Scalar* fx, const Scalar* fy, int j0,
                         const Limits& L, V4& term) noexcept {
  using detail::load4;
  using detail::splat;
  using detail::vabs;
  const V4 Fx = load4(fx + j0);
  const V4 Fy = load4(fy + j0);
  const V4 ts = load4(m.a00 + i0) * Fx + load4(m.a01 + i0) * Fy + load4(m.c0 + i0);
  const V4 tk = load4(m.a10 + i0) * Fx + load4(m.a11 + i0) * Fy + load4(m.c1 + i0);
  const V4 dx = Fx - load4(m.zx + i0);
  const V4 dy = Fy - load4(m.zy + i0);
  term = ts * ts * splat(L.its2) + tk * tk * splat(L.itk2);
  return (vabs(ts) <= splat(L.tsm)) & (vabs(tk) <= splat(L.tkm)) & (dy > splat(0.0)) &
         (vabs(dx) <= splat(L.mu) * dy);
}

// Samples j0..j0+3 at the one position i (one row of R).
inline M4 test_row4(const Map& m, int i, const Scalar* fx, const Scalar* fy, int j0,
                    const Limits& L) noexcept {
  using detail::load4;
  using detail::splat;
  using detail::vabs;
  const V4 Fx = load4(fx + j0);
  const V4 Fy = load4(fy + j0);
  const V4 ts = splat(m.a00[i]) * Fx + splat(m.a01[i]) * Fy + splat(m.c0[i]);
  const V4 tk = splat(m.a10[i]) * Fx + splat(m.a11[i]) * Fy + splat(m.c1[i]);
  const V4 dx = Fx - splat(m.zx[i]);
  const V4 dy = Fy - splat(m.zy[i]);
  return (vabs(ts) <= splat(L.tsm)) & (vabs(tk) <= splat(L.tkm)) & (dy > splat(0.0)) &
         (vabs(dx) <= splat(L.mu) * dy);
}

// Four R entries (bytes 0/1, little-endian lane order) for each 4-bit lane mask.
constexpr std::uint32_t lane_bytes(unsigned bits) noexcept {
  return (bits & 1U) | ((bits >> 1 & 1U) << 8) | ((bits >> 2 & 1U) << 16) |
         ((bits >> 3 & 1U) << 24);
}
constexpr std::uint32_t kLaneBytes[16] = {
    lane_bytes(0),  lane_bytes(1),  lane_bytes(2),  lane_bytes(3),  lane_bytes(4),  lane_bytes(5),
    lane_bytes(6),  lane_bytes(7),  lane_bytes(8),  lane_bytes(9),  lane_bytes(10), lane_bytes(11),
    lane_bytes(12), lane_bytes(13), lane_bytes(14), lane_bytes(15)};
static_assert(static_cast<int>(Capability::Feasible) == 1 &&
                  static_cast<int>(Capability::Infeasible) == 0,
              "kLaneBytes writes Capability values");

// Entries 0..n-1 of a diagonal feasible (n small: inline stores, no library call).
inline void fill_feasible(std::uint8_t* d, int n) noexcept {
  int q = 0;
  for (; q + 4 <= n; q += 4) std::memcpy(d + q, &kLaneBytes[15], 4);
  for (; q < n; ++q) d[q] = 1;
}

// Index of the lowest clear bit of a 4-bit mask that is not 0xF.
inline int first_clear_bit(unsigned bits) noexcept {
  int u = 0;
  while ((bits >> u & 1U) != 0) ++u;
  return u;
}



// Diagonal search (thesis 5.2.3): touchdown k is feasible when all R(k+j, j) hold; the choice
// is the smallest summed term (= the largest summed effort), ties to the smallest k. Visiting
// order does not change the choice, only the work: `first` (e.g. the previous call's touchdown)
// is visited first, then k = 0, 1, ... Work saved:
//  - early exit at the first failing group of four samples; the sample that failed is tried
//    alone first on the next diagonal (neighbouring strides fail at the same phase);
//  - branch and bound: the summed term only grows along a diagonal, so a diagonal stops as soon
//    as its partial sum cannot beat the best one found (its remaining entries stay
//    NotEvaluated).
// With kWriteR, each evaluated entry goes to R in diagonal layout (row k = touchdown k).
template <bool kWriteR>
ScanResult scan_diagonals(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy,
                          const Limits& L, std::uint8_t* R, int first) noexcept {
  constexpr std::uint8_t kYes = static_cast<std::uint8_t>(Capability::Feasible);
  constexpr std::uint8_t kNo = static_cast<std::uint8_t>(Capability::Infeasible);
  const int last_j0 = (s - 1) / 4 * 4;
  const M4 tail = detail::tail_mask(s - last_j0);  // lanes past the last sample
  ScanResult res;
  Scalar best_term = 0.0;
  int hint = -1;
  const int n_touchdowns = p - s + 1;
  if (first < 0 || first >= n_touchdowns) first = 0;
  for (int n = 0; n < n_touchdowns; ++n) {
    // order: first, then 0, 1, ... skipping first
    const int k = n == 0 ? first : (n <= first ? n - 1 : n);
    std::uint8_t* d = R + static_cast<std::size_t>(k) * static_cast<std::size_t>(s);
    if (hint >= 0) {
      ++res.tests;
      if (!test_cell(m, k + hint, fx[hint], fy[hint], L)) {
        if (kWriteR) d[hint] = kNo;
        continue;
      }
    }
    V4 acc = detail::splat(0.0);
    unsigned bits = 0;
    int j0 = 0;
    bool all_ok = true;
    bool pruned = false;
    for (; j0 < s; j0 += 4) {
      V4 term;
      M4 ok = test_diagonal4(m, k + j0, fx, fy, j0, L, term);
      if (j0 == last_j0) {
        ok |= tail;
        term = detail::clear_lanes(term, tail);
      }
      acc += term;
      bits = detail::lane_bits(ok);
      if (bits != 0xFU) {
        all_ok = false;
        break;
      }
      if (res.best >= 0 && j0 != last_j0) {
        const Scalar part = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        if (part > best_term || (part == best_term && k > res.best)) {
          pruned = true;
          break;
        }
      }
    }
    if (all_ok) {
      const int done = pruned && j0 + 4 < s ? j0 + 4 : s;  // entries evaluated
      res.tests += done;
      if (kWriteR) {
        fill_feasible(d, done);
        if (hint >= done) d[hint] = kYes;
      }
      if (pruned) continue;
      const Scalar t = (acc[0] + acc[1]) + (acc[2] + acc[3]);
      if (res.best < 0 || t < best_term || (t == best_term && k < res.best)) {
        res.best = k;
        best_term = t;
      }
      continue;
    }
    const int lanes = s - j0 < 4 ? s - j0 : 4;
    res.tests += j0 + lanes;
    const int fail = j0 + first_clear_bit(bits);
    if (kWriteR) {
      fill_feasible(d, j0);
      if (lanes == 4) {
        std::memcpy(d + j0, &kLaneBytes[bits], 4);
      } else {
        for (int u = 0; u < lanes; ++u) d[j0 + u] = (bits >> u & 1U) != 0 ? kYes : kNo;
      }
      if (hint >= j0 + lanes) d[hint] = kYes;  // passed above, not re-tested
    }
    hint = fail;
  }
  return res;
}


}  // namespace

ScanResult scan(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
                std::uint8_t* R, int first, bool write_r) noexcept {
  return write_r ? scan_diagonals<true>(m, p, s, fx, fy, L, R, first)
                 : scan_diagonals<false>(m, p, s, fx, fy, L, nullptr, first);
}

void fill_rows(const Map& m, int p, int s, const Scalar* fx, const Scalar* fy, const Limits& L,
               std::uint8_t* R) noexcept {
  // Every entry of R, row by row (contiguous writes), same arithmetic as the diagonal search.
  for (int i = 0; i < p; ++i) {
    std::uint8_t* row = R + static_cast<std::size_t>(i) * static_cast<std::size_t>(s);
    for (int j0 = 0; j0 < s; j0 += 4) {
      const M4 ok = test_row4(m, i, fx, fy, j0, L);
      const int lanes = s - j0 < 4 ? s - j0 : 4;
      for (int u = 0; u < lanes; ++u) row[j0 + u] = ok[u] != 0 ? 1 : 0;
    }
  }
}

}  // namespace strideplan::detail::STRIDEPLAN_KERNEL_NS
