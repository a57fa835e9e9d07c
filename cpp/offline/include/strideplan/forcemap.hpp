/// @file forcemap.hpp
/// Weighted force map (thesis 5.1, fig 5-4): for each body force on a regular grid, the number of
/// leg configurations whose SDFE contains it.
#pragma once

#include <cstdint>
#include <limits>

#include "strideplan/detail/sdfe_test.hpp"
#include "strideplan/status.hpp"

namespace strideplan {

/// Largest body force a force-map grid may reach [N]: beyond any leg (a 1 GN load), and small
/// enough that grid forces, their differences and a friction cone's width stay finite.
inline constexpr double kMaxForce = 1e9;
/// Smallest force-map grid spacing [N]: grid forces within kMaxForce stay distinct, and the
/// rounding of the counter's interval bounds stays below one cell.
inline constexpr double kMinForceStep = 1e-6;

/// Regular grid of body forces: `fx_i = fx0 + i * dfx` (i < nx), `fy_j = fy0 + j * dfy` (j < ny),
/// both computed exactly like that (one multiply, one add) so callers can rebuild the axes.
struct ForceGrid {
  double fx0 = 0.0;  ///< first fore-aft force [N]
  double dfx = 1.0;  ///< fore-aft spacing [N], > 0
  int nx = 0;        ///< number of columns, >= 1
  double fy0 = 0.0;  ///< first vertical force [N]
  double dfy = 1.0;  ///< vertical spacing [N], > 0
  int ny = 0;        ///< number of rows, >= 1
};

/// The SDFE membership test of one configuration, exactly as `strideplan.Envelope.contains`
/// (docs/design.md, SDFE): `tau = Tinv (F - F_za)`, `d = F - F_zf`, then detail::sdfe_inside:
/// inside iff `|tau_s| <= ts_max`, `|tau_k| <= tk_max`, `d_y > 0`, `|d_x| <= mu d_y` and
/// `u . d <= load_max` (the structural load limit along the leg, +inf: none). `Tinv` is
/// row-major (4 values), `F_za`, `F_zf` and `axis` (the unit vector `u` along the leg,
/// leg_axis; null: (0, 0), only meaningful without a limit) hold (x, y).
[[nodiscard]] inline bool sdfe_contains(const double* Tinv, const double* F_za, const double* F_zf,
                                        double ts_max, double tk_max, double mu, double fx,
                                        double fy,
                                        double load_max = std::numeric_limits<double>::infinity(),
                                        const double* axis = nullptr) noexcept {
  const double ex = fx - F_za[0];
  const double ey = fy - F_za[1];
  const double ts = ex * Tinv[0] + ey * Tinv[1];
  const double tk = ex * Tinv[2] + ey * Tinv[3];
  const double ux = axis == nullptr ? 0.0 : axis[0];
  const double uy = axis == nullptr ? 0.0 : axis[1];
  return detail::sdfe_inside(ts, tk, fx - F_zf[0], fy - F_zf[1], ux, uy,
                             detail::SdfeBounds<double>{ts_max, tk_max, mu, load_max});
}

/// Weighted force map (thesis 5.1, fig 5-4): `counts[j * nx + i]` = number of configurations whose
/// SDFE contains `(fx_i, fy_j)`, under exactly the test of `sdfe_contains`.
///
/// The SDFE is convex, so on one grid row a configuration's feasible `fx` form an interval: it is
/// intersected analytically from the two torque slabs and the friction cone, its integer endpoints
/// are then confirmed (and moved if rounding disagrees) with `sdfe_contains`, and the interval is
/// added to the row through a difference array. Cost ~ n_config * ny * (a few tests) + nx * ny,
/// independent of the envelope sizes. Never allocates, never throws.
///
/// \param[in] n_config number of configurations, >= 0
/// \param[in] Tinv n_config row-major 2x2 body force -> actuator torque maps (4 * n_config values)
/// \param[in] F_za n_config body forces at zero actuator torque [N] (2 * n_config values, each
///            within +-kMaxForce)
/// \param[in] F_zf n_config body forces at zero foot force [N] (2 * n_config values, each
///            within +-kMaxForce)
/// \param[in] ts_max shoulder torque limit [N m], in [kMinTorqueLimit, kMaxTorqueLimit]
/// \param[in] tk_max knee torque limit [N m], in [kMinTorqueLimit, kMaxTorqueLimit]
/// \param[in] mu foot friction coefficient, finite, >= 0
/// \param[in] grid the force grid (finite, spacings >= kMinForceStep, nx, ny >= 1, every grid
///            force within +-kMaxForce)
/// \param[out] counts ny * nx row-major counts (row j is `fy_j`); untouched on error
/// \param[in] load_max structural load limit on the foot force along the leg `u . d` [N], > 0
///            (+inf, the default: none): on each grid row of a configuration it keeps the
///            `fx` with `u_x (fx - F_zf,x) + u_y (fy - F_zf,y) <= load_max`
/// \param[in] axis n_config unit vectors `u` along the leg, foot to shoulder (leg_axis of each
///            configuration's (x, h); 2 * n_config values, each within +-1); may be null only
///            without a load limit
/// \return `Ok`, `ErrorLoadInvalid` (load_max NaN or not > 0), or `ErrorInvalidArgument` for a
/// negative count, a null pointer (axis: with a load limit), a non-finite or
///         a torque limit outside the physical range (types.hpp), a non-finite or negative
///         friction, a bad grid, or a non-finite or out-of-range configuration value.
[[nodiscard]] Status force_map_counts(int n_config, const double* Tinv, const double* F_za,
                                      const double* F_zf, double ts_max, double tk_max, double mu,
                                      const ForceGrid& grid, std::int32_t* counts,
                                      double load_max = std::numeric_limits<double>::infinity(),
                                      const double* axis = nullptr) noexcept;

}  // namespace strideplan
