/// @file offline.cpp
/// Planar chain dynamics for the offline tabulation (see offline.hpp). The same mathematics, term
/// for term, as python/strideplan/dynamics.py: first-order influence matrices G_k (eq. 4.9), their
/// partial derivatives dG_k/dq_j (eq. 4.14), M = sum G^T N G, c = qd^T H qd.
#include "strideplan/offline.hpp"

#include <cmath>
#include <new>

namespace strideplan {

bool PlanarChain::consistent() const noexcept {
  const std::size_t k = kinds.size();
  return axis_angle.size() == k && length.size() == k && com.size() == k && mass.size() == k &&
         inertia.size() == k && armature.size() == k;
}

namespace {

struct V2 {
  double x;
  double y;
};

V2 sub(V2 a, V2 b) { return {a.x - b.x, a.y - b.y}; }
V2 perp(V2 a) { return {-a.y, a.x}; }  // z cross a

/// Forward kinematics of one state (forward_kinematics in dynamics.py).
struct Kinematics {
  std::vector<double> theta;
  std::vector<V2> joint, axis, com, distal;

  explicit Kinematics(std::size_t n) : theta(n), joint(n), axis(n), com(n), distal(n) {}

  void update(const PlanarChain& c, const double* q) {
    double prev_theta = 0.0;
    V2 prev_end{0.0, 0.0};
    for (std::size_t i = 0; i < c.n(); ++i) {
      double th = prev_theta;
      V2 r = prev_end;
      V2 ax{0.0, 0.0};
      if (c.kinds[i] == JointKind::Revolute) {
        th = prev_theta + q[i];
      } else {
        const double a = prev_theta + c.axis_angle[i];
        ax = {std::cos(a), std::sin(a)};
        r = {prev_end.x + q[i] * ax.x, prev_end.y + q[i] * ax.y};
      }
      const V2 e{std::cos(th), std::sin(th)};
      theta[i] = th;
      joint[i] = r;
      axis[i] = ax;
      com[i] = {r.x + c.com[i] * e.x, r.y + c.com[i] * e.y};
      distal[i] = {r.x + c.length[i] * e.x, r.y + c.length[i] * e.y};
      prev_theta = th;
      prev_end = distal[i];
    }
  }
};

/// Influence matrix g (3, n) row-major of point p on link k (_point_g); columns > k are zero.
void point_g(const PlanarChain& c, const Kinematics& fk, std::size_t k, V2 p, double* g) {
  const std::size_t n = c.n();
  for (std::size_t e = 0; e < 3 * n; ++e) g[e] = 0.0;
  for (std::size_t i = 0; i <= k; ++i) {
    if (c.kinds[i] == JointKind::Revolute) {
      const V2 d = sub(p, fk.joint[i]);
      g[i] = -d.y;
      g[n + i] = d.x;
      g[2 * n + i] = 1.0;
    } else {
      g[i] = fk.axis[i].x;
      g[n + i] = fk.axis[i].y;
    }
  }
}

/// d p / d q_j of a point p on link k (_dpos).
V2 dpos(const PlanarChain& c, const Kinematics& fk, V2 p, std::size_t k, std::size_t j) {
  if (j > k) return {0.0, 0.0};
  if (c.kinds[j] == JointKind::Revolute) return perp(sub(p, fk.joint[j]));
  return fk.axis[j];
}

/// Second-order influence dg (n_j, 3, n_i) of point p on link k (_dpoint_g); entries for j > k or
/// i > k are zero.
void dpoint_g(const PlanarChain& c, const Kinematics& fk, std::size_t k, V2 p, double* dg) {
  const std::size_t n = c.n();
  for (std::size_t e = 0; e < 3 * n * n; ++e) dg[e] = 0.0;
  for (std::size_t j = 0; j <= k; ++j) {
    const V2 dp = dpos(c, fk, p, k, j);
    double* row = dg + j * 3 * n;
    for (std::size_t i = 0; i <= k; ++i) {
      if (c.kinds[i] == JointKind::Revolute) {
        // r_i moves with q_j only for joints j proximal to i.
        const V2 dr = j < i ? dpos(c, fk, fk.joint[i], i - 1, j) : V2{0.0, 0.0};
        const V2 dd = sub(dp, dr);
        row[i] = -dd.y;
        row[n + i] = dd.x;
      } else if (j < i && c.kinds[j] == JointKind::Revolute) {
        const V2 pa = perp(fk.axis[i]);
        row[i] = pa.x;
        row[n + i] = pa.y;
      }
    }
  }
}

/// out[r] = sum_j sum_l qd_j dg[j, r, l] qd_l for r < rows (G-dot qd, eq. 4.13), dg of a point
/// on link k (zero for j > k or l > k).
void contract(const double* dg, const double* qd, std::size_t n, std::size_t k, std::size_t rows,
              double* out) {
  for (std::size_t r = 0; r < rows; ++r) {
    double s = 0.0;
    for (std::size_t j = 0; j <= k; ++j) {
      double t = 0.0;
      for (std::size_t l = 0; l <= k; ++l) t += dg[(j * 3 + r) * n + l] * qd[l];
      s += qd[j] * t;
    }
    out[r] = s;
  }
}

bool sizes_ok(const PlanarChain& c, std::size_t n_states, const double* q, std::size_t n_rates,
              const double* qd) {
  if (c.n() == 0 || !c.consistent()) return false;
  if (n_states > 0 && q == nullptr) return false;
  if (n_rates > 0 && n_states > 0 && qd == nullptr) return false;
  return true;
}

}  // namespace

Status chain_dynamics(const PlanarChain& chain, std::size_t n_states, const double* q,
                      std::size_t n_rates, const double* qd, double* mass_matrix,
                      double* gravity_torques, double* bias) noexcept {
  if (!sizes_ok(chain, n_states, q, n_rates, qd)) return Status::ErrorInvalidArgument;
  try {
    const std::size_t n = chain.n();
    Kinematics fk(n);
    std::vector<double> g(n * 3 * n);       // G_k (3, n) per link
    std::vector<double> dg(n * 3 * n * n);  // dG_k (n_j, 3, n_i) per link
    std::vector<double> gdot(3);
    for (std::size_t b = 0; b < n_states; ++b) {
      const double* qb = q + b * n;
      fk.update(chain, qb);
      for (std::size_t k = 0; k < n; ++k) {
        point_g(chain, fk, k, fk.com[k], g.data() + k * 3 * n);
        if (bias != nullptr && n_rates > 0)
          dpoint_g(chain, fk, k, fk.com[k], dg.data() + k * 3 * n * n);
      }
      if (mass_matrix != nullptr) {
        double* mb = mass_matrix + b * n * n;
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t j = 0; j < n; ++j) {
            double s = 0.0;
            for (std::size_t k = 0; k < n; ++k) {
              const double* gk = g.data() + k * 3 * n;
              const double nd[3] = {chain.mass[k], chain.mass[k], chain.inertia[k]};
              for (std::size_t r = 0; r < 3; ++r) s += gk[r * n + i] * nd[r] * gk[r * n + j];
            }
            mb[i * n + j] = s + (i == j ? chain.armature[i] : 0.0);
          }
        }
      }
      if (gravity_torques != nullptr) {
        double* tb = gravity_torques + b * n;
        for (std::size_t i = 0; i < n; ++i) {
          double s = 0.0;
          for (std::size_t k = 0; k < n; ++k)
            s += g[k * 3 * n + n + i] * (-chain.gravity * chain.mass[k]);
          tb[i] = s;
        }
      }
      if (bias != nullptr) {
        for (std::size_t s = 0; s < n_rates; ++s) {
          const double* qds = qd + (s * n_states + b) * n;
          double* cb = bias + (s * n_states + b) * n;
          for (std::size_t i = 0; i < n; ++i) cb[i] = 0.0;
          for (std::size_t k = 0; k < n; ++k) {
            contract(dg.data() + k * 3 * n * n, qds, n, k, 3, gdot.data());
            const double* gk = g.data() + k * 3 * n;
            const double nd[3] = {chain.mass[k], chain.mass[k], chain.inertia[k]};
            for (std::size_t i = 0; i < n; ++i)
              for (std::size_t r = 0; r < 3; ++r) cb[i] += gk[r * n + i] * nd[r] * gdot[r];
          }
        }
      }
    }
  } catch (const std::bad_alloc&) {
    return Status::ErrorInvalidArgument;
  }
  return Status::Ok;
}

Status chain_point(const PlanarChain& chain, std::size_t link, double offset,
                   std::size_t n_states, const double* q, std::size_t n_rates, const double* qd,
                   double* position, double* jacobian, double* jacobian_bias) noexcept {
  if (!sizes_ok(chain, n_states, q, n_rates, qd) || link >= chain.n())
    return Status::ErrorInvalidArgument;
  try {
    const std::size_t n = chain.n();
    Kinematics fk(n);
    std::vector<double> g(3 * n);
    std::vector<double> dg(3 * n * n);
    for (std::size_t b = 0; b < n_states; ++b) {
      fk.update(chain, q + b * n);
      const double th = fk.theta[link];
      const V2 p{fk.joint[link].x + offset * std::cos(th), fk.joint[link].y + offset * std::sin(th)};
      if (position != nullptr) {
        position[2 * b] = p.x;
        position[2 * b + 1] = p.y;
      }
      if (jacobian != nullptr) {
        point_g(chain, fk, link, p, g.data());
        double* jb = jacobian + b * 2 * n;
        for (std::size_t e = 0; e < 2 * n; ++e) jb[e] = g[e];
      }
      if (jacobian_bias != nullptr && n_rates > 0) {
        dpoint_g(chain, fk, link, p, dg.data());
        for (std::size_t s = 0; s < n_rates; ++s)
          contract(dg.data(), qd + (s * n_states + b) * n, n, link, 2,
                   jacobian_bias + (s * n_states + b) * 2);
      }
    }
  } catch (const std::bad_alloc&) {
    return Status::ErrorInvalidArgument;
  }
  return Status::Ok;
}

Status stance_sdfe(const PlanarChain& chain, const double* coupling, std::size_t link,
                   double offset, const double* drive_inertia, std::size_t n_states,
                   const double* q, const unsigned char* valid, std::size_t n_rates,
                   const double* sd, const double* sdd, const StanceSdfeOut& out) noexcept {
  constexpr std::size_t nu = 4;
  if (!sizes_ok(chain, n_states, q, 0, nullptr) || chain.n() < 2 || link >= chain.n() ||
      coupling == nullptr || drive_inertia == nullptr ||
      (n_states > 0 && valid == nullptr) ||
      (n_rates > 0 && n_states > 0 && (sd == nullptr || sdd == nullptr)))
    return Status::ErrorInvalidArgument;
  try {
    const std::size_t n = chain.n();
    Kinematics fk(n);
    std::vector<double> g(n * 3 * n), dg(n * 3 * n * n), gp(3 * n), dgp(3 * n * n);
    std::vector<double> mq(n * n), mu(nu * nu), tau_g(n), qdv(n), c(n), cg(n), gdot(3);
    std::vector<char> massless(n);
    for (std::size_t k = 0; k < n; ++k)
      massless[k] = chain.mass[k] == 0.0 && chain.inertia[k] == 0.0 ? 1 : 0;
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
      fk.update(chain, q + b * n);
      // Foot point: Jacobian J (2, n) (rows 0, 1 of gp) and second-order influence.
      const double th = fk.theta[link];
      const V2 p{fk.joint[link].x + offset * std::cos(th),
                 fk.joint[link].y + offset * std::sin(th)};
      point_g(chain, fk, link, p, gp.data());
      dpoint_g(chain, fk, link, p, dgp.data());
      // J_u = (J B)[:, 2:4].
      double ju[2][2];
      for (std::size_t r = 0; r < 2; ++r)
        for (std::size_t a = 0; a < 2; ++a) {
          double s = 0.0;
          for (std::size_t i = 0; i < n; ++i) s += gp[r * n + i] * coupling[i * nu + 2 + a];
          ju[r][a] = s;
        }
      const double det = ju[0][0] * ju[1][1] - ju[0][1] * ju[1][0];
      const double inv[2][2] = {{ju[1][1] / det, -ju[0][1] / det},
                                {-ju[1][0] / det, ju[0][0] / det}};
      put4(out.jac_u, b, ju[0][0], ju[0][1], ju[1][0], ju[1][1]);
      // T = -J_u^-T, Tinv = -J_u^T.
      put4(out.T, b, -inv[0][0], -inv[1][0], -inv[0][1], -inv[1][1]);
      put4(out.Tinv, b, -ju[0][0], -ju[1][0], -ju[0][1], -ju[1][1]);
      // Configuration terms: G_k, dG_k at the COMs, M, gravity torques.
      for (std::size_t k = 0; k < n; ++k) {
        point_g(chain, fk, k, fk.com[k], g.data() + k * 3 * n);
        if (!massless[k]) dpoint_g(chain, fk, k, fk.com[k], dg.data() + k * 3 * n * n);
      }
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
          double s = 0.0;
          for (std::size_t k = 0; k < n; ++k) {
            const double* gk = g.data() + k * 3 * n;
            const double nd[3] = {chain.mass[k], chain.mass[k], chain.inertia[k]};
            for (std::size_t r = 0; r < 3; ++r) s += gk[r * n + i] * nd[r] * gk[r * n + j];
          }
          mq[i * n + j] = s + (i == j ? chain.armature[i] : 0.0);
        }
        double s = 0.0;
        for (std::size_t k = 0; k < n; ++k)
          s += g[k * 3 * n + n + i] * (-chain.gravity * chain.mass[k]);
        tau_g[i] = s;
      }
      // M_U = B^T M B + diag(0, 0, I_d1, I_d2).
      for (std::size_t a = 0; a < nu; ++a)
        for (std::size_t e = 0; e < nu; ++e) {
          double s = 0.0;
          for (std::size_t i = 0; i < n; ++i) {
            double t = 0.0;
            for (std::size_t j = 0; j < n; ++j) t += mq[i * n + j] * coupling[j * nu + e];
            s += coupling[i * nu + a] * t;
          }
          mu[a * nu + e] = s + (a == e && a >= 2 ? drive_inertia[a - 2] : 0.0);
        }
      for (std::size_t s = 0; s < n_rates; ++s) {
        const std::size_t e = s * n_states + b;
        const double sdx = sd[2 * e], sdy = sd[2 * e + 1];
        // Foot at rest: s_dot + J_u u_dot = 0.
        const double ud0 = -(inv[0][0] * sdx + inv[0][1] * sdy);
        const double ud1 = -(inv[1][0] * sdx + inv[1][1] * sdy);
        const double uds[nu] = {sdx, sdy, ud0, ud1};
        for (std::size_t i = 0; i < n; ++i) {
          double t = 0.0;
          for (std::size_t a = 0; a < nu; ++a) t += coupling[i * nu + a] * uds[a];
          qdv[i] = t;
        }
        bool at_rest = true;
        for (std::size_t i = 0; i < n; ++i) at_rest = at_rest && qdv[i] == 0.0;
        double jb[2] = {0.0, 0.0};
        if (!at_rest) contract(dgp.data(), qdv.data(), n, link, 2, jb);
        const double rx = sdd[2 * e] + jb[0], ry = sdd[2 * e + 1] + jb[1];
        const double udd0 = -(inv[0][0] * rx + inv[0][1] * ry);
        const double udd1 = -(inv[1][0] * rx + inv[1][1] * ry);
        const double udds[nu] = {sdd[2 * e], sdd[2 * e + 1], udd0, udd1};
        // Velocity-product torques c = qd^T H qd (eq. 4.28); massless links (the shoulder
        // carriers) and states at rest contribute nothing.
        for (std::size_t i = 0; i < n; ++i) c[i] = 0.0;
        for (std::size_t k = 0; k < n && !at_rest; ++k) {
          if (massless[k]) continue;
          contract(dg.data() + k * 3 * n * n, qdv.data(), n, k, 3, gdot.data());
          const double* gk = g.data() + k * 3 * n;
          const double nd[3] = {chain.mass[k], chain.mass[k], chain.inertia[k]};
          for (std::size_t i = 0; i <= k; ++i)
            for (std::size_t r = 0; r < 3; ++r) c[i] += gk[r * n + i] * nd[r] * gdot[r];
        }
        for (std::size_t i = 0; i < n; ++i) cg[i] = c[i] - tau_g[i];
        // Generalised force n = M_U U_ddot + B^T (c - tau_g).
        double gen[nu];
        for (std::size_t a = 0; a < nu; ++a) {
          double t = 0.0;
          for (std::size_t e2 = 0; e2 < nu; ++e2) t += mu[a * nu + e2] * udds[e2];
          double v = 0.0;
          for (std::size_t i = 0; i < n; ++i) v += cg[i] * coupling[i * nu + a];
          gen[a] = t + v;
        }
        const double fzx = -gen[0], fzy = -gen[1];
        // F_za = F_zf - T n_u with T = -J_u^-T.
        const double tnx = -(inv[0][0] * gen[2] + inv[1][0] * gen[3]);
        const double tny = -(inv[0][1] * gen[2] + inv[1][1] * gen[3]);
        put2(out.ud, e, ud0, ud1);
        put2(out.udd, e, udd0, udd1);
        put2(out.f_zf, e, fzx, fzy);
        put2(out.f_za, e, fzx - tnx, fzy - tny);
        put2(out.tau_zf, e, gen[2], gen[3]);
      }
    }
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
  constexpr std::size_t nu = 4;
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
      for (std::size_t i = 0; i < nq; ++i) q[i] = coupling[i * nu + 2] * a0 + coupling[i * nu + 3] * a1;
      fk.update(chain, q.data());
      const double th = fk.theta[link];
      foot = {fk.joint[link].x + offset * std::cos(th), fk.joint[link].y + offset * std::sin(th)};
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
      for (double sign : {1.0, -1.0}) {
        const double a1 = sign * std::acos(cos_k);
        double a0 = std::atan2(ty, tx) - std::atan2(l2 * std::sin(a1), l1 + l2 * std::cos(a1));
        a0 = a0 - two_pi * std::nearbyint((a0 - mid) / two_pi);
        place(a0, a1, foot, knee);
        if (branch_ok(foot, knee)) {
          best0 = a0;
          best1 = a1;
          break;
        }
      }
      u[2 * b] = best0;
      u[2 * b + 1] = best1;
      place(best0, best1, foot, knee);
      point_g(chain, fk, link, foot, gp.data());
      double ju[2][2];
      for (std::size_t r = 0; r < 2; ++r)
        for (std::size_t a = 0; a < 2; ++a) {
          double s = 0.0;
          for (std::size_t i = 0; i < nq; ++i) s += gp[r * nq + i] * coupling[i * nu + 2 + a];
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
