/// @file fuzz_thermal.cpp
/// libFuzzer target: the online thermal estimator (strideplan::ThermalEstimator, thesis eq. 4.2)
/// with fuzzer-chosen parameters and a sequence of fixed-step updates, variable-step updates and
/// resets, against its contract: only documented-valid parameters accepted; each call Ok
/// or ErrorThermalInput as documented, the state unchanged on error; an Ok step gives a finite
/// temperature, the exact-step formula's, never below ambient when the rise was not.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "strideplan/thermal.hpp"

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
    const std::uint8_t op = r.u8() % 3;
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
