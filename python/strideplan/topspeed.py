"""Top-speed estimates of a leg: the force-map criterion of 5.1 and one from the planner.

* **Force map** (thesis 5.1, :func:`strideplan.forcemap.max_speed`): the speed at which the
  propulsive area (``F_bx > 0``) of the union of every workspace state's SDFE vanishes. Each state
  is judged alone and any forward force counts, however little it supports the body; the body
  force with zero foot force, ``F_zf``, is the leg's own inertial reaction on the stance primitive
  and is affine in ``v^2``, so a state where it points forward keeps the propulsive area alive at
  any speed. The answer therefore depends on which forces count (``support``: ``F_by >= 0`` only)
  and, for a leg whose ``F_zf`` barely grows with speed (the rear leg), it says nothing about
  running (docs/top-speed.md).
* **Planner** (:func:`planner_top_speed`): the highest speed at which the planner finds a
  feasible touchdown for the stance a gait demands: the foot-force profile that supports the
  body's weight at the gait's duty factor (eq. 1.1/1.2, :meth:`strideplan.profiles.MpcGait.profile`: a
  stance of fixed length ``L`` lasts ``L / v``, so ``beta = f L / v`` and the mean vertical force
  ``m g / (legs beta)`` grows with speed), on top of ``F_zf`` of each state of that touchdown. Every
  constraint of the table and planner applies (torque limits, contact, friction, and whatever else
  the caller's planner enforces, e.g. supply limits): the estimate is only as limited as the
  planner it is given.

:func:`free_gait_top_speed` frees the gait: the planner criterion's top speed over a grid of stride
frequencies and stance lengths, the swing time each leaves within a documented minimum
(:func:`default_swing_time_min`) and the stance within the leg's reach.

:func:`top_speed_study` tabulates both criteria for several legs and planner variants
(``strideplan study top-speed``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import StrideplanError, UnreachableStateError, as_positive
from .forcemap import DEFAULT_HEIGHT, max_speed
from .leg import Leg
from .mpc import touchdowns
from .outputs import write_csv as write_rows
from .planner import Planner
from .profiles import MpcGait
from .stance import reachable_x, stride_states
from .summary import summary_repr
from .supply import Supply
from .tabulate import Table, tabulate
from .thermal import KNEE_GEAR_RATIO

__all__ = [
    "DEFAULT_DX",
    "DEFAULT_FREQUENCIES",
    "SWING_TIME_MIN",
    "TABLE_V_MAX",
    "FreeGaitTopSpeed",
    "PlannerFactory",
    "PlannerTopSpeed",
    "TopSpeedStudy",
    "default_forcemap_criteria",
    "default_swing_time_min",
    "feasible_touchdowns",
    "free_gait_top_speed",
    "peak_torque_planner",
    "planner_top_speed",
    "scaled_drive_inertia",
    "supply_planner",
    "table_grid",
    "top_speed_study",
]

#: Highest speed of the tables :func:`peak_torque_planner` builds [m/s].
TABLE_V_MAX = 40.0
#: Position spacing of those tables [m].
DEFAULT_DX = 0.01

#: Rotor inertia of the HT05001 [kg m^2] (thesis Table 3.3).
ROTOR_INERTIA = 2.2e-4
#: The thesis's drive inertia of its geared (5.8:1) knee [kg m^2] (Table 4.1); the presets use it
#: at every geared joint.
SEED_GEARED_INERTIA = 9.9e-4

#: Builds the table and planner of one variant for a leg (e.g. a supply-limited one).
PlannerFactory = Callable[[Leg], tuple[Table, Planner]]


def table_grid(
    leg: Leg, *, height: float = DEFAULT_HEIGHT, dx: float = DEFAULT_DX
) -> NDArray[np.float64]:
    """Positions every ``dx`` across 98 % of :func:`~strideplan.stance.reachable_x` at
    ``height``, centred (the cells at the very edge of the reach are near the straight-leg
    singularity): the x grid of the tables this module builds."""
    lo, hi = reachable_x(leg, height)
    n = max(2, math.floor(0.98 * (hi - lo) / dx) + 1)
    mid = 0.5 * (lo + hi)
    return np.asarray(mid + dx * (np.arange(n) - (n - 1) / 2.0), dtype=np.float64)


def peak_torque_planner(
    leg: Leg, *, height: float = DEFAULT_HEIGHT, v_max: float = TABLE_V_MAX, dx: float = DEFAULT_DX
) -> tuple[Table, Planner]:
    """A one-row table of ``leg`` at ``height`` over its reach and the planner on it.

    The leg's peak torque limits, speeds ``0..v_max``, the positions of :func:`table_grid`.
    """
    x = table_grid(leg, height=height, dx=dx)
    table = tabulate(leg, heights=[height], velocities=[0.0, v_max], x=x)
    return table, Planner(table, max_samples=table.n_positions)


def supply_planner(
    leg: Leg,
    *,
    bus_voltage: float = 48.0,
    height: float = DEFAULT_HEIGHT,
    v_max: float = TABLE_V_MAX,
    dx: float = DEFAULT_DX,
    winding_temperature: float | None = None,
) -> tuple[Table, Planner]:
    """As :func:`peak_torque_planner`, with the supply limit of the thesis's HT05001 drives at
    ``bus_voltage`` [V] (:meth:`strideplan.supply.Supply.thesis`, docs/supply.md) on top of the
    peak torques: a version-2 table (joint rates per unit speed) and a planner with that supply.
    ``winding_temperature`` [deg C]: both windings' (their resistance at it); None: the
    0.791 ohm as measured (23.6 C).

    The drives are the front or rear leg's by the name the leg starts with (a variant such as
    :func:`scaled_drive_inertia` keeps its base leg's motors).
    """
    supply = Supply.thesis(
        leg.name.split(",")[0].strip(), bus_voltage, winding_temperature=winding_temperature
    )
    x = table_grid(leg, height=height, dx=dx)
    table = tabulate(leg, heights=[height], velocities=[0.0, v_max], x=x, format_version=2)
    return table, Planner(table, max_samples=table.n_positions, supply=supply)


def scaled_drive_inertia(
    leg: Leg, *, rotor_inertia: float = ROTOR_INERTIA, ratio: float = KNEE_GEAR_RATIO
) -> Leg:
    """``leg`` with the N^2-scaled rotor inertia at its geared joints (docs/top-speed.md).

    A rotor driven through an ``N:1`` gearbox adds ``N^2 J_rotor`` at the joint (thesis 3.3.1:
    "rotor inertia, when driven from the output through a gearbox scales with N^2"):
    ``5.8^2 * 2.2e-4 = 7.4e-3 kg m^2``, 7.5 times the 9.9e-4 kg m^2 of the thesis's Table 4.1 that
    the presets use. The joints whose drive inertia is that seed value (the front knee; both
    joints of the rear leg) get the scaled value; the others (the front shoulder's 4.7e-3, a direct
    drive carrying the knee motor) keep theirs.
    """
    scaled = ratio * ratio * rotor_inertia
    inertia = tuple(
        scaled if math.isclose(j, SEED_GEARED_INERTIA, rel_tol=1e-9) else j
        for j in leg.drive_inertia
    )
    return leg.replace(drive_inertia=inertia, name=f"{leg.name}, N^2 rotor inertia")


def _demand(table: Table, gait: MpcGait, velocity: float) -> NDArray[np.float64]:
    """The gait's foot-force samples (s, 2) at ``velocity``, preload included."""
    prof = gait.profile(table.dx, velocity)
    foot = np.array(prof.forces, dtype=np.float64)
    foot[:, 1] += gait.preload
    return foot


def feasible_touchdowns(
    table: Table,
    planner: Planner,
    velocity: float,
    *,
    height: float = DEFAULT_HEIGHT,
    gait: MpcGait | None = None,
) -> list[int]:
    """The touchdowns ``k`` from which the planner can deliver the gait's stance at ``velocity``.

    For each ``k`` whose samples are all reachable cells, the demand is
    ``F_zf(x_{k+j}) + foot_j`` (the foot-force profile of the gait on top of the body force that
    only moves the leg, at the states of that touchdown); ``k`` is feasible when the planner's
    capability matrix for that demand holds its whole diagonal ``k`` (thesis 5.2.3).
    """
    g = MpcGait() if gait is None else gait
    v = float(velocity)
    table.check_velocity(v)
    foot = _demand(table, g, v)
    s = foot.shape[0]
    if s > planner.max_samples:
        msg = f"the stance has {s} samples but the planner holds {planner.max_samples}"
        raise StrideplanError(msg)
    f_zf = table.f_zf(height, v)
    ok: list[int] = []
    for k in touchdowns(table, height, s):
        plan = planner.plan(f_zf[k : k + s] + foot, height=height, velocity=v, capability=True)
        cap = plan.capability
        if cap is not None and bool(cap[k : k + s].diagonal().all()):  # entries (k + j, j)
            ok.append(k)
    return ok


@dataclass(frozen=True, repr=False)
class PlannerTopSpeed:
    """The planner's top-speed estimate for one leg, table and gait.

    Attributes:
        speed: the highest feasible speed [m/s] (0 if none; ``v_max`` of the table when still
            feasible there: see ``limited_by_table``).
        limited_by_table: the stance was still feasible at the table's top speed.
        touchdowns: the feasible touchdowns at ``speed``.
        next_infeasible: a speed above ``speed`` (by at most ``tol``, or the next grid speed) at
            which no touchdown is feasible (``nan`` when ``limited_by_table``).
        speeds, n_feasible: the scanned grid [m/s] and the number of feasible touchdowns at each.
        height: shoulder height [m]; gait: the stride.
    """

    speed: float
    limited_by_table: bool
    touchdowns: list[int]
    next_infeasible: float
    speeds: NDArray[np.float64]
    n_feasible: NDArray[np.int64]
    height: float
    gait: MpcGait

    def __repr__(self) -> str:
        return summary_repr(self)


def planner_top_speed(
    table: Table,
    planner: Planner | None = None,
    *,
    height: float = DEFAULT_HEIGHT,
    gait: MpcGait | None = None,
    step: float = 0.25,
    tol: float = 0.01,
) -> PlannerTopSpeed:
    """The highest speed at which ``planner`` can deliver the gait's stance (module docstring).

    The multiples of ``step`` above the gait's lowest speed (``f L``: duty factor 1) up to the
    table's ``v_max`` are scanned
    (:func:`feasible_touchdowns`); the highest feasible one is refined by bisection towards the
    next grid speed to ``tol``. Feasibility need not be monotone in speed; the scan reports the
    highest feasible speed of its grid (``n_feasible`` shows the whole picture).

    Args:
        table: the leg's table (its ``F_zf``, grid and reachable cells).
        planner: the planner to ask (default ``Planner(table)``); pass one with other limits
            (thermal budgets, supply limits) to get their top speed.
        height: shoulder height [m]; gait: the stride (default :class:`~strideplan.profiles.MpcGait`).
        step, tol: scan step and bisection tolerance [m/s].
    """
    step = as_positive(step, "step [m/s]")
    tol = as_positive(tol, "tol [m/s]")
    g = MpcGait() if gait is None else gait
    pl = planner if planner is not None else Planner(table, max_samples=table.n_positions)
    # The gait exists above v = f L (duty factor beta = f L / v < 1).
    v_gait = g.stride_frequency * g.stance_length
    v_lo = step * (math.floor(max(float(table.v_min), v_gait) / step + 1e-9) + 1)
    n = math.floor((float(table.v_max) - v_lo) / step + 1e-9) + 1
    speeds = v_lo + step * np.arange(n)
    counts = np.array(
        [len(feasible_touchdowns(table, pl, float(v), height=height, gait=g)) for v in speeds],
        dtype=np.int64,
    )
    hits = np.flatnonzero(counts > 0)
    if hits.size == 0:
        return PlannerTopSpeed(0.0, False, [], float(speeds[0]), speeds, counts, float(height), g)
    i = int(hits[-1])
    lo = float(speeds[i])
    if i == n - 1:
        ks = feasible_touchdowns(table, pl, lo, height=height, gait=g)
        return PlannerTopSpeed(lo, True, ks, math.nan, speeds, counts, float(height), g)
    hi = float(speeds[i + 1])
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if feasible_touchdowns(table, pl, mid, height=height, gait=g):
            lo = mid
        else:
            hi = mid
    ks = feasible_touchdowns(table, pl, lo, height=height, gait=g)
    return PlannerTopSpeed(lo, False, ks, hi, speeds, counts, float(height), g)


@dataclass(frozen=True, repr=False)
class TopSpeedStudy:
    """Both top-speed criteria for several legs (:func:`top_speed_study`).

    Attributes:
        rows: one dict per leg: ``leg``; ``forcemap_<criterion>`` for each force-map criterion
            (default: ``support``, ``all``, ``stride``, :func:`default_forcemap_criteria`) and
            ``planner_<variant>`` for each planner variant [m/s] (``inf``: propulsion persists
            past the search range; a planner speed equal to its table's ``v_max`` is a lower
            bound, flagged ``planner_<variant>_at_table_max``).
        height: shoulder height [m]; gait: the stride; variants, forcemap_variants: the names
            of the planner variants and force-map criteria, in column order.
    """

    rows: list[dict[str, Any]]
    height: float
    gait: MpcGait
    variants: list[str] = field(default_factory=list)
    forcemap_variants: list[str] = field(default_factory=list)

    def __repr__(self) -> str:
        return summary_repr(self)

    def table(self) -> str:
        """The rows as a Markdown table."""
        cols = [f"forcemap_{v}" for v in self.forcemap_variants]
        cols += [f"planner_{v}" for v in self.variants]
        head = "| leg | " + " | ".join(cols) + " |"
        lines = [head, "|---" * (len(cols) + 1) + "|"]
        for r in self.rows:
            cells = []
            for c in cols:
                val = float(r[c])
                txt = "inf" if math.isinf(val) else f"{val:.2f}"
                if r.get(f"{c}_at_table_max"):
                    txt = f">= {txt}"
                cells.append(txt)
            lines.append(f"| {r['leg']} | " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def write_csv(self, path: str | Path) -> Path:
        """Write the rows as CSV (atomically); returns the path."""
        return write_rows(self.rows, path)


def default_forcemap_criteria(
    height: float = DEFAULT_HEIGHT, n_configs: int = 400
) -> dict[str, Callable[[Leg], float]]:
    """The force-map criterion three ways: over the workspace counting only ``F_by >= 0``
    (``support``), counting every force (``all``), over one stride at ``height`` (``stride``)."""
    return {
        "support": lambda leg: max_speed(leg, n_configs=n_configs, support=True),
        "all": lambda leg: max_speed(leg, n_configs=n_configs, support=False),
        "stride": lambda leg: max_speed(leg, shoulder=stride_states(leg, height, 50)),
    }


def top_speed_study(
    legs: Sequence[Leg],
    *,
    variants: Mapping[str, PlannerFactory] | None = None,
    forcemap: Mapping[str, Callable[[Leg], float]] | None = None,
    height: float = DEFAULT_HEIGHT,
    gait: MpcGait | None = None,
    step: float = 0.25,
    n_configs: int = 400,
) -> TopSpeedStudy:
    """Both top-speed criteria for each leg (module docstring), as one table.

    Args:
        legs: the legs.
        variants: planner variants by name: each builds the table and planner for a leg
            (default ``{"peak": peak_torque_planner}``; add e.g. a supply-limited one).
        forcemap: force-map criteria by name, each ``leg -> speed`` (default
            :func:`default_forcemap_criteria`; add e.g. one with other limits).
        height: shoulder height of the stride [m]; gait: the stride (default ``MpcGait()``).
        step: scan step of :func:`planner_top_speed` [m/s]; n_configs: workspace states of the
            force-map criterion.
    """
    g = MpcGait() if gait is None else gait
    facts: Mapping[str, PlannerFactory] = (
        variants
        if variants is not None
        else {"peak": lambda leg: peak_torque_planner(leg, height=height)}
    )
    crit = forcemap if forcemap is not None else default_forcemap_criteria(height, n_configs)
    rows: list[dict[str, Any]] = []
    for leg in legs:
        row: dict[str, Any] = {"leg": leg.name}
        for name, speed in crit.items():
            row[f"forcemap_{name}"] = speed(leg)
        for name, make in facts.items():
            table, planner = make(leg)
            res = planner_top_speed(table, planner, height=height, gait=g, step=step)
            row[f"planner_{name}"] = res.speed
            row[f"planner_{name}_at_table_max"] = res.limited_by_table
        rows.append(row)
    return TopSpeedStudy(
        rows=rows, height=float(height), gait=g, variants=list(facts), forcemap_variants=list(crit)
    )


#: Stride frequencies of :func:`free_gait_top_speed`'s default grid: 1.5 to 5 Hz every 0.125 Hz
#: (the fixed gait's 2.5 Hz among them).
DEFAULT_FREQUENCIES = tuple(1.5 + 0.125 * i for i in range(29))
#: The default shortest swing, ``(a [s], b [s^2/m])``: ``t_sw >= a + b v`` on a 0.30 m stance
#: (:func:`default_swing_time_min`).
SWING_TIME_MIN = (0.12, 0.015)
#: Stance length of the protraction optima the default swing rule bounds [m].
SWING_RULE_STANCE = 0.30


def default_swing_time_min(velocity: float, stance_length: float) -> float:
    """The shortest swing [s] :func:`free_gait_top_speed` allows by default at ``velocity``
    [m/s] after a stance of ``stance_length`` [m] (docs/top-speed.md, "Free gait").

    ``(0.12 s + 0.015 s^2/m v) max(1, L / 0.30 m)``: the line lies on or above the duration of
    every best swing docs/protraction.md reports on the gait's 0.30 m stance within the 48 V
    supply (front leg 134, 178, 227, 264 ms and rear leg 145, 193, 239, 221 ms at 2, 5, 8,
    10 m/s), so each swing it allows is at least as long as one the optimiser found; a longer
    stance scales it in proportion (a minimum-time swing grows as the square root of the
    distance, so this overstates it), a shorter one keeps the 0.30 m value.
    """
    a, b = SWING_TIME_MIN
    return (a + b * float(velocity)) * max(1.0, float(stance_length) / SWING_RULE_STANCE)


@dataclass(frozen=True, repr=False)
class FreeGaitTopSpeed:
    """The planner's top speed over a grid of gaits, and the gait that reaches it
    (:func:`free_gait_top_speed`).

    Attributes:
        speed: the highest speed [m/s] at which some gait of the grid is feasible (0 if none).
        gait: that gait (``stride_frequency``, ``stance_length``; the rest as the base gait).
        stance_time, swing_time: ``L / v`` and ``1 / f - L / v`` at ``speed`` [s];
        duty_factor: ``f L / v``; swing_time_min: the least swing allowed at ``speed`` [s].
        limited_by_table: the gait was still feasible at the table's top speed.
        next_infeasible: a speed above ``speed`` (by at most ``tol``) at which the gait has no
            feasible touchdown or too short a swing (``nan`` when ``limited_by_table``).
        touchdowns: the feasible touchdowns at ``speed``.
        frequencies, stance_lengths: the grid [Hz], [m]; speeds: the top speed of each gait,
            shape ``(frequencies, stance_lengths)`` [m/s] (0: none feasible).
        height: shoulder height [m].
    """

    speed: float
    gait: MpcGait
    stance_time: float
    swing_time: float
    duty_factor: float
    swing_time_min: float
    limited_by_table: bool
    next_infeasible: float
    touchdowns: list[int]
    frequencies: NDArray[np.float64]
    stance_lengths: NDArray[np.float64]
    speeds: NDArray[np.float64]
    height: float

    def __repr__(self) -> str:
        return summary_repr(self)

    def row(self) -> dict[str, Any]:
        """The top speed and its gait as one flat row (CSV, JSON)."""
        return {
            "speed": self.speed,
            "stride_frequency": self.gait.stride_frequency,
            "stance_length": self.gait.stance_length,
            "duty_factor": self.duty_factor,
            "stance_time": self.stance_time,
            "swing_time": self.swing_time,
            "swing_time_min": self.swing_time_min,
            "limited_by_table": self.limited_by_table,
        }


def _gait_top_speed(
    table: Table,
    planner: Planner,
    gait: MpcGait,
    swing_min: Callable[[float, float], float],
    *,
    height: float,
    step: float,
    tol: float,
) -> tuple[float, bool, float]:
    """``(speed, limited_by_table, next_infeasible)`` of one gait: as :func:`planner_top_speed`
    (the same speed grid and bisection), a speed counting only when the swing it leaves,
    ``1 / f - L / v``, is at least ``swing_min(v, L)``."""
    f, length = gait.stride_frequency, gait.stance_length

    def feasible(v: float) -> bool:
        if 1.0 / f - length / v < swing_min(v, length):
            return False
        return bool(feasible_touchdowns(table, planner, v, height=height, gait=gait))

    v_lo = step * (math.floor(max(float(table.v_min), f * length) / step + 1e-9) + 1)
    n = math.floor((float(table.v_max) - v_lo) / step + 1e-9) + 1
    if n < 1:
        return 0.0, False, math.nan
    speeds = v_lo + step * np.arange(n)
    # Highest feasible grid speed first: the speeds above it are what the scan must rule out.
    hit = next((i for i in range(n - 1, -1, -1) if feasible(float(speeds[i]))), None)
    if hit is None:
        return 0.0, False, float(speeds[0])
    lo = float(speeds[hit])
    if hit == n - 1:
        return lo, True, math.nan
    hi = float(speeds[hit + 1])
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if feasible(mid):
            lo = mid
        else:
            hi = mid
    return lo, False, hi


def free_gait_top_speed(
    table: Table,
    planner: Planner | None = None,
    *,
    height: float = DEFAULT_HEIGHT,
    gait: MpcGait | None = None,
    frequencies: Sequence[float] = DEFAULT_FREQUENCIES,
    stance_lengths: Sequence[float] | None = None,
    swing_time_min: Callable[[float, float], float] = default_swing_time_min,
    step: float = 0.25,
    tol: float = 0.01,
) -> FreeGaitTopSpeed:
    """The planner criterion's top speed with the gait free: the highest speed over every
    stride frequency ``f`` and stance length ``L`` of the grid (docs/top-speed.md, "Free gait").

    At speed ``v`` a gait ``(f, L)`` has stance time ``L / v``, duty factor ``f L / v`` and swing
    time ``1 / f - L / v``; its demand is :meth:`strideplan.profiles.MpcGait.profile` (the base
    gait's mass, legs, preload and force shape). It counts at ``v`` when the swing is at least
    ``swing_time_min(v, L)`` and the planner delivers its stance from some touchdown
    (:func:`feasible_touchdowns`); each gait's top speed is found as :func:`planner_top_speed`
    finds it (multiples of ``step``, bisection to ``tol``), so the base gait, when on the grid and
    its swing long enough, gives exactly its :func:`planner_top_speed`.

    Args:
        table, planner: as :func:`planner_top_speed`.
        height: shoulder height [m]; gait: the base gait (default :class:`MpcGait`).
        frequencies: stride frequencies [Hz].
        stance_lengths: stance lengths [m], each snapped to a whole number of table steps;
            default every 0.025 m from 0.10 m up to the reach. A length with no touchdown whose
            samples all lie in the reachable cells at ``height`` (past the leg's reach) is
            dropped.
        swing_time_min: ``(v, L) -> seconds``, the shortest swing allowed
            (default :func:`default_swing_time_min`).
        step, tol: scan step and bisection tolerance [m/s].

    Raises:
        StrideplanError: an empty or non-positive grid, or no stance length within the reach.
    """
    step = as_positive(step, "step [m/s]")
    tol = as_positive(tol, "tol [m/s]")
    base = MpcGait() if gait is None else gait
    pl = planner if planner is not None else Planner(table, max_samples=table.n_positions)
    freqs = np.array([as_positive(f, "stride frequency [Hz]") for f in frequencies], dtype=float)
    dx = float(table.dx)
    if stance_lengths is None:
        span = float(table.x[-1] - table.x[0])
        lengths_in: Sequence[float] = list(np.arange(0.10, span + 1e-9, 0.025))
    else:
        lengths_in = stance_lengths
    steps = sorted({max(1, round(as_positive(v, "stance length [m]") / dx)) for v in lengths_in})
    reach: list[int] = []
    for n_steps in steps:
        try:
            touchdowns(table, height, n_steps + 1)
        except UnreachableStateError:
            continue
        reach.append(n_steps)
    if freqs.size == 0 or not reach:
        msg = (
            "free_gait_top_speed needs at least one stride frequency and one stance length "
            f"within the leg's reach at h = {height} m (the table spans "
            f"{float(table.x[-1] - table.x[0]):.3f} m)"
        )
        raise StrideplanError(msg)
    lengths = dx * np.array(reach, dtype=float)
    speeds = np.zeros((freqs.size, lengths.size))
    best: tuple[float, int, int, bool, float] = (0.0, 0, 0, False, math.nan)
    for i, f in enumerate(freqs):
        for j, length in enumerate(lengths):
            g = replace(base, stride_frequency=float(f), stance_length=float(length))
            v, at_max, nxt = _gait_top_speed(
                table, pl, g, swing_time_min, height=height, step=step, tol=tol
            )
            speeds[i, j] = v
            if v > best[0]:
                best = (v, i, j, at_max, nxt)
    v, i, j, at_max, nxt = best
    g = replace(base, stride_frequency=float(freqs[i]), stance_length=float(lengths[j]))
    f, length = g.stride_frequency, g.stance_length
    found = v > 0.0
    return FreeGaitTopSpeed(
        speed=v,
        gait=g,
        stance_time=length / v if found else math.nan,
        swing_time=1.0 / f - length / v if found else math.nan,
        duty_factor=f * length / v if found else math.nan,
        swing_time_min=swing_time_min(v, length) if found else math.nan,
        limited_by_table=at_max,
        next_infeasible=nxt,
        touchdowns=feasible_touchdowns(table, pl, v, height=height, gait=g) if found else [],
        frequencies=freqs,
        stance_lengths=lengths,
        speeds=speeds,
        height=float(height),
    )
