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
from pathlib import Path
from typing import Any

from ..errors import StrideplanError
from ..leg import Leg
from . import mpc as mpc_cli
from .common import add_verb, exit_2_on, load_leg, print_json

__all__ = [
    "add_parser",
    "apply_variant",
    "run_compare",
    "run_envelope",
    "run_forcemap",
    "run_study",
]

# Bad input of these verbs: a library error or a value numpy or a leg file rejects.
_reports_bad_input = exit_2_on(StrideplanError, ValueError, prefix="error: ")


def apply_variant(leg: Leg, spec: str) -> Leg:
    """Apply one ``compare --variant`` spec (see the module docstring)."""
    from ..studies import add_point_mass, lengthen_link, regear_knee

    kind, _, rest = spec.partition(":")
    vals = rest.split(":") if rest else []
    try:
        if kind == "link" and len(vals) == 2:
            return lengthen_link(leg, int(vals[0]), float(vals[1]))
        if kind == "mass" and len(vals) in (1, 2):
            at = float(vals[1]) if len(vals) == 2 else None
            return add_point_mass(leg, float(vals[0]), at=at)
        if kind == "gear" and len(vals) == 1:
            return regear_knee(leg, float(vals[0]))
        if kind == "friction" and len(vals) == 1:
            return leg.replace(friction=float(vals[0]), name=f"{leg.name} mu={vals[0]}")
    except (ValueError, IndexError) as exc:
        raise StrideplanError(f"bad variant {spec!r}: {exc}") from exc
    raise StrideplanError(
        f"bad variant {spec!r}; use link:INDEX:DELTA, mass:KG[:AT], gear:RATIO or friction:MU"
    )


def _add_leg_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--leg", default="front", help="front, rear, or a leg JSON file")
    p.add_argument("--friction", type=float, default=None, help="override the foot friction")
    p.add_argument(
        "--limits",
        type=float,
        nargs=2,
        default=None,
        metavar=("TS", "TK"),
        help="override the actuator torque limits [N m]",
    )


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``envelope``, ``forcemap``, ``study`` and ``compare``."""
    p = add_verb(
        subparsers,
        "envelope",
        run_envelope,
        help="one state's SDFE (fig 5-9), or every envelope along a stride (figs 4-10..4-17)",
    )
    _add_leg_options(p)
    p.add_argument(
        "--x",
        type=float,
        default=None,
        help="shoulder x [m]; omit for the whole stride at --height",
    )
    p.add_argument("--height", type=float, default=0.45, help="shoulder height [m]")
    p.add_argument("--velocity", type=float, default=2.0, help="shoulder speed [m/s]")
    p.add_argument("--n", type=int, default=50, help="states along the stride")
    p.add_argument("--plot", default=None, help="save the figure (.png/.svg)")

    p = add_verb(
        subparsers,
        "forcemap",
        run_forcemap,
        help="weighted force map over the workspace (thesis 5.1, fig 5-4) and its metrics",
    )
    _add_leg_options(p)
    p.add_argument("--velocity", type=float, default=2.0, help="shoulder speed [m/s]")
    p.add_argument("--grid", type=int, nargs=2, default=(500, 500), metavar=("NX", "NY"))
    p.add_argument("--configs", type=int, default=400, help="workspace configurations")
    p.add_argument(
        "--height",
        type=float,
        default=0.45,
        help="stride height [m] for the stance time of the impulse estimate",
    )
    p.add_argument("--max-speed", action="store_true", help="also estimate the maximum speed")
    p.add_argument("--plot", default=None, help="save the map (.png/.svg)")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")

    p = add_verb(
        subparsers,
        "study",
        run_study,
        help="shoulder-height (0.35-0.50 m) or speed (2-15 m/s) sweep: a figure and a CSV; "
        "mpc: a stance-force MPC (OSQP), force box vs SDFE halfspaces, over speed",
    )
    p.add_argument("kind", choices=("height", "speed", "mpc"))
    p.add_argument("--leg", default="front", help="front, rear, or a leg JSON file")
    p.add_argument("--heights", type=float, nargs="+", default=[0.35, 0.40, 0.45, 0.50])
    p.add_argument("--velocities", type=float, nargs="+", default=[2.0, 5.0, 10.0, 15.0])
    p.add_argument("--velocity", type=float, default=2.0, help="speed of the height sweep")
    p.add_argument("--height", type=float, default=0.45, help="height of the speed sweep")
    p.add_argument("--out", default=".", help="output directory")
    p.add_argument("--format", choices=("png", "svg"), default="png")
    p.add_argument("--no-progress", action="store_true")
    mpc_cli.add_options(p)

    p = add_verb(
        subparsers,
        "compare",
        run_compare,
        help="two leg designs: change in propulsive area and maximum-speed estimate",
    )
    p.add_argument("--leg", default="front", help="design A: front, rear, or a leg JSON file")
    p.add_argument("--other", default=None, help="design B as a leg (else A with --variant)")
    p.add_argument(
        "--variant",
        action="append",
        default=[],
        help="link:INDEX:DELTA, mass:KG[:AT], gear:RATIO or friction:MU (repeatable)",
    )
    p.add_argument("--velocity", type=float, default=2.0, help="shoulder speed [m/s]")
    p.add_argument("--configs", type=int, default=400, help="workspace configurations")
    p.add_argument("--out", default=".", help="output directory")
    p.add_argument("--format", choices=("png", "svg"), default="png")
    p.add_argument("--no-progress", action="store_true")


def _figure_and_csv(args: argparse.Namespace, stem: str) -> tuple[Path, Path]:
    """The paths of the figure (``--format``) and the CSV named ``stem`` in ``--out``."""
    out = Path(args.out)
    return out / f"{stem}.{args.format}", out / f"{stem}.csv"


@_reports_bad_input
def run_envelope(args: argparse.Namespace) -> int:
    """Print one SDFE's points (or the stride's envelope summary) and optionally plot it."""
    from .. import forcemap as fmod

    leg = load_leg(args.leg)
    if args.friction is not None:
        leg = leg.replace(friction=args.friction)
    if args.limits is not None:
        leg = leg.replace(torque_limits=tuple(args.limits))
    if args.x is not None:
        env = leg.envelope(args.x, args.height, args.velocity)
        for name in ("F_zf", "F_za", "F_10", "F_01"):
            val = getattr(env, name)
            print(f"{name:5s} = ({val[0]:10.3f}, {val[1]:10.3f}) N")
        print(f"area  = {env.area():.6g} N^2")
        if args.plot:
            from ..plot import plot_sdfe

            plot_sdfe(
                env,
                args.plot,
                title=f"SDFE at x = {args.x} m, h = {args.height} m, v = {args.velocity}",
            )
            print(f"wrote {args.plot}")
        return 0
    envs = fmod.stride_envelopes(leg, args.height, args.velocity, n=args.n)
    lo, hi = fmod.fx_extent(envs, 500.0)
    print(f"{len(envs)} states along the stride at h = {args.height} m, v = {args.velocity}")
    print(
        f"cone spread {math.degrees(fmod.cone_spread(envs)):.1f} deg; "
        f"F_bx range at F_by = 500 N: [{lo:.1f}, {hi:.1f}] N"
    )
    if args.plot:
        from ..plot import plot_stride_envelopes

        plot_stride_envelopes(leg, args.height, args.velocity, args.plot, n=args.n)
        print(f"wrote {args.plot}")
    return 0


@_reports_bad_input
def run_forcemap(args: argparse.Namespace) -> int:
    """Compute the weighted force map, print its metrics, optionally plot it."""
    from ..forcemap import force_map, max_speed

    leg = load_leg(args.leg)
    limits = tuple(args.limits) if args.limits is not None else None
    fm = force_map(
        leg,
        args.velocity,
        grid=tuple(args.grid),
        n_configs=args.configs,
        limits=limits,
        friction=args.friction,
        height=args.height,
    )
    metrics: dict[str, Any] = fm.metrics()
    if args.max_speed:
        metrics["max_speed_estimate"] = max_speed(
            leg,
            n_configs=args.configs,
            limits=limits,
            friction=args.friction,
            shoulder=fm.shoulder,
        )
    if args.json:
        print_json(metrics)
    else:
        for k, v in metrics.items():
            print(f"{k:20s} {v:.6g}")
    if args.plot:
        from ..plot import plot_force_map

        plot_force_map(fm, args.plot)
        print(f"wrote {args.plot}")
    return 0


@_reports_bad_input
def run_study(args: argparse.Namespace) -> int:
    """Run a height or speed sweep (``<kind>_sweep.csv`` and the figure into ``--out``) or the
    MPC study (:func:`strideplan.cli.mpc.run`)."""
    from ..studies import height_sweep, speed_sweep

    if args.kind == "mpc":
        return mpc_cli.run(args)
    given = [k for k, unset in mpc_cli.MPC_ONLY.items() if getattr(args, k) != unset]
    if given:
        opts = ", ".join("--" + k for k in given)
        raise StrideplanError(f"{opts}: options of study mpc, not of study {args.kind}")

    leg = load_leg(args.leg)
    fig, csv_path = _figure_and_csv(args, f"{args.kind}_sweep")
    if args.kind == "height":
        sweep = functools.partial(height_sweep, leg, args.heights, velocity=args.velocity)
    else:
        sweep = functools.partial(speed_sweep, leg, args.velocities, height=args.height)
    st = sweep(figure_path=fig, csv_path=csv_path, progress=not args.no_progress)
    print(f"{len(st.rows)} rows; wrote {csv_path} and {fig}")
    return 0


@_reports_bad_input
def run_compare(args: argparse.Namespace) -> int:
    """Compare design A with design B (``--other`` or A with ``--variant``s)."""
    from ..studies import compare_designs

    a = load_leg(args.leg)
    b = load_leg(args.other) if args.other else a
    for spec in args.variant:
        b = apply_variant(b, spec)
    if b is a:
        raise StrideplanError("give --other or at least one --variant")
    fig, csv_path = _figure_and_csv(args, "compare")
    st = compare_designs(
        a,
        b,
        velocity=args.velocity,
        n_configs=args.configs,
        figure_path=fig,
        csv_path=csv_path,
        progress=not args.no_progress,
    )
    ra, rb, rel = st.rows[0], st.rows[1], st.rows[3]
    for key in ("propulsive_area", "envelope_area", "Fby_max", "max_speed_estimate"):
        print(f"{key:20s} {ra[key]:12.6g} -> {rb[key]:12.6g}  ({100 * rel[key]:+.2f} %)")
    print(f"wrote {csv_path} and {fig}")
    return 0
