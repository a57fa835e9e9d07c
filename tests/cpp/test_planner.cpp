// Cross-validates Planner::plan (thesis 5.2.3-5.2.4) against a brute-force reference written here
// from tables/README.md and docs/design.md (raw coefficients of the test writer, no core code):
// capability matrix R, touchdown (largest summed effort, ties to the smallest k), torques, effort,
// margins; plus the documented order of input checks, torque-limit overrides, strided input,
// planners on many threads sharing one const table, moved-from planners and plans with kept
// settings.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <strideplan/strideplan.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "fixtures.hpp"
#include "table_writer.hpp"

using strideplan::Capability;
using strideplan::Capacity;
using strideplan::Constraint;
using strideplan::EnvelopeTable;
using strideplan::Forces;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;

namespace {

struct RefCell {
  bool valid;
  double Ti[4], za[2], zf[2];
};

// Reference SDFE of cell i at height h and speed v on the stride primitive.
RefCell ref_cell(const sptest::TableSpec& s, double h, int i, double v) {
  const int H = static_cast<int>(s.heights.size()), P = s.positions;
  int r0 = 0, r1 = 0;
  double w = 0.0;
  bool on_row = false;
  for (int r = 0; r < H; ++r) {
    if (std::abs(h - s.heights[static_cast<std::size_t>(r)]) <= 1e-9) {
      r0 = r1 = r;
      on_row = true;
    }
  }
  if (!on_row) {
    for (int r = 0; r + 1 < H; ++r) {
      if (h > s.heights[static_cast<std::size_t>(r)] &&
          h < s.heights[static_cast<std::size_t>(r + 1)]) {
        r0 = r;
        r1 = r + 1;
        w = (h - s.heights[static_cast<std::size_t>(r)]) /
            (s.heights[static_cast<std::size_t>(r + 1)] - s.heights[static_cast<std::size_t>(r)]);
      }
    }
  }
  const double* a = &s.coeffs[static_cast<std::size_t>((r0 * P + i) * 32)];
  const double* b = &s.coeffs[static_cast<std::size_t>((r1 * P + i) * 32)];
  auto c = [&](int k) { return (1 - w) * a[k] + w * b[k]; };
  RefCell out{};
  out.valid = s.valid[static_cast<std::size_t>(r0 * P + i)] &&
              s.valid[static_cast<std::size_t>(r1 * P + i)];
  for (int k = 0; k < 4; ++k) out.Ti[k] = c(k);
  for (int k = 0; k < 2; ++k) {
    out.za[k] = c(4 + k) + c(6 + k) * v * v;
    out.zf[k] = c(8 + k) + c(10 + k) * v * v;
  }
  return out;
}

struct RefPlan {
  std::vector<int> R;  // P x s, 0/1
  int touchdown = -1;
  std::vector<double> ts, tk;
  double effort = 0.0;
  std::vector<double> slack;  // per entry: distance of the decision to a boundary (scaled)
};

RefPlan ref_plan(const sptest::TableSpec& s, const Forces& F, double h, double v, double tsm,
                 double tkm) {
  const int P = s.positions, S = static_cast<int>(F.rows());
  RefPlan rp;
  rp.R.assign(static_cast<std::size_t>(P * S), 0);
  rp.slack.assign(static_cast<std::size_t>(P * S), 1.0);
  std::vector<std::vector<double>> TS(static_cast<std::size_t>(P)), TK(static_cast<std::size_t>(P));
  for (int i = 0; i < P; ++i) {
    const RefCell c = ref_cell(s, h, i, v);
    for (int j = 0; j < S; ++j) {
      const double fx = F(j, 0) - c.za[0], fy = F(j, 1) - c.za[1];
      const double ts = c.Ti[0] * fx + c.Ti[1] * fy, tk = c.Ti[2] * fx + c.Ti[3] * fy;
      const double dx = F(j, 0) - c.zf[0], dy = F(j, 1) - c.zf[1];
      TS[static_cast<std::size_t>(i)].push_back(ts);
      TK[static_cast<std::size_t>(i)].push_back(tk);
      const bool ok = c.valid && std::abs(ts) <= tsm && std::abs(tk) <= tkm && dy > 0 &&
                      std::abs(dx) <= s.mu * dy;
      rp.R[static_cast<std::size_t>(i * S + j)] = ok ? 1 : 0;
      if (c.valid) {
        const double sl =
            std::min({std::abs(tsm - std::abs(ts)) / tsm, std::abs(tkm - std::abs(tk)) / tkm,
                      std::abs(dy) / 100.0, std::abs(s.mu * dy - std::abs(dx)) / 100.0});
        rp.slack[static_cast<std::size_t>(i * S + j)] = sl;
      }
    }
  }
  double best = -1e300;
  for (int k = 0; k + S <= P; ++k) {
    bool ok = true;
    double e = 0.0;
    for (int j = 0; j < S; ++j) {
      ok = ok && rp.R[static_cast<std::size_t>((k + j) * S + j)] == 1;
      const double ts = TS[static_cast<std::size_t>(k + j)][static_cast<std::size_t>(j)];
      const double tk = TK[static_cast<std::size_t>(k + j)][static_cast<std::size_t>(j)];
      e += (tsm * tsm - ts * ts) / (2 * tsm * tsm) + (tkm * tkm - tk * tk) / (2 * tkm * tkm);
    }
    if (ok && e > best) {
      best = e;
      rp.touchdown = k;
    }
  }
  if (rp.touchdown >= 0) {
    rp.effort = best;
    for (int j = 0; j < S; ++j) {
      rp.ts.push_back(TS[static_cast<std::size_t>(rp.touchdown + j)][static_cast<std::size_t>(j)]);
      rp.tk.push_back(TK[static_cast<std::size_t>(rp.touchdown + j)][static_cast<std::size_t>(j)]);
    }
  }
  return rp;
}

// A profile the leg can likely follow: F_zf along a chosen touchdown plus a parabolic push
// inside the friction cone, random in size (some infeasible).
Forces random_profile(const sptest::TableSpec& s, std::mt19937& rng, int S, double h, double v) {
  std::uniform_int_distribution<int> K(0, s.positions - S);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int k0 = K(rng);
  const double peak = 5.0 + 300.0 * U(rng) * U(rng);
  const double lean = (2 * U(rng) - 1) * 0.8 * s.mu;
  Forces F(S, 2);
  for (int j = 0; j < S; ++j) {
    const RefCell c = ref_cell(s, h, k0 + j, v);
    const double t = (j + 0.5) / S;
    const double fy = peak * 4 * t * (1 - t) + 0.5;
    F(j, 0) = c.zf[0] + lean * fy * (1 - t) + (U(rng) - 0.5);
    F(j, 1) = c.zf[1] + fy;
  }
  return F;
}

struct Fixture {
  sptest::TableSpec spec = sptest::synthetic_spec(3, 40, {2 * 40 + 39, 2 * 40 + 38, 17});
  EnvelopeTable table;
  Fixture() {
    const auto b = sptest::write_table(spec);
    REQUIRE(strideplan::load_table_from_memory(b.data(), b.size(), table) == Status::Ok);
  }
};

}  // namespace

TEST_CASE("plan agrees with the brute-force reference (R, touchdown, torques, effort)") {
  Fixture fx;
  Planner planner(fx.table, Capacity{40, 32});
  PlanResult out(planner.capacity());
  PlanResult fast(planner.capacity());
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int feasible = 0, infeasible = 0, not_evaluated = 0;
  for (int n = 0; n < 3000; ++n) {
    const int S = 1 + static_cast<int>(U(rng) * 31.99);
    double h = 0.40 + 0.10 * U(rng);
    if (n % 4 == 0) h = fx.spec.heights[static_cast<std::size_t>(n % 3)];
    const double v = 1.0 + 14.0 * U(rng);
    const Forces F = random_profile(fx.spec, rng, S, h, v);
    const RefPlan ref = ref_plan(fx.spec, F, h, v, fx.spec.ts_max, fx.spec.tk_max);
    REQUIRE(planner.plan(F, h, v, out, PlanOptions{true}) == Status::Ok);
    REQUIRE(planner.plan(F, h, v, fast) == Status::Ok);
    CHECK(out.n_tests >= 40 * S);             // every entry, plus the diagonal search
    CHECK(fast.n_tests <= (40 - S + 1) * S);  // at most every entry of the band
    bool near_boundary = false;
    std::int64_t evaluated = 0;
    for (int i = 0; i < 40; ++i) {
      for (int j = 0; j < S; ++j) {
        const auto k = static_cast<std::size_t>(i * S + j);
        const Capability full = out.capability.at(i, j);
        const Capability quick = fast.capability.at(i, j);
        if (quick != Capability::NotEvaluated) {
          ++evaluated;
          CHECK(quick == full);
        } else {
          ++not_evaluated;
        }
        if (ref.slack[k] < 1e-9) {
          near_boundary = true;
          continue;
        }
        CHECK(static_cast<int>(full) == ref.R[k]);
      }
    }
    CHECK(evaluated == fast.n_tests);  // n_tests counts the entries the search decided
    if (near_boundary) continue;
    CHECK(out.touchdown == ref.touchdown);
    CHECK(fast.touchdown == ref.touchdown);
    CHECK(out.feasible == (ref.touchdown >= 0));
    if (ref.touchdown < 0) {
      ++infeasible;
      continue;
    }
    ++feasible;
    CHECK(out.touchdown_x == doctest::Approx(fx.spec.x0 + ref.touchdown * fx.spec.dx));
    CHECK(out.effort == doctest::Approx(ref.effort).epsilon(1e-12));
    CHECK(fast.effort == out.effort);
    for (int j = 0; j < S; ++j) {
      const auto u = static_cast<std::size_t>(j);
      CHECK(std::abs(out.torques(j, 0) - ref.ts[u]) <= 1e-9 * (1 + std::abs(ref.ts[u])));
      CHECK(std::abs(out.torques(j, 1) - ref.tk[u]) <= 1e-9 * (1 + std::abs(ref.tk[u])));
      CHECK(out.margins[j] >= 0.0);
    }
  }
  MESSAGE("feasible " << feasible << ", infeasible " << infeasible);
  CHECK(feasible > 500);
  CHECK(infeasible > 300);
  CHECK(not_evaluated > 0);
}

TEST_CASE("margins and binding constraints equal Envelope::margin of the chosen cells") {
  Fixture fx;
  Planner planner(fx.table, Capacity{40, 32});
  PlanResult out(planner.capacity());
  std::mt19937 rng(99);
  int checked = 0;
  for (int n = 0; n < 300; ++n) {
    const double h = 0.41 + 0.0003 * n, v = 2.0 + 0.04 * n;
    const Forces F = random_profile(fx.spec, rng, 12, h, v);
    REQUIRE(planner.plan(F, h, v, out) == Status::Ok);
    if (!out.feasible) continue;
    for (int j = 0; j < 12; ++j) {
      strideplan::Envelope e;
      REQUIRE(fx.table.envelope(h, out.touchdown + j, v, 0, 0, 0, e) == Status::Ok);
      Constraint b = Constraint::Unreachable;
      const double m = e.margin(F.row(j).transpose(), &b);
      CHECK(out.margins[j] == doctest::Approx(m).epsilon(1e-9).scale(1.0));
      if (std::abs(m) > 1e-6) CHECK(out.binding[static_cast<std::size_t>(j)] == b);
      CHECK((e.torques(F.row(j).transpose()) - out.torques.row(j).transpose()).norm() < 1e-9);
      ++checked;
    }
  }
  CHECK(checked > 100);
}

TEST_CASE("ties in effort go to the smallest touchdown") {
  sptest::TableSpec s = sptest::synthetic_spec(2, 12);
  for (int r = 0; r < 2; ++r) {  // every position of a row identical: every diagonal ties
    for (int i = 1; i < 12; ++i) {
      for (int k = 0; k < 32; ++k) {
        s.coeffs[static_cast<std::size_t>((r * 12 + i) * 32 + k)] =
            s.coeffs[static_cast<std::size_t>((r * 12) * 32 + k)];
      }
    }
  }
  s.valid[3] = 0;  // touchdowns 0..3 need position 3 for some sample
  for (int k = 0; k < 32; ++k) s.coeffs[static_cast<std::size_t>(3 * 32 + k)] = 0.0;
  const auto b = sptest::write_table(s);
  EnvelopeTable t;
  REQUIRE(strideplan::load_table_from_memory(b.data(), b.size(), t) == Status::Ok);
  Planner planner(t, Capacity{12, 8});
  PlanResult out(planner.capacity());
  const RefCell c = ref_cell(s, 0.40, 0, 3.0);
  Forces F(4, 2);
  for (int j = 0; j < 4; ++j) F.row(j) << c.zf[0], c.zf[1] + 10.0;
  for (const bool full : {false, true}) {
    REQUIRE(planner.plan(F, 0.40, 3.0, out, PlanOptions{full}) == Status::Ok);
    CHECK(out.feasible);
    CHECK(out.touchdown == 4);
    CHECK(out.capability.at(3, 0) == Capability::Infeasible);  // the hole
  }
}

TEST_CASE("input checks return their own status, in the documented order") {
  Fixture fx;
  Planner planner(fx.table, Capacity{40, 16});
  PlanResult out(planner.capacity());
  Forces F = Forces::Constant(8, 2, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  REQUIRE(planner.plan(F, 0.45, 3.0, out) == Status::Ok);

  EnvelopeTable empty;
  Planner no_table(empty, Capacity{40, 16});
  CHECK(no_table.plan(F, nan, nan, out) == Status::ErrorNoTable);
  PlanResult small(Capacity{40, 15});
  CHECK(planner.plan(Forces(0, 2), nan, nan, small) == Status::ErrorResultCapacity);
  PlanResult small_p(Capacity{39, 16});
  CHECK(planner.plan(F, 0.45, 3.0, small_p) == Status::ErrorResultCapacity);
  CHECK(planner.plan(Forces(0, 2), nan, nan, out) == Status::ErrorEmptyProfile);
  CHECK(planner.plan(Forces::Constant(17, 2, nan), nan, nan, out) == Status::ErrorCapacity);
  Planner few_positions(fx.table, Capacity{39, 16});
  PlanResult out39(few_positions.capacity());
  CHECK(few_positions.plan(F, 0.45, 3.0, out39) == Status::ErrorCapacity);
  Planner wide(fx.table, Capacity{40, 64});
  PlanResult wide_out(wide.capacity());
  CHECK(wide.plan(Forces::Constant(41, 2, nan), nan, nan, wide_out) == Status::ErrorTooManySamples);
  CHECK(wide.plan(Forces::Constant(40, 2, 1.0), 0.45, 3.0, wide_out) == Status::Ok);
  for (const double h : {nan, inf, -inf, 0.39, 0.40 - 2e-9, 0.50 + 2e-9, 1.0}) {
    CHECK(planner.plan(Forces::Constant(8, 2, nan), h, nan, out) == Status::ErrorHeightOutOfRange);
  }
  for (const double v : {nan, inf, 0.0, -3.0, 0.999, 15.001}) {
    CHECK(planner.plan(Forces::Constant(8, 2, nan), 0.45, v, out) ==
          Status::ErrorVelocityOutOfRange);
  }
  CHECK(planner.plan(F, 0.45, 1.0, out) == Status::Ok);  // v_min and v_max are inside
  CHECK(planner.plan(F, 0.45, 15.0, out) == Status::Ok);
  for (const double bad : {nan, inf, -inf}) {
    for (int k = 0; k < 16; ++k) {
      Forces G = F;
      G(k / 2, k % 2) = bad;
      CHECK(planner.plan(G, 0.45, 3.0, out) == Status::ErrorNonFiniteForce);
      CHECK_FALSE(out.feasible);
      CHECK(out.touchdown == -1);
    }
  }
  CHECK(planner.plan(nullptr, 3, 0.45, 3.0, out) == Status::ErrorInvalidArgument);
}

TEST_CASE("torque limits: override, set_limits, invalid limits") {
  Fixture fx;
  Planner full(fx.table, Capacity{40, 16});
  Planner weak(fx.table, Capacity{40, 16}, strideplan::TorqueLimits{5.0, 30.0});
  PlanResult a(full.capacity()), b(weak.capacity());
  std::mt19937 rng(5);
  int fewer = 0;
  for (int n = 0; n < 200; ++n) {
    const Forces F = random_profile(fx.spec, rng, 10, 0.45, 4.0);
    REQUIRE(full.plan(F, 0.45, 4.0, a, PlanOptions{true}) == Status::Ok);
    REQUIRE(weak.plan(F, 0.45, 4.0, b, PlanOptions{true}) == Status::Ok);
    const RefPlan ref = ref_plan(fx.spec, F, 0.45, 4.0, 5.0, 30.0);
    CHECK(b.touchdown == ref.touchdown);
    if (b.feasible) {
      CHECK(a.feasible);
      for (int j = 0; j < 10; ++j) CHECK(std::abs(b.torques(j, 0)) <= 5.0);
    }
    if (a.feasible && !b.feasible) ++fewer;
  }
  CHECK(fewer > 0);
  CHECK(weak.set_limits({std::nan(""), 3.0}) == Status::ErrorInvalidArgument);
  CHECK(weak.set_limits({1.0, 0.0}) == Status::ErrorInvalidArgument);
  // Finite, positive, but outside the physical range: 1e200 squared is inf and a denormal's
  // inverse square is inf, so the effort would be 0 * inf.
  CHECK(weak.set_limits({1e200, 1e200}) == Status::ErrorInvalidArgument);
  CHECK(weak.set_limits({5e-324, 30.0}) == Status::ErrorInvalidArgument);
  CHECK(weak.limits().ts_max == 5.0);
  CHECK(weak.set_limits({6.0, 31.0}) == Status::Ok);
  CHECK(weak.limits().tk_max == 31.0);
  weak.reset_limits();
  CHECK(weak.limits().ts_max == fx.spec.ts_max);
  Planner broken(fx.table, Capacity{40, 16}, strideplan::TorqueLimits{-1.0, 30.0});
  CHECK(broken.plan(Forces::Constant(4, 2, 1.0), 0.45, 3.0, a) == Status::ErrorInvalidArgument);
  CHECK(broken.set_limits({1.0, 2.0}) == Status::Ok);
  CHECK(broken.plan(Forces::Constant(4, 2, 1.0), 0.45, 3.0, a) == Status::Ok);
  Planner huge(fx.table, Capacity{40, 16}, strideplan::TorqueLimits{1e200, 1e200});
  CHECK(huge.plan(Forces::Constant(4, 2, 1e160), 0.45, 3.0, a) == Status::ErrorInvalidArgument);
  // At the top of the range, demands as large as the limits allow give a finite effort.
  Planner top(fx.table, Capacity{40, 16},
              strideplan::TorqueLimits{strideplan::kMaxTorqueLimit, strideplan::kMaxTorqueLimit});
  Forces big = random_profile(fx.spec, rng, 4, 0.45, 3.0);
  big.col(1).array() += 1e5;  // inside the friction cone and the torque box, far past the leg
  REQUIRE(top.plan(big, 0.45, 3.0, a) == Status::Ok);
  CHECK(a.feasible);
  CHECK(std::isfinite(a.effort));
}

TEST_CASE("strided Ref input and the pointer overload give the same plan") {
  Fixture fx;
  Planner planner(fx.table, Capacity{40, 16});
  PlanResult a(planner.capacity()), b(planner.capacity()), c(planner.capacity());
  std::mt19937 rng(3);
  const Forces F = random_profile(fx.spec, rng, 9, 0.44, 5.0);
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> wide(9, 3);
  wide.leftCols<2>() = F;
  wide.col(2).setConstant(std::nan(""));
  REQUIRE(planner.plan(F, 0.44, 5.0, a) == Status::Ok);
  REQUIRE(planner.plan(wide.leftCols<2>(), 0.44, 5.0, b) == Status::Ok);
  REQUIRE(planner.plan(F.data(), 9, 0.44, 5.0, c) == Status::Ok);
  CHECK(a.touchdown == b.touchdown);
  CHECK(a.touchdown == c.touchdown);
  CHECK(a.torques == b.torques);
  CHECK(a.torques == c.torques);
}

TEST_CASE("a capacity without positions takes the table's, and plans as the explicit one") {
  Fixture fx;
  Planner given(fx.table, Capacity{fx.table.n_positions(), 16});
  Planner defaulted(fx.table, Capacity{0, 16});
  REQUIRE(fx.table.n_positions() == 40);
  CHECK(defaulted.capacity().positions == 40);
  CHECK(defaulted.capacity().samples == 16);
  PlanResult a(given.capacity()), b(defaulted.capacity());
  std::mt19937 rng(5);
  const Forces F = random_profile(fx.spec, rng, 12, 0.44, 5.0);
  REQUIRE(given.plan(F, 0.44, 5.0, a) == Status::Ok);
  REQUIRE(defaulted.plan(F, 0.44, 5.0, b) == Status::Ok);
  CHECK(a.feasible == b.feasible);
  CHECK(a.touchdown == b.touchdown);
  CHECK(a.torques == b.torques);
  CHECK(a.n_tests == b.n_tests);
  // A Capacity built field by field leaves positions at its default, 0.
  Capacity only_samples;
  only_samples.samples = 16;
  CHECK(Planner(fx.table, only_samples).capacity().positions == 40);
}

TEST_CASE("one const table shared by planners on many threads") {
  Fixture fx;
  std::mt19937 rng(11);
  std::vector<Forces> profiles;
  for (int n = 0; n < 64; ++n) profiles.push_back(random_profile(fx.spec, rng, 16, 0.47, 6.0));
  std::vector<int> serial;
  {
    Planner p(fx.table, Capacity{40, 16});
    PlanResult out(p.capacity());
    for (const Forces& F : profiles) {
      REQUIRE(p.plan(F, 0.47, 6.0, out) == Status::Ok);
      serial.push_back(out.touchdown);
    }
  }
  std::vector<std::vector<int>> got(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      Planner p(fx.table, Capacity{40, 16});
      PlanResult out(p.capacity());
      for (int rep = 0; rep < 20; ++rep) {
        got[t].clear();
        for (const Forces& F : profiles) {
          if (p.plan(F, 0.47, 6.0, out) != Status::Ok) return;
          got[t].push_back(out.touchdown);
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (const auto& g : got) CHECK(g == serial);
}

TEST_CASE("a moved-from planner returns ErrorNoTable from every call, and never crashes") {
  Fixture fx;
  std::mt19937 rng(3);
  const Forces F = random_profile(fx.spec, rng, 12, 0.44, 5.0);
  Planner original(fx.table, Capacity{40, 16});
  PlanResult a(original.capacity()), b(original.capacity());
  REQUIRE(original.plan(F, 0.44, 5.0, a, PlanOptions{true}) == Status::Ok);
  const strideplan::PlannerSettings kept = original.settings();
  for (const bool by_assignment : {false, true}) {
    Planner source(fx.table, Capacity{40, 16});
    Planner moved = by_assignment ? Planner(fx.table, Capacity{10, 2}) : std::move(source);
    if (by_assignment) moved = std::move(source);
    // The planner moved to plans as the original.
    REQUIRE(moved.plan(F, 0.44, 5.0, b, PlanOptions{true}) == Status::Ok);
    CHECK(b.touchdown == a.touchdown);
    CHECK(b.torques == a.torques);
    // The one moved from: a Status from every call (under ASan: no read of freed memory).
    const Planner& empty = source;  // NOLINT(bugprone-use-after-move): what this test is about
    CHECK_FALSE(empty.table().loaded());
    CHECK(empty.capacity().samples == 0);
    CHECK(source.plan(F, 0.44, 5.0, b) == Status::ErrorNoTable);
    CHECK_FALSE(b.feasible);
    CHECK(source.plan(F, 0.44, 5.0, b, PlanOptions{true}) == Status::ErrorNoTable);
    CHECK(source.plan(F.data(), 0, 0.44, 5.0, b) == Status::ErrorNoTable);
    CHECK(source.plan(F, 0.44, 5.0, kept, b) == Status::ErrorNoTable);
    // constraints() of a moved-from planner: tests/cpp/test_constraints.cpp.
    CHECK(source.set_supply(strideplan::Supply{}) == Status::ErrorTableNoJointRates);
    CHECK(source.set_load_limit(100.0) == Status::Ok);
    CHECK(source.set_limits({5.0, 30.0}) == Status::Ok);
    source.reset_limits();
    source.clear_supply();
    source.clear_load_limit();
    CHECK(std::string(empty.kernel()).size() > 0);
    // Assigning a planner to it makes it whole again.
    source = Planner(fx.table, Capacity{40, 16});
    REQUIRE(source.plan(F, 0.44, 5.0, b) == Status::Ok);
    CHECK(b.touchdown == a.touchdown);
    Planner copy_of_empty(Planner(Planner(fx.table, Capacity{40, 16})));
    CHECK(copy_of_empty.plan(F, 0.44, 5.0, b) == Status::Ok);
  }
}

TEST_CASE("plan() with kept settings is the plan made while they were in use, bit for bit") {
  const sptest::TableSpec spec = sptest::synthetic_spec_v2(3, 40, {17});
  const EnvelopeTable t = sptest::loaded(spec);
  const strideplan::MotorDrive drive{0.334, 0.334, 0.791, 1.0, 69.5, 0.0};
  const strideplan::MotorDrive knee{0.334, 0.334, 0.791, 5.8, 69.5, 0.0};
  const strideplan::Supply supply{48.0, drive, knee};
  Planner planner(t, Capacity{40, 16});
  PlanResult then(planner.capacity()), later(planner.capacity()), now(planner.capacity());
  std::mt19937 rng(9);
  int differ = 0;
  for (int n = 0; n < 40; ++n) {
    const Forces F = random_profile(spec, rng, 12, 0.44, 9.0);
    // Settings of a plan: a load limit, on odd n a supply too.
    planner.reset_limits();
    planner.clear_supply();
    REQUIRE(planner.set_load_limit(n % 4 == 0 ? 40.0 : 120.0) == Status::Ok);
    if (n % 2 == 1) REQUIRE(planner.set_supply(supply) == Status::Ok);
    REQUIRE(planner.plan(F, 0.44, 9.0, then, PlanOptions{true}) == Status::Ok);
    const strideplan::PlannerSettings kept = planner.settings();
    // Other settings since.
    REQUIRE(planner.set_limits({8.0, 60.0}) == Status::Ok);
    REQUIRE(planner.set_load_limit(25.0) == Status::Ok);
    if (n % 2 == 0) REQUIRE(planner.set_supply(supply) == Status::Ok);
    if (n % 2 == 1) planner.clear_supply();
    REQUIRE(planner.plan(F, 0.44, 9.0, now, PlanOptions{true}) == Status::Ok);
    REQUIRE(planner.plan(F, 0.44, 9.0, kept, later, PlanOptions{true}) == Status::Ok);
    CHECK(later.feasible == then.feasible);
    CHECK(later.touchdown == then.touchdown);
    CHECK(later.effort == then.effort);
    CHECK(later.n_tests == then.n_tests);
    for (int i = 0; i < 40; ++i) {
      for (int j = 0; j < 12; ++j) {
        CHECK(later.capability.at(i, j) == then.capability.at(i, j));
        differ += now.capability.at(i, j) != then.capability.at(i, j) ? 1 : 0;
      }
    }
    if (then.feasible) {
      CHECK(later.torques.topRows(12) == then.torques.topRows(12));
      CHECK(later.margins.head(12) == then.margins.head(12));
    }
    CHECK(planner.load_limit() == 25.0);  // the settings in use are not touched
    CHECK(planner.limits().ts_max == 8.0);
  }
  CHECK(differ > 100);  // the settings since do change the plans
  // Kept settings with a supply on a planner over a table without joint rates: refused.
  Fixture fx;
  Planner plain(fx.table, Capacity{40, 16});
  REQUIRE(planner.set_supply(supply) == Status::Ok);
  const Forces F = random_profile(spec, rng, 12, 0.44, 9.0);
  CHECK(plain.plan(F, 0.44, 9.0, planner.settings(), now) == Status::ErrorTableNoJointRates);
  CHECK_FALSE(now.feasible);
}
