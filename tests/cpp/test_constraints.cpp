// Cross-validates the SDFE halfspaces (constraints.hpp, thesis 5.2.2-5.2.3): halfspaces() against
// closed forms on hand-built envelopes and against Envelope::contains / margin on random forces,
// with and without a load limit; Planner::constraints against the planner's own capability matrix
// (full R) and margins on the synthetic table, heights on and between rows, with and without a
// load limit and a supply limit, and against halfspaces() of EnvelopeTable::envelope; rows written
// with kept settings; every bad argument against its Status; and no allocation on any path (the
// counting operator new of test_no_alloc.cpp, same pattern).
#define EIGEN_RUNTIME_NO_MALLOC
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <Eigen/LU>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <strideplan/strideplan.hpp>
#include <utility>

#include "alloc_counter.hpp"
#include "fixtures.hpp"
#include "table_writer.hpp"

using strideplan::Capability;
using strideplan::Capacity;
using strideplan::Constraint;
using strideplan::ConstraintRow;
using strideplan::ConstraintRows;
using strideplan::Envelope;
using strideplan::EnvelopeTable;
using strideplan::Forces;
using strideplan::Halfspaces;
using strideplan::kConstraintRows;
using strideplan::Mat2;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::Vec2;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Slack b_r - A_r F of row r of one state's rows at A (2 m doubles), b (m).
double slack(const double* A, const double* b, int r, const Vec2& F) {
  return b[r] - (A[2 * r] * F.x() + A[2 * r + 1] * F.y());
}

// All rows hold; `near` when some row is within 1e-9 (relative) of its boundary (a row with
// b = +inf, the load row without a limit, never is).
bool rows_hold(const double* A, const double* b, const Vec2& F, bool& near) {
  bool in = true;
  near = false;
  for (int r = 0; r < kConstraintRows; ++r) {
    const double sl = slack(A, b, r, F);
    in = in && sl >= 0.0;
    near = near || (std::isfinite(b[r]) &&
                    std::abs(sl) <= 1e-9 * (1.0 + std::abs(b[r]) + F.cwiseAbs().sum()));
  }
  return in;
}

// Row r alone fails while every other row holds with room (the row that decides F).
bool only_row_fails(const double* A, const double* b, const Vec2& F, int r) {
  for (int q = 0; q < kConstraintRows; ++q) {
    if ((slack(A, b, q, F) < 0.0) != (q == r)) return false;
  }
  return true;
}

strideplan::Supply thesis_supply(double v_bus) {
  const strideplan::MotorDrive s{0.334, 0.334, 0.791, 1.0, 69.5, 0.0};
  const strideplan::MotorDrive k{0.334, 0.334, 0.791, 5.8, 69.5, 0.0};
  return strideplan::Supply{v_bus, s, k};
}

// Smallest scaled slack (the margin) and its row.
double min_scaled(const double* A, const double* b, const Vec2& F, int& arg) {
  double best = kInf;
  arg = -1;
  for (int r = 0; r < kConstraintRows; ++r) {
    const double n = std::hypot(A[2 * r], A[2 * r + 1]);
    const double v = slack(A, b, r, F) / n;
    if (v < best) {
      best = v;
      arg = r;
    }
  }
  return best;
}

struct Loaded {
  EnvelopeTable table;
  explicit Loaded(const sptest::TableSpec& s) {
    const auto bytes = sptest::write_table(s);
    REQUIRE(strideplan::load_table_from_memory(bytes.data(), bytes.size(), table) == Status::Ok);
  }
};

}  // namespace

TEST_CASE("row names and the constraints they come from") {
  CHECK(kConstraintRows == 8);
  CHECK(strideplan::constraint_of(ConstraintRow::ShoulderTorqueMax) == Constraint::ShoulderTorque);
  CHECK(strideplan::constraint_of(ConstraintRow::ShoulderTorqueMin) == Constraint::ShoulderTorque);
  CHECK(strideplan::constraint_of(ConstraintRow::KneeTorqueMax) == Constraint::KneeTorque);
  CHECK(strideplan::constraint_of(ConstraintRow::KneeTorqueMin) == Constraint::KneeTorque);
  CHECK(strideplan::constraint_of(ConstraintRow::Contact) == Constraint::Contact);
  CHECK(strideplan::constraint_of(ConstraintRow::FrictionForward) == Constraint::Friction);
  CHECK(strideplan::constraint_of(ConstraintRow::FrictionBackward) == Constraint::Friction);
  CHECK(strideplan::constraint_of(ConstraintRow::Load) == Constraint::Load);
  CHECK(static_cast<int>(ConstraintRow::Load) == kConstraintRows - 1);
  // The names are the Python ones (strideplan.constraints.ROW_NAMES, envelope.CONSTRAINTS).
  CHECK(std::string(strideplan::to_string(ConstraintRow::ShoulderTorqueMax)) ==
        "shoulder_torque_max");
  CHECK(std::string(strideplan::to_string(ConstraintRow::FrictionBackward)) == "friction_backward");
  CHECK(std::string(strideplan::to_string(ConstraintRow::Load)) == "load");
  CHECK(std::string(strideplan::to_string(Constraint::ShoulderTorque)) == "shoulder_torque");
  CHECK(std::string(strideplan::to_string(Constraint::KneeTorque)) == "knee_torque");
  CHECK(std::string(strideplan::to_string(Constraint::Load)) == "load");
  static_assert(noexcept(
      strideplan::halfspaces(std::declval<const Envelope&>(), std::declval<Halfspaces&>())));
  static_assert(noexcept(
      std::declval<const Planner&>().constraints(0, 1, 0.4, 1.0, std::declval<ConstraintRows&>())));
}

TEST_CASE("halfspaces of a hand-made envelope: closed form") {
  // Tinv = diag(2, 4), F_za = (1, 2): tau = (2 (F_x - 1), 4 (F_y - 2)); F_zf = (0, -10).
  Envelope e;
  e.Tinv << 2.0, 0.0, 0.0, 4.0;
  e.T = e.Tinv.inverse();
  e.F_za = Vec2(1.0, 2.0);
  e.F_zf = Vec2(0.0, -10.0);
  e.ts_max = 3.0;
  e.tk_max = 5.0;
  e.mu = 0.5;
  e.valid = true;
  Halfspaces h;
  REQUIRE(strideplan::halfspaces(e, h) == Status::Ok);
  strideplan::HalfspaceMatrix A;
  A << 2, 0, -2, 0, 0, 4, 0, -4, 0, -1, 1, -0.5, -1, -0.5, 0, 1;
  strideplan::HalfspaceVector b;
  b << 5, 1, 13, -3, 10, 5, 5, kInf;  // no load limit: F_y <= +inf
  CHECK(h.A == A);
  CHECK(h.b == b);
  // Corners of the box meet two rows with equality.
  const Vec2 corner(2.5, 3.25);  // tau = (3, 5)
  CHECK(slack(h.A.data(), h.b.data(), 0, corner) == 0.0);
  CHECK(slack(h.A.data(), h.b.data(), 2, corner) == 0.0);
  // A load limit of 12 N: along the default axis (0, 1), F_y <= F_zf_y + 12 = 2, the same A.
  e.load_max = 12.0;
  REQUIRE(strideplan::halfspaces(e, h) == Status::Ok);
  b(7) = 2.0;
  CHECK(h.A == A);
  CHECK(h.b == b);
  // Along an inclined leg u = (0.6, 0.8): u . F <= u . F_zf + 12 = -8 + 12 = 4.
  e.axis = Vec2(0.6, 0.8);
  REQUIRE(strideplan::halfspaces(e, h) == Status::Ok);
  A(7, 0) = 0.6;
  A(7, 1) = 0.8;
  b(7) = 4.0;
  CHECK(h.A == A);
  CHECK(h.b == b);
}

TEST_CASE("halfspaces with a load limit equal Envelope::contains and name its margin") {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  Envelope e = sptest::skew_envelope();
  e.axis = strideplan::leg_axis(-0.2, 0.4);  // a leg 26.6 deg from vertical
  // A limit inside the torque box's reach of u . d, so that it cuts the envelope.
  double dy_top = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const Vec2 F = e.F_za + e.T * Vec2(u(rng) * e.ts_max, u(rng) * e.tk_max);
    dy_top = std::max(dy_top, e.axis.dot(F - e.F_zf));
  }
  e.load_max = 0.3 * dy_top;
  Halfspaces h;
  REQUIRE(strideplan::halfspaces(e, h) == Status::Ok);
  const int load = static_cast<int>(ConstraintRow::Load);
  int checked = 0, inside = 0, load_only = 0, load_binds = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vec2 F = e.F_za + e.T * Vec2(u(rng) * e.ts_max, u(rng) * e.tk_max);
    bool near = false;
    const bool in = rows_hold(h.A.data(), h.b.data(), F, near);
    if (near) continue;
    ++checked;
    inside += in ? 1 : 0;
    load_only += only_row_fails(h.A.data(), h.b.data(), F, load) ? 1 : 0;
    CHECK(in == e.contains(F));
    Constraint c = Constraint::Unreachable;
    const double m = e.margin(F, &c);
    int arg = -1;
    CHECK(min_scaled(h.A.data(), h.b.data(), F, arg) == doctest::Approx(m).epsilon(1e-9));
    CHECK(strideplan::constraint_of(static_cast<ConstraintRow>(arg)) == c);
    load_binds += c == Constraint::Load ? 1 : 0;
  }
  CHECK(checked > 19000);
  CHECK(inside > 500);
  CHECK(load_only > 500);  // forces only the load row refuses: without it the rows would differ
  CHECK(load_binds > 500);
}

TEST_CASE("halfspaces equal Envelope::contains and name Envelope::margin's constraint") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  const Envelope e = sptest::skew_envelope();
  Halfspaces h;
  REQUIRE(strideplan::halfspaces(e, h) == Status::Ok);
  int checked = 0, inside = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vec2 tau(u(rng) * e.ts_max, u(rng) * e.tk_max);
    const Vec2 F = e.F_za + e.T * tau;
    bool near = false;
    const bool in = rows_hold(h.A.data(), h.b.data(), F, near);
    if (near) continue;
    ++checked;
    inside += in ? 1 : 0;
    CHECK(in == e.contains(F));
    Constraint c = Constraint::Unreachable;
    const double m = e.margin(F, &c);
    int arg = -1;
    const double ms = min_scaled(h.A.data(), h.b.data(), F, arg);
    CHECK(ms == doctest::Approx(m).epsilon(1e-9));
    CHECK(strideplan::constraint_of(static_cast<ConstraintRow>(arg)) == c);
  }
  CHECK(checked > 19000);
  CHECK(inside > 1000);
  CHECK(inside < checked - 1000);
}

TEST_CASE("halfspaces: unreachable and bad envelopes") {
  Halfspaces h;
  Envelope e = sptest::skew_envelope();
  e.valid = false;
  CHECK(strideplan::halfspaces(e, h) == Status::Ok);
  CHECK(h.A.isZero());
  CHECK((h.b.array() == -1.0).all());
  e = sptest::skew_envelope();
  e.Tinv(0, 1) = kNaN;
  CHECK(strideplan::halfspaces(e, h) == Status::ErrorInvalidArgument);
  CHECK((h.b.array() == -1.0).all());
  for (const double bad : {0.0, -1.0, kNaN, kInf}) {
    e = sptest::skew_envelope();
    e.ts_max = bad;
    CHECK(strideplan::halfspaces(e, h) == Status::ErrorInvalidArgument);
    e = sptest::skew_envelope();
    e.tk_max = bad;
    CHECK(strideplan::halfspaces(e, h) == Status::ErrorInvalidArgument);
  }
  e = sptest::skew_envelope();
  e.mu = -0.1;
  CHECK(strideplan::halfspaces(e, h) == Status::ErrorInvalidArgument);
  e = sptest::skew_envelope();
  e.F_zf.y() = kInf;
  CHECK(strideplan::halfspaces(e, h) == Status::ErrorInvalidArgument);
  for (const double bad : {0.0, -1.0, kNaN, -kInf}) {
    e = sptest::skew_envelope();
    e.load_max = bad;
    CHECK(strideplan::halfspaces(e, h) == Status::ErrorInvalidArgument);
    CHECK(h.A.isZero());
    CHECK((h.b.array() == -1.0).all());
  }
  e = sptest::skew_envelope();
  e.valid = false;
  e.load_max = 400.0;
  CHECK(strideplan::halfspaces(e, h) == Status::Ok);  // unreachable: 0 <= -1 in the load row too
  CHECK(h.A.isZero());
  CHECK((h.b.array() == -1.0).all());
}

TEST_CASE("stride rows decide what the planner decides (full R), on and between rows") {
  const Loaded L(sptest::synthetic_spec(3, 50, {1 * 50 + 30}));
  const EnvelopeTable& t = L.table;
  Planner planner(t, Capacity{50, 32});
  PlanResult out(planner.capacity());
  ConstraintRows rows(32);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uh(0.40, 0.50), uv(1.0, 15.0), n01(-1.0, 1.0);
  long checked = 0, inside = 0, margins = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double h = trial % 3 == 0 ? 0.45 : uh(rng);
    const double v = uv(rng);
    const int s = 4 + trial % 20;
    const int k = static_cast<int>(rng() % static_cast<unsigned>(50 - s + 1));
    Forces F(s, 2);
    for (int j = 0; j < s; ++j) {
      Envelope e;
      REQUIRE(t.envelope(h, k + j, v, 0, 0, 0, e) == Status::Ok);
      const double tt = (j + 0.5) / s;
      if (trial % 2 == 0) {  // mostly feasible: a small parabolic push along F_zf
        F.row(j) << e.F_zf.x(), e.F_zf.y() + 1.0 + 60.0 * tt * (1 - tt);
      } else {  // often outside: random pushes around F_zf (contact and cone both cut)
        F.row(j) << e.F_zf.x() + 20.0 * n01(rng), e.F_zf.y() + 5.0 + 20.0 * n01(rng);
      }
    }
    REQUIRE(planner.plan(F, h, v, out, PlanOptions{true}) == Status::Ok);
    REQUIRE(planner.constraints(k, s, h, v, rows) == Status::Ok);
    CHECK(rows.touchdown == k);
    CHECK(rows.n_samples == s);
    for (int j = 0; j < s; ++j) {
      const double* A = rows.A.data() + 2 * kConstraintRows * j;
      const double* b = rows.b.data() + kConstraintRows * j;
      const Vec2 f = F.row(j).transpose();
      bool near = false;
      const bool in = rows_hold(A, b, f, near);
      // The envelope the table gives for this state: the same rows to rounding.
      Envelope e;
      REQUIRE(t.envelope(h, k + j, v, 0, 0, 0, e) == Status::Ok);
      Halfspaces hs;
      REQUIRE(strideplan::halfspaces(e, hs) == Status::Ok);
      for (int r = 0; r < kConstraintRows; ++r) {
        CHECK(A[2 * r] == doctest::Approx(hs.A(r, 0)).epsilon(1e-12));
        CHECK(A[2 * r + 1] == doctest::Approx(hs.A(r, 1)).epsilon(1e-12));
        if (std::isinf(hs.b(r))) {
          CHECK(b[r] == hs.b(r));  // the load row without a limit: +inf in both
        } else {
          CHECK(b[r] == doctest::Approx(hs.b(r)).epsilon(1e-9));
        }
      }
      if (near) continue;
      ++checked;
      inside += in ? 1 : 0;
      CHECK(in == (out.capability.at(k + j, j) == Capability::Feasible));
    }
    if (out.feasible) {
      REQUIRE(planner.constraints(out.touchdown, s, h, v, rows) == Status::Ok);
      for (int j = 0; j < s; ++j) {
        int arg = -1;
        const double m = min_scaled(rows.A.data() + 2 * kConstraintRows * j,
                                    rows.b.data() + kConstraintRows * j, F.row(j).transpose(), arg);
        CHECK(m == doctest::Approx(out.margins[j]).epsilon(1e-9));
        CHECK(strideplan::constraint_of(static_cast<ConstraintRow>(arg)) ==
              out.binding[static_cast<std::size_t>(j)]);
        ++margins;
      }
    }
  }
  CHECK(checked > 2000);
  CHECK(inside > 500);
  CHECK(inside < checked - 500);
  CHECK(margins > 500);
}

// Rows of `planner` at touchdown k against its full R for F (one plan), entry by entry; with
// `envelope_too` also against Envelope::contains of the table's envelope with the load limit.
struct Agreement {
  long checked = 0, inside = 0, disagree = 0, load_only = 0;
};
void agree(const Planner& planner, const Forces& F, int k, double h, double v,
           const PlanResult& out, const ConstraintRows& rows, bool envelope_too, Agreement& a) {
  const int s = static_cast<int>(F.rows());
  const int load = static_cast<int>(ConstraintRow::Load);
  for (int j = 0; j < s; ++j) {
    const double* A = rows.A.data() + 2 * kConstraintRows * j;
    const double* b = rows.b.data() + kConstraintRows * j;
    const Vec2 f = F.row(j).transpose();
    bool near = false;
    const bool in = rows_hold(A, b, f, near);
    if (near) continue;
    ++a.checked;
    a.inside += in ? 1 : 0;
    a.load_only += only_row_fails(A, b, f, load) ? 1 : 0;
    const bool feasible = out.capability.at(k + j, j) == Capability::Feasible;
    a.disagree += in != feasible ? 1 : 0;
    if (envelope_too) {
      Envelope e;
      REQUIRE(planner.table().envelope(h, k + j, v, 0, 0, 0, e) == Status::Ok);
      e.load_max = planner.load_limit();
      a.disagree += in != (e.valid && e.contains(f)) ? 1 : 0;
    }
  }
}

TEST_CASE("with a load limit (and a supply), meeting every row is plan() finding it feasible") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec_v2(3, 50, {1 * 50 + 30}));
  const double load = 40.0;  // inside the pushes below: the load row cuts many of them
  Planner loaded(t, Capacity{50, 32});
  REQUIRE(loaded.set_load_limit(load) == Status::Ok);
  Planner supplied(t, Capacity{50, 32});
  REQUIRE(supplied.set_load_limit(load) == Status::Ok);
  REQUIRE(supplied.set_supply(thesis_supply(48.0)) == Status::Ok);
  PlanResult out(loaded.capacity());
  ConstraintRows rows(32);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> uh(0.40, 0.50), uv(1.0, 15.0), n01(-1.0, 1.0);
  Agreement with_load, with_supply;
  for (int trial = 0; trial < 400; ++trial) {
    const double h = trial % 3 == 0 ? 0.45 : uh(rng);
    const double v = uv(rng);
    const int s = 4 + trial % 20;
    const int k = static_cast<int>(rng() % static_cast<unsigned>(50 - s + 1));
    Forces F(s, 2);
    for (int j = 0; j < s; ++j) {
      Envelope e;
      REQUIRE(t.envelope(h, k + j, v, 0, 0, 0, e) == Status::Ok);
      const double tt = (j + 0.5) / s;
      if (trial % 2 == 0) {  // a parabolic push along F_zf, over the load limit at its peak
        F.row(j) << e.F_zf.x(), e.F_zf.y() + 1.0 + 100.0 * tt * (1 - tt);
      } else {  // random pushes around F_zf
        F.row(j) << e.F_zf.x() + 30.0 * n01(rng), e.F_zf.y() + 30.0 + 30.0 * n01(rng);
      }
    }
    for (Planner* p : {&loaded, &supplied}) {
      REQUIRE(p->plan(F, h, v, out, PlanOptions{true}) == Status::Ok);
      REQUIRE(p->constraints(k, s, h, v, rows) == Status::Ok);
      for (int j = 0; j < s; ++j) {  // the load row: u . d <= load, u along the leg at x_{k+j}
        const int r = kConstraintRows * j + static_cast<int>(ConstraintRow::Load);
        const Vec2 u = strideplan::leg_axis(t.x(k + j), h);
        CHECK(((rows.A(r, 0) == u.x() && rows.A(r, 1) == u.y() && std::isfinite(rows.b(r))) ||
               rows.b(r) == -1.0));
      }
      agree(*p, F, k, h, v, out, rows, p == &loaded, p == &loaded ? with_load : with_supply);
    }
  }
  for (const Agreement* a : {&with_load, &with_supply}) {
    CHECK(a->checked > 4000);
    CHECK(a->disagree == 0);
    CHECK(a->inside > 500);
    CHECK(a->load_only > 300);  // forces only the load row refuses
  }
}

TEST_CASE("rows with kept settings are the rows written while they were in use") {
  const EnvelopeTable t = sptest::loaded(sptest::synthetic_spec_v2(3, 50, {1 * 50 + 30}));
  Planner planner(t, Capacity{50, 32});
  REQUIRE(planner.set_load_limit(300.0) == Status::Ok);
  const strideplan::PlannerSettings kept = planner.settings();
  ConstraintRows then(32), now(32), later(32);
  for (const double h : {0.45, 0.437}) {
    REQUIRE(planner.constraints(10, 20, h, 6.0, then) == Status::Ok);
    REQUIRE(planner.set_limits({5.0, 30.0}) == Status::Ok);
    REQUIRE(planner.set_load_limit(50.0) == Status::Ok);
    REQUIRE(planner.set_supply(thesis_supply(48.0)) == Status::Ok);
    REQUIRE(planner.constraints(10, 20, h, 6.0, now) == Status::Ok);
    REQUIRE(planner.constraints(10, 20, h, 6.0, kept, later) == Status::Ok);
    CHECK(later.A == then.A);
    CHECK(later.b == then.b);
    CHECK(now.b != then.b);
    CHECK(planner.load_limit() == 50.0);  // the settings in use stay as set
    CHECK(planner.has_supply());
    CHECK(kept.load_limit() == 300.0);
    CHECK_FALSE(kept.has_supply());
    planner.reset_limits();
    REQUIRE(planner.set_load_limit(300.0) == Status::Ok);
    planner.clear_supply();
  }
  // Settings with a supply on a table without joint rates: refused, not read out of bounds.
  const EnvelopeTable v1 = sptest::loaded(sptest::synthetic_spec(3, 50));
  const Planner plain(v1, Capacity{50, 32});
  REQUIRE(planner.set_supply(thesis_supply(48.0)) == Status::Ok);
  CHECK(plain.constraints(0, 5, 0.45, 3.0, planner.settings(), now) ==
        Status::ErrorTableNoJointRates);
  CHECK(now.n_samples == 0);
}

TEST_CASE("a moved-from planner's constraints() return ErrorNoTable, and never crash") {
  const Loaded L(sptest::synthetic_spec(3, 50));
  Planner source(L.table, Capacity{50, 32});
  const strideplan::PlannerSettings kept = source.settings();
  ConstraintRows rows(32), want(32);
  REQUIRE(source.constraints(3, 10, 0.45, 3.0, want) == Status::Ok);
  const Planner moved = std::move(source);
  REQUIRE(moved.constraints(3, 10, 0.45, 3.0, rows) == Status::Ok);
  CHECK(rows.A == want.A);
  CHECK(rows.b == want.b);
  const Planner& empty = source;  // NOLINT(bugprone-use-after-move): what this test is about
  CHECK(empty.constraints(3, 10, 0.45, 3.0, rows) == Status::ErrorNoTable);
  CHECK(empty.constraints(3, 10, 0.45, 3.0, kept, rows) == Status::ErrorNoTable);
  CHECK(rows.n_samples == 0);
  Planner assigned(L.table, Capacity{50, 32});
  assigned = std::move(source);  // a planner moved from twice: still only statuses
  CHECK(assigned.constraints(3, 10, 0.45, 3.0, rows) == Status::ErrorNoTable);
}

TEST_CASE("unreachable cells meet no row, on and between rows") {
  const Loaded L(sptest::synthetic_spec(3, 50, {1 * 50 + 30}));
  Planner planner(L.table, Capacity{50, 32});
  ConstraintRows rows(32);
  for (const double h : {0.45, 0.43, 0.47}) {
    REQUIRE(planner.constraints(28, 5, h, 3.0, rows) == Status::Ok);
    const int j = 2;  // position 30
    CHECK(rows.A.middleRows(kConstraintRows * j, kConstraintRows).isZero());
    CHECK((rows.b.segment(kConstraintRows * j, kConstraintRows).array() == -1.0).all());
    CHECK_FALSE(rows.A.middleRows(kConstraintRows * 1, kConstraintRows).isZero());
  }
}

TEST_CASE("every bad argument returns its status and clears the rows") {
  const Loaded L(sptest::synthetic_spec(3, 50));
  const EnvelopeTable& t = L.table;
  Planner planner(t, Capacity{50, 32});
  ConstraintRows rows(32);
  ConstraintRows small(4);
  EnvelopeTable empty;
  Planner no_table(empty, Capacity{50, 32});
  Planner bad_limits(t, Capacity{50, 32}, strideplan::TorqueLimits{0.0, 1.0});
  struct Case {
    const char* name;
    Status expected;
    Status got;
  };
  REQUIRE(planner.constraints(0, 5, 0.45, 3.0, rows) == Status::Ok);
  const Case cases[] = {
      {"no table", Status::ErrorNoTable, no_table.constraints(0, 5, 0.45, 3.0, rows)},
      {"zero samples", Status::ErrorEmptyProfile, planner.constraints(0, 0, 0.45, 3.0, rows)},
      {"negative samples", Status::ErrorEmptyProfile, planner.constraints(0, -3, 0.45, 3.0, rows)},
      {"k < 0", Status::ErrorTouchdownOutOfRange, planner.constraints(-1, 5, 0.45, 3.0, rows)},
      {"k + s > p", Status::ErrorTouchdownOutOfRange, planner.constraints(46, 5, 0.45, 3.0, rows)},
      {"s > p", Status::ErrorTouchdownOutOfRange, planner.constraints(0, 51, 0.45, 3.0, rows)},
      {"rows too small", Status::ErrorRowsCapacity, planner.constraints(0, 5, 0.45, 3.0, small)},
      {"default rows", Status::ErrorRowsCapacity,
       [&] {
         ConstraintRows none;
         return planner.constraints(0, 1, 0.45, 3.0, none);
       }()},
      {"height above", Status::ErrorHeightOutOfRange, planner.constraints(0, 5, 0.7, 3.0, rows)},
      {"height NaN", Status::ErrorHeightOutOfRange, planner.constraints(0, 5, kNaN, 3.0, rows)},
      {"velocity high", Status::ErrorVelocityOutOfRange,
       planner.constraints(0, 5, 0.45, 20.0, rows)},
      {"velocity < 0", Status::ErrorVelocityOutOfRange,
       planner.constraints(0, 5, 0.45, -1.0, rows)},
      {"velocity inf", Status::ErrorVelocityOutOfRange,
       planner.constraints(0, 5, 0.45, kInf, rows)},
      {"velocity NaN", Status::ErrorVelocityOutOfRange,
       planner.constraints(0, 5, 0.45, kNaN, rows)},
      {"limits", Status::ErrorInvalidArgument, bad_limits.constraints(0, 5, 0.45, 3.0, rows)},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    CHECK(c.got == c.expected);
    CHECK(std::string(strideplan::to_string(c.got)) != "unknown status");
  }
  CHECK(rows.n_samples == 0);
  CHECK(rows.touchdown == -1);
  CHECK(planner.constraints(45, 5, 0.45, 3.0, rows) == Status::Ok);  // the last touchdown
}

TEST_CASE("constraints() allocates nothing on any path") {
  {
    const long a0 = g_allocs.load();
    int* volatile p = new int(3);      // volatile: no allocation elision (Clang elides new/delete)
    CHECK(g_allocs.load() - a0 == 1);  // the counter sees allocations: a zero below means something
    delete p;
  }
  const Loaded L(sptest::synthetic_spec(3, 50, {2 * 50 + 49}));
  Planner planner(L.table, Capacity{50, 32});
  ConstraintRows rows(32);
  ConstraintRows small(2);
  const Envelope e = sptest::skew_envelope();
  Halfspaces h;
  REQUIRE(planner.constraints(10, 20, 0.45, 3.0, rows) == Status::Ok);
  const long before = g_allocs.load();
  Eigen::internal::set_is_malloc_allowed(false);
  int ok = 0;
  for (int n = 0; n < 1000; ++n) {
    ok += planner.constraints(10, 20, 0.45, 3.0, rows) == Status::Ok ? 1 : 0;
    ok += planner.constraints(10, 20, 0.4499, 3.0, rows) == Status::Ok ? 1 : 0;  // blended
    ok += planner.constraints(30, 20, 0.47, 3.0, rows) == Status::Ok ? 1 : 0;    // with a hole
    ok += planner.constraints(-1, 20, 0.45, 3.0, rows) == Status::Ok ? 1 : 0;
    ok += planner.constraints(0, 20, 0.45, 3.0, small) == Status::Ok ? 1 : 0;
    ok += planner.constraints(0, 20, 0.9, 3.0, rows) == Status::Ok ? 1 : 0;
    ok += planner.constraints(0, 20, 0.45, kNaN, rows) == Status::Ok ? 1 : 0;
    ok += strideplan::halfspaces(e, h) == Status::Ok ? 1 : 0;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(g_allocs.load() == before);
  CHECK(ok == 4000);
}
