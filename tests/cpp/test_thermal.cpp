/// @file test_thermal.cpp
/// ThermalEstimator (thesis 4.1, eq. 4.2/4.3): closed-form step response, variable step, error
/// statuses, noexcept at compile time, and zero heap allocations per update.
/// Cross-validated against: eq. 4.3 in closed form, the thesis's 300 W test (39 s -> +41.6 K).
/// The supply at winding temperatures (eq. 4.1): the resistance against the coefficient, errors,
/// and a planner at V_bus = 1e12 whose windings are hot planning as without a supply.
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
#include "fixtures.hpp"
#include "strideplan/strideplan.hpp"
#include "strideplan/thermal.hpp"
#include "table_writer.hpp"

using strideplan::Capacity;
using strideplan::MotorDrive;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::Supply;
using strideplan::supply_at_winding_temperature;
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

namespace {
// The thesis's drives: HT05001 (0.334 N m/A, 0.791 ohm at 23.6 deg C, 69.5 A), knee 5.8:1.
Supply thesis_supply(double v_bus) {
  return Supply{v_bus, MotorDrive{0.334, 0.334, kR, 1.0, 69.5, 0.0},
                MotorDrive{0.334, 0.334, kR, 5.8, 69.5, 0.0}};
}
}  // namespace

TEST_CASE("hot windings: the resistance follows copper's coefficient, nothing else changes") {
  const Supply cold = thesis_supply(48.0);
  Supply hot;
  REQUIRE(supply_at_winding_temperature(cold, 155.0, 89.9, hot) == Status::Ok);
  // R(T) = R0 (1 + alpha (T - T0)), alpha 0.00393 /K, T0 23.6 deg C: 1.1995 ohm at 155 deg C.
  CHECK(hot.shoulder.resistance == doctest::Approx(kR * (1.0 + 0.00393 * (155.0 - kT0))));
  CHECK(hot.shoulder.resistance == doctest::Approx(1.1995).epsilon(1e-4));
  CHECK(hot.knee.resistance == doctest::Approx(kR * (1.0 + 0.00393 * (89.9 - kT0))));
  // Linear in T: equal steps of temperature, equal steps of resistance.
  Supply a, b;
  REQUIRE(supply_at_winding_temperature(cold, 40.0, 40.0, a) == Status::Ok);
  REQUIRE(supply_at_winding_temperature(cold, 80.0, 80.0, b) == Status::Ok);
  CHECK(b.shoulder.resistance - a.shoulder.resistance ==
        doctest::Approx(a.shoulder.resistance - kR * (1.0 + 0.00393 * (0.0 - kT0))));
  CHECK(hot.bus_voltage == cold.bus_voltage);
  CHECK(hot.shoulder.kt == cold.shoulder.kt);
  CHECK(hot.shoulder.ke == cold.shoulder.ke);
  CHECK(hot.knee.gear_ratio == cold.knee.gear_ratio);
  CHECK(hot.knee.i_max == cold.knee.i_max);
  // At the reference temperature the supply is the reference's, bit for bit.
  Supply same;
  REQUIRE(supply_at_winding_temperature(cold, kT0, kT0, same) == Status::Ok);
  CHECK(same.shoulder.resistance == cold.shoulder.resistance);
  CHECK(same.knee.resistance == cold.knee.resistance);
  // Another reference and coefficient: R0 at 20 deg C, alpha = 0.004 /K.
  REQUIRE(supply_at_winding_temperature(cold, 120.0, 20.0, a, 20.0, 0.004) == Status::Ok);
  CHECK(a.shoulder.resistance == doctest::Approx(kR * 1.4));
  CHECK(a.knee.resistance == kR);
}

TEST_CASE("hot windings: bad temperatures return ErrorThermalInput, the output untouched") {
  const Supply cold = thesis_supply(48.0);
  Supply out = thesis_supply(7.0);
  CHECK(supply_at_winding_temperature(cold, 155.1, 20.0, out) == Status::ErrorThermalInput);
  CHECK(supply_at_winding_temperature(cold, 20.0, -50.1, out) == Status::ErrorThermalInput);
  CHECK(supply_at_winding_temperature(cold, kNaN, 20.0, out) == Status::ErrorThermalInput);
  CHECK(supply_at_winding_temperature(cold, 20.0, kInf, out) == Status::ErrorThermalInput);
  CHECK(supply_at_winding_temperature(cold, 20.0, 20.0, out, kNaN) == Status::ErrorThermalInput);
  CHECK(supply_at_winding_temperature(cold, 20.0, 20.0, out, kT0, -1e-3) ==
        Status::ErrorThermalInput);
  CHECK(supply_at_winding_temperature(cold, 20.0, 20.0, out, kT0, kInf) ==
        Status::ErrorThermalInput);
  // A coefficient that takes the resistance to zero or below at -50 deg C.
  CHECK(supply_at_winding_temperature(cold, -50.0, 20.0, out, kT0, 1.0 / 73.6) ==
        Status::ErrorThermalInput);
  CHECK(out.bus_voltage == 7.0);
  CHECK(out.shoulder.resistance == kR);
  // The limits themselves are accepted.
  CHECK(supply_at_winding_temperature(cold, -50.0, 155.0, out) == Status::Ok);
  static_assert(noexcept(supply_at_winding_temperature(cold, 1.0, 1.0, out)));
}

TEST_CASE("V_bus = 1e12 with hot windings plans as without a supply, allocation-free") {
  const strideplan::EnvelopeTable t = sptest::loaded(sptest::synthetic_spec_v2(3, 50, {7}));
  const Capacity cap{50, 16};
  Planner plain(t, cap), hot(t, cap);
  ThermalEstimator est_s(kC, kH, kR, kT0, 1e-3), est_k(kC, kH, kR, kT0, 1e-3);
  const Supply cold = thesis_supply(1e12);
  PlanResult a(cap), b(cap);
  const PlanOptions full{true};
  int strides = 0;
  const long before = g_allocs.load();
  for (const double h : {0.40, 0.425, 0.45}) {
    for (const double v : {1.0, 6.0, 14.0}) {
      for (const double peak : {50.0, 150.0, 300.0}) {
        // Heat the windings a stride's worth (500 steps of 1 ms at 30 A and 20 A), then feed
        // the planner's supply.
        double ts = 0.0, tk = 0.0;
        for (int k = 0; k < 500; ++k) {
          REQUIRE(est_s.update(30.0, ts) == Status::Ok);
          REQUIRE(est_k.update(20.0, tk) == Status::Ok);
        }
        Supply s;
        REQUIRE(supply_at_winding_temperature(cold, ts, tk, s) == Status::Ok);
        REQUIRE(hot.set_supply(s) == Status::Ok);
        const strideplan::Forces f = sptest::arch_demand(13, peak);
        REQUIRE(plain.plan(f, h, v, a, full) == Status::Ok);
        REQUIRE(hot.plan(f, h, v, b, full) == Status::Ok);
        CHECK(a.feasible == b.feasible);
        CHECK(a.touchdown == b.touchdown);
        for (int i = 0; i < 50; ++i) {
          for (int j = 0; j < 13; ++j) CHECK(a.capability.at(i, j) == b.capability.at(i, j));
        }
        if (a.feasible) {
          for (int j = 0; j < 13; ++j) {
            CHECK(a.torques(j, 0) == b.torques(j, 0));
            CHECK(a.torques(j, 1) == b.torques(j, 1));
            CHECK(a.margins[j] == b.margins[j]);
          }
        }
        ++strides;
      }
    }
  }
  CHECK(g_allocs.load() == before);
  CHECK(strides == 27);
  // The windings did heat: the last supply's resistances are above the cold ones.
  CHECK(hot.supply().shoulder.resistance > kR * 1.1);
  CHECK(hot.supply().knee.resistance > kR * 1.05);
}
