"""``strideplan tabulate``: the offline step, a leg's SDFE coefficient sets into a ``.sptable``.

Tabulates the four SDFE points of a leg over shoulder heights and positions (thesis 5.2.2); the
table answers any speed in the range of ``--velocities`` exactly.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..errors import StrideplanError
from .common import add_verb, load_leg

__all__ = ["add_parser", "run"]


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas, got {text!r}"
        ) from None


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``tabulate`` verb."""
    p = add_verb(
        subparsers,
        "tabulate",
        run,
        help="tabulate a leg's SDFE coefficient sets into a .sptable (the offline step)",
        description="Tabulate the four SDFE points of a leg over shoulder heights and positions "
        "(thesis 5.2.2). The table answers any speed in [min, max] of --velocities exactly.",
        formatter_class=argparse.HelpFormatter,
    )
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    p.add_argument(
        "--heights",
        type=_floats,
        default=[0.35, 0.375, 0.40, 0.425, 0.45, 0.475, 0.50],
        help="shoulder heights [m], comma separated",
    )
    p.add_argument(
        "--velocities",
        type=_floats,
        default=[0.0, 15.0],
        help="speed range [m/s] (min and max of the list)",
    )
    p.add_argument(
        "--x",
        type=_floats,
        default=[-0.30, 0.30, 50],
        metavar="START,STOP,COUNT",
        help="position grid np.linspace(START, STOP, COUNT) [m]",
    )
    p.add_argument(
        "--limits",
        type=_floats,
        default=None,
        metavar="TS,TK",
        help="actuator torque limits [N m] (default: the leg's peak limits)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="output .sptable path")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def run(args: argparse.Namespace) -> int:
    """Tabulate and save the table; bad input raises :class:`StrideplanError`."""
    from ..tabulate import tabulate

    if len(args.x) != 3 or args.x[2] != int(args.x[2]) or args.x[2] < 2:
        raise StrideplanError("--x takes START,STOP,COUNT with an integer COUNT >= 2")
    leg = load_leg(args.leg)
    x = np.linspace(args.x[0], args.x[1], int(args.x[2]))
    if args.limits and len(args.limits) != 2:
        raise StrideplanError("--limits takes two values: TS,TK")
    limits = (args.limits[0], args.limits[1]) if args.limits else None
    table = tabulate(
        leg,
        heights=args.heights,
        velocities=args.velocities,
        x=x,
        limits=limits,
        progress=not args.no_progress,
    )
    path = table.save(args.output)
    print(f"wrote {path} ({path.stat().st_size} bytes): {table}")
    return 0
