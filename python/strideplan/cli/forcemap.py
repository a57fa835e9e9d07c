"""``strideplan envelope | forcemap | study | compare``: the leg design tools (thesis 4.2.2, 5.1).

``envelope`` prints one state's SDFE or the envelopes along a stride, ``forcemap`` the weighted
force map's metrics, ``study`` a shoulder-height or speed sweep or the stance-force MPC study
(``study mpc``, :mod:`strideplan.cli.mpc`), ``compare`` two leg designs. Each returns exit code 0,
or 2 on bad input.

Legs: ``--leg front`` / ``--leg rear`` (the presets) or a JSON file written by ``Leg.to_dict``.
Design variants for ``compare --variant`` (repeatable, applied in order to the base leg):
``link:INDEX:DELTA_M`` (lengthen a link), ``mass:KG[:AT_M]`` (point mass on the distal link,
default 90 % of its length), ``gear:RATIO`` (knee gear ratio; seed 5.8), ``friction:MU``.
"""

from __future__ import annotations

import argparse
import functools
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import StrideplanError
from ..leg import Leg
from . import mpc as mpc_cli
from . import topspeed as topspeed_cli
from . import voltage as voltage_cli
from .common import (
    DEFAULT_VELOCITY,
    FIGURE_HELP,
    Run,
    add_verb,
    check_figure,
    check_folder,
    check_size,
    exit_2_on,
    float_list,
    load_leg,
    note,
    print_json,
)

__all__ = [
    "add_parser",
    "apply_variant",
    "check_stride_height",
    "run_compare",
    "run_envelope",
    "run_forcemap",
    "run_study",
]


# Bad input of these verbs: a library error or a value numpy or a leg file rejects.
def _reports_bad_input(verb: str) -> Callable[[Run], Run]:
    return exit_2_on(StrideplanError, ValueError, verb=verb)


#: Most cells of a force-map grid (NX x NY) unless --max-cells says otherwise (default 500 x 500).
MAX_GRID_CELLS = 4_000_000
#: Most workspace configurations unless --max-configs says otherwise.
MAX_CONFIGS = 100_000
#: Most states along a stride.
MAX_STATES = 10_000
#: Fewest force-producing states a stride needs before its envelope summary means anything.
_MIN_STRIDE_STATES = 2

_VARIANTS_HELP = """\
design variants for --variant (repeatable, applied in order to design A):
  link:INDEX:DELTA  lengthen link INDEX (0 = humerus, 1 = radius of the presets) by DELTA [m]
  mass:KG[:AT]      add a point mass KG [kg] on the distal link, AT [m] from its proximal joint
                    (default 90 % of its length: near the foot)
  gear:RATIO        set the knee's gear ratio to RATIO (an absolute ratio, e.g. gear:7 for
                    7:1; the presets have 5.8:1); the knee torque limit scales with it
  friction:MU       set the foot's friction coefficient to MU"""


def apply_variant(leg: Leg, spec: str) -> Leg:
    """Apply one ``compare --variant`` spec (see ``strideplan compare --help``)."""
    from ..studies import add_point_mass, lengthen_link, regear_knee

    kind, _, rest = spec.partition(":")
    vals = rest.split(":") if rest else []
    try:
        if kind == "link" and len(vals) == 2:
            index = int(vals[0])
            n = len(leg.links)
            if not 0 <= index < n:
                names = ", ".join(f"{i} = {lk.name}" for i, lk in enumerate(leg.links))
                raise StrideplanError(
                    f"bad variant {spec!r}: the {leg.name} leg has no link {index}; "
                    f"its links are {names}"
                )
            return lengthen_link(leg, index, float(vals[1]))
        if kind == "mass" and len(vals) in (1, 2):
            at = float(vals[1]) if len(vals) == 2 else None
            return add_point_mass(leg, float(vals[0]), at=at)
        if kind == "gear" and len(vals) == 1:
            return regear_knee(leg, float(vals[0]))
        if kind == "friction" and len(vals) == 1:
            mu = float(vals[0])
            if not (math.isfinite(mu) and mu > 0):
                raise StrideplanError(f"bad variant {spec!r}: the friction must be > 0")
            return leg.replace(friction=mu, name=f"{leg.name} mu={vals[0]}")
    except ValueError as exc:
        if isinstance(exc, StrideplanError):
            raise
        raise StrideplanError(f"bad variant {spec!r}: {exc}") from exc
    raise StrideplanError(
        f"bad variant {spec!r}; use link:INDEX:DELTA, mass:KG[:AT], gear:RATIO or friction:MU"
    )


def _add_leg_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    p.add_argument(
        "--friction",
        type=float,
        default=None,
        help="foot friction coefficient (default: the leg's)",
    )
    p.add_argument(
        "--limits",
        type=float_list,
        default=None,
        metavar="TS,TK",
        help="actuator torque limits shoulder,knee [N m] (default: the leg's peak limits)",
    )


def _velocity_option(
    p: argparse.ArgumentParser, what: str = "shoulder speed v", bound: str = "> 0"
) -> None:
    p.add_argument(
        "--velocity",
        type=float,
        default=DEFAULT_VELOCITY,
        help=f"{what} [m/s], {bound} (default: 5 m/s, the thesis's demand case)",
    )


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``envelope``, ``forcemap``, ``study`` and ``compare``."""
    p = add_verb(
        subparsers,
        "envelope",
        run_envelope,
        help="one state's force envelope, or every envelope along a stride",
        description="""\
The body forces a leg can produce (its state dependent force production envelope, SDFE):
with --x, the four points F_zf, F_za, F_10, F_01 and the area of one state's envelope
(shoulder at (x, h) relative to the foot, moving forward at v); without --x, a summary of
the --n envelopes along a stride at --height: their angular spread seen from the origin
and the range of fore-aft force at a vertical force of 500 N.""",
    )
    _add_leg_options(p)
    p.add_argument(
        "--x",
        type=float,
        default=None,
        help="shoulder x relative to the foot [m] (negative: behind); omit for the whole stride",
    )
    p.add_argument("--height", type=float, default=0.45, help="shoulder height [m]")
    _velocity_option(p, bound=">= 0")
    p.add_argument("--n", type=int, default=50, help="states along the stride, >= 2")
    p.add_argument("--plot", default=None, help=f"save the figure {FIGURE_HELP}")

    p = add_verb(
        subparsers,
        "forcemap",
        run_forcemap,
        help="weighted force map over the workspace and its metrics",
        description="""\
The weighted force map of a leg at a speed (thesis 5.1): for every body force of an NX x NY
grid, how many of about --configs workspace configurations can produce it. Printed: the
envelope area and its propulsive part (F_bx > 0, F_by > 0) [N^2], the largest vertical force
at F_bx = 0 [N], the stance time of a stride at --height [s] and the vertical impulse
estimate (2/3) F_by,max t_s [N s]; with --max-speed also the speed at which the propulsive
area vanishes [m/s].""",
    )
    _add_leg_options(p)
    _velocity_option(p)
    p.add_argument(
        "--grid",
        type=int,
        nargs=2,
        default=(500, 500),
        metavar=("NX", "NY"),
        help="force grid points along F_bx and F_by",
    )
    p.add_argument("--configs", type=int, default=400, help="about this many configurations")
    p.add_argument(
        "--height",
        type=float,
        default=0.45,
        help="stride height [m] whose stance time the impulse estimate uses",
    )
    p.add_argument("--max-speed", action="store_true", help="also estimate the maximum speed")
    p.add_argument("--plot", default=None, help=f"save the map {FIGURE_HELP}")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON on stdout alone")
    _size_options(p)

    p = add_verb(
        subparsers,
        "study",
        run_study,
        help="shoulder-height or speed sweep of the stride's envelopes (a figure and a CSV), or mpc: "
        "a stance-force MPC (OSQP), force box vs SDFE halfspaces, over speed",
        description="""\
Sweep the envelopes along a stride over shoulder heights (study height: one panel per
height at --velocity; the thesis's heights 0.35-0.50 m) or over speeds (study speed: one
panel per speed at --height, the workspace force map's metrics and the maximum-speed
estimate). Writes <kind>_sweep.csv and <kind>_sweep.<format> into --out (existing files
are replaced). study mpc: the stance-force MPC study (docs/mpc.md), options below.
study top-speed: the force-map and planner top-speed estimates (docs/top-speed.md).
study voltage: the bus voltage the gallop needs over speed (docs/supply.md).""",
    )
    p.add_argument(
        "kind", choices=("height", "speed", "mpc", "top-speed", "voltage"), help="what to study"
    )
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    p.add_argument(
        "--heights",
        type=float_list,
        nargs="+",
        default=[0.35, 0.40, 0.45, 0.50],
        metavar="H",
        help="shoulder heights of study height [m] (spaces or commas)",
    )
    p.add_argument(
        "--velocities",
        type=float_list,
        nargs="+",
        default=[2.0, 5.0, 10.0, 15.0],
        metavar="V",
        help="speeds of study speed [m/s], > 0 (spaces or commas)",
    )
    _velocity_option(p, "speed of study height")
    p.add_argument("--height", type=float, default=0.45, help="shoulder height of study speed [m]")
    p.add_argument("--out", default=".", help="existing output folder")
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png", help="figure type")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    mpc_cli.add_options(p)
    topspeed_cli.add_options(p)
    voltage_cli.add_options(p)

    p = add_verb(
        subparsers,
        "compare",
        run_compare,
        help="two leg designs: change in propulsive area and maximum-speed estimate",
        description="""\
Compare two leg designs by their weighted force maps at one speed (thesis 5.1): the
envelope and propulsive areas [N^2], F_by,max [N] and the maximum-speed estimate [m/s] of
A and B and their relative change. Design B is --other, or A changed by --variant.
Writes compare.csv and compare.<format> into --out (existing files are replaced).

"""
        + _VARIANTS_HELP,
    )
    p.add_argument("--leg", default="front", help="design A: front, rear, or a leg JSON file")
    p.add_argument(
        "--other", default=None, help="design B as a leg (default: A changed by --variant)"
    )
    p.add_argument(
        "--variant",
        action="append",
        default=[],
        help="link:INDEX:DELTA, mass:KG[:AT], gear:RATIO or friction:MU (repeatable; see above)",
    )
    _velocity_option(p)
    p.add_argument("--configs", type=int, default=400, help="about this many configurations")
    p.add_argument("--out", default=".", help="existing output folder")
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png", help="figure type")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    _size_options(p, grid=False)


def _size_options(p: argparse.ArgumentParser, *, grid: bool = True) -> None:
    if grid:
        p.add_argument(
            "--max-cells",
            type=int,
            default=MAX_GRID_CELLS,
            help="refuse force grids of more cells (NX x NY) than this",
        )
    p.add_argument(
        "--max-configs",
        type=int,
        default=MAX_CONFIGS,
        help="refuse more workspace configurations than this",
    )


def _figure_and_csv(args: argparse.Namespace, stem: str) -> tuple[Path, Path]:
    """The paths of the figure (``--format``) and the CSV named ``stem`` in ``--out``."""
    out = check_folder(args.out)
    return out / f"{stem}.{args.format}", out / f"{stem}.csv"


def _speed(value: float, option: str = "--velocity") -> float:
    if not (math.isfinite(value) and value > 0):
        raise StrideplanError(f"{option} must be a speed > 0 m/s, got {value:g}")
    return value


def _leg_with_overrides(args: argparse.Namespace) -> Leg:
    leg = load_leg(args.leg)
    if args.friction is not None:
        if not (math.isfinite(args.friction) and args.friction > 0):
            raise StrideplanError(f"--friction must be > 0, got {args.friction:g}")
        leg = leg.replace(friction=args.friction)
    if args.limits is not None:
        if len(args.limits) != 2 or min(args.limits) <= 0:
            raise StrideplanError("--limits takes two torque limits TS,TK > 0 [N m]")
        leg = leg.replace(torque_limits=tuple(args.limits))
    return leg


@_reports_bad_input("envelope")
def run_envelope(args: argparse.Namespace) -> int:
    """Print one SDFE's points (or the stride's envelope summary) and optionally plot it."""
    from .. import forcemap as fmod

    plot = check_figure(args.plot)
    v = args.velocity
    if not (math.isfinite(v) and v >= 0):
        raise StrideplanError(f"--velocity must be a speed >= 0 m/s, got {v:g}")
    leg = _leg_with_overrides(args)
    if args.x is not None:
        env = leg.envelope(args.x, args.height, v)
        for name in ("F_zf", "F_za", "F_10", "F_01"):
            val = getattr(env, name)
            print(f"{name:5s} = ({val[0]:10.3f}, {val[1]:10.3f}) N")
        print(f"area  = {env.area():.6g} N^2")
        if plot is not None:
            from ..plot import plot_sdfe

            plot_sdfe(
                env,
                plot,
                title=f"SDFE at x = {args.x:g} m, h = {args.height:g} m, v = {v:g} m/s",
            )
            print(f"wrote {plot}")
        return 0
    if not 2 <= args.n <= MAX_STATES:
        raise StrideplanError(f"--n must be in [2, {MAX_STATES}] states, got {args.n}")
    check_stride_height(leg, args.height)
    envs = fmod.stride_envelopes(leg, args.height, v, n=args.n)
    nonempty = [e for e in envs if len(e.polygon())]
    if len(nonempty) < _MIN_STRIDE_STATES:
        raise StrideplanError(
            f"only {len(nonempty)} of the {len(envs)} states along the stride at "
            f"h = {args.height:g} m can produce a force; try another --height or --velocity"
        )
    lo, hi = fmod.fx_extent(envs, 500.0)
    print(f"{len(envs)} states along the stride at h = {args.height:g} m, v = {v:g} m/s")
    print(f"cone spread {math.degrees(fmod.cone_spread(envs)):.1f} deg")
    if math.isfinite(lo) and math.isfinite(hi):
        print(f"F_bx range at F_by = 500 N: [{lo:.1f}, {hi:.1f}] N")
    else:
        print("F_bx range at F_by = 500 N: none (no envelope reaches F_by = 500 N)")
    if plot is not None:
        from ..plot import plot_stride_envelopes

        plot_stride_envelopes(leg, args.height, v, plot, n=args.n)
        print(f"wrote {plot}")
    return 0


def _check_map_size(args: argparse.Namespace, grid: tuple[int, int] | None) -> None:
    if not args.configs >= 1:
        raise StrideplanError(f"--configs must be >= 1, got {args.configs}")
    check_size("workspace configurations", args.configs, args.max_configs, "--max-configs")
    if grid is not None:
        if min(grid) < 2:
            raise StrideplanError(f"--grid needs NX, NY >= 2, got {grid[0]} {grid[1]}")
        check_size("force grid cells (NX x NY)", grid[0] * grid[1], args.max_cells, "--max-cells")


def _explain_non_finite(metrics: dict[str, Any], velocity: float) -> None:
    """Refuse metrics that are not numbers, saying why (instead of printing nan or inf)."""
    bad = [k for k, v in metrics.items() if not math.isfinite(v)]
    if not bad:
        return
    if metrics.get("envelope_area", 0.0) == 0.0 or "Fby_max" in bad:
        raise StrideplanError(
            f"at {velocity:g} m/s no configuration can hold the body up (no envelope meets "
            "F_bx = 0 with F_by > 0), so F_by,max and the impulse are undefined; try a lower "
            "--velocity (see --max-speed)"
        )
    raise StrideplanError(f"{', '.join(bad)} not finite at {velocity:g} m/s")


@_reports_bad_input("forcemap")
def run_forcemap(args: argparse.Namespace) -> int:
    """Compute the weighted force map, print its metrics, optionally plot it."""
    from ..forcemap import force_map, max_speed

    plot = check_figure(args.plot)
    v = _speed(args.velocity)
    grid = (int(args.grid[0]), int(args.grid[1]))
    _check_map_size(args, grid)
    leg = load_leg(args.leg)
    if args.limits is not None and (len(args.limits) != 2 or min(args.limits) <= 0):
        raise StrideplanError("--limits takes two torque limits TS,TK > 0 [N m]")
    limits = (args.limits[0], args.limits[1]) if args.limits is not None else None
    fm = force_map(
        leg,
        v,
        grid=grid,
        n_configs=args.configs,
        limits=limits,
        friction=args.friction,
        height=args.height,
    )
    metrics: dict[str, Any] = fm.metrics()
    _explain_non_finite(metrics, v)
    if args.max_speed:
        vmax = max_speed(
            leg,
            n_configs=args.configs,
            limits=limits,
            friction=args.friction,
            shoulder=fm.shoulder,
        )
        if not math.isfinite(vmax):
            raise StrideplanError("the propulsive area persists past 200 m/s: no speed estimate")
        metrics["max_speed_estimate"] = vmax
    if args.json:
        print_json(metrics)
    else:
        for k, val in metrics.items():
            print(f"{k:20s} {val:.6g}")
    if plot is not None:
        from ..plot import plot_force_map

        plot_force_map(fm, plot)
        note(args, f"wrote {plot}")
    return 0


@_reports_bad_input("study")
def run_study(args: argparse.Namespace) -> int:
    """Run a height or speed sweep (``<kind>_sweep.csv`` and the figure into ``--out``) or the
    MPC study (:func:`strideplan.cli.mpc.run`)."""
    from ..studies import height_sweep, speed_sweep

    if args.kind == "voltage":
        given = [
            k
            for k, unset in mpc_cli.MPC_ONLY.items()
            if k != "speeds" and getattr(args, k) != unset
        ]
        if given:
            opts = ", ".join("--" + k for k in given)
            raise StrideplanError(f"{opts}: options of study mpc, not of study voltage")
        return voltage_cli.run(args)
    if args.kind == "top-speed":  # its planner variants use --bus-voltage too
        return topspeed_cli.run(args)
    given = [k for k, unset in voltage_cli.VOLTAGE_ONLY.items() if getattr(args, k) != unset]
    if given:
        opts = ", ".join("--" + k.replace("_", "-") for k in given)
        raise StrideplanError(f"{opts}: options of study voltage, not of study {args.kind}")
    if args.kind == "mpc":
        return mpc_cli.run(args)
    given = [k for k, unset in mpc_cli.MPC_ONLY.items() if getattr(args, k) != unset]
    if given:
        opts = ", ".join("--" + k for k in given)
        raise StrideplanError(f"{opts}: options of study mpc, not of study {args.kind}")

    heights, speeds = _flat(args.heights), _flat(args.velocities)
    fig, csv_path = _figure_and_csv(args, f"{args.kind}_sweep")
    leg = load_leg(args.leg)
    if args.kind == "height":
        _speed(args.velocity)
        for h in heights:
            check_stride_height(leg, h, "--heights")
        sweep = functools.partial(height_sweep, leg, heights, velocity=args.velocity)
    else:
        for v in speeds:
            _speed(v, "--velocities")
        check_stride_height(leg, args.height)
        sweep = functools.partial(speed_sweep, leg, speeds, height=args.height)
    st = sweep(figure_path=fig, csv_path=csv_path, progress=not args.no_progress)
    print(f"{len(st.rows)} rows; wrote {csv_path} and {fig}")
    return 0


def _flat(values: list[Any]) -> list[float]:
    """The numbers of an option of several list values (its default is a plain list)."""
    return [float(v) for item in values for v in (item if isinstance(item, list) else [item])]


def _passes_over_foot(leg: Leg, h: float) -> bool:
    from ..stance import reachable_x

    try:
        lo, hi = reachable_x(leg, h)
    except StrideplanError:
        return False
    return lo < 0.0 < hi


def check_stride_height(leg: Leg, h: float, option: str = "--height") -> None:
    """Refuse a shoulder height at which the leg has no stance: there the shoulder cannot pass
    over the foot within the joint limits, and the stride's envelopes cannot hold the body up."""
    if not math.isfinite(h) or not _passes_over_foot(leg, h):
        reach = sum(lk.length for lk in leg.links)
        ok = [float(x) for x in np.linspace(0.0, reach, 401)[1:] if _passes_over_foot(leg, x)]
        where = f"between {ok[0]:.3f} and {ok[-1]:.3f} m" if ok else "at no height"
        raise StrideplanError(
            f"{option}: at h = {h:g} m the {leg.name} leg's shoulder cannot pass over the foot "
            f"within its joint limits, so it has no stance there; it has one {where}"
        )


@_reports_bad_input("compare")
def run_compare(args: argparse.Namespace) -> int:
    """Compare design A with design B (``--other`` or A with ``--variant``s)."""
    from ..studies import compare_designs

    fig, csv_path = _figure_and_csv(args, "compare")
    v = _speed(args.velocity)
    _check_map_size(args, None)
    a = load_leg(args.leg)
    b = load_leg(args.other) if args.other else a
    for spec in args.variant:
        b = apply_variant(b, spec)
    if b is a:
        raise StrideplanError("give --other or at least one --variant")
    st = compare_designs(
        a,
        b,
        velocity=v,
        n_configs=args.configs,
        figure_path=fig,
        csv_path=csv_path,
        progress=not args.no_progress,
    )
    ra, rb, rel = st.rows[0], st.rows[1], st.rows[3]
    for key in ("propulsive_area", "envelope_area", "Fby_max", "max_speed_estimate"):
        change = f"({100 * rel[key]:+.2f} %)" if math.isfinite(rel[key]) else "(no relative change)"
        print(f"{key:20s} {ra[key]:12.6g} -> {rb[key]:12.6g}  {change}")
    print(f"wrote {csv_path} and {fig}")
    return 0
