"""Planar serial-chain dynamics by screw theory in numpy (thesis 4.2.1, eq. 4.4-4.32), vectorised
over states: the reference the compiled chain evaluation (:mod:`strideplan.chain`) is held against.

For every link ``k`` of a :class:`~strideplan.chain.Chain` the first-order influence coefficient
matrix ``G_k`` (eq. 4.9) maps joint rates to the centre-of-mass twist ``(x_dot, y_dot, omega)``;
its partial derivatives ``dG_k/dq_j`` form the second-order matrix ``G*_k`` (eq. 4.14). From them

    M = sum_k G_k^T N_k G_k                         (eq. 4.27)
    H = sum_k (G_k^T N_k) (x) G*_k,  c = qd^T H qd  (eq. 4.28; ``H[i, j, l]`` below)
    M qdd + qd^T H qd - sum_k G_k^T (F^g_k + F^e_k) - tau = 0        (eq. 4.31)

Every function takes arrays with a leading batch axis ``N`` (one row per state) and loops only over
links and joints, never over states.

Joint coordinates as in :mod:`strideplan.chain`. :func:`chain_point_terms` and
:func:`chain_dynamics_terms` take and return what the compiled functions of the same names in
:mod:`strideplan.chain` do.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from strideplan.chain import Chain, rate_blocks

__all__ = [
    "bias_forces",
    "chain_dynamics_terms",
    "chain_point_terms",
    "forward_dynamics",
    "forward_kinematics",
    "gravity_forces",
    "h_tensor",
    "influence_matrices",
    "inverse_dynamics",
    "kinetic_energy",
    "mass_matrix",
    "point_jacobian",
    "point_jacobian_bias",
    "potential_energy",
]

FloatArray = NDArray[np.float64]


def _perp(a: FloatArray) -> FloatArray:
    """z cross a for planar vectors (..., 2)."""
    return np.stack([-a[..., 1], a[..., 0]], axis=-1)


def _f64(a: object) -> FloatArray:
    """``a`` as a float64 array (keeps numpy's typed API honest for mypy)."""
    return np.asarray(a, dtype=np.float64)


def _unit(theta: FloatArray) -> FloatArray:
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def forward_kinematics(chain: Chain, q: ArrayLike) -> dict[str, FloatArray]:
    """Positions of every joint, centre of mass and distal point.

    Returns a dict with ``theta`` (N, n) link orientations, ``joint`` (N, n, 2) joint locations
    ``r_i``, ``axis`` (N, n, 2) prismatic axis directions (zeros for revolute joints), ``com``
    (N, n, 2) and ``distal`` (N, n, 2).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    nb = q.shape[0]
    theta = np.zeros((nb, chain.n))
    joint = np.zeros((nb, chain.n, 2))
    axis = np.zeros((nb, chain.n, 2))
    com = np.zeros((nb, chain.n, 2))
    distal = np.zeros((nb, chain.n, 2))
    prev_theta = np.zeros(nb)
    prev_end = np.zeros((nb, 2))
    for i in range(chain.n):
        if chain.kinds[i] == "revolute":
            th = prev_theta + q[:, i]
            r = prev_end
        else:
            th = prev_theta
            axis[:, i] = _unit(prev_theta + chain.axis_angle[i])
            r = prev_end + q[:, i, None] * axis[:, i]
        e = _unit(th)
        theta[:, i] = th
        joint[:, i] = r
        com[:, i] = r + chain.com[i] * e
        distal[:, i] = r + chain.length[i] * e
        prev_theta, prev_end = th, distal[:, i]
    return {"theta": theta, "joint": joint, "axis": axis, "com": com, "distal": distal}


def _point_g(chain: Chain, fk: dict[str, FloatArray], k: int, p: FloatArray) -> FloatArray:
    """Influence matrix (N, 3, n) of a point ``p`` (N, 2) rigidly attached to link ``k``."""
    nb = p.shape[0]
    g = np.zeros((nb, 3, chain.n))
    for i in range(k + 1):
        if chain.kinds[i] == "revolute":
            d = p - fk["joint"][:, i]
            g[:, 0, i] = -d[:, 1]
            g[:, 1, i] = d[:, 0]
            g[:, 2, i] = 1.0
        else:
            g[:, 0:2, i] = fk["axis"][:, i]
    return g


def _dpos(chain: Chain, fk: dict[str, FloatArray], p: FloatArray, k: int, j: int) -> FloatArray:
    """d p / d q_j for a point ``p`` on link ``k`` (zero for j > k)."""
    if j > k:
        return np.zeros_like(p)
    if chain.kinds[j] == "revolute":
        return _perp(p - fk["joint"][:, j])
    return fk["axis"][:, j]


def _dpoint_g(chain: Chain, fk: dict[str, FloatArray], k: int, p: FloatArray) -> FloatArray:
    """Second-order influence (N, n_j, 3, n_i): d g_{k i} / d q_j (eq. 4.14) for point ``p``."""
    nb = p.shape[0]
    n = chain.n
    dg = np.zeros((nb, n, 3, n))
    for j in range(k + 1):
        dp = _dpos(chain, fk, p, k, j)
        for i in range(k + 1):
            if chain.kinds[i] == "revolute":
                # r_i moves with q_j only for joints j proximal to i.
                dr = _dpos(chain, fk, fk["joint"][:, i], i - 1, j) if j < i else np.zeros_like(dp)
                dd = dp - dr
                dg[:, j, 0, i] = -dd[:, 1]
                dg[:, j, 1, i] = dd[:, 0]
            elif j < i and chain.kinds[j] == "revolute":
                dg[:, j, 0:2, i] = _perp(fk["axis"][:, i])
    return dg


def influence_matrices(chain: Chain, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``G`` (N, n_links, 3, n) and ``G*`` as ``dG`` (N, n_links, n_j, 3, n_i) at the COMs."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    fk = forward_kinematics(chain, q)
    g = np.stack([_point_g(chain, fk, k, fk["com"][:, k]) for k in range(chain.n)], axis=1)
    dg = np.stack([_dpoint_g(chain, fk, k, fk["com"][:, k]) for k in range(chain.n)], axis=1)
    return g, dg


def _n_diag(chain: Chain) -> FloatArray:
    return np.array([[m, m, inertia] for m, inertia in zip(chain.mass, chain.inertia, strict=True)])


def mass_matrix(chain: Chain, q: ArrayLike) -> FloatArray:
    """``M`` (N, n, n), eq. 4.27, plus the armature on the diagonal."""
    g, _ = influence_matrices(chain, q)
    nd = _n_diag(chain)
    m = np.einsum("bkri,kr,bkrj->bij", g, nd, g)
    return _f64(m + np.diag(chain.armature))


def h_tensor(chain: Chain, q: ArrayLike) -> FloatArray:
    """``H`` (N, n, n, n), eq. 4.28: the velocity-product torques are ``c_i = H[i, j, l] qd_j qd_l``."""
    g, dg = influence_matrices(chain, q)
    nd = _n_diag(chain)
    return _f64(np.einsum("bkri,kr,bkjrl->bijl", g, nd, dg))


def bias_forces(chain: Chain, q: ArrayLike, qd: ArrayLike) -> FloatArray:
    """Velocity-product torques ``qd^T H qd`` (N, n) without forming ``H``."""
    g, dg = influence_matrices(chain, q)
    qd = np.atleast_2d(np.asarray(qd, dtype=float))
    nd = _n_diag(chain)
    gdot_qd = np.einsum("bj,bkjrl,bl->bkr", qd, dg, qd)  # G_k-dot qd, eq. 4.13
    return _f64(np.einsum("bkri,kr,bkr->bi", g, nd, gdot_qd))


def gravity_forces(chain: Chain, q: ArrayLike) -> FloatArray:
    """Joint torques of gravity ``sum_k G_k^T F^g_k`` (N, n), eq. 4.30."""
    g, _ = influence_matrices(chain, q)
    weight = -chain.gravity * np.asarray(chain.mass)
    return _f64(np.einsum("bki,k->bi", g[:, :, 1, :], weight))


def point_jacobian(chain: Chain, q: ArrayLike, link: int, offset: float) -> FloatArray:
    """Translational Jacobian (N, 2, n) of the point ``offset`` along link ``link``."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    fk = forward_kinematics(chain, q)
    p = fk["joint"][:, link] + offset * _unit(fk["theta"][:, link])
    return _point_g(chain, fk, link, p)[:, 0:2, :]


def point_jacobian_bias(
    chain: Chain, q: ArrayLike, qd: ArrayLike, link: int, offset: float
) -> FloatArray:
    """``J-dot qd`` (N, 2) of a point: its acceleration when ``qdd = 0``."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    qd = np.atleast_2d(np.asarray(qd, dtype=float))
    fk = forward_kinematics(chain, q)
    p = fk["joint"][:, link] + offset * _unit(fk["theta"][:, link])
    dg = _dpoint_g(chain, fk, link, p)
    return _f64(np.einsum("bj,bjrl,bl->br", qd, dg[:, :, 0:2, :], qd))


def inverse_dynamics(
    chain: Chain,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    *,
    point_forces: Sequence[tuple[int, float, ArrayLike]] = (),
) -> FloatArray:
    """Joint forces ``tau`` (N, n) that produce ``qdd``, eq. 4.31.

    ``point_forces`` lists external forces ``(link, offset, F (N, 2))`` applied at a point of a
    link (e.g. the ground reaction at the foot); they enter as ``J^T F`` (eq. 4.30).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    qdd = np.atleast_2d(np.asarray(qdd, dtype=float))
    tau = np.einsum("bij,bj->bi", mass_matrix(chain, q), qdd) + bias_forces(chain, q, qd)
    tau -= gravity_forces(chain, q)
    for link, offset, force in point_forces:
        jac = point_jacobian(chain, q, link, offset)
        tau -= np.einsum("bri,br->bi", jac, np.atleast_2d(np.asarray(force, dtype=float)))
    return _f64(tau)


def forward_dynamics(
    chain: Chain,
    q: ArrayLike,
    qd: ArrayLike,
    tau: ArrayLike,
    *,
    point_forces: Sequence[tuple[int, float, ArrayLike]] = (),
) -> FloatArray:
    """Joint accelerations ``qdd`` (N, n), eq. 4.32."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    rhs = np.atleast_2d(np.asarray(tau, dtype=float)) + gravity_forces(chain, q)
    rhs = rhs - bias_forces(chain, q, qd)
    for link, offset, force in point_forces:
        jac = point_jacobian(chain, q, link, offset)
        rhs += np.einsum("bri,br->bi", jac, np.atleast_2d(np.asarray(force, dtype=float)))
    return _f64(np.linalg.solve(mass_matrix(chain, q), rhs[..., None])[..., 0])


def kinetic_energy(chain: Chain, q: ArrayLike, qd: ArrayLike) -> FloatArray:
    """``0.5 qd^T M qd`` (N,), armature included."""
    qd = np.atleast_2d(np.asarray(qd, dtype=float))
    return _f64(0.5 * np.einsum("bi,bij,bj->b", qd, mass_matrix(chain, q), qd))


def potential_energy(chain: Chain, q: ArrayLike) -> FloatArray:
    """Gravitational potential energy (N,) relative to ``y = 0``."""
    fk = forward_kinematics(chain, q)
    return _f64(chain.gravity * np.einsum("bk,k->b", fk["com"][:, :, 1], np.asarray(chain.mass)))


def chain_point_terms(
    chain: Chain, q: ArrayLike, qd: ArrayLike | None, link: int, offset: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Position (N, 2), Jacobian (N, 2, n) and ``J-dot qd`` (R, N, 2) of a point, as
    :func:`strideplan.chain.chain_point_terms`."""
    q = np.atleast_2d(np.asarray(q, dtype=np.float64))
    rates = rate_blocks(q, qd)
    fk = forward_kinematics(chain, q)
    pos = fk["joint"][:, link] + offset * _unit(fk["theta"][:, link])
    jac = point_jacobian(chain, q, link, offset)
    jbias = np.zeros((rates.shape[0], q.shape[0], 2))
    for s, r in enumerate(rates):
        jbias[s] = point_jacobian_bias(chain, q, r, link, offset)
    return pos, jac, jbias


def chain_dynamics_terms(
    chain: Chain, q: ArrayLike, qd: ArrayLike | None
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``M`` (N, n, n), gravity torques (N, n) and ``qd^T H qd`` (R, N, n), as
    :func:`strideplan.chain.chain_dynamics_terms`."""
    q = np.atleast_2d(np.asarray(q, dtype=np.float64))
    rates = rate_blocks(q, qd)
    bias = np.zeros(rates.shape)
    for s, r in enumerate(rates):
        bias[s] = bias_forces(chain, q, r)
    return mass_matrix(chain, q), gravity_forces(chain, q), bias
