/// @file planner.cpp
/// The planner (thesis 5.2.3, 5.2.4). Per call: one affine map per position for (h, v) (four
/// multiply-adds per position on a height row, thanks to the load-time planner layout), then the
/// band search of the capability matrix's diagonals, four touchdowns at a time with early exit,
/// ranked by actuator effort; the torque profile and margins of the chosen stride fall out of the
/// same maps.
#include "strideplan/planner.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "detail/assert.hpp"
#include "detail/capability_access.hpp"
#include "detail/drive.hpp"
#include "detail/table_layout.hpp"
#include "planner_kernels.hpp"
#include "strideplan/table_io.hpp"

namespace strideplan {

namespace {

using detail::Limits;
using detail::Map;
using detail::ScanResult;

std::size_t padded(int n) noexcept {
  // Rounded up to 4, plus 4: a 4-wide load may start at any index < n.
  return (static_cast<std::size_t>(n > 0 ? n : 0) + 3U) / 4U * 4U + 4U;
}

bool limits_valid(const TorqueLimits& l) noexcept { return torque_limits_valid(l); }

// Workspace arrays: the map of this call (positions), the unit vectors along the leg (positions;
// written only by a call with a load limit, zero until then), then the forces (samples).
enum Slot : int { kA00 = 0, kA01, kA10, kA11, kC0, kC1, kZx, kZy, kMapSlots };
enum AxisSlot : int { kUx = kMapSlots, kUy, kWorkSlots };

// The kernels of this CPU (planner_kernels.hpp): every entry point in one table.
struct Kernels {
  decltype(&detail::kernel_base::scan) scan;
  decltype(&detail::kernel_base::fill_rows) fill_rows;
  decltype(&detail::kernel_base::stride_maps) stride_maps;
  decltype(&detail::kernel_base::load_forces) load_forces;
  decltype(&detail::kernel_base::finish) finish;
  decltype(&detail::kernel_base::torque_boxes) torque_boxes;
  decltype(&detail::kernel_base::leg_axes) leg_axes;
};
constexpr Kernels kBaseKernels{
    &detail::kernel_base::scan,        &detail::kernel_base::fill_rows,
    &detail::kernel_base::stride_maps, &detail::kernel_base::load_forces,
    &detail::kernel_base::finish,      &detail::kernel_base::torque_boxes,
    &detail::kernel_base::leg_axes};
constexpr Kernels kAvx2Kernels{
    &detail::kernel_avx2::scan,        &detail::kernel_avx2::fill_rows,
    &detail::kernel_avx2::stride_maps, &detail::kernel_avx2::load_forces,
    &detail::kernel_avx2::finish,      &detail::kernel_avx2::torque_boxes,
    &detail::kernel_avx2::leg_axes};

void mark_infeasible(PlanResult& out, int p, int s) noexcept {
  out.feasible = false;
  out.touchdown = -1;
  out.touchdown_x = 0.0;
  out.effort = 0.0;
  out.n_tests = 0;
  out.n_samples = s;
  out.n_positions = p;
}

}  // namespace

PlanResult::PlanResult(Capacity cap)
    : torques(Torques::Zero(cap.samples > 0 ? cap.samples : 0, 2)),
      margins(Eigen::VectorXd::Zero(cap.samples > 0 ? cap.samples : 0)),
      binding(static_cast<std::size_t>(cap.samples > 0 ? cap.samples : 0), Constraint::Contact),
      capability(cap),
      capacity_{cap.positions > 0 ? cap.positions : 0, cap.samples > 0 ? cap.samples : 0} {}

Planner::Planner(const TableView& table, Capacity capacity)
    : Planner(table, capacity, table.limits()) {}

Planner::Planner(const TableView& table, Capacity capacity, TorqueLimits limits)
    : table_(table),
      capacity_{capacity.positions > 0 ? capacity.positions : table.n_positions(),
                capacity.samples > 0 ? capacity.samples : 0},
      stride_(padded(capacity_.positions)),
      fstride_(padded(capacity_.samples)),
      use_avx2_(detail::kernel_avx2::available()) {
  settings_.limits_ = limits;
  settings_.limits_ok_ = limits_valid(limits);
  work_.assign(stride_ * static_cast<std::size_t>(kWorkSlots) + 8U * fstride_, 0.0);
  const std::size_t blocks = (static_cast<std::size_t>(capacity_.positions) + 3U) / 4U;
  band_.assign(blocks * static_cast<std::size_t>(detail::kBandDoublesPerBlock), 0.0);
  live_.assign(blocks, 0);
  if (table_.has_joint_rates()) bounds_.assign(4U * stride_, 0.0);
  if (table_.loaded() && !table_.has_planner_layout()) {
    layout_.assign(table_.planner_layout_size(), 0.0);
    const Status st = attach_planner_layout(table_, layout_.data(), layout_.size());
    STRIDEPLAN_ASSERT(st == Status::Ok);
    static_cast<void>(st);
  }
}

Planner::Planner(const Planner& other)
    : table_(other.table_),
      layout_(other.layout_),
      capacity_(other.capacity_),
      settings_(other.settings_),
      stride_(other.stride_),
      fstride_(other.fstride_),
      work_(other.work_),
      band_(other.band_),
      live_(other.live_),
      use_avx2_(other.use_avx2_),
      bounds_(other.bounds_) {
  // The copy reads its own layout, not the original's.
  if (!layout_.empty())
    static_cast<void>(attach_planner_layout(table_, layout_.data(), layout_.size()));
}

Planner& Planner::operator=(const Planner& other) {
  if (this != &other) *this = Planner(other);
  return *this;
}

// Member by member, then `other` is emptied: without a table (loaded() false) and with no
// capacity, every call on it returns a Status before it reads the workspace it no longer has.
// The moved layout keeps its heap buffer, so this planner's view still reads valid memory.
Planner::Planner(Planner&& other) noexcept
    : table_(other.table_),
      layout_(std::move(other.layout_)),
      capacity_(other.capacity_),
      settings_(other.settings_),
      stride_(other.stride_),
      fstride_(other.fstride_),
      work_(std::move(other.work_)),
      band_(std::move(other.band_)),
      live_(std::move(other.live_)),
      use_avx2_(other.use_avx2_),
      bounds_(std::move(other.bounds_)) {
  other.release();
}

Planner& Planner::operator=(Planner&& other) noexcept {
  if (this != &other) {
    table_ = other.table_;
    layout_ = std::move(other.layout_);
    capacity_ = other.capacity_;
    settings_ = other.settings_;
    stride_ = other.stride_;
    fstride_ = other.fstride_;
    work_ = std::move(other.work_);
    band_ = std::move(other.band_);
    live_ = std::move(other.live_);
    use_avx2_ = other.use_avx2_;
    bounds_ = std::move(other.bounds_);
    other.release();
  }
  return *this;
}

void Planner::release() noexcept {
  table_ = TableView{};
  layout_.clear();
  capacity_ = Capacity{0, 0};
  settings_ = PlannerSettings{};
  stride_ = 0;
  fstride_ = 0;
  work_.clear();
  band_.clear();
  live_.clear();
  bounds_.clear();
}

const char* Planner::kernel() const noexcept { return use_avx2_ ? "avx2" : "baseline"; }

Status Planner::set_limits(TorqueLimits limits) noexcept {
  if (!limits_valid(limits)) return Status::ErrorInvalidArgument;
  settings_.limits_ = limits;
  settings_.limits_ok_ = true;
  return Status::Ok;
}

void Planner::reset_limits() noexcept {
  settings_.limits_ = table_.limits();
  settings_.limits_ok_ = limits_valid(settings_.limits_);
}

bool Planner::supply_usable(const PlannerSettings& st) const noexcept {
  return !st.supply_on_ || (table_.has_joint_rates() && bounds_.size() >= 4U * stride_);
}

Status Planner::set_supply(const Supply& supply) noexcept {
  if (!table_.has_joint_rates() || bounds_.size() < 4U * stride_) {
    return Status::ErrorTableNoJointRates;
  }
  detail::DriveBounds s, k;
  const Status st = supply_bounds(supply, table_.limits(), s, k);
  if (st != Status::Ok) return st;
  settings_.supply_ = supply;
  detail::store_drive_bounds(s, settings_.drive_[0]);
  detail::store_drive_bounds(k, settings_.drive_[1]);
  settings_.supply_on_ = true;
  return Status::Ok;
}

void Planner::clear_supply() noexcept { settings_.supply_on_ = false; }

Status Planner::set_load_limit(Scalar load) noexcept {
  if (!std::isfinite(load) || !(load > 0.0)) return Status::ErrorLoadInvalid;
  settings_.load_max_ = load;
  return Status::Ok;
}

void Planner::clear_load_limit() noexcept {
  settings_.load_max_ = std::numeric_limits<Scalar>::infinity();
}

// The torque interval of each position at speed v (detail/stride_map.hpp's rate_interval): joint
// rates qd = g v from the (blended) rate rows, within the torque limits in use.
void Planner::build_supply(const HeightBlend& hb, Scalar v, int p,
                           const PlannerSettings& st) noexcept {
  const TableView& t = table_;
  const Kernels& K = use_avx2_ ? kAvx2Kernels : kBaseKernels;
  const Scalar wb = hb.w;
  const Scalar wa = 1.0 - wb;
  const Scalar* const lo = detail::TableRows::array(t, hb.row, 0);
  const Scalar* const hi = hb.w == 0.0 ? nullptr : detail::TableRows::array(t, hb.row + 1, 0);
  K.torque_boxes(lo, hi, detail::TableRows::stride(t), wa, wb, v,
                 detail::drive_bounds(st.drive_[0]), detail::drive_bounds(st.drive_[1]),
                 st.limits_.ts_max, st.limits_.tk_max, bounds_.data(), stride_, p);
}

Status Planner::plan(const Eigen::Ref<const Forces>& forces, Scalar height, Scalar velocity,
                     PlanResult& out, const PlanOptions& opt) noexcept {
  return plan_strided(forces.data(), forces.rows(), forces.outerStride(), height, velocity,
                      settings_, out, opt);
}

Status Planner::plan(const Scalar* forces, int s, Scalar height, Scalar velocity, PlanResult& out,
                     const PlanOptions& opt) noexcept {
  return plan_strided(forces, s, 2, height, velocity, settings_, out, opt);
}

Status Planner::plan(const Eigen::Ref<const Forces>& forces, Scalar height, Scalar velocity,
                     const PlannerSettings& settings, PlanResult& out,
                     const PlanOptions& opt) noexcept {
  return plan_strided(forces.data(), forces.rows(), forces.outerStride(), height, velocity,
                      settings, out, opt);
}

// The maps of this call (detail/stride_map.hpp) into the workspace; on a row A is the table's
// Tinv itself.
void Planner::build_maps(const HeightBlend& hb, Scalar v2, int p) noexcept {
  const TableView& t = table_;
  Scalar* const w = work_.data();
  const Kernels& K = use_avx2_ ? kAvx2Kernels : kBaseKernels;
  const Scalar wb = hb.w;
  const Scalar wa = 1.0 - wb;
  const std::size_t rs = detail::TableRows::stride(t);
  const Scalar* const lo = detail::TableRows::array(t, hb.row, 0);
  const Scalar* const hi = hb.w == 0.0 ? nullptr : detail::TableRows::array(t, hb.row + 1, 0);
  K.stride_maps(lo, hi, rs, wa, wb, v2, w, stride_, p);
  const Scalar* const a = hi == nullptr ? lo + static_cast<std::size_t>(detail::kRowT00) * rs : w;
  const std::size_t as = hi == nullptr ? rs : stride_;
  for (int k = 0; k < 4; ++k) map_[kA00 + k] = a + static_cast<std::size_t>(k) * as;
  for (int k = kC0; k < kMapSlots; ++k) map_[k] = w + static_cast<std::size_t>(k) * stride_;
}

Status Planner::plan_strided(const Scalar* forces, Eigen::Index s_in, Eigen::Index stride,
                             Scalar height, Scalar velocity, const PlannerSettings& st,
                             PlanResult& out, const PlanOptions& opt) noexcept {
  const TableView& t = table_;
  // Input checks, in the documented order.
  if (!t.loaded()) {
    mark_infeasible(out, 0, 0);
    return Status::ErrorNoTable;
  }
  const int p = t.n_positions();
  const Capacity oc = out.capacity();
  if (oc.positions < capacity_.positions || oc.samples < capacity_.samples ||
      out.torques.rows() < capacity_.samples || out.margins.size() < capacity_.samples ||
      out.binding.size() < static_cast<std::size_t>(capacity_.samples) ||
      out.capability.storage() < static_cast<std::size_t>(capacity_.positions) *
                                     static_cast<std::size_t>(capacity_.samples) ||
      out.capability.band_storage() < static_cast<std::size_t>(capacity_.positions)) {
    mark_infeasible(out, 0, 0);
    return Status::ErrorResultCapacity;
  }
  if (s_in <= 0) {
    mark_infeasible(out, p, 0);
    return Status::ErrorEmptyProfile;
  }
  if (s_in > capacity_.samples || p > capacity_.positions) {
    mark_infeasible(out, p, 0);
    return Status::ErrorCapacity;
  }
  const int s = static_cast<int>(s_in);
  mark_infeasible(out, p, s);
  if (s > p) return Status::ErrorTooManySamples;
  HeightBlend hb;
  if (t.locate_height(height, hb) != Status::Ok) return Status::ErrorHeightOutOfRange;
  // A speed so small that the sample interval dx / v overflows (dt = inf) is out of range too.
  if (!std::isfinite(velocity) || !(velocity > 0.0) || velocity < t.v_min() ||
      velocity > t.v_max() || !std::isfinite(t.dx() / velocity)) {
    return Status::ErrorVelocityOutOfRange;
  }
  if (forces == nullptr) return Status::ErrorInvalidArgument;
  Scalar* const w = work_.data();
  Scalar* __restrict fx = w + kWorkSlots * stride_;
  Scalar* __restrict fy = fx + fstride_;
  // Copy, finiteness, and the sample of largest demanded force (the peak of the stride, where
  // the envelope binds: tested first, it fails most touchdowns at once).
  const Kernels& K = use_avx2_ ? kAvx2Kernels : kBaseKernels;
  int peak = 0;
  if (!K.load_forces(forces, s, static_cast<std::ptrdiff_t>(stride), fx, fy, &peak)) {
    return Status::ErrorNonFiniteForce;
  }
  if (!supply_usable(st)) return Status::ErrorTableNoJointRates;
  if (!st.limits_ok_) return Status::ErrorInvalidArgument;

  build_maps(hb, velocity * velocity, p);
  const Map m{map_[kA00], map_[kA01], map_[kA10], map_[kA11],
              map_[kC0],  map_[kC1],  map_[kZx],  map_[kZy]};
  const Scalar tsm = st.limits_.ts_max;
  const Scalar tkm = st.limits_.tk_max;
  const Scalar mu = t.mu();
  Limits L{tsm, tkm, mu, 1.0 / (tsm * tsm), 1.0 / (tkm * tkm)};
  L.load_max = st.load_max_;
  // The load row's direction at each position: the stance state (x_i, h) the table stores (no
  // table column), once per call with a limit. Without one the arrays keep zeros or an earlier
  // call's unit vectors, which every test reads alike (`u . d <= +inf`, planner_kernels.hpp).
  Scalar* const ux = w + kUx * stride_;
  Scalar* const uy = w + kUy * stride_;
  if (L.load_max < std::numeric_limits<Scalar>::infinity()) {
    K.leg_axes(t.x0(), t.dx(), height, ux, uy, p);
  }
  L.ux = ux;
  L.uy = uy;
  if (st.supply_on_) {
    build_supply(hb, velocity, p, st);
    L.ts_lo = bounds_.data();
    L.ts_hi = L.ts_lo + stride_;
    L.tk_lo = L.ts_hi + stride_;
    L.tk_hi = L.tk_lo + stride_;
  }

  CapabilityMatrix& R = out.capability;
  ScanResult res;
  Scalar* const band = band_.data();
  int* const live = live_.data();
  if (opt.full_capability) {
    // Every entry of R, row by row, then the same band search as the fast path (identical
    // arithmetic, so R and the choice agree entry for entry).
    detail::CapabilityAccess::reset_rows(R, p, s);
    K.fill_rows(m, p, s, fx, fy, L, detail::CapabilityAccess::rows(R));
    res = K.scan(m, p, s, fx, fy, L, nullptr, peak, band, live);
    res.tests += static_cast<std::int64_t>(p) * s;
  } else {
    // The search's record (samples passed per touchdown): R's entries follow from it.
    detail::CapabilityAccess::reset_band(R, p, s, peak);
    res = K.scan(m, p, s, fx, fy, L, detail::CapabilityAccess::band_passed(R), peak, band, live);
  }
  out.n_tests = res.tests;
  if (res.best < 0) return Status::Ok;

  // Torque profile (thesis 5.2.4), effort, margins and binding constraints of the chosen stride.
  const int best = res.best;
  out.feasible = true;
  out.touchdown = best;
  out.touchdown_x = t.x(best);
  const Scalar effort = K.finish(m, best, s, fx, fy, L, fy + fstride_, out.torques.data(),
                                 out.margins.data(), out.binding.data());
  out.effort = effort;
  STRIDEPLAN_ASSERT(std::isfinite(effort));
  return Status::Ok;
}

}  // namespace strideplan
