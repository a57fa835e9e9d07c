// The structural load limit along the leg (docs/structural-load.md): an Envelope decides a force
// whose axial foot force u . d (u the unit vector from the foot to the shoulder, d = F - F_zf) is
// just above the limit outside and just below inside, binding Load; on the shipped front leg at
// 30 deg from vertical the rated load is the limit on u . d, not on d_y, in the envelope and the
// planner alike; the planner with a limit admits exactly the entries the planner without one
// admits and whose u . d (from the table's own envelope of that state) is within the limit;
// cleared, it plans bit for bit as before; a bad limit is ErrorLoadInvalid and changes nothing;
// plan() does not allocate.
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

namespace {
// The foot force along the leg, u . (F - F_zf) [N], written out.
double axial(const Envelope& e, const Vec2& F) {
  return e.axis.x() * (F.x() - e.F_zf.x()) + e.axis.y() * (F.y() - e.F_zf.y());
}
}  // namespace

TEST_CASE("envelope: u . d just above the limit is outside, just below inside, binding Load") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec(3, 40));
  int checked = 0;
  for (int i = 0; i < 40; ++i) {
    Envelope e;
    REQUIRE(t.envelope(0.425, i, 3.0, 0.0, 0.0, 0.0, e) == Status::Ok);
    if (!e.valid) continue;
    CHECK(e.axis == strideplan::leg_axis(t.x(i), 0.425));
    const Vec2 F = e.F_zf + Vec2(0.0, 30.0);  // straight down, inside the cone
    if (!e.contains(F)) continue;
    const double a = axial(e, F);
    CHECK(a < (F - e.F_zf).y());  // the leg is inclined: less than d_y along it
    Envelope lim = e;
    lim.load_max = a * (1.0 + 1e-9);
    CHECK(lim.contains(F));
    lim.load_max = a * (1.0 - 1e-9);
    CHECK_FALSE(lim.contains(F));
    Constraint b = Constraint::Unreachable;
    const double m = lim.margin(F, &b);
    CHECK(b == Constraint::Load);
    CHECK(m == lim.load_max - a);
    CHECK(m < 0.0);
    ++checked;
  }
  CHECK(checked > 5);
}

TEST_CASE("front leg 30 deg from vertical: the rated load along the leg, just over refused") {
  EnvelopeTable t;
  REQUIRE(strideplan::load_table(STRIDEPLAN_TABLES_DIR "/front_leg.sptable", t) == Status::Ok);
  const double deg30 = std::atan(1.0) * 4.0 / 6.0;
  const double L = strideplan::kRatedLoadFront;
  const double v = 2.0;
  Planner planner(t, Capacity{t.n_positions(), 1});
  REQUIRE(planner.set_load_limit(L) == Status::Ok);
  PlanResult out(planner.capacity());
  int states = 0, pairs = 0, binds = 0, vertical_admits = 0;
  for (int i = 0; i < t.n_positions(); ++i) {
    // The height at which the stored state (x_i, h) puts the leg 30 deg from vertical.
    const double h = std::abs(t.x(i)) / std::tan(deg30);
    if (!(h >= t.height(0) && h <= t.height(t.n_heights() - 1))) continue;
    Envelope e;
    REQUIRE(t.envelope(h, i, v, 0.0, 0.0, 0.0, e) == Status::Ok);
    if (!e.valid) continue;
    CHECK(std::atan2(std::abs(e.axis.x()), e.axis.y()) == doctest::Approx(deg30).epsilon(1e-12));
    ++states;
    Envelope lim = e;
    lim.load_max = L;
    const Vec2 u = e.axis;
    const Vec2 n(u.y(), -u.x());  // across the leg
    for (double off = -600.0; off <= 600.0; off += 25.0) {
      // On the line u . d = L, well inside the envelope without a limit: only the load decides.
      const Vec2 F = e.F_zf + L * u + off * n;
      if (!(e.margin(F) > 1.0)) continue;
      const Vec2 over = F + 1e-6 * L * u, under = F - 1e-6 * L * u;
      CHECK(axial(e, over) > L);
      CHECK(axial(e, under) < L);
      CHECK(lim.contains(under));
      CHECK_FALSE(lim.contains(over));
      Constraint b = Constraint::Unreachable;
      CHECK(lim.margin(over, &b) < 0.0);
      CHECK(b == Constraint::Load);
      // The planner decides R(i, 0) of a one-sample profile as the envelope does.
      for (const Vec2& f : {over, under}) {
        const double fv[2] = {f.x(), f.y()};
        REQUIRE(planner.plan(fv, 1, h, v, out, PlanOptions{true}) == Status::Ok);
        CHECK((out.capability.at(i, 0) == Capability::Feasible) == lim.contains(f));
        if (out.touchdown == i && lim.contains(f)) {
          CHECK(out.binding[0] == Constraint::Load);  // 1 mN from the load row, > 1 N from others
          ++binds;
        }
      }
      ++pairs;
    }
    // What the vertical row got wrong here, over a grid of foot forces > 1 N inside the envelope
    // without a limit: d_y <= L admitted some over the rating along the leg (none here has
    // d_y > L under it); the row along the leg decides them by u . d.
    for (double dx = -900.0; dx <= 900.0; dx += 20.0) {
      for (double dy = 500.0; dy <= 2000.0; dy += 20.0) {
        const Vec2 F = e.F_zf + Vec2(dx, dy);
        if (!(e.margin(F) > 1.0)) continue;
        const double a = axial(e, F);
        if (std::abs(a - L) < 1e-6 * L) continue;
        CHECK(lim.contains(F) == (a < L));
        vertical_admits += dy <= L && a > L ? 1 : 0;
      }
    }
  }
  CHECK(states >= 4);
  CHECK(pairs >= 10);
  CHECK(binds > 0);
  CHECK(vertical_admits > 0);
}

TEST_CASE("planner: the load limit removes exactly the entries with u . d above it") {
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
              const double dy = axial(e, Vec2(f(j, 0), f(j, 1)));
              if (std::abs(dy - L) < 1e-6 * L) continue;  // the two maps round differently
              CHECK(is == (was && dy <= L));
              removed += was && !is ? 1 : 0;
            }
          }
        }
        if (!a.feasible) continue;
        // A limit just above the chosen stride's largest u . d keeps that stride (and binds there
        // as Load); just below, that touchdown is no longer feasible.
        double dy_max = 0.0;
        int j_max = 0;
        for (int j = 0; j < s; ++j) {
          Envelope e;
          REQUIRE(t.envelope(h, a.touchdown + j, v, 0.0, 0.0, 0.0, e) == Status::Ok);
          const double dy = axial(e, Vec2(f(j, 0), f(j, 1)));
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
  PlanResult a(cap), b(cap);
  // A plan under the limit first: its axes stay in the workspace, and must not matter once
  // the limit is cleared.
  REQUIRE(lim.plan(sptest::arch_demand(13, 150.0), 0.45, 5.0, b) == Status::Ok);
  lim.clear_load_limit();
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
