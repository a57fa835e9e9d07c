// mpc_constraints: a model predictive controller's constraint rows from the stride planner, in a
// simulated 1 kHz loop (thesis 5.2.2-5.2.3). Each cycle: plan the next stride, then write the
// SDFE halfspaces of its samples into the constraint arrays of a force-sequence QP
// (z = (F_0x, F_0y, F_1x, ...), l <= A z <= u), in the CSC layout OSQP takes, so that only the
// values change from cycle to cycle (docs/constraints.md). Everything is sized at init; the loop
// allocates nothing, which this program counts with a replaced operator new and prints.
// Usage: mpc_constraints <table.sptable>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <strideplan/strideplan.hpp>
#include <vector>

namespace {
std::atomic<long> g_allocs{0};  // every operator new of the program
}  // namespace

void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

using namespace strideplan;

/// The constraint arrays of the QP in CSC form: s m rows, 2 s columns, one dense m x 2 block
/// per sample (structural zeros kept, so the pattern depends on s only and is written once).
struct QpRows {
  int s = 0;
  std::vector<int> col_ptr, row_idx;  // pattern (init)
  std::vector<double> values, lower, upper;

  explicit QpRows(int samples) : s(samples) {
    constexpr int m = kConstraintRows;
    for (int c = 0; c <= 2 * s; ++c) col_ptr.push_back(c * m);
    for (int c = 0; c < 2 * s; ++c) {
      for (int r = 0; r < m; ++r) row_idx.push_back((c / 2) * m + r);
    }
    values.assign(static_cast<std::size_t>(2 * s * m), 0.0);
    lower.assign(static_cast<std::size_t>(s * m), -std::numeric_limits<double>::infinity());
    upper.assign(static_cast<std::size_t>(s * m), 0.0);
  }

  /// Values of this cycle from the planner's rows: column 2 j + c holds A[j, :, c].
  void fill(const ConstraintRows& rows) noexcept {
    constexpr int m = kConstraintRows;
    for (int j = 0; j < s; ++j) {
      for (int r = 0; r < m; ++r) {
        const Eigen::Index row = static_cast<Eigen::Index>(m) * j + r;
        values[static_cast<std::size_t>((2 * j) * m + r)] = rows.A(row, 0);
        values[static_cast<std::size_t>((2 * j + 1) * m + r)] = rows.A(row, 1);
        upper[static_cast<std::size_t>(row)] = rows.b(row);
      }
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: %s <table.sptable>\n", argv[0]), 2;
  EnvelopeTable table;
  if (const Status st = load_table(argv[1], table); st != Status::Ok) {
    return std::fprintf(stderr, "cannot load %s: %s\n", argv[1], to_string(st)), 1;
  }
  // Init (allocates): planner, result, rows and the QP's arrays for a 20-sample stride.
  const int s = std::min(20, table.n_positions());
  const double h = table.height(table.n_heights() / 2);
  const double v = std::clamp(2.0, table.v_min(), table.v_max());
  Planner planner(table, Capacity{table.n_positions(), 64});
  PlanResult out(planner.capacity());
  ConstraintRows rows(64);
  QpRows qp(s);
  Forces forces(s, 2);

  const long allocs_before = g_allocs.load();
  int feasible = 0, filled = 0;
  double worst_us = 0.0, total_us = 0.0;
  for (int cycle = 0; cycle < 1000; ++cycle) {  // 1 s of a 1 kHz loop (simulated clock)
    const double peak = 100.0 + 40.0 * std::sin(2.0 * M_PI * cycle / 1000.0);  // body demand [N]
    for (int j = 0; j < s; ++j) {
      const double t = (j + 0.5) / s;
      forces(j, 0) = 0.1 * peak * (2.0 * t - 1.0);
      forces(j, 1) = 4.0 * peak * t * (1.0 - t);
    }
    if (const Status st = planner.plan(forces, h, v, out); st != Status::Ok) {
      return std::fprintf(stderr, "plan: %s\n", to_string(st)), 1;
    }
    if (!out.feasible) continue;  // the controller keeps last cycle's stride
    ++feasible;
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = planner.constraints(out.touchdown, s, h, v, rows);
    if (st == Status::Ok) qp.fill(rows);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (st != Status::Ok) return std::fprintf(stderr, "constraints: %s\n", to_string(st)), 1;
    ++filled;
    worst_us = std::max(worst_us, us);
    total_us += us;
  }
  const long allocs = g_allocs.load() - allocs_before;

  std::printf(
      "table: %d heights x %d positions; stride h=%g m v=%g m/s s=%d: QP %d x %d, %zu "
      "nonzeros\n",
      table.n_heights(), table.n_positions(), h, v, s, s * kConstraintRows, 2 * s,
      qp.values.size());
  std::printf(
      "1000 cycles: %d feasible, %d QP row sets filled, constraints()+fill mean %.3f us, "
      "worst %.3f us; allocations in the loop: %ld\n",
      feasible, filled, filled > 0 ? total_us / filled : 0.0, worst_us, allocs);
  if (out.feasible) {
    // The last stride's rows hold for the forces the planner found feasible there.
    double worst_slack = std::numeric_limits<double>::infinity();
    for (int j = 0; j < s; ++j) {
      for (int r = 0; r < kConstraintRows; ++r) {
        const Eigen::Index row = static_cast<Eigen::Index>(kConstraintRows) * j + r;
        const double lhs = rows.A(row, 0) * forces(j, 0) + rows.A(row, 1) * forces(j, 1);
        worst_slack = std::min(worst_slack, rows.b(row) - lhs);
      }
    }
    std::printf("last: touchdown k=%d, smallest slack of the demanded forces %.4g (>= 0: inside)\n",
                out.touchdown, worst_slack);
  }
  return allocs == 0 ? 0 : 1;
}
