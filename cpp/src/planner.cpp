/// @file planner.cpp
/// The planner (thesis 5.2.3, 5.2.4): per call, one affine map per position for (h, v), then
/// the diagonal search of the capability matrix with early exit, ranked by actuator effort.
#include "strideplan/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "strideplan/detail/assert.hpp"

namespace strideplan {

namespace {

constexpr std::size_t round4(int n) noexcept {
  return (static_cast<std::size_t>(n > 0 ? n : 0) + 3U) / 4U * 4U;
}

bool limits_valid(const TorqueLimits& l) noexcept {
  return std::isfinite(l.ts_max) && std::isfinite(l.tk_max) && l.ts_max > 0.0 && l.tk_max > 0.0;
}

// Workspace arrays, each `stride` doubles (positions) except fx, fy (samples).
enum Slot : int { kA00 = 0, kA01, kA10, kA11, kC0, kC1, kZx, kZy, kSlots };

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
      stride_(round4(capacity_.positions)) {
  work_.assign(stride_ * static_cast<std::size_t>(kSlots) + 2U * round4(capacity_.samples), 0.0);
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
  const EnvelopeTable& t = *table_;
  Scalar* const w = work_.data();
  Scalar* __restrict a00 = w + kA00 * stride_;
  Scalar* __restrict a01 = w + kA01 * stride_;
  Scalar* __restrict a10 = w + kA10 * stride_;
  Scalar* __restrict a11 = w + kA11 * stride_;
  Scalar* __restrict c0 = w + kC0 * stride_;
  Scalar* __restrict c1 = w + kC1 * stride_;
  Scalar* __restrict zx = w + kZx * stride_;
  Scalar* __restrict zy = w + kZy * stride_;
  constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();
  const int r = hb.row;
  const std::uint8_t* va = t.valid_row(r);
  const Scalar* q[kStrideCoeffs];
  for (int c = 0; c < kStrideCoeffs; ++c) q[c] = t.stride_coeff(r, c);
  if (hb.w == 0.0) {
    for (int i = 0; i < p; ++i) {
      const Scalar t00 = q[kTinv00][i], t01 = q[kTinv01][i];
      const Scalar t10 = q[kTinv10][i], t11 = q[kTinv11][i];
      const Scalar fax = q[kFzaP0x][i] + v2 * q[kFzaPxxX][i];
      const Scalar fay = q[kFzaP0y][i] + v2 * q[kFzaPxxY][i];
      a00[i] = t00;
      a01[i] = t01;
      a10[i] = t10;
      a11[i] = t11;
      c0[i] = -(t00 * fax + t01 * fay);
      c1[i] = -(t10 * fax + t11 * fay);
      zx[i] = q[kFzfP0x][i] + v2 * q[kFzfPxxX][i];
      // An unreachable cell fails the contact test (d_y = F_y - inf < 0): no branch later.
      zy[i] = va[i] != 0 ? q[kFzfP0y][i] + v2 * q[kFzfPxxY][i] : kInf;
    }
    return;
  }
  const std::uint8_t* vb = t.valid_row(r + 1);
  const Scalar* u[kStrideCoeffs];
  for (int c = 0; c < kStrideCoeffs; ++c) u[c] = t.stride_coeff(r + 1, c);
  const Scalar wb = hb.w;
  const Scalar wa = 1.0 - wb;
  for (int i = 0; i < p; ++i) {
    // Same expression as EnvelopeTable::envelope(): (1-w) c_r + w c_{r+1}.
    const auto b = [&](int c) noexcept { return wa * q[c][i] + wb * u[c][i]; };
    const Scalar t00 = b(kTinv00), t01 = b(kTinv01), t10 = b(kTinv10), t11 = b(kTinv11);
    const Scalar fax = b(kFzaP0x) + b(kFzaPxxX) * v2;
    const Scalar fay = b(kFzaP0y) + b(kFzaPxxY) * v2;
    a00[i] = t00;
    a01[i] = t01;
    a10[i] = t10;
    a11[i] = t11;
    c0[i] = -(t00 * fax + t01 * fay);
    c1[i] = -(t10 * fax + t11 * fay);
    zx[i] = b(kFzfP0x) + b(kFzfPxxX) * v2;
    zy[i] = (va[i] & vb[i]) != 0 ? b(kFzfP0y) + b(kFzfPxxY) * v2 : kInf;
  }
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
  Scalar* __restrict fx = w + kSlots * stride_;
  Scalar* __restrict fy = fx + round4(capacity_.samples);
  bool finite = true;
  for (int j = 0; j < s; ++j) {
    const Scalar x = forces[j * stride];
    const Scalar y = forces[j * stride + 1];
    fx[j] = x;
    fy[j] = y;
    finite &= std::isfinite(x) & std::isfinite(y);
  }
  if (!finite) return Status::ErrorNonFiniteForce;
  if (!limits_ok_) return Status::ErrorInvalidArgument;

  build_maps(hb, velocity * velocity, p);
  const Scalar* __restrict a00 = w + kA00 * stride_;
  const Scalar* __restrict a01 = w + kA01 * stride_;
  const Scalar* __restrict a10 = w + kA10 * stride_;
  const Scalar* __restrict a11 = w + kA11 * stride_;
  const Scalar* __restrict c0 = w + kC0 * stride_;
  const Scalar* __restrict c1 = w + kC1 * stride_;
  const Scalar* __restrict zx = w + kZx * stride_;
  const Scalar* __restrict zy = w + kZy * stride_;
  const Scalar tsm = limits_.ts_max;
  const Scalar tkm = limits_.tk_max;
  const Scalar mu = t.mu();
  const Scalar its2 = 1.0 / (tsm * tsm);
  const Scalar itk2 = 1.0 / (tkm * tkm);

  CapabilityMatrix& R = out.capability;
  R.reset(p, s);
  std::uint8_t* __restrict rd = R.mutable_data();
  const auto su = static_cast<std::size_t>(s);
  constexpr auto kYes = static_cast<std::uint8_t>(Capability::Feasible);
  constexpr auto kNo = static_cast<std::uint8_t>(Capability::Infeasible);
  const int n_touchdowns = p - s + 1;
  int best = -1;
  Scalar best_acc = 0.0;  // summed (ts/tsm)^2 + (tk/tkm)^2: least is largest effort
  std::int64_t tests = 0;

  if (opt.full_capability) {
    // Every entry: position-major so that each row of R is written contiguously.
    for (int i = 0; i < p; ++i) {
      std::uint8_t* row = rd + static_cast<std::size_t>(i) * su;
      const Scalar b00 = a00[i], b01 = a01[i], b10 = a10[i], b11 = a11[i];
      const Scalar d0 = c0[i], d1 = c1[i], ex = zx[i], ey = zy[i];
      for (int j = 0; j < s; ++j) {
        const Scalar ts = b00 * fx[j] + b01 * fy[j] + d0;
        const Scalar tk = b10 * fx[j] + b11 * fy[j] + d1;
        const Scalar dxf = fx[j] - ex;
        const Scalar dyf = fy[j] - ey;
        const bool ok = (std::abs(ts) <= tsm) & (std::abs(tk) <= tkm) & (dyf > 0.0) &
                        (std::abs(dxf) <= mu * dyf);
        row[j] = ok ? kYes : kNo;
      }
    }
    tests = static_cast<std::int64_t>(p) * s;
    for (int k = 0; k < n_touchdowns; ++k) {
      bool ok = true;
      for (int j = 0; j < s && ok; ++j) ok = rd[static_cast<std::size_t>(k + j) * su + static_cast<std::size_t>(j)] == kYes;
      if (!ok) continue;
      Scalar acc = 0.0;
      for (int j = 0; j < s; ++j) {
        const int i = k + j;
        const Scalar ts = a00[i] * fx[j] + a01[i] * fy[j] + c0[i];
        const Scalar tk = a10[i] * fx[j] + a11[i] * fy[j] + c1[i];
        acc += ts * ts * its2 + tk * tk * itk2;
      }
      if (best < 0 || acc < best_acc) {
        best = k;
        best_acc = acc;
      }
    }
  } else {
    // Diagonal search with early exit at the first failing sample (thesis 5.2.3, lines
    // 1152-1153): torque box, then contact, then friction. Along a diagonal both the
    // positions k+j and the samples j are contiguous.
    for (int k = 0; k < n_touchdowns; ++k) {
      const Scalar* __restrict b00 = a00 + k;
      const Scalar* __restrict b01 = a01 + k;
      const Scalar* __restrict b10 = a10 + k;
      const Scalar* __restrict b11 = a11 + k;
      const Scalar* __restrict d0 = c0 + k;
      const Scalar* __restrict d1 = c1 + k;
      const Scalar* __restrict ex = zx + k;
      const Scalar* __restrict ey = zy + k;
      std::uint8_t* diag = rd + static_cast<std::size_t>(k) * su;
      Scalar acc = 0.0;
      int j = 0;
      for (; j < s; ++j) {
        const Scalar ts = b00[j] * fx[j] + b01[j] * fy[j] + d0[j];
        const Scalar tk = b10[j] * fx[j] + b11[j] * fy[j] + d1[j];
        const Scalar dxf = fx[j] - ex[j];
        const Scalar dyf = fy[j] - ey[j];
        const bool ok = (std::abs(ts) <= tsm) & (std::abs(tk) <= tkm) & (dyf > 0.0) &
                        (std::abs(dxf) <= mu * dyf);
        diag[static_cast<std::size_t>(j) * (su + 1U)] = ok ? kYes : kNo;
        if (!ok) break;
        acc += ts * ts * its2 + tk * tk * itk2;
      }
      tests += j < s ? j + 1 : s;
      if (j == s && (best < 0 || acc < best_acc)) {
        best = k;
        best_acc = acc;
      }
    }
  }
  out.n_tests = tests;
  if (best < 0) return Status::Ok;

  // Torque profile (thesis 5.2.4), margins and binding constraints of the chosen stride.
  out.feasible = true;
  out.touchdown = best;
  out.touchdown_x = t.x(best);
  const Scalar mu_norm = 1.0 / std::sqrt(1.0 + mu * mu);
  Scalar effort = 0.0;
  for (int j = 0; j < s; ++j) {
    const int i = best + j;
    const Scalar ts = a00[i] * fx[j] + a01[i] * fy[j] + c0[i];
    const Scalar tk = a10[i] * fx[j] + a11[i] * fy[j] + c1[i];
    out.torques(j, 0) = ts;
    out.torques(j, 1) = tk;
    effort += (tsm * tsm - ts * ts) / (2.0 * tsm * tsm) + (tkm * tkm - tk * tk) / (2.0 * tkm * tkm);
    const Scalar dxf = fx[j] - zx[i];
    const Scalar dyf = fy[j] - zy[i];
    const Scalar m[4] = {
        (tsm - std::abs(ts)) / std::sqrt(a00[i] * a00[i] + a01[i] * a01[i]),
        (tkm - std::abs(tk)) / std::sqrt(a10[i] * a10[i] + a11[i] * a11[i]),
        dyf,
        (mu * dyf - std::abs(dxf)) * mu_norm,
    };
    int arg = 0;
    for (int c = 1; c < 4; ++c) {
      if (m[c] < m[arg]) arg = c;
    }
    out.margins[j] = m[arg];
    out.binding[static_cast<std::size_t>(j)] = static_cast<Constraint>(arg);
  }
  out.effort = effort;
  STRIDEPLAN_ASSERT(std::isfinite(effort));
  return Status::Ok;
}

}  // namespace strideplan
