/// @file bench_plan.cpp
/// Latency of strideplan::Planner::plan with budgets, and three same-run Pinocchio baselines
/// (no table): the SDFE computed directly per plan with one RNEA per configuration (the fair
/// one: the state depends on the position only); the states computed once per configuration and
/// one RNEA per (configuration, sample) pair with the demanded foot force as external force; and
/// the brute force, IK and RNEA repeated for every pair.
///
/// Usage: strideplan_bench_plan --cases build/bench/cases.txt [--iters N] [--warmup N]
///          [--budget-median-us [CASE=]US]... [--budget-p99-us [CASE=]US]... [--slack F]
///          [--min-ratio-pinocchio R] [--pin-iters N] [--rounds N] [--no-budgets] [--no-cold]
///          [--json PATH]
/// Warm cases are timed in --rounds (10) interleaved blocks (robust to bursts of load on a
/// shared machine); statistics are over every call.
///        strideplan_bench_plan --cases FILE --count-calls N [--case NAME] [--full] [--load]
///          [--constraints] [--trace-table]
///          (no timing: N plan() calls for valgrind, bench/cpp/callgrind_plan.sh; --load plans
///          under the front leg's rated load along the leg, kRatedLoadFront)
/// CASE is a case name of the case file (thesis, thesis_blend, large) for the early-exit search,
/// NAME_full for PlanOptions{full_capability = true}, or NAME_constraints for
/// Planner::constraints (the SDFE halfspaces of every sample of the demand's planned stride,
/// thesis 5.2.2); a bare US applies to `thesis`. --count-calls with --constraints counts
/// Planner::constraints calls instead of plan().
/// Exit status: 0 all budgets met, 1 a budget or ratio missed, 2 bad input or the baselines
/// disagree with the planner.
///
/// Case file (written by bench/python/benchlib.py so the Python benches time the same plans):
///   case NAME TABLE_PATH P S N_DEMANDS
///   demand H V fx0 fy0 fx1 fy1 ...        (N_DEMANDS lines)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <strideplan/strideplan.hpp>
#include <string>
#include <vector>

#include "../../cpp/src/detail/table_layout.hpp"

#ifdef STRIDEPLAN_BENCH_HAVE_PINOCCHIO
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#endif

#if defined(__GNUC__) || defined(__clang__)
#define BENCH_NOINLINE __attribute__((noinline))
#else
#define BENCH_NOINLINE
#endif

namespace sp = strideplan;

namespace {

/// Keeps `v` alive and opaque to the optimiser (Google Benchmark's DoNotOptimize).
template <class T>
inline void do_not_optimize(const T& v) {
  asm volatile("" : : "r,m"(v) : "memory");
}

using Clock = std::chrono::steady_clock;

// ----------------------------------------------------------------------------- the timed call
/// The call under test, never inlined into the timing loop (Pinocchio's PINOCCHIO_DONT_INLINE).
BENCH_NOINLINE sp::Status call_plan(sp::Planner& planner, const double* forces, int s, double h,
                                    double v, sp::PlanResult& out, const sp::PlanOptions& opt) {
  return planner.plan(forces, s, h, v, out, opt);
}

/// The halfspaces of a stride (Planner::constraints), likewise never inlined; its name matches
/// callgrind_plan.sh's `*call_plan*` toggle.
BENCH_NOINLINE sp::Status call_plan_constraints(const sp::Planner& planner, int k, int s, double h,
                                                double v, sp::ConstraintRows& rows) {
  return planner.constraints(k, s, h, v, rows);
}

// ----------------------------------------------------------------------------- input
struct Demand {
  double h = 0, v = 0;
  std::vector<double> f;  // s x 2, row-major
};
struct CaseIn {
  std::string name, table;
  int p = 0, s = 0;
  std::vector<Demand> demands;
};

bool read_cases(const std::string& path, std::vector<CaseIn>& out) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "case") {
      CaseIn c;
      int n = 0;
      if (!(ls >> c.name >> c.table >> c.p >> c.s >> n)) return false;
      out.push_back(c);
    } else if (tag == "demand") {
      if (out.empty()) return false;
      Demand d;
      ls >> d.h >> d.v;
      double x = 0;
      while (ls >> x) d.f.push_back(x);
      if (static_cast<int>(d.f.size()) != 2 * out.back().s) return false;
      out.back().demands.push_back(std::move(d));
    } else {
      return false;
    }
  }
  return !out.empty();
}

// ----------------------------------------------------------------------------- statistics
struct Stats {
  double median = 0, p90 = 0, p99 = 0, max = 0, min = 0, mean = 0;  // [us]
  std::size_t n = 0;
};

Stats stats_of(std::vector<double> ns) {
  Stats s;
  if (ns.empty()) return s;
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ns.size()))) - 1U;
    return ns[std::min(i, ns.size() - 1U)] * 1e-3;
  };
  s.n = ns.size();
  s.median = at(0.5);
  s.p90 = at(0.9);
  s.p99 = at(0.99);
  s.max = ns.back() * 1e-3;
  s.min = ns.front() * 1e-3;
  double sum = 0;
  for (double v : ns) sum += v;
  s.mean = sum / static_cast<double>(ns.size()) * 1e-3;
  return s;
}

double elapsed_ns(Clock::time_point a, Clock::time_point b) {
  return static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count());
}

double timer_overhead_ns() {
  std::vector<double> v(20000);
  for (auto& x : v) {
    const auto a = Clock::now();
    const auto b = Clock::now();
    x = elapsed_ns(a, b);
  }
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Evicts L1 and L2 between calls for the cold-cache figures (another task ran in between): reads
// and writes a buffer of 4x the L2 size of this machine (4 MiB per core). The planner's table
// and workspace then come from L3 or memory.
struct Evictor {
  std::vector<std::uint8_t> buf = std::vector<std::uint8_t>(16U << 20U, 1);
  std::uint64_t sum = 0;
  void run() {
    for (std::size_t i = 0; i < buf.size(); i += 64) sum += buf[i]++;
    do_not_optimize(sum);
  }
};

// ----------------------------------------------------------------------------- planner timing
struct Measured {
  std::string name;  // case name, "_full" for full capability, "_cold" for cold cache,
                     // "_constraints" for Planner::constraints
  int p = 0, s = 0;
  bool full = false, cold = false;
  Stats st;
  double batch_mean_us = 0;  // N calls in one timed loop / N (no timer overhead)
  double block_median_min = 0, block_median_max = 0;  // spread of the interleaved blocks [us]
  double tests_mean = 0;  // point-in-SDFE tests per call (PlanResult::n_tests)
  int feasible_demands = 0;
  std::vector<int> touchdowns;  // per demand
};

/// A case named `*_supply` plans with the thesis's HT05001 drives on a 48 V bus
/// (strideplan.supply.Supply.thesis("front", 48.0): 0.334 N m/A, 0.791 ohm terminal to terminal,
/// 69.5 A; shoulder direct, knee 5.8:1).
bool with_supply(const std::string& name) {
  const std::string tail = "_supply";
  return name.size() > tail.size() &&
         name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
}
sp::Status apply_supply(const std::string& name, sp::Planner& planner) {
  if (!with_supply(name)) return sp::Status::Ok;
  const sp::MotorDrive direct{0.334, 0.334, 0.791, 1.0, 69.5, 0.0};
  const sp::MotorDrive geared{0.334, 0.334, 0.791, 5.8, 69.5, 0.0};
  return planner.set_supply(sp::Supply{48.0, direct, geared});
}

/// Times one (case, mode). Warm runs are timed in blocks interleaved with the other cases
/// (bench/run.sh: 10 rounds), so that a burst of load from another process on a shared machine
/// spreads over every case instead of biasing one; each block re-warms for 2 ms first.
class Runner {
 public:
  Runner(const CaseIn& c, const sp::EnvelopeTable& table, bool full, bool cold,
         bool constraints = false)
      : c_(&c),
        planner_(table, sp::Capacity{table.n_positions(), c.s}),
        out_(planner_.capacity()),
        rows_(c.s),
        opt_{full},
        constraints_(constraints) {
    if (apply_supply(c.name, planner_) != sp::Status::Ok) {
      std::fprintf(stderr, "case %s: set_supply failed\n", c.name.c_str());
      std::exit(2);
    }
    m_.name = c.name + (full ? "_full" : "") + (cold ? "_cold" : "") +
              (constraints ? "_constraints" : "");
    m_.p = table.n_positions();
    m_.s = c.s;
    m_.full = full;
    m_.cold = cold;
    double tests = 0;
    for (std::size_t d = 0; d < c.demands.size(); ++d) {
      const Demand& dm = c.demands[d];
      const sp::Status st = call_plan(planner_, dm.f.data(), c.s, dm.h, dm.v, out_, opt_);
      if (st != sp::Status::Ok) {
        std::fprintf(stderr, "plan(%s, demand %zu) returned %s\n", c.name.c_str(), d,
                     sp::to_string(st));
        std::exit(2);
      }
      m_.touchdowns.push_back(out_.touchdown);
      m_.feasible_demands += out_.feasible ? 1 : 0;
      tests += static_cast<double>(out_.n_tests);
    }
    m_.tests_mean = constraints ? 0.0 : tests / static_cast<double>(c.demands.size());
  }

  /// `warmup` calls and at least `min_warm`, then `n` single timed calls (demands cycled).
  void block(int warmup, std::chrono::milliseconds min_warm, int n, Evictor* ev) {
    const auto nd = c_->demands.size();
    const auto w0 = Clock::now();
    for (int i = 0; ev == nullptr && (i < warmup || Clock::now() - w0 < min_warm); ++i) {
      call(next_++ % nd);
    }
    std::vector<double> blk(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Demand& dm = c_->demands[next_++ % nd];
      if (ev != nullptr) ev->run();
      const std::size_t d = (next_ - 1) % nd;
      const auto t0 = Clock::now();
      const sp::Status st =
          constraints_ ? call_plan_constraints(planner_, touchdown(d), c_->s, dm.h, dm.v, rows_)
                       : call_plan(planner_, dm.f.data(), c_->s, dm.h, dm.v, out_, opt_);
      const auto t1 = Clock::now();
      do_not_optimize(st);
      do_not_optimize(out_.touchdown);
      blk[static_cast<std::size_t>(i)] = elapsed_ns(t0, t1);
    }
    ns_.insert(ns_.end(), blk.begin(), blk.end());
    block_medians_.push_back(stats_of(blk).median);
  }

  /// Statistics over every timed call; with `batch`, also a loop of n calls timed as a whole.
  const Measured& finish(int batch) {
    m_.st = stats_of(ns_);
    if (!block_medians_.empty()) {
      m_.block_median_min = *std::min_element(block_medians_.begin(), block_medians_.end());
      m_.block_median_max = *std::max_element(block_medians_.begin(), block_medians_.end());
    }
    if (batch > 0) {
      const auto t0 = Clock::now();
      for (int i = 0; i < batch; ++i) call(next_++ % c_->demands.size());
      m_.batch_mean_us = elapsed_ns(t0, Clock::now()) * 1e-3 / batch;
    }
    return m_;
  }

 private:
  void call(std::size_t d) {
    const Demand& dm = c_->demands[d];
    if (constraints_) {
      do_not_optimize(call_plan_constraints(planner_, touchdown(d), c_->s, dm.h, dm.v, rows_));
    } else {
      do_not_optimize(call_plan(planner_, dm.f.data(), c_->s, dm.h, dm.v, out_, opt_));
    }
  }
  // The planned touchdown of demand d (0 for an infeasible demand: its rows cost the same).
  int touchdown(std::size_t d) const { return std::max(0, m_.touchdowns[d]); }
  const CaseIn* c_;
  sp::Planner planner_;
  sp::PlanResult out_;
  sp::ConstraintRows rows_;
  sp::PlanOptions opt_;
  bool constraints_ = false;
  Measured m_;
  std::vector<double> ns_, block_medians_;
  std::size_t next_ = 0;
};

// ----------------------------------------------------------------------------- Pinocchio baselines
struct Baseline {
  std::string name, case_name;
  Stats st;
  long rnea_per_plan = 0;
  int touchdown_mismatches = 0;    // demands whose touchdown differs from the planner's
  long capability_mismatches = 0;  // entries of R differing from the planner's full R
  bool available = false;
};

#ifdef STRIDEPLAN_BENCH_HAVE_PINOCCHIO
/// The front leg's stance chain in Pinocchio (same as bench/python/benchlib.py and
/// tests/python/pin_models.py): prismatic x, prismatic y shoulder carriers, revolute shoulder
/// and knee, armature = drive inertias; parameters of Leg.front() (docs/design.md).
struct PinLeg {
  double l1 = 0.240, l2 = 0.320;
  double q1_min = -170.0 * M_PI / 180.0, q1_max = -20.0 * M_PI / 180.0;
  double q2_min = 10.0 * M_PI / 180.0, q2_max = 117.0 * M_PI / 180.0;
  double singularity_tol = 0.05;
  pinocchio::Model model;
  std::unique_ptr<pinocchio::Data> data;

  PinLeg() {
    using pinocchio::Inertia;
    using pinocchio::SE3;
    model.gravity.linear(Eigen::Vector3d(0.0, -9.81, 0.0));
    const auto jx = model.addJoint(0, pinocchio::JointModelPX(), SE3::Identity(), "carrier_x");
    const auto jy = model.addJoint(jx, pinocchio::JointModelPY(), SE3::Identity(), "carrier_y");
    const auto js = model.addJoint(jy, pinocchio::JointModelRZ(), SE3::Identity(), "shoulder");
    model.appendBodyToJoint(
        js,
        Inertia(0.200, Eigen::Vector3d(0.120, 0, 0),
                Eigen::Vector3d(1e-12, 1e-12, 9.7e-4).asDiagonal().toDenseMatrix()),
        SE3::Identity());
    const auto jk =
        model.addJoint(js, pinocchio::JointModelRZ(),
                       SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(l1, 0, 0)), "knee");
    model.appendBodyToJoint(
        jk,
        Inertia(0.180, Eigen::Vector3d(0.160, 0, 0),
                Eigen::Vector3d(1e-12, 1e-12, 1.5e-3).asDiagonal().toDenseMatrix()),
        SE3::Identity());
    model.armature = Eigen::Vector4d(0.0, 0.0, 4.7e-3, 9.9e-4);
    data = std::make_unique<pinocchio::Data>(model);
  }

  /// Closed-form IK (elbow behind), joint rates/accelerations with the foot pinned, validity
  /// (reach, joint limits, Jacobian condition >= singularity_tol), then one RNEA at zero foot
  /// force: n = (n_s, n_u). Foot Jacobian w.r.t. the actuated joints in J.
  bool state(double x, double h, double v, Eigen::Vector4d& n, Eigen::Matrix2d& J) {
    Eigen::Vector4d q, qd, qdd;
    if (!kinematics(x, h, v, q, qd, qdd, J)) return false;
    n = pinocchio::rnea(model, *data, q, qd, qdd);
    return true;
  }

  /// The kinematic part of state(): coordinates q = (x, h, q1, q2), rates and accelerations
  /// (carriers at (v, 0) and (0, 0)), J; false for an invalid state.
  bool kinematics(double x, double h, double v, Eigen::Vector4d& q, Eigen::Vector4d& qd,
                  Eigen::Vector4d& qdd, Eigen::Matrix2d& J) const {
    const double dx = -x, dy = -h;
    const double c2 = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if (!(std::abs(c2) <= 1.0)) return false;
    const double q2 = std::acos(c2);
    const double q1 = std::atan2(dy, dx) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
    if (q1 < q1_min - 1e-12 || q1 > q1_max + 1e-12 || q2 < q2_min - 1e-12 || q2 > q2_max + 1e-12)
      return false;
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const double s12 = std::sin(q1 + q2), c12 = std::cos(q1 + q2);
    J << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12;
    const double fro = J.squaredNorm(), det = std::abs(J.determinant());
    const double disc = std::sqrt(std::max(0.0, fro * fro - 4.0 * det * det));
    if (std::sqrt((fro - disc) / (fro + disc)) < singularity_tol) return false;
    const Eigen::Matrix2d Ji = J.inverse();
    const Eigen::Vector2d ud = -Ji * Eigen::Vector2d(v, 0.0);
    const double w1 = ud[0], w12 = ud[0] + ud[1];
    const Eigen::Vector2d bias(-(l1 * c1 * w1 * w1 + l2 * c12 * w12 * w12),
                               -(l1 * s1 * w1 * w1 + l2 * s12 * w12 * w12));
    const Eigen::Vector2d udd = -Ji * bias;
    q = Eigen::Vector4d(x, h, q1, q2);
    qd = Eigen::Vector4d(v, 0.0, ud[0], ud[1]);
    qdd = Eigen::Vector4d(0.0, 0.0, udd[0], udd[1]);
    return true;
  }
};

/// Torques and SDFE test of body force F in a state: F_g = F + n_s, tau = n_u - J^T F_g.
inline bool pin_test(const Eigen::Vector4d& n, const Eigen::Matrix2d& J, double fx, double fy,
                     double tsm, double tkm, double mu, double& ts, double& tk) {
  const double gx = fx + n[0], gy = fy + n[1];
  ts = n[2] - (J(0, 0) * gx + J(1, 0) * gy);
  tk = n[3] - (J(0, 1) * gx + J(1, 1) * gy);
  return std::abs(ts) <= tsm && std::abs(tk) <= tkm && gy > 0.0 && std::abs(gx) <= mu * gy;
}

struct PinResult {
  int touchdown = -1;
  std::vector<std::uint8_t> R;  // p x s
};

/// Least-effort feasible diagonal of R (ties: smallest k), as docs/design.md "Planning".
int pin_select(const std::vector<std::uint8_t>& R, const std::vector<double>& acc, int p, int s) {
  int best = -1;
  double best_acc = 0;
  for (int k = 0; k + s <= p; ++k) {
    bool ok = true;
    double a = 0;
    for (int j = 0; j < s && ok; ++j) {
      const std::size_t e = static_cast<std::size_t>(k + j) * static_cast<std::size_t>(s) +
                            static_cast<std::size_t>(j);
      ok = R[e] != 0;
      a += acc[e];
    }
    if (ok && (best < 0 || a < best_acc)) {
      best = k;
      best_acc = a;
    }
  }
  return best;
}

/// Brute force: inverse dynamics (IK + rates + RNEA) for every (configuration, sample) pair.
BENCH_NOINLINE void pin_bruteforce(PinLeg& leg, const sp::EnvelopeTable& t, const Demand& d, int s,
                                   PinResult& r, std::vector<double>& acc) {
  const int p = t.n_positions();
  const double tsm = t.ts_max(), tkm = t.tk_max(), mu = t.mu();
  r.R.assign(static_cast<std::size_t>(p) * static_cast<std::size_t>(s), 0);
  acc.assign(r.R.size(), 0.0);
  Eigen::Vector4d n;
  Eigen::Matrix2d J;
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < s; ++j) {
      const std::size_t e =
          static_cast<std::size_t>(i) * static_cast<std::size_t>(s) + static_cast<std::size_t>(j);
      if (!leg.state(t.x(i), d.h, d.v, n, J)) continue;
      double ts = 0, tk = 0;
      r.R[e] = pin_test(n, J, d.f[2 * j], d.f[2 * j + 1], tsm, tkm, mu, ts, tk) ? 1 : 0;
      acc[e] = ts * ts / (tsm * tsm) + tk * tk / (tkm * tkm);
    }
  }
  r.touchdown = pin_select(r.R, acc, p, s);
}

/// Direct SDFE without a table: one IK + RNEA per configuration, then every sample tested.
BENCH_NOINLINE void pin_direct(PinLeg& leg, const sp::EnvelopeTable& t, const Demand& d, int s,
                               PinResult& r, std::vector<double>& acc) {
  const int p = t.n_positions();
  const double tsm = t.ts_max(), tkm = t.tk_max(), mu = t.mu();
  r.R.assign(static_cast<std::size_t>(p) * static_cast<std::size_t>(s), 0);
  acc.assign(r.R.size(), 0.0);
  Eigen::Vector4d n;
  Eigen::Matrix2d J;
  for (int i = 0; i < p; ++i) {
    if (!leg.state(t.x(i), d.h, d.v, n, J)) continue;
    for (int j = 0; j < s; ++j) {
      const std::size_t e =
          static_cast<std::size_t>(i) * static_cast<std::size_t>(s) + static_cast<std::size_t>(j);
      double ts = 0, tk = 0;
      r.R[e] = pin_test(n, J, d.f[2 * j], d.f[2 * j + 1], tsm, tkm, mu, ts, tk) ? 1 : 0;
      acc[e] = ts * ts / (tsm * tsm) + tk * tk / (tkm * tkm);
    }
  }
  r.touchdown = pin_select(r.R, acc, p, s);
}

/// One configuration's state for pin_pairwise_cached: coordinates, rates, accelerations, foot
/// Jacobian, the knee link's direction and the carrier rows n_s of the zero-foot-force RNEA (the
/// foot force of body force F is F + n_s, docs/design.md "Conventions").
struct PinState {
  Eigen::Vector4d q, qd, qdd;
  Eigen::Matrix2d J;
  Eigen::Vector2d ns;
  double c12 = 0, s12 = 0;
  bool valid = false;
};

void pin_states(PinLeg& leg, const sp::EnvelopeTable& t, const Demand& d,
                std::vector<PinState>& states) {
  states.resize(static_cast<std::size_t>(t.n_positions()));
  for (int i = 0; i < t.n_positions(); ++i) {
    PinState& st = states[static_cast<std::size_t>(i)];
    st.valid = leg.kinematics(t.x(i), d.h, d.v, st.q, st.qd, st.qdd, st.J);
    if (!st.valid) continue;
    st.ns = pinocchio::rnea(leg.model, *leg.data, st.q, st.qd, st.qdd).head<2>();
    st.c12 = std::cos(st.q[2] + st.q[3]);
    st.s12 = std::sin(st.q[2] + st.q[3]);
  }
}

using PinForces = std::vector<pinocchio::Force>;

/// One pair's RNEA: the foot force F_g = F + n_s as the external force on the knee link at the
/// foot (expressed in the knee's joint frame: force R^T F_g, moment l2 x it); returns (the
/// carriers' -F, tau_s, tau_k).
Eigen::Vector4d pin_pair_rnea(PinLeg& leg, const PinState& st, double fx, double fy,
                              PinForces& fext) {
  const double gx = fx + st.ns[0], gy = fy + st.ns[1];
  const double lx = st.c12 * gx + st.s12 * gy, ly = -st.s12 * gx + st.c12 * gy;
  fext.back() =
      pinocchio::Force(Eigen::Vector3d(lx, ly, 0.0), Eigen::Vector3d(0.0, 0.0, leg.l2 * ly));
  return pinocchio::rnea(leg.model, *leg.data, st.q, st.qd, st.qdd, fext);
}

/// Pair-wise RNEA on states computed once per configuration (pin_states): for every
/// (configuration, sample) pair one `pinocchio::rnea` with the demanded foot force as external
/// force, whose actuated rows are the torques; then the SDFE test and the same diagonal search.
/// RNEA per plan: P (the states' n_s) + P s (the pairs).
BENCH_NOINLINE void pin_pairwise_cached(PinLeg& leg, const sp::EnvelopeTable& t, const Demand& d,
                                        int s, PinResult& r, std::vector<double>& acc,
                                        std::vector<PinState>& states, PinForces& fext) {
  const int p = t.n_positions();
  const double tsm = t.ts_max(), tkm = t.tk_max(), mu = t.mu();
  r.R.assign(static_cast<std::size_t>(p) * static_cast<std::size_t>(s), 0);
  acc.assign(r.R.size(), 0.0);
  pin_states(leg, t, d, states);
  for (int i = 0; i < p; ++i) {
    const PinState& st = states[static_cast<std::size_t>(i)];
    if (!st.valid) continue;
    for (int j = 0; j < s; ++j) {
      const std::size_t e =
          static_cast<std::size_t>(i) * static_cast<std::size_t>(s) + static_cast<std::size_t>(j);
      const double fx = d.f[2 * j], fy = d.f[2 * j + 1];
      const Eigen::Vector4d tau = pin_pair_rnea(leg, st, fx, fy, fext);
      const double ts = tau[2], tk = tau[3], gx = fx + st.ns[0], gy = fy + st.ns[1];
      r.R[e] = std::abs(ts) <= tsm && std::abs(tk) <= tkm && gy > 0.0 && std::abs(gx) <= mu * gy;
      acc[e] = ts * ts / (tsm * tsm) + tk * tk / (tkm * tkm);
    }
  }
  r.touchdown = pin_select(r.R, acc, p, s);
}

/// The carrier rows of every valid pair's RNEA of demand d are the body's force on the leg, -F
/// (the external force is the foot force of F): false if one is off by more than 1e-9 relative.
bool pin_pairwise_consistent(PinLeg& leg, const sp::EnvelopeTable& t, const Demand& d, int s) {
  std::vector<PinState> states;
  PinForces fext(static_cast<std::size_t>(leg.model.njoints), pinocchio::Force::Zero());
  pin_states(leg, t, d, states);
  for (const PinState& st : states) {
    if (!st.valid) continue;
    for (int j = 0; j < s; ++j) {
      const double fx = d.f[2 * j], fy = d.f[2 * j + 1];
      const Eigen::Vector4d tau = pin_pair_rnea(leg, st, fx, fy, fext);
      const double tol = 1e-9 * (1.0 + std::abs(fx) + std::abs(fy));
      if (std::abs(tau[0] + fx) > tol || std::abs(tau[1] + fy) > tol) return false;
    }
  }
  return true;
}

enum class PinKind { BruteForce, Direct, PairwiseCached };

const char* pin_name(PinKind k) {
  switch (k) {
    case PinKind::BruteForce:
      return "pinocchio_bruteforce";
    case PinKind::Direct:
      return "pinocchio_direct";
    case PinKind::PairwiseCached:
      return "pinocchio_pairwise_cached";
  }
  return "";
}

Baseline time_pin(PinKind kind, PinLeg& leg, const CaseIn& c, const sp::EnvelopeTable& table,
                  int iters) {
  Baseline b;
  b.name = pin_name(kind);
  b.case_name = c.name;
  b.available = true;
  const int p = table.n_positions();
  const long pairs = static_cast<long>(p) * c.s;
  b.rnea_per_plan = p + pairs;  // PairwiseCached: the states, then the pairs
  if (kind == PinKind::BruteForce) b.rnea_per_plan = pairs;
  if (kind == PinKind::Direct) b.rnea_per_plan = p;
  std::vector<PinState> states;
  PinForces fext(static_cast<std::size_t>(leg.model.njoints), pinocchio::Force::Zero());
  const auto run = [&](const Demand& d, PinResult& r, std::vector<double>& acc) {
    switch (kind) {
      case PinKind::BruteForce:
        pin_bruteforce(leg, table, d, c.s, r, acc);
        break;
      case PinKind::Direct:
        pin_direct(leg, table, d, c.s, r, acc);
        break;
      case PinKind::PairwiseCached:
        pin_pairwise_cached(leg, table, d, c.s, r, acc, states, fext);
        break;
    }
  };
  // Agreement with the planner (full capability) on every demand.
  sp::Planner planner(table, sp::Capacity{p, c.s});
  sp::PlanResult out(planner.capacity());
  PinResult r;
  std::vector<double> acc;
  for (const Demand& d : c.demands) {
    run(d, r, acc);
    if (kind == PinKind::PairwiseCached && !pin_pairwise_consistent(leg, table, d, c.s)) {
      std::fprintf(stderr, "%s: the pair-wise RNEA's carrier forces are not -F\n", b.name.c_str());
      std::exit(2);
    }
    if (planner.plan(d.f.data(), c.s, d.h, d.v, out, sp::PlanOptions{true}) != sp::Status::Ok) {
      std::exit(2);
    }
    b.touchdown_mismatches += r.touchdown != out.touchdown ? 1 : 0;
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < c.s; ++j) {
        const bool mine = r.R[static_cast<std::size_t>(i * c.s + j)] != 0;
        b.capability_mismatches += mine != (out.capability.at(i, j) == sp::Capability::Feasible);
      }
    }
  }
  std::vector<double> ns(static_cast<std::size_t>(iters));
  for (int i = 0; i < iters; ++i) {
    const Demand& d = c.demands[static_cast<std::size_t>(i) % c.demands.size()];
    const auto t0 = Clock::now();
    run(d, r, acc);
    const auto t1 = Clock::now();
    do_not_optimize(r.touchdown);
    ns[static_cast<std::size_t>(i)] = elapsed_ns(t0, t1);
  }
  b.st = stats_of(ns);
  return b;
}
#endif  // STRIDEPLAN_BENCH_HAVE_PINOCCHIO

// ----------------------------------------------------------------------------- budgets, output
struct Check {
  std::string what;
  double value = 0, limit = 0;
  bool at_least = false;  // value >= limit (ratios) instead of value <= limit (times)
  bool pass = true;
};

bool parse_budget(const char* arg, std::map<std::string, double>& into) {
  std::string s(arg);
  std::string key = "thesis";
  const auto eq = s.find('=');
  if (eq != std::string::npos) {
    key = s.substr(0, eq);
    s = s.substr(eq + 1);
  }
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !(v > 0)) return false;
  into[key] = v;
  return true;
}

void json_stats(std::FILE* f, const Stats& s) {
  std::fprintf(f,
               "\"median_us\": %.4f, \"p90_us\": %.4f, \"p99_us\": %.4f, \"max_us\": %.4f, "
               "\"min_us\": %.4f, \"mean_us\": %.4f, \"n\": %zu",
               s.median, s.p90, s.p99, s.max, s.min, s.mean, s.n);
}

/// N untimed calls of one case (demands cycled) for instruction counting under callgrind: the
/// script runs N = 0 and N = 1000 and divides the difference of the totals by 1000, and also
/// reads the inclusive count of call_plan (--toggle-collect) as a cross-check.
/// With `trace`, also prints the address ranges of the table's storage (cell coefficients and
/// the planner layout) and writes a marker word just before the first and after the last call, so
/// that a memory trace (valgrind --tool=lackey --trace-mem=yes) can be cut to the plan() calls
/// and the table bytes they load counted (bench/cpp/callgrind_plan.sh).
std::uint64_t g_trace_marker = 0;
/// One store to the marker word (a store: valgrind's IR optimiser drops loads whose value is
/// unused, never stores), emitted whatever the compiler thinks of it.
inline void touch_marker() { asm volatile("movq $1, %0" : "=m"(g_trace_marker) : : "memory"); }

int count_calls(const std::vector<CaseIn>& cases, const std::string& name, bool full, int n,
                bool trace, bool constraints, bool load) {
  for (const CaseIn& c : cases) {
    if (c.name != name) continue;
    sp::EnvelopeTable t;
    if (sp::load_table(c.table.c_str(), t) != sp::Status::Ok) return 2;
    sp::Planner planner(t, sp::Capacity{t.n_positions(), c.s});
    if (apply_supply(c.name, planner) != sp::Status::Ok) return 2;
    if (load && planner.set_load_limit(sp::kRatedLoadFront) != sp::Status::Ok) return 2;
    sp::PlanResult out(planner.capacity());
    const sp::PlanOptions opt{full};
    if (trace) {
      const auto addr = [](const void* q) { return reinterpret_cast<std::uintptr_t>(q); };
      const std::size_t cells =
          static_cast<std::size_t>(t.n_heights()) * static_cast<std::size_t>(t.n_positions());
      std::printf("TRACE marker %lx\n", static_cast<unsigned long>(addr(&g_trace_marker)));
      std::printf("TRACE range cell_coefficients %lx %lx\n",
                  static_cast<unsigned long>(addr(t.coeffs())),
                  static_cast<unsigned long>(
                      addr(t.coeffs() + cells * static_cast<std::size_t>(t.n_coeffs()))));
      const double* lo = sp::detail::TableRows::array(t, 0, 0);
      const double* hi = lo + t.planner_layout_size();
      std::printf("TRACE range planner_layout %lx %lx\n", static_cast<unsigned long>(addr(lo)),
                  static_cast<unsigned long>(addr(hi)));
      // Positions whose table columns a call reads: all for plan(), the stride's for the rows.
      std::printf("TRACE positions %d samples %d heights %d\n", constraints ? c.s : t.n_positions(),
                  c.s, t.n_heights());
      std::fflush(stdout);
      if (!constraints) touch_marker();  // start of the traced calls
    }
    long tests = 0;
    sp::ConstraintRows rows(c.s);
    std::vector<int> ks;  // planned touchdown per demand, for the constraint rows
    if (constraints) {
      for (const Demand& dm : c.demands) {
        if (planner.plan(dm.f.data(), c.s, dm.h, dm.v, out) != sp::Status::Ok) return 2;
        ks.push_back(std::max(0, out.touchdown));
      }
      if (trace) touch_marker();  // the traced calls start after the plans
    }
    for (int i = 0; i < n; ++i) {
      const std::size_t d = static_cast<std::size_t>(i) % c.demands.size();
      const Demand& dm = c.demands[d];
      if (constraints) {
        do_not_optimize(call_plan_constraints(planner, ks[d], c.s, dm.h, dm.v, rows));
      } else {
        do_not_optimize(call_plan(planner, dm.f.data(), c.s, dm.h, dm.v, out, opt));
        tests += out.n_tests;
      }
    }
    if (trace) touch_marker();  // end of the traced calls
    std::printf("%d calls of %s%s%s, %ld SDFE tests\n", n, name.c_str(),
                constraints ? "_constraints" : (full ? "_full" : ""), load ? "_load" : "", tests);
    return 0;
  }
  std::fprintf(stderr, "no case named %s\n", name.c_str());
  return 2;
}

void usage() {
  std::fprintf(stderr,
               "usage: strideplan_bench_plan --cases FILE [--iters N] [--warmup N] [--rounds N]\n"
               "  [--pin-iters N]\n"
               "  [--budget-median-us [CASE=]US]... [--budget-p99-us [CASE=]US]... [--slack F]\n"
               "  [--min-ratio-pinocchio R] [--no-budgets] [--no-cold] [--json PATH]\n"
               "       strideplan_bench_plan --cases FILE --count-calls N [--case NAME] [--full]\n"
               "         [--load] [--constraints] [--trace-table]\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string cases_path, json_path;
  int iters = 200000, warmup = 20000, pin_iters = 200, rounds_in = 10;
  double slack = 1.0, min_ratio_pin = 500.0;
  bool budgets_on = true, cold_on = true, count_full = false, trace = false;
  bool count_constraints = false;
  bool count_load = false;
  int count_n = -1;
  std::string count_case = "thesis";
  // Defaults: the latency goals of the thesis case (P = 50, s = 20, early-exit search):
  // median 0.5 us, p99 2 us (bench/README.md).
  std::map<std::string, double> bmed{{"thesis", 0.5}}, bp99{{"thesis", 2.0}};
  bool user_med = false, user_p99 = false;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    const bool has = a + 1 < argc;
    if (k == "--cases" && has) {
      cases_path = argv[++a];
    } else if (k == "--json" && has) {
      json_path = argv[++a];
    } else if (k == "--iters" && has) {
      iters = std::atoi(argv[++a]);
    } else if (k == "--warmup" && has) {
      warmup = std::atoi(argv[++a]);
    } else if (k == "--rounds" && has) {
      rounds_in = std::atoi(argv[++a]);
    } else if (k == "--pin-iters" && has) {
      pin_iters = std::atoi(argv[++a]);
    } else if (k == "--slack" && has) {
      slack = std::atof(argv[++a]);
    } else if (k == "--min-ratio-pinocchio" && has) {
      min_ratio_pin = std::atof(argv[++a]);
    } else if (k == "--budget-median-us" && has) {
      if (!user_med) bmed.clear();
      user_med = true;
      if (!parse_budget(argv[++a], bmed)) return usage(), 2;
    } else if (k == "--budget-p99-us" && has) {
      if (!user_p99) bp99.clear();
      user_p99 = true;
      if (!parse_budget(argv[++a], bp99)) return usage(), 2;
    } else if (k == "--count-calls" && has) {
      count_n = std::atoi(argv[++a]);
    } else if (k == "--case" && has) {
      count_case = argv[++a];
    } else if (k == "--full") {
      count_full = true;
    } else if (k == "--constraints") {
      count_constraints = true;
    } else if (k == "--load") {
      count_load = true;
    } else if (k == "--trace-table") {
      trace = true;
    } else if (k == "--no-budgets") {
      budgets_on = false;
    } else if (k == "--no-cold") {
      cold_on = false;
    } else {
      usage();
      return 2;
    }
  }
  std::vector<CaseIn> cases;
  if (cases_path.empty() || !read_cases(cases_path, cases) || iters < 100 || warmup < 0 ||
      pin_iters < 1 || !(slack > 0)) {
    std::fprintf(stderr, "cannot read cases from '%s' (bench/run.sh writes them)\n",
                 cases_path.c_str());
    usage();
    return 2;
  }
  if (count_n >= 0) {
    return count_calls(cases, count_case, count_full, count_n, trace, count_constraints,
                       count_load);
  }

  const double timer_ns = timer_overhead_ns();
  std::vector<Measured> ms;
  std::vector<Baseline> bs;
  std::map<std::string, std::unique_ptr<sp::EnvelopeTable>> tables;
  Evictor ev;
#ifdef STRIDEPLAN_BENCH_HAVE_PINOCCHIO
  PinLeg pin_leg;
#endif
  // Load the tables, build one runner per (case, mode).
  std::vector<std::unique_ptr<Runner>> warm;
  std::vector<const sp::EnvelopeTable*> case_table;
  for (const CaseIn& c : cases) {
    auto& tp = tables[c.table];
    if (!tp) {
      tp = std::make_unique<sp::EnvelopeTable>();
      const sp::Status st = sp::load_table(c.table.c_str(), *tp);
      if (st != sp::Status::Ok) {
        std::fprintf(stderr, "load_table(%s): %s\n", c.table.c_str(), sp::to_string(st));
        return 2;
      }
    }
    const sp::EnvelopeTable& t = *tp;
    if (t.n_positions() != c.p) {
      std::fprintf(stderr, "case %s: table has %d positions, case says %d\n", c.name.c_str(),
                   t.n_positions(), c.p);
      return 2;
    }
    case_table.push_back(&t);
    for (bool full : {false, true}) warm.push_back(std::make_unique<Runner>(c, t, full, false));
    warm.push_back(std::make_unique<Runner>(c, t, false, false, true));  // NAME_constraints
  }
  // Warm cases: `rounds` interleaved blocks of iters / rounds calls each; the first block of
  // each case also does the `warmup` calls (and >= 100 ms: clock ramp-up).
  const int rounds = std::max(1, std::min(rounds_in, iters / 100));
  for (int r = 0; r < rounds; ++r) {
    for (auto& w : warm) {
      w->block(r == 0 ? warmup : 1000, std::chrono::milliseconds(r == 0 ? 100 : 2), iters / rounds,
               nullptr);
    }
  }
  for (auto& w : warm) {
    const Measured& m = w->finish(iters);
    ms.push_back(m);
    std::printf(
        "%-22s P=%3d s=%2d  median %7.3f us  p90 %7.3f  p99 %7.3f  max %8.3f  "
        "batch %7.3f  tests %6.1f  feasible %d/8  (block medians %.3f..%.3f)\n",
        m.name.c_str(), m.p, m.s, m.st.median, m.st.p90, m.st.p99, m.st.max, m.batch_mean_us,
        m.tests_mean, m.feasible_demands, m.block_median_min, m.block_median_max);
  }
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const CaseIn& c = cases[ci];
    const sp::EnvelopeTable& t = *case_table[ci];
    if (cold_on && c.name == "thesis") {
      for (bool full : {false, true}) {
        Runner cold(c, t, full, true);
        cold.block(0, std::chrono::milliseconds(0), std::max(100, iters / 100), &ev);
        ms.push_back(cold.finish(0));
        const Measured& m = ms.back();
        std::printf("%-22s P=%3d s=%2d  median %7.3f us  p90 %7.3f  p99 %7.3f  max %8.3f\n",
                    m.name.c_str(), m.p, m.s, m.st.median, m.st.p90, m.st.p99, m.st.max);
      }
    }
#ifdef STRIDEPLAN_BENCH_HAVE_PINOCCHIO
    if (c.name != "thesis_blend") {  // Pinocchio has no table rows: same as thesis
      // The fair baseline first (one RNEA per position), then the pair-wise ones.
      for (PinKind kind : {PinKind::Direct, PinKind::PairwiseCached, PinKind::BruteForce}) {
        const int it = kind == PinKind::Direct ? std::max(pin_iters, 1000) : pin_iters;
        bs.push_back(time_pin(kind, pin_leg, c, t, c.name == "large" ? std::max(1, it / 8) : it));
        const Baseline& b = bs.back();
        std::printf(
            "%-22s %-8s median %9.2f us  p99 %9.2f  (%ld RNEA/plan; touchdown "
            "mismatches %d, R mismatches %ld)\n",
            b.name.c_str(), b.case_name.c_str(), b.st.median, b.st.p99, b.rnea_per_plan,
            b.touchdown_mismatches, b.capability_mismatches);
      }
    }
#endif
  }

  // Checks: time budgets (times slack), ratio to the Pinocchio brute force, agreement.
  std::vector<Check> checks;
  bool agree = true;
  const auto find = [&](const std::string& n) -> const Measured* {
    for (const auto& m : ms)
      if (m.name == n) return &m;
    return nullptr;
  };
  if (budgets_on) {
    for (const auto& [key, lim] : bmed) {
      if (const Measured* m = find(key)) {
        checks.push_back(
            {key + " median [us]", m->st.median, lim * slack, false, m->st.median <= lim * slack});
      } else {
        std::fprintf(stderr, "no case named '%s' for --budget-median-us\n", key.c_str());
        return 2;
      }
    }
    for (const auto& [key, lim] : bp99) {
      if (const Measured* m = find(key)) {
        checks.push_back(
            {key + " p99 [us]", m->st.p99, lim * slack, false, m->st.p99 <= lim * slack});
      } else {
        std::fprintf(stderr, "no case named '%s' for --budget-p99-us\n", key.c_str());
        return 2;
      }
    }
  }
  std::map<std::string, std::map<std::string, double>> ratios;
  for (const Baseline& b : bs) {
    agree &= b.touchdown_mismatches == 0 && b.capability_mismatches == 0;
    const Measured* m = find(b.case_name);
    const Measured* mf = find(b.case_name + "_full");
    if (m != nullptr) ratios[b.case_name][b.name + "/plan"] = b.st.median / m->st.median;
    if (mf != nullptr) ratios[b.case_name][b.name + "/plan_full"] = b.st.median / mf->st.median;
    if (budgets_on && b.name == "pinocchio_bruteforce" && b.case_name == "thesis" && m != nullptr) {
      const double r = b.st.median / m->st.median;
      checks.push_back(
          {"thesis pinocchio_bruteforce/plan [x]", r, min_ratio_pin, true, r >= min_ratio_pin});
    }
  }
  bool pass = true;
  for (const Check& k : checks) {
    pass &= k.pass;
    std::printf("%s %-40s %10.3f %s %10.3f\n", k.pass ? "PASS" : "FAIL", k.what.c_str(), k.value,
                k.at_least ? ">=" : "<=", k.limit);
  }
  if (!agree) std::printf("FAIL Pinocchio baselines disagree with the planner\n");

  if (!json_path.empty()) {
    std::FILE* f = std::fopen(json_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "cannot write %s\n", json_path.c_str());
      return 2;
    }
    std::fprintf(f, "{\n  \"strideplan_version\": \"%s\",\n", STRIDEPLAN_VERSION_STRING);
    std::fprintf(f, "  \"iters\": %d, \"warmup\": %d, \"pin_iters\": %d, \"slack\": %g,\n", iters,
                 warmup, pin_iters, slack);
    std::fprintf(f, "  \"timer_overhead_ns\": %.1f,\n  \"pinocchio\": %s,\n", timer_ns,
#ifdef STRIDEPLAN_BENCH_HAVE_PINOCCHIO
                 "true"
#else
                 "false"
#endif
    );
    std::fprintf(f, "  \"cases\": [\n");
    for (std::size_t i = 0; i < ms.size(); ++i) {
      const Measured& m = ms[i];
      std::fprintf(f,
                   "    {\"name\": \"%s\", \"positions\": %d, \"samples\": %d, "
                   "\"full_capability\": %s, \"cold_cache\": %s, ",
                   m.name.c_str(), m.p, m.s, m.full ? "true" : "false", m.cold ? "true" : "false");
      json_stats(f, m.st);
      std::fprintf(f,
                   ", \"batch_mean_us\": %.4f, \"tests_mean\": %.2f, \"feasible_demands\": %d, "
                   "\"block_median_min_us\": %.4f, \"block_median_max_us\": %.4f, "
                   "\"touchdowns\": [",
                   m.batch_mean_us, m.tests_mean, m.feasible_demands, m.block_median_min,
                   m.block_median_max);
      for (std::size_t k = 0; k < m.touchdowns.size(); ++k)
        std::fprintf(f, "%s%d", k ? ", " : "", m.touchdowns[k]);
      std::fprintf(f, "]}%s\n", i + 1 < ms.size() ? "," : "");
    }
    std::fprintf(f, "  ],\n  \"baselines\": [\n");
    for (std::size_t i = 0; i < bs.size(); ++i) {
      const Baseline& b = bs[i];
      std::fprintf(f, "    {\"name\": \"%s\", \"case\": \"%s\", \"rnea_per_plan\": %ld, ",
                   b.name.c_str(), b.case_name.c_str(), b.rnea_per_plan);
      json_stats(f, b.st);
      std::fprintf(f, ", \"touchdown_mismatches\": %d, \"capability_mismatches\": %ld}%s\n",
                   b.touchdown_mismatches, b.capability_mismatches, i + 1 < bs.size() ? "," : "");
    }
    std::fprintf(f, "  ],\n  \"ratios\": {");
    bool first = true;
    for (const auto& [cn, rs] : ratios) {
      std::fprintf(f, "%s\n    \"%s\": {", first ? "" : ",", cn.c_str());
      first = false;
      bool f2 = true;
      for (const auto& [rn, r] : rs) {
        std::fprintf(f, "%s\"%s\": %.1f", f2 ? "" : ", ", rn.c_str(), r);
        f2 = false;
      }
      std::fprintf(f, "}");
    }
    std::fprintf(f, "\n  },\n  \"checks\": [\n");
    for (std::size_t i = 0; i < checks.size(); ++i) {
      const Check& k = checks[i];
      std::fprintf(f,
                   "    {\"what\": \"%s\", \"value\": %.4f, \"limit\": %.4f, \"op\": \"%s\", "
                   "\"pass\": %s}%s\n",
                   k.what.c_str(), k.value, k.limit,
                   k.at_least ? ">=" : "<=", k.pass ? "true" : "false",
                   i + 1 < checks.size() ? "," : "");
    }
    std::fprintf(f, "  ],\n  \"baselines_agree\": %s,\n  \"pass\": %s\n}\n",
                 agree ? "true" : "false", pass && agree ? "true" : "false");
    std::fclose(f);
  }
  if (!agree) return 2;
  return pass ? 0 : 1;
}
