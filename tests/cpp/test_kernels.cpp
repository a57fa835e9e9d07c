// The AVX2 and baseline planner kernels decide every capability entry identically and choose
// the same touchdown (they compile one source; the dispatch must never change a plan).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "../../cpp/src/detail/capability_access.hpp"
#include "../../cpp/src/planner_kernels.hpp"
#include "strideplan/capability.hpp"
#include "strideplan/envelope.hpp"

using strideplan::Scalar;
namespace k = strideplan::detail;

TEST_CASE("avx2 and baseline kernels agree on random maps and demands") {
  std::printf("avx2 kernel available on this CPU: %s\n",
              k::kernel_avx2::available() ? "yes" : "no");
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<Scalar> u(-1.0, 1.0);
  int feasible = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int p = 8 + static_cast<int>(rng() % 60);
    const int s = 1 + static_cast<int>(rng() % static_cast<unsigned>(p));
    const std::size_t n = static_cast<std::size_t>(p) + 8;
    std::vector<Scalar> a(8 * n), fx(static_cast<std::size_t>(s) + 8, 0.0), fy(fx.size(), 0.0);
    std::vector<Scalar> ux(n), uy(n);  // unit vectors along the leg, up to 45 deg from vertical
    for (std::size_t i = 0; i < n; ++i) {
      a[0 * n + i] = 0.05 * u(rng);  // Tinv rows [m]
      a[1 * n + i] = -0.2 + 0.05 * u(rng);
      a[2 * n + i] = 0.2 * u(rng);
      a[3 * n + i] = -0.3 + 0.1 * u(rng);
      a[4 * n + i] = 5.0 * u(rng);  // torque offsets [N m]
      a[5 * n + i] = 20.0 * u(rng);
      a[6 * n + i] = 10.0 * u(rng);  // F_zf [N]
      a[7 * n + i] = -5.0 + 10.0 * u(rng);
      const Scalar angle = 0.785 * u(rng);
      ux[i] = std::sin(angle);
      uy[i] = std::cos(angle);
    }
    for (int j = 0; j < s; ++j) {
      const Scalar t = (j + 0.5) / s;
      fx[static_cast<std::size_t>(j)] = 60.0 * u(rng);
      fy[static_cast<std::size_t>(j)] = 400.0 * t * (1.0 - t) * (1.0 + 0.3 * u(rng)) + 5.0;
    }
    const k::Map m{&a[0], &a[n], &a[2 * n], &a[3 * n], &a[4 * n], &a[5 * n], &a[6 * n], &a[7 * n]};
    k::Limits L{23.2, 134.56, 0.9, 1.0 / (23.2 * 23.2), 1.0 / (134.56 * 134.56)};
    // Every other trial with a load limit along the leg, within the demands' axial forces.
    if (trial % 2 == 1) L.load_max = 60.0 + 60.0 * (1.0 + u(rng));
    L.ux = ux.data();
    L.uy = uy.data();
    const std::size_t cells = static_cast<std::size_t>(p) * static_cast<std::size_t>(s);
    std::vector<std::uint8_t> r_base(cells, 2), r_avx(cells, 2);
    // The test order: `peak` first, then the others in order (the planner's peak is the sample
    // of largest force; any sample here).
    std::vector<int> order(static_cast<std::size_t>(s));
    for (int j = 0; j < s; ++j) order[static_cast<std::size_t>(j)] = j;
    const int peak = static_cast<int>(rng() % static_cast<unsigned>(s));
    order.erase(order.begin() + peak);
    order.insert(order.begin(), peak);
    const std::size_t blocks = static_cast<std::size_t>(p - s + 4) / 4;
    std::vector<Scalar> band(blocks * k::kBandDoublesPerBlock, -7.0);
    std::vector<int> live(blocks, -1);
    const int ntd = p - s + 1;
    std::vector<std::int32_t> passed_b(static_cast<std::size_t>(ntd), -1), passed_v = passed_b;
    const k::ScanResult b = k::kernel_base::scan(m, p, s, fx.data(), fy.data(), L, passed_b.data(),
                                                 peak, band.data(), live.data());
    const k::ScanResult v = k::kernel_avx2::scan(m, p, s, fx.data(), fy.data(), L, passed_v.data(),
                                                 peak, band.data(), live.data());
    REQUIRE(b.best == v.best);
    REQUIRE(b.tests == v.tests);
    REQUIRE(passed_b == passed_v);
    // The entries R derives from the record (CapabilityLayout::Band).
    strideplan::CapabilityMatrix cm(strideplan::Capacity{p, s});
    k::CapabilityAccess::reset_band(cm, p, s, peak);
    std::copy(passed_b.begin(), passed_b.end(), k::CapabilityAccess::band_passed(cm));
    // Against a scalar brute force: the feasible touchdowns, the smallest summed term (in the
    // same order: ties and rounding alike), every decided entry, the count of decided entries.
    int best = -1;
    Scalar best_term = 0.0;
    std::int64_t decided = 0;
    for (int td = 0; td + s <= p; ++td) {
      bool alive = true;
      Scalar sum = 0.0;
      int passed = 0;
      for (int t = 0; t < s && alive; ++t) {
        const int j = order[static_cast<std::size_t>(t)];
        const int i = td + j;
        const Scalar ts = m.a00[i] * fx[static_cast<std::size_t>(j)] +
                          m.a01[i] * fy[static_cast<std::size_t>(j)] + m.c0[i];
        const Scalar tk = m.a10[i] * fx[static_cast<std::size_t>(j)] +
                          m.a11[i] * fy[static_cast<std::size_t>(j)] + m.c1[i];
        const Scalar dx = fx[static_cast<std::size_t>(j)] - m.zx[i];
        const Scalar dy = fy[static_cast<std::size_t>(j)] - m.zy[i];
        const bool ok = std::abs(ts) <= L.tsm && std::abs(tk) <= L.tkm && dy > 0.0 &&
                        std::abs(dx) <= L.mu * dy && L.ux[i] * dx + L.uy[i] * dy <= L.load_max;
        ++decided;
        REQUIRE(cm.at(td + j, j) ==
                (ok ? strideplan::Capability::Feasible : strideplan::Capability::Infeasible));
        alive = ok;
        sum += ts * ts * L.its2 + tk * tk * L.itk2;
        passed += ok ? 1 : 0;
      }
      REQUIRE(passed_b[static_cast<std::size_t>(td)] == passed);
      if (alive && (best < 0 || sum < best_term)) {
        best = td;
        best_term = sum;
      }
    }
    REQUIRE(b.best == best);
    REQUIRE(b.tests == decided);
    std::int64_t evaluated = 0;
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < s; ++j) evaluated += cm.at(i, j) != strideplan::Capability::NotEvaluated;
    }
    REQUIRE(evaluated == decided);  // the rest are NotEvaluated
    k::kernel_base::fill_rows(m, p, s, fx.data(), fy.data(), L, r_base.data());
    k::kernel_avx2::fill_rows(m, p, s, fx.data(), fy.data(), L, r_avx.data());
    REQUIRE(r_base == r_avx);
    // Every entry of R against the scalar decision (with and without a load limit: the kernels
    // have a body for each).
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < s; ++j) {
        const std::size_t ju = static_cast<std::size_t>(j);
        const Scalar ts = m.a00[i] * fx[ju] + m.a01[i] * fy[ju] + m.c0[i];
        const Scalar tk = m.a10[i] * fx[ju] + m.a11[i] * fy[ju] + m.c1[i];
        const Scalar dx = fx[ju] - m.zx[i];
        const Scalar dy = fy[ju] - m.zy[i];
        const bool ok = std::abs(ts) <= L.tsm && std::abs(tk) <= L.tkm && dy > 0.0 &&
                        std::abs(dx) <= L.mu * dy && L.ux[i] * dx + L.uy[i] * dy <= L.load_max;
        REQUIRE(r_base[static_cast<std::size_t>(i) * static_cast<std::size_t>(s) + ju] ==
                (ok ? 1 : 0));
      }
    }
    feasible += b.best >= 0 ? 1 : 0;
    // The output stage of any touchdown: same bits on both kernels, and the scalar expressions
    // (torques, margins with their binding constraint in Envelope::margin's order, effort).
    const int td = static_cast<int>(rng() % static_cast<unsigned>(p - s + 1));
    const std::size_t su = static_cast<std::size_t>(s);
    const std::size_t pad = (su + 3) / 4 * 4 + 4;
    std::vector<Scalar> scratch(4 * pad), tq_b(2 * su), tq_v(2 * su), mg_b(su), mg_v(su);
    std::vector<strideplan::Constraint> bd_b(su), bd_v(su);
    const Scalar e_b = k::kernel_base::finish(m, td, s, fx.data(), fy.data(), L, scratch.data(),
                                              tq_b.data(), mg_b.data(), bd_b.data());
    const Scalar e_v = k::kernel_avx2::finish(m, td, s, fx.data(), fy.data(), L, scratch.data(),
                                              tq_v.data(), mg_v.data(), bd_v.data());
    REQUIRE(e_b == e_v);
    REQUIRE(tq_b == tq_v);
    REQUIRE(mg_b == mg_v);
    REQUIRE(bd_b == bd_v);
    Scalar effort = 0.0;
    for (int j = 0; j < s; ++j) {
      const std::size_t ju = static_cast<std::size_t>(j);
      const int i = td + j;
      const Scalar ts = m.a00[i] * fx[ju] + m.a01[i] * fy[ju] + m.c0[i];
      const Scalar tk = m.a10[i] * fx[ju] + m.a11[i] * fy[ju] + m.c1[i];
      REQUIRE(tq_b[2 * ju] == ts);
      REQUIRE(tq_b[2 * ju + 1] == tk);
      effort += 1.0 - 0.5 * (ts * ts * L.its2 + tk * tk * L.itk2);
      const Scalar dy = fy[ju] - m.zy[i];
      const Scalar dx = fx[ju] - m.zx[i];
      const Scalar cand[5] = {
          (L.tsm - std::abs(ts)) / std::sqrt(m.a00[i] * m.a00[i] + m.a01[i] * m.a01[i]),
          (L.tkm - std::abs(tk)) / std::sqrt(m.a10[i] * m.a10[i] + m.a11[i] * m.a11[i]), dy,
          (L.mu * dy - std::abs(dx)) / std::sqrt(1.0 + L.mu * L.mu),
          L.load_max - (L.ux[i] * dx + L.uy[i] * dy)};
      int arg = 0;
      for (int c = 1; c < 5; ++c) arg = cand[c] < cand[arg] ? c : arg;
      REQUIRE(static_cast<int>(bd_b[ju]) ==
              (arg == 4 ? static_cast<int>(strideplan::Constraint::Load) : arg));
      REQUIRE(mg_b[ju] == doctest::Approx(cand[arg]).epsilon(1e-14).scale(1.0));
    }
    REQUIRE(e_b == doctest::Approx(effort).epsilon(1e-13));
    // The input pass: finiteness and the first sample of largest |F|.
    std::vector<Scalar> rows(2 * su), gx(su + 4, -1.0), gy(su + 4, -1.0);
    for (std::size_t j = 0; j < su; ++j) {
      rows[2 * j] = fx[j];
      rows[2 * j + 1] = fy[j];
    }
    if (trial % 3 == 0) rows[2 * (rng() % su)] = rows[1];  // ties
    int ref_peak = 0;
    for (std::size_t j = 1; j < su; ++j) {
      const Scalar f2 = rows[2 * j] * rows[2 * j] + rows[2 * j + 1] * rows[2 * j + 1];
      const Scalar g2 = rows[2 * static_cast<std::size_t>(ref_peak)] *
                            rows[2 * static_cast<std::size_t>(ref_peak)] +
                        rows[2 * static_cast<std::size_t>(ref_peak) + 1] *
                            rows[2 * static_cast<std::size_t>(ref_peak) + 1];
      if (f2 > g2) ref_peak = static_cast<int>(j);
    }
    int peak_b = -1, peak_v = -1;
    REQUIRE(k::kernel_base::load_forces(rows.data(), s, 2, gx.data(), gy.data(), &peak_b));
    REQUIRE(k::kernel_avx2::load_forces(rows.data(), s, 2, gx.data(), gy.data(), &peak_v));
    REQUIRE(peak_b == ref_peak);
    REQUIRE(peak_v == ref_peak);
    REQUIRE(gx[su] == 0.0);  // padding
    rows[2 * (rng() % su) + (trial & 1)] = trial % 2 ? std::nan("") : -INFINITY;
    REQUIRE_FALSE(k::kernel_base::load_forces(rows.data(), s, 2, gx.data(), gy.data(), &peak_b));
    REQUIRE_FALSE(k::kernel_avx2::load_forces(rows.data(), s, 2, gx.data(), gy.data(), &peak_v));
  }
  CHECK(feasible > 100);  // the comparison covers feasible and infeasible demands
  CHECK(feasible < 2900);
}

TEST_CASE("leg_axes gives leg_axis's bits at every position, on both kernels") {
  // The planner's per-call axes (four positions per vector) against the library's scalar
  // leg_axis at x_i = x0 + i dx (TableView::x's expression), bit for bit, padding lanes finite.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<Scalar> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int p = 1 + static_cast<int>(rng() % 61U);
    const Scalar x0 = -0.4 + 0.2 * u(rng), dx = 0.001 + 0.02 * u(rng), h = 0.05 + 0.6 * u(rng);
    const std::size_t n = static_cast<std::size_t>((p + 3) / 4 * 4);
    std::vector<Scalar> bx(n, 9.0), by(n, 9.0), vx(n, 9.0), vy(n, 9.0);
    k::kernel_base::leg_axes(x0, dx, h, bx.data(), by.data(), p);
    k::kernel_avx2::leg_axes(x0, dx, h, vx.data(), vy.data(), p);
    for (int i = 0; i < p; ++i) {
      const std::size_t iu = static_cast<std::size_t>(i);
      const strideplan::Vec2 e = strideplan::leg_axis(x0 + static_cast<Scalar>(i) * dx, h);
      REQUIRE(std::memcmp(&bx[iu], &e.x(), sizeof(Scalar)) == 0);
      REQUIRE(std::memcmp(&by[iu], &e.y(), sizeof(Scalar)) == 0);
      REQUIRE(std::memcmp(&vx[iu], &e.x(), sizeof(Scalar)) == 0);
      REQUIRE(std::memcmp(&vy[iu], &e.y(), sizeof(Scalar)) == 0);
    }
    for (std::size_t i = 0; i < n; ++i) {
      REQUIRE(std::isfinite(bx[i]));
      REQUIRE(std::abs(vx[i] * vx[i] + vy[i] * vy[i] - 1.0) < 1e-15);
    }
  }
}
