/// @file supply.cpp
/// Checks of a Supply and its interval constants (supply.hpp, docs/supply.md).
#include "strideplan/supply.hpp"

#include <cmath>

#include "detail/drive.hpp"

namespace strideplan {

namespace {

bool positive(Scalar x) noexcept { return std::isfinite(x) && x > 0.0; }

bool drive_valid(const MotorDrive& m) noexcept {
  return positive(m.kt) && positive(m.ke) && positive(m.resistance) && positive(m.gear_ratio) &&
         positive(m.i_max) && std::isfinite(m.friction) && m.friction >= 0.0;
}

detail::DriveBounds bounds_of(const MotorDrive& m, Scalar v_bus) noexcept {
  const Scalar nkt = m.gear_ratio * m.kt;
  detail::DriveBounds d;
  d.ic = nkt * m.i_max;
  d.av = nkt * v_bus / m.resistance;
  d.kv = m.friction + m.gear_ratio * nkt * m.ke / m.resistance;
  d.b = m.friction;
  return d;
}

}  // namespace

Status supply_bounds(const Supply& supply, TorqueLimits limits, detail::DriveBounds& shoulder,
                     detail::DriveBounds& knee) noexcept {
  if (!positive(supply.bus_voltage) || !drive_valid(supply.shoulder) || !drive_valid(supply.knee)) {
    return Status::ErrorSupplyInvalid;
  }
  const detail::DriveBounds s = bounds_of(supply.shoulder, supply.bus_voltage);
  const detail::DriveBounds k = bounds_of(supply.knee, supply.bus_voltage);
  if (!std::isfinite(s.av) || !std::isfinite(s.kv) || !std::isfinite(k.av) ||
      !std::isfinite(k.kv) || !std::isfinite(s.ic) || !std::isfinite(k.ic)) {
    return Status::ErrorSupplyInvalid;
  }
  if (s.ic > (1.0 + kSupplyCurrentTolerance) * limits.ts_max ||
      k.ic > (1.0 + kSupplyCurrentTolerance) * limits.tk_max) {
    return Status::ErrorSupplyCurrent;
  }
  shoulder = s;
  knee = k;
  return Status::Ok;
}

}  // namespace strideplan
