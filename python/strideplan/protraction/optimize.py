"""Protraction optimiser (thesis 4.2.3, figures 4-19 to 4-21): fast, low-effort swings.

Minimise ``J = t_f + w * integral(tau_s^2 + tau_k^2) dt`` (``w = 0.01``) over the duration ``t_f``
and the actuator torques, from a lift-off state to a touchdown state
(:mod:`~strideplan.protraction.endpoints`), within the rectangular torque limits. Single shooting:
the torques are piecewise linear between ``n_knots`` knots equally spaced in normalised time
``s = t / t_f`` (so the bounds on the knots are the torque limits everywhere and the effort
integral is exact); the dynamics (eq. 4.32) are integrated in ``s`` by a fixed-step RK4 whose steps
align with the knots, which makes the terminal state a smooth function of the decision variables
(its Jacobian is taken by central differences, all perturbations integrated as one vectorised
batch). SLSQP (scipy) solves from many random seeds, as the thesis did with fmincon; each optimum
is then re-simulated with scipy's DOP853 (:func:`~strideplan.protraction.simulate.simulate_swing`)
and kept only if it meets the terminal tolerance there.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..chain import GRAVITY
from ..errors import ProtractionError
from ..leg import Leg
from .endpoints import default_endpoints, resolve_endpoint
from .model import SwingModel
from .simulate import SwingTrajectory, simulate_swing

__all__ = ["ProtractionOptimum", "ProtractionResult", "optimize_protraction"]

FloatArray = NDArray[np.float64]
_T_REF = 0.1  # s, scale of the duration variable
_VEL_SCALE = 0.05  # s, weights rate errors against angle errors in the terminal constraints
_T_BOUNDS = (0.02, 2.0)  # s
_KS_RHO = 500.0  # 1/rad, sharpness of the aggregated joint-limit constraints


@dataclass(frozen=True)
class ProtractionOptimum:
    """One converged optimum of :func:`optimize_protraction`.

    Attributes:
        duration: swing time ``t_f`` [s].
        cost: ``J = t_f + w * effort`` [s].
        effort: ``integral(tau_s^2 + tau_k^2) dt`` [N^2 m^2 s] (thesis 4.2.3).
        knots: actuator torques at the knots (K, 2) [N m], piecewise linear in time.
        knot_times: times of the knots [s].
        trajectory: the re-simulated swing (DOP853), with shoulder reaction forces.
        violation_u, violation_ud: terminal errors of the re-simulated swing, max over joints
            [rad, rad/s].
        joint_limit_violation: largest excursion past a joint limit along the swing (0 if none).
        seed: index of the random seed that produced it.
        iterations: SLSQP iterations.
    """

    duration: float
    cost: float
    effort: float
    knots: FloatArray
    knot_times: FloatArray
    trajectory: SwingTrajectory
    violation_u: float
    violation_ud: float
    joint_limit_violation: float
    seed: int
    iterations: int

    def torque(self, t: ArrayLike) -> FloatArray:
        """Actuator torques (n, 2) at times ``t`` [s]."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([np.interp(tt, self.knot_times, self.knots[:, j]) for j in range(2)], 1)


@dataclass(frozen=True)
class ProtractionResult:
    """All converged optima of :func:`optimize_protraction`, sorted by cost.

    Attributes:
        optima: the converged optima, cheapest first.
        weights: overlay weights ``exp(-(J - J_min) / (weight_scale * J_min))`` per optimum.
        w: effort weight.
        n_seeds: seeds tried; ``n_converged == len(optima)``.
        start, target: ``(u, ud)`` at lift-off and touchdown.
        torque_limits: ``(ts_max, tk_max)`` used [N m].
        tol: terminal tolerance ``(rad, rad/s)`` an optimum met to be kept.
        leg: the leg.
    """

    optima: list[ProtractionOptimum]
    weights: FloatArray
    w: float
    n_seeds: int
    start: tuple[FloatArray, FloatArray]
    target: tuple[FloatArray, FloatArray]
    torque_limits: tuple[float, float]
    tol: tuple[float, float]
    leg: Leg = field(repr=False)

    @property
    def n_converged(self) -> int:
        """Number of converged optima."""
        return len(self.optima)

    @property
    def best(self) -> ProtractionOptimum:
        """The cheapest optimum (raises :class:`ProtractionError` if none converged)."""
        if not self.optima:
            raise ProtractionError(f"none of the {self.n_seeds} seeds converged")
        return self.optima[0]


class _Shooting:
    """Fixed-step RK4 single shooting in normalised time, vectorised over decision vectors."""

    def __init__(
        self,
        model: SwingModel,
        start: tuple[FloatArray, FloatArray],
        target: tuple[FloatArray, FloatArray],
        limits: FloatArray,
        n_knots: int,
        n_steps: int,
        joint_limits: FloatArray | None,
        w: float,
    ) -> None:
        self.model = model
        self.u0, self.ud0 = start
        self.u1, self.ud1 = target
        self.lim = limits
        self.k = n_knots
        self.n = n_steps
        self.jl = joint_limits
        self.w = w
        h = 1.0 / n_steps
        s = np.arange(n_steps) * h
        knots_s = np.linspace(0.0, 1.0, n_knots)
        eye = np.eye(n_knots)

        def interp(x: NDArray[np.floating[Any]]) -> FloatArray:
            return np.stack([np.interp(x, knots_s, eye[i]) for i in range(n_knots)], axis=-1)

        self.W = np.stack([interp(s), interp(s + h / 2), interp(s + h)], axis=1)  # (n, 3, K)
        # Effort quadratic form of a piecewise-linear profile on [0, 1]: integral = p^T Q p.
        hk = 1.0 / (n_knots - 1)
        q = np.zeros((n_knots, n_knots))
        for i in range(n_knots - 1):
            q[i : i + 2, i : i + 2] += hk / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        self.Q = q
        self._cache_x: bytes | None = None
        self._cache: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None = None

    def split(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Duration (B,) [s] and actuator knot torques (B, K, 2) from decision vectors (B, nz)."""
        t = z[:, 0] * _T_REF
        p = z[:, 1:].reshape(z.shape[0], 2, self.k).transpose(0, 2, 1)
        return t, p * self.lim

    def effort(self, z: FloatArray) -> tuple[float, FloatArray]:
        """``effort`` [N^2 m^2 s] and its gradient wrt ``z``."""
        t, tau = self.split(z[None, :])
        e_norm = sum(float(tau[0, :, j] @ self.Q @ tau[0, :, j]) for j in range(2))
        grad = np.zeros_like(z)
        grad[0] = e_norm * _T_REF
        for j in range(2):
            grad[1 + j * self.k : 1 + (j + 1) * self.k] = (
                2.0 * t[0] * (self.Q @ tau[0, :, j]) * self.lim[j]
            )
        return t[0] * e_norm, grad

    def cost(self, z: FloatArray) -> float:
        return float(z[0] * _T_REF + self.w * self.effort(z)[0])

    def cost_grad(self, z: FloatArray) -> FloatArray:
        g = self.w * self.effort(z)[1]
        g[0] += _T_REF
        return g

    def simulate(self, z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Terminal ``u``, ``ud`` (B, 2) and node ``u`` (B, n, 2) for decision vectors (B, nz).

        RK4 in ``s = t / t_f``: ``du/ds = t_f ud``, ``dud/ds = t_f u_dd`` (eq. 4.32). A diverging
        trial point gives non-finite values, which SLSQP rejects; no warning is raised.
        """
        t, tau_k = self.split(z)
        nb = z.shape[0]
        u = np.repeat(self.u0[None], nb, 0)
        ud = np.repeat(self.ud0[None], nb, 0)
        h = 1.0 / self.n
        tt = t[:, None]
        nodes = np.empty((nb, self.n, 2))
        acc = self.model.accel
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            for i in range(self.n):
                tau0, tau_m, tau1 = (np.einsum("k,bkj->bj", self.W[i, m], tau_k) for m in range(3))
                k1u, k1v = tt * ud, tt * acc(u, ud, tau0)
                u2, v2 = u + 0.5 * h * k1u, ud + 0.5 * h * k1v
                k2u, k2v = tt * v2, tt * acc(u2, v2, tau_m)
                u3, v3 = u + 0.5 * h * k2u, ud + 0.5 * h * k2v
                k3u, k3v = tt * v3, tt * acc(u3, v3, tau_m)
                u4, v4 = u + h * k3u, ud + h * k3v
                k4u, k4v = tt * v4, tt * acc(u4, v4, tau1)
                u = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u)
                ud = ud + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
                nodes[:, i] = u
        return u, ud, nodes

    def constraints(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Equality (B, 4) and inequality (B, 4 or 0) constraint values (feasible: ``>= 0``).

        The joint limits at every node are aggregated, per joint and side, into a smooth lower
        bound of their minimum margin (Kreisselmeier-Steinhauser, ``rho = _KS_RHO``): four
        constraints instead of ``4 n``, conservative by at most ``log(n) / rho``.
        """
        u, ud, nodes = self.simulate(z)
        eq = np.concatenate([u - self.u1, (ud - self.ud1) * _VEL_SCALE], axis=1)
        if self.jl is None:
            return eq, np.zeros((z.shape[0], 0))
        margins = np.concatenate([nodes - self.jl[:, 0], self.jl[:, 1] - nodes], axis=2)
        lo = np.min(margins, axis=1, keepdims=True)
        with np.errstate(over="ignore", invalid="ignore"):
            soft = lo[:, 0] - np.log(np.sum(np.exp(-_KS_RHO * (margins - lo)), axis=1)) / _KS_RHO
        return eq, soft

    def _evaluate(self, z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        key = z.tobytes()
        if self._cache_x == key and self._cache is not None:
            return self._cache
        nz = z.size
        eps = 1e-6 * np.maximum(1.0, np.abs(z))
        batch = np.repeat(z[None], 2 * nz + 1, 0)
        batch[1 : nz + 1] += np.diag(eps)
        batch[nz + 1 :] -= np.diag(eps)
        eq, ineq = self.constraints(batch)
        jeq = ((eq[1 : nz + 1] - eq[nz + 1 :]) / (2 * eps[:, None])).T
        jin = ((ineq[1 : nz + 1] - ineq[nz + 1 :]) / (2 * eps[:, None])).T
        self._cache_x = key
        self._cache = (eq[0], jeq, ineq[0], jin)
        return self._cache

    def eq(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[0]

    def eq_jac(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[1]

    def ineq(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[2]

    def ineq_jac(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[3]


def optimize_protraction(
    leg: Leg | None = None,
    start: Any = None,
    target: Any = None,
    *,
    w: float = 0.01,
    n_seeds: int = 16,
    n_knots: int = 8,
    n_steps: int = 42,
    seed: int | None = 0,
    limits: Sequence[float] | None = None,
    h: float = 0.45,
    v: float = 0.0,
    joint_limits: bool = True,
    tol: tuple[float, float] = (1e-3, 1e-2),
    maxiter: int = 200,
    weight_scale: float = 0.05,
    on_seed: Callable[[int, ProtractionOptimum | None], None] | None = None,
) -> ProtractionResult:
    """Fast, low-effort protraction torque profiles from many random seeds (thesis 4.2.3).

    Minimises ``J = t_f + w * integral(tau_s^2 + tau_k^2) dt`` subject to the swing dynamics
    (eq. 4.32), ``|tau_s| <= ts_max``, ``|tau_k| <= tk_max`` (exact: piecewise-linear torques with
    bounded knots), the terminal state equal to ``target`` and, if ``joint_limits``, the leg's joint
    limits at every integration node. See the module docstring for the method.

    Args:
        leg: the leg (default :meth:`Leg.front`).
        start, target: lift-off and touchdown states, each ``(u, ud)`` (shape (2, 2)) or a shoulder
            position ``(x, h)`` relative to the foot (foot at rest on the ground, shoulder moving at
            ``v``). Default: :func:`default_endpoints` at height ``h``, i.e. ``x = +0.3`` m at
            lift-off and ``-0.3`` m at touchdown for the front leg.
        w: effort weight [s / (N^2 m^2 s)] (thesis: 0.01).
        n_seeds: number of random starting guesses (duration uniform in 0.08-0.4 s, knots uniform
            within +-60 % of the limits).
        n_knots: torque knots per joint (>= 2).
        n_steps: RK4 steps of the shooting integrator (rounded up to a multiple of ``n_knots - 1``).
        seed: seed of the random generator (``None``: fresh entropy).
        limits: torque limits ``(ts_max, tk_max)`` [N m] (default ``leg.torque_limits``).
        h: shoulder height for the default endpoints [m].
        v: stride speed [m/s] setting the endpoint rates (0: at rest relative to the shoulder).
        joint_limits: enforce ``leg.joint_limits`` along the swing.
        tol: terminal tolerance ``(rad, rad/s)`` checked on the DOP853 re-simulation.
        maxiter: SLSQP iteration limit per seed.
        weight_scale: overlay weights decay by ``e`` every ``weight_scale * J_min`` of extra cost.
        on_seed: called after each seed with its index and optimum (``None`` if it failed).

    Returns:
        A :class:`ProtractionResult` with every converged optimum sorted by cost.
    """
    from scipy.optimize import minimize

    leg = Leg.front() if leg is None else leg
    if not isinstance(leg, Leg):
        raise ProtractionError(f"leg must be a strideplan.Leg, got {type(leg).__name__}")
    for name, val in (("w", w), ("h", h), ("v", v), ("weight_scale", weight_scale)):
        if not math.isfinite(val):
            raise ProtractionError(f"{name} must be finite, got {val}")
    if w < 0:
        raise ProtractionError(f"w must be >= 0, got {w}")
    if weight_scale <= 0:
        raise ProtractionError(f"weight_scale must be > 0, got {weight_scale}")
    if n_seeds < 1 or n_knots < 2 or n_steps < 1 or maxiter < 1:
        raise ProtractionError("n_seeds, n_steps and maxiter must be >= 1 and n_knots >= 2")
    if len(tol) != 2 or not all(t > 0 for t in tol):
        raise ProtractionError(f"tol must be (rad > 0, rad/s > 0), got {tol}")
    lim = np.asarray(leg.torque_limits if limits is None else limits, dtype=float)
    if lim.shape != (2,) or not np.all(np.isfinite(lim)) or np.any(lim <= 0):
        raise ProtractionError(f"limits must be two finite positive torques, got {limits!r}")
    x_lift, x_td = (0.0, 0.0)
    if start is None or target is None:
        x_lift, x_td = default_endpoints(leg, h)
    u0, ud0 = resolve_endpoint(leg, start, x_lift, h, v, "start")
    u1, ud1 = resolve_endpoint(leg, target, x_td, h, v, "target")
    seg = n_knots - 1
    n_steps = seg * max(1, math.ceil(n_steps / seg))
    model = SwingModel(leg, GRAVITY)
    jl = np.asarray(leg.joint_limits, dtype=float) if joint_limits else None
    prob = _Shooting(model, (u0, ud0), (u1, ud1), lim, n_knots, n_steps, jl, w)
    rng = np.random.default_rng(seed)
    bounds = [(_T_BOUNDS[0] / _T_REF, _T_BOUNDS[1] / _T_REF)] + [(-1.0, 1.0)] * (2 * n_knots)
    cons: list[dict[str, Any]] = [{"type": "eq", "fun": prob.eq, "jac": prob.eq_jac}]
    if jl is not None:
        cons.append({"type": "ineq", "fun": prob.ineq, "jac": prob.ineq_jac})
    optima: list[ProtractionOptimum] = []
    for i in range(n_seeds):
        z0 = _random_seed(prob, rng)
        res = minimize(
            prob.cost,
            z0,
            jac=prob.cost_grad,
            method="SLSQP",
            bounds=bounds,
            constraints=cons,
            options={"maxiter": maxiter, "ftol": 1e-10},
        )
        opt = _accept(leg, prob, res, i, v, tol, jl) if res.success else None
        if opt is not None:
            optima.append(opt)
        if on_seed is not None:
            on_seed(i, opt)
    optima.sort(key=lambda o: o.cost)
    if optima:
        j = np.array([o.cost for o in optima])
        weights = np.exp(-(j - j[0]) / (weight_scale * j[0]))
    else:
        weights = np.zeros(0)
    return ProtractionResult(
        optima=optima,
        weights=weights,
        w=float(w),
        n_seeds=int(n_seeds),
        start=(u0, ud0),
        target=(u1, ud1),
        torque_limits=(float(lim[0]), float(lim[1])),
        tol=(float(tol[0]), float(tol[1])),
        leg=leg,
    )


def _random_seed(prob: _Shooting, rng: np.random.Generator) -> FloatArray:
    """A random starting guess: the torques that drive a random path between the end states.

    Duration uniform in 0.08-0.35 s; the path is the cubic Hermite between the end states plus
    random bumps ``a sin^2(pi s) + b sin^2(pi s) cos(pi s)`` per joint (zero value and slope at
    both ends, amplitudes within +-0.8 rad); the knot torques are its inverse dynamics
    (eq. 4.31), clipped to the limits. Random knot torques alone fling the leg far off, which
    leaves SLSQP with incompatible linearisations; this keeps the seeds diverse but plausible.
    """
    t_f = rng.uniform(0.08, 0.35)
    s = np.linspace(0.0, 1.0, prob.k)[:, None]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1
    d01, d11 = -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    a00, a10, a01, a11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
    a, b = rng.uniform(-0.8, 0.8, (2, 1, 2))
    ps, cs = np.sin(np.pi * s), np.cos(np.pi * s)
    bump = a * ps**2 + b * ps**2 * cs
    dbump = np.pi * (a * 2 * ps * cs + b * (2 * ps * cs**2 - ps**3))
    ddbump = np.pi**2 * (
        a * 2 * (cs**2 - ps**2) + b * (2 * cs**3 - 4 * ps**2 * cs - 3 * ps**2 * cs)
    )
    vel0, vel1 = t_f * prob.ud0, t_f * prob.ud1
    u = h00 * prob.u0 + h10 * vel0 + h01 * prob.u1 + h11 * vel1 + bump
    du = d00 * prob.u0 + d10 * vel0 + d01 * prob.u1 + d11 * vel1 + dbump
    ddu = a00 * prob.u0 + a10 * vel0 + a01 * prob.u1 + a11 * vel1 + ddbump
    m_u, bias = prob.model.mass_bias(u, du / t_f)
    tau = np.einsum("bij,bj->bi", m_u, ddu / t_f**2) + bias
    p = np.clip(tau / prob.lim, -1.0, 1.0)
    return np.concatenate([[t_f / _T_REF], p[:, 0], p[:, 1]])


def _accept(
    leg: Leg,
    prob: _Shooting,
    res: Any,
    index: int,
    v: float,
    tol: tuple[float, float],
    jl: FloatArray | None,
) -> ProtractionOptimum | None:
    """Re-simulate an SLSQP solution with DOP853; the optimum if it meets ``tol``, else None."""
    z = np.array(res.x, dtype=float)
    z[1:] = np.clip(z[1:], -1.0, 1.0)  # SLSQP may step a hair past a bound
    t, tau = prob.split(z[None])
    duration = float(t[0])
    knots = tau[0]
    traj = simulate_swing(leg, prob.u0, prob.ud0, knots, duration, v=v)
    err_u = float(np.max(np.abs(traj.u[-1] - prob.u1)))
    err_ud = float(np.max(np.abs(traj.ud[-1] - prob.ud1)))
    excess = 0.0
    if jl is not None:
        excess = float(max(0.0, np.max(jl[:, 0] - traj.u), np.max(traj.u - jl[:, 1])))
    if err_u > tol[0] or err_ud > tol[1] or excess > tol[0]:
        return None
    effort = float(prob.effort(z)[0])
    return ProtractionOptimum(
        duration=duration,
        cost=float(duration + prob.w * effort),
        effort=effort,
        knots=knots,
        knot_times=np.linspace(0.0, duration, prob.k),
        trajectory=traj,
        violation_u=err_u,
        violation_ud=err_ud,
        joint_limit_violation=excess,
        seed=index,
        iterations=int(res.nit),
    )
