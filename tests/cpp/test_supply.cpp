// The supply limit (supply.hpp, docs/supply.md): checks of a Supply, the interval's closed forms,
// format version 2 in the loader and the in-place view, and the planner with a supply: equal to
// the planner without one as V_bus -> inf, an interval that binds at speed, a rejected supply
// that leaves the planner as it was, no allocation in plan().
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <strideplan/strideplan.hpp>
#include <vector>

#include "../../cpp/src/detail/drive.hpp"
#include "../../cpp/src/detail/table_layout.hpp"
#include "alloc_counter.hpp"
#include "fixtures.hpp"
#include "table_writer.hpp"

using strideplan::Capacity;
using strideplan::EnvelopeTable;
using strideplan::Forces;
using strideplan::MotorDrive;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::Supply;

namespace {

// The HT05001 of the thesis: 0.334 N m/A, 0.791 ohm terminal to terminal, 69.5 A.
MotorDrive ht05001(double gear) { return MotorDrive{0.334, 0.334, 0.791, gear, 69.5, 0.0}; }
Supply thesis_supply(double v_bus) { return Supply{v_bus, ht05001(1.0), ht05001(5.8)}; }

}  // namespace

TEST_CASE("supply checks: each bad parameter its own status") {
  const strideplan::TorqueLimits lim{23.2, 134.56};
  strideplan::detail::DriveBounds a, b;
  CHECK(strideplan::supply_bounds(thesis_supply(48.0), lim, a, b) == Status::Ok);
  CHECK(a.ic == doctest::Approx(0.334 * 69.5));
  CHECK(b.av == doctest::Approx(5.8 * 0.334 * 48.0 / 0.791));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int field = 0; field < 7; ++field) {
    Supply s = thesis_supply(48.0);
    switch (field) {
      case 0:
        s.bus_voltage = 0.0;
        break;
      case 1:
        s.shoulder.kt = nan;
        break;
      case 2:
        s.knee.ke = -1.0;
        break;
      case 3:
        s.knee.resistance = 0.0;
        break;
      case 4:
        s.shoulder.gear_ratio = std::numeric_limits<double>::infinity();
        break;
      case 5:
        s.knee.i_max = nan;
        break;
      default:
        s.shoulder.friction = -0.1;
        break;
    }
    CAPTURE(field);
    CHECK(strideplan::supply_bounds(s, lim, a, b) == Status::ErrorSupplyInvalid);
  }
  Supply s = thesis_supply(48.0);
  s.shoulder.i_max = 80.0;  // 26.7 N m > 23.2 N m
  CHECK(strideplan::supply_bounds(s, lim, a, b) == Status::ErrorSupplyCurrent);
}

TEST_CASE("interval closed forms") {
  strideplan::detail::DriveBounds d, k;
  REQUIRE(strideplan::supply_bounds(thesis_supply(48.0), {23.2, 134.56}, d, k) == Status::Ok);
  double lo = 0.0, hi = 0.0;
  strideplan::detail::drive_interval(d, 23.2, 0.0, lo, hi);  // at rest: min(tau_max, av)
  CHECK(hi == doctest::Approx(0.334 * 48.0 / 0.791).epsilon(1e-14));
  CHECK(lo == -hi);
  strideplan::detail::drive_interval(d, 23.2, 48.0 / 0.334, lo, hi);  // w_m = V / k_e
  CHECK(std::abs(hi) < 1e-12);
  CHECK(lo == -23.2);
  strideplan::detail::drive_interval(k, 134.56, -48.0 / 0.334 / 5.8, lo, hi);  // the other way
  CHECK(std::abs(lo) < 1e-12);
  CHECK(hi == 134.56);
}

TEST_CASE("version 2 loads in both readers; a version-1 table has no supply limit") {
  const sptest::TableSpec v2 = sptest::synthetic_spec_v2(3, 40, {5, 47});
  EnvelopeTable t = sptest::loaded(v2);
  CHECK(t.format_version() == 2);
  CHECK(t.has_joint_rates());
  CHECK(t.cell(1, 3)[32] == v2.coeffs[(40 + 3) * 34 + 32]);
  CHECK(strideplan::detail::TableRows::array(t, 1, strideplan::detail::kRowRateK)[3] ==
        v2.coeffs[(40 + 3) * 34 + 33]);
  const std::vector<std::uint8_t> bytes = sptest::write_table(v2);
  alignas(8) std::vector<double> aligned((bytes.size() + 7) / 8);
  std::memcpy(aligned.data(), bytes.data(), bytes.size());
  strideplan::TableView view;
  REQUIRE(strideplan::view_table(reinterpret_cast<const std::uint8_t*>(aligned.data()),
                                 bytes.size(), view) == Status::Ok);
  CHECK(view.format_version() == 2);
  Planner from_view(view, Capacity{40, 16});
  CHECK(from_view.set_supply(thesis_supply(48.0)) == Status::Ok);
  // A version-2 header over 32-coefficient cells, and version 3: the documented statuses.
  sptest::TableSpec bad = sptest::synthetic_spec(3, 40);
  bad.version = 2;
  const std::vector<std::uint8_t> b2 = sptest::write_table(bad);
  EnvelopeTable tb;
  CHECK(strideplan::load_table_from_memory(b2.data(), b2.size(), tb) == Status::ErrorTableShape);
  bad.version = 3;
  const std::vector<std::uint8_t> b3 = sptest::write_table(bad);
  CHECK(strideplan::load_table_from_memory(b3.data(), b3.size(), tb) == Status::ErrorTableVersion);
  EnvelopeTable v1 = sptest::loaded(sptest::synthetic_spec(3, 40));
  Planner p1(v1, Capacity{40, 16});
  CHECK(p1.set_supply(thesis_supply(48.0)) == Status::ErrorTableNoJointRates);
  CHECK_FALSE(p1.has_supply());
}

TEST_CASE("V_bus -> inf plans as without a supply; 48 V binds at speed") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec_v2(3, 50, {7}));
  const Capacity cap{50, 16};
  Planner plain(t, cap), inf(t, cap), low(t, cap);
  REQUIRE(inf.set_supply(thesis_supply(1e12)) == Status::Ok);
  REQUIRE(low.set_supply(thesis_supply(48.0)) == Status::Ok);
  PlanResult a(cap), b(cap), c(cap);
  const PlanOptions full{true};
  int binds = 0;
  for (const double h : {0.40, 0.425, 0.45}) {
    for (const double v : {1.0, 6.0, 14.0}) {
      for (const double peak : {50.0, 150.0, 300.0}) {
        const Forces f = sptest::arch_demand(13, peak);
        REQUIRE(plain.plan(f, h, v, a, full) == Status::Ok);
        REQUIRE(inf.plan(f, h, v, b, full) == Status::Ok);
        REQUIRE(low.plan(f, h, v, c, full) == Status::Ok);
        CHECK(a.feasible == b.feasible);
        CHECK(a.touchdown == b.touchdown);
        for (int i = 0; i < 50; ++i) {
          for (int j = 0; j < 13; ++j) {
            CHECK(a.capability.at(i, j) == b.capability.at(i, j));
            // Fewer volts, never more feasible entries.
            if (c.capability.at(i, j) == strideplan::Capability::Feasible) {
              CHECK(a.capability.at(i, j) == strideplan::Capability::Feasible);
            } else if (a.capability.at(i, j) == strideplan::Capability::Feasible) {
              ++binds;
            }
          }
        }
        if (a.feasible) {
          for (int j = 0; j < 13; ++j) {
            CHECK(a.torques(j, 0) == b.torques(j, 0));
            CHECK(a.torques(j, 1) == b.torques(j, 1));
            CHECK(a.margins[j] == b.margins[j]);
            CHECK(a.binding[static_cast<std::size_t>(j)] == b.binding[static_cast<std::size_t>(j)]);
          }
        }
      }
    }
  }
  CHECK(binds > 0);  // the 48 V supply removed some entries the torque box alone allows
  // Removing the supply gives the plain planner back; a rejected supply changes nothing.
  Supply bad = thesis_supply(48.0);
  bad.knee.resistance = -1.0;
  CHECK(low.set_supply(bad) == Status::ErrorSupplyInvalid);
  CHECK(low.has_supply());
  low.clear_supply();
  const Forces f = sptest::arch_demand(13, 150.0);
  REQUIRE(plain.plan(f, 0.425, 14.0, a, full) == Status::Ok);
  REQUIRE(low.plan(f, 0.425, 14.0, c, full) == Status::Ok);
  CHECK(a.touchdown == c.touchdown);
}

TEST_CASE("plan() with a supply does not allocate") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec_v2(3, 50));
  const Capacity cap{50, 16};
  Planner p(t, cap);
  REQUIRE(p.set_supply(thesis_supply(48.0)) == Status::Ok);
  PlanResult out(cap);
  const Forces f = sptest::arch_demand(13, 150.0);
  const long before = g_allocs.load();
  for (const double h : {0.40, 0.4123, 0.45}) {
    CHECK(p.plan(f, h, 9.0, out) == Status::Ok);
    CHECK(p.plan(f, h, 9.0, out, PlanOptions{true}) == Status::Ok);
  }
  CHECK(g_allocs.load() == before);
}
