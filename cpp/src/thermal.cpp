/// @file thermal.cpp
/// ThermalEstimator: exact discrete solution of thesis eq. 4.2 per step; the supply at winding
/// temperatures (eq. 4.1 solved for the resistance).
#include "strideplan/thermal.hpp"

#include <cmath>

namespace strideplan {

namespace {
[[nodiscard]] bool positive(double x) noexcept { return std::isfinite(x) && x > 0.0; }
[[nodiscard]] bool current_ok(double i) noexcept { return std::fabs(i) <= kMaxCurrent; }
[[nodiscard]] bool winding_ok(double t) noexcept {
  return t >= kWindingTemperatureMin && t <= kWindingTemperatureMax;  // false for NaN
}
}  // namespace

ThermalEstimator::ThermalEstimator(double C, double H, double R, double T_ambient,
                                   double dt) noexcept
    : C_(C),
      H_(H),
      R_(R),
      T_ambient_(T_ambient),
      dt_(dt),
      decay_(1.0),
      gain_(0.0),
      valid_(positive(C) && positive(H) && std::isfinite(R) && R >= 0.0 &&
             std::isfinite(T_ambient) && positive(dt)) {
  // Each step is a convex combination of the rise and I^2 R / H (weights e^{-H dt/C} and its
  // complement), so the rise stays within [min, max] of its start and the steady-state rise at
  // kMaxCurrent: when that rise, and the temperature it gives, are finite, every estimate is.
  // (A denormal H made R / H infinite and the gain inf * 0 = NaN.)
  const double rise_max = (R / H) * kMaxCurrent * kMaxCurrent;
  valid_ = valid_ && std::isfinite(rise_max) && std::isfinite(T_ambient + rise_max);
  if (valid_) {
    decay_ = std::exp(-H * dt / C);
    gain_ = (R / H) * (1.0 - decay_);
  }
}

Status ThermalEstimator::update(double current, double& temperature) noexcept {
  if (!valid_ || !current_ok(current)) return Status::ErrorThermalInput;
  theta_ = theta_ * decay_ + (current * current) * gain_;
  temperature = T_ambient_ + theta_;
  return Status::Ok;
}

Status ThermalEstimator::update(double current, double dt, double& temperature) noexcept {
  if (!valid_ || !current_ok(current) || !std::isfinite(dt) || dt < 0.0) {
    return Status::ErrorThermalInput;
  }
  const double decay = std::exp(-H_ * dt / C_);
  theta_ = theta_ * decay + (current * current) * ((R_ / H_) * (1.0 - decay));
  temperature = T_ambient_ + theta_;
  return Status::Ok;
}

Status ThermalEstimator::reset(double temperature) noexcept {
  const double theta = temperature - T_ambient_;
  if (!valid_ || !std::isfinite(theta) || !std::isfinite(T_ambient_ + theta)) {
    return Status::ErrorThermalInput;
  }
  theta_ = theta;
  return Status::Ok;
}

Status supply_at_winding_temperature(const Supply& reference, double shoulder_temperature,
                                     double knee_temperature, Supply& out,
                                     double reference_temperature, double alpha) noexcept {
  if (!winding_ok(shoulder_temperature) || !winding_ok(knee_temperature) ||
      !std::isfinite(reference_temperature) || !std::isfinite(alpha) || alpha < 0.0) {
    return Status::ErrorThermalInput;
  }
  Supply hot = reference;
  // Eq. 4.1 solved for R, in MotorThermal.resistance_at's operation order (equal bits).
  hot.shoulder.resistance *= 1.0 + alpha * (shoulder_temperature - reference_temperature);
  hot.knee.resistance *= 1.0 + alpha * (knee_temperature - reference_temperature);
  if (!positive(hot.shoulder.resistance) || !positive(hot.knee.resistance)) {
    return Status::ErrorThermalInput;
  }
  out = hot;
  return Status::Ok;
}

}  // namespace strideplan
