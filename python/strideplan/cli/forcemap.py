"""``strideplan forcemap``: the weighted force map of a leg and its metrics (thesis 5.1).

Prints the envelope and propulsive areas, F_by,max, the stance time and the vertical impulse
estimate, each with its unit (or ``--json``); ``--max-speed`` adds the speed at which the
propulsive area vanishes.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..errors import StrideplanError
from ..forcemap import DEFAULT_GRID, METRIC_UNITS
from .common import (
    FIGURE_HELP,
    add_list_option,
    add_verb,
    check_figure,
    finite_float,
    load_leg,
    note,
    print_json,
)
from .legs import (
    add_leg_options,
    add_size_options,
    add_velocity_option,
    check_map_size,
    reports_bad_input,
    speed,
    torque_limits,
)

__all__ = ["add_parser", "run"]

#: Metrics that count things: integers in the output.
_COUNTS = ("n_configs", "max_count")


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``forcemap`` verb."""
    p = add_verb(
        subparsers,
        "forcemap",
        run,
        help="weighted force map over the workspace and its metrics",
        description="""\
The weighted force map of a leg at a speed (thesis 5.1): for every body force of an NX x NY
grid, how many of about --configs workspace configurations can produce it. Printed, with
units: the speed [m/s], the configurations used (n_configs), the envelope area and its
propulsive part (F_bx > 0, F_by > 0; propulsive_area_any: F_bx > 0 at any F_by) [N^2], the
largest vertical force at F_bx = 0 (Fby_max) [N], the stance time of a stride at --height
[s], the vertical impulse estimate (2/3) F_by,max t_s [N s] and the largest count of one
force (max_count); with --max-speed also the speed at which the propulsive area vanishes
[m/s].""",
    )
    add_leg_options(p)
    add_velocity_option(p)
    add_list_option(
        p,
        "--grid",
        count=2,
        integer=True,
        default=list(DEFAULT_GRID),
        metavar="NX,NY",
        help="force grid points along F_bx and F_by",
    )
    p.add_argument("--configs", type=int, default=400, help="about this many configurations")
    p.add_argument(
        "--height",
        type=finite_float,
        default=0.45,
        help="stride height [m] whose stance time the impulse estimate uses",
    )
    p.add_argument("--max-speed", action="store_true", help="also estimate the maximum speed")
    p.add_argument("--plot", default=None, help=f"save the map {FIGURE_HELP}")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON on stdout alone")
    add_size_options(p)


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


@reports_bad_input("forcemap")
def run(args: argparse.Namespace) -> int:
    """Compute the weighted force map, print its metrics, optionally plot it."""
    from ..forcemap import force_map, max_speed

    plot = check_figure(args.plot)
    v = speed(args.velocity)
    grid = (int(args.grid[0]), int(args.grid[1]))
    check_map_size(args, grid)
    leg = load_leg(args.leg)
    limits = torque_limits(args)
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
    for key in _COUNTS:
        if key in metrics:
            metrics[key] = int(metrics[key])
    if args.json:
        print_json(metrics)
    else:
        for k, val in metrics.items():
            shown = str(val) if isinstance(val, int) else f"{val:.6g}"
            print(f"{k:20s} {shown} {METRIC_UNITS.get(k, '')}".rstrip())
    if plot is not None:
        from ..plot import plot_force_map

        plot_force_map(fm, plot)
        note(args, f"wrote {plot}")
    return 0
