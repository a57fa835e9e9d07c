"""Shared by the leg design verbs (``envelope``, ``forcemap``, ``compare``, ``study``): the leg
and speed options, size limits of the force maps, the figure-and-CSV outputs (their options, paths and report) and the check that a
shoulder height has a stance.

Legs: ``--leg front`` / ``--leg rear`` (the presets) or a JSON file written by ``Leg.to_dict``.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import StrideplanError
from ..leg import Leg
from .common import (
    DEFAULT_VELOCITY,
    Run,
    add_list_option,
    check_folder,
    check_size,
    exit_2_on,
    finite_float,
    json_safe,
    load_leg,
    note,
    print_json,
    require_figures,
)

__all__ = [
    "MAX_CONFIGS",
    "MAX_GRID_CELLS",
    "MAX_STATES",
    "add_figure_and_csv_options",
    "add_leg_options",
    "add_size_options",
    "add_velocity_option",
    "check_map_size",
    "check_stride_height",
    "figure_and_csv",
    "leg_with_overrides",
    "report_rows",
    "reports_bad_input",
    "speed",
    "torque_limits",
]

#: Most cells of a force-map grid (NX x NY) unless --max-cells says otherwise (default 500 x 500).
MAX_GRID_CELLS = 4_000_000
#: Most workspace configurations unless --max-configs says otherwise.
MAX_CONFIGS = 100_000
#: Most states along a stride.
MAX_STATES = 10_000


def reports_bad_input(verb: str) -> Callable[[Run], Run]:
    """Bad input of these verbs: a library error or a value numpy or a leg file rejects."""
    return exit_2_on(StrideplanError, ValueError, verb=verb)


def add_leg_options(p: argparse.ArgumentParser) -> None:
    """``--leg``, ``--friction`` and ``--limits``."""
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    p.add_argument(
        "--friction",
        type=finite_float,
        default=None,
        help="foot friction coefficient (default: the leg's)",
    )
    add_list_option(
        p,
        "--limits",
        count=2,
        default=None,
        metavar="TS,TK",
        help="actuator torque limits shoulder,knee [N m] (default: the leg's peak limits)",
    )


def add_velocity_option(
    p: argparse.ArgumentParser, what: str = "shoulder speed v", bound: str = "> 0"
) -> None:
    """``--velocity``, default the thesis's 5 m/s."""
    p.add_argument(
        "--velocity",
        type=finite_float,
        default=DEFAULT_VELOCITY,
        help=f"{what} [m/s], {bound} (default: 5 m/s, the thesis's demand case)",
    )


def add_size_options(p: argparse.ArgumentParser, *, grid: bool = True) -> None:
    """``--max-cells`` (with ``grid``) and ``--max-configs``."""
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


def add_figure_and_csv_options(
    p: argparse.ArgumentParser,
    json_help: str = "print the rows as JSON on stdout alone (the CSV's)",
    *,
    progress: bool = True,
) -> None:
    """``--out`` and ``--format`` (read by :func:`figure_and_csv`), ``--json`` (``json_help``)
    and, for a verb with a progress bar, ``--no-progress``."""
    p.add_argument("--out", default=".", help="existing output folder")
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png", help="figure type")
    p.add_argument("--json", action="store_true", help=json_help)
    if progress:
        p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def report_rows(
    args: argparse.Namespace, rows: list[dict[str, float]], csv: Path, fig: Path
) -> None:
    """Print a study's rows as JSON (``--json``), or their count; then the files written."""
    if args.json:
        print_json(json_safe({"rows": rows, "csv": str(csv), "figure": str(fig)}))
    note(args, f"{len(rows)} rows; wrote {csv} and {fig}")


def figure_and_csv(args: argparse.Namespace, stem: str) -> tuple[Path, Path]:
    """The paths of the figure (``--format``) and the CSV named ``stem`` in ``--out``, checked
    before the work (the folder exists, matplotlib is installed)."""
    out = check_folder(args.out)
    require_figures(f"the figure {stem}.{args.format}")
    return out / f"{stem}.{args.format}", out / f"{stem}.csv"


def speed(value: float, option: str = "--velocity", *, allow_zero: bool = False) -> float:
    """``value`` checked as a speed > 0 m/s (``>= 0`` with ``allow_zero``)."""
    if not (math.isfinite(value) and (value > 0 or (allow_zero and value == 0))):
        bound = ">=" if allow_zero else ">"
        raise StrideplanError(f"{option} must be a speed {bound} 0 m/s, got {value:g}")
    return value


def torque_limits(args: argparse.Namespace) -> tuple[float, float] | None:
    """``--limits`` checked: two torque limits > 0 [N m], or None."""
    if args.limits is None:
        return None
    if min(args.limits) <= 0:
        raise StrideplanError("--limits takes two torque limits TS,TK > 0 [N m]")
    return (float(args.limits[0]), float(args.limits[1]))


def leg_with_overrides(args: argparse.Namespace) -> Leg:
    """``--leg`` with ``--friction`` and ``--limits`` applied."""
    leg = load_leg(args.leg)
    if args.friction is not None:
        if not args.friction > 0:
            raise StrideplanError(f"--friction must be > 0, got {args.friction:g}")
        leg = leg.replace(friction=args.friction)
    limits = torque_limits(args)
    if limits is not None:
        leg = leg.replace(torque_limits=limits)
    return leg


def check_map_size(args: argparse.Namespace, grid: tuple[int, int] | None) -> None:
    """Refuse force maps over the size limits (``--max-configs``, ``--max-cells``)."""
    if not args.configs >= 1:
        raise StrideplanError(f"--configs must be >= 1, got {args.configs}")
    check_size("workspace configurations", args.configs, args.max_configs, "--max-configs")
    if grid is not None:
        if min(grid) < 2:
            raise StrideplanError(f"--grid needs NX, NY >= 2, got {grid[0]},{grid[1]}")
        check_size("force grid cells (NX x NY)", grid[0] * grid[1], args.max_cells, "--max-cells")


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
