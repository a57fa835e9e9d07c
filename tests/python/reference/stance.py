"""Numpy reference of the stance model and the SDFE (thesis 4.2.2, 5.2.2).

The stance equations of :mod:`strideplan.envelope` evaluated with the numpy screw theory of
:mod:`reference.dynamics`, state by state and without the compiled core: closed-form
inverse kinematics (law of cosines) for legs equivalent to two links, the joint rates that keep
the foot at rest, the four SDFE points and the table's cell coefficients. The tests hold
:func:`strideplan.stance.solve_ik`, :func:`strideplan.stance.stance_state`,
:func:`strideplan.sdfe_points` and :func:`strideplan.tabulate` (the compiled
``_core.stance_ik_two_link``, ``stance_sdfe`` and ``stance_coefficients``) against these, and
these against Pinocchio through :mod:`reference.dynamics`.

Shared with the working path, since they define the model rather than evaluate it: the stance
chain and coupling (:func:`strideplan.stance.stance_chain`), the branch and validity rule
(:func:`strideplan.stance.newton_ik`) and :class:`strideplan.stance.StanceState`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from reference.dynamics import (
    chain_dynamics_terms,
    chain_point_terms,
    forward_kinematics,
    point_jacobian,
)
from strideplan.chain import Chain
from strideplan.stance import (
    StanceState,
    as_state_batch,
    branch_ok,
    ik_targets,
    newton_ik,
    stance_chain,
    two_link_equivalent,
)

if TYPE_CHECKING:
    from strideplan.leg import Leg

__all__ = [
    "BASIS",
    "basis_coefficients",
    "cell_coefficients",
    "closed_form_ik",
    "foot_rel",
    "joint_rates",
    "sdfe_points",
    "solve_ik",
    "stance_sdfe",
    "stance_state",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: The six shoulder states ``(vx, vy, ax, ay)`` whose SDFE points give a table cell's coefficients:
#: rest, ``vx = 1``, ``vy = 1``, ``vx = vy = 1``, ``ax = 1``, ``ay = 1`` (tables/README.md).
BASIS = np.array(
    [[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [1, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    dtype=float,
)
# Cell layout (tables/README.md): first index of each (x, y) coefficient of F_za and F_zf.
_F_ZA = {"P0": 4, "xx": 6, "xy": 16, "yy": 18, "ax": 20, "ay": 22}
_F_ZF = {"P0": 8, "xx": 10, "xy": 24, "yy": 26, "ax": 28, "ay": 30}


def foot_rel(leg: Leg, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Foot relative to the shoulder (N, 2), knee point (N, 2) and d foot / d u (N, 2, 2), as
    :func:`strideplan.stance.foot_rel`."""
    chain, b = stance_chain(leg)
    q = np.concatenate([np.zeros((u.shape[0], 2)), u @ leg.C.T], axis=1)
    last = chain.n - 1
    distal = forward_kinematics(chain, q)["distal"]
    jac = point_jacobian(chain, q, last, chain.length[last]) @ b
    return distal[:, last], distal[:, 2], jac[:, :, 2:]


def closed_form_ik(leg: Leg, target: FloatArray, lengths: tuple[float, float]) -> FloatArray:
    """Law-of-cosines IK (N, 2) of foot positions ``target`` (N, 2) relative to the shoulder on the
    documented branch, for a leg whose foot is ``L1 e(u1) + L2 e(u1 + u2)``; unreachable targets
    get the nearest pose."""
    l1, l2 = lengths
    r2 = (target**2).sum(axis=1)
    cos_k = np.clip((r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)
    best = np.zeros((target.shape[0], 2))
    found = np.zeros(target.shape[0], dtype=bool)
    lo, hi = leg.joint_limits[0]
    mid = 0.5 * (lo + hi)
    for sign in (1.0, -1.0):
        u2 = sign * np.arccos(cos_k)
        u1 = np.arctan2(target[:, 1], target[:, 0]) - np.arctan2(
            l2 * np.sin(u2), l1 + l2 * np.cos(u2)
        )
        # Whole turns that bring the shoulder angle nearest the middle of its limits.
        u1 = u1 - 2 * np.pi * np.round((u1 - mid) / (2 * np.pi))
        u = np.stack([u1, u2], axis=1)
        foot, knee, _ = foot_rel(leg, u)
        ok = branch_ok(leg, foot, knee) & ~found
        best[ok] = u[ok]
        found |= ok
    return best


def solve_ik(leg: Leg, x: ArrayLike, h: ArrayLike) -> tuple[FloatArray, BoolArray]:
    """``(u, valid)`` for shoulders at ``(x, h)``, as :func:`strideplan.stance.solve_ik`, for legs
    equivalent to two links: the closed form, then the validity rule with the numpy foot."""
    lengths = two_link_equivalent(leg)
    if lengths is None:
        raise ValueError(f"the reference IK needs a leg equivalent to two links, not {leg.name!r}")
    target = ik_targets(x, h)
    return newton_ik(leg, target, closed_form_ik(leg, target, lengths), iterations=0, foot=foot_rel)


def joint_rates(
    chain: Chain, b: FloatArray, q: FloatArray, valid: BoolArray, sd: FloatArray, sdd: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Foot Jacobian ``J_u`` (N, 2, 2) and the actuated rates and accelerations (N, 2) that keep
    the foot (the last link's end) at rest while the carriers move at ``sd`` (N, 2) with ``sdd``:
    ``s_dot + J_u u_dot = 0``, ``s_ddot + J_u u_ddot + J-dot qd = 0``; zero where not ``valid``."""
    last = chain.n - 1
    _, jac, _ = chain_point_terms(chain, q, None, last, chain.length[last])
    ju = (jac @ b)[:, :, 2:]
    safe = np.where(valid[:, None, None], ju, np.eye(2))
    ud = np.asarray(-np.linalg.solve(safe, sd[..., None])[..., 0], dtype=np.float64)
    qd = np.concatenate([sd, ud], axis=1) @ b.T
    jdot = chain_point_terms(chain, q, qd, last, chain.length[last])[2][0]
    udd: FloatArray = -np.linalg.solve(safe, (sdd + jdot)[..., None])[..., 0]
    ud[~valid] = 0.0
    udd[~valid] = 0.0
    return ju, ud, udd


def stance_sdfe(
    chain: Chain,
    b: FloatArray,
    drive_inertia: ArrayLike,
    q: FloatArray,
    valid: BoolArray,
    sd: FloatArray,
    sdd: FloatArray,
) -> dict[str, FloatArray]:
    """The stance equations of :mod:`strideplan.envelope` at configurations ``q`` (N, n) of the
    stance chain ``(chain, B)`` with carrier rates ``sd`` and accelerations ``sdd`` (N, 2): the
    reference of ``_core.stance_sdfe``.

    ``n = M_U U_ddot + B^T (c - tau_g)`` with ``M_U = B^T M B + diag(0, 0, drive_inertia)``;
    ``F_zf = -n_s``, ``T = -J_u^-T``, ``Tinv = -J_u^T``, ``F_za = F_zf - T n_u``. Returns
    ``F_zf``, ``F_za``, ``tau_zf`` (= ``n_u``), ``ud``, ``udd`` (N, 2), ``T``, ``Tinv`` (N, 2, 2),
    zeros where not ``valid``.
    """
    ju, ud, udd = joint_rates(chain, b, q, valid, sd, sdd)
    qd = np.concatenate([sd, ud], axis=1) @ b.T
    m_q, tau_g, bias = chain_dynamics_terms(chain, q, qd)
    m_u = b.T @ m_q @ b
    m_u[:, 2:, 2:] += np.diag(np.asarray(drive_inertia, dtype=float))
    gen = np.einsum("nij,nj->ni", m_u, np.concatenate([sdd, udd], axis=1)) + (bias[0] - tau_g) @ b
    jt = np.swapaxes(np.where(valid[:, None, None], ju, np.eye(2)), 1, 2)
    t_mat = -np.linalg.inv(jt)
    f_zf = -gen[:, :2]
    out = {
        "F_zf": f_zf,
        "F_za": f_zf - np.einsum("nij,nj->ni", t_mat, gen[:, 2:]),
        "T": t_mat,
        "Tinv": -jt,
        "tau_zf": gen[:, 2:],
        "ud": ud,
        "udd": udd,
    }
    for val in out.values():
        val[~valid] = 0.0
    return out


def _shoulder_states(
    leg: Leg, state: tuple[ArrayLike, ...]
) -> tuple[Chain, FloatArray, FloatArray, FloatArray, BoolArray, FloatArray, FloatArray]:
    """Stance chain and coupling, ``U`` and ``Q``, validity, ``sd`` and ``sdd`` (N, 2) of the
    shoulder states ``x, h[, vx, vy, ax, ay]`` (omitted rates are zero)."""
    x, h, vx, vy, ax, ay = as_state_batch(*state, *(0.0,) * (6 - len(state)))
    chain, b = stance_chain(leg)
    u, valid = solve_ik(leg, x, h)
    big_u = np.concatenate([np.stack([x, h], axis=1), u], axis=1)
    sd, sdd = np.stack([vx, vy], axis=1), np.stack([ax, ay], axis=1)
    return chain, b, big_u, big_u @ b.T, valid, sd, sdd


def stance_state(leg: Leg, *state: ArrayLike) -> StanceState:
    """Joint states of the shoulder states ``x, h[, vx, vy, ax, ay]`` (broadcast together), as
    :func:`strideplan.stance.stance_state`."""
    chain, b, big_u, q, valid, sd, sdd = _shoulder_states(leg, state)
    ju, ud, udd = joint_rates(chain, b, q, valid, sd, sdd)
    ud_all = np.concatenate([sd, ud], axis=1)
    udd_all = np.concatenate([sdd, udd], axis=1)
    return StanceState(big_u, ud_all, udd_all, q, ud_all @ b.T, udd_all @ b.T, ju, valid)


def sdfe_points(leg: Leg, *state: ArrayLike) -> dict[str, NDArray[Any]]:
    """The SDFE parameters of the shoulder states ``x, h[, vx, vy, ax, ay]``, the same dict as
    :func:`strideplan.sdfe_points`."""
    chain, b, big_u, q, valid, sd, sdd = _shoulder_states(leg, state)
    out: dict[str, NDArray[Any]] = dict(stance_sdfe(chain, b, leg.drive_inertia, q, valid, sd, sdd))
    out["u"] = np.where(valid[:, None], big_u[:, 2:], 0.0)
    out["valid"] = valid
    return out


def basis_coefficients(
    f_za: FloatArray, f_zf: FloatArray, t_mat: FloatArray, tinv: FloatArray
) -> FloatArray:
    """Cell coefficient sets (N, 32) from ``F_za`` and ``F_zf`` (6, N, 2) at the :data:`BASIS`
    states and the maps ``T``, ``Tinv`` (N, 2, 2): ``P0`` at rest, ``P_xx = P(vx=1) - P0``,
    ``P_yy = P(vy=1) - P0``, ``P_xy = P(1, 1) - P0 - P_xx - P_yy``, ``P_a = P(a=1) - P0``."""
    n = tinv.shape[0]
    out = np.zeros((n, 32))
    out[:, 0:4] = tinv.reshape(n, 4)
    out[:, 12:16] = t_mat.reshape(n, 4)
    for f, slots in ((f_za, _F_ZA), (f_zf, _F_ZF)):
        p0 = f[0]
        pxx, pyy = f[1] - p0, f[2] - p0
        terms = {"P0": p0, "xx": pxx, "yy": pyy, "xy": f[3] - p0 - pxx - pyy}
        terms |= {"ax": f[4] - p0, "ay": f[5] - p0}
        for key, i in slots.items():
            out[:, i : i + 2] = terms[key]
    return out


def cell_coefficients(leg: Leg, x: FloatArray, h: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Coefficient sets (N, 32) and validity (N,) of table cells at states ``(x, h)`` from
    :func:`sdfe_points` at the six :data:`BASIS` states (the reference of
    ``_core.stance_coefficients``)."""
    n = x.shape[0]
    b = np.repeat(BASIS, n, axis=0)
    pts = sdfe_points(leg, np.tile(x, 6), np.tile(h, 6), b[:, 0], b[:, 1], b[:, 2], b[:, 3])
    valid: BoolArray = pts["valid"][:n]
    out = basis_coefficients(
        pts["F_za"].reshape(6, n, 2), pts["F_zf"].reshape(6, n, 2), pts["T"][:n], pts["Tinv"][:n]
    )
    out[~valid] = 0.0
    return out, valid
