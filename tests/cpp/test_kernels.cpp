// The AVX2 and baseline planner kernels decide every capability entry identically and choose
// the same touchdown (they compile one source; the dispatch must never change a plan).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "../../cpp/src/planner_kernels.hpp"

using strideplan::Scalar;
namespace k = strideplan::detail;

TEST_CASE("avx2 and baseline kernels agree on random maps and demands") {
  std::printf("avx2 kernel available on this CPU: %s\n", k::kernel_avx2::available() ? "yes" : "no");
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<Scalar> u(-1.0, 1.0);
  int feasible = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int p = 8 + static_cast<int>(rng() % 60);
    const int s = 1 + static_cast<int>(rng() % static_cast<unsigned>(p));
    const std::size_t n = static_cast<std::size_t>(p) + 8;
    std::vector<Scalar> a(8 * n), fx(static_cast<std::size_t>(s) + 8, 0.0), fy(fx.size(), 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      a[0 * n + i] = 0.05 * u(rng);          // Tinv rows [m]
      a[1 * n + i] = -0.2 + 0.05 * u(rng);
      a[2 * n + i] = 0.2 * u(rng);
      a[3 * n + i] = -0.3 + 0.1 * u(rng);
      a[4 * n + i] = 5.0 * u(rng);           // torque offsets [N m]
      a[5 * n + i] = 20.0 * u(rng);
      a[6 * n + i] = 10.0 * u(rng);          // F_zf [N]
      a[7 * n + i] = -5.0 + 10.0 * u(rng);
    }
    for (int j = 0; j < s; ++j) {
      const Scalar t = (j + 0.5) / s;
      fx[static_cast<std::size_t>(j)] = 60.0 * u(rng);
      fy[static_cast<std::size_t>(j)] = 400.0 * t * (1.0 - t) * (1.0 + 0.3 * u(rng)) + 5.0;
    }
    const k::Map m{&a[0], &a[n], &a[2 * n], &a[3 * n], &a[4 * n], &a[5 * n], &a[6 * n], &a[7 * n]};
    const k::Limits L{23.2, 134.56, 0.9, 1.0 / (23.2 * 23.2), 1.0 / (134.56 * 134.56)};
    const std::size_t cells = static_cast<std::size_t>(p) * static_cast<std::size_t>(s);
    std::vector<std::uint8_t> r_base(cells, 2), r_avx(cells, 2);
    // Any test order works; the planner's is the peak first. Random orders here.
    std::vector<int> order(static_cast<std::size_t>(s));
    for (int j = 0; j < s; ++j) order[static_cast<std::size_t>(j)] = j;
    const int peak = static_cast<int>(rng() % static_cast<unsigned>(s));
    order.erase(order.begin() + peak);
    order.insert(order.begin(), peak);
    const std::size_t blocks = static_cast<std::size_t>(p - s + 4) / 4;
    std::vector<Scalar> band(blocks * k::kBandDoublesPerBlock, -7.0);
    std::vector<int> live(blocks, -1);
    const k::ScanResult b = k::kernel_base::scan(m, p, s, fx.data(), fy.data(), L, r_base.data(),
                                                 order.data(), band.data(), live.data(), true);
    const k::ScanResult v = k::kernel_avx2::scan(m, p, s, fx.data(), fy.data(), L, r_avx.data(),
                                                 order.data(), band.data(), live.data(), true);
    REQUIRE(b.best == v.best);
    REQUIRE(b.tests == v.tests);
    REQUIRE(r_base == r_avx);
    // Against a scalar brute force: the feasible touchdowns, the smallest summed term (in the
    // same order: ties and rounding alike), every decided entry, the count of decided entries.
    int best = -1;
    Scalar best_term = 0.0;
    std::int64_t decided = 0;
    for (int td = 0; td + s <= p; ++td) {
      bool alive = true;
      Scalar sum = 0.0;
      for (int t = 0; t < s && alive; ++t) {
        const int j = order[static_cast<std::size_t>(t)];
        const int i = td + j;
        const Scalar ts = m.a00[i] * fx[static_cast<std::size_t>(j)] + m.a01[i] * fy[static_cast<std::size_t>(j)] + m.c0[i];
        const Scalar tk = m.a10[i] * fx[static_cast<std::size_t>(j)] + m.a11[i] * fy[static_cast<std::size_t>(j)] + m.c1[i];
        const Scalar dx = fx[static_cast<std::size_t>(j)] - m.zx[i];
        const Scalar dy = fy[static_cast<std::size_t>(j)] - m.zy[i];
        const bool ok = std::abs(ts) <= L.tsm && std::abs(tk) <= L.tkm && dy > 0.0 &&
                        std::abs(dx) <= L.mu * dy;
        ++decided;
        REQUIRE(r_base[static_cast<std::size_t>(td * s + j)] == (ok ? 1 : 0));
        alive = ok;
        sum += ts * ts * L.its2 + tk * tk * L.itk2;
      }
      if (alive && (best < 0 || sum < best_term)) {
        best = td;
        best_term = sum;
      }
    }
    REQUIRE(b.best == best);
    REQUIRE(b.tests == decided);
    REQUIRE(std::count_if(r_base.begin(), r_base.end(), [](std::uint8_t e) { return e != 2; }) ==
            decided);  // the rest stay NotEvaluated
    k::kernel_base::fill_rows(m, p, s, fx.data(), fy.data(), L, r_base.data());
    k::kernel_avx2::fill_rows(m, p, s, fx.data(), fy.data(), L, r_avx.data());
    REQUIRE(r_base == r_avx);
    feasible += b.best >= 0 ? 1 : 0;
  }
  CHECK(feasible > 100);  // the comparison covers feasible and infeasible demands
  CHECK(feasible < 2900);
}
