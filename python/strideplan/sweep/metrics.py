"""Metrics of a design: functions of a Leg (and the sweep's settings), kept in a registry.

A metric is ``func(leg, ctx) -> {column: value}`` with the columns it fills known from the
settings (:class:`Metric`); :func:`register_metric` adds one, so a new figure of merit is one
registration (see docs/sweeps.md). The built-in metrics use the library's own functions:

* ``leg_mass`` [kg]: :attr:`Leg.mass <strideplan.leg.Leg.mass>`;
* ``foot_inertia`` [kg]: the leg's apparent mass at the foot along ``x`` and ``y``
  (``foot_mass_x``, ``foot_mass_y``), ``1 / (e^T J M_u^-1 J^T e)`` with the shoulder held still
  over the foot at the stride height; ``M_u`` holds the links (thesis 4.2.1) and the drive
  inertias;
* ``force_map``: at each of the settings' speeds, the workspace force map's metrics
  (:func:`strideplan.forcemap.force_map`, thesis 5.1; ``envelope_area_v2``,
  ``propulsive_area_v2``, ``Fby_max_v2``, ... for 2 m/s) on the sweep's one force grid, so the
  areas of all designs compare cell for cell;
* ``top_speed`` [m/s]: the planner's top speed (:func:`strideplan.topspeed.planner_top_speed`)
  as ``top_speed_planner``, the force-map maximum-speed estimate
  (:func:`strideplan.forcemap.max_speed`, 5.1) as ``top_speed_forcemap``, and ``top_speed``: the
  planner's where it finds a feasible speed, else the force map's;
* ``gallop_temperature`` [deg C]: each joint's winding temperature after running the thesis's
  gallop (4.1: half-sine current, 65 ms of each 390 ms stride) for ``gallop_duration`` from
  ambient, the joint torque being the base leg's peak torque (the current the gallop draws is that
  torque over the design's ``kt * ratio``), and the hotter of the two; a design whose motor would
  need more than its demagnetisation current is invalid;
* ``bus_voltage`` [V]: the bus voltage the gallop's planned stride needs at each speed.

Each metric declares its columns' units (:func:`column_unit`), which the sweep figures show.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ..chain import chain_dynamics_terms
from ..errors import InvalidDesignError, StrideplanError, SweepConfigError, as_real
from ..forcemap import DEFAULT_GRID, METRIC_UNITS, force_map, max_speed, workspace_states
from ..leg import Leg
from ..planner import Planner
from ..profiles import MpcGait
from ..stance import foot_rel, solve_ik, stance_chain
from ..supply import Drive, Supply
from ..thermal import MotorThermal, gallop_current
from ..topspeed import peak_torque_planner, planner_top_speed
from ..voltage import gallop_demand, voltage_table
from .space import Design, DesignSpace, base_ratios, build_leg

__all__ = [
    "METRICS",
    "Context",
    "Metric",
    "Settings",
    "column_unit",
    "evaluate",
    "evaluate_chunk",
    "register_metric",
    "resolve_metrics",
]


@dataclass(frozen=True)
class Settings:
    """What the metrics are computed at (one set for the whole sweep).

    Attributes:
        speeds: shoulder speeds [m/s] of the force-map metrics.
        grid: force grid ``(nx, ny)`` of the force maps (the force maps' own default,
            :data:`strideplan.forcemap.DEFAULT_GRID`).
        n_configs: about this many workspace configurations per design (5.1).
        fx_range, fy_range: the force grid's range [N], one for every design so areas compare;
            ``None`` until :func:`strideplan.sweep.run` sets it from the base leg
            (:func:`default_force_range`). A design whose envelopes leave it is an error naming
            the range to widen.
        gallop_contact, gallop_stride: the gallop's contact time and stride period [s] (4.1).
        gallop_duration: how long the gallop runs [s] (the thesis's "5 min").
    """

    speeds: tuple[float, ...] = (2.0,)
    grid: tuple[int, int] = DEFAULT_GRID
    n_configs: int = 400
    fx_range: tuple[float, float] | None = None
    fy_range: tuple[float, float] | None = None
    gallop_contact: float = 0.065
    gallop_stride: float = 0.390
    gallop_duration: float = 300.0

    def __post_init__(self) -> None:
        speeds = tuple(as_real(v, "speeds", SweepConfigError) for v in self.speeds)
        if not speeds or not all(math.isfinite(v) and v >= 0 for v in speeds):
            raise SweepConfigError(f"speeds: need finite speeds >= 0 m/s, got {self.speeds!r}")
        object.__setattr__(self, "speeds", speeds)
        nx, ny = (int(g) for g in self.grid)
        if nx < 2 or ny < 2:
            raise SweepConfigError(f"grid: need at least 2 x 2 force cells, got {self.grid!r}")
        object.__setattr__(self, "grid", (nx, ny))
        if int(self.n_configs) < 1:
            raise SweepConfigError(f"n_configs: must be >= 1, got {self.n_configs}")
        for key in ("fx_range", "fy_range"):
            r = getattr(self, key)
            if r is not None:
                lo, hi = (as_real(x, key, SweepConfigError) for x in r)
                if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                    raise SweepConfigError(f"{key}: need finite lo < hi [N], got {r!r}")
                object.__setattr__(self, key, (lo, hi))
        for key in ("gallop_contact", "gallop_stride", "gallop_duration"):
            v = as_real(getattr(self, key), key, SweepConfigError)
            if not (math.isfinite(v) and v > 0):
                raise SweepConfigError(f"{key}: must be > 0 s, got {v!r}")
        if self.gallop_contact > self.gallop_stride:
            raise SweepConfigError("gallop_contact: the contact cannot outlast the stride")

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


@dataclass
class Context:
    """What a metric sees besides the leg: the design, its space, the settings, the design's
    motor and stride height, and a cache shared by the metrics of one design."""

    design: Design
    space: DesignSpace
    settings: Settings
    motor: MotorThermal
    height: float
    cache: dict[str, Any] = field(default_factory=dict)

    def workspace(self, leg: Leg) -> Any:
        """The design's workspace configurations (:func:`~strideplan.forcemap.workspace_states`),
        computed once for all its metrics."""
        if "workspace" not in self.cache:
            self.cache["workspace"] = workspace_states(leg, self.settings.n_configs)[1]
        return self.cache["workspace"]


MetricFunction = Callable[[Leg, Context], Mapping[str, float]]


@dataclass(frozen=True)
class Metric:
    """A registered metric: its function, the columns it fills and what it means."""

    name: str
    func: MetricFunction
    columns: Callable[[Settings], list[str]]
    doc: str = ""
    #: Unit of each column (a per-speed column by its name without the ``_v<speed>`` suffix).
    units: Mapping[str, str] = field(default_factory=dict)


#: The registry: metric name -> :class:`Metric`.
METRICS: dict[str, Metric] = {}


def register_metric(
    name: str,
    *,
    columns: Callable[[Settings], list[str]] | Sequence[str] | None = None,
    units: Mapping[str, str] | None = None,
) -> Callable[[MetricFunction], MetricFunction]:
    """Register ``func(leg, ctx) -> {column: value}`` as metric ``name`` (a decorator).

    ``columns``: the column names it fills, a list or a function of the
    :class:`Settings` (default: the one column ``name``). ``units``: each column's unit, shown on
    the sweep figures' axes (a per-speed column by its name without ``_v<speed>``). Its docstring
    is its description.
    """

    def add(func: MetricFunction) -> MetricFunction:
        cols: Callable[[Settings], list[str]]
        if columns is None:
            cols = lambda _s: [name]
        elif callable(columns):
            cols = columns
        else:
            fixed = list(columns)
            cols = lambda _s: fixed
        METRICS[name] = Metric(name, func, cols, (func.__doc__ or "").strip(), dict(units or {}))
        return func

    return add


def column_unit(column: str, metrics: Sequence[Metric] | None = None) -> str | None:
    """The unit of a metric column as its metric declares it (``metrics``, default the
    registry); None when no metric declares one."""
    base = re.sub(r"_v[0-9.eE+-]+$", "", column)
    for m in metrics if metrics is not None else METRICS.values():
        for key in (column, base):
            if key in m.units:
                return m.units[key]
    return None


def resolve_metrics(names: Sequence[str | Metric]) -> list[Metric]:
    """Metrics by name (or given as :class:`Metric`); an unknown name raises
    :class:`~strideplan.errors.SweepConfigError` naming it and the known ones."""
    out = []
    for m in names:
        if isinstance(m, Metric):
            out.append(m)
        elif m in METRICS:
            out.append(METRICS[m])
        else:
            raise SweepConfigError(
                f"unknown metric {m!r}; the metrics are {', '.join(sorted(METRICS))}"
            )
    if not out:
        raise SweepConfigError("no metrics: name at least one")
    return out


def speed_tag(v: float) -> str:
    """A speed as a column suffix: ``2.0 -> "v2"``, ``2.5 -> "v2.5"``."""
    return f"v{v:g}"


_FOOT = ("foot_mass_x", "foot_mass_y")
_TOP_SPEED = ["top_speed", "top_speed_planner", "top_speed_forcemap"]
_GALLOP = ["gallop_temperature", "gallop_temperature_shoulder", "gallop_temperature_knee"]
_FORCE_MAP_KEYS = (
    "envelope_area",
    "propulsive_area",
    "propulsive_area_any",
    "Fby_max",
    "stance_time",
    "vertical_impulse",
    "max_count",
    "n_configs",
)


@register_metric("leg_mass", units={"leg_mass": "kg"})
def _leg_mass(leg: Leg, ctx: Context) -> dict[str, float]:
    """Total mass of the leg's links [kg]."""
    del ctx
    return {"leg_mass": leg.mass}


@register_metric(
    "foot_inertia", columns=["foot_mass_x", "foot_mass_y"], units=dict.fromkeys(_FOOT, "kg")
)
def _foot_inertia(leg: Leg, ctx: Context) -> dict[str, float]:
    """Apparent mass of the leg at the foot [kg], fore-aft and vertical, shoulder held still
    over the foot at the stride height (links and drive inertias)."""
    u, ok = solve_ik(leg, 0.0, ctx.height)
    if not ok[0]:
        raise InvalidDesignError(f"the foot cannot stand under the shoulder at {ctx.height:g} m")
    chain, b = stance_chain(leg)
    q = np.concatenate([[0.0, 0.0], leg.C @ u[0]])[None, :]
    m, _, _ = chain_dynamics_terms(chain, q, None)
    mu = (b.T @ m[0] @ b)[2:, 2:] + np.diag(leg.drive_inertia)
    jac = foot_rel(leg, u)[2][0]
    lam_inv = jac @ np.linalg.solve(mu, jac.T)
    return {"foot_mass_x": float(1.0 / lam_inv[0, 0]), "foot_mass_y": float(1.0 / lam_inv[1, 1])}


def _force_map_columns(s: Settings) -> list[str]:
    return [f"{k}_{speed_tag(v)}" for v in s.speeds for k in _FORCE_MAP_KEYS]


@register_metric(
    "force_map",
    columns=_force_map_columns,
    units={k: METRIC_UNITS[k] for k in _FORCE_MAP_KEYS},
)
def _force_map(leg: Leg, ctx: Context) -> dict[str, float]:
    """Workspace force-map metrics at each speed (thesis 5.1) on the sweep's force grid."""
    s = ctx.settings
    ws = ctx.workspace(leg)
    out: dict[str, float] = {}
    for v in s.speeds:
        fm = force_map(
            leg,
            v,
            grid=s.grid,
            fx_range=s.fx_range,
            fy_range=s.fy_range,
            shoulder=ws,
            height=ctx.height,
        )
        c = fm.counts
        if s.fx_range is not None and (
            c[:, 0].any() or c[:, -1].any() or c[0].any() or c[-1].any()
        ):
            raise StrideplanError(
                f"at {v:g} m/s the envelopes reach the edge of the sweep's force grid "
                f"(fx_range {s.fx_range}, fy_range {s.fy_range} N): widen them"
            )
        tag = speed_tag(v)
        met = fm.metrics()
        out |= {f"{k}_{tag}": float(met[k]) for k in _FORCE_MAP_KEYS}
    return out


@register_metric("top_speed", columns=_TOP_SPEED, units=dict.fromkeys(_TOP_SPEED, "m/s"))
def _top_speed(leg: Leg, ctx: Context) -> dict[str, float]:
    """Top speed [m/s]: ``top_speed_planner`` the highest speed at which the planner delivers
    the weight-supporting gait stance at the design's stride height with its peak torques
    (:func:`strideplan.topspeed.planner_top_speed`, docs/top-speed.md; 0 when none);
    ``top_speed_forcemap`` the force-map estimate, where the propulsive area vanishes (thesis
    5.1); ``top_speed`` the planner's where it finds a feasible speed, else the force map's."""
    v_map = max_speed(leg, shoulder=ctx.workspace(leg))
    table, planner = peak_torque_planner(leg, height=ctx.height)
    v_plan = planner_top_speed(table, planner, height=ctx.height).speed
    best = v_plan if v_plan > 0 else v_map
    return {"top_speed": best, "top_speed_planner": v_plan, "top_speed_forcemap": v_map}


@register_metric("gallop_temperature", columns=_GALLOP, units=dict.fromkeys(_GALLOP, "°C"))
def _gallop_temperature(leg: Leg, ctx: Context) -> dict[str, float]:
    """Winding temperatures [deg C] after the thesis's gallop at the base leg's peak torques."""
    del leg  # the motor and gear ratios are the design's, the torques the base leg's
    s = ctx.settings
    ratios = base_ratios(ctx.space.base)
    if "gear.knee" in ctx.design.values:
        ratios = (ratios[0], float(ctx.design.values["gear.knee"]))
    out: dict[str, float] = {}
    for joint, torque, ratio in zip(
        ("shoulder", "knee"), ctx.space.base.torque_limits, ratios, strict=True
    ):
        peak = torque / (ctx.motor.kt * ratio)
        if peak > ctx.motor.peak_current * (1 + 1e-3):
            raise InvalidDesignError(
                f"the gallop needs {peak:.1f} A at the {joint}, above the {ctx.motor.name} "
                f"motor's demagnetisation current {ctx.motor.peak_current:g} A"
            )
        profile = gallop_current(peak, s.gallop_contact, s.gallop_stride, dt=1e-3)
        _, temps = ctx.motor.simulate_periodic(profile, s.gallop_duration)
        out[f"gallop_temperature_{joint}"] = float(temps[-1])
    out["gallop_temperature"] = max(out.values())
    return out


def _bus_voltage_columns(s: Settings) -> list[str]:
    return [f"bus_voltage_{speed_tag(v)}" for v in s.speeds]


@register_metric("bus_voltage", columns=_bus_voltage_columns, units={"bus_voltage": "V"})
def _bus_voltage(leg: Leg, ctx: Context) -> dict[str, float]:
    """Bus voltage [V] the gallop's planned stride needs at each speed: the planner's stride
    for the gallop's stance (:func:`strideplan.voltage.gallop_demand`, planned without a supply
    limit) and :meth:`Plan.required_bus_voltage` with the design's motor at both joints through
    the design's gear ratios (``max |R i + k_e N qd|``, docs/supply.md); ``nan`` where the
    planner finds no stride at that speed, ``inf`` where a current limit is exceeded."""
    ratios = base_ratios(ctx.space.base)
    if "gear.knee" in ctx.design.values:
        ratios = (ratios[0], float(ctx.design.values["gear.knee"]))
    shoulder, knee = (Drive.from_motor(replace(ctx.motor, gear_ratio=r)) for r in ratios)
    supply = Supply(48.0, shoulder, knee)  # the bus voltage does not enter the requirement
    speeds = ctx.settings.speeds
    table = voltage_table(leg, height=ctx.height, v_max=max(speeds))
    gait = MpcGait()
    n = max(gait.profile(table.dx, v).n_samples for v in speeds)
    planner = Planner(table, max_samples=n)
    out: dict[str, float] = {}
    for v in speeds:
        plan = planner.plan(
            gallop_demand(table, gait, ctx.height, v),
            height=ctx.height,
            velocity=v,
            capability=False,
        )
        volts = plan.required_bus_voltage(supply) if plan.feasible else math.nan
        out[f"bus_voltage_{speed_tag(v)}"] = volts
    return out


def columns(metrics: Sequence[Metric], settings: Settings) -> list[str]:
    """Every metric column, in order."""
    return [c for m in metrics for c in m.columns(settings)]


def evaluate(
    design: Design,
    space: DesignSpace,
    metrics: Sequence[Metric],
    settings: Settings,
    *,
    timings: dict[str, float] | None = None,
) -> dict[str, Any]:
    """One row: the design's hash, parameters, every metric column, ``status`` (``"ok"``;
    ``"invalid"``: the design cannot be built, reach its stride, or meet a metric's requirement
    such as the gallop's torque, :class:`~strideplan.errors.InvalidDesignError`; ``"error"``: a
    metric raised anything else)
    and ``error`` (the reason, empty when ok). A metric that raises leaves its columns NaN and
    the others are still computed. ``timings`` accumulates seconds per metric (and ``"leg"``)."""
    row: dict[str, Any] = {"hash": design.hash} | design.values
    row |= dict.fromkeys(columns(metrics, settings), math.nan)
    t0 = time.perf_counter()
    try:
        leg, motor, height = build_leg(space, design)
    except InvalidDesignError as exc:
        return row | {"status": "invalid", "error": str(exc)}
    except Exception as exc:  # noqa: BLE001 - a failure of one design is its row's, not the sweep's
        return row | {"status": "error", "error": f"leg: {type(exc).__name__}: {exc}"}
    if timings is not None:
        timings["leg"] = timings.get("leg", 0.0) + time.perf_counter() - t0
    ctx = Context(design, space, settings, motor, height)
    errors, invalid = [], []
    for m in metrics:
        t0 = time.perf_counter()
        try:
            values = m.func(leg, ctx)
            expected = m.columns(settings)
            if set(values) != set(expected):
                raise StrideplanError(
                    f"metric {m.name!r} returned columns {sorted(values)}, "
                    f"registered {sorted(expected)}"
                )
            row |= {k: float(values[k]) for k in expected}
        except InvalidDesignError as exc:  # the design misses a requirement the metric checks
            invalid.append(f"{m.name}: {exc}")
        except Exception as exc:  # noqa: BLE001 - any failure of one design is its row's, not the sweep's
            errors.append(f"{m.name}: {type(exc).__name__}: {exc}")
        if timings is not None:
            timings[m.name] = timings.get(m.name, 0.0) + time.perf_counter() - t0
    if errors:
        return row | {"status": "error", "error": "; ".join(invalid + errors)}
    if invalid:
        return row | {"status": "invalid", "error": "; ".join(invalid)}
    return row | {"status": "ok", "error": ""}


def evaluate_chunk(
    designs: Sequence[Design],
    space: DesignSpace,
    metrics: Sequence[Metric],
    settings: Settings,
) -> list[dict[str, Any]]:
    """:func:`evaluate` for each design of a chunk (the unit of work sent to a worker)."""
    return [evaluate(d, space, metrics, settings) for d in designs]
