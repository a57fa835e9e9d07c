"""Protraction optimiser (thesis 4.2.3, figures 4-19 to 4-21): fast, low-effort swings.

Minimise ``J = t_f + w * integral(tau_s^2 + tau_k^2) dt`` (``w = 0.01``) over the duration ``t_f``
and the actuator torques, from a lift-off state to a touchdown state
(:mod:`~strideplan.protraction.endpoints`), within the rectangular torque limits, the joint limits,
with the foot at or above the ground throughout, at least ``clearance`` above it at mid-swing and
below a ceiling under the shoulder line, and, given a supply, within the torque interval the
drives can make from the bus at each joint rate (:func:`strideplan.supply.torque_interval`:
voltage, current limit and back-EMF, thesis 4.2.2).
The torques are piecewise linear between ``n_knots`` knots equally spaced in normalised time
``s = t / t_f`` (so the bounds on the knots are the torque limits everywhere and the effort
integral is exact). Multiple shooting: each knot interval is integrated by a fixed-step RK4 from
its own start state, a decision variable, and continuity is an equality constraint; a segment
depends on nine variables, so the constraint Jacobian is taken by central differences of all
segments and all their perturbations as one vectorised batch. Single shooting (one integration
from lift-off) was the first method: at speed its terminal state is so sensitive to the early
torques that SLSQP stalls (docs/protraction.md). SLSQP (scipy) solves from many random seeds, as
the thesis did with fmincon; :func:`protraction_speeds` continues in speed (each speed's best
optimum seeds the next). Each optimum is then re-simulated with scipy's DOP853
(:func:`~strideplan.protraction.simulate.simulate_swing`) and kept only if it meets the terminal
tolerance, the joint limits, the foot-height constraints and the supply interval there.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._extras import require_extra
from ..chain import GRAVITY
from ..errors import ClearanceError, ProtractionError
from ..leg import Leg
from ..progress import Progress, ProgressArg, check_progress
from ..summary import summary_repr
from ..supply import Supply, required_bus_voltage, torque_interval
from .endpoints import default_endpoints, resolve_endpoint
from .model import SwingModel
from .simulate import SwingTrajectory, simulate_swing

__all__ = [
    "DEFAULT_BELOW_SHOULDER",
    "DEFAULT_CLEARANCE",
    "DEFAULT_SEEDS",
    "HEIGHT_TOL",
    "ProtractionOptimum",
    "ProtractionResult",
    "optimize_protraction",
    "protraction_speeds",
    "reachable_clearance",
]

FloatArray = NDArray[np.float64]
_T_REF = 0.1  # s, scale of the duration variable
_VEL_SCALE = 0.05  # s, weights rate errors against angle errors in the terminal constraints
_T_BOUNDS = (0.02, 2.0)  # s
_KS_RHO = 1000.0  # 1/rad (1/m for the ceiling), sharpness of the aggregated constraints
# Sharpness of the aggregated supply constraints, whose margins are fractions of the bus voltage
# and of the current limit: conservative by at most log(4 m + 2) / _KS_SUPPLY, 0.2 V at 48 V.
_KS_SUPPLY = 1000.0
_GROUND_MATCH = 1e-3  # m: lift-off and touchdown feet closer than this are on one level
_N_OUT = 401  # least number of samples of the DOP853 re-simulation the checks read
#: Default least foot height above the ground at mid-swing [m].
DEFAULT_CLEARANCE = 0.03
#: Default tolerance [m] of the foot-height checks on the re-simulated swing (0.1 mm).
HEIGHT_TOL = 1e-4
#: Default least distance [m] of the foot below the shoulder line (the ceiling): the MuJoCo half
#: robot's trunk capsule (radius 0.03 m) plus its foot sphere (radius 0.015 m), rounded up.
DEFAULT_BELOW_SHOULDER = 0.05
#: Default number of random starting guesses per optimisation.
DEFAULT_SEEDS = 16


@dataclass(frozen=True, repr=False)
class ProtractionOptimum:
    """One converged optimum of :func:`optimize_protraction`.

    Attributes:
        duration: swing time ``t_f`` [s].
        cost: ``J = t_f + w * effort`` [s].
        effort: ``integral(tau_s^2 + tau_k^2) dt`` [N^2 m^2 s] (thesis 4.2.3): a cost, larger for
            a harder swing (unlike the planner's :attr:`strideplan.planner.Plan.effort`).
        knots: actuator torques at the knots (K, 2) [N m], piecewise linear in time.
        knot_times: times of the knots [s].
        trajectory: the re-simulated swing (DOP853), with shoulder reaction forces.
        violation_u, violation_ud: terminal errors of the re-simulated swing, max over joints
            [rad, rad/s].
        joint_limit_violation: largest excursion past a joint limit along the swing (0 if none).
        seed: index of the random seed that produced it (``-1 - j``: the ``j``-th ``initial``).
        iterations: SLSQP iterations.
        min_foot_height: lowest foot height above the ground along the re-simulated swing [m].
        mid_foot_height: foot height above the ground at ``t_f / 2`` on it [m].
        max_foot_height: highest foot height above the ground on it (the apex) [m].
        required_voltage: with a supply, the lowest bus voltage [V] at which the re-simulated
            swing's torques stay within its drives at every sample
            (:func:`strideplan.supply.required_bus_voltage`; ``inf`` past a current limit); NaN
            without one (:meth:`required_bus_voltage` asks any drives).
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
    min_foot_height: float = math.nan
    mid_foot_height: float = math.nan
    max_foot_height: float = math.nan
    required_voltage: float = math.nan

    def __repr__(self) -> str:
        return summary_repr(self)

    def voltages(self, supply: Supply) -> FloatArray:
        """Terminal voltages (n, 2) [V] of the drives of ``supply`` along the re-simulated swing
        (its torques at its joint rates, :meth:`strideplan.supply.Supply.voltages`)."""
        return supply.voltages(self.trajectory.tau, self.trajectory.ud)

    def required_bus_voltage(self, supply: Supply) -> float:
        """The lowest bus voltage [V] at which the drives of ``supply`` make the re-simulated
        swing (:func:`strideplan.supply.required_bus_voltage`; ``supply.bus_voltage`` unused)."""
        return required_bus_voltage(supply, self.trajectory.tau, self.trajectory.ud)

    def torque(self, t: ArrayLike) -> FloatArray:
        """Actuator torques (n, 2) at times ``t`` [s]."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([np.interp(tt, self.knot_times, self.knots[:, j]) for j in range(2)], 1)


@dataclass(frozen=True, repr=False)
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
        v: stride speed [m/s]; above_ground, clearance, below_shoulder: the foot constraints
            used.
        n_initial: starting guesses from ``initial`` tried before the ``n_seeds`` random ones.
        elapsed: wall time of the optimisation [s].
        supply: the supply whose torque interval bounded the swing (None: none).
        reason: why no optimum was found (empty when one was): no start converged, or no swing
            can exist (e.g. the drives cannot make any torque at an end state's joint rate).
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
    v: float = 0.0
    above_ground: bool = True
    clearance: float | None = None
    n_initial: int = 0
    elapsed: float = math.nan
    supply: Supply | None = None
    below_shoulder: float | None = None
    reason: str = ""

    def __repr__(self) -> str:
        return summary_repr(
            self,
            n_converged=self.n_converged,
            best_cost=self.optima[0].cost if self.optima else None,
        )

    @property
    def n_random_converged(self) -> int:
        """Converged optima that started from a random seed."""
        return sum(1 for o in self.optima if o.seed >= 0)

    @property
    def n_converged(self) -> int:
        """Number of converged optima."""
        return len(self.optima)

    @property
    def converged(self) -> bool:
        """Whether some start converged (else :attr:`reason` says why not)."""
        return bool(self.optima)

    @property
    def best(self) -> ProtractionOptimum:
        """The cheapest optimum (raises :class:`ProtractionError` with :attr:`reason` if none)."""
        if not self.optima:
            raise ProtractionError(self.reason)
        return self.optima[0]


class _Shooting:
    """Multiple shooting in normalised time: RK4 per knot interval, vectorised over segments.

    Decision vector ``z = (t_f / _T_REF, knots_s / ts_max, knots_k / tk_max, w_1 .. w_{S-1})``:
    ``S = K - 1`` segments (one per knot interval), ``w_i = (u, _VEL_SCALE ud)`` the state at the
    start of segment ``i`` (``w_0`` is the lift-off state, fixed). Each segment is integrated by
    ``m`` RK4 steps from its own start state under its two knots' linear torque, so a segment's
    end state, nodes and node rates depend on nine variables only (``t_f``, two knot pairs, its
    start state): their Jacobian is taken by central differences of all segments and all
    perturbations in one vectorised batch. Constraints (feasible: ``eq = 0``, ``ineq >= 0``): the
    continuity defects and the terminal state (eq); the joint limits (aggregated per segment) and
    the foot height above the ground (a row each) and below the ceiling (aggregated per segment)
    at every node and at the cubic-Hermite midpoint between nodes; the mid-swing clearance at ``s = 1/2`` (a node by
    construction); with a supply, each actuator's torque within its drive interval at every node
    and midpoint (aggregated per segment and side) (ineq).
    """

    def __init__(
        self,
        model: SwingModel,
        start: tuple[FloatArray, FloatArray],
        target: tuple[FloatArray, FloatArray],
        limits: FloatArray,
        n_knots: int,
        substeps: int,
        joint_limits: FloatArray | None,
        w: float,
        ground_y: float | None,
        above_ground: bool,
        clearance: float | None,
        ceiling_y: float | None,
        drive_bounds: FloatArray | None,
    ) -> None:
        self.model = model
        self.u0, self.ud0 = start
        self.u1, self.ud1 = target
        self.lim = limits
        self.k = n_knots
        self.segs = n_knots - 1
        self.m = substeps
        self.n = self.segs * substeps
        self.jl = joint_limits
        self.w = w
        self.ground_y = ground_y
        self.above_ground = above_ground and ground_y is not None
        self.clearance = clearance if ground_y is not None else None
        self.ceiling_y = ceiling_y
        self.drive_bounds = drive_bounds
        self.nz = 1 + 2 * n_knots + 4 * (self.segs - 1)
        # s = 1/2 as (segment, node): a segment boundary (node m-1 of the segment before it)
        # when S is even, the middle node of the middle segment (m even) when S is odd.
        if self.segs % 2 == 0:
            self.mid = (self.segs // 2 - 1, substeps - 1)
        else:
            self.mid = (self.segs // 2, substeps // 2 - 1)
        last = model.chain.n - 1
        self._foot = (last, float(model.chain.length[last]))
        # Effort quadratic form of a piecewise-linear profile on [0, 1]: integral = p^T Q p.
        hk = 1.0 / (n_knots - 1)
        q = np.zeros((n_knots, n_knots))
        for i in range(n_knots - 1):
            q[i : i + 2, i : i + 2] += hk / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        self.Q = q
        # Global columns of each segment's nine local variables (t, tau_a, tau_b, u, ud);
        # -1: none (segment 0's start state is fixed).
        cols = np.full((self.segs, 9), -1, dtype=np.int64)
        for i in range(self.segs):
            cols[i, 0] = 0
            cols[i, 1:5] = [1 + i, 1 + n_knots + i, 2 + i, 2 + n_knots + i]
            if i > 0:
                cols[i, 5:9] = 1 + 2 * n_knots + 4 * (i - 1) + np.arange(4)
        self.cols = cols
        self._cache_x: bytes | None = None
        self._cache: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None = None

    # -------------------------------------------------------------------- decision vector
    def split(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Duration (B,) [s] and actuator knot torques (B, K, 2) from decision vectors (B, nz)."""
        t = z[:, 0] * _T_REF
        p = z[:, 1 : 1 + 2 * self.k].reshape(z.shape[0], 2, self.k).transpose(0, 2, 1)
        return t, p * self.lim

    def pack(self, t_f: float, knots: FloatArray, u: FloatArray, ud: FloatArray) -> FloatArray:
        """``z`` from a duration, knots (K, 2) and the states (S, 2) at the segment starts."""
        p = np.clip(knots / self.lim, -1.0, 1.0)
        w = np.concatenate([u[1:], _VEL_SCALE * ud[1:]], axis=1)
        return np.concatenate([[t_f / _T_REF], p[:, 0], p[:, 1], w.reshape(-1)])

    def _local(self, z: FloatArray) -> FloatArray:
        """The nine local variables (S, 9) of every segment, in ``z``'s units."""
        loc = np.zeros((self.segs, 9))
        have = self.cols >= 0
        loc[have] = z[self.cols[have]]
        loc[0, 5:7] = self.u0
        loc[0, 7:9] = _VEL_SCALE * self.ud0
        return loc

    # -------------------------------------------------------------------- cost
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

    # -------------------------------------------------------------------- dynamics
    def _integrate(self, loc: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Node ``u`` and ``ud`` (B, m, 2) of segments with local variables ``loc`` (B, 9).

        RK4 in ``s = t / t_f`` over one knot interval: ``du/ds = t_f ud``, ``dud/ds = t_f u_dd``
        (eq. 4.32), the torque linear between the interval's knots. A diverging trial point gives
        non-finite values, which SLSQP rejects; no warning is raised.
        """
        t = (loc[:, 0] * _T_REF)[:, None]
        tau_a = loc[:, 1:3] * self.lim
        tau_b = loc[:, 3:5] * self.lim
        u = loc[:, 5:7].copy()
        ud = loc[:, 7:9] / _VEL_SCALE
        h = 1.0 / (self.segs * self.m)
        nb = loc.shape[0]
        nodes_u = np.empty((nb, self.m, 2))
        nodes_ud = np.empty((nb, self.m, 2))

        def acc(uu: FloatArray, vv: FloatArray, sig: float) -> FloatArray:
            # Non-finite states (a diverging trial point) propagate as NaN through the dynamics.
            return self.model.accel(uu, vv, (1.0 - sig) * tau_a + sig * tau_b)

        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            for i in range(self.m):
                s0, s1 = i / self.m, (i + 1) / self.m
                sm = 0.5 * (s0 + s1)
                k1u, k1v = t * ud, t * acc(u, ud, s0)
                u2, v2 = u + 0.5 * h * k1u, ud + 0.5 * h * k1v
                k2u, k2v = t * v2, t * acc(u2, v2, sm)
                u3, v3 = u + 0.5 * h * k2u, ud + 0.5 * h * k2v
                k3u, k3v = t * v3, t * acc(u3, v3, sm)
                u4, v4 = u + h * k3u, ud + h * k3v
                k4u, k4v = t * v4, t * acc(u4, v4, s1)
                u = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u)
                ud = ud + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
                nodes_u[:, i] = u
                nodes_ud[:, i] = ud
        return nodes_u, nodes_ud

    def _points(self, loc: FloatArray, nodes_u: FloatArray, nodes_ud: FloatArray) -> FloatArray:
        """``u`` (B, 2m, 2) at each node and at the cubic-Hermite midpoint before it."""
        dt = (loc[:, 0] * _T_REF / (self.segs * self.m))[:, None, None]
        prev_u = np.concatenate([loc[:, None, 5:7], nodes_u[:, :-1]], axis=1)
        prev_ud = np.concatenate([loc[:, None, 7:9] / _VEL_SCALE, nodes_ud[:, :-1]], axis=1)
        mids = 0.5 * (prev_u + nodes_u) + dt / 8.0 * (prev_ud - nodes_ud)
        return np.stack([mids, nodes_u], axis=2).reshape(loc.shape[0], 2 * self.m, 2)

    def _supply_margins(
        self, loc: FloatArray, nodes_u: FloatArray, nodes_ud: FloatArray
    ) -> FloatArray:
        """Per segment the least drive-interval margin (B, 4): shoulder above / below, knee
        above / below, each a smooth lower bound (Kreisselmeier-Steinhauser) of the margins at
        the segment's start, its nodes and the cubic-Hermite midpoints between them.

        The interval of :func:`strideplan.supply.torque_interval` at rate ``qd`` is
        ``max(-ic - b qd, -av - kv qd) <= tau <= min(ic - b qd, av - kv qd)``; each of its four
        terms is a margin, ``(av -+ (tau + kv qd)) / av`` the bus voltage's fraction left and
        ``(ic -+ (tau + b qd)) / ic`` the current limit's (docs/supply.md)."""
        assert self.drive_bounds is not None
        nb = loc.shape[0]
        dt = (loc[:, 0] * _T_REF / (self.segs * self.m))[:, None, None]
        u0 = loc[:, None, 5:7]
        ud0 = loc[:, None, 7:9] / _VEL_SCALE
        prev_u = np.concatenate([u0, nodes_u[:, :-1]], axis=1)
        prev_ud = np.concatenate([ud0, nodes_ud[:, :-1]], axis=1)
        mid_ud = 1.5 * (nodes_u - prev_u) / dt - 0.25 * (prev_ud + nodes_ud)
        rate = np.concatenate(
            [ud0, np.stack([mid_ud, nodes_ud], axis=2).reshape(nb, 2 * self.m, 2)], axis=1
        )
        sig = np.arange(2 * self.m + 1) / (2.0 * self.m)
        tau_a = loc[:, None, 1:3] * self.lim
        tau_b = loc[:, None, 3:5] * self.lim
        tau = (1.0 - sig[None, :, None]) * tau_a + sig[None, :, None] * tau_b  # (B, P, 2)
        ic, av, kv, b = (self.drive_bounds[:, k] for k in range(4))
        volt = (tau + kv * rate) / av  # V / V_bus
        curr = (tau + b * rate) / ic  # i / i_max
        out = np.empty((nb, 4))
        with np.errstate(over="ignore", invalid="ignore"):
            for a in range(2):
                for side, sign in enumerate((1.0, -1.0)):
                    mg = np.concatenate([1.0 - sign * volt[:, :, a], 1.0 - sign * curr[:, :, a]], 1)
                    lo = np.min(mg, axis=1, keepdims=True)
                    ks = np.log(np.sum(np.exp(-_KS_SUPPLY * (mg - lo)), axis=1)) / _KS_SUPPLY
                    out[:, 2 * a + side] = lo[:, 0] - ks
        return out

    def _outputs(self, loc: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """End states (B, 4) in ``z``'s units, inequality values (B, g), foot heights (B, m)."""
        nodes_u, nodes_ud = self._integrate(loc)
        end = np.concatenate([nodes_u[:, -1], _VEL_SCALE * nodes_ud[:, -1]], axis=1)
        pts = self._points(loc, nodes_u, nodes_ud)
        parts = []
        if self.jl is not None:
            # Per joint and side, the segment's margins aggregated into a smooth lower bound of
            # their minimum (Kreisselmeier-Steinhauser): four rows per segment instead of 8 m,
            # conservative by at most log(2 m) / _KS_RHO.
            margins = np.concatenate([pts - self.jl[:, 0], self.jl[:, 1] - pts], axis=2)
            lo = np.min(margins, axis=1, keepdims=True)
            with np.errstate(over="ignore", invalid="ignore"):
                soft = (
                    lo[:, 0] - np.log(np.sum(np.exp(-_KS_RHO * (margins - lo)), axis=1)) / _KS_RHO
                )
            parts.append(soft)
        heights = np.zeros((loc.shape[0], self.m))
        if self.ground_y is not None or self.ceiling_y is not None:
            with np.errstate(invalid="ignore", over="ignore"):
                foot_y = self.model.point(pts.reshape(-1, 2), *self._foot)[:, 1]
            foot_y = foot_y.reshape(loc.shape[0], 2 * self.m)
            if self.ground_y is not None:
                y = foot_y - self.ground_y
                heights = y[:, 1::2]
                if self.above_ground:
                    parts.append(y)
            if self.ceiling_y is not None:
                # One row per segment: a smooth lower bound of the least margin (as the joint
                # limits), conservative by at most log(2 m) / _KS_RHO.
                room = self.ceiling_y - foot_y
                least = np.min(room, axis=1, keepdims=True)
                with np.errstate(over="ignore", invalid="ignore"):
                    spread = np.log(np.sum(np.exp(-_KS_RHO * (room - least)), axis=1)) / _KS_RHO
                parts.append(least - spread[:, None])
        if self.drive_bounds is not None:
            parts.append(self._supply_margins(loc, nodes_u, nodes_ud))
        ineq = np.concatenate(parts, axis=1) if parts else np.zeros((loc.shape[0], 0))
        return end, ineq, heights

    def simulate_nodes(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Node ``u``, ``ud`` (S, m, 2) of the segments of one decision vector."""
        return self._integrate(self._local(z))

    # -------------------------------------------------------------------- constraints
    def _evaluate(self, z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        key = z.tobytes()
        if self._cache_x == key and self._cache is not None:
            return self._cache
        loc = self._local(z)
        segs, nl = self.segs, 9
        eps = 1e-6 * np.maximum(1.0, np.abs(loc))
        batch = np.repeat(loc[:, None, :], 2 * nl + 1, axis=1)  # (S, 19, 9)
        idx = np.arange(nl)
        batch[:, 1 + idx, idx] += eps
        batch[:, 1 + nl + idx, idx] -= eps
        end, ineq, heights = self._outputs(batch.reshape(-1, nl))
        end = end.reshape(segs, 2 * nl + 1, 4)
        ineq = ineq.reshape(segs, 2 * nl + 1, -1)
        heights = heights.reshape(segs, 2 * nl + 1, self.m)
        two_eps = 2.0 * eps[:, :, None]  # (S, 9, 1)
        d_end = (end[:, 1 : 1 + nl] - end[:, 1 + nl :]) / two_eps  # (S, 9, 4)
        d_ineq = (ineq[:, 1 : 1 + nl] - ineq[:, 1 + nl :]) / two_eps  # (S, 9, g)
        d_h = (heights[:, 1 : 1 + nl] - heights[:, 1 + nl :]) / two_eps  # (S, 9, m)
        # Equalities: continuity defects end_i - w_{i+1}, and the terminal state.
        target = np.concatenate([self.u1, _VEL_SCALE * self.ud1])
        nxt = np.concatenate([loc[1:, 5:9], target[None]], axis=0)
        eq = (end[:, 0] - nxt).reshape(-1)
        jeq = np.zeros((4 * segs, self.nz))
        for i in range(segs):
            rows = slice(4 * i, 4 * i + 4)
            have = self.cols[i] >= 0
            jeq[rows][:, self.cols[i][have]] += d_end[i][have].T
            if i + 1 < segs:
                jeq[rows][:, self.cols[i + 1][5:9]] -= np.eye(4)
        # Inequalities: per-segment values; the touchdown node's ground height (0 by the
        # terminal constraint) is left out; then the mid-swing clearance.
        g = ineq.shape[2]
        keep = np.ones((segs, g), dtype=bool)
        if self.above_ground:
            keep[-1, (4 if self.jl is not None else 0) + 2 * self.m - 1] = False
        vals = [ineq[:, 0][keep]]
        jin_rows = []
        for i in range(segs):
            have = self.cols[i] >= 0
            block = np.zeros((g, self.nz))
            block[:, self.cols[i][have]] = d_ineq[i][have].T
            jin_rows.append(block[keep[i]])
        if self.clearance is not None:
            si, ni = self.mid
            vals.append(np.array([heights[si, 0, ni] - self.clearance]))
            row = np.zeros((1, self.nz))
            have = self.cols[si] >= 0
            row[0, self.cols[si][have]] = d_h[si][have][:, ni]
            jin_rows.append(row)
        ineq0 = np.concatenate(vals)
        jin = np.concatenate(jin_rows, axis=0) if jin_rows else np.zeros((0, self.nz))
        self._cache_x = key
        self._cache = (eq, jeq, ineq0, jin)
        return self._cache

    def eq(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[0]

    def eq_jac(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[1]

    def ineq(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[2]

    def ineq_jac(self, z: FloatArray) -> FloatArray:
        return self._evaluate(z)[3]


def _ground(
    model: SwingModel, start: tuple[FloatArray, FloatArray], target: tuple[FloatArray, FloatArray]
) -> float:
    """Height of the ground relative to the shoulder: the foot's at lift-off and touchdown."""
    last = model.chain.n - 1
    feet = model.point(np.stack([start[0], target[0]]), last, float(model.chain.length[last]))
    if abs(feet[0, 1] - feet[1, 1]) > _GROUND_MATCH:
        raise ClearanceError(
            f"the foot is {1e3 * feet[0, 1]:.1f} mm from the shoulder at lift-off but "
            f"{1e3 * feet[1, 1]:.1f} mm at touchdown: a ground clearance needs both on one level "
            "(give endpoints at one height, or clearance=None and above_ground=False)"
        )
    return float(feet[0, 1])


def reachable_clearance(leg: Leg, ground_y: float, *, joint_limits: bool = True) -> float:
    """Highest foot height above the ground [m] the leg reaches, shoulder fixed (``ground_y``:
    the ground's height relative to the shoulder). Within the joint limits: a 401 x 401 grid of
    the joint-limit box refined by a bounded scipy minimisation; without them the leg's length."""
    if not joint_limits:
        return float(sum(lk.length for lk in leg.links)) - ground_y
    require_extra("studies", "scipy", needed_by="reachable_clearance (within the joint limits)")
    from scipy.optimize import minimize

    model = SwingModel(leg, GRAVITY)
    last = model.chain.n - 1
    length = float(model.chain.length[last])
    jl = np.asarray(leg.joint_limits, dtype=float)
    grid = np.stack(
        np.meshgrid(*(np.linspace(lo, hi, 401) for lo, hi in jl), indexing="ij"), -1
    ).reshape(-1, 2)
    y = model.point(grid, last, length)[:, 1]
    best = grid[int(np.argmax(y))]
    res = minimize(
        lambda u: -float(model.point(u[None], last, length)[0, 1]),
        best,
        method="L-BFGS-B",
        bounds=[tuple(b) for b in jl],
    )
    return max(float(y.max()), -float(res.fun)) - ground_y


def optimize_protraction(
    leg: Leg | None = None,
    start: Any = None,
    target: Any = None,
    *,
    w: float = 0.01,
    n_seeds: int = DEFAULT_SEEDS,
    n_knots: int = 8,
    n_steps: int | None = None,
    seed: int | None = 0,
    limits: Sequence[float] | None = None,
    h: float = 0.45,
    v: float = 0.0,
    joint_limits: bool = True,
    above_ground: bool = True,
    clearance: float | None = DEFAULT_CLEARANCE,
    below_shoulder: float | None = DEFAULT_BELOW_SHOULDER,
    supply: Supply | None = None,
    initial: Sequence[ProtractionOptimum] = (),
    tol: tuple[float, float] = (1e-3, 1e-2),
    height_tol: float = HEIGHT_TOL,
    maxiter: int = 300,
    weight_scale: float = 0.05,
    on_seed: Callable[[int, ProtractionOptimum | None], None] | None = None,
    progress: ProgressArg = True,
) -> ProtractionResult:
    """Fast, low-effort protraction torque profiles from many random seeds (thesis 4.2.3).

    Minimises ``J = t_f + w * integral(tau_s^2 + tau_k^2) dt`` subject to the swing dynamics
    (eq. 4.32), ``|tau_s| <= ts_max``, ``|tau_k| <= tk_max`` (exact: piecewise-linear torques with
    bounded knots), the terminal state equal to ``target``, if ``joint_limits`` the leg's joint
    limits, if ``above_ground`` the foot at or above the ground after lift-off, the foot at
    least ``clearance`` above the ground at mid-swing, at least ``below_shoulder`` below the
    shoulder line throughout, and with a ``supply`` the torques within its drives' interval at
    the joint rates. See the module docstring for the method.

    Args:
        leg: the leg (default :meth:`.Leg.front`).
        start, target: lift-off and touchdown states, each ``(u, ud)`` (shape (2, 2)) or a shoulder
            position ``(x, h)`` relative to the foot (foot at rest on the ground, shoulder moving at
            ``v``). Default: :func:`default_endpoints` at height ``h``, the stance end points of
            the gait the planner's studies use (:class:`strideplan.profiles.MpcGait`), i.e.
            ``x = +0.15`` m at lift-off and ``-0.15`` m at touchdown for the front leg.
        w: effort weight [s / (N^2 m^2 s)] (thesis: 0.01).
        n_seeds: number of random starting guesses (module docstring).
        n_knots: torque knots per joint (>= 2).
        n_steps: RK4 steps of the shooting integrator (rounded up to a multiple of ``n_knots - 1``,
            with an even number per knot interval when ``n_knots`` is even, so that mid-swing is a
            node). Default ``max(70, 14 |v|)``: the end rates grow with the speed, and so does
            the step count the DOP853 re-simulation needs to meet ``tol`` (docs/protraction.md).
        seed: seed of the random generator (``None``: fresh entropy).
        limits: torque limits ``(ts_max, tk_max)`` [N m] (default ``leg.torque_limits``).
        h: shoulder height for the default endpoints [m].
        v: stride speed [m/s] setting the endpoint rates (0: at rest relative to the shoulder).
        joint_limits: enforce ``leg.joint_limits`` along the swing.
        above_ground: keep the foot at or above the ground (the level of the foot at lift-off and
            touchdown) throughout the swing.
        clearance: least foot height above the ground at mid-swing (``t = t_f / 2``) [m]; ``None``
            for none. Raises :class:`~strideplan.errors.ClearanceError` if the leg cannot lift its
            foot that high at all.
        below_shoulder: the ceiling: least distance [m] of the foot below the shoulder line
            throughout the swing (:data:`DEFAULT_BELOW_SHOULDER`, 0.05 m: the trunk and the foot);
            ``None`` for none. Raises :class:`~strideplan.errors.ClearanceError` if the ceiling is
            not above ``clearance``.
        supply: the bus voltage and drives (:class:`strideplan.supply.Supply`, e.g.
            ``Supply.thesis("front", 48.0)``): each actuator's torque within the interval its
            drive can make at the joint rate (:func:`strideplan.supply.torque_interval`; checked
            against ``leg.torque_limits``) at every node and midpoint, and again on the
            re-simulation. ``None``: no supply limit. If the interval is empty at an end state's
            rate no swing exists: the result has no optima and says why (``reason``).
        initial: optima (e.g. at a neighbouring speed) tried as starting guesses before the
            random seeds; their results have ``seed = -1, -2, ...``.
        tol: terminal tolerance ``(rad, rad/s)`` checked on the DOP853 re-simulation.
        height_tol: how far [m] the re-simulated foot may be below the ground, below
            ``clearance`` at mid-swing or above the ceiling and the optimum still be kept.
        maxiter: SLSQP iteration limit per seed.
        weight_scale: overlay weights decay by ``e`` every ``weight_scale * J_min`` of extra cost.
        on_seed: called after each seed with its index and optimum (``None`` if it failed).
        progress: report the starting guesses done (:mod:`strideplan.progress`): True (default)
            a bar on stderr, False none, or a callable ``progress(done, total)``.

    Returns:
        A :class:`ProtractionResult` with every converged optimum sorted by cost
        (:attr:`~ProtractionResult.converged` False and :attr:`~ProtractionResult.reason` when
        none).
    """
    require_extra("studies", "scipy", "threadpoolctl", needed_by="optimize_protraction")
    from scipy.optimize import minimize
    from threadpoolctl import threadpool_limits

    check_progress(progress)
    t_start = time.perf_counter()
    leg = Leg.front() if leg is None else leg
    if not isinstance(leg, Leg):
        raise ProtractionError(f"leg must be a strideplan.Leg, got {type(leg).__name__}")
    for name, val in (
        ("w", w),
        ("h", h),
        ("v", v),
        ("weight_scale", weight_scale),
        ("height_tol", height_tol),
    ):
        if not math.isfinite(val):
            raise ProtractionError(f"{name} must be finite, got {val}")
    if w < 0:
        raise ProtractionError(f"w must be >= 0, got {w}")
    if weight_scale <= 0 or height_tol <= 0:
        raise ProtractionError(
            f"weight_scale and height_tol must be > 0, got {weight_scale}, {height_tol}"
        )
    if n_steps is None:
        n_steps = max(70, math.ceil(14 * abs(v))) if math.isfinite(v) else 70
    if n_seeds < 0 or n_knots < 2 or n_steps < 1 or maxiter < 1:
        raise ProtractionError("n_steps and maxiter must be >= 1, n_seeds >= 0, n_knots >= 2")
    if n_seeds + len(initial) < 1:
        raise ProtractionError("give n_seeds >= 1 or an initial optimum")
    if len(tol) != 2 or not all(t > 0 for t in tol):
        raise ProtractionError(f"tol must be (rad > 0, rad/s > 0), got {tol}")
    if clearance is not None and not (math.isfinite(clearance) and clearance >= 0):
        raise ClearanceError(f"clearance must be finite and >= 0 m (or None), got {clearance}")
    if below_shoulder is not None and not math.isfinite(below_shoulder):
        raise ClearanceError(f"below_shoulder must be finite (or None), got {below_shoulder}")
    if supply is not None and not isinstance(supply, Supply):
        raise ProtractionError(
            f"supply must be a strideplan.supply.Supply or None, got {type(supply).__name__}"
        )
    lim = np.asarray(leg.torque_limits if limits is None else limits, dtype=float)
    if lim.shape != (2,) or not np.all(np.isfinite(lim)) or np.any(lim <= 0):
        raise ProtractionError(f"limits must be two finite positive torques, got {limits!r}")
    x_lift, x_td = (0.0, 0.0)
    if start is None or target is None:
        x_lift, x_td = default_endpoints(leg, h)
    u0, ud0 = resolve_endpoint(leg, start, x_lift, h, v, "start")
    u1, ud1 = resolve_endpoint(leg, target, x_td, h, v, "target")
    segs = n_knots - 1
    m = max(1, math.ceil(n_steps / segs))
    if segs % 2 == 1 and m % 2 == 1:
        m += 1
    model = SwingModel(leg, GRAVITY)
    ground_y: float | None = None
    if above_ground or clearance is not None:
        ground_y = _ground(model, (u0, ud0), (u1, ud1))
    if clearance is not None:
        reach = reachable_clearance(leg, float(ground_y or 0.0), joint_limits=joint_limits)
        if clearance >= reach:
            raise ClearanceError(
                f"a mid-swing clearance of {clearance:g} m is more than the {leg.name} leg can "
                f"lift its foot above the ground ({reach:.3f} m"
                f"{' within its joint limits' if joint_limits else ''}); ask for less"
            )
    if below_shoulder is not None and ground_y is not None:
        room = -below_shoulder - ground_y  # the ceiling's height above the ground
        if room <= (clearance or 0.0):
            raise ClearanceError(
                f"a ceiling {below_shoulder:g} m below the shoulder is {room:.3f} m above the "
                f"ground, not above the {clearance or 0.0:g} m clearance; lower below_shoulder"
            )
    jl = np.asarray(leg.joint_limits, dtype=float) if joint_limits else None

    def result(
        optima: list[ProtractionOptimum], weights: FloatArray, n_initial: int, reason: str
    ) -> ProtractionResult:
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
            v=float(v),
            above_ground=bool(above_ground),
            clearance=None if clearance is None else float(clearance),
            n_initial=n_initial,
            elapsed=time.perf_counter() - t_start,
            supply=supply,
            below_shoulder=None if below_shoulder is None else float(below_shoulder),
            reason=reason,
        )

    drive_bounds = None
    if supply is not None:
        drive_bounds = supply.bounds(leg.torque_limits)
        reason = _ends_infeasible(supply, leg, lim, (ud0, ud1))
        if reason:
            return result([], np.zeros(0), 0, reason)
    prob = _Shooting(
        model,
        (u0, ud0),
        (u1, ud1),
        lim,
        n_knots,
        m,
        jl,
        w,
        ground_y,
        above_ground,
        clearance,
        None if below_shoulder is None else -float(below_shoulder),
        drive_bounds,
    )
    rng = np.random.default_rng(seed)
    n_loc = prob.nz - 1 - 2 * n_knots
    bounds = (
        [(_T_BOUNDS[0] / _T_REF, _T_BOUNDS[1] / _T_REF)]
        + [(-1.0, 1.0)] * (2 * n_knots)
        + [(None, None)] * n_loc
    )
    cons: list[dict[str, Any]] = [{"type": "eq", "fun": prob.eq, "jac": prob.eq_jac}]
    if (
        jl is not None
        or prob.above_ground
        or prob.clearance is not None
        or prob.ceiling_y is not None
        or supply is not None
    ):
        cons.append({"type": "ineq", "fun": prob.ineq, "jac": prob.ineq_jac})
    checks = _Checks(
        tol,
        jl,
        ground_y,
        above_ground,
        clearance,
        height_tol,
        prob.ceiling_y,
        supply,
        (float(lim[0]), float(lim[1])),
    )
    starts = [(-1 - j, _warm_seed(prob, opt)) for j, opt in enumerate(initial)]
    optima: list[ProtractionOptimum] = []
    desc = f"protraction v = {v:g} m/s"
    with (
        threadpool_limits(limits=1, user_api="blas"),
        Progress(progress, len(starts) + n_seeds, desc, "seed") as bar,
    ):
        # SLSQP's small dense subproblems gain nothing from BLAS threads, and on a shared
        # machine the threads' contention made each iteration ~50 times slower (bench/README.md).
        for index, z0 in _starts(prob, rng, starts, n_seeds):
            res = minimize(
                prob.cost,
                z0,
                jac=prob.cost_grad,
                method="SLSQP",
                bounds=bounds,
                constraints=cons,
                options={"maxiter": maxiter, "ftol": 1e-10},
            )
            opt = _accept(leg, prob, res, index, v, checks) if res.success else None
            if opt is not None:
                optima.append(opt)
            if on_seed is not None:
                on_seed(index, opt)
            bar.step(note=f"{len(optima)} converged")
    optima.sort(key=lambda o: o.cost)
    if optima:
        j = np.array([o.cost for o in optima])
        weights = np.exp(-(j - j[0]) / (weight_scale * j[0]))
    else:
        weights = np.zeros(0)
    reason = "" if optima else f"none of the {len(starts) + n_seeds} starts converged"
    return result(optima, weights, len(starts), reason)


def _ends_infeasible(
    supply: Supply, leg: Leg, limits: FloatArray, rates: tuple[FloatArray, FloatArray]
) -> str:
    """Why no swing can exist within the supply (an empty interval at an end state's joint
    rate: the end rates are fixed, so no torque there meets the supply), or the empty string."""
    lo, hi = torque_interval(
        supply,
        np.stack(rates),
        (float(limits[0]), float(limits[1])),
        table_limits=leg.torque_limits,
    )
    for k, end in enumerate(("lift-off", "touchdown")):
        for a, joint in enumerate(("shoulder", "knee")):
            if lo[k, a] > hi[k, a]:
                d = supply.drives[a]
                assert d.ke is not None
                past = (supply.bus_voltage + d.resistance * d.i_max) / (d.gear_ratio * d.ke)
                return (
                    f"no swing within the {supply.bus_voltage:g} V supply: the {end} {joint} "
                    f"rate {abs(float(rates[k][a])):.1f} rad/s is past the {past:.1f} rad/s at "
                    f"which the back-EMF alone drives more than the {d.i_max:g} A current limit "
                    "through the drive, so it can make no torque there"
                )
    return ""


def protraction_speeds(
    leg: Leg | None = None,
    speeds: Sequence[float] = (2.0, 5.0, 8.0, 10.0),
    *,
    on_speed: Callable[[float, ProtractionResult], None] | None = None,
    progress: ProgressArg = True,
    **kwargs: Any,
) -> list[ProtractionResult]:
    """:func:`optimize_protraction` at each speed, continued in speed: the previous speed's best
    optimum is the first starting guess at the next (``initial``), beside the random seeds.

    ``kwargs`` go to :func:`optimize_protraction` (``v`` and ``initial`` are set here). A speed
    where nothing converged passes on the last optimum found. ``progress`` reports the random
    seeds done over all speeds (:mod:`strideplan.progress`): True (default) a bar on stderr,
    False none, or a callable ``progress(done, total)``.
    """
    require_extra("studies", "scipy", "threadpoolctl", needed_by="protraction_speeds")
    if "v" in kwargs or "initial" in kwargs:
        raise ProtractionError("protraction_speeds sets v and initial itself")
    check_progress(progress)
    n_seeds = int(kwargs.get("n_seeds", DEFAULT_SEEDS))
    user_on_seed = kwargs.pop("on_seed", None)
    results: list[ProtractionResult] = []
    prev: list[ProtractionOptimum] = []
    with Progress(progress, len(speeds) * n_seeds, "protraction speeds", "seed") as bar:
        for v in speeds:

            def on_seed(index: int, opt: ProtractionOptimum | None, v: float = float(v)) -> None:
                if user_on_seed is not None:
                    user_on_seed(index, opt)
                if index >= 0:  # a random seed (the warm start from the last speed is extra)
                    bar.step(note=f"v = {v:g} m/s")

            res = optimize_protraction(
                leg, v=float(v), initial=prev, on_seed=on_seed, progress=False, **kwargs
            )
            results.append(res)
            if res.optima:
                prev = [res.best]
            if on_speed is not None:
                on_speed(float(v), res)
    return results


def _starts(
    prob: _Shooting,
    rng: np.random.Generator,
    initial: list[tuple[int, FloatArray]],
    n_seeds: int,
) -> Iterator[tuple[int, FloatArray]]:
    """The starting guesses: the ``initial`` ones, then ``n_seeds`` random ones."""
    yield from initial
    for i in range(n_seeds):
        yield i, _random_seed(prob, rng)


def _path_seed(
    prob: _Shooting, t_f: float, bump_a: FloatArray, bump_b: FloatArray, sigma: float
) -> FloatArray:
    """``z`` of a smooth path between the end states: the knots its inverse dynamics, clipped.

    ``u(s) = u0 + (u1 - u0)(3 s^2 - 2 s^3)`` plus lead-in and lead-out terms that carry the end
    rates and die out within ``sigma`` of each end (``sigma r (1 - r)^2``, ``r = s / sigma``),
    plus bumps ``a sin^2(pi s) + b sin^2(pi s) cos(pi s)`` per joint (zero value and slope at
    both ends).
    """
    s = np.linspace(0.0, 1.0, prob.k)[:, None]

    def lead(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        r = np.clip(x / sigma, 0.0, 1.0)
        on = x < sigma
        return (
            np.where(on, sigma * r * (1 - r) ** 2, 0.0),
            np.where(on, (1 - r) * (1 - 3 * r), 0.0),
            np.where(on, (6 * r - 4) / sigma, 0.0),
        )

    f0, d0, a0 = lead(s)
    g0, e0, b0 = lead(1.0 - s)
    ps, cs = np.sin(np.pi * s), np.cos(np.pi * s)
    du = prob.u1 - prob.u0
    vel0, vel1 = t_f * prob.ud0, t_f * prob.ud1
    u = prob.u0 + du * (3 * s**2 - 2 * s**3) + vel0 * f0 - vel1 * g0
    u = u + bump_a * ps**2 + bump_b * ps**2 * cs
    dudx = du * (6 * s - 6 * s**2) + vel0 * d0 + vel1 * e0
    dudx = dudx + np.pi * (bump_a * 2 * ps * cs + bump_b * (2 * ps * cs**2 - ps**3))
    ddu = du * (6 - 12 * s) + vel0 * a0 - vel1 * b0
    ddu = ddu + np.pi**2 * (bump_a * 2 * (cs**2 - ps**2) + bump_b * (2 * cs**3 - 7 * ps**2 * cs))
    m_u, bias = prob.model.mass_bias(u, dudx / t_f)
    tau = np.einsum("bij,bj->bi", m_u, ddu / t_f**2) + bias
    return prob.pack(t_f, np.clip(tau, -prob.lim, prob.lim), u[:-1], dudx[:-1] / t_f)


def _random_seed(prob: _Shooting, rng: np.random.Generator) -> FloatArray:
    """A random starting guess (:func:`_path_seed`): duration uniform in 0.08-0.35 s, the end
    rates dying out within 10-35 % of the swing, shoulder bumps within +-0.8 rad, the knee bent
    further by 0.2-1.2 rad at mid-swing (the leg collapses to swing, thesis 4.2.3) with a
    +-0.5 rad asymmetric part. Random knot torques alone fling the leg far off; a path keeps the
    seeds diverse but plausible, and its states at the segment starts are the shooting states."""
    t_f = rng.uniform(0.08, 0.35)
    sigma = rng.uniform(0.1, 0.35)
    bend = 1.0 if prob.u0[1] >= 0 else -1.0
    a = np.array([rng.uniform(-0.8, 0.8), bend * rng.uniform(0.2, 1.2)])
    b = np.array([rng.uniform(-0.8, 0.8), rng.uniform(-0.5, 0.5)])
    return _path_seed(prob, t_f, a, b, sigma)


def _warm_seed(prob: _Shooting, opt: ProtractionOptimum) -> FloatArray:
    """``z`` from an optimum (e.g. at another speed): its duration, its torques at the knots and
    its re-simulated states at the segment starts."""
    t_f = opt.duration
    tr = opt.trajectory
    times = np.linspace(0.0, t_f, prob.k)
    knots = opt.torque(times)
    ts = times[:-1]
    u = np.stack([np.interp(ts, tr.t, tr.u[:, j]) for j in range(2)], axis=1)
    ud = np.stack([np.interp(ts, tr.t, tr.ud[:, j]) for j in range(2)], axis=1)
    u[0], ud[0] = prob.u0, prob.ud0
    return prob.pack(t_f, knots, u, ud)


@dataclass(frozen=True)
class _Checks:
    """What a re-simulated optimum must meet to be kept."""

    tol: tuple[float, float]
    jl: FloatArray | None
    ground_y: float | None
    above_ground: bool
    clearance: float | None
    height_tol: float
    ceiling_y: float | None
    supply: Supply | None
    limits: tuple[float, float]


def _accept(
    leg: Leg, prob: _Shooting, res: Any, index: int, v: float, chk: _Checks
) -> ProtractionOptimum | None:
    """Re-simulate an SLSQP solution with DOP853; the optimum if it meets the checks, else None."""
    z = np.array(res.x, dtype=float)
    z[1 : 1 + 2 * prob.k] = np.clip(z[1 : 1 + 2 * prob.k], -1.0, 1.0)  # a hair past a bound
    t, tau = prob.split(z[None])
    duration = float(t[0])
    knots = tau[0]
    # Samples at every node and midpoint of the shooting grid (every r-th), and between them.
    r = math.ceil((_N_OUT - 1) / (2 * prob.segs * prob.m))
    n_out = 2 * prob.segs * prob.m * r + 1
    traj = simulate_swing(leg, prob.u0, prob.ud0, knots, duration, v=v, n_out=n_out)
    err_u = float(np.max(np.abs(traj.u[-1] - prob.u1)))
    err_ud = float(np.max(np.abs(traj.ud[-1] - prob.ud1)))
    excess = 0.0
    if chk.jl is not None:
        excess = float(max(0.0, np.max(chk.jl[:, 0] - traj.u), np.max(traj.u - chk.jl[:, 1])))
    height = traj.foot[:, 1] - (chk.ground_y if chk.ground_y is not None else traj.foot[0, 1])
    mid = float(np.interp(0.5 * duration, traj.t, height))
    if err_u > chk.tol[0] or err_ud > chk.tol[1] or excess > chk.tol[0]:
        return None
    if chk.above_ground and float(height.min()) < -chk.height_tol:
        return None
    if chk.clearance is not None and mid < chk.clearance - chk.height_tol:
        return None
    if chk.ceiling_y is not None and float(traj.foot[:, 1].max()) > chk.ceiling_y + chk.height_tol:
        return None
    required = math.nan
    if chk.supply is not None:
        lo, hi = torque_interval(
            chk.supply, traj.ud[::r], chk.limits, table_limits=leg.torque_limits
        )
        tau = traj.tau[::r]
        if np.any(tau < lo) or np.any(tau > hi):
            return None
        required = required_bus_voltage(chk.supply, traj.tau, traj.ud)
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
        min_foot_height=float(height.min()),
        mid_foot_height=mid,
        max_foot_height=float(height.max()),
        required_voltage=required,
    )
