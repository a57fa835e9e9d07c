"""Verification of a planned stride by inverse dynamics (thesis 5.2.4, "absolute assurance").

The planner (:class:`strideplan.Planner`) evaluates the SDFE of each state from a table of
coefficients. :func:`verify_plan` recomputes, for the chosen touchdown ``k``, the SDFE of every
state ``x_{k+j} = x_k + j dx`` (``dx = v dt``) directly from the chain dynamics
(:func:`strideplan.sdfe_points`, the stride primitive ``vy = ax = ay = 0``, ``vx = v``), the actuator
torques ``tau_j = Tinv (F_j - F_za)``, each sample's margin and binding constraint, and the
difference from the table's torques.

The thesis's remedy for violations *between* samples is to refine the time step: with
``refine = r > 1`` the demanded profile is resampled at ``r (s - 1) + 1`` instants from ``x_k`` to
``x_{k+s-1}`` (the original instants are every ``r``-th one) and the torques and SDFE tests are
computed at each refined state. The demanded forces between samples come from

* ``"linear"``: linear interpolation of the body forces in time;
* ``"foot"``: linear interpolation of the foot-force part ``F - F_zf`` (``F_zf`` of the original
  states), plus the exact ``F_zf`` of the refined state; the natural choice for a profile given
  relative to ``F_zf`` (a leg with mass cannot deliver zero body force at speed);
* a callable ``f(t) -> (n, 2)`` of the time since touchdown ``t`` [s] (e.g. the analytic profile).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .envelope import CONSTRAINTS, sdfe_contains, sdfe_margins, sdfe_points, sdfe_torques
from .errors import ShapeError, UnreachableStateError
from .summary import summary_repr

if TYPE_CHECKING:
    from .leg import Leg

__all__ = [
    "Refinement",
    "StrideTorques",
    "Verification",
    "stride_torques",
    "verify_plan",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
ForceFunction = Callable[[FloatArray], ArrayLike]
#: How the demand is resampled between samples when refining: ``"linear"``, ``"foot"`` or a
#: callable of the time since touchdown (module docstring).
Interpolation = str | ForceFunction


class PlanLike(Protocol):
    """What verification and validation need from a plan (a :class:`strideplan.planner.Plan`)."""

    @property
    def touchdown_x(self) -> float | None: ...

    @property
    def torques(self) -> FloatArray | None: ...

    @property
    def dt(self) -> float: ...


@dataclass(frozen=True, eq=False, repr=False)
class StrideTorques:
    """A stride evaluated directly from the dynamics at a given touchdown (no table).

    Usable wherever a plan is expected (:func:`verify_plan`,
    :func:`strideplan.mujoco_model.validate_in_mujoco`), e.g. to force a touchdown the planner
    rejected and see the violation.

    Attributes:
        touchdown_x: shoulder position at touchdown ``x_k`` [m].
        dt: time between samples [s].
        x: (s,) shoulder positions of the samples [m].
        torques: (s, 2) actuator torques that deliver each demanded force [N m].
        F_zf: (s, 2) body force with zero foot force at each state [N].
        margins: (s,) signed distance of each sample to its SDFE boundary [N] (positive inside).
        binding: (s,) name of the constraint giving each margin (:data:`CONSTRAINTS`).
        inside: (s,) whether each sample is inside its SDFE.
        effort: summed effort ``e`` of the stride, as :attr:`strideplan.planner.Plan.effort`
            (``e = 1 - (ts/ts_max)^2/2 - (tk/tk_max)^2/2`` per sample: larger means less torque).
    """

    touchdown_x: float
    dt: float
    x: FloatArray
    torques: FloatArray
    F_zf: FloatArray
    margins: FloatArray
    binding: list[str]
    inside: BoolArray
    effort: float

    def __repr__(self) -> str:
        return summary_repr(self, feasible=self.feasible)

    @property
    def feasible(self) -> bool:
        """Every sample lies inside its SDFE."""
        return bool(np.all(self.inside))


def _evaluate(
    leg: Leg, x: FloatArray, height: float, velocity: float, forces: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, list[str], BoolArray, FloatArray]:
    """Torques, F_zf, margins, binding names, inside flags and efforts at states ``x``."""
    pts = sdfe_points(leg, x, height, velocity)
    valid = np.asarray(pts["valid"], dtype=bool)
    if not np.all(valid):
        bad = x[~valid]
        raise UnreachableStateError(
            f"the {leg.name} leg cannot reach shoulder positions {np.round(bad, 4).tolist()} m at "
            f"h = {height} m (outside the joint limits or too close to a singularity)"
        )
    tinv, f_za, f_zf = pts["Tinv"], pts["F_za"], pts["F_zf"]
    ts, tk = leg.torque_limits
    mu = leg.friction
    tau = sdfe_torques(forces, f_za, tinv)
    margins, idx = sdfe_margins(forces, f_zf, f_za, tinv, ts, tk, mu)
    inside = sdfe_contains(forces, f_zf, f_za, tinv, ts, tk, mu)
    effort = (ts**2 - tau[:, 0] ** 2) / (2 * ts**2) + (tk**2 - tau[:, 1] ** 2) / (2 * tk**2)
    return tau, f_zf, margins, [CONSTRAINTS[i] for i in idx], inside, effort


def _as_forces(forces: ArrayLike) -> FloatArray:
    f = np.asarray(forces, dtype=float)
    if f.ndim != 2 or f.shape[1] != 2 or f.shape[0] < 1:
        raise ShapeError(f"forces must have shape (s, 2), got {f.shape}")
    return f


def stride_torques(
    leg: Leg,
    forces: ArrayLike,
    height: float,
    velocity: float,
    touchdown_x: float,
    dx: float,
) -> StrideTorques:
    """Torques, margins and SDFE tests of a stride touching down at ``touchdown_x``.

    Sample ``j`` is applied at ``x_j = touchdown_x + j dx``; the time step is ``dt = dx / v``.
    Everything is computed directly from the dynamics (no table).

    Raises:
        ShapeError: ``forces`` is not (s, 2).
        UnreachableStateError: some state of the stride is not a valid leg state.
    """
    f = _as_forces(forces)
    v = float(velocity)
    x = np.asarray(float(touchdown_x) + float(dx) * np.arange(f.shape[0]), dtype=np.float64)
    tau, f_zf, margins, binding, inside, effort = _evaluate(leg, x, float(height), v, f)
    return StrideTorques(
        touchdown_x=float(touchdown_x),
        dt=float(dx) / v,
        x=x,
        torques=tau,
        F_zf=f_zf,
        margins=margins,
        binding=binding,
        inside=inside,
        effort=float(effort.sum()),
    )


@dataclass(frozen=True, eq=False, repr=False)
class Refinement:
    """The stride at ``r`` times the sample rate (thesis 5.2.4).

    Attributes:
        factor: ``r``; the original sample ``j`` is refined instant ``r j``.
        t: (n,) times since touchdown [s], ``n = r (s - 1) + 1``.
        x: (n,) shoulder positions [m].
        forces: (n, 2) demanded body forces (interpolated) [N].
        torques: (n, 2) actuator torques [N m].
        margins: (n,) signed SDFE margins [N]; ``binding``: (n,) constraint names.
        inside: (n,) SDFE test at each instant.
    """

    factor: int
    t: FloatArray
    x: FloatArray
    forces: FloatArray
    torques: FloatArray
    margins: FloatArray
    binding: list[str]
    inside: BoolArray

    def __repr__(self) -> str:
        return summary_repr(self, feasible=self.feasible, first_violation=self.first_violation)

    @property
    def feasible(self) -> bool:
        """The refined profile stays inside the SDFE at every refined instant."""
        return bool(np.all(self.inside))

    @property
    def first_violation(self) -> float | None:
        """Time [s] of the first refined instant outside the SDFE, or None."""
        bad = np.flatnonzero(~self.inside)
        return float(self.t[bad[0]]) if bad.size else None


@dataclass(frozen=True, eq=False, repr=False)
class Verification:
    """Table torques of a plan against the inverse dynamics at the exact states.

    Attributes:
        touchdown_x: ``x_k`` [m]; ``x``: (s,) sample positions; ``t``: (s,) times [s].
        torques_table: (s, 2) the plan's torques (table method) [N m].
        torques_dynamics: (s, 2) torques recomputed from the dynamics [N m].
        abs_error: (s,) ``max_joint |tau_table - tau_dynamics|`` [N m].
        rel_error: (s,) ``abs_error / max_joint |tau_dynamics|`` (floor 1e-9 N m).
        margins: (s,) SDFE margins at the exact states [N]; ``binding``: (s,) names;
            ``inside``: (s,) SDFE tests.
        effort: summed effort ``e`` from the recomputed torques, as
            :attr:`strideplan.planner.Plan.effort` (larger means less torque).
        refined: the refined stride when ``refine > 1``, else None.
    """

    touchdown_x: float
    x: FloatArray
    t: FloatArray
    torques_table: FloatArray
    torques_dynamics: FloatArray
    abs_error: FloatArray
    rel_error: FloatArray
    margins: FloatArray
    binding: list[str]
    inside: BoolArray
    effort: float
    refined: Refinement | None

    def __repr__(self) -> str:
        return summary_repr(
            self,
            feasible=self.feasible,
            max_abs_error=self.max_abs_error,
            max_rel_error=self.max_rel_error,
        )

    @property
    def max_abs_error(self) -> float:
        """Largest torque difference over the stride [N m]."""
        return float(self.abs_error.max())

    @property
    def max_rel_error(self) -> float:
        """Largest per-sample relative torque difference."""
        return float(self.rel_error.max())

    @property
    def feasible(self) -> bool:
        """Every sample is inside its exactly computed SDFE (and, if refined, every instant)."""
        ok = bool(np.all(self.inside))
        return ok and (self.refined is None or self.refined.feasible)

    def summary(self) -> str:
        """A few lines for a terminal."""
        lines = [
            f"touchdown x = {self.touchdown_x:+.4f} m, {self.x.size} samples",
            (
                f"table vs inverse dynamics: max |dtau| = {self.max_abs_error:.3e} N m, "
                f"max relative = {self.max_rel_error:.3e}"
            ),
            (
                f"min margin {self.margins.min():.2f} N "
                f"({self.binding[int(np.argmin(self.margins))]}), "
                f"inside SDFE at all samples: {bool(np.all(self.inside))}"
            ),
        ]
        if self.refined is not None:
            r = self.refined
            where = "" if r.feasible else f" (first violation at t = {r.first_violation:.4f} s)"
            lines.append(
                f"refined x{r.factor} ({r.t.size} instants): min margin {r.margins.min():.2f} N, "
                f"inside everywhere: {r.feasible}{where}"
            )
        return "\n".join(lines)


def _refined_forces(
    interpolate: Interpolation,
    t: FloatArray,
    tr: FloatArray,
    forces: FloatArray,
    f_zf: FloatArray,
    f_zf_r: FloatArray,
) -> FloatArray:
    if callable(interpolate):
        out = np.asarray(interpolate(tr), dtype=float)
        if out.shape != (tr.size, 2):
            raise ShapeError(
                f"the force callable must return shape ({tr.size}, 2) for {tr.size} times, "
                f"got {out.shape}"
            )
        return out
    if interpolate == "linear":
        base, add = forces, np.zeros_like(f_zf_r)
    elif interpolate == "foot":
        base, add = forces - f_zf, f_zf_r
    else:
        raise ValueError(f"interpolate must be 'linear', 'foot' or a callable, got {interpolate!r}")
    return np.stack([np.interp(tr, t, base[:, i]) for i in range(2)], axis=1) + add


def verify_plan(
    leg: Leg,
    plan: PlanLike,
    forces: ArrayLike,
    height: float,
    velocity: float,
    refine: int = 1,
    *,
    interpolate: Interpolation = "linear",
) -> Verification:
    """Recompute a plan's torques from the inverse dynamics and compare (thesis 5.2.4).

    Args:
        leg: the leg the plan's table was made for.
        plan: a feasible :class:`strideplan.planner.Plan` (or a :class:`StrideTorques`): its
            ``touchdown_x``, ``dt`` and ``torques`` are used.
        forces: the (s, 2) demanded body forces the plan was made for [N].
        height, velocity: the stride's shoulder height [m] and speed [m/s].
        refine: ``r >= 1``; with ``r > 1`` also evaluate the profile at ``r`` times the rate.
        interpolate: how to resample the demand when refining (module docstring).

    Raises:
        ValueError: the plan has no touchdown (infeasible), ``refine < 1``, bad ``interpolate``.
        ShapeError: ``forces`` and the plan's torques disagree in shape.
        UnreachableStateError: a state of the stride is not reachable.
    """
    f = _as_forces(forces)
    if plan.touchdown_x is None or plan.torques is None:
        raise ValueError(
            "the plan has no touchdown (it is infeasible); verify a forced touchdown with "
            "stride_torques(leg, forces, height, velocity, touchdown_x, dx) instead"
        )
    r = int(refine)
    if r < 1:
        raise ValueError(f"refine must be >= 1, got {refine}")
    tab = np.asarray(plan.torques, dtype=float)
    if tab.shape != f.shape:
        raise ShapeError(f"the plan has torques of shape {tab.shape} but forces are {f.shape}")
    v = float(velocity)
    h = float(height)
    dt = float(plan.dt)
    dx = dt * v
    x0 = float(plan.touchdown_x)
    st = stride_torques(leg, f, h, v, x0, dx)
    diff = np.abs(tab - st.torques).max(axis=1)
    scale = np.maximum(np.abs(st.torques).max(axis=1), 1e-9)
    t = np.asarray(dt * np.arange(f.shape[0]), dtype=np.float64)
    refined = None
    if r > 1 and f.shape[0] > 1:
        n = r * (f.shape[0] - 1) + 1
        tr = np.linspace(0.0, t[-1], n)
        tr[::r] = t  # the original instants exactly
        xr = x0 + v * tr
        xr[::r] = st.x
        f_zf_r = sdfe_points(leg, xr, h, v)["F_zf"]
        fr = _refined_forces(interpolate, t, tr, f, st.F_zf, f_zf_r)
        tau_r, _, m_r, b_r, in_r, _ = _evaluate(leg, xr, h, v, fr)
        refined = Refinement(r, tr, xr, fr, tau_r, m_r, b_r, in_r)
    return Verification(
        touchdown_x=x0,
        x=st.x,
        t=t,
        torques_table=tab,
        torques_dynamics=st.torques,
        abs_error=diff,
        rel_error=diff / scale,
        margins=st.margins,
        binding=st.binding,
        inside=st.inside,
        effort=st.effort,
        refined=refined,
    )
