/// @file table.cpp
/// TableView::envelope: the SDFE of one general shoulder state from a table's cells (thesis 5.2.2,
/// tables/README.md, "One cell"; heights between rows blended linearly), and the positions x_i.
/// Scalar code under the core's -ffp-contract=off: the same bits on every target.
#include "strideplan/table.hpp"

#include <cmath>

#include "detail/table_layout.hpp"

namespace strideplan {

Status TableView::envelope(Scalar height, int i, Scalar vx, Scalar vy, Scalar ax, Scalar ay,
                           Envelope& out) const noexcept {
  using namespace detail;  // CellCoeff names
  HeightBlend hb;
  const Status st = locate_height(height, hb);
  if (st != Status::Ok) return st;
  if (i < 0 || i >= n_positions_) return Status::ErrorInvalidArgument;
  if (!std::isfinite(vx) || !std::isfinite(vy) || !std::isfinite(ax) || !std::isfinite(ay)) {
    return Status::ErrorInvalidArgument;
  }
  out = Envelope{};
  out.ts_max = ts_max_;
  out.tk_max = tk_max_;
  out.mu = mu_;
  out.axis = leg_axis(x(i), height);  // the stored state (x_i, h): no table column
  const bool on_row = hb.w == 0.0;
  out.valid = valid(hb.row, i) && (on_row || valid(hb.row + 1, i));
  if (!out.valid) return Status::Ok;
  const Scalar* c0 = cell(hb.row, i);
  const Scalar* c1 = on_row ? c0 : cell(hb.row + 1, i);
  const Scalar w = hb.w;
  const auto coef = [&](int k) noexcept { return (1.0 - w) * c0[k] + w * c1[k]; };
  const auto point = [&](int p0, int pxx, int pxy, int pyy, int pax, int pay, int comp) noexcept {
    return coef(p0 + comp) + coef(pxx + comp) * vx * vx + coef(pxy + comp) * vx * vy +
           coef(pyy + comp) * vy * vy + coef(pax + comp) * ax + coef(pay + comp) * ay;
  };
  for (int comp = 0; comp < 2; ++comp) {
    out.F_za[comp] = point(kFzaP0x, kFzaPxxX, kFzaPxyX, kFzaPyyX, kFzaPaxX, kFzaPayX, comp);
    out.F_zf[comp] = point(kFzfP0x, kFzfPxxX, kFzfPxyX, kFzfPyyX, kFzfPaxX, kFzfPayX, comp);
  }
  out.Tinv << coef(kTinv00), coef(kTinv01), coef(kTinv10), coef(kTinv11);
  out.T << coef(kT00), coef(kT01), coef(kT10), coef(kT11);
  out.F_10 = Vec2(out.F_za.x() + out.T(0, 0), out.F_za.y() + out.T(1, 0));
  out.F_01 = Vec2(out.F_za.x() + out.T(0, 1), out.F_za.y() + out.T(1, 1));
  // A velocity or acceleration so large that the quadratic form overflows (inf, or inf - inf =
  // NaN) has no finite envelope: refused, never an Ok envelope of NaN.
  if (!out.F_za.allFinite() || !out.F_zf.allFinite() || !out.F_10.allFinite() ||
      !out.F_01.allFinite()) {
    out = Envelope{};
    return Status::ErrorInvalidArgument;
  }
  return Status::Ok;
}

Scalar TableView::x(int i) const noexcept { return detail::position_x(*this, i); }

}  // namespace strideplan
