/// @file forcemap.cpp
/// Weighted force map by per-row intervals and a difference array (thesis 5.1).
#include "strideplan/forcemap.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "strideplan/types.hpp"

namespace strideplan {
namespace {

/// Intersect `[lo, hi]` with `{fx : |a (fx - x0) + c| <= lim}`; false if it becomes empty
/// outright. The slab in the torque test's own terms (`tau = Tinv (F - F_za)`, x0 = F_za,x,
/// c = Tinv_1 (F_y - F_za,y)): no product such as `a x0` that overflows where the test does not.
bool clip_slab(double a, double x0, double c, double lim, double& lo, double& hi) noexcept {
  if (a == 0.0) return std::fabs(c) <= lim;
  double l = x0 + (-lim - c) / a;
  double h = x0 + (lim - c) / a;
  if (l > h) std::swap(l, h);
  lo = std::max(lo, l);
  hi = std::min(hi, h);
  return true;
}

/// Grid index bound of a force, clamped to [-2, n + 1] before the integer conversion (`t` is
/// never NaN: the caller drops NaN interval bounds).
int index_of(double t, int n, bool up) noexcept {
  const double r = up ? std::ceil(t) : std::floor(t);
  const double c = std::min(std::max(r, -2.0), static_cast<double>(n) + 1.0);
  return static_cast<int>(c);
}

bool finite_all(const double* p, std::size_t n) noexcept {
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(p[k])) return false;
  return true;
}

/// Every |p[k]| <= bound (NaN fails).
bool within(const double* p, std::size_t n, double bound) noexcept {
  for (std::size_t k = 0; k < n; ++k)
    if (!(std::fabs(p[k]) <= bound)) return false;
  return true;
}

}  // namespace

Status force_map_counts(int n_config, const double* Tinv, const double* F_za, const double* F_zf,
                        double ts_max, double tk_max, double mu, const ForceGrid& grid,
                        std::int32_t* counts, double load_max, const double* axis) noexcept {
  const int nx = grid.nx;
  const int ny = grid.ny;
  if (!(load_max > 0.0)) return Status::ErrorLoadInvalid;
  if (n_config < 0 || nx < 1 || ny < 1 || counts == nullptr) return Status::ErrorInvalidArgument;
  if (n_config > 0 && (Tinv == nullptr || F_za == nullptr || F_zf == nullptr))
    return Status::ErrorInvalidArgument;
  if (!torque_limit_valid(ts_max) || !torque_limit_valid(tk_max) || !std::isfinite(mu) || mu < 0)
    return Status::ErrorInvalidArgument;
  if (!std::isfinite(grid.fx0) || !std::isfinite(grid.fy0) || !std::isfinite(grid.dfx) ||
      !std::isfinite(grid.dfy) || !(grid.dfx > 0) || !(grid.dfy > 0))
    return Status::ErrorInvalidArgument;
  // Every grid force, and its difference to any grid force, finite: the last grid points (the
  // grid is monotone) within kMaxForce, so no interval bound below becomes inf or NaN.
  const double fx_last = grid.fx0 + grid.dfx * static_cast<double>(nx - 1);
  const double fy_last = grid.fy0 + grid.dfy * static_cast<double>(ny - 1);
  if (!(std::fabs(grid.fx0) <= kMaxForce) || !(std::fabs(fx_last) <= kMaxForce) ||
      !(std::fabs(grid.fy0) <= kMaxForce) || !(std::fabs(fy_last) <= kMaxForce))
    return Status::ErrorInvalidArgument;
  // Spacings of at least kMinForceStep (distinct grid forces, wider than the rounding of the
  // interval bounds below) and F_za, F_zf within kMaxForce: the analytic intervals then differ
  // from the exact test's by less than a cell, which the endpoint checks correct (F_za of 1e139
  // and a denormal spacing gave a count of 0 where sdfe_contains admits the force).
  if (!(grid.dfx >= kMinForceStep) || !(grid.dfy >= kMinForceStep))
    return Status::ErrorInvalidArgument;
  const auto nc = static_cast<std::size_t>(n_config);
  if (!finite_all(Tinv, 4 * nc) || !within(F_za, 2 * nc, kMaxForce) ||
      !within(F_zf, 2 * nc, kMaxForce))
    return Status::ErrorInvalidArgument;
  // The load limit's direction per configuration: needed with a limit, components within 1.
  const bool limited = load_max < std::numeric_limits<double>::infinity();
  if (axis == nullptr ? limited && n_config > 0 : !within(axis, 2 * nc, 1.0))
    return Status::ErrorInvalidArgument;
  constexpr double kNoAxis[2] = {0.0, 0.0};  // without a limit: u . d = 0 <= +inf

  const auto snx = static_cast<std::size_t>(nx);
  std::fill(counts, counts + snx * static_cast<std::size_t>(ny), 0);
  const double fx0 = grid.fx0;
  const double dfx = grid.dfx;

  for (std::size_t c = 0; c < nc; ++c) {
    const double* ti = Tinv + 4 * c;
    const double* za = F_za + 2 * c;
    const double* zf = F_zf + 2 * c;
    const double* u = axis == nullptr ? kNoAxis : axis + 2 * c;
    auto inside = [&](int i, double fy) noexcept {
      return sdfe_contains(ti, za, zf, ts_max, tk_max, mu, fx0 + dfx * static_cast<double>(i), fy,
                           load_max, u);
    };
    for (int j = 0; j < ny; ++j) {
      const double fy = grid.fy0 + grid.dfy * static_cast<double>(j);
      const double dy = fy - zf[1];
      if (!(dy > 0)) continue;  // contact: the whole row is outside
      // Friction cone, then the structural load along the leg, u_x (fx - F_zf,x) + u_y d_y <=
      // load_max (a half-line in fx, or the whole row when u_x = 0), then the two torque slabs:
      // tau = Tinv (F - F_za) is affine in fx.
      double lo = zf[0] - mu * dy;
      double hi = zf[0] + mu * dy;
      if (limited) {
        const double room = load_max - u[1] * dy;
        if (u[0] == 0.0) {
          if (!(room >= 0.0)) continue;
        } else if (u[0] > 0.0) {
          hi = std::min(hi, zf[0] + room / u[0]);
        } else {
          lo = std::max(lo, zf[0] + room / u[0]);
        }
      }
      const double ey = fy - za[1];
      if (!clip_slab(ti[0], za[0], ey * ti[1], ts_max, lo, hi)) continue;
      if (!clip_slab(ti[2], za[0], ey * ti[3], tk_max, lo, hi)) continue;
      // A bound that is NaN (configuration values so large that their products overflow) admits
      // nothing the exact test would: sdfe_contains sees the same overflow.
      if (std::isnan(lo) || std::isnan(hi)) continue;
      int i0 = std::max(index_of((lo - fx0) / dfx, nx, true), 0);
      int i1 = std::min(index_of((hi - fx0) / dfx, nx, false), nx - 1);
      if (i0 > i1) {
        // Analytically empty or thinner than a cell: rounding may still admit a point at the seam.
        const int cand[4] = {i1, i1 + 1, i0 - 1, i0};
        bool found = false;
        for (int k : cand) {
          if (k >= 0 && k < nx && inside(k, fy)) {
            i0 = i1 = k;
            found = true;
            break;
          }
        }
        if (!found) continue;
      }
      // Confirm the endpoints with the exact test; move them where rounding disagrees.
      while (i0 <= i1 && !inside(i0, fy)) ++i0;
      while (i1 >= i0 && !inside(i1, fy)) --i1;
      if (i0 > i1) continue;
      while (i0 > 0 && inside(i0 - 1, fy)) --i0;
      while (i1 < nx - 1 && inside(i1 + 1, fy)) ++i1;
      std::int32_t* row = counts + static_cast<std::size_t>(j) * snx;
      row[i0] += 1;
      if (i1 + 1 < nx) row[i1 + 1] -= 1;
    }
  }
  for (int j = 0; j < ny; ++j) {
    std::int32_t* row = counts + static_cast<std::size_t>(j) * snx;
    for (int i = 1; i < nx; ++i) row[i] += row[i - 1];
  }
  return Status::Ok;
}

}  // namespace strideplan
