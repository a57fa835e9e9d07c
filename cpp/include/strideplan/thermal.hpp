/// @file thermal.hpp
/// Online winding-temperature estimator: the one-time-constant motor model of thesis 4.1 (eq. 4.2)
/// stepped exactly for piecewise-constant current, for use inside a control loop.
#pragma once

#include "strideplan/status.hpp"

namespace strideplan {

/// Largest winding current magnitude the thermal model accepts [A]: far beyond any motor, and
/// small enough that `I^2 R` stays finite for any physical resistance (a 1e200 A current made
/// the temperature inf, then NaN).
inline constexpr double kMaxCurrent = 1e6;

/// Single time constant winding model `C dtheta/dt = I^2 R - H theta` (thesis eq. 4.2), with
/// `theta = T - T_ambient`. Each update applies the exact solution over one step of constant
/// current: `theta' = theta e^{-H dt/C} + (I^2 R / H)(1 - e^{-H dt/C})` (eq. 4.3 with an initial
/// condition). The fixed-step `update` costs two multiplies and two adds; nothing allocates or
/// throws. Same numbers as `strideplan.MotorThermal.simulate` (Python) to ~1e-12.
class ThermalEstimator {
 public:
  /// \param[in] C heat capacity of the winding [J/K] (HT05001: 170.7)
  /// \param[in] H lumped dissipation factor [W/K] (HT05001: 4.802)
  /// \param[in] R winding resistance [ohm] (terminal to terminal, HT05001: 0.791)
  /// \param[in] T_ambient ambient temperature [deg C]; the estimate starts there
  /// \param[in] dt fixed control period [s] used by `update(current, temperature)`
  /// Invalid parameters (non-finite, C/H/dt <= 0, R < 0, or a steady-state rise at kMaxCurrent,
  /// `R kMaxCurrent^2 / H`, or the temperature it gives, that overflows) leave the estimator
  /// invalid: `valid()` is false and every update returns `Status::ErrorThermalInput`.
  ThermalEstimator(double C, double H, double R, double T_ambient, double dt) noexcept;

  /// One fixed-period step with winding current `current` [A] held over `dt`.
  /// \param[in] current winding current [A] (sign irrelevant), |current| <= kMaxCurrent
  /// \param[out] temperature winding temperature after the step [deg C]; untouched on error
  /// \return `Ok`, or `ErrorThermalInput` (state unchanged) for a current that is not finite or
  ///         exceeds kMaxCurrent.
  [[nodiscard]] Status update(double current, double& temperature) noexcept;

  /// Variable-period step (recomputes the decay factor: one `exp`).
  /// \param[in] current winding current [A], |current| <= kMaxCurrent
  /// \param[in] dt step length [s], finite and >= 0
  /// \param[out] temperature winding temperature after the step [deg C]; untouched on error
  [[nodiscard]] Status update(double current, double dt, double& temperature) noexcept;

  /// Set the estimate (e.g. from a winding resistance measurement, eq. 4.1) [deg C].
  /// \return `Ok`, or `ErrorThermalInput` (state unchanged) when the temperature, or its rise
  ///         above ambient, is not finite.
  [[nodiscard]] Status reset(double temperature) noexcept;

  [[nodiscard]] double temperature() const noexcept { return T_ambient_ + theta_; }  ///< [deg C]
  [[nodiscard]] double rise() const noexcept { return theta_; }           ///< above ambient [K]
  [[nodiscard]] bool valid() const noexcept { return valid_; }            ///< parameters accepted
  [[nodiscard]] double decay() const noexcept { return decay_; }          ///< e^{-H dt/C}
  [[nodiscard]] double dt() const noexcept { return dt_; }                ///< fixed period [s]
  [[nodiscard]] double C() const noexcept { return C_; }                  ///< [J/K]
  [[nodiscard]] double H() const noexcept { return H_; }                  ///< [W/K]
  [[nodiscard]] double R() const noexcept { return R_; }                  ///< [ohm]
  [[nodiscard]] double T_ambient() const noexcept { return T_ambient_; }  ///< [deg C]

 private:
  double C_;
  double H_;
  double R_;
  double T_ambient_;
  double dt_;
  double decay_;        // e^{-H dt / C}
  double gain_;         // (R / H) (1 - decay): rise per A^2 at steady state, times (1 - decay)
  double theta_ = 0.0;  // rise above ambient [K]
  bool valid_;
};

}  // namespace strideplan
