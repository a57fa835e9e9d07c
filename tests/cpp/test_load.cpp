// The structural load limit (docs/structural-load.md): an Envelope decides a force whose vertical
// foot force d_y is just above the limit outside and just below inside, binding Load; the planner
// with a limit admits exactly the entries the planner without one admits and whose d_y (from the
// table's own envelope of that state) is within the limit; cleared, it plans bit for bit as
// before; a bad limit is ErrorLoadInvalid and changes nothing; plan() does not allocate.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <strideplan/strideplan.hpp>
#include <vector>

#include "alloc_counter.hpp"
#include "fixtures.hpp"
#include "table_writer.hpp"

using strideplan::Capability;
using strideplan::Capacity;
using strideplan::Constraint;
using strideplan::Envelope;
using strideplan::EnvelopeTable;
using strideplan::Forces;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::Vec2;

TEST_CASE("envelope: d_y just above the limit is outside, just below inside, binding Load") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec(3, 40));
  int checked = 0;
  for (int i = 0; i < 40; ++i) {
    Envelope e;
    REQUIRE(t.envelope(0.425, i, 3.0, 0.0, 0.0, 0.0, e) == Status::Ok);
    if (!e.valid) continue;
    const Vec2 F = e.F_zf + Vec2(0.0, 30.0);  // straight down, inside the cone
    if (!e.contains(F)) continue;
    const double dy = (F - e.F_zf).y();
    Envelope lim = e;
    lim.load_max = dy * (1.0 + 1e-9);
    CHECK(lim.contains(F));
    lim.load_max = dy * (1.0 - 1e-9);
    CHECK_FALSE(lim.contains(F));
    Constraint b = Constraint::Unreachable;
    const double m = lim.margin(F, &b);
    CHECK(b == Constraint::Load);
    CHECK(m == lim.load_max - dy);
    CHECK(m < 0.0);
    ++checked;
  }
  CHECK(checked > 5);
}

TEST_CASE("planner: the load limit removes exactly the entries with d_y above it") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec(3, 50));
  const Capacity cap{50, 16};
  Planner plain(t, cap), lim(t, cap);
  PlanResult a(cap), b(cap);
  const PlanOptions full{true};
  const int s = 13;
  int removed = 0, load_binds = 0;
  for (const double h : {0.40, 0.425}) {
    for (const double v : {1.0, 6.0}) {
      for (const double peak : {60.0, 150.0}) {
        const Forces f = sptest::arch_demand(s, peak);
        REQUIRE(plain.plan(f, h, v, a, full) == Status::Ok);
        for (const double L : {0.9 * peak, 0.6 * peak, 0.3 * peak}) {
          REQUIRE(lim.set_load_limit(L) == Status::Ok);
          CHECK(lim.load_limit() == L);
          REQUIRE(lim.plan(f, h, v, b, full) == Status::Ok);
          for (int i = 0; i < 50; ++i) {
            Envelope e;
            REQUIRE(t.envelope(h, i, v, 0.0, 0.0, 0.0, e) == Status::Ok);
            for (int j = 0; j < s; ++j) {
              const bool was = a.capability.at(i, j) == Capability::Feasible;
              const bool is = b.capability.at(i, j) == Capability::Feasible;
              const double dy = f(j, 1) - e.F_zf.y();
              if (std::abs(dy - L) < 1e-6 * L) continue;  // the two maps round differently
              CHECK(is == (was && dy <= L));
              removed += was && !is ? 1 : 0;
            }
          }
        }
        if (!a.feasible) continue;
        // A limit just above the chosen stride's largest d_y keeps that stride (and binds there
        // as Load); just below, that touchdown is no longer feasible.
        double dy_max = 0.0;
        int j_max = 0;
        for (int j = 0; j < s; ++j) {
          Envelope e;
          REQUIRE(t.envelope(h, a.touchdown + j, v, 0.0, 0.0, 0.0, e) == Status::Ok);
          const double dy = f(j, 1) - e.F_zf.y();
          if (dy > dy_max) {
            dy_max = dy;
            j_max = j;
          }
        }
        REQUIRE(lim.set_load_limit(dy_max * (1.0 + 1e-9)) == Status::Ok);
        REQUIRE(lim.plan(f, h, v, b) == Status::Ok);
        // The limit only removes touchdowns, and not this one: the choice stays.
        CHECK(b.touchdown == a.touchdown);
        if (b.touchdown == a.touchdown) {
          CHECK(b.binding[static_cast<std::size_t>(j_max)] == Constraint::Load);
          CHECK(b.margins[j_max] == doctest::Approx(1e-9 * dy_max).epsilon(1e-3));
          ++load_binds;
        }
        REQUIRE(lim.set_load_limit(dy_max * (1.0 - 1e-9)) == Status::Ok);
        REQUIRE(lim.plan(f, h, v, b) == Status::Ok);
        CHECK(b.touchdown != a.touchdown);
      }
    }
  }
  CHECK(removed > 0);
  CHECK(load_binds > 0);
}

TEST_CASE("cleared or never set, the load limit changes nothing; bad limits are rejected") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec(3, 50));
  const Capacity cap{50, 16};
  Planner plain(t, cap), lim(t, cap);
  CHECK(std::isinf(lim.load_limit()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  REQUIRE(lim.set_load_limit(strideplan::kRatedLoadFront) == Status::Ok);
  for (const double bad : {0.0, -1.0, nan, inf, -inf}) {
    CHECK(lim.set_load_limit(bad) == Status::ErrorLoadInvalid);
    CHECK(lim.load_limit() == strideplan::kRatedLoadFront);
  }
  lim.clear_load_limit();
  PlanResult a(cap), b(cap);
  for (const double peak : {60.0, 150.0, 300.0}) {
    const Forces f = sptest::arch_demand(13, peak);
    REQUIRE(plain.plan(f, 0.425, 5.0, a, PlanOptions{true}) == Status::Ok);
    REQUIRE(lim.plan(f, 0.425, 5.0, b, PlanOptions{true}) == Status::Ok);
    CHECK(a.touchdown == b.touchdown);
    CHECK(a.effort == b.effort);
    for (int j = 0; j < 13 && a.feasible; ++j) {
      CHECK(a.margins[j] == b.margins[j]);
      CHECK(a.binding[static_cast<std::size_t>(j)] == b.binding[static_cast<std::size_t>(j)]);
    }
  }
}

TEST_CASE("plan() with a load limit does not allocate") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec(3, 50));
  const Capacity cap{50, 16};
  Planner p(t, cap);
  REQUIRE(p.set_load_limit(100.0) == Status::Ok);
  PlanResult out(cap);
  const Forces f = sptest::arch_demand(13, 150.0);
  const long before = g_allocs.load();
  CHECK(p.plan(f, 0.425, 5.0, out) == Status::Ok);
  CHECK(p.plan(f, 0.425, 5.0, out, PlanOptions{true}) == Status::Ok);
  CHECK(g_allocs.load() == before);
}
