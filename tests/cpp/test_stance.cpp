/// @file test_stance.cpp
/// The stance model (stance.hpp) against closed forms, so that the sanitizer build
/// runs them too (the numpy and Pinocchio comparisons are in tests/python/test_offline_dynamics.py
/// and test_dynamics.py). Closed forms: at rest F_zf is the leg's weight, downward (thesis 5.2.2);
/// T = -J_u^-T and Tinv = -J_u^T with the two-link Jacobian; a massless leg has F_zf = F_za = 0 at
/// any speed; the inverse kinematics lands the foot on its target.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstddef>
#include <vector>

#include "strideplan/chain_dynamics.hpp"
#include "strideplan/stance.hpp"
#include "strideplan/strideplan.hpp"

using strideplan::JointKind;
using strideplan::PlanarChain;
using strideplan::Status;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kL1 = 0.24, kL2 = 0.32;

// The front leg's stance chain: shoulder carriers (x, y), humerus, radius (seed values).
PlanarChain front_chain(double scale_mass) {
  PlanarChain c;
  c.kinds = {JointKind::Prismatic, JointKind::Prismatic, JointKind::Revolute, JointKind::Revolute};
  c.axis_angle = {0.0, kPi / 2, 0.0, 0.0};
  c.length = {0.0, 0.0, kL1, kL2};
  c.com = {0.0, 0.0, 0.12, 0.16};
  c.mass = {0.0, 0.0, 0.2 * scale_mass, 0.18 * scale_mass};
  c.inertia = {0.0, 0.0, 0.00097 * scale_mass, 0.0015 * scale_mass};
  c.armature = {0.0, 0.0, 0.0, 0.0};
  c.gravity = 9.81;
  return c;
}

constexpr double kIdentity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// Configurations (x, h, u1, u2) across the workspace, knee flexed both ways.
std::vector<double> configurations(int n) {
  std::vector<double> q;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) / n;
    q.insert(q.end(), {-0.3 + 0.6 * t, 0.35 + 0.15 * t, -2.0 + 1.2 * t,
                       (i % 2 ? 1.0 : -1.0) * (0.3 + 1.5 * t)});
  }
  return q;
}

}  // namespace

TEST_CASE("stance_coefficients: static weight, the two-link Jacobian maps, zeros when invalid") {
  const PlanarChain c = front_chain(1.0);
  const int n = 40;
  const std::vector<double> q = configurations(n);
  std::vector<unsigned char> valid(n, 1);
  valid[7] = 0;
  const double di[2] = {3e-3, 2e-3};
  std::vector<double> co(static_cast<std::size_t>(n) * 32, -1.0);
  REQUIRE(strideplan::stance_coefficients(c, kIdentity, 3, kL2, di, n, q.data(), valid.data(),
                                          co.data()) == Status::Ok);
  const double weight = 9.81 * (0.2 + 0.18);
  for (int b = 0; b < n; ++b) {
    const double* cell = co.data() + 32 * b;
    if (valid[static_cast<std::size_t>(b)] == 0) {
      for (int e = 0; e < 32; ++e) CHECK(cell[e] == 0.0);
      continue;
    }
    // F_zf at rest (slots 8, 9): the weight, downward.
    CHECK(cell[8] == doctest::Approx(0.0).epsilon(1e-12).scale(weight));
    CHECK(cell[9] == doctest::Approx(-weight).epsilon(1e-12));
    // Tinv (0:4) = -J_u^T with J_u = d foot / d (u1, u2), T (12:16) its inverse.
    const auto qb = static_cast<std::size_t>(4 * b);
    const double q1 = q[qb + 2], q12 = q1 + q[qb + 3];
    const double j00 = -kL1 * std::sin(q1) - kL2 * std::sin(q12), j01 = -kL2 * std::sin(q12);
    const double j10 = kL1 * std::cos(q1) + kL2 * std::cos(q12), j11 = kL2 * std::cos(q12);
    CHECK(cell[0] == doctest::Approx(-j00).epsilon(1e-12));
    CHECK(cell[1] == doctest::Approx(-j10).epsilon(1e-12));
    CHECK(cell[2] == doctest::Approx(-j01).epsilon(1e-12));
    CHECK(cell[3] == doctest::Approx(-j11).epsilon(1e-12));
    for (int r = 0; r < 2; ++r) {
      for (int k = 0; k < 2; ++k) {
        double s = 0.0;
        for (int m = 0; m < 2; ++m) s += cell[12 + 2 * r + m] * cell[2 * m + k];
        CHECK(s == doctest::Approx(r == k ? 1.0 : 0.0).epsilon(1e-9).scale(1.0));
      }
    }
  }
}

TEST_CASE("stance_coefficients: a massless leg needs no body force at any speed") {
  const PlanarChain c = front_chain(0.0);
  const int n = 25;
  const std::vector<double> q = configurations(n);
  const std::vector<unsigned char> valid(n, 1);
  const double di[2] = {0.0, 0.0};
  std::vector<double> co(static_cast<std::size_t>(n) * 32, -1.0);
  REQUIRE(strideplan::stance_coefficients(c, kIdentity, 3, kL2, di, n, q.data(), valid.data(),
                                          co.data()) == Status::Ok);
  for (int b = 0; b < n; ++b) {
    const double* cell = co.data() + 32 * b;
    for (int e = 4; e < 12; ++e) CHECK(cell[e] == 0.0);   // F_za, F_zf: P0 and vx^2
    for (int e = 16; e < 32; ++e) CHECK(cell[e] == 0.0);  // xy, yy, ax, ay
  }
}

TEST_CASE("stance_coefficients and stance_sdfe reject bad arguments") {
  const PlanarChain c = front_chain(1.0);
  const std::vector<double> q = configurations(3);
  const unsigned char valid[3] = {1, 1, 1};
  const double di[2] = {0.0, 0.0};
  double co[96];
  CHECK(strideplan::stance_coefficients(c, kIdentity, 4, kL2, di, 3, q.data(), valid, co) ==
        Status::ErrorInvalidArgument);  // link out of range
  CHECK(strideplan::stance_coefficients(c, kIdentity, 3, kL2, di, 3, q.data(), valid, nullptr) ==
        Status::ErrorInvalidArgument);
  CHECK(strideplan::stance_coefficients(c, nullptr, 3, kL2, di, 3, q.data(), valid, co) ==
        Status::ErrorInvalidArgument);
  PlanarChain bad = c;
  bad.mass.pop_back();
  CHECK(strideplan::stance_coefficients(bad, kIdentity, 3, kL2, di, 3, q.data(), valid, co) ==
        Status::ErrorInvalidArgument);
  CHECK(strideplan::stance_coefficients(c, kIdentity, 3, kL2, di, 0, nullptr, nullptr, nullptr) ==
        Status::Ok);  // nothing to do
  const strideplan::StanceSdfeOut out;
  CHECK(strideplan::stance_sdfe(c, kIdentity, 3, kL2, di, 3, q.data(), valid, 1, nullptr, nullptr,
                                out) == Status::ErrorInvalidArgument);
}

TEST_CASE("stance_ik_two_link lands the foot on reachable targets and flags the others") {
  const PlanarChain c = front_chain(1.0);
  const double limits[4] = {-3.0, 0.5, -2.9, 2.9};
  const std::vector<double> target = {0.10, -0.40, -0.20, -0.35, 0.0, -0.50,
                                      0.0,  -0.60, 0.30,  -0.10};  // the fourth: out of reach
  const std::size_t n = target.size() / 2;
  std::vector<double> u(2 * n);
  std::vector<unsigned char> ok(n);
  REQUIRE(strideplan::stance_ik_two_link(c, kIdentity, 3, kL2, 2, kL1, kL2, 1, limits, 0.05, n,
                                         target.data(), u.data(), ok.data()) == Status::Ok);
  CHECK(ok[3] == 0);
  int reached = 0;
  for (std::size_t b = 0; b < n; ++b) {
    if (ok[b] == 0) continue;
    ++reached;
    const double q1 = u[2 * b], q12 = q1 + u[2 * b + 1];
    CHECK(kL1 * std::cos(q1) + kL2 * std::cos(q12) ==
          doctest::Approx(target[2 * b]).epsilon(1e-12).scale(1.0));
    CHECK(kL1 * std::sin(q1) + kL2 * std::sin(q12) ==
          doctest::Approx(target[2 * b + 1]).epsilon(1e-12).scale(1.0));
    // The documented branch: knee direction +1 means the knee is on the -cross side.
    const double kx = kL1 * std::cos(q1), ky = kL1 * std::sin(q1);
    CHECK(-(target[2 * b] * ky - target[2 * b + 1] * kx) > 0.0);
  }
  CHECK(reached >= 3);
}
