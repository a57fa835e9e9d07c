// plan_stride: a leg controller's stride planning in a simulated 1 kHz loop (thesis 5.2.3).
// Load the table once at init (may allocate), then plan() every cycle (noexcept, no heap).
// Usage: plan_stride <table.sptable>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <strideplan/strideplan.hpp>

int main(int argc, char** argv) {
  using namespace strideplan;
  if (argc < 2) return std::fprintf(stderr, "usage: %s <table.sptable>\n", argv[0]), 2;
  EnvelopeTable table;
  if (const Status st = load_table(argv[1], table); st != Status::Ok) {
    return std::fprintf(stderr, "cannot load %s: %s\n", argv[1], to_string(st)), 1;
  }
  const int s = std::min(20, table.n_positions());
  const double h = table.height(table.n_heights() / 2);
  const double v = std::clamp(2.0, table.v_min(), table.v_max());
  Planner planner(table, Capacity{table.n_positions(), 64});
  PlanResult out(planner.capacity());
  Forces forces(s, 2);
  int feasible = 0;
  double worst_us = 0.0, total_us = 0.0;
  for (int cycle = 0; cycle < 1000; ++cycle) {  // 1 s of a 1 kHz loop (simulated clock)
    const double peak = 100.0 + 40.0 * std::sin(2.0 * M_PI * cycle / 1000.0);  // body demand [N]
    for (int j = 0; j < s; ++j) {  // parabolic vertical force, small fore-aft push
      const double t = (j + 0.5) / s;
      forces(j, 0) = 0.1 * peak * (2.0 * t - 1.0);
      forces(j, 1) = 4.0 * peak * t * (1.0 - t);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = planner.plan(forces, h, v, out);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (st != Status::Ok) return std::fprintf(stderr, "plan: %s\n", to_string(st)), 1;
    worst_us = std::max(worst_us, us);
    total_us += us;
    feasible += out.feasible ? 1 : 0;
  }
  std::printf("table: %d heights x %d positions, v in [%g, %g] m/s; plan h=%g m v=%g m/s s=%d\n",
              table.n_heights(), table.n_positions(), table.v_min(), table.v_max(), h, v, s);
  std::printf("1000 cycles: %d feasible, plan() mean %.3f us, worst %.3f us (budget 1000 us)\n",
              feasible, total_us / 1000.0, worst_us);
  if (out.feasible) {
    std::printf(
        "last: touchdown k=%d x=%.4f m effort=%.4f, tau(mid)=(%.3f, %.3f) N m, "
        "min margin %.3g N\n",
        out.touchdown, out.touchdown_x, out.effort, out.torques(s / 2, 0), out.torques(s / 2, 1),
        out.margins.head(s).minCoeff());
  }
  return 0;
}
