/// @file stance.cpp
/// The stance model (thesis 4.2.2, 5.2.2; see stance.hpp): the SDFE parameters of stance states,
/// a table's cell coefficients from six basis states, and the closed-form inverse kinematics of a
/// two-link-equivalent leg, on the chain terms of chain_terms.hpp.
#include "strideplan/stance.hpp"

#include <cmath>
#include <cstddef>
#include <new>
#include <type_traits>
#include <vector>

#include "chain_terms.hpp"
#include "strideplan/types.hpp"

namespace strideplan {

using detail::contract_sparse;
using detail::DgPattern;
using detail::dpoint_g;
using detail::Kinematics;
using detail::point_g;
using detail::sizes_ok;
using detail::V2;

namespace {

/// Per-state SDFE terms of one stance state (StanceEvaluator::rate).
struct StanceRate {
  double ud[2];    ///< actuated rates
  double udd[2];   ///< actuated accelerations
  double gen[4];   ///< generalised force n = M_U U_ddot + B^T (c - tau_g)
  double f_zf[2];  ///< F_zf
  double f_za[2];  ///< F_za
};

/// One stance configuration's SDFE terms (stance_sdfe, stance_coefficients): `configure` computes
/// the configuration-only terms once, `rate` the per-state ones for a shoulder velocity and
/// acceleration. The equations are those of stance_sdfe in python/strideplan/reference/stance.py
/// (the numpy reference; tests/python/test_offline_dynamics.py holds the two to 1e-12 relative).
template <std::size_t N>
class StanceEvaluator {
 public:
  static constexpr std::size_t kNu = 4;

  StanceEvaluator(const PlanarChain& chain, const double* coupling, std::size_t link, double offset,
                  const double* drive_inertia)
      : c_(chain),
        b_(coupling),
        link_(link),
        offset_(offset),
        di_(drive_inertia),
        n_(N != 0 ? N : chain.n()),
        fk_(n_),
        g_(n_ * 3 * n_),
        dg_(n_ * 3 * n_ * n_),
        gp_(3 * n_),
        dgp_(3 * n_ * n_),
        mq_(n_ * n_),
        mu_(kNu * kNu),
        tau_g_(n_),
        qdv_(n_),
        cc_(n_),
        cg_(n_),
        massless_(n_),
        b_cols_(n_),
        foot_pattern_(chain, link) {
    for (std::size_t k = 0; k < n_; ++k) com_pattern_.emplace_back(chain, k);
    for (std::size_t k = 0; k < n_; ++k)
      massless_[k] = c_.mass[k] == 0.0 && c_.inertia[k] == 0.0 ? 1 : 0;
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t e = 0; e < kNu; ++e)
        if (b_[i * kNu + e] != 0.0) {
          b_rows_[e].push_back(i);
          b_cols_[i].push_back(e);
        }
  }

  /// Configuration terms of q (n): foot Jacobian, its inverse, G_k, dG_k, M_U, gravity torques.
  void configure(const double* q) {
    const std::size_t n = N != 0 ? N : n_;
    fk_.update(c_, q);
    // Foot point: Jacobian J (2, n) (rows 0, 1 of gp) and second-order influence.
    const V2 p = fk_.point(link_, offset_);
    point_g<N>(c_, fk_, link_, p, gp_.data());
    dpoint_g<N>(c_, fk_, link_, p, dgp_.data());
    // J_u = (J B)[:, 2:4].
    for (std::size_t r = 0; r < 2; ++r)
      for (std::size_t a = 0; a < 2; ++a) {
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i) s += gp_[r * n + i] * b_[i * kNu + 2 + a];
        ju[r][a] = s;
      }
    const double det = ju[0][0] * ju[1][1] - ju[0][1] * ju[1][0];
    inv[0][0] = ju[1][1] / det;
    inv[0][1] = -ju[0][1] / det;
    inv[1][0] = -ju[1][0] / det;
    inv[1][1] = ju[0][0] / det;
    // Configuration terms: G_k, dG_k at the COMs, M, gravity torques.
    for (std::size_t k = 0; k < n; ++k) {
      point_g<N>(c_, fk_, k, fk_.com[k], g_.data() + k * 3 * n);
      if (massless_[k] == 0) dpoint_g<N>(c_, fk_, k, fk_.com[k], dg_.data() + k * 3 * n * n);
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        double s = 0.0;
        // G_k has no columns past k: only links k >= max(i, j) contribute.
        for (std::size_t k = i > j ? i : j; k < n; ++k) {
          if (massless_[k] != 0) continue;
          const double* gk = g_.data() + k * 3 * n;
          const double nd[3] = {c_.mass[k], c_.mass[k], c_.inertia[k]};
          for (std::size_t r = 0; r < 3; ++r) s += gk[r * n + i] * nd[r] * gk[r * n + j];
        }
        mq_[i * n + j] = s + (i == j ? c_.armature[i] : 0.0);
      }
      double s = 0.0;
      for (std::size_t k = i; k < n; ++k)
        if (massless_[k] == 0) s += g_[k * 3 * n + n + i] * (-c_.gravity * c_.mass[k]);
      tau_g_[i] = s;
    }
    // M_U = B^T M B + diag(0, 0, I_d1, I_d2).
    for (std::size_t a = 0; a < kNu; ++a)
      for (std::size_t e = 0; e < kNu; ++e) {
        double s = 0.0;
        for (const std::size_t i : b_rows_[a]) {
          double t = 0.0;
          for (const std::size_t j : b_rows_[e]) t += mq_[i * n + j] * b_[j * kNu + e];
          s += b_[i * kNu + a] * t;
        }
        mu_[a * kNu + e] = s + (a == e && a >= 2 ? di_[a - 2] : 0.0);
      }
  }

  /// Per-state terms of the configured pose for shoulder velocity sd and acceleration sdd.

  void rate(double sdx, double sdy, double sddx, double sddy, StanceRate& out) {
    const std::size_t n = N != 0 ? N : n_;
    // Foot at rest: s_dot + J_u u_dot = 0.
    const double ud0 = -(inv[0][0] * sdx + inv[0][1] * sdy);
    const double ud1 = -(inv[1][0] * sdx + inv[1][1] * sdy);
    const double uds[kNu] = {sdx, sdy, ud0, ud1};
    for (std::size_t i = 0; i < n; ++i) {
      double t = 0.0;
      for (const std::size_t a : b_cols_[i]) t += b_[i * kNu + a] * uds[a];
      qdv_[i] = t;
    }
    bool at_rest = true;
    for (std::size_t i = 0; i < n; ++i) at_rest = at_rest && qdv_[i] == 0.0;
    double jb[2] = {0.0, 0.0};
    if (!at_rest) contract_sparse<N>(dgp_.data(), qdv_.data(), n, foot_pattern_, 2, jb);
    const double rx = sddx + jb[0], ry = sddy + jb[1];
    const double udd0 = -(inv[0][0] * rx + inv[0][1] * ry);
    const double udd1 = -(inv[1][0] * rx + inv[1][1] * ry);
    const double udds[kNu] = {sddx, sddy, udd0, udd1};
    // Velocity-product torques c = qd^T H qd (eq. 4.28); massless links (the shoulder
    // carriers) and states at rest contribute nothing.
    for (std::size_t i = 0; i < n; ++i) cc_[i] = 0.0;
    for (std::size_t k = 0; k < n && !at_rest; ++k) {
      if (massless_[k] != 0) continue;
      // dG_k's angular row is zero in the plane: G-dot qd has no angular part.
      double gdot[2];
      contract_sparse<N>(dg_.data() + k * 3 * n * n, qdv_.data(), n, com_pattern_[k], 2, gdot);
      const double* gk = g_.data() + k * 3 * n;
      const double nd[2] = {c_.mass[k], c_.mass[k]};
      for (std::size_t i = 0; i <= k; ++i)
        for (std::size_t r = 0; r < 2; ++r) cc_[i] += gk[r * n + i] * nd[r] * gdot[r];
    }
    for (std::size_t i = 0; i < n; ++i) cg_[i] = cc_[i] - tau_g_[i];
    for (std::size_t a = 0; a < kNu; ++a) {
      double t = 0.0;
      for (std::size_t e2 = 0; e2 < kNu; ++e2) t += mu_[a * kNu + e2] * udds[e2];
      double v = 0.0;
      for (const std::size_t i : b_rows_[a]) v += cg_[i] * b_[i * kNu + a];
      out.gen[a] = t + v;
    }
    const double fzx = -out.gen[0], fzy = -out.gen[1];
    // F_za = F_zf - T n_u with T = -J_u^-T.
    const double tnx = -(inv[0][0] * out.gen[2] + inv[1][0] * out.gen[3]);
    const double tny = -(inv[0][1] * out.gen[2] + inv[1][1] * out.gen[3]);
    out.ud[0] = ud0;
    out.ud[1] = ud1;
    out.udd[0] = udd0;
    out.udd[1] = udd1;
    out.f_zf[0] = fzx;
    out.f_zf[1] = fzy;
    out.f_za[0] = fzx - tnx;
    out.f_za[1] = fzy - tny;
  }

  double ju[2][2] = {};   ///< foot Jacobian with respect to the actuated coordinates
  double inv[2][2] = {};  ///< its inverse

 private:
  const PlanarChain& c_;
  const double* b_;
  std::size_t link_;
  double offset_;
  const double* di_;
  std::size_t n_;
  Kinematics fk_;
  std::vector<double> g_, dg_, gp_, dgp_, mq_, mu_, tau_g_, qdv_, cc_, cg_;
  std::vector<char> massless_;
  // Structural sparsity, skipped exactly: a sum that starts at +0 and skips terms whose value
  // is +-0 (a zero factor times a finite one) gives the same bits as the dense sum.
  std::vector<std::size_t> b_rows_[kNu];          // rows i with B[i][e] != 0, per column e
  std::vector<std::vector<std::size_t>> b_cols_;  // columns e with B[i][e] != 0, per row i
  DgPattern foot_pattern_;                        // dG of the foot point
  std::vector<DgPattern> com_pattern_;            // dG_k of each link's COM
};

/// Calls fn(std::integral_constant<std::size_t, N>) with N = n for the common stance chains
/// (4: the two-link front leg, 5: the rear leg's three members), N = 0 (run-time size) otherwise.
template <typename Fn>
void with_joint_count(std::size_t n, Fn&& fn) {
  switch (n) {
    case 4:
      fn(std::integral_constant<std::size_t, 4>{});
      break;
    case 5:
      fn(std::integral_constant<std::size_t, 5>{});
      break;
    default:
      fn(std::integral_constant<std::size_t, 0>{});
  }
}

bool stance_args_ok(const PlanarChain& chain, const double* coupling, std::size_t link,
                    const double* drive_inertia, std::size_t n_states, const double* q,
                    const unsigned char* valid) {
  return sizes_ok(chain, n_states, q, 0, nullptr) && chain.n() >= 2 && link < chain.n() &&
         coupling != nullptr && drive_inertia != nullptr && (n_states == 0 || valid != nullptr);
}

}  // namespace

Status stance_sdfe(const PlanarChain& chain, const double* coupling, std::size_t link,
                   double offset, const double* drive_inertia, std::size_t n_states,
                   const double* q, const unsigned char* valid, std::size_t n_rates,
                   const double* sd, const double* sdd, const StanceSdfeOut& out) noexcept {
  if (!stance_args_ok(chain, coupling, link, drive_inertia, n_states, q, valid) ||
      (n_rates > 0 && n_states > 0 && (sd == nullptr || sdd == nullptr)))
    return Status::ErrorInvalidArgument;
  try {
    const std::size_t n = chain.n();
    auto put2 = [](double* dst, std::size_t idx, double a, double b) {
      if (dst != nullptr) {
        dst[2 * idx] = a;
        dst[2 * idx + 1] = b;
      }
    };
    auto put4 = [](double* dst, std::size_t idx, double a, double b, double cc, double d) {
      if (dst != nullptr) {
        dst[4 * idx] = a;
        dst[4 * idx + 1] = b;
        dst[4 * idx + 2] = cc;
        dst[4 * idx + 3] = d;
      }
    };
    with_joint_count(n, [&](auto joints) {
      StanceEvaluator<decltype(joints)::value> ev(chain, coupling, link, offset, drive_inertia);
      StanceRate r{};
      for (std::size_t b = 0; b < n_states; ++b) {
        if (valid[b] == 0) {
          put4(out.T, b, 0, 0, 0, 0);
          put4(out.Tinv, b, 0, 0, 0, 0);
          put4(out.jac_u, b, 0, 0, 0, 0);
          for (std::size_t s = 0; s < n_rates; ++s) {
            const std::size_t e = s * n_states + b;
            put2(out.ud, e, 0, 0);
            put2(out.udd, e, 0, 0);
            put2(out.f_zf, e, 0, 0);
            put2(out.f_za, e, 0, 0);
            put2(out.tau_zf, e, 0, 0);
          }
          continue;
        }
        ev.configure(q + b * n);
        const auto& ju = ev.ju;
        const auto& inv = ev.inv;
        put4(out.jac_u, b, ju[0][0], ju[0][1], ju[1][0], ju[1][1]);
        // T = -J_u^-T, Tinv = -J_u^T.
        put4(out.T, b, -inv[0][0], -inv[1][0], -inv[0][1], -inv[1][1]);
        put4(out.Tinv, b, -ju[0][0], -ju[1][0], -ju[0][1], -ju[1][1]);
        for (std::size_t s = 0; s < n_rates; ++s) {
          const std::size_t e = s * n_states + b;
          ev.rate(sd[2 * e], sd[2 * e + 1], sdd[2 * e], sdd[2 * e + 1], r);
          put2(out.ud, e, r.ud[0], r.ud[1]);
          put2(out.udd, e, r.udd[0], r.udd[1]);
          put2(out.f_zf, e, r.f_zf[0], r.f_zf[1]);
          put2(out.f_za, e, r.f_za[0], r.f_za[1]);
          put2(out.tau_zf, e, r.gen[2], r.gen[3]);
        }
      }
    });
  } catch (const std::bad_alloc&) {
    return Status::ErrorInvalidArgument;
  }
  return Status::Ok;
}

Status stance_coefficients(const PlanarChain& chain, const double* coupling, std::size_t link,
                           double offset, const double* drive_inertia, std::size_t n_states,
                           const double* q, const unsigned char* valid, double* coeffs) noexcept {
  if (!stance_args_ok(chain, coupling, link, drive_inertia, n_states, q, valid) ||
      (n_states > 0 && coeffs == nullptr))
    return Status::ErrorInvalidArgument;
  // Cell layout of tables/README.md (python/strideplan/tabulate.py _ZA, _ZF): P0, xx, xy, yy,
  // ax, ay slots of F_za and of F_zf.
  constexpr std::size_t kZa[6] = {4, 6, 16, 18, 20, 22};
  constexpr std::size_t kZf[6] = {8, 10, 24, 26, 28, 30};
  // The six basis states (vx, vy, ax, ay): BASIS in python/strideplan/reference/stance.py.
  constexpr double kBasis[6][4] = {{0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0},
                                   {1, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  try {
    const std::size_t n = chain.n();
    constexpr auto kCells = static_cast<std::size_t>(kCellCoeffs);
    with_joint_count(n, [&](auto joints) {
      StanceEvaluator<decltype(joints)::value> ev(chain, coupling, link, offset, drive_inertia);
      StanceRate r[6];
      for (std::size_t b = 0; b < n_states; ++b) {
        double* cell = coeffs + b * kCells;
        for (std::size_t e = 0; e < kCells; ++e) cell[e] = 0.0;
        if (valid[b] == 0) continue;
        ev.configure(q + b * n);
        for (std::size_t k = 0; k < 6; ++k)
          ev.rate(kBasis[k][0], kBasis[k][1], kBasis[k][2], kBasis[k][3], r[k]);
        // Tinv = -J_u^T at 0:4, T = -J_u^-T at 12:16.
        const auto& ju = ev.ju;
        const auto& inv = ev.inv;
        const double tinv[4] = {-ju[0][0], -ju[1][0], -ju[0][1], -ju[1][1]};
        const double t[4] = {-inv[0][0], -inv[1][0], -inv[0][1], -inv[1][1]};
        for (std::size_t e = 0; e < 4; ++e) {
          cell[e] = tinv[e];
          cell[12 + e] = t[e];
        }
        // P(s) = P0 + Pxx vx^2 + Pxy vx vy + Pyy vy^2 + Pax ax + Pay ay from the basis, with the
        // subtractions in the order of basis_coefficients (reference/stance.py): the same bits as
        // stance_sdfe at the basis states followed by that function.
        for (int which = 0; which < 2; ++which) {
          const std::size_t* slot = which == 0 ? kZa : kZf;
          for (std::size_t d = 0; d < 2; ++d) {
            auto f = [&](std::size_t k) { return which == 0 ? r[k].f_za[d] : r[k].f_zf[d]; };
            const double p0 = f(0);
            const double pxx = f(1) - p0;
            const double pyy = f(2) - p0;
            cell[slot[0] + d] = p0;
            cell[slot[1] + d] = pxx;
            cell[slot[2] + d] = f(3) - p0 - pxx - pyy;
            cell[slot[3] + d] = pyy;
            cell[slot[4] + d] = f(4) - p0;
            cell[slot[5] + d] = f(5) - p0;
          }
        }
      }
    });
  } catch (const std::bad_alloc&) {
    return Status::ErrorInvalidArgument;
  }
  return Status::Ok;
}

Status stance_ik_two_link(const PlanarChain& chain, const double* coupling, std::size_t link,
                          double offset, std::size_t knee_link, double l1, double l2,
                          int knee_direction, const double* limits, double singularity_tol,
                          std::size_t n, const double* target, double* u,
                          unsigned char* valid) noexcept {
  constexpr std::size_t kNu = 4;
  if (chain.n() < 2 || !chain.consistent() || link >= chain.n() || knee_link >= chain.n() ||
      coupling == nullptr || limits == nullptr ||
      (n > 0 && (target == nullptr || u == nullptr || valid == nullptr)))
    return Status::ErrorInvalidArgument;
  try {
    const std::size_t nq = chain.n();
    Kinematics fk(nq);
    std::vector<double> q(nq, 0.0), gp(3 * nq);
    const double two_pi = 2.0 * 3.14159265358979323846;
    // Foot and knee positions relative to the shoulder (carriers at zero) for u.
    auto place = [&](double a0, double a1, V2& foot, V2& knee) {
      for (std::size_t i = 0; i < nq; ++i)
        q[i] = coupling[i * kNu + 2] * a0 + coupling[i * kNu + 3] * a1;
      fk.update(chain, q.data());
      foot = fk.point(link, offset);
      knee = fk.distal[knee_link];
    };
    auto branch_ok = [knee_direction](V2 foot, V2 knee) {
      const double cross = foot.x * knee.y - foot.y * knee.x;
      return knee_direction != 0 ? (-knee_direction * cross) > 0 : true;
    };
    const double mid = 0.5 * (limits[0] + limits[1]);
    for (std::size_t b = 0; b < n; ++b) {
      const double tx = target[2 * b], ty = target[2 * b + 1];
      const double r2 = tx * tx + ty * ty;
      double cos_k = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2);
      cos_k = cos_k < -1.0 ? -1.0 : (cos_k > 1.0 ? 1.0 : cos_k);
      double best0 = 0.0, best1 = 0.0;
      V2 foot{}, knee{};
      bool found = false;
      for (double sign : {1.0, -1.0}) {
        const double a1 = sign * std::acos(cos_k);
        double a0 = std::atan2(ty, tx) - std::atan2(l2 * std::sin(a1), l1 + l2 * std::cos(a1));
        a0 = a0 - two_pi * std::nearbyint((a0 - mid) / two_pi);
        place(a0, a1, foot, knee);
        if (branch_ok(foot, knee)) {
          best0 = a0;
          best1 = a1;
          found = true;
          break;
        }
      }
      u[2 * b] = best0;
      u[2 * b + 1] = best1;
      if (!found) place(best0, best1, foot, knee);  // else fk already holds this pose
      point_g(chain, fk, link, foot, gp.data());
      double ju[2][2];
      for (std::size_t r = 0; r < 2; ++r)
        for (std::size_t a = 0; a < 2; ++a) {
          double s = 0.0;
          for (std::size_t i = 0; i < nq; ++i) s += gp[r * nq + i] * coupling[i * kNu + 2 + a];
          ju[r][a] = s;
        }
      // Singular values of J_u in closed form: Q + R and |Q - R|.
      const double e = 0.5 * (ju[0][0] + ju[1][1]), f = 0.5 * (ju[0][0] - ju[1][1]);
      const double gg = 0.5 * (ju[1][0] + ju[0][1]), hh = 0.5 * (ju[1][0] - ju[0][1]);
      const double sq = std::hypot(e, hh), sr = std::hypot(f, gg);
      const double smax = sq + sr;
      const double cond = std::fabs(sq - sr) / (smax > 1e-300 ? smax : 1e-300);
      const double res = std::hypot(foot.x - tx, foot.y - ty);
      const bool within = best0 >= limits[0] - 1e-12 && best0 <= limits[1] + 1e-12 &&
                          best1 >= limits[2] - 1e-12 && best1 <= limits[3] + 1e-12;
      const bool ok = res < 1e-10 && within && cond >= singularity_tol && branch_ok(foot, knee) &&
                      std::isfinite(best0) && std::isfinite(best1);
      valid[b] = ok ? 1 : 0;
    }
  } catch (const std::bad_alloc&) {
    return Status::ErrorInvalidArgument;
  }
  return Status::Ok;
}

}  // namespace strideplan
