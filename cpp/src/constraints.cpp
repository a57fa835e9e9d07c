/// @file constraints.cpp
/// The SDFE as eight halfspaces in body-force space (thesis 5.2.2), for one Envelope and for the
/// samples of a stride (thesis 5.2.3), from the same affine maps the point-in-envelope test uses:
/// `tau = A F + c` with `A = Tinv`, `c = -Tinv F_za`, and the foot force `d = F - z`, `z = F_zf`.
#include "strideplan/constraints.hpp"

#include <cmath>
#include <cstddef>

#include "detail/leg_axis.hpp"
#include "detail/stride_map.hpp"
#include "detail/table_layout.hpp"
#include "strideplan/detail/sdfe_test.hpp"
#include "strideplan/envelope.hpp"
#include "strideplan/planner.hpp"
#include "strideplan/table.hpp"

namespace strideplan {

namespace {

// The affine maps of one state: everything a row needs besides the limits.
using StateMap = detail::StrideMap<Scalar>;

constexpr int row_index(ConstraintRow r) noexcept { return static_cast<int>(r); }

// The one place the rows are written (Envelope and stride alike). `A` points at 2 m doubles
// (row-major), `b` at m. Torque box |A_r F + c_r| <= limit as two rows each; contact
// d_y = F_y - z_y >= 0 as -F_y <= -z_y; friction |d_x| <= mu d_y as +-(F_x - z_x) - mu (F_y - z_y)
// <= 0; load along the leg u . d <= load_max as u . F <= u . z + load_max (u = (ux, uy) the
// state's leg_axis; +inf without a limit: every force meets it, as every force passes the test's
// load comparison). Torque intervals ts_lo <= tau_s <= ts_hi, tk_lo <= tau_k <= tk_hi
// (symmetric: lo = -max).
void write_rows(const StateMap& s, Scalar ts_lo, Scalar ts_hi, Scalar tk_lo, Scalar tk_hi,
                Scalar mu, Scalar ux, Scalar uy, Scalar load_max, Scalar* A, Scalar* b) noexcept {
  const auto row = [A, b](ConstraintRow r, Scalar ax, Scalar ay, Scalar rhs) noexcept {
    const int i = row_index(r);
    A[2 * i] = ax;
    A[2 * i + 1] = ay;
    b[i] = rhs;
  };
  row(ConstraintRow::ShoulderTorqueMax, s.a00, s.a01, ts_hi - s.c0);
  row(ConstraintRow::ShoulderTorqueMin, -s.a00, -s.a01, -ts_lo + s.c0);
  row(ConstraintRow::KneeTorqueMax, s.a10, s.a11, tk_hi - s.c1);
  row(ConstraintRow::KneeTorqueMin, -s.a10, -s.a11, -tk_lo + s.c1);
  row(ConstraintRow::Contact, 0.0, -1.0, -s.zy);
  row(ConstraintRow::FrictionForward, 1.0, -mu, s.zx - mu * s.zy);
  row(ConstraintRow::FrictionBackward, -1.0, -mu, -s.zx - mu * s.zy);
  row(ConstraintRow::Load, ux, uy, detail::axial_force(ux, uy, s.zx, s.zy) + load_max);
}

// An unreachable state: 0 <= -1 in every row, so no force meets any of them (finite numbers, so
// a QP solver reports the problem infeasible instead of meeting an infinity).
void write_unreachable(Scalar* A, Scalar* b) noexcept {
  for (int i = 0; i < kConstraintRows; ++i) {
    A[2 * i] = 0.0;
    A[2 * i + 1] = 0.0;
    b[i] = -1.0;
  }
}

// Torque limits in the physical range, mu finite and >= 0, and a load limit > 0 (+inf: none).
bool limits_valid(Scalar ts_max, Scalar tk_max, Scalar mu, Scalar load_max) noexcept {
  return torque_limit_valid(ts_max) && torque_limit_valid(tk_max) && std::isfinite(mu) &&
         mu >= 0.0 && load_max > 0.0;
}

void mark_empty(ConstraintRows& out) noexcept {
  out.touchdown = -1;
  out.n_samples = 0;
}

}  // namespace

ConstraintRows::ConstraintRows(int max_samples)
    : A(ConstraintMatrix::Zero(
          static_cast<Eigen::Index>(max_samples > 0 ? max_samples : 0) * kConstraintRows, 2)),
      b(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(max_samples > 0 ? max_samples : 0) *
                              kConstraintRows)),
      capacity_(max_samples > 0 ? max_samples : 0) {}

Status halfspaces(const Envelope& e, Halfspaces& out) noexcept {
  Scalar* const A = out.A.data();
  Scalar* const b = out.b.data();
  write_unreachable(A, b);
  if (!limits_valid(e.ts_max, e.tk_max, e.mu, e.load_max)) return Status::ErrorInvalidArgument;
  if (!e.valid) return Status::Ok;
  if (!e.Tinv.allFinite() || !e.F_za.allFinite() || !e.F_zf.allFinite() || !e.axis.allFinite()) {
    return Status::ErrorInvalidArgument;
  }
  // c = -Tinv F_za in scalars, the products summed in Eigen's order: no fused multiply-add can
  // enter (as Eigen's 2x2 product may with NEON), so the rows are the same bits on every target.
  const Scalar t00 = e.Tinv(0, 0);
  const Scalar t01 = e.Tinv(0, 1);
  const Scalar t10 = e.Tinv(1, 0);
  const Scalar t11 = e.Tinv(1, 1);
  const Scalar c0 = -(t00 * e.F_za.x() + t01 * e.F_za.y());
  const Scalar c1 = -(t10 * e.F_za.x() + t11 * e.F_za.y());
  const StateMap s{t00, t01, t10, t11, c0, c1, e.F_zf.x(), e.F_zf.y()};
  write_rows(s, -e.ts_max, e.ts_max, -e.tk_max, e.tk_max, e.mu, e.axis.x(), e.axis.y(), e.load_max,
             A, b);
  return Status::Ok;
}

Status Planner::constraints(int k, int n_samples, Scalar height, Scalar velocity,
                            ConstraintRows& out) const noexcept {
  return constraints(k, n_samples, height, velocity, settings_, out);
}

Status Planner::constraints(int k, int n_samples, Scalar height, Scalar velocity,
                            const PlannerSettings& settings, ConstraintRows& out) const noexcept {
  mark_empty(out);
  const TableView& t = table_;
  if (!t.loaded()) return Status::ErrorNoTable;
  if (n_samples <= 0) return Status::ErrorEmptyProfile;
  const int p = t.n_positions();
  if (k < 0 || k > p - n_samples) return Status::ErrorTouchdownOutOfRange;
  const Eigen::Index rows = static_cast<Eigen::Index>(n_samples) * kConstraintRows;
  if (n_samples > out.capacity() || out.A.rows() < rows || out.b.size() < rows) {
    return Status::ErrorRowsCapacity;
  }
  HeightBlend hb;
  if (t.locate_height(height, hb) != Status::Ok) return Status::ErrorHeightOutOfRange;
  // A speed so small that the sample interval dx / v overflows (dt = inf) is out of range too.
  if (!std::isfinite(velocity) || !(velocity > 0.0) || velocity < t.v_min() ||
      velocity > t.v_max() || !std::isfinite(t.dx() / velocity)) {
    return Status::ErrorVelocityOutOfRange;
  }
  if (!supply_usable(settings)) return Status::ErrorTableNoJointRates;
  if (!settings.limits_ok_) return Status::ErrorInvalidArgument;

  // The planner's maps and torque intervals (detail/stride_map.hpp), one position at a time
  // where the kernels take four: the rows hold the numbers plan() tests, bit for bit.
  using detail::TableRows;
  const Scalar v2 = velocity * velocity;
  const Scalar ts = settings.limits_.ts_max;
  const Scalar tk = settings.limits_.tk_max;
  const Scalar load = settings.load_max_;
  const Scalar mu = t.mu();
  const int r = hb.row;
  const bool on_row = hb.w == 0.0;
  const Scalar wb = hb.w;
  const Scalar wa = 1.0 - wb;
  const std::size_t rs = TableRows::stride(t);
  const Scalar* const lo = TableRows::array(t, r, 0);
  const Scalar* const hi = on_row ? lo : TableRows::array(t, r + 1, 0);
  const detail::DriveBounds drive_s = detail::drive_bounds(settings.drive_[0]);
  const detail::DriveBounds drive_k = detail::drive_bounds(settings.drive_[1]);
  Scalar* const A = out.A.data();
  Scalar* const b = out.b.data();
  for (int j = 0; j < n_samples; ++j) {
    const int i = k + j;
    Scalar* const a_j = A + static_cast<std::ptrdiff_t>(2 * kConstraintRows) * j;
    Scalar* const b_j = b + static_cast<std::ptrdiff_t>(kConstraintRows) * j;
    if (!t.valid(r, i) || (!on_row && !t.valid(r + 1, i))) {
      write_unreachable(a_j, b_j);
      continue;
    }
    const auto at_lo = [&](int a) noexcept {
      return lo[static_cast<std::size_t>(a) * rs + static_cast<std::size_t>(i)];
    };
    const auto at_hi = [&](int a) noexcept {
      return hi[static_cast<std::size_t>(a) * rs + static_cast<std::size_t>(i)];
    };
    const StateMap s = on_row ? detail::stride_map_on_row(at_lo, v2)
                              : detail::stride_map_between(at_lo, at_hi, wa, wb, v2);
    Scalar ux = 0.0, uy = 0.0;
    detail::leg_axis_of(detail::position_x(t, i), height, ux, uy);
    if (settings.supply_on_) {
      const Scalar gs = on_row ? at_lo(detail::kRowRateS)
                               : detail::blend_rows(at_lo, at_hi, wa, wb, detail::kRowRateS);
      const Scalar gk = on_row ? at_lo(detail::kRowRateK)
                               : detail::blend_rows(at_lo, at_hi, wa, wb, detail::kRowRateK);
      Scalar ts_lo = 0.0, ts_hi = 0.0, tk_lo = 0.0, tk_hi = 0.0;
      detail::rate_interval(drive_s, ts, gs, velocity, ts_lo, ts_hi);
      detail::rate_interval(drive_k, tk, gk, velocity, tk_lo, tk_hi);
      write_rows(s, ts_lo, ts_hi, tk_lo, tk_hi, mu, ux, uy, load, a_j, b_j);
    } else {
      write_rows(s, -ts, ts, -tk, tk, mu, ux, uy, load, a_j, b_j);
    }
  }
  out.touchdown = k;
  out.n_samples = n_samples;
  return Status::Ok;
}

}  // namespace strideplan
