/// @file table_oracle.hpp
/// The table targets' check of one input (fuzz_table.cpp, fuzz_table_checked.cpp): the bytes go
/// through the public readers, `load_table_from_memory` (a copy) and `view_table` (in place), and
/// whatever loads is planned on. Bytes after the header's file_size, which both readers ignore
/// (tables/README.md), choose the plan demand, so one input is a table and a stride together.
///
/// Invariants (each a documented promise; a broken one aborts, a finding):
/// - the two readers return the same Status for the same bytes (table_io.hpp: "same order with
///   the same Status"), and a failed read leaves the output empty;
/// - an Ok status is one of the documented outcomes; a table read is Ok or one of the table
///   errors;
/// - planners over the loaded table, over the view (layout built by the planner) and over the
///   view with a caller-owned layout (attach_planner_layout) return the same bits;
/// - the fast band search and PlanOptions::full_capability choose the same touchdown and effort;
/// - a feasible plan has a touchdown k with k + s <= p, a finite effort, finite torques and
///   margins, and every entry of its diagonal Feasible; an error leaves the result infeasible;
/// - on a table with joint rates (format version 2), a supply limit only narrows the torque
///   intervals: the same Status, every entry Feasible with it is Feasible without it, and a
///   feasible supply-limited plan is finite.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_input.hpp"
#include "strideplan/planner.hpp"
#include "strideplan/table_io.hpp"

namespace spfuzz {

/// One plan request decoded from the bytes after file_size (defaults when there are none).
struct Demand {
  int s = 0;
  double height = 0.0;
  double velocity = 0.0;
  bool set_limits = false;
  strideplan::TorqueLimits limits{};
  std::vector<double> forces;  // s rows of (F_x, F_y)
};

/// Most force samples a target plans (the planners' capacity).
inline constexpr int kMaxSamples = 48;

/// The demand: a flag byte, then the sample count, height, speed, optional torque limits and the
/// forces. Heights and speeds are fractions of the table's ranges unless a flag asks for raw
/// binary64 values (then out-of-range and non-finite ones are tested too).
inline Demand decode_demand(const strideplan::TableView& t, const std::uint8_t* tail,
                            std::size_t n) {
  Reader r(tail, n);
  Demand d;
  const int p = t.n_positions();
  const double h0 = t.height(0);
  const double h1 = t.height(t.n_heights() - 1);
  const double v0 = std::max(t.v_min(), 1e-3 * t.v_max());
  if (r.empty()) {
    // A half-sine vertical force with a forward push over 8 samples (or P): a stride.
    d.s = std::min(p, 8);
    d.height = 0.5 * (h0 + h1);
    d.velocity = 0.5 * (v0 + t.v_max());
    for (int j = 0; j < d.s; ++j) {
      const double ph = (j + 0.5) / d.s;
      d.forces.push_back(20.0 * std::cos(3.141592653589793 * ph));
      d.forces.push_back(150.0 * std::sin(3.141592653589793 * ph));
    }
    return d;
  }
  const std::uint8_t flags = r.u8();
  d.s = (flags & 0x01U) != 0 ? static_cast<int>(r.u32()) : 1 + r.u8() % std::min(p, kMaxSamples);
  d.height = (flags & 0x02U) != 0 ? r.f64() : h0 + (h1 - h0) * r.unit();
  d.velocity = (flags & 0x04U) != 0 ? r.f64() : v0 + (t.v_max() - v0) * r.unit();
  if ((flags & 0x08U) != 0) {
    d.set_limits = true;
    d.limits.ts_max = r.num(100.0);
    d.limits.tk_max = r.num(300.0);
  }
  const double scale = (flags & 0x10U) != 0 ? r.f64() : 50.0 + 950.0 * r.unit();
  const int rows = std::clamp(d.s, 0, kMaxSamples);
  for (int j = 0; j < 2 * rows; ++j) d.forces.push_back(r.num(scale));
  return d;
}

/// True for the statuses plan() documents.
inline bool plan_status_documented(strideplan::Status st) {
  using strideplan::Status;
  switch (st) {
    case Status::Ok:
    case Status::ErrorNoTable:
    case Status::ErrorResultCapacity:
    case Status::ErrorEmptyProfile:
    case Status::ErrorCapacity:
    case Status::ErrorTooManySamples:
    case Status::ErrorHeightOutOfRange:
    case Status::ErrorVelocityOutOfRange:
    case Status::ErrorNonFiniteForce:
    case Status::ErrorInvalidArgument:
      return true;
    default:
      return false;
  }
}

/// The same outcome, bit for bit.
inline bool same_plan(const strideplan::PlanResult& a, const strideplan::PlanResult& b) {
  if (a.feasible != b.feasible || a.touchdown != b.touchdown || a.n_samples != b.n_samples ||
      a.n_positions != b.n_positions || bits(a.effort) != bits(b.effort) ||
      bits(a.touchdown_x) != bits(b.touchdown_x) || a.n_tests != b.n_tests) {
    return false;
  }
  if (!a.feasible) return true;
  for (int j = 0; j < a.n_samples; ++j) {
    const auto u = static_cast<std::size_t>(j);
    if (bits(a.torques(j, 0)) != bits(b.torques(j, 0)) ||
        bits(a.torques(j, 1)) != bits(b.torques(j, 1)) ||
        bits(a.margins[j]) != bits(b.margins[j]) || a.binding[u] != b.binding[u]) {
      return false;
    }
  }
  return true;
}

/// The supply invariant of the file comment: HT05001-like drives (thesis Table 3.3) on a 48 V
/// bus, their current limits at half the torque limits in use (a valid supply for any table).
inline void check_supply(const strideplan::TableView& view, const strideplan::Capacity& cap,
                         const Demand& d, const strideplan::PlanResult& plain) {
  using strideplan::Capability;
  using strideplan::Status;
  strideplan::Planner limited(view, cap);
  if (d.set_limits) {  // as the planners of check_plans: refused limits leave the table's
    const Status a = limited.set_limits(d.limits);
    FUZZ_CHECK(a == Status::Ok || a == Status::ErrorInvalidArgument);
  }
  const strideplan::TorqueLimits lim = limited.limits();
  strideplan::Supply sup;
  sup.bus_voltage = 48.0;
  sup.shoulder = {0.334, 0.334, 0.791, 1.0, 0.5 * lim.ts_max / 0.334, 0.0};
  sup.knee = {0.334, 0.334, 0.791, 5.8, 0.5 * lim.tk_max / (5.8 * 0.334), 0.0};
  // A refused supply is a documented status (e.g. drive constants the limits in use make
  // invalid); the invariant below is about supplies the planner accepts.
  const Status sst = limited.set_supply(sup);
  FUZZ_CHECK(sst == Status::Ok || sst == Status::ErrorSupplyInvalid ||
             sst == Status::ErrorSupplyCurrent);
  if (sst != Status::Ok) return;
  strideplan::PlanOptions opt;
  opt.full_capability = true;
  strideplan::PlanResult r(cap);
  FUZZ_CHECK(limited.plan(d.forces.data(), d.s, d.height, d.velocity, r, opt) == Status::Ok);
  for (int i = 0; i < plain.n_positions; ++i) {
    for (int j = 0; j < d.s; ++j) {
      if (r.capability.at(i, j) == Capability::Feasible) {
        FUZZ_CHECK(plain.capability.at(i, j) == Capability::Feasible);
      }
    }
  }
  if (!r.feasible) return;
  FUZZ_CHECK(std::isfinite(r.effort) && r.capability.diagonal_feasible(r.touchdown));
  for (int j = 0; j < d.s; ++j) {
    FUZZ_CHECK(std::isfinite(r.torques(j, 0)) && std::isfinite(r.torques(j, 1)));
  }
}

/// Plan `d` on three planners over the same table (see the file comment) and check the result.
inline void check_plans(const strideplan::EnvelopeTable& table, const strideplan::TableView& view,
                        const Demand& d) {
  using strideplan::Capacity;
  using strideplan::PlanOptions;
  using strideplan::PlanResult;
  using strideplan::Status;
  const Capacity cap{table.n_positions(), kMaxSamples};
  strideplan::Planner on_table(table.view(), cap);
  strideplan::Planner on_view(view, cap);
  strideplan::TableView attached = view;
  std::vector<strideplan::Scalar> layout(view.planner_layout_size());
  FUZZ_CHECK(strideplan::attach_planner_layout(attached, layout.data(), layout.size()) ==
             Status::Ok);
  strideplan::Planner on_attached(attached, cap);
  if (d.set_limits) {
    const Status a = on_table.set_limits(d.limits);
    FUZZ_CHECK(on_view.set_limits(d.limits) == a && on_attached.set_limits(d.limits) == a);
    const bool ok = std::isfinite(d.limits.ts_max) && std::isfinite(d.limits.tk_max) &&
                    d.limits.ts_max > 0.0 && d.limits.tk_max > 0.0;
    // Accepted limits are finite and positive (a narrower accepted range is allowed).
    FUZZ_CHECK(a == Status::ErrorInvalidArgument || (a == Status::Ok && ok));
  }
  PlanResult r1(cap), r2(cap), r3(cap), full(cap);
  // decode_demand holds min(s, kMaxSamples) rows: plan() reads them only for 1 <= s <= capacity.
  const double* fp = d.forces.data();
  const int sp = d.s;
  const Status st = on_table.plan(fp, sp, d.height, d.velocity, r1);
  FUZZ_CHECK(plan_status_documented(st));
  FUZZ_CHECK(on_view.plan(fp, sp, d.height, d.velocity, r2) == st);
  FUZZ_CHECK(on_attached.plan(fp, sp, d.height, d.velocity, r3) == st);
  FUZZ_CHECK(same_plan(r1, r2) && same_plan(r1, r3));
  PlanOptions opt;
  opt.full_capability = true;
  FUZZ_CHECK(on_table.plan(fp, sp, d.height, d.velocity, full, opt) == st);
  FUZZ_CHECK(full.feasible == r1.feasible && full.touchdown == r1.touchdown &&
             bits(full.effort) == bits(r1.effort));
  if (st != Status::Ok) {
    FUZZ_CHECK(!r1.feasible && r1.touchdown == -1);
    return;
  }
  FUZZ_CHECK(r1.n_samples == sp && r1.n_positions == table.n_positions());
  if (view.has_joint_rates()) check_supply(view, cap, d, full);
  if (!r1.feasible) {
    FUZZ_CHECK(r1.touchdown == -1);
    for (int k = 0; k + sp <= r1.n_positions; ++k)
      FUZZ_CHECK(!full.capability.diagonal_feasible(k));
    return;
  }
  FUZZ_CHECK(r1.touchdown >= 0 && r1.touchdown + sp <= r1.n_positions);
  FUZZ_CHECK(std::isfinite(r1.effort));
  FUZZ_CHECK(full.capability.diagonal_feasible(r1.touchdown));
  FUZZ_CHECK(r1.capability.diagonal_feasible(r1.touchdown));
  for (int j = 0; j < sp; ++j) {
    FUZZ_CHECK(std::isfinite(r1.torques(j, 0)) && std::isfinite(r1.torques(j, 1)));
    FUZZ_CHECK(std::isfinite(r1.margins[j]));
  }
}

/// Read `data` both ways, compare the verdicts and the tables, and plan on what loads.
inline void check_table_bytes(const std::uint8_t* data, std::size_t size) {
  using strideplan::Status;
  strideplan::EnvelopeTable table;
  const Status st = strideplan::load_table_from_memory(data, size, table);
  // view_table needs 8-byte alignment: an aligned copy (the fuzzer's buffer need not be).
  std::vector<std::uint64_t> aligned((size + 7) / 8 + 1, 0);
  if (size > 0) std::memcpy(aligned.data(), data, size);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(aligned.data());
  strideplan::TableView view;
  FUZZ_CHECK(strideplan::view_table(bytes, size, view) == st);
  if (st != Status::Ok) {
    FUZZ_CHECK(st == Status::ErrorTableMagic || st == Status::ErrorTableVersion ||
               st == Status::ErrorTableTruncated || st == Status::ErrorTableChecksum ||
               st == Status::ErrorTableShape || st == Status::ErrorTableNonFinite ||
               st == Status::ErrorFileIO);
    FUZZ_CHECK(!table.loaded() && !view.loaded());
    return;
  }
  // A view one byte off its alignment is refused, whatever the bytes.
  std::vector<std::uint64_t> shifted((size + 7) / 8 + 2, 0);
  auto* odd = reinterpret_cast<std::uint8_t*>(shifted.data()) + 1;
  std::memcpy(odd, data, size);
  strideplan::TableView misaligned;
  FUZZ_CHECK(strideplan::view_table(odd, size, misaligned) == Status::ErrorTableMisaligned);

  FUZZ_CHECK(table.loaded() && view.loaded());
  FUZZ_CHECK(table.n_heights() == view.n_heights() && table.n_positions() == view.n_positions());
  FUZZ_CHECK(table.file_size() == view.file_size() && table.file_size() <= size);
  FUZZ_CHECK(std::memcmp(table.bytes(), view.bytes(), view.file_size()) == 0);
  FUZZ_CHECK(table.leg_json_size() == view.leg_json_size() &&
             table.leg_json() == std::string(view.leg_json_data(), view.leg_json_size()));
  const auto cells = static_cast<std::size_t>(view.n_heights()) *
                     static_cast<std::size_t>(view.n_positions()) * strideplan::kCellCoeffs;
  FUZZ_CHECK(std::memcmp(table.coeffs(), view.coeffs(), cells * sizeof(double)) == 0);
  for (int r = 0; r < view.n_heights(); ++r) {
    FUZZ_CHECK(std::isfinite(view.height(r)) && (r == 0 || view.height(r) > view.height(r - 1)));
  }
  FUZZ_CHECK(view.dx() > 0.0 && view.v_min() >= 0.0 && view.v_min() <= view.v_max());
  FUZZ_CHECK(view.ts_max() > 0.0 && view.tk_max() > 0.0 && view.mu() > 0.0);
  check_plans(table, view, decode_demand(view, data + view.file_size(), size - view.file_size()));
}

}  // namespace spfuzz
