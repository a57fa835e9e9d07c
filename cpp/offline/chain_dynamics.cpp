/// @file chain_dynamics.cpp
/// Planar chain dynamics by screw theory (thesis 4.2.1; see chain_dynamics.hpp): M = sum G_k^T N_k
/// G_k (eq. 4.27), the gravity torques (eq. 4.30) and c = qd^T H qd (eq. 4.28) from the influence
/// matrices G_k and dG_k of chain_terms.hpp, and a point's Jacobian and its bias.
#include "strideplan/chain_dynamics.hpp"

#include <cstddef>
#include <new>
#include <vector>

#include "chain_terms.hpp"

namespace strideplan {

bool PlanarChain::consistent() const noexcept {
  const std::size_t k = kinds.size();
  return axis_angle.size() == k && length.size() == k && com.size() == k && mass.size() == k &&
         inertia.size() == k && armature.size() == k;
}

using detail::contract;
using detail::dpoint_g;
using detail::Kinematics;
using detail::point_g;
using detail::sizes_ok;
using detail::V2;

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

Status chain_point(const PlanarChain& chain, std::size_t link, double offset, std::size_t n_states,
                   const double* q, std::size_t n_rates, const double* qd, double* position,
                   double* jacobian, double* jacobian_bias) noexcept {
  if (!sizes_ok(chain, n_states, q, n_rates, qd) || link >= chain.n())
    return Status::ErrorInvalidArgument;
  try {
    const std::size_t n = chain.n();
    Kinematics fk(n);
    std::vector<double> g(3 * n);
    std::vector<double> dg(3 * n * n);
    for (std::size_t b = 0; b < n_states; ++b) {
      fk.update(chain, q + b * n);
      const V2 p = fk.point(link, offset);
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

}  // namespace strideplan
