/// @file chain_terms.hpp
/// The screw-theory terms of a planar chain (thesis 4.2.1, not API) that chain_dynamics.cpp and
/// stance.cpp both evaluate: forward kinematics, a point's first-order influence matrix G (eq. 4.9)
/// and its partial derivatives dG/dq_j (eq. 4.14), and their contraction with the rates,
/// G-dot qd (eq. 4.13). The same mathematics, term for term, as
/// python/strideplan/reference/dynamics.py.
/// Private to cpp/src and of internal linkage (an unnamed namespace): each including file
/// compiles its own copy, which GCC inlines and clones as it would within that file; with inline
/// (comdat) definitions it keeps contract_sparse out of line in the stance evaluator's rate loop.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "strideplan/chain_dynamics.hpp"

namespace strideplan::detail {
namespace {

struct V2 {
  double x;
  double y;
};

V2 sub(V2 a, V2 b) { return {a.x - b.x, a.y - b.y}; }
V2 perp(V2 a) { return {-a.y, a.x}; }  // z cross a

/// Forward kinematics of one state (forward_kinematics in reference/dynamics.py). Each link keeps
/// its direction e(theta) (the foot point reuses it) and each prismatic joint memoises its axis:
/// the shoulder carriers' axes never change, which saves two thirds of the trigonometry.
struct Kinematics {
  std::vector<double> theta;
  std::vector<V2> joint, axis, com, distal, dir;
  std::vector<double> axis_arg;  // argument of the memoised axis (NaN: none yet)

  explicit Kinematics(std::size_t n)
      : theta(n),
        joint(n),
        axis(n),
        com(n),
        distal(n),
        dir(n),
        axis_arg(n, std::numeric_limits<double>::quiet_NaN()) {}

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
        if (!(a == axis_arg[i])) {
          axis[i] = {std::cos(a), std::sin(a)};
          axis_arg[i] = a;
        }
        ax = axis[i];
        r = {prev_end.x + q[i] * ax.x, prev_end.y + q[i] * ax.y};
      }
      // A prismatic link keeps the previous link's direction.
      const V2 e = c.kinds[i] == JointKind::Revolute ? V2{std::cos(th), std::sin(th)}
                                                     : (i == 0 ? V2{1.0, 0.0} : dir[i - 1]);
      theta[i] = th;
      joint[i] = r;
      axis[i] = ax;
      dir[i] = e;
      com[i] = {r.x + c.com[i] * e.x, r.y + c.com[i] * e.y};
      distal[i] = {r.x + c.length[i] * e.x, r.y + c.length[i] * e.y};
      prev_theta = th;
      prev_end = distal[i];
    }
  }

  /// The point `offset` along link `link`.
  V2 point(std::size_t link, double offset) const {
    return {joint[link].x + offset * dir[link].x, joint[link].y + offset * dir[link].y};
  }
};

// The helpers below take the joint count N as a template argument when it is known (0: read it
// from the chain), so that the stance evaluator's loops have fixed bounds.

/// Influence matrix g (3, n) row-major of point p on link k (_point_g in reference/dynamics.py);
/// columns > k are zero.
template <std::size_t N = 0>
void point_g(const PlanarChain& c, const Kinematics& fk, std::size_t k, V2 p, double* g) {
  const std::size_t n = N != 0 ? N : c.n();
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

/// d p / d q_j of a point p on link k (_dpos in reference/dynamics.py).
V2 dpos(const PlanarChain& c, const Kinematics& fk, V2 p, std::size_t k, std::size_t j) {
  if (j > k) return {0.0, 0.0};
  if (c.kinds[j] == JointKind::Revolute) return perp(sub(p, fk.joint[j]));
  return fk.axis[j];
}

/// Second-order influence dg (n_j, 3, n_i) of point p on link k (_dpoint_g in
/// reference/dynamics.py); entries for j > k or i > k are zero.
template <std::size_t N = 0>
void dpoint_g(const PlanarChain& c, const Kinematics& fk, std::size_t k, V2 p, double* dg) {
  const std::size_t n = N != 0 ? N : c.n();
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
template <std::size_t N = 0>
void contract(const double* dg, const double* qd, std::size_t n_runtime, std::size_t k,
              std::size_t rows, double* out) {
  const std::size_t n = N != 0 ? N : n_runtime;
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

/// The structurally nonzero entries of dpoint_g for a point on link k: per row j, the columns l
/// with dg[j, :, l] != 0 for every configuration. Zero are: j > k or l > k; a prismatic column l
/// unless a revolute joint j < l turns its axis; a revolute column l for a prismatic j < l (the
/// point and joint l translate together, dd = axis_j - axis_j = 0 exactly).
struct DgPattern {
  std::vector<std::size_t> rows;               // rows j with a nonzero entry
  std::vector<std::vector<std::size_t>> cols;  // their nonzero columns l, increasing

  DgPattern(const PlanarChain& c, std::size_t k) {
    for (std::size_t j = 0; j <= k; ++j) {
      std::vector<std::size_t> ls;
      for (std::size_t l = 0; l <= k; ++l) {
        const bool nonzero = c.kinds[l] == JointKind::Revolute
                                 ? (c.kinds[j] != JointKind::Prismatic || j >= l)
                                 : (j < l && c.kinds[j] == JointKind::Revolute);
        if (nonzero) ls.push_back(l);
      }
      if (!ls.empty()) {
        rows.push_back(j);
        cols.push_back(std::move(ls));
      }
    }
  }
};

/// contract() over the pattern's entries only: the same sums in the same order without their
/// +-0 terms, so the same bits.
template <std::size_t N = 0>
void contract_sparse(const double* dg, const double* qd, std::size_t n_runtime,
                     const DgPattern& pat, std::size_t rows, double* out) {
  const std::size_t n = N != 0 ? N : n_runtime;
  for (std::size_t r = 0; r < rows; ++r) {
    double s = 0.0;
    for (std::size_t m = 0; m < pat.rows.size(); ++m) {
      const std::size_t j = pat.rows[m];
      double t = 0.0;
      for (const std::size_t l : pat.cols[m]) t += dg[(j * 3 + r) * n + l] * qd[l];
      s += qd[j] * t;
    }
    out[r] = s;
  }
}

/// Whether a chain and its state batch can be evaluated: a non-empty consistent chain, `q` given
/// when there are states, `qd` when there are rates too.
bool sizes_ok(const PlanarChain& c, std::size_t n_states, const double* q, std::size_t n_rates,
              const double* qd) {
  if (c.n() == 0 || !c.consistent()) return false;
  if (n_states > 0 && q == nullptr) return false;
  if (n_rates > 0 && n_states > 0 && qd == nullptr) return false;
  return true;
}

}  // namespace
}  // namespace strideplan::detail
