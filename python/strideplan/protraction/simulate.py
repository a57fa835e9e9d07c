"""Swing simulator (thesis 4.2.3, fig 4-18): the leg's motion under given actuator torques.

The forward dynamics of :class:`~strideplan.protraction.model.SwingModel` (eq. 4.32) are integrated
by scipy's DOP853; the trajectory carries the shoulder reaction force, the foot and knee paths and
the leg's energies, so a swing can be checked (energy balance, Newton's second law) and drawn.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._extras import require_extra
from ..chain import GRAVITY
from ..errors import ProtractionError
from ..leg import Leg
from ..summary import summary_repr
from .model import SwingModel, shoulder_reaction

__all__ = ["SwingTrajectory", "simulate_swing"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class SwingTrajectory:
    """A simulated swing (arrays with leading axis = time samples).

    Attributes:
        t: times [s] from lift-off.
        u, ud, udd: actuated coordinates, rates and accelerations (n, 2).
        tau: actuator torques (shoulder, knee) (n, 2) [N m].
        shoulder_force: ``F_b`` (n, 2) [N], the force the leg applies to the body at the shoulder
            (fig 4-18), from the carrier rows of eq. 4.31.
        foot, knee: positions of the foot and of the knee (elbow) relative to the shoulder (n, 2).
        kinetic, potential: energy of the leg relative to the shoulder frame [J] (drive inertias
            in the kinetic energy; potential relative to the shoulder height).
        v: forward speed of the shoulder [m/s] (constant).
    """

    t: FloatArray
    u: FloatArray
    ud: FloatArray
    udd: FloatArray
    tau: FloatArray
    shoulder_force: FloatArray
    foot: FloatArray
    knee: FloatArray
    kinetic: FloatArray
    potential: FloatArray
    v: float = 0.0

    def __repr__(self) -> str:
        return summary_repr(self, duration=self.duration)

    @property
    def duration(self) -> float:
        """Length of the swing [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def knee_bend(self) -> FloatArray:
        """Knee bend magnitude ``|u2|`` [rad] (both presets flex away from the straight leg at 0)."""
        return np.abs(self.u[:, 1])


def _piecewise_linear(knots: FloatArray, duration: float) -> Callable[[float], FloatArray]:
    s_knots = np.linspace(0.0, 1.0, knots.shape[0])

    def tau(t: float) -> FloatArray:
        s = min(max(t / duration, 0.0), 1.0)
        return np.array([np.interp(s, s_knots, knots[:, j]) for j in range(2)])

    return tau


def _check_state(name: str, value: ArrayLike) -> FloatArray:
    a = np.asarray(value, dtype=float)
    if a.shape != (2,):
        raise ProtractionError(f"{name} must have shape (2,), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ProtractionError(f"{name} must be finite, got {a}")
    return a


def simulate_swing(
    leg: Leg,
    u0: ArrayLike,
    ud0: ArrayLike,
    torque: Callable[[float], ArrayLike] | ArrayLike,
    duration: float,
    *,
    v: float = 0.0,
    gravity: float = GRAVITY,
    n_out: int = 201,
    rtol: float = 1e-10,
    atol: float = 1e-10,
) -> SwingTrajectory:
    """Simulate a swing from ``(u0, ud0)`` under actuator torques (thesis 4.2.3, fig 4-18).

    Args:
        leg: the leg design.
        u0, ud0: actuated coordinates and rates at lift-off.
        torque: a function ``t -> (tau_s, tau_k)`` [N m], or knots (K, 2) interpolated linearly at
            ``K`` equally spaced times over ``[0, duration]``.
        duration: simulated time [s].
        v: constant forward speed of the shoulder [m/s] (changes only ``shoulder_force``'s inputs
            through the carrier velocity; the relative motion is Galilean invariant).
        gravity: magnitude of gravity [m/s^2] (0 for a weightless check).
        n_out: number of output samples.
        rtol, atol: tolerances of scipy's DOP853 integrator.

    Returns:
        The :class:`SwingTrajectory`.
    """
    require_extra("studies", "scipy", needed_by="simulate_swing")
    from scipy.integrate import solve_ivp

    u0a = _check_state("u0", u0)
    ud0a = _check_state("ud0", ud0)
    if not (math.isfinite(duration) and duration > 0):
        raise ProtractionError(f"duration must be finite and > 0, got {duration}")
    if n_out < 2:
        raise ProtractionError(f"n_out must be >= 2, got {n_out}")
    max_step = np.inf
    if callable(torque):
        tau_fun = torque
    else:
        knots = np.asarray(torque, dtype=float)
        if knots.ndim != 2 or knots.shape[1] != 2 or knots.shape[0] < 2:
            raise ProtractionError(f"torque knots must have shape (K >= 2, 2), got {knots.shape}")
        if not np.all(np.isfinite(knots)):
            raise ProtractionError("torque knots must be finite")
        tau_fun = _piecewise_linear(knots, duration)
        max_step = duration / (knots.shape[0] - 1)
    model = SwingModel(leg, gravity)

    def rhs(t: float, y: FloatArray) -> FloatArray:
        tau = np.asarray(tau_fun(t), dtype=float).reshape(1, 2)
        udd = model.accel(y[None, :2], y[None, 2:], tau)[0]
        return np.concatenate([y[2:], udd])

    t_eval = np.linspace(0.0, duration, n_out)
    sol = solve_ivp(
        rhs,
        (0.0, duration),
        np.concatenate([u0a, ud0a]),
        method="DOP853",
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
    )
    if not sol.success:  # pragma: no cover - DOP853 on smooth dynamics
        raise ProtractionError(f"swing integration failed: {sol.message}")
    u = sol.y[:2].T
    ud = sol.y[2:].T
    tau = np.array([np.asarray(tau_fun(float(t)), dtype=float).reshape(2) for t in t_eval])
    udd = model.accel(u, ud, tau)
    return _trajectory(leg, model, t_eval, u, ud, udd, tau, v, gravity)


def _trajectory(
    leg: Leg,
    model: SwingModel,
    t: FloatArray,
    u: FloatArray,
    ud: FloatArray,
    udd: FloatArray,
    tau: FloatArray,
    v: float,
    gravity: float,
) -> SwingTrajectory:
    last = model.chain.n - 1
    kin, pot = model.energies(u, ud)
    return SwingTrajectory(
        t=t,
        u=u,
        ud=ud,
        udd=udd,
        tau=tau,
        shoulder_force=shoulder_reaction(leg, u, ud, udd, v=v, gravity=gravity),
        foot=model.point(u, last, model.chain.length[last]),
        knee=model.point(u, 0, model.chain.length[0]),
        kinetic=kin,
        potential=pot,
        v=float(v),
    )
