// Cross-validates Envelope (torques/contains/margin, thesis 5.2.2-5.2.3) against closed forms
// on hand-built envelopes, and EnvelopeTable::envelope against the coefficient formula of
// tables/README.md evaluated directly from the writer's coefficients.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <strideplan/strideplan.hpp>

#include "envelope_consumer_tu.hpp"
#include "fixtures.hpp"
#include "table_writer.hpp"

using strideplan::Constraint;
using strideplan::Envelope;
using strideplan::EnvelopeTable;
using strideplan::Mat2;
using strideplan::Status;
using strideplan::Vec2;

namespace {

// Tinv = I, F_za = 0: tau = F. Limits 10 N m, contact line y = -50, wide friction cone.
Envelope box_envelope() {
  Envelope e;
  e.Tinv = Mat2::Identity();
  e.T = Mat2::Identity();
  e.F_za = Vec2::Zero();
  e.F_zf = Vec2(0.0, -50.0);
  e.F_10 = e.F_za + e.T.col(0);
  e.F_01 = e.F_za + e.T.col(1);
  e.ts_max = 10.0;
  e.tk_max = 10.0;
  e.mu = 100.0;
  e.valid = true;
  return e;
}

// A random valid envelope: T with entries of a leg's size, Tinv its inverse, points and limits
// around the thesis's.
Envelope random_envelope(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Envelope e;
  e.T << 40.0 * U(rng) - 60.0, 30.0 * U(rng), 30.0 * U(rng), 40.0 * U(rng) + 60.0;
  e.Tinv = e.T.inverse();
  e.F_za = Vec2(100.0 * U(rng), 200.0 * U(rng));
  e.F_zf = Vec2(20.0 * U(rng), 50.0 * U(rng) - 60.0);
  e.F_10 = e.F_za + e.T.col(0);
  e.F_01 = e.F_za + e.T.col(1);
  e.ts_max = 23.2;
  e.tk_max = 134.56;
  e.mu = 0.9 + 0.1 * U(rng);
  e.load_max = 1000.0 + 200.0 * U(rng);
  e.valid = true;
  return e;
}

std::uint64_t bits_of(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

std::string load_into(EnvelopeTable& t, const sptest::TableSpec& s) {
  const auto b = sptest::write_table(s);
  return strideplan::to_string(strideplan::load_table_from_memory(b.data(), b.size(), t));
}

}  // namespace

TEST_CASE("torques invert the affine map F = F_za + T tau (eq. 5.2)") {
  const Envelope e = sptest::skew_envelope();
  const Vec2 tau(3.5, -40.0);
  const Vec2 F = e.F_za + e.T * tau;
  CHECK((e.torques(F) - tau).norm() < 1e-12);
  CHECK((e.torques(e.F_10) - Vec2(1.0, 0.0)).norm() < 1e-12);
  CHECK((e.torques(e.F_01) - Vec2(0.0, 1.0)).norm() < 1e-12);
  CHECK(e.torques(e.F_za).norm() < 1e-12);
}

TEST_CASE("contains: torque box, contact, friction (docs/design.md, SDFE)") {
  const Envelope e = box_envelope();
  CHECK(e.contains(Vec2(0.0, 0.0)));
  CHECK(e.contains(Vec2(10.0, -10.0)));  // on the torque box corner: <= is inside
  CHECK_FALSE(e.contains(Vec2(10.000001, 0.0)));
  CHECK_FALSE(e.contains(Vec2(0.0, -10.000001)));
  Envelope c = box_envelope();
  c.F_zf = Vec2(0.0, 5.0);                  // contact line inside the box
  CHECK_FALSE(c.contains(Vec2(0.0, 5.0)));  // d_y = 0 is not contact (strict)
  CHECK(c.contains(Vec2(0.0, 5.5)));
  c.mu = 0.5;                         // cone |d_x| <= 0.5 d_y around (0, 5)
  CHECK(c.contains(Vec2(1.0, 7.0)));  // d = (1, 2): on the cone
  CHECK_FALSE(c.contains(Vec2(1.01, 7.0)));
  CHECK_FALSE(c.contains(Vec2(-1.01, 7.0)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(e.contains(Vec2(nan, 0.0)));
  CHECK_FALSE(e.contains(Vec2(0.0, nan)));
  Envelope inv;  // invalid: contains nothing, torques are zero (never NaN)
  CHECK_FALSE(inv.contains(Vec2(0.0, 1.0)));
  CHECK(inv.torques(Vec2(3.0, 4.0)).norm() == 0.0);
}

TEST_CASE("margin: distances, binding constraint and tie order") {
  Envelope e = box_envelope();
  Constraint b = Constraint::Unreachable;
  CHECK(e.margin(Vec2(5.0, 5.0), &b) == doctest::Approx(5.0));
  CHECK(b == Constraint::ShoulderTorque);  // tie m_s == m_k: the earlier one
  CHECK(e.margin(Vec2(0.0, 9.0), &b) == doctest::Approx(1.0));
  CHECK(b == Constraint::KneeTorque);
  CHECK(e.margin(Vec2(-12.0, 0.0), &b) == doctest::Approx(-2.0));
  CHECK(b == Constraint::ShoulderTorque);
  // Inside, the cone (mu/sqrt(1+mu^2) d_y < d_y) is always nearer than the contact line;
  // below the apex the contact line binds.
  e.F_zf = Vec2(0.0, -3.0);
  CHECK(e.margin(Vec2(0.0, -1.0), &b) == doctest::Approx(2.0 * 100.0 / std::sqrt(10001.0)));
  CHECK(b == Constraint::Friction);
  CHECK(e.margin(Vec2(0.0, -5.0), &b) == doctest::Approx(-2.0));
  CHECK(b == Constraint::Contact);
  e.mu = 0.5;
  e.F_zf = Vec2(0.0, -5.0);
  const double m = e.margin(Vec2(4.0, 0.0), &b);  // d = (4, 5): 2.5 - 4 < 0
  CHECK(b == Constraint::Friction);
  CHECK(m == doctest::Approx((0.5 * 5.0 - 4.0) / std::sqrt(1.25)));
  CHECK(e.margin(Vec2(4.0, 0.0)) == m);  // binding pointer optional
  Envelope inv;
  CHECK(inv.margin(Vec2(0.0, 1.0), &b) == -std::numeric_limits<double>::infinity());
  CHECK(b == Constraint::Unreachable);
}

TEST_CASE("margin is the force-space distance to the binding constraint's line") {
  const Envelope e = sptest::skew_envelope();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-60.0, 60.0);
  int inside = 0;
  for (int n = 0; n < 2000; ++n) {
    const Vec2 F(U(rng), U(rng) + 40.0);
    Constraint b = Constraint::Unreachable;
    const double m = e.margin(F, &b);
    const Vec2 tau = e.torques(F);
    const Vec2 d = F - e.F_zf;
    // Moving F by m along the binding constraint's normal reaches that constraint's line.
    Vec2 nrm;
    double g = 0.0;  // constraint function, zero on the boundary
    switch (b) {
      case Constraint::ShoulderTorque:
        nrm = e.Tinv.row(0).transpose().normalized() * (tau.x() >= 0 ? 1.0 : -1.0);
        g = e.ts_max - (tau.x() >= 0 ? 1.0 : -1.0) * e.torques(F + m * nrm).x();
        break;
      case Constraint::KneeTorque:
        nrm = e.Tinv.row(1).transpose().normalized() * (tau.y() >= 0 ? 1.0 : -1.0);
        g = e.tk_max - (tau.y() >= 0 ? 1.0 : -1.0) * e.torques(F + m * nrm).y();
        break;
      case Constraint::Contact:
        g = (F - Vec2(0.0, m) - e.F_zf).y();
        break;
      case Constraint::Friction: {
        nrm = Vec2(d.x() >= 0 ? 1.0 : -1.0, -e.mu).normalized();
        const Vec2 d2 = F + m * nrm - e.F_zf;
        g = e.mu * d2.y() - (d.x() >= 0 ? 1.0 : -1.0) * d2.x();  // that side's cone line
        break;
      }
      case Constraint::Unreachable:
        FAIL("valid envelope reported Unreachable");
        break;
      case Constraint::Load:
        FAIL("envelope without a load limit reported Load");
        break;
    }
    CAPTURE(static_cast<int>(b));
    CAPTURE(m);
    CHECK(std::abs(g) < 1e-9 * (1.0 + std::abs(m)));
    // Sign agrees with contains() (contact is strict: m == 0 on that line is outside).
    if (m > 1e-9) CHECK(e.contains(F));
    if (m < -1e-9) CHECK_FALSE(e.contains(F));
    inside += e.contains(F) ? 1 : 0;
  }
  CHECK(inside > 100);
  CHECK(inside < 1900);
}

TEST_CASE("EnvelopeTable::envelope equals the coefficient formula of tables/README.md") {
  const sptest::TableSpec spec = sptest::synthetic_spec(3, 9, {9 + 4});
  EnvelopeTable t;
  REQUIRE(load_into(t, spec) == "ok");
  const double vx = 4.2, vy = -0.7, ax = 3.0, ay = -12.0;
  const double basis[6] = {1.0, vx * vx, vx * vy, vy * vy, ax, ay};
  const int za[6] = {4, 6, 16, 18, 20, 22}, zf[6] = {8, 10, 24, 26, 28, 30};
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < 9; ++i) {
      Envelope e;
      REQUIRE(t.envelope(spec.heights[static_cast<std::size_t>(r)], i, vx, vy, ax, ay, e) ==
              Status::Ok);
      const double* c = &spec.coeffs[static_cast<std::size_t>((r * 9 + i) * 32)];
      if (r == 1 && i == 4) {
        CHECK_FALSE(e.valid);
        CHECK(e.F_za.norm() == 0.0);
        continue;
      }
      REQUIRE(e.valid);
      Vec2 fza = Vec2::Zero(), fzf = Vec2::Zero();
      for (int k = 0; k < 6; ++k) {
        fza += basis[k] * Vec2(c[za[k]], c[za[k] + 1]);
        fzf += basis[k] * Vec2(c[zf[k]], c[zf[k] + 1]);
      }
      CHECK((e.F_za - fza).norm() < 1e-12);
      CHECK((e.F_zf - fzf).norm() < 1e-12);
      CHECK(e.Tinv(0, 1) == c[1]);
      CHECK(e.Tinv(1, 0) == c[2]);
      CHECK(e.T(0, 1) == c[13]);
      CHECK((e.F_10 - (fza + Vec2(c[12], c[14]))).norm() < 1e-12);
      CHECK((e.F_01 - (fza + Vec2(c[13], c[15]))).norm() < 1e-12);
      CHECK(e.ts_max == spec.ts_max);
      CHECK(e.mu == spec.mu);
    }
  }
}

TEST_CASE("heights: rows within 1e-9 m, linear blend between rows, range errors") {
  const sptest::TableSpec spec = sptest::synthetic_spec(3, 9, {9 + 4});
  EnvelopeTable t;
  REQUIRE(load_into(t, spec) == "ok");
  Envelope on, near, lo, hi, mid;
  REQUIRE(t.envelope(0.45, 2, 3.0, 0, 0, 0, on) == Status::Ok);
  REQUIRE(t.envelope(0.45 + 0.9e-9, 2, 3.0, 0, 0, 0, near) == Status::Ok);
  CHECK(on.F_za == near.F_za);  // bit-identical: the row alone
  CHECK(on.Tinv == near.Tinv);
  REQUIRE(t.envelope(0.40, 2, 3.0, 0, 0, 0, lo) == Status::Ok);
  REQUIRE(t.envelope(0.42, 2, 3.0, 0, 0, 0, mid) == Status::Ok);
  const double w = (0.42 - 0.40) / 0.05;
  CHECK((mid.F_za - ((1 - w) * lo.F_za + w * on.F_za)).norm() < 1e-12);
  CHECK((mid.Tinv - ((1 - w) * lo.Tinv + w * on.Tinv)).norm() < 1e-12);  // blended, not inverted
  CHECK((mid.T - ((1 - w) * lo.T + w * on.T)).norm() < 1e-12);
  // Cell (1, 4) is invalid: so is every blend that touches it.
  REQUIRE(t.envelope(0.43, 4, 3.0, 0, 0, 0, mid) == Status::Ok);
  CHECK_FALSE(mid.valid);
  REQUIRE(t.envelope(0.47, 4, 3.0, 0, 0, 0, mid) == Status::Ok);
  CHECK_FALSE(mid.valid);
  REQUIRE(t.envelope(0.50, 4, 3.0, 0, 0, 0, hi) == Status::Ok);
  CHECK(hi.valid);
  REQUIRE(t.envelope(0.40 - 0.9e-9, 4, 3.0, 0, 0, 0, hi) == Status::Ok);
  CHECK(t.envelope(0.40 - 2e-9, 4, 3.0, 0, 0, 0, hi) == Status::ErrorHeightOutOfRange);
  CHECK(t.envelope(0.50 + 2e-9, 4, 3.0, 0, 0, 0, hi) == Status::ErrorHeightOutOfRange);
  CHECK(t.envelope(std::nan(""), 4, 3.0, 0, 0, 0, hi) == Status::ErrorHeightOutOfRange);
  CHECK(t.envelope(0.45, -1, 3.0, 0, 0, 0, hi) == Status::ErrorInvalidArgument);
  CHECK(t.envelope(0.45, 9, 3.0, 0, 0, 0, hi) == Status::ErrorInvalidArgument);
  CHECK(t.envelope(0.45, 3, std::nan(""), 0, 0, 0, hi) == Status::ErrorInvalidArgument);
  CHECK(t.envelope(0.45, 3, 1.0, 0, HUGE_VAL, 0, hi) == Status::ErrorInvalidArgument);
  EnvelopeTable empty;
  CHECK(empty.envelope(0.45, 0, 1.0, 0, 0, 0, hi) == Status::ErrorNoTable);
}

TEST_CASE("a single-row table answers only that height") {
  EnvelopeTable t;
  REQUIRE(load_into(t, sptest::synthetic_spec(1, 5)) == "ok");
  Envelope e;
  CHECK(t.envelope(0.40, 1, 2.0, 0, 0, 0, e) == Status::Ok);
  CHECK(e.valid);
  CHECK(t.envelope(0.41, 1, 2.0, 0, 0, 0, e) == Status::ErrorHeightOutOfRange);
}

TEST_CASE("a caller compiled with fused multiply-adds gets the core's bits (envelope.cpp)") {
  // envelope_consumer_tu.cpp is compiled as a controller may compile it (-O2, contraction on,
  // FMA on x86-64): torques, contains, margin and TableView::x called from there must round
  // every operation as the core does, i.e. equal the unfused expressions written out here
  // (this file: -ffp-contract=off).
  if (!sptest::consumer::fuses()) {
    WARN_MESSAGE(false, "this x86-64 CPU has no FMA: a caller cannot fuse, nothing to compare");
    return;
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int fused = 0;  // the consumer file does fuse: its a * b + c differs from ours somewhere
  for (int n = 0; n < 1000; ++n) {
    const double a = U(rng), b = U(rng), c = U(rng);
    fused += bits_of(sptest::consumer::multiply_add(a, b, c)) != bits_of(a * b + c) ? 1 : 0;
  }
  CHECK(fused > 100);
  int inside = 0, compared = 0;
  for (int n = 0; n < 1000; ++n) {
    const Envelope e = random_envelope(rng);
    for (int f = 0; f < 8; ++f) {
      const Vec2 F(e.F_zf.x() + 150.0 * U(rng), e.F_zf.y() + 800.0 * (U(rng) + 1.0));
      const sptest::consumer::Result r = sptest::consumer::evaluate(e, F);
      // The core's order (envelope.hpp): tau_r = Tinv(r, 0) f_x + Tinv(r, 1) f_y, f = F - F_za.
      const double fx = F.x() - e.F_za.x(), fy = F.y() - e.F_za.y();
      const double ts = e.Tinv(0, 0) * fx + e.Tinv(0, 1) * fy;
      const double tk = e.Tinv(1, 0) * fx + e.Tinv(1, 1) * fy;
      const double dx = F.x() - e.F_zf.x(), dy = F.y() - e.F_zf.y();
      const double n0 = std::sqrt(e.Tinv(0, 0) * e.Tinv(0, 0) + e.Tinv(0, 1) * e.Tinv(0, 1));
      const double n1 = std::sqrt(e.Tinv(1, 0) * e.Tinv(1, 0) + e.Tinv(1, 1) * e.Tinv(1, 1));
      const double m[5] = {(e.ts_max - std::abs(ts)) / n0, (e.tk_max - std::abs(tk)) / n1, dy,
                           (e.mu * dy - std::abs(dx)) / std::sqrt(1.0 + e.mu * e.mu),
                           e.load_max - dy};
      int arg = 0;
      for (int k = 1; k < 5; ++k) arg = m[k] < m[arg] ? k : arg;
      const bool in = std::abs(ts) <= e.ts_max && std::abs(tk) <= e.tk_max && dy > 0.0 &&
                      std::abs(dx) <= e.mu * dy && dy <= e.load_max;
      CAPTURE(n);
      CAPTURE(f);
      REQUIRE(bits_of(r.tau.x()) == bits_of(ts));
      REQUIRE(bits_of(r.tau.y()) == bits_of(tk));
      REQUIRE(bits_of(r.margin) == bits_of(m[arg]));
      REQUIRE(r.binding == (arg == 4 ? Constraint::Load : static_cast<Constraint>(arg)));
      REQUIRE(r.inside == in);
      inside += in ? 1 : 0;
      ++compared;
    }
  }
  CHECK(compared == 8000);
  CHECK(inside > 800);  // both verdicts are compared
  CHECK(inside < 7200);
  const sptest::TableSpec spec = sptest::synthetic_spec(1, 400);
  EnvelopeTable t;
  REQUIRE(load_into(t, spec) == "ok");
  for (int i = 0; i < t.n_positions(); ++i) {
    CAPTURE(i);
    REQUIRE(bits_of(sptest::consumer::position(t, i)) ==
            bits_of(t.x0() + static_cast<double>(i) * t.dx()));
  }
}
