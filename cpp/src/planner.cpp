/// @file planner.cpp
/// The planner (thesis 5.2.3, 5.2.4). Per call: one affine map per position for (h, v) (four
/// multiply-adds per position on a height row, thanks to the load-time planner layout), then the
/// diagonal search of the capability matrix, four samples at a time with early exit, ranked by
/// actuator effort; the torque profile and margins of the chosen stride fall out of the same maps.
#include "strideplan/planner.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "strideplan/detail/assert.hpp"
#include "strideplan/detail/lanes.hpp"

namespace strideplan {

namespace {

using detail::V4;
using detail::M4;

std::size_t padded(int n) noexcept {
  // Rounded up to 4, plus 4: a 4-wide load may start at any index < n.
  return (static_cast<std::size_t>(n > 0 ? n : 0) + 3U) / 4U * 4U + 4U;
}

bool limits_valid(const TorqueLimits& l) noexcept {
  return std::isfinite(l.ts_max) && std::isfinite(l.tk_max) && l.ts_max > 0.0 && l.tk_max > 0.0;
}

// Workspace arrays: the map of this call (positions) then the forces (samples).
enum Slot : int { kA00 = 0, kA01, kA10, kA11, kC0, kC1, kZx, kZy, kMapSlots };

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

struct ScanResult {
  int best = -1;
  std::int64_t tests = 0;
};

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

// out = a + v2 b (one coefficient of the stride primitive at speed v).
void affine_v2(Scalar* __restrict out, const Scalar* __restrict a, const Scalar* __restrict b,
               Scalar v2, int p) noexcept {
  for (int i = 0; i < p; ++i) out[i] = a[i] + v2 * b[i];
}

// out = wa a + wb b (a coefficient blended between two height rows).
void blend(Scalar* __restrict out, const Scalar* __restrict a, const Scalar* __restrict b,
           Scalar wa, Scalar wb, int p) noexcept {
  for (int i = 0; i < p; ++i) out[i] = wa * a[i] + wb * b[i];
}

// out = (wa a + wb b) + v2 (wa axx + wb bxx).
void blend_v2(Scalar* __restrict out, const Scalar* __restrict a, const Scalar* __restrict b,
              const Scalar* __restrict axx, const Scalar* __restrict bxx, Scalar wa, Scalar wb,
              Scalar v2, int p) noexcept {
  for (int i = 0; i < p; ++i) out[i] = (wa * a[i] + wb * b[i]) + v2 * (wa * axx[i] + wb * bxx[i]);
}

// c = -(A fa): the torque offset of each position from its blended Tinv and F_za.
void offsets(Scalar* __restrict c0, Scalar* __restrict c1, const Scalar* __restrict a00,
             const Scalar* __restrict a01, const Scalar* __restrict a10,
             const Scalar* __restrict a11, const Scalar* __restrict fax,
             const Scalar* __restrict fay, int p) noexcept {
  for (int i = 0; i < p; ++i) {
    c0[i] = -(a00[i] * fax[i] + a01[i] * fay[i]);
    c1[i] = -(a10[i] * fax[i] + a11[i] * fay[i]);
  }
}

void mark_infeasible(PlanResult& out, int p, int s) noexcept {
  out.feasible = false;
  out.touchdown = -1;
  out.touchdown_x = 0.0;
  out.effort = 0.0;
  out.n_tests = 0;
  out.n_samples = s;
  out.n_positions = p;
}

}  // namespace

PlanResult::PlanResult(Capacity cap)
    : torques(Torques::Zero(cap.samples > 0 ? cap.samples : 0, 2)),
      margins(Eigen::VectorXd::Zero(cap.samples > 0 ? cap.samples : 0)),
      binding(static_cast<std::size_t>(cap.samples > 0 ? cap.samples : 0), Constraint::Contact),
      capability(cap),
      capacity_{cap.positions > 0 ? cap.positions : 0, cap.samples > 0 ? cap.samples : 0} {}

Planner::Planner(const EnvelopeTable& table, Capacity capacity)
    : Planner(table, capacity, table.limits()) {}

Planner::Planner(const EnvelopeTable& table, Capacity capacity, TorqueLimits limits)
    : table_(&table),
      capacity_{capacity.positions > 0 ? capacity.positions : 0,
                capacity.samples > 0 ? capacity.samples : 0},
      limits_(limits),
      limits_ok_(limits_valid(limits)),
      stride_(padded(capacity_.positions)),
      fstride_(padded(capacity_.samples)) {
  work_.assign(stride_ * static_cast<std::size_t>(kMapSlots) + 2U * fstride_, 0.0);
}

Status Planner::set_limits(TorqueLimits limits) noexcept {
  if (!limits_valid(limits)) return Status::ErrorInvalidArgument;
  limits_ = limits;
  limits_ok_ = true;
  return Status::Ok;
}

void Planner::reset_limits() noexcept {
  limits_ = table_->limits();
  limits_ok_ = limits_valid(limits_);
}

Status Planner::plan(const Eigen::Ref<const Forces>& forces, Scalar height, Scalar velocity,
                     PlanResult& out, const PlanOptions& opt) noexcept {
  return plan_strided(forces.data(), forces.rows(), forces.outerStride(), height, velocity, out,
                      opt);
}

Status Planner::plan(const Scalar* forces, int s, Scalar height, Scalar velocity,
                     PlanResult& out, const PlanOptions& opt) noexcept {
  return plan_strided(forces, s, 2, height, velocity, out, opt);
}

void Planner::build_maps(const HeightBlend& hb, Scalar v2, int p) noexcept {
  using namespace detail;  // RowArray names
  const EnvelopeTable& t = *table_;
  Scalar* const w = work_.data();
  Scalar* __restrict c0 = w + kC0 * stride_;
  Scalar* __restrict c1 = w + kC1 * stride_;
  Scalar* __restrict zx = w + kZx * stride_;
  Scalar* __restrict zy = w + kZy * stride_;
  const int r = hb.row;
  const auto row = [&](int rr, int a) noexcept { return t.row_array(rr, a); };
  map_[kC0] = c0;
  map_[kC1] = c1;
  map_[kZx] = zx;
  map_[kZy] = zy;
  if (hb.w == 0.0) {
    // On a row: A_i straight from the table, c and z affine in v^2.
    for (int a = 0; a < 4; ++a) map_[a] = row(r, kRowT00 + a);
    affine_v2(c0, row(r, kRowC0), row(r, kRowC0xx), v2, p);
    affine_v2(c1, row(r, kRowC1), row(r, kRowC1xx), v2, p);
    affine_v2(zx, row(r, kRowZx), row(r, kRowZxxx), v2, p);
    affine_v2(zy, row(r, kRowZy), row(r, kRowZyxx), v2, p);  // +inf stays +inf: unreachable
    return;
  }
  // Between rows r and r+1: blend every coefficient, (1-w) c_r + w c_{r+1} (tables/README.md),
  // then c = -Tinv F_za of the blended cell.
  Scalar* __restrict a00 = w + kA00 * stride_;
  Scalar* __restrict a01 = w + kA01 * stride_;
  Scalar* __restrict a10 = w + kA10 * stride_;
  Scalar* __restrict a11 = w + kA11 * stride_;
  map_[kA00] = a00;
  map_[kA01] = a01;
  map_[kA10] = a10;
  map_[kA11] = a11;
  const Scalar wb = hb.w;
  const Scalar wa = 1.0 - wb;
  blend(a00, row(r, kRowT00), row(r + 1, kRowT00), wa, wb, p);
  blend(a01, row(r, kRowT01), row(r + 1, kRowT01), wa, wb, p);
  blend(a10, row(r, kRowT10), row(r + 1, kRowT10), wa, wb, p);
  blend(a11, row(r, kRowT11), row(r + 1, kRowT11), wa, wb, p);
  // F_za of the blended cell goes to the (still free) zx/zy arrays first, then z.
  blend_v2(zx, row(r, kRowFax), row(r + 1, kRowFax), row(r, kRowFaxx), row(r + 1, kRowFaxx), wa,
           wb, v2, p);
  blend_v2(zy, row(r, kRowFay), row(r + 1, kRowFay), row(r, kRowFayxx), row(r + 1, kRowFayxx),
           wa, wb, v2, p);
  offsets(c0, c1, a00, a01, a10, a11, zx, zy, p);
  blend_v2(zx, row(r, kRowZx), row(r + 1, kRowZx), row(r, kRowZxxx), row(r + 1, kRowZxxx), wa,
           wb, v2, p);
  // An unreachable row has Zy = +inf: (both weights > 0) the blend is unreachable too.
  blend_v2(zy, row(r, kRowZy), row(r + 1, kRowZy), row(r, kRowZyxx), row(r + 1, kRowZyxx), wa,
           wb, v2, p);
}

Status Planner::plan_strided(const Scalar* forces, Eigen::Index s_in, Eigen::Index stride,
                             Scalar height, Scalar velocity, PlanResult& out,
                             const PlanOptions& opt) noexcept {
  const EnvelopeTable& t = *table_;
  // Input checks, in the documented order.
  if (!t.loaded()) {
    mark_infeasible(out, 0, 0);
    return Status::ErrorNoTable;
  }
  const int p = t.n_positions();
  const Capacity oc = out.capacity();
  if (oc.positions < capacity_.positions || oc.samples < capacity_.samples ||
      out.torques.rows() < capacity_.samples || out.margins.size() < capacity_.samples ||
      out.binding.size() < static_cast<std::size_t>(capacity_.samples) ||
      out.capability.storage() < static_cast<std::size_t>(capacity_.positions) *
                                     static_cast<std::size_t>(capacity_.samples)) {
    mark_infeasible(out, 0, 0);
    return Status::ErrorResultCapacity;
  }
  if (s_in <= 0) {
    mark_infeasible(out, p, 0);
    return Status::ErrorEmptyProfile;
  }
  if (s_in > capacity_.samples || p > capacity_.positions) {
    mark_infeasible(out, p, 0);
    return Status::ErrorCapacity;
  }
  const int s = static_cast<int>(s_in);
  mark_infeasible(out, p, s);
  if (s > p) return Status::ErrorTooManySamples;
  HeightBlend hb;
  if (t.locate_height(height, hb) != Status::Ok) return Status::ErrorHeightOutOfRange;
  if (!std::isfinite(velocity) || !(velocity > 0.0) || velocity < t.v_min() ||
      velocity > t.v_max()) {
    return Status::ErrorVelocityOutOfRange;
  }
  if (forces == nullptr) return Status::ErrorInvalidArgument;
  Scalar* const w = work_.data();
  Scalar* __restrict fx = w + kMapSlots * stride_;
  Scalar* __restrict fy = fx + fstride_;
  bool finite = true;
  for (int j = 0; j < s; ++j) {
    const Scalar x = forces[j * stride];
    const Scalar y = forces[j * stride + 1];
    fx[j] = x;
    fy[j] = y;
    finite = finite && std::isfinite(x) && std::isfinite(y);
  }
  if (!finite) return Status::ErrorNonFiniteForce;
  if (!limits_ok_) return Status::ErrorInvalidArgument;
  for (int j = s; j < s + 4; ++j) fx[j] = fy[j] = 0.0;  // padding lanes (masked)

  build_maps(hb, velocity * velocity, p);
  const Map m{map_[kA00], map_[kA01], map_[kA10], map_[kA11],
              map_[kC0],  map_[kC1],  map_[kZx],  map_[kZy]};
  const Scalar tsm = limits_.ts_max;
  const Scalar tkm = limits_.tk_max;
  const Scalar mu = t.mu();
  const Limits L{tsm, tkm, mu, 1.0 / (tsm * tsm), 1.0 / (tkm * tkm)};

  CapabilityMatrix& R = out.capability;
  ScanResult res;
  if (opt.full_capability) {
    // Every entry of R, row by row (contiguous writes), then the same diagonal search as the
    // fast path (identical arithmetic, so R and the choice agree entry for entry).
    R.reset(p, s, CapabilityLayout::Rows);
    std::uint8_t* rd = R.mutable_data();
    for (int i = 0; i < p; ++i) {
      std::uint8_t* row = rd + static_cast<std::size_t>(i) * static_cast<std::size_t>(s);
      for (int j0 = 0; j0 < s; j0 += 4) {
        const M4 ok = test_row4(m, i, fx, fy, j0, L);
        const int lanes = s - j0 < 4 ? s - j0 : 4;
        for (int u = 0; u < lanes; ++u) row[j0 + u] = ok[u] != 0 ? 1 : 0;
      }
    }
    res = scan_diagonals<false>(m, p, s, fx, fy, L, nullptr, last_touchdown_);
    res.tests += static_cast<std::int64_t>(p) * s;
  } else {
    R.reset(p, s, CapabilityLayout::Diagonals);
    res = scan_diagonals<true>(m, p, s, fx, fy, L, R.mutable_data(), last_touchdown_);
  }
  out.n_tests = res.tests;
  if (res.best >= 0) last_touchdown_ = res.best;
  if (res.best < 0) return Status::Ok;

  // Torque profile (thesis 5.2.4), effort, margins and binding constraints of the chosen stride.
  const int best = res.best;
  out.feasible = true;
  out.touchdown = best;
  out.touchdown_x = t.x(best);
  const Scalar mu_norm = 1.0 / std::sqrt(1.0 + mu * mu);
  Scalar effort = 0.0;
  for (int j = 0; j < s; ++j) {
    const int i = best + j;
    const Scalar ts = m.a00[i] * fx[j] + m.a01[i] * fy[j] + m.c0[i];
    const Scalar tk = m.a10[i] * fx[j] + m.a11[i] * fy[j] + m.c1[i];
    out.torques(j, 0) = ts;
    out.torques(j, 1) = tk;
    effort += 1.0 - 0.5 * (ts * ts * L.its2 + tk * tk * L.itk2);
    const Scalar dxf = fx[j] - m.zx[i];
    const Scalar dyf = fy[j] - m.zy[i];
    const Scalar mg[4] = {
        (tsm - std::abs(ts)) / std::sqrt(m.a00[i] * m.a00[i] + m.a01[i] * m.a01[i]),
        (tkm - std::abs(tk)) / std::sqrt(m.a10[i] * m.a10[i] + m.a11[i] * m.a11[i]),
        dyf,
        (mu * dyf - std::abs(dxf)) * mu_norm,
    };
    int arg = 0;
    for (int c = 1; c < 4; ++c) {
      if (mg[c] < mg[arg]) arg = c;
    }
    out.margins[j] = mg[arg];
    out.binding[static_cast<std::size_t>(j)] = static_cast<Constraint>(arg);
  }
  out.effort = effort;
  STRIDEPLAN_ASSERT(std::isfinite(effort));
  return Status::Ok;
}

}  // namespace strideplan
