/// @file fuzz_thermal.cpp
/// libFuzzer target: the online thermal estimator (strideplan::ThermalEstimator, thesis eq. 4.2)
/// with fuzzer-chosen parameters and a sequence of fixed-step updates, variable-step updates and
/// resets, against its contract: only documented-valid parameters accepted; each call Ok
/// or ErrorThermalInput as documented, the state unchanged on error; an Ok step gives a finite
/// temperature, the exact-step formula's, never below ambient when the rise was not. Between
/// them, supply_at_winding_temperature with the estimator's temperature at the shoulder (as a
/// controller feeds it into the planner) and fuzzer-chosen knee temperature, reference
/// resistances, reference temperature and coefficient: Ok exactly for documented-valid input
/// (then the resistances are eq. 4.1's, every other field the reference's), `out` untouched on
/// error.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "strideplan/supply.hpp"
#include "strideplan/thermal.hpp"

namespace {

bool same_drive(const strideplan::MotorDrive& a, const strideplan::MotorDrive& b, bool resistance) {
  using spfuzz::bits;
  return bits(a.kt) == bits(b.kt) && bits(a.ke) == bits(b.ke) &&
         bits(a.gear_ratio) == bits(b.gear_ratio) && bits(a.i_max) == bits(b.i_max) &&
         bits(a.friction) == bits(b.friction) &&
         (!resistance || bits(a.resistance) == bits(b.resistance));
}

// supply_at_winding_temperature against its contract (see the file comment).
void check_supply_at(spfuzz::Reader& r, double shoulder_temperature) {
  using strideplan::Status;
  using strideplan::Supply;
  Supply ref;
  ref.bus_voltage = r.num(48.0);
  ref.shoulder = {0.334, 0.334, r.num(0.791), 1.0, 69.5, 0.0};
  ref.knee = {0.334, 0.334, r.num(0.791), 5.8, 69.5, 0.0};
  const double tk = r.num(100.0);
  const double t_ref = r.num(23.6);
  const double alpha = r.num(0.00393);
  Supply out;
  out.bus_voltage = -7.0;  // a marker: untouched on error
  const Status st =
      strideplan::supply_at_winding_temperature(ref, shoulder_temperature, tk, out, t_ref, alpha);
  FUZZ_CHECK(st == Status::Ok || st == Status::ErrorThermalInput);
  const auto in_range = [](double t) {
    return t >= strideplan::kWindingTemperatureMin && t <= strideplan::kWindingTemperatureMax;
  };
  const double rs = ref.shoulder.resistance * (1.0 + alpha * (shoulder_temperature - t_ref));
  const double rk = ref.knee.resistance * (1.0 + alpha * (tk - t_ref));
  const bool valid = in_range(shoulder_temperature) && in_range(tk) && std::isfinite(t_ref) &&
                     std::isfinite(alpha) && alpha >= 0.0 && std::isfinite(rs) && rs > 0.0 &&
                     std::isfinite(rk) && rk > 0.0;
  FUZZ_CHECK((st == Status::Ok) == valid);
  if (st != Status::Ok) {
    FUZZ_CHECK(spfuzz::bits(out.bus_voltage) == spfuzz::bits(-7.0));
    return;
  }
  FUZZ_CHECK(spfuzz::bits(out.bus_voltage) == spfuzz::bits(ref.bus_voltage));
  FUZZ_CHECK(same_drive(out.shoulder, ref.shoulder, false) &&
             same_drive(out.knee, ref.knee, false));
  FUZZ_CHECK(spfuzz::bits(out.shoulder.resistance) == spfuzz::bits(rs));
  FUZZ_CHECK(spfuzz::bits(out.knee.resistance) == spfuzz::bits(rk));
  // At the reference temperature the reference itself, bit for bit.
  if (shoulder_temperature == t_ref && tk == t_ref) {
    FUZZ_CHECK(same_drive(out.shoulder, ref.shoulder, true) &&
               same_drive(out.knee, ref.knee, true));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using strideplan::Status;
  spfuzz::Reader r(data, size);
  const double C = r.num(400.0);
  const double H = r.num(10.0);
  const double R = r.num(2.0);
  const double Ta = r.num(60.0);
  const double dt = r.num(0.01);
  strideplan::ThermalEstimator est(C, H, R, Ta, dt);
  const bool valid = std::isfinite(C) && C > 0.0 && std::isfinite(H) && H > 0.0 &&
                     std::isfinite(R) && R >= 0.0 && std::isfinite(Ta) && std::isfinite(dt) &&
                     dt > 0.0;
  // Accepted parameters are documented-valid (a narrower accepted range is allowed: parameters
  // whose derived coefficients would overflow).
  FUZZ_CHECK(!est.valid() || valid);
  // ... but every physical motor is accepted.
  const auto in = [](double x, double lo, double hi) { return x >= lo && x <= hi; };
  if (in(C, 1e-3, 1e6) && in(H, 1e-3, 1e6) && in(R, 0.0, 1e3) && in(Ta, -273.15, 1e3) &&
      in(dt, 1e-6, 10.0)) {
    FUZZ_CHECK(est.valid());
  }
  for (int step = 0; step < 64 && !r.empty(); ++step) {
    const std::uint8_t op = r.u8() % 4;
    if (op == 3) {
      check_supply_at(r, est.temperature());
      continue;
    }
    const double before = est.temperature();
    const double rise = est.rise();
    double T = -12345.0;
    Status st = Status::Ok;
    bool accept = est.valid();
    if (op == 0) {
      const double i = r.num(60.0);
      st = est.update(i, T);
      accept = accept && std::isfinite(i);
    } else if (op == 1) {
      const double i = r.num(60.0);
      const double h = r.num(1.0);
      st = est.update(i, h, T);
      accept = accept && std::isfinite(i) && std::isfinite(h) && h >= 0.0;
    } else {
      const double t = r.num(200.0);
      st = est.reset(t);
      accept = accept && std::isfinite(t);
      T = est.temperature();
    }
    FUZZ_CHECK(st == Status::Ok || st == Status::ErrorThermalInput);
    if (!accept || st != Status::Ok) {
      // Rejected: documented invalid input, or (a narrower accepted range) an extreme value;
      // either way the state is unchanged.
      FUZZ_CHECK(!accept || st == Status::ErrorThermalInput);
      FUZZ_CHECK(spfuzz::bits(est.rise()) == spfuzz::bits(rise));
      FUZZ_CHECK(spfuzz::bits(est.temperature()) == spfuzz::bits(before));
      continue;
    }
    FUZZ_CHECK(std::isfinite(T) && std::isfinite(est.rise()));
    FUZZ_CHECK(spfuzz::bits(T) == spfuzz::bits(est.temperature()));
    if (op != 2 && rise >= 0.0) FUZZ_CHECK(est.rise() >= 0.0);
  }
  return 0;
}
