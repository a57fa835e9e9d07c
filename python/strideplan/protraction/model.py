"""Swing dynamics of a leg below an unaccelerated shoulder (thesis 4.2.3, eq. 4.31-4.32, fig 4-18).

The shoulder node is fixed, or moves at a constant forward velocity ``v``; the foot carries no
load. Actuator torques on the actuated coordinates ``u`` go in, the motion comes out of the forward
dynamics (eq. 4.32) of the leg chain reduced to ``u``:

    M_u(u) u_dd = tau - C^T (c(q, q_d) - g(q)),   M_u = C^T M_q C + diag(drive_inertia),   q = C u

where ``M_q``, ``c = q_d^T H q_d`` and ``g`` are the chain's mass matrix, velocity-product torques
and gravity torques (eq. 4.27, 4.28, 4.30), evaluated by the compiled chain dynamics
(:func:`strideplan.chain.chain_dynamics_terms`); the drive inertias act as armature on ``u``.
Because the body does not rotate and its velocity is constant, the relative motion does not depend
on ``v`` (Galilean invariance: the prismatic carriers of :func:`strideplan.stance.stance_chain` have
constant influence coefficients). The shoulder reaction force ``F_b`` (the force the leg applies to
the body at the shoulder, docs/design.md "Conventions") is read from the carrier rows of the full
equations of motion (eq. 4.31) of the carrier chain with the prescribed base motion: the generalised
force on the carriers is the force the body applies to the leg, ``-F_b``. As in the thesis, ``F_b``
is assumed not to disturb the body.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..chain import GRAVITY, Chain, chain_dynamics_terms, chain_point_terms
from ..errors import ProtractionError
from ..leg import Leg
from ..stance import stance_chain

__all__ = ["SwingModel", "shoulder_reaction", "swing_accelerations"]

FloatArray = NDArray[np.float64]


class SwingModel:
    """Forward dynamics of the leg reduced to ``u`` below an unaccelerated shoulder (eq. 4.32).

    Attributes:
        chain: the leg's links as a chain rooted at the shoulder, gravity along ``-y``.
        C: the coupling ``q = C u`` (n, 2).
        drive: the drive inertias on ``u`` (2, 2), diagonal.
    """

    def __init__(self, leg: Leg, gravity: float) -> None:
        links = leg.links
        self.chain = Chain.make(
            [lk.joint for lk in links],
            [lk.length for lk in links],
            [lk.com for lk in links],
            [lk.mass for lk in links],
            [lk.inertia for lk in links],
            axis_angle=[lk.axis_angle for lk in links],
            gravity=gravity,
        )
        self.C = leg.C
        self.drive = np.diag(np.asarray(leg.drive_inertia, dtype=float))
        # q = u (the front leg's coupling): skip the products with C, which cost more than the
        # dynamics in the optimiser's many small batches.
        self._identity = self.C.shape == (2, 2) and bool(np.array_equal(self.C, np.eye(2)))

    def mass_bias(self, u: FloatArray, ud: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``M_u`` (N, 2, 2) and the bias ``b = C^T (c - g)`` (N, 2): ``tau = M_u u_dd + b``."""
        if self._identity:
            m_q, grav_q, vel_q = chain_dynamics_terms(self.chain, u, ud[None])
            return m_q + self.drive, vel_q[0] - grav_q
        q = u @ self.C.T
        qd = ud @ self.C.T
        m_q, grav_q, vel_q = chain_dynamics_terms(self.chain, q, qd[None])
        m_u = self.C.T @ m_q @ self.C + self.drive
        return m_u, (vel_q[0] - grav_q) @ self.C

    def accel(self, u: FloatArray, ud: FloatArray, tau: FloatArray) -> FloatArray:
        """``u_dd`` (N, 2) for states (N, 2) and actuator torques (N, 2), eq. 4.32."""
        m_u, bias = self.mass_bias(u, ud)
        rhs = tau - bias
        a, b, c, d = m_u[:, 0, 0], m_u[:, 0, 1], m_u[:, 1, 0], m_u[:, 1, 1]
        inv_det = 1.0 / (a * d - b * c)
        out = np.empty_like(rhs)
        out[:, 0] = (d * rhs[:, 0] - b * rhs[:, 1]) * inv_det
        out[:, 1] = (a * rhs[:, 1] - c * rhs[:, 0]) * inv_det
        return out

    def point(self, u: FloatArray, link: int, offset: float) -> FloatArray:
        """Position (N, 2) relative to the shoulder of the point ``offset`` [m] along ``link``."""
        return chain_point_terms(self.chain, u @ self.C.T, None, link, offset)[0]

    def energies(self, u: FloatArray, ud: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Kinetic (drive inertias included) and potential energy relative to the shoulder [J]."""
        m_q = chain_dynamics_terms(self.chain, u @ self.C.T, None)[0]
        m_u = self.C.T @ m_q @ self.C + self.drive
        kin = 0.5 * np.einsum("bi,bij,bj->b", ud, m_u, ud)
        com_y = np.stack(
            [self.point(u, k, self.chain.com[k])[:, 1] for k in range(self.chain.n)], axis=1
        )
        pot = self.chain.gravity * com_y @ np.asarray(self.chain.mass)
        return kin, pot


def swing_accelerations(
    leg: Leg, u: ArrayLike, ud: ArrayLike, tau: ArrayLike, *, gravity: float = GRAVITY
) -> FloatArray:
    """Actuated accelerations ``u_dd`` (N, 2) of the swinging leg (eq. 4.32, shoulder unaccelerated).

    ``u``, ``ud`` and the actuator torques ``tau`` broadcast as (N, 2); drive inertias included.
    """
    u2, ud2, tau2 = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (u, ud, tau))
    u2, ud2, tau2 = np.broadcast_arrays(u2, ud2, tau2)
    if u2.shape[-1] != 2:
        raise ProtractionError(f"u, ud and tau need 2 columns, got shape {u2.shape}")
    return SwingModel(leg, gravity).accel(u2, ud2, tau2)


def shoulder_reaction(
    leg: Leg,
    u: ArrayLike,
    ud: ArrayLike,
    udd: ArrayLike,
    *,
    v: float = 0.0,
    gravity: float = GRAVITY,
) -> FloatArray:
    """Force ``F_b`` (N, 2) the swinging leg applies to the body at the shoulder (fig 4-18).

    Inverse dynamics (eq. 4.31) of the carrier chain (:func:`~strideplan.stance.stance_chain`)
    with the shoulder moving at constant velocity ``(v, 0)``: the carrier rows of
    ``B^T (M Q_dd + c - g)`` are the force the body applies to the leg, ``-F_b``.
    """
    u2, ud2, udd2 = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (u, ud, udd))
    chain, b = stance_chain(leg)
    chain = dataclasses.replace(chain, gravity=float(gravity))
    n = u2.shape[0]
    zeros = np.zeros((n, 1))
    q = np.concatenate([zeros, zeros, u2], axis=1) @ b.T
    qd = np.concatenate([np.full((n, 1), float(v)), zeros, ud2], axis=1) @ b.T
    qdd = np.concatenate([zeros, zeros, udd2], axis=1) @ b.T
    m, grav, vel = chain_dynamics_terms(chain, q, qd[None])
    gen: FloatArray = (np.einsum("bij,bj->bi", m, qdd) + vel[0] - grav) @ b
    return -gen[:, :2]
