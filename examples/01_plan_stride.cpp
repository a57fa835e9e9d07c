// Plan one stride of the front leg for the thesis's demand case (thesis 5.2.3-5.2.4), with the
// C++ core: the same steps as 01_plan_stride.py. A 30 kg quadruped at 5 m/s, one leg in stance on
// average, duty factor 0.2, 2.5 strides/s: the foot-force profile of eq. 1.1/1.2 on the table's
// grid (dt = dx / v, docs/design.md "Planning"), a 20 N vertical preload, and the demanded body
// force = foot force + the leg's own F_zf along the stride of the middle reachable touchdown.
// Build and run: examples/run_cpp.sh (against a CMake build tree of the repository).
// Usage: 01_plan_stride <front_leg.sptable>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <strideplan/strideplan.hpp>
#include <vector>

int main(int argc, char** argv) {
  using namespace strideplan;
  constexpr double kHeight = 0.45, kSpeed = 5.0;  // shoulder height [m], forward speed [m/s]
  constexpr double kMass = 30.0, kLegsInStance = 1.0, kDuty = 0.2, kFreq = 2.5;  // the gait
  constexpr double kPreload = 20.0;      // vertical foot force added to every sample [N]
  constexpr double kForeAftRatio = 0.3;  // braking/propulsion amplitude / mean vertical force
  constexpr double kGravity = 9.81;
  if (argc < 2) return std::fprintf(stderr, "usage: %s <front_leg.sptable>\n", argv[0]), 2;
  EnvelopeTable table;
  if (const Status st = load_table(argv[1], table); st != Status::Ok) {
    return std::fprintf(stderr, "cannot load %s: %s\n", argv[1], to_string(st)), 1;
  }

  // Foot-force profile (eq. 1.1): the stance time beta / f snapped to whole steps of dx at v, the
  // impulse kept; parabolic vertical force, cubic braking-then-propulsion fore-aft force.
  const double dx = table.dx();
  const double stance = kDuty / kFreq;
  const int steps = std::max(1, static_cast<int>(std::lround(kSpeed * stance / dx)));
  const double dt = dx / kSpeed;
  const double snapped = steps * dt;
  const double fy_mean = kMass * kGravity / kLegsInStance * (stance / snapped);
  const int s = steps + 1;

  // Demand: the foot force on top of F_zf along the stride of the middle reachable touchdown.
  std::vector<int> reachable;
  Envelope env;
  for (int i = 0; i < table.n_positions(); ++i) {
    if (table.envelope(kHeight, i, kSpeed, 0.0, 0.0, 0.0, env) == Status::Ok && env.valid) {
      reachable.push_back(i);
    }
  }
  const int n_reach = static_cast<int>(reachable.size());
  if (n_reach < s) return std::fprintf(stderr, "too few reachable positions\n"), 1;
  const int k_mid = reachable.front() + (n_reach - s) / 2;
  Forces forces(s, 2);
  double peak_fy = 0.0;
  for (int j = 0; j < s; ++j) {
    const double tau = (j * dt) / snapped;
    const bool end = j == 0 || j == s - 1;  // the analytic profile is zero at both ends
    const double p = end ? 0.0 : 6.0 * tau * (1.0 - tau);
    const double c = end ? 0.0 : -6.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau);
    if (table.envelope(kHeight, k_mid + j, kSpeed, 0.0, 0.0, 0.0, env) != Status::Ok) return 1;
    forces(j, 0) = env.F_zf.x() + kForeAftRatio * fy_mean * c;
    forces(j, 1) = env.F_zf.y() + fy_mean * p + kPreload;
    peak_fy = std::max(peak_fy, forces(j, 1));
  }

  Planner planner(table, Capacity{table.n_positions(), 64});  // init: sizes the workspace
  PlanResult out(planner.capacity());
  if (const Status st = planner.plan(forces, kHeight, kSpeed, out); st != Status::Ok) {
    return std::fprintf(stderr, "plan: %s\n", to_string(st)), 1;
  }
  std::printf("table: %d heights x %d positions, dx = %.4f m\n", table.n_heights(),
              table.n_positions(), dx);
  std::printf("demand: %d samples every %.3f ms, peak F_y %.1f N\n", s, dt * 1e3, peak_fy);
  if (!out.feasible) return std::fprintf(stderr, "no feasible touchdown\n"), 1;
  const auto tau = out.torques.topRows(s).cwiseAbs().colwise().maxCoeff();
  std::printf("touchdown: k = %d, x = %.4f m\n", out.touchdown, out.touchdown_x);
  std::printf("effort: %.4f\n", out.effort);
  std::printf("peak torques: shoulder %.3f N m, knee %.3f N m\n", tau(0), tau(1));
  return 0;
}
