// control_loop: the stride planner in a leg controller's 1 kHz loop, as firmware runs it
// (thesis 5.2.3-5.2.4). One front leg of a bounding quadruped: once per stride, in mid-swing,
// plan() picks the touchdown of the next stance for its demanded body-force profile at the
// present height and speed; every 10th tick (a 100 Hz model predictive controller) constraints()
// gives the SDFE rows of the samples of the current stance still ahead; every tick in stance the
// planned torques are the feedforward command. The table, the planner and every buffer are made
// at start-up; the loop allocates nothing (counted by the replaced operator new below), throws
// nothing, prints nothing and checks every Status. At the end it prints the tick times and the
// statuses seen, and exits 1 if the loop allocated or a call returned an error.
// Usage: control_loop <table.sptable>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <strideplan/strideplan.hpp>

// Every allocation of the program is counted here. The array and nothrow forms of operator new
// call these two by their default definitions, so they are counted too.
namespace {
std::atomic<long> g_allocs{0};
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

constexpr double kPi = 3.14159265358979323846;

// The loop: 1 kHz for 100 s, the MPC on every 10th tick (100 Hz).
constexpr int kTickHz = 1000;
constexpr int kTicks = 100000;
constexpr int kMpcTicks = 10;

// The gait: a bound of a 30 kg quadruped at 2.5 Hz (a 400-tick stride), each leg in stance for
// 0.08 s of it (duty factor 0.2), the front pair together, then the rear pair.
constexpr double kBodyMass = 30.0;     // m [kg]
constexpr int kLegs = 4;               // legs sharing the stride's impulses, one stance each
constexpr int kStrideTicks = 400;      // stride period T = 1 / 2.5 Hz [ticks]
constexpr double kStanceTime = 0.08;   // stance t_s [s], snapped to whole table steps per stride
constexpr double kForeAftRatio = 0.3;  // braking/propulsion amplitude per mean vertical force
                                       // (strideplan.profiles.FORE_AFT_RATIO)
constexpr double kPreload = 20.0;  // vertical demand at touchdown and lift-off [N]: the foot stays
                                   // pressed on the ground (contact) at the stance's ends
constexpr int kFirstTouchdown = 200;  // tick of the first touchdown
constexpr int kPlanLead = 160;        // plan() this many ticks before touchdown: mid-swing

// The body's course, slow and deterministic: a speed ramp over the run and a height oscillation
// about the middle of the table's rows.
constexpr double kSpeedStart = 1.0;     // [m/s]
constexpr double kSpeedEnd = 4.0;       // [m/s]
constexpr double kHeightPeriod = 20.0;  // [s]
constexpr double kHeightSwing = 0.3;    // amplitude as a fraction of the table's height span

constexpr int kMaxSamples = 64;  // most samples of a stance: the planner's and the rows' capacity

/// What a state estimator would report at tick n.
struct BodyState {
  double height;  // shoulder height h [m]
  double speed;   // forward speed v [m/s]
  double accel;   // forward acceleration [m/s^2]
};

BodyState body_state(const TableView& table, int n) noexcept {
  const double time = static_cast<double>(n) / kTickHz;
  const double accel = (kSpeedEnd - kSpeedStart) * kTickHz / kTicks;
  const double lo = table.height(0);
  const double hi = table.height(table.n_heights() - 1);
  return {0.5 * (lo + hi) + kHeightSwing * (hi - lo) * std::sin(2.0 * kPi * time / kHeightPeriod),
          std::clamp(kSpeedStart + accel * time, table.v_min(), table.v_max()), accel};
}

/// One planned stance: its demand, s samples dt apart, and the plan for it.
struct Stride {
  explicit Stride(Capacity cap) : plan(cap) {}
  std::array<Scalar, 2 * kMaxSamples> forces{};  // (F_x, F_y) of each sample [N], as plan() takes
  int s = 0;                                     // samples
  double dt = 0.0;                               // sample spacing dx / v [s]
  PlanResult plan;
};

/// The demanded body force of a stance at the body state `b`, as strideplan.profiles.from_gait
/// with table_dx makes it (thesis eq. 1.1, 1.2): the stance is snapped to whole table steps dx
/// (sample j at x_{k+j}, dt = dx / v), and each of the legs' stances carries 1/legs of the
/// stride's vertical impulse m g T (weight support) and of its fore-aft impulse m a T (the
/// speed ramp). Vertical: the parabola 6 tau (1 - tau) of unit mean, lifted to the preload at the
/// ends with its mean kept; fore-aft: the braking-then-propulsion cubic of zero mean plus the net.
void fill_demand(double dx, double gravity, const BodyState& b, Stride& st) noexcept {
  const int steps =
      std::clamp(static_cast<int>(std::lround(b.speed * kStanceTime / dx)), 1, kMaxSamples - 1);
  st.s = steps + 1;
  st.dt = dx / b.speed;
  const double stance = steps * st.dt;  // snapped t_s [s]
  const double period = static_cast<double>(kStrideTicks) / kTickHz;
  const double fy_mean = kBodyMass * gravity * period / (kLegs * stance);
  const double fx_mean = kBodyMass * b.accel * period / (kLegs * stance);
  const double amplitude = kForeAftRatio * fy_mean;
  for (int j = 0; j < st.s; ++j) {
    const double tau = static_cast<double>(j) / steps;
    const double p = 6.0 * tau * (1.0 - tau);  // unit parabola
    const double c = -p * (1.0 - 2.0 * tau);   // brakes (F_x < 0) first, then propels
    const auto i = static_cast<std::size_t>(2 * j);
    st.forces[i] = amplitude * c + fx_mean * p;
    st.forces[i + 1] = kPreload + (fy_mean - kPreload) * p;
  }
}

/// How often each Status came back from one kind of call, and the tick it first did.
class StatusTally {
 public:
  void record(Status s, int tick) noexcept {
    const auto i = static_cast<std::size_t>(std::clamp(-static_cast<int>(s), 0, kSlots - 1));
    if (count_[i]++ == 0) first_[i] = tick;
  }
  [[nodiscard]] long ok() const noexcept { return count_[0]; }
  [[nodiscard]] long errors() const noexcept {
    long n = 0;
    for (std::size_t i = 1; i < count_.size(); ++i) n += count_[i];
    return n;
  }
  /// "<call> N ok" and ", N x <message> (first at tick t)" for each error seen.
  void print(const char* call) const {
    std::printf("%s %ld ok", call, ok());
    for (std::size_t i = 1; i < count_.size(); ++i) {
      if (count_[i] == 0) continue;
      const auto st = static_cast<Status>(-static_cast<int>(i));
      std::printf(", %ld x %s (first at tick %d)", count_[i], to_string(st), first_[i]);
    }
  }

 private:
  static constexpr int kSlots = 64;  // -Status of every enumerator is below this
  std::array<long, kSlots> count_{};
  std::array<int, kSlots> first_{};
};

/// The leg's controller: built (and allocating) once, then tick() every millisecond. The table
/// is any TableView: a loaded file as here, or view_table() over the bytes in flash
/// (plan_embedded.cpp); it must outlive the controller.
class Controller {
 public:
  explicit Controller(const TableView& table)
      : table_(table),
        planner_(table, Capacity{table.n_positions(), kMaxSamples}),
        strides_{Stride(planner_.capacity()), Stride(planner_.capacity())},
        rows_(kMaxSamples) {}

  /// Tick n of the stride schedule: in mid-swing plan the next stance, at touchdown switch to
  /// its plan, in stance command its torques and, on MPC ticks, give the MPC its rows.
  /// noexcept, no allocation; returns whether it called plan().
  bool tick(int n) noexcept {
    const BodyState body = body_state(table_, n);
    const int phase = ((n - kFirstTouchdown) % kStrideTicks + kStrideTicks) % kStrideTicks;
    const bool plans = phase == kStrideTicks - kPlanLead;
    if (plans) plan_next(body, n);
    if (phase == 0) touchdown(n);
    if (in_stance_) stance(body, n);
    return plans;
  }

  void print_summary() const {
    std::printf(
        "plan(): %ld calls, %d feasible, %d strides on the previous plan; %d..%d samples, "
        "touchdown k %d..%d\n",
        plan_status_.ok() + plan_status_.errors(), feasible_, fallbacks_, s_range_[0], s_range_[1],
        k_range_[0], k_range_[1]);
    std::printf(
        "constraints(): %ld calls (the stance's samples still ahead), smallest slack of the "
        "planned demand %.3g N\n",
        rows_status_.ok() + rows_status_.errors(), min_slack_);
    std::printf("statuses: ");
    plan_status_.print("plan()");
    std::printf("\nstatuses: ");
    rows_status_.print("constraints()");
    std::printf("\n");
    std::printf("feedforward peaks: shoulder %.1f of %g N m, knee %.1f of %g N m\n", peak_[0],
                planner_.limits().ts_max, peak_[1], planner_.limits().tk_max);
  }
  [[nodiscard]] long errors() const noexcept {
    return plan_status_.errors() + rows_status_.errors();
  }

 private:
  // Mid-swing: the next stance's demand, planned at the present state into the stride that is
  // not in use (the one in use stays intact in case this plan is infeasible).
  void plan_next(const BodyState& body, int n) noexcept {
    Stride& next = strides_[1 - active_];
    fill_demand(table_.dx(), table_.gravity(), body, next);
    const Status st = planner_.plan(next.forces.data(), next.s, body.height, body.speed, next.plan);
    plan_status_.record(st, n);
    next_ready_ = st == Status::Ok && next.plan.feasible;
    if (!next_ready_) return;
    ++feasible_;
    s_range_ = {std::min(s_range_[0], next.s), std::max(s_range_[1], next.s)};
    k_range_ = {std::min(k_range_[0], next.plan.touchdown),
                std::max(k_range_[1], next.plan.touchdown)};
  }

  // Touchdown: the new plan takes over; without one the leg repeats the last feasible stride
  // (a real controller may also slow down), and before any it stays passive.
  void touchdown(int n) noexcept {
    if (next_ready_) {
      active_ = 1 - active_;
      next_ready_ = false;
      planned_ = true;
    } else if (planned_) {
      ++fallbacks_;
    }
    in_stance_ = planned_;
    touchdown_tick_ = n;
  }

  // Stance: the planned torques between samples as the feedforward command, and the MPC's rows.
  void stance(const BodyState& body, int n) noexcept {
    const Stride& st = strides_[active_];
    const double u = (n - touchdown_tick_) / (kTickHz * st.dt);  // samples since touchdown
    if (u > st.s - 1) {                                          // lift-off
      in_stance_ = false;
      return;
    }
    const int j = std::min(static_cast<int>(u), st.s - 2);
    const double w = u - j;
    for (std::size_t c = 0; c < 2; ++c) {
      const auto col = static_cast<Eigen::Index>(c);
      command_[c] = (1.0 - w) * st.plan.torques(j, col) + w * st.plan.torques(j + 1, col);
      peak_[c] = std::max(peak_[c], std::abs(command_[c]));
    }
    if (n % kMpcTicks == 0) mpc_rows(st, u, body, n);
  }

  // The MPC's constraints over the rest of the stance: the SDFE rows of samples j0..s-1 (at
  // x_{k+j0}, ...) at the present state, which it would load into its QP (mpc_constraints.cpp).
  // Here they are checked against the planned demand, the MPC's reference.
  void mpc_rows(const Stride& st, double u, const BodyState& body, int n) noexcept {
    const int j0 = static_cast<int>(std::ceil(u));
    const int left = st.s - j0;
    const Status s =
        planner_.constraints(st.plan.touchdown + j0, left, body.height, body.speed, rows_);
    rows_status_.record(s, n);
    if (s != Status::Ok) return;
    for (int j = 0; j < left; ++j) {
      const auto f = static_cast<std::size_t>(2 * (j0 + j));
      for (int r = 0; r < kConstraintRows; ++r) {
        const Eigen::Index row = static_cast<Eigen::Index>(kConstraintRows) * j + r;
        const double lhs = rows_.A(row, 0) * st.forces[f] + rows_.A(row, 1) * st.forces[f + 1];
        min_slack_ = std::min(min_slack_, rows_.b(row) - lhs);
      }
    }
  }

  const TableView& table_;
  Planner planner_;
  std::array<Stride, 2> strides_;  // the stance in use and the next one
  ConstraintRows rows_;
  std::size_t active_ = 0;   // index of the stride in use
  bool next_ready_ = false;  // the other stride holds a feasible plan for the next stance
  bool planned_ = false;     // some stride has been planned feasibly
  bool in_stance_ = false;
  int touchdown_tick_ = 0;
  std::array<double, 2> command_{};  // feedforward (tau_s, tau_k) to the drives [N m]
  std::array<double, 2> peak_{};     // largest |command| [N m]
  StatusTally plan_status_, rows_status_;
  int feasible_ = 0, fallbacks_ = 0;
  std::array<int, 2> s_range_{kMaxSamples, 0}, k_range_{std::numeric_limits<int>::max(), -1};
  double min_slack_ = std::numeric_limits<double>::infinity();
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: %s <table.sptable>\n", argv[0]), 2;
  // Start-up (may allocate): the table, the controller with its planner and buffers.
  EnvelopeTable table;
  if (const Status st = load_table(argv[1], table); st != Status::Ok) {
    return std::fprintf(stderr, "cannot load %s: %s\n", argv[1], to_string(st)), 1;
  }
  Controller controller(table);
  static std::array<double, kTicks> tick_us;  // each tick's time [us] (static storage)
  tick_us.fill(0.0);  // touched now, so that the loop takes no page faults on it
  int plan_ticks = 0;
  double worst_plan_us = 0.0;

  using Clock = std::chrono::steady_clock;
  const long allocs_before = g_allocs.load();
  for (int n = 0; n < kTicks; ++n) {
    // A controller waits here for its 1 ms timer (clock_nanosleep with TIMER_ABSTIME in a
    // SCHED_FIFO thread after mlockall, or an RTOS tick); this program runs the ticks back to
    // back and measures what they compute.
    const Clock::time_point t0 = Clock::now();
    const bool planned = controller.tick(n);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    tick_us[static_cast<std::size_t>(n)] = us;
    if (planned) {
      ++plan_ticks;
      worst_plan_us = std::max(worst_plan_us, us);
    }
  }
  const long allocs = g_allocs.load() - allocs_before;

  std::sort(tick_us.begin(), tick_us.end());
  const auto quantile = [](double q) {
    return tick_us[static_cast<std::size_t>(std::ceil(q * kTicks)) - 1];
  };
  std::printf("table: %d heights x %d positions; %d ticks at %d Hz (%g s), MPC every %d ticks\n",
              table.n_heights(), table.n_positions(), kTicks, kTickHz,
              static_cast<double>(kTicks) / kTickHz, kMpcTicks);
  std::printf(
      "gait: bound at %g Hz, stance %g s, %g kg body; speed %g -> %g m/s, height %.3g +- %.2g m\n",
      static_cast<double>(kTickHz) / kStrideTicks, kStanceTime, kBodyMass, kSpeedStart, kSpeedEnd,
      0.5 * (table.height(0) + table.height(table.n_heights() - 1)),
      kHeightSwing * (table.height(table.n_heights() - 1) - table.height(0)));
  controller.print_summary();
  const auto overruns =
      tick_us.end() - std::upper_bound(tick_us.begin(), tick_us.end(), 1e6 / kTickHz);
  std::printf(
      "tick [us]: median %.3f, p99 %.3f, worst %.3f (%td over the %g us period); %d ticks with "
      "plan(), worst %.3f\n",
      quantile(0.5), quantile(0.99), tick_us.back(), overruns, 1e6 / kTickHz, plan_ticks,
      worst_plan_us);
  std::printf("allocations in the loop: %ld\n", allocs);
  return allocs == 0 && controller.errors() == 0 ? 0 : 1;
}
