/// @file thermal.hpp
/// Online winding-temperature estimator: the one-time-constant motor model of thesis 4.1 (eq. 4.2)
/// stepped exactly for piecewise-constant current, for use inside a control loop; and the supply
/// of hot windings, whose resistance follows their temperature (eq. 4.1).
#pragma once

#include "strideplan/status.hpp"
#include "strideplan/supply.hpp"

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

/// Copper's temperature coefficient of resistance [1/K]: standard annealed copper at 20 deg C
/// (IEC 60028), the value of thesis eq. 4.1.
inline constexpr double kCopperAlpha = 0.00393;
/// Temperature at which the HT05001's 0.791 ohm holds [deg C]: the ambient of the thesis's
/// thermal test (4.1), the reference state (R0, T0) of eq. 4.1.
inline constexpr double kHt05001ReferenceTemperature = 23.6;
/// Winding temperatures supply_at_winding_temperature accepts [deg C]: from -50 deg C (colder is
/// outside any drive's rating) to 155 deg C, the HT05001's insulation class F limit.
inline constexpr double kWindingTemperatureMin = -50.0;
inline constexpr double kWindingTemperatureMax = 155.0;

/// The supply `reference` (resistances at `reference_temperature`) with each drive's winding at
/// its own temperature: `R(T) = R_ref (1 + alpha (T - T_ref))` (thesis eq. 4.1 solved for R; the
/// same expression as `strideplan.MotorThermal.resistance_at`, so equal bits). At
/// `T = T_ref` every field is the reference's, bit for bit. The torque and back-EMF constants
/// are kept: the HT05001's data give no temperature drift for them. Copies two structs; nothing
/// allocates or throws, so a controller can feed its estimators into the planner each stride:
///
///     double Ts, Tk;
///     est_shoulder.update(i_shoulder, Ts);  // ThermalEstimator per motor
///     est_knee.update(i_knee, Tk);
///     if (supply_at_winding_temperature(cold, Ts, Tk, hot) == Status::Ok) planner.set_supply(hot);
///
/// \param[in] reference supply with the resistances at `reference_temperature`
/// \param[in] shoulder_temperature, knee_temperature winding temperatures [deg C], within
///             [kWindingTemperatureMin, kWindingTemperatureMax]
/// \param[out] out the supply at those temperatures; untouched on error
/// \param[in] reference_temperature temperature of `reference`'s resistances [deg C], finite
/// \param[in] alpha temperature coefficient of resistance [1/K], finite and >= 0
/// \return `Ok`, or `ErrorThermalInput` for a temperature outside the range or not finite, a
///         reference temperature or coefficient that is not finite (or a negative coefficient),
///         or a resistance that is not finite and > 0 afterwards. `reference` itself is checked
///         by Planner::set_supply.
[[nodiscard]] Status supply_at_winding_temperature(
    const Supply& reference, double shoulder_temperature, double knee_temperature, Supply& out,
    double reference_temperature = kHt05001ReferenceTemperature,
    double alpha = kCopperAlpha) noexcept;

}  // namespace strideplan
