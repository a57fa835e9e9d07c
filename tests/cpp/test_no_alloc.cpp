// Proves plan() (and the envelope hot path) never touches the heap: every global
// operator new/delete form is replaced by a counting one, EIGEN_RUNTIME_NO_MALLOC makes Eigen
// assert on any allocation in this TU, and 1000 calls per path (feasible, infeasible, every error
// status; full capability on and off; on and between height rows) must allocate nothing.
#define EIGEN_RUNTIME_NO_MALLOC
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <new>
#include <strideplan/strideplan.hpp>

#include "alloc_counter.hpp"
#include "table_writer.hpp"

using strideplan::Capacity;
using strideplan::EnvelopeTable;
using strideplan::Forces;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;

namespace {

struct Counted {
  long allocs, frees;
};
template <class F>
Counted count_1000(F&& f) {
  const long a0 = g_allocs.load(), f0 = g_frees.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 1000; ++k) f();
  Eigen::internal::set_is_malloc_allowed(true);
  return {g_allocs.load() - a0, g_frees.load() - f0};
}

}  // namespace

TEST_CASE("the counter sees allocations (so a zero below means something)") {
  const long a0 = g_allocs.load();
  // volatile: the pointers escape, so the compiler may not elide the allocations (Clang does)
  int* volatile p = new int(3);
  double* volatile q = new (std::align_val_t{64}) double[5];
  CHECK(g_allocs.load() - a0 == 2);
  delete p;
  ::operator delete[](q, std::align_val_t{64});
}

TEST_CASE("plan() allocates nothing on any path") {
  const auto bytes = sptest::write_table(sptest::synthetic_spec(3, 50, {2 * 50 + 49}));
  EnvelopeTable table;
  REQUIRE(strideplan::load_table_from_memory(bytes.data(), bytes.size(), table) == Status::Ok);
  Planner planner(table, Capacity{50, 32});
  PlanResult out(planner.capacity());
  const int s = 20;
  // A feasible profile: F_zf along touchdown 10 plus a small parabolic push (at h = 0.45).
  Forces feasible(s, 2), infeasible(s, 2), nan_force(s, 2);
  for (int j = 0; j < s; ++j) {
    strideplan::Envelope e;
    REQUIRE(table.envelope(0.45, 10 + j, 3.0, 0, 0, 0, e) == Status::Ok);
    const double t = (j + 0.5) / s;
    feasible.row(j) << e.F_zf.x(), e.F_zf.y() + 40.0 * t * (1 - t) + 1.0;
    infeasible.row(j) << 5000.0, 9000.0;
  }
  nan_force = feasible;
  nan_force(s - 1, 1) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE(planner.plan(feasible, 0.45, 3.0, out) == Status::Ok);
  REQUIRE(out.feasible);
  REQUIRE(planner.plan(infeasible, 0.45, 3.0, out) == Status::Ok);
  REQUIRE_FALSE(out.feasible);

  EnvelopeTable empty;
  Planner no_table(empty, Capacity{50, 32});
  Planner few(table, Capacity{49, 32});
  PlanResult few_out(few.capacity());
  Planner bad_limits(table, Capacity{50, 32}, strideplan::TorqueLimits{0.0, 1.0});
  PlanResult small(Capacity{50, 8});
  Planner wide(table, Capacity{50, 64});
  PlanResult wide_out(wide.capacity());
  const Forces too_many = Forces::Constant(51, 2, 1.0);
  const Forces over_capacity = Forces::Constant(33, 2, 1.0);
  const Forces none(0, 2);

  struct Case {
    const char* name;
    Status expected;
    std::function<Status()> call;  // built here, outside the counted loop
  };
  const Case cases[] = {
      {"feasible", Status::Ok, [&] { return planner.plan(feasible, 0.45, 3.0, out); }},
      {"feasible full", Status::Ok,
       [&] { return planner.plan(feasible, 0.45, 3.0, out, PlanOptions{true}); }},
      {"feasible blended", Status::Ok, [&] { return planner.plan(feasible, 0.4499, 3.0, out); }},
      {"infeasible", Status::Ok, [&] { return planner.plan(infeasible, 0.45, 3.0, out); }},
      {"infeasible full", Status::Ok,
       [&] { return planner.plan(infeasible, 0.47, 3.0, out, PlanOptions{true}); }},
      {"no table", Status::ErrorNoTable, [&] { return no_table.plan(feasible, 0.45, 3.0, out); }},
      {"result capacity", Status::ErrorResultCapacity,
       [&] { return planner.plan(feasible, 0.45, 3.0, small); }},
      {"empty", Status::ErrorEmptyProfile, [&] { return planner.plan(none, 0.45, 3.0, out); }},
      {"capacity samples", Status::ErrorCapacity,
       [&] { return planner.plan(over_capacity, 0.45, 3.0, out); }},
      {"capacity positions", Status::ErrorCapacity,
       [&] { return few.plan(feasible, 0.45, 3.0, few_out); }},
      {"too many samples", Status::ErrorTooManySamples,
       [&] { return wide.plan(too_many, 0.45, 3.0, wide_out); }},
      {"height", Status::ErrorHeightOutOfRange,
       [&] { return planner.plan(feasible, 0.7, 3.0, out); }},
      {"velocity", Status::ErrorVelocityOutOfRange,
       [&] { return planner.plan(feasible, 0.45, -1.0, out); }},
      {"non-finite", Status::ErrorNonFiniteForce,
       [&] { return planner.plan(nan_force, 0.45, 3.0, out); }},
      {"limits", Status::ErrorInvalidArgument,
       [&] { return bad_limits.plan(feasible, 0.45, 3.0, out); }},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    REQUIRE(c.call() == c.expected);  // warm-up, and the path is the one named
    bool all_expected = true;
    const Counted n = count_1000([&] { all_expected &= c.call() == c.expected; });
    CHECK(all_expected);
    CHECK(n.allocs == 0);
    CHECK(n.frees == 0);
  }
}

TEST_CASE("envelope lookup, contains, torques, margin allocate nothing") {
  const auto bytes = sptest::write_table(sptest::synthetic_spec(3, 20));
  EnvelopeTable table;
  REQUIRE(strideplan::load_table_from_memory(bytes.data(), bytes.size(), table) == Status::Ok);
  strideplan::Envelope e;
  double sink = 0.0;
  const Counted n = count_1000([&] {
    (void)table.envelope(0.43, 7, 3.0, 0.1, 0.2, 0.3, e);
    const strideplan::Vec2 F(1.0, 20.0);
    strideplan::Constraint b;
    sink += e.margin(F, &b) + e.torques(F).sum() + (e.contains(F) ? 1.0 : 0.0);
  });
  CHECK(n.allocs == 0);
  CHECK(sink != 0.0);
}

TEST_CASE("a table used in place: validation, layout and plan allocate nothing") {
  // The bytes in caller-owned, 8-byte aligned memory (as in flash or a static array), and the
  // planner layout in a caller-owned array: only the Planner's own workspace is allocated, once,
  // at its construction, between the counted phases.
  const auto file = sptest::write_table(sptest::synthetic_spec(3, 50, {2 * 50 + 49}));
  std::vector<std::uint64_t> words((file.size() + 7) / 8);
  std::memcpy(words.data(), file.data(), file.size());
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(words.data());
  std::vector<double> layout(strideplan::planner_layout_doubles(3, 50, 1) + 64);

  strideplan::TableView view, in_place;
  Status viewed = Status::ErrorNoTable;
  Status attached = Status::ErrorNoTable;
  Status checked = Status::ErrorNoTable;
  const auto* layout_bytes = reinterpret_cast<const std::uint8_t*>(layout.data());
  const long a0 = g_allocs.load(), f0 = g_frees.load();
  Eigen::internal::set_is_malloc_allowed(false);
  viewed = strideplan::view_table(bytes, file.size(), view);
  in_place = view;
  attached = strideplan::attach_planner_layout(view, layout.data(), layout.size());
  // The same layout as const bytes, checked against the table and read in place.
  checked =
      strideplan::view_planner_layout(in_place, layout_bytes, 8U * view.planner_layout_size());
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(g_allocs.load() - a0 == 0);
  CHECK(g_frees.load() - f0 == 0);
  REQUIRE(viewed == Status::Ok);
  REQUIRE(attached == Status::Ok);
  REQUIRE(checked == Status::Ok);
  const auto* at = reinterpret_cast<const std::uint8_t*>(view.coeffs());
  CHECK((at > bytes && at < bytes + file.size()));  // read in place, not copied
  CHECK(layout.size() >= view.planner_layout_size());

  // A failed validation allocates nothing either (its Status is built, never a message).
  auto bad = words;
  reinterpret_cast<std::uint8_t*>(bad.data())[300] ^= 1U;
  strideplan::TableView bad_view;
  const Counted nb = count_1000([&] {
    (void)strideplan::view_table(reinterpret_cast<const std::uint8_t*>(bad.data()), file.size(),
                                 bad_view);
    (void)strideplan::view_table(bytes + 1, file.size() - 1, bad_view);
    (void)strideplan::view_planner_layout(in_place, layout_bytes + 8,
                                          8U * view.planner_layout_size());
  });
  CHECK(nb.allocs == 0);

  Planner planner(view, Capacity{50, 32});
  PlanResult out(planner.capacity());
  const int s = 20;
  Forces feasible(s, 2);
  for (int j = 0; j < s; ++j) {
    strideplan::Envelope e;
    REQUIRE(view.envelope(0.45, 10 + j, 3.0, 0, 0, 0, e) == Status::Ok);
    const double t = (j + 0.5) / s;
    feasible.row(j) << e.F_zf.x(), e.F_zf.y() + 40.0 * t * (1 - t) + 1.0;
  }
  REQUIRE(planner.plan(feasible, 0.45, 3.0, out) == Status::Ok);
  REQUIRE(out.feasible);
  bool ok = true;
  const Counted n = count_1000([&] {
    ok &= planner.plan(feasible, 0.45, 3.0, out) == Status::Ok;
    ok &= planner.plan(feasible, 0.4499, 3.0, out, PlanOptions{true}) == Status::Ok;
  });
  CHECK(ok);
  CHECK(n.allocs == 0);
  CHECK(n.frees == 0);
}

TEST_CASE("the winding temperatures into the planner's supply, then plan(), allocate nothing") {
  // A controller's stride: both estimators stepped, the supply at their temperatures set, a
  // plan made; 1000 strides, the supply's interval constants recomputed each time.
  const auto bytes = sptest::write_table(sptest::synthetic_spec_v2(3, 50));
  EnvelopeTable table;
  REQUIRE(strideplan::load_table_from_memory(bytes.data(), bytes.size(), table) == Status::Ok);
  Planner planner(table, Capacity{50, 16});
  PlanResult out(planner.capacity());
  const strideplan::MotorDrive ht{0.334, 0.334, 0.791, 1.0, 69.5, 0.0};
  strideplan::MotorDrive knee = ht;
  knee.gear_ratio = 5.8;
  const strideplan::Supply cold{48.0, ht, knee};
  strideplan::ThermalEstimator est_s(170.7, 4.802, 0.791, 23.6, 1e-3);
  strideplan::ThermalEstimator est_k(170.7, 4.802, 0.791, 23.6, 1e-3);
  Forces f(13, 2);
  for (int j = 0; j < 13; ++j) f.row(j) << 0.0, 20.0 + 10.0 * j;
  int ok = 0;
  const Counted n = count_1000([&] {
    double ts = 0.0, tk = 0.0;
    strideplan::Supply hot;
    if (est_s.update(20.0, ts) == Status::Ok && est_k.update(10.0, tk) == Status::Ok &&
        strideplan::supply_at_winding_temperature(cold, ts, tk, hot) == Status::Ok &&
        planner.set_supply(hot) == Status::Ok && planner.plan(f, 0.42, 4.0, out) == Status::Ok) {
      ++ok;
    }
  });
  CHECK(n.allocs == 0);
  CHECK(n.frees == 0);
  CHECK(ok == 1000);
  CHECK(planner.supply().shoulder.resistance > 0.791);
}
