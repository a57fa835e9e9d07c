/// @file test_thermal.cpp
/// ThermalEstimator (thesis 4.1, eq. 4.2/4.3): closed-form step response, variable step, error
/// statuses, noexcept at compile time, and zero heap allocations per update.
/// Cross-validated against: eq. 4.3 in closed form, the thesis's 300 W test (39 s -> +41.6 K).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>
#include <utility>

#include "alloc_counter.hpp"
#include "strideplan/thermal.hpp"

using strideplan::Status;
using strideplan::ThermalEstimator;

namespace {
constexpr double kC = 170.7;  // [J/K]
constexpr double kH = 4.802;  // [W/K]
constexpr double kR = 0.791;  // [ohm]
constexpr double kT0 = 23.6;  // [deg C]
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

static_assert(noexcept(std::declval<ThermalEstimator&>().update(1.0, std::declval<double&>())));
static_assert(noexcept(std::declval<ThermalEstimator&>().update(1.0, 1e-3,
                                                                std::declval<double&>())));
static_assert(noexcept(std::declval<ThermalEstimator&>().reset(1.0)));
static_assert(noexcept(ThermalEstimator(kC, kH, kR, kT0, 1e-3)));

TEST_CASE("fixed-step response equals eq. 4.3 in closed form") {
  const double dt = 1e-3;
  ThermalEstimator est(kC, kH, kR, kT0, dt);
  REQUIRE(est.valid());
  CHECK(est.decay() == doctest::Approx(std::exp(-kH * dt / kC)).epsilon(1e-15));
  const double current = std::sqrt(300.0 / kR);  // the thesis's 300 W test
  double T = 0.0;
  for (int k = 1; k <= 39000; ++k) {
    REQUIRE(est.update(current, T) == Status::Ok);
    if (k % 3000 == 0) {
      const double t = k * dt;
      const double closed = kT0 + (300.0 / kH) * (1.0 - std::exp(-t * kH / kC));
      CHECK(std::abs(T - closed) < 1e-9);
    }
  }
  CHECK(std::abs((T - kT0) - 41.6) < 0.2);  // 39 s -> +41.6 K
  CHECK(est.temperature() == T);
}

TEST_CASE("variable step: one long step equals many short ones; cooling from a reset") {
  ThermalEstimator a(kC, kH, kR, kT0, 0.01);
  ThermalEstimator b(kC, kH, kR, kT0, 0.01);
  double Ta = 0.0;
  double Tb = 0.0;
  REQUIRE(a.update(40.0, 10.0, Ta) == Status::Ok);
  for (int k = 0; k < 1000; ++k) REQUIRE(b.update(40.0, Tb) == Status::Ok);
  CHECK(std::abs(Ta - Tb) < 1e-9);
  REQUIRE(a.reset(100.0) == Status::Ok);
  REQUIRE(a.update(0.0, 35.0, Ta) == Status::Ok);
  CHECK(std::abs(Ta - (kT0 + (100.0 - kT0) * std::exp(-35.0 * kH / kC))) < 1e-12);
  REQUIRE(a.update(5.0, 0.0, Ta) == Status::Ok);  // dt = 0: unchanged
  CHECK(std::abs(Ta - (kT0 + (100.0 - kT0) * std::exp(-35.0 * kH / kC))) < 1e-12);
}

TEST_CASE("bad input returns ErrorThermalInput and leaves the state") {
  ThermalEstimator est(kC, kH, kR, kT0, 1e-3);
  double T = -1.0;
  REQUIRE(est.update(50.0, T) == Status::Ok);
  const double before = T;
  double out = 12345.0;
  CHECK(est.update(kNaN, out) == Status::ErrorThermalInput);
  CHECK(est.update(kInf, out) == Status::ErrorThermalInput);
  CHECK(est.update(1.0, -1e-3, out) == Status::ErrorThermalInput);
  CHECK(est.update(1.0, kNaN, out) == Status::ErrorThermalInput);
  CHECK(est.reset(kInf) == Status::ErrorThermalInput);
  CHECK(out == 12345.0);
  CHECK(est.temperature() == before);
  for (const auto& bad :
       {ThermalEstimator(-1.0, kH, kR, kT0, 1e-3), ThermalEstimator(kC, 0.0, kR, kT0, 1e-3),
        ThermalEstimator(kC, kH, -0.1, kT0, 1e-3), ThermalEstimator(kC, kH, kR, kNaN, 1e-3),
        ThermalEstimator(kC, kH, kR, kT0, 0.0)}) {
    ThermalEstimator e = bad;
    CHECK_FALSE(e.valid());
    CHECK(e.update(1.0, out) == Status::ErrorThermalInput);
  }
}

TEST_CASE("no heap allocation per update, on success and error paths") {
  ThermalEstimator est(kC, kH, kR, kT0, 1e-3);
  double T = 0.0;
  REQUIRE(est.update(1.0, T) == Status::Ok);  // warm up
  const long before = g_allocs.load();
  Status s = Status::Ok;
  for (int k = 0; k < 10000; ++k) {
    s = est.update(0.01 * k, T);
    if (s != Status::Ok) break;
    s = est.update(0.01 * k, 1e-3 * (k % 7), T);
    if (s != Status::Ok) break;
  }
  const Status e1 = est.update(kNaN, T);
  const Status e2 = est.update(1.0, -1.0, T);
  const Status e3 = est.reset(kNaN);
  const long after = g_allocs.load();
  CHECK(s == Status::Ok);
  CHECK(e1 == Status::ErrorThermalInput);
  CHECK(e2 == Status::ErrorThermalInput);
  CHECK(e3 == Status::ErrorThermalInput);
  CHECK(after == before);
  // the counter works
  int* volatile p = new int(3);  // volatile: no allocation elision (Clang elides new/delete)
  CHECK(g_allocs.load() == after + 1);
  delete p;
}
