// The C++ threading model (planner.hpp, docs/cpp.md): tables are immutable once loaded or viewed
// and shared freely; each thread plans with its own Planner and PlanResult. Eight threads share
// one loaded EnvelopeTable, one TableView over shared bytes with a shared caller-owned planner
// layout, and one view without a layout (each planner builds its own), and plan, ask for
// constraint rows and envelopes concurrently; every result must equal, bit for bit, the one
// computed on one thread before. CI runs this under ThreadSanitizer (.ci/run), which reports any
// data race on the shared objects (a hidden mutable cache, a lazily initialised static).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <strideplan/strideplan.hpp>
#include <thread>
#include <vector>

#include "table_writer.hpp"

using strideplan::Capacity;
using strideplan::ConstraintRows;
using strideplan::EnvelopeTable;
using strideplan::Planner;
using strideplan::PlanOptions;
using strideplan::PlanResult;
using strideplan::Status;
using strideplan::TableView;

namespace {

constexpr int kThreads = 8;
constexpr int kSamples = 12;
constexpr double kPi = 3.141592653589793;

std::uint64_t bits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

// One demand: a half-sine stride of peak `peak` at (h, v).
struct Demand {
  double h, v;
  std::vector<double> f;  // kSamples rows of (F_x, F_y)
};

std::vector<Demand> demands() {
  std::vector<Demand> out;
  for (int n = 0; n < 48; ++n) {
    Demand d{0.40 + 0.1 * (n % 7) / 6.0, 1.0 + 0.3 * n, {}};  // on rows and between them
    const double peak = 60.0 + 25.0 * (n % 11);
    for (int j = 0; j < kSamples; ++j) {
      const double ph = (j + 0.5) / kSamples;
      d.f.push_back(0.15 * peak * std::cos(kPi * ph) - 0.02 * peak);
      d.f.push_back(peak * std::sin(kPi * ph));
    }
    out.push_back(d);
  }
  return out;
}

// Everything a thread computes for one demand, as bits.
std::vector<std::uint64_t> digest(Planner& p, PlanResult& out, ConstraintRows& rows,
                                  const TableView& t, const Demand& d, bool full) {
  std::vector<std::uint64_t> g;
  PlanOptions opt;
  opt.full_capability = full;
  const Status st = p.plan(d.f.data(), kSamples, d.h, d.v, out, opt);
  g.push_back(static_cast<std::uint64_t>(static_cast<int>(st)));
  g.push_back(static_cast<std::uint64_t>(out.touchdown + 1));
  g.push_back(bits(out.effort));
  g.push_back(static_cast<std::uint64_t>(out.n_tests));
  for (int j = 0; j < out.n_samples && out.feasible; ++j) {
    g.push_back(bits(out.torques(j, 0)));
    g.push_back(bits(out.torques(j, 1)));
    g.push_back(bits(out.margins[j]));
  }
  const int k = out.feasible ? out.touchdown : 0;
  g.push_back(
      static_cast<std::uint64_t>(static_cast<int>(p.constraints(k, kSamples, d.h, d.v, rows))));
  for (int r = 0; r < rows.n_samples * strideplan::kConstraintRows; ++r) {
    g.push_back(bits(rows.b[r]));
    g.push_back(bits(rows.A(r, 0)));
  }
  strideplan::Envelope e;
  g.push_back(
      static_cast<std::uint64_t>(static_cast<int>(t.envelope(d.h, k, d.v, 0.1, 0.5, -0.2, e))));
  g.push_back(bits(e.F_za[0]));
  g.push_back(bits(e.F_zf[1]));
  return g;
}

}  // namespace

TEST_CASE("planners on 8 threads over shared tables and views give the one-thread bits") {
  const auto bytes = sptest::write_table(sptest::synthetic_spec(3, 40, {2 * 40 + 33, 17}));
  EnvelopeTable table;
  REQUIRE(strideplan::load_table_from_memory(bytes.data(), bytes.size(), table) == Status::Ok);
  // Bytes used in place (8-byte aligned), one view with a shared layout, one without.
  std::vector<std::uint64_t> words((bytes.size() + 7) / 8);
  std::memcpy(words.data(), bytes.data(), bytes.size());
  const auto* raw = reinterpret_cast<const std::uint8_t*>(words.data());
  TableView bare;
  REQUIRE(strideplan::view_table(raw, bytes.size(), bare) == Status::Ok);
  TableView with_layout = bare;
  std::vector<double> layout(bare.planner_layout_size());
  REQUIRE(strideplan::attach_planner_layout(with_layout, layout.data(), layout.size()) ==
          Status::Ok);
  const TableView* views[3] = {&table.view(), &with_layout, &bare};

  const std::vector<Demand> ds = demands();
  const Capacity cap{40, kSamples};
  // One thread first: the expected bits per (view, demand, full).
  std::vector<std::vector<std::uint64_t>> expect;
  for (const TableView* v : views) {
    Planner p(*v, cap);
    PlanResult out(cap);
    ConstraintRows rows(kSamples);
    for (const Demand& d : ds) {
      for (bool full : {false, true}) expect.push_back(digest(p, out, rows, *v, d, full));
    }
  }
  int feasible = 0;
  for (std::size_t n = 0; n < expect.size(); ++n) feasible += expect[n][1] != 0 ? 1 : 0;
  CHECK(feasible > 20);  // the demands reach the torque profile, not only the search
  CHECK(feasible < static_cast<int>(expect.size()));  // ... and infeasible outcomes

  std::vector<int> mismatches(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      // Each thread its own planners (one per view) and results; they start on different views
      // and demands so that different threads touch the same shared data at the same time.
      for (int rep = 0; rep < 6; ++rep) {
        for (std::size_t vi = 0; vi < 3; ++vi) {
          const std::size_t w = (vi + static_cast<std::size_t>(t)) % 3;
          Planner p(*views[w], cap);
          PlanResult out(cap);
          ConstraintRows rows(kSamples);
          for (std::size_t n = 0; n < ds.size(); ++n) {
            const std::size_t dn = (n + static_cast<std::size_t>(7 * t)) % ds.size();
            for (int f = 0; f < 2; ++f) {
              const auto& want = expect[(w * ds.size() + dn) * 2 + static_cast<std::size_t>(f)];
              if (digest(p, out, rows, *views[w], ds[dn], f == 1) != want)
                ++mismatches[static_cast<std::size_t>(t)];
            }
          }
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) CHECK(mismatches[static_cast<std::size_t>(t)] == 0);
}
