"""Stance-force MPC study: a Cheetah-style force box against strideplan's SDFE halfspaces.

A model predictive controller for one leg chooses the body-force samples ``F_0 .. F_{s-1}`` of a
stance (thesis 5.2.2-5.2.3: sample j at ``x_{k+j}`` of touchdown k, every ``dt = dx / v``) by a
quadratic programme solved with OSQP::

    minimise   sum_j |F_{j+1} - F_j|^2 + w sum_j |F_j - N_j|^2          (smoothness + tracking)
    subject to sum_j c_j F_j = J_body                                  (the two impulses)
               the constraints of the variant

``N`` is the nominal demand: the foot-force profile sized from the gait by the impulse balance
(eq. 1.1: each of the ``n`` legs supports ``m g T / n`` per stride; :func:`~.profiles.from_gait`)
plus a preload, on top of ``F_zf`` of each state (:meth:`~.profiles.StrideProfile.relative_to`).
``c_j`` are the trapezoid weights of the samples; ``J_body`` is the demanded foot-force impulse
(weight support, and the demanded fore-aft impulse) plus the impulse of ``F_zf``, the body force
that moving the leg alone costs (thesis 5.2.2).

Two variants, everything else equal (the same touchdown, cost, impulses, preload):

* ``"box"``, the constraints of a Cheetah-style stance MPC that knows the foot's friction but not
  the leg's actuators: the contact and friction-pyramid rows of the foot force ``F - F_zf``
  (rows ``contact``, ``friction_forward``, ``friction_backward`` of the halfspaces) and the
  constant box ``0 <= F_y <= F_max`` at the leg's rated load (:data:`RATED_FORCE_FRONT`);
* ``"sdfe"``: strideplan's eight halfspaces per sample (:meth:`~.planner.Planner.constraints`,
  stacked by :func:`~.constraints.osqp_layout`): the torque limits too.

The contact rows of both are tightened by the preload (``F_y - F_zf,y >= preload``): the
halfspaces admit zero vertical foot force, the envelope test and a replay need a real push.

Every solution is then checked by the leg's direct dynamics, not by the rows it was solved with:
``leg.envelope(x_{k+j}, h, v).torques(F_j)`` at each sample gives the actuator torques, compared
with the limits (:func:`check`). :func:`mpc_study` runs both variants over a speed grid and
replays chosen ``"sdfe"`` solutions in MuJoCo (:func:`~.mujoco_model.validate_in_mujoco`).
"""

from __future__ import annotations

import itertools
import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from ._extras import require_extra
from .constraints import osqp_layout
from .errors import StrideplanError, UnreachableStateError
from .forcemap import DEFAULT_HEIGHT
from .outputs import write_csv as write_rows
from .planner import Planner
from .plot.common import check_figure_path
from .plot.mpc import plot_mpc_study
from .profiles import MpcGait
from .tabulate import Table, load_table
from .verify import stride_torques

if TYPE_CHECKING:
    import scipy.sparse
    from matplotlib.figure import Figure

    from .leg import Leg
    from .mujoco_model import MujocoValidation

__all__ = [
    "DEFAULT_SPEEDS",
    "OVER_TOLERANCE",
    "RATED_FORCE_FRONT",
    "VARIANTS",
    "MpcCheck",
    "MpcProblem",
    "MpcSolution",
    "MpcStudy",
    "Variant",
    "best_touchdown",
    "check",
    "mpc_study",
    "plot_mpc_study",
    "replay",
    "setup_problem",
    "solve",
    "touchdowns",
    "write_csv",
]

#: Rated load of the front leg [N]: "rated to transmit peak compressive or extensive forces of up
#: to 1000 N" (thesis 3.3.1, Table 3.2 "Max. load"); the box variant's ``F_max``.
RATED_FORCE_FRONT = 1000.0
#: Speeds of the study [m/s]: 2 to 9 m/s in 0.5 m/s steps (the SDFE variant of the front leg's
#: default gait is feasible up to 8.5 m/s).
DEFAULT_SPEEDS = tuple(2.0 + 0.5 * i for i in range(15))
#: A sample is over a limit when ``|tau| / tau_max > 1 + OVER_TOLERANCE`` (the solver's rounding
#: on an active torque row is ~1e-9 relative).
OVER_TOLERANCE = 1e-6
#: A variant's name: ``"box"`` or ``"sdfe"`` (module docstring).
Variant = Literal["box", "sdfe"]
#: The two constraint sets (module docstring).
VARIANTS: tuple[Variant, ...] = ("box", "sdfe")
# Rows of the halfspaces kept by the box variant: contact and the two sides of the friction cone.
_FOOT_ROWS = (4, 5, 6)
_CONTACT_ROW = 4


@dataclass(frozen=True, eq=False)
class MpcProblem:
    """The data of one stance QP (both variants): the stride, the nominal, the impulses.

    Attributes:
        velocity, height: the stride primitive [m/s], [m].
        touchdown: index k into the table's x grid; touchdown_source: ``"planner"`` (the planner's
            choice for the nominal demand), ``"search"`` (the nominal is infeasible for the
            planner: the k of least ``"sdfe"`` cost), ``"search-box"`` (no k is feasible for
            ``"sdfe"``: the k of least ``"box"`` cost), or ``"given"``.
        x: (s,) shoulder positions of the samples [m]; dt: sample spacing [s].
        F_zf: (s, 2) body force with zero foot force at each sample (table) [N].
        nominal: (s, 2) the nominal body-force demand ``F_zf + foot profile + preload`` [N].
        weights: (s,) trapezoid weights ``c_j`` [s]; impulse: (2,) demanded body-force impulse
            ``J_body`` [N s]; foot_impulse: (2,) its foot-force part.
        halfspaces: ``(A, b)`` of the stride's SDFEs at k (contact rows tightened by the preload).
        limits: torque limits ``(ts_max, tk_max)`` [N m]; f_max: the box's ``F_max`` [N];
        tracking: the weight ``w`` of the tracking term; gait: the stride's :class:`MpcGait`.
    """

    velocity: float
    height: float
    touchdown: int
    touchdown_source: str
    x: NDArray[np.float64]
    dt: float
    F_zf: NDArray[np.float64]
    nominal: NDArray[np.float64]
    weights: NDArray[np.float64]
    impulse: NDArray[np.float64]
    foot_impulse: NDArray[np.float64]
    halfspaces: tuple[NDArray[np.float64], NDArray[np.float64]]
    limits: tuple[float, float]
    f_max: float
    tracking: float
    gait: MpcGait

    @property
    def n_samples(self) -> int:
        """Force samples ``s``."""
        return int(self.x.size)

    def __repr__(self) -> str:
        return (
            f"MpcProblem(v={self.velocity:g} m/s, h={self.height:g} m, k={self.touchdown} "
            f"({self.touchdown_source}), s={self.n_samples}, dt={self.dt * 1e3:.3f} ms, "
            f"J=({self.impulse[0]:.3f}, {self.impulse[1]:.3f}) N s)"
        )


@dataclass(frozen=True, eq=False)
class MpcSolution:
    """OSQP's answer for one variant.

    Attributes:
        variant: ``"box"`` or ``"sdfe"``; status: OSQP's status string; feasible: solved.
        forces: (s, 2) body forces [N], or None when not solved.
        objective: the optimal cost (``nan`` when not solved).
        solve_time: median over the repeats of OSQP's ``solve_time + polish_time`` [s];
        iterations: ADMM iterations of the last solve.
    """

    variant: Variant
    status: str
    feasible: bool
    forces: NDArray[np.float64] | None
    objective: float
    solve_time: float
    iterations: int

    def __repr__(self) -> str:
        return (
            f"MpcSolution({self.variant}, {self.status}, cost={self.objective:.4g}, "
            f"{self.solve_time * 1e6:.0f} us, {self.iterations} iterations)"
        )


@dataclass(frozen=True, eq=False)
class MpcCheck:
    """A solution checked by the direct dynamics (``leg.envelope(x_j, h, v).torques(F_j)``).

    Attributes:
        torques: (s, 2) actuator torques (shoulder, knee) [N m].
        ratio: (s, 2) ``|tau| / tau_max`` per joint; over: (s,) samples over a limit
            (:data:`OVER_TOLERANCE`).
        foot_ok: (s,) foot force pushes (``>= preload`` up to rounding) inside the friction cone.
        impulse_error: (2,) ``sum c_j F_j - J_body`` [N s].
    """

    torques: NDArray[np.float64]
    ratio: NDArray[np.float64]
    over: NDArray[np.bool_]
    foot_ok: NDArray[np.bool_]
    impulse_error: NDArray[np.float64]

    @property
    def peak_ratio(self) -> float:
        """Largest ``|tau| / tau_max`` over the samples and joints."""
        return float(self.ratio.max())

    @property
    def n_over(self) -> int:
        """Number of samples over a torque limit."""
        return int(self.over.sum())

    @property
    def share_over(self) -> float:
        """Share of the samples over a torque limit."""
        return float(self.over.mean())

    def __repr__(self) -> str:
        return (
            f"MpcCheck(peak tau/limit {self.peak_ratio:.3f}, {self.n_over}/{self.over.size} "
            f"samples over, impulse error {np.abs(self.impulse_error).max():.2e} N s)"
        )


def _trapezoid(s: int, dt: float) -> NDArray[np.float64]:
    c = np.full(s, dt)
    c[[0, -1]] = dt / 2.0
    return c


def _problem_at(
    table: Table,
    planner: Planner,
    gait: MpcGait,
    k: int,
    source: str,
    foot: NDArray[np.float64],
    foot_impulse: NDArray[np.float64],
    height: float,
    velocity: float,
    f_max: float,
    tracking: float,
) -> MpcProblem:
    s = foot.shape[0]
    A, b = planner.constraints(k, s, height=height, velocity=velocity)
    b = np.array(b)
    f_zf = np.array(table.f_zf(height, velocity)[k : k + s], dtype=np.float64)
    b[:, _CONTACT_ROW] -= gait.preload
    dt = table.dx / velocity
    c = _trapezoid(s, dt)
    return MpcProblem(
        velocity=float(velocity),
        height=float(height),
        touchdown=int(k),
        touchdown_source=source,
        x=np.asarray(planner.x[k : k + s], dtype=np.float64),
        dt=float(dt),
        F_zf=f_zf,
        nominal=f_zf + foot,
        weights=c,
        impulse=foot_impulse + c @ f_zf,
        foot_impulse=foot_impulse,
        halfspaces=(np.asarray(A), b),
        limits=planner.limits,
        f_max=float(f_max),
        tracking=float(tracking),
        gait=gait,
    )


def setup_problem(
    table: Table,
    velocity: float,
    *,
    planner: Planner | None = None,
    height: float = DEFAULT_HEIGHT,
    gait: MpcGait | None = None,
    touchdown: int | None = None,
    f_max: float = RATED_FORCE_FRONT,
    tracking: float = 0.1,
) -> MpcProblem:
    """The stance QP at ``velocity``: nominal demand, impulses, touchdown, halfspaces.

    The touchdown is ``touchdown`` when given, else the planner's choice for the nominal demand
    (thesis 5.2.3: the feasible touchdown of largest effort, least torque); when the planner finds
    the nominal infeasible, every touchdown is tried and the one of least ``"sdfe"`` cost is taken
    (or, when ``"sdfe"`` is infeasible at every touchdown, the one of least ``"box"`` cost).

    Raises:
        StrideplanError: the gait does not fit (duty factor, more samples than the table holds).
        HeightOutOfRangeError, VelocityOutOfRangeError, TouchdownOutOfRangeError: see
            :mod:`strideplan.errors`.
        MissingExtraError: osqp or scipy is not installed (the ``mpc`` extra): the touchdown
            search solves QPs.
    """
    require_extra("mpc", "osqp", "scipy", needed_by="setup_problem")
    g = gait if gait is not None else MpcGait()
    v = float(velocity)
    h = float(height)
    table.check_velocity(v)
    table.row_blend(h)
    pl = planner if planner is not None else Planner(table)
    prof = g.profile(table.dx, v)
    foot = np.array(prof.forces)
    foot[:, 1] += g.preload
    foot_impulse = np.array([g.fore_aft_impulse, g.weight_impulse()])
    s = foot.shape[0]
    p = int(table.n_positions)
    if s > p:
        msg = f"the stance has {s} samples but the table only {p} positions"
        raise StrideplanError(msg)
    args = (foot, foot_impulse, h, v, f_max, tracking)
    if touchdown is not None:
        return _problem_at(table, pl, g, int(touchdown), "given", *args)
    _, valid = table.cells(h)
    ok = np.flatnonzero(valid)
    candidates = touchdowns(table, h, s)
    mid = int(ok[0] + (ok.size - s) // 2)
    demand = foot + table.f_zf(h, v)[mid : mid + s]
    plan = pl.plan(demand, height=h, velocity=v, capability=False)
    if plan.feasible and plan.touchdown is not None:
        return _problem_at(table, pl, g, int(plan.touchdown), "planner", *args)
    for variant, source in (("sdfe", "search"), ("box", "search-box")):
        best: tuple[float, MpcProblem] | None = None
        for k in candidates:
            prob = _problem_at(table, pl, g, k, source, *args)
            sol = solve(prob, variant, repeats=1)  # type: ignore[arg-type]
            if sol.feasible and (best is None or sol.objective < best[0]):
                best = (sol.objective, prob)
        if best is not None:
            return best[1]
    return _problem_at(table, pl, g, candidates[len(candidates) // 2], "search-box", *args)


def touchdowns(table: Table, height: float, n_samples: int) -> list[int]:
    """The touchdowns k whose ``n_samples`` samples are all reachable table cells at ``height``.

    Raises:
        UnreachableStateError: there is none.
    """
    _, valid = table.cells(height)
    s = int(n_samples)
    ks = [k for k in range(int(table.n_positions) - s + 1) if bool(np.all(valid[k : k + s]))]
    if not ks:
        msg = f"no touchdown keeps all {s} samples reachable at h = {height} m"
        raise UnreachableStateError(msg)
    return ks


def best_touchdown(
    leg: Leg, table: Table, prob: MpcProblem, variant: Variant = "box", *, planner: Planner
) -> tuple[float, int | None]:
    """Least peak ``|tau| / tau_max`` (direct dynamics) of ``variant`` over every touchdown, and
    the touchdown attaining it (``(inf, None)`` if no touchdown is feasible): whether any foot
    placement would have kept the variant's solution inside the torque limits."""
    require_extra("mpc", "osqp", "scipy", needed_by="best_touchdown")
    best: tuple[float, int | None] = (math.inf, None)
    for k in touchdowns(table, prob.height, prob.n_samples):
        other = setup_problem(
            table,
            prob.velocity,
            planner=planner,
            height=prob.height,
            gait=prob.gait,
            touchdown=k,
            f_max=prob.f_max,
            tracking=prob.tracking,
        )
        sol = solve(other, variant, repeats=1)
        if sol.forces is not None:
            ratio = check(leg, other, sol.forces).peak_ratio
            if ratio < best[0]:
                best = (ratio, k)
    return best


def _cost(prob: MpcProblem) -> tuple[scipy.sparse.csc_matrix, NDArray[np.float64]]:
    """``P``, ``q`` of ``sum |F_{j+1} - F_j|^2 + w |F - N|^2`` over ``z`` (forces in kN)."""
    import scipy.sparse as sps

    s = prob.n_samples
    d = sps.diags([-np.ones(s - 1), np.ones(s - 1)], [0, 1], shape=(s - 1, s))
    smooth = sps.kron(d.T @ d, sps.eye(2))
    P = 2.0 * (smooth + prob.tracking * sps.eye(2 * s))
    q = -2.0 * prob.tracking * (prob.nominal / 1e3).reshape(-1)
    return sps.csc_matrix(sps.triu(P)), q


def _constraints(
    prob: MpcProblem, variant: Variant
) -> tuple[scipy.sparse.csc_matrix, NDArray[np.float64], NDArray[np.float64]]:
    """``A``, ``l``, ``u`` of a variant (forces in kN), the two impulse rows last."""
    import scipy.sparse as sps

    s = prob.n_samples
    A, b = prob.halfspaces
    if variant == "sdfe":
        lay = osqp_layout(A, b)
        rows, lo, hi = lay.A, lay.l, lay.u
    elif variant == "box":
        lay = osqp_layout(A[:, _FOOT_ROWS, :], b[:, _FOOT_ROWS], rows=_FOOT_ROWS)
        box = sps.kron(sps.eye(s), sps.csr_matrix(np.array([[0.0, 1.0]])))
        rows = sps.vstack([lay.A, box])
        lo = np.concatenate([lay.l, np.zeros(s)])
        hi = np.concatenate([lay.u, np.full(s, prob.f_max)])
    else:
        msg = f"variant must be one of {VARIANTS}, got {variant!r}"
        raise StrideplanError(msg)
    impulse = sps.kron(sps.csr_matrix(prob.weights[None, :]), sps.eye(2))
    # Scale: z in kN, the rows' right-hand sides in their own units / 1e3 (A is linear in F).
    a_all = sps.csc_matrix(sps.vstack([rows, impulse]))
    l_all = np.concatenate([lo / 1e3, prob.impulse / 1e3])
    u_all = np.concatenate([hi / 1e3, prob.impulse / 1e3])
    return a_all, l_all, u_all


def solve(prob: MpcProblem, variant: Variant, *, repeats: int = 5) -> MpcSolution:
    """Solve the stance QP of ``variant`` with OSQP (cold start each repeat, polished).

    ``solve_time`` is the median over ``repeats`` solves of OSQP's ``solve_time + polish_time``.
    """
    require_extra("mpc", "osqp", "scipy", needed_by="the MPC solve")
    import osqp

    P, q = _cost(prob)
    A, lo, hi = _constraints(prob, variant)
    times: list[float] = []
    res: Any = None
    for _ in range(max(1, int(repeats))):
        solver = osqp.OSQP()
        solver.setup(
            P,
            q,
            A,
            lo,
            hi,
            verbose=False,
            polishing=True,
            warm_starting=False,
            eps_abs=1e-8,
            eps_rel=1e-8,
            max_iter=20000,
        )
        res = solver.solve(raise_error=False)
        if res.info.status_val == osqp.SolverStatus.OSQP_SIGINT:
            # OSQP takes SIGINT over while it solves and returns "interrupted": a Ctrl-C.
            raise KeyboardInterrupt
        times.append(float(res.info.solve_time) + float(res.info.polish_time))
    status = str(res.info.status)
    ok = status == "solved" and res.x is not None and np.all(np.isfinite(res.x))
    return MpcSolution(
        variant=variant,
        status=status,
        feasible=bool(ok),
        forces=np.asarray(res.x, dtype=np.float64).reshape(-1, 2) * 1e3 if ok else None,
        objective=float(res.info.obj_val) if ok else math.nan,
        solve_time=statistics.median(times),
        iterations=int(res.info.iter),
    )


def check(leg: Leg, prob: MpcProblem, forces: NDArray[np.float64]) -> MpcCheck:
    """Check forces by the direct dynamics: ``leg.envelope(x_{k+j}, h, v).torques(F_j)``.

    The limits are the leg's (``leg.torque_limits``), the friction its ``leg.friction``; the rows
    the solution was computed from are not used.
    """
    f = np.asarray(forces, dtype=np.float64)
    ts, tk = leg.torque_limits
    mu = leg.friction
    tau = np.empty_like(f)
    foot_ok = np.empty(f.shape[0], dtype=bool)
    for j, (xj, fj) in enumerate(zip(prob.x, f, strict=True)):
        env = leg.envelope(float(xj), prob.height, prob.velocity)
        tau[j] = env.torques(fj)
        d = fj - env.F_zf
        foot_ok[j] = bool(d[1] > 0.0 and abs(d[0]) <= mu * d[1] * (1.0 + 1e-9) + 1e-9)
    ratio = np.abs(tau) / np.array([ts, tk])
    return MpcCheck(
        torques=tau,
        ratio=ratio,
        over=np.asarray(ratio.max(axis=1) > 1.0 + OVER_TOLERANCE),
        foot_ok=foot_ok,
        impulse_error=prob.weights @ f - prob.impulse,
    )


@dataclass
class MpcStudy:
    """Result of :func:`mpc_study`.

    Attributes:
        rows: one dict of metrics per (speed, variant) (the CSV and the table).
        problems: the QP of each speed; solutions, checks: per speed, by variant (an
            infeasible variant has no check).
        sdfe_limit: highest speed of the grid up to which ``"sdfe"`` is feasible at every speed
            (None if not at the first); first_infeasible: the first grid speed where it is not.
        box_first_over: lowest grid speed where the box solution is over a limit, or None.
        replays: MuJoCo replays of ``"sdfe"`` solutions by speed.
        figure: the figure (:func:`strideplan.plot.mpc.plot_mpc_study`), when made.
    """

    rows: list[dict[str, Any]]
    problems: list[MpcProblem]
    solutions: list[dict[Variant, MpcSolution]]
    checks: list[dict[Variant, MpcCheck]]
    sdfe_limit: float | None
    first_infeasible: float | None
    box_first_over: float | None
    replays: dict[float, MujocoValidation] = field(default_factory=dict)
    figure: Figure | None = None
    csv_path: Path | None = None
    figure_path: Path | None = None

    def __repr__(self) -> str:
        speeds = [p.velocity for p in self.problems]
        span = f"{speeds[0]:g}..{speeds[-1]:g} m/s" if speeds else "no speeds"
        return (
            f"MpcStudy({len(speeds)} speeds {span}, sdfe feasible up to {self.sdfe_limit} m/s, "
            f"box first over a limit at {self.box_first_over} m/s, "
            f"{len(self.replays)} MuJoCo replays)"
        )

    def row(self, velocity: float, variant: Variant) -> dict[str, Any]:
        """The row of ``variant`` at ``velocity``."""
        for r in self.rows:
            if math.isclose(r["velocity"], velocity) and r["variant"] == variant:
                return r
        msg = f"no row for {variant} at {velocity} m/s"
        raise KeyError(msg)

    def table(self) -> str:
        """The rows as a text table."""
        head = (
            f"{'v [m/s]':>7} {'variant':>7} {'k':>3} {'status':>18} {'peak/lim':>8} "
            f"{'over':>7} {'J err [N s]':>11} {'solve [us]':>10} {'MuJoCo %':>8} "
            f"{'best k peak/lim':>15}"
        )
        out = [head]
        for r in self.rows:
            feas = r["feasible"]
            mj = r["mujoco_error_pct"]
            out.append(
                f"{r['velocity']:>7.2f} {r['variant']:>7} {r['touchdown']:>3} "
                f"{r['status']:>18} "
                + (
                    f"{r['peak_torque_ratio']:>8.3f} {r['samples_over']:>3}/{r['samples']:<3} "
                    f"{r['impulse_error']:>11.1e} "
                    if feas
                    else f"{'-':>8} {'-':>7} {'-':>11} "
                )
                + f"{r['solve_time_us']:>10.0f} "
                + (f"{mj:>8.4f}" if math.isfinite(mj) else f"{'-':>8}")
                + (
                    f" {r['best_touchdown_peak_ratio']:>9.3f} (k={r['best_touchdown']})"
                    if math.isfinite(r["best_touchdown_peak_ratio"])
                    else ""
                )
            )
        lim = "none" if self.sdfe_limit is None else f"{self.sdfe_limit:g} m/s"
        nxt = (
            ""
            if self.first_infeasible is None
            else f" (infeasible at {self.first_infeasible:g} m/s)"
        )
        box = (
            "never on this grid"
            if self.box_first_over is None
            else f"from {self.box_first_over:g} m/s"
        )
        out.append(f"sdfe feasible up to {lim}{nxt}; box over a torque limit {box}")
        return "\n".join(out)


def _row(
    prob: MpcProblem, sol: MpcSolution, chk: MpcCheck | None, replay: MujocoValidation | None
) -> dict[str, Any]:
    row: dict[str, Any] = {
        "velocity": prob.velocity,
        "variant": sol.variant,
        "height": prob.height,
        "touchdown": prob.touchdown,
        "touchdown_source": prob.touchdown_source,
        "samples": prob.n_samples,
        "dt": prob.dt,
        "status": sol.status,
        "feasible": sol.feasible,
        "peak_torque_ratio": math.nan,
        "peak_shoulder_ratio": math.nan,
        "peak_knee_ratio": math.nan,
        "samples_over": 0,
        "share_over": math.nan,
        "impulse_error": math.nan,
        "foot_ok": False,
        "peak_Fy": math.nan,
        "solve_time_us": sol.solve_time * 1e6,
        "iterations": sol.iterations,
        "mujoco_error_pct": math.nan,
        "mujoco_in_cone": False,
    }
    if chk is not None and sol.forces is not None:
        row |= {
            "peak_torque_ratio": chk.peak_ratio,
            "peak_shoulder_ratio": float(chk.ratio[:, 0].max()),
            "peak_knee_ratio": float(chk.ratio[:, 1].max()),
            "samples_over": chk.n_over,
            "share_over": chk.share_over,
            "impulse_error": float(np.abs(chk.impulse_error).max()),
            "foot_ok": bool(chk.foot_ok.all()),
            "peak_Fy": float(sol.forces[:, 1].max()),
        }
    if replay is not None:
        row |= {
            "mujoco_error_pct": replay.max_error_pct,
            "mujoco_in_cone": bool(replay.in_cone.all()),
        }
    return row


def replay(leg: Leg, prob: MpcProblem, forces: NDArray[np.float64]) -> MujocoValidation:
    """Replay ``forces`` in MuJoCo: the direct-dynamics torques applied to the leg, body and foot
    forces measured (:func:`strideplan.mujoco_model.validate_in_mujoco`)."""
    require_extra("validate", "mujoco", needed_by="the MuJoCo replay")
    from .mujoco_model import validate_in_mujoco

    dx = prob.dt * prob.velocity
    st = stride_torques(leg, forces, prob.height, prob.velocity, float(prob.x[0]), dx)
    return validate_in_mujoco(leg, st, forces, prob.height, prob.velocity)


def mpc_study(
    leg: Leg,
    table: Table | str | Path,
    speeds: Sequence[float] = DEFAULT_SPEEDS,
    *,
    height: float = DEFAULT_HEIGHT,
    gait: MpcGait | None = None,
    f_max: float = RATED_FORCE_FRONT,
    tracking: float = 0.1,
    repeats: int = 5,
    replay_speeds: Sequence[float] | None = None,
    box_touchdowns: bool = True,
    stop_after_infeasible: bool = False,
    figure_path: str | Path | None = None,
    csv_path: str | Path | None = None,
    plot: bool = False,
) -> MpcStudy:
    """Both MPC variants at each speed, checked by the direct dynamics (module docstring).

    Args:
        leg: the leg (direct dynamics and its limits); table: its :class:`~.tabulate.Table`
            (or a path to one), for the planner and the halfspaces.
        speeds: the speed grid [m/s], ascending.
        height: shoulder height [m]; gait: the stride (:class:`MpcGait`); f_max: the box's
            ``F_max`` [N]; tracking: the tracking weight ``w``.
        repeats: OSQP solves per QP for the median solve time.
        replay_speeds: speeds whose ``"sdfe"`` solution is replayed in MuJoCo (None: the lowest,
            a middle one and the highest feasible speed).
        box_touchdowns: also solve ``"box"`` at every touchdown (:func:`best_touchdown`): its
            least peak torque/limit over all foot placements (rows ``best_touchdown*``).
        stop_after_infeasible: stop at the first speed where ``"sdfe"`` is infeasible.
        figure_path, csv_path: write the figure / CSV there; plot: make the figure anyway.

    Raises:
        MissingExtraError: before the work, an extra it needs is not installed: ``mpc``
            (osqp, scipy), ``validate`` (mujoco, unless ``replay_speeds`` is empty), ``plot``
            (matplotlib, for a figure).
    """
    require_extra("mpc", "osqp", "scipy", needed_by="mpc_study")
    if replay_speeds is None or len(replay_speeds) > 0:
        require_extra(
            "validate",
            "mujoco",
            needed_by="the MuJoCo replays of mpc_study (replay_speeds=() skips them)",
        )
    if plot or figure_path is not None:
        require_extra("plot", "matplotlib", needed_by="the figure of mpc_study")
    if figure_path is not None:
        check_figure_path(figure_path)  # before the work
    tab = table if isinstance(table, Table) else load_table(table)
    planner = Planner(tab)
    vs = [float(v) for v in speeds]
    if not vs or any(b <= a for a, b in itertools.pairwise(vs)):
        msg = f"speeds must be a non-empty ascending list, got {vs}"
        raise StrideplanError(msg)
    problems: list[MpcProblem] = []
    solutions: list[dict[Variant, MpcSolution]] = []
    checks: list[dict[Variant, MpcCheck]] = []
    sdfe_limit: float | None = None
    first_infeasible: float | None = None
    box_first_over: float | None = None
    best: list[tuple[float, int | None]] = []
    for v in vs:
        prob = setup_problem(
            tab, v, planner=planner, height=height, gait=gait, f_max=f_max, tracking=tracking
        )
        sols = {name: solve(prob, name, repeats=repeats) for name in VARIANTS}
        chks = {
            name: check(leg, prob, sol.forces)
            for name, sol in sols.items()
            if sol.forces is not None
        }
        if box_touchdowns:
            best.append(best_touchdown(leg, tab, prob, "box", planner=planner))
        problems.append(prob)
        solutions.append(sols)
        checks.append(chks)
        if sols["sdfe"].feasible and first_infeasible is None:
            sdfe_limit = v
        elif first_infeasible is None:
            first_infeasible = v
        if box_first_over is None and "box" in chks and chks["box"].n_over > 0:
            box_first_over = v
        if stop_after_infeasible and first_infeasible is not None:
            break
    feasible = [p.velocity for p, s in zip(problems, solutions, strict=True) if s["sdfe"].feasible]
    if replay_speeds is None:
        picks = (
            sorted({feasible[0], feasible[len(feasible) // 2], feasible[-1]}) if feasible else []
        )
    else:
        picks = [float(v) for v in replay_speeds]
    replays: dict[float, MujocoValidation] = {}
    for v in picks:
        i = next((i for i, p in enumerate(problems) if math.isclose(p.velocity, v)), None)
        sol = solutions[i]["sdfe"] if i is not None else None
        if i is None or sol is None or sol.forces is None:
            msg = f"no feasible sdfe solution at {v} m/s to replay"
            raise StrideplanError(msg)
        replays[problems[i].velocity] = replay(leg, problems[i], sol.forces)
    rows = [
        _row(p, sols[name], chks.get(name), replays.get(p.velocity) if name == "sdfe" else None)
        | (
            {"best_touchdown_peak_ratio": best[i][0], "best_touchdown": best[i][1]}
            if name == "box" and box_touchdowns
            else {"best_touchdown_peak_ratio": math.nan, "best_touchdown": None}
        )
        for i, (p, sols, chks) in enumerate(zip(problems, solutions, checks, strict=True))
        for name in VARIANTS
    ]
    study = MpcStudy(
        rows, problems, solutions, checks, sdfe_limit, first_infeasible, box_first_over, replays
    )
    if plot or figure_path is not None:
        study.figure = plot_mpc_study(study, figure_path)
        study.figure_path = None if figure_path is None else Path(figure_path)
    if csv_path is not None:
        study.csv_path = write_csv(study, csv_path)
    return study


def write_csv(study: MpcStudy, path: str | Path) -> Path:
    """Write the study's rows (one per speed and variant) as CSV."""
    return write_rows(study.rows, path)
