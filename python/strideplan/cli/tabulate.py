"""``strideplan tabulate``: the offline step, a leg's SDFE coefficient sets into a ``.sptable``.

Tabulates the four SDFE points of a leg over shoulder heights and positions (thesis 5.2.2); the
table answers any speed in the range of ``--velocities`` exactly.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..errors import StrideplanError
from .common import (
    add_list_option,
    add_verb,
    check_output_file,
    check_size,
    keep_existing,
    load_leg,
    print_json,
    show_progress,
)
from .legs import torque_limits

__all__ = ["MAX_CELLS", "add_parser", "run"]


#: Most cells (heights x positions) a table may have unless --max-cells says otherwise: the
#: shipped tables have 350; a million cells is a 250 MB file that a planner must hold in memory.
MAX_CELLS = 100_000


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``tabulate`` verb."""
    p = add_verb(
        subparsers,
        "tabulate",
        run,
        help="tabulate a leg's force envelopes into a .sptable file (the offline step)",
        description="""\
Tabulate the four points of a leg's force envelope (SDFE: F_zf, F_za, F_10, F_01) over a
grid of shoulder heights and positions, for "strideplan plan" and the C++ planner. The
table answers any speed between the smallest and the largest of --velocities exactly.

Example: strideplan tabulate --leg front --x -0.3,0.3,50 -o front.sptable""",
    )
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    add_list_option(
        p,
        "--heights",
        default=[0.35, 0.375, 0.40, 0.425, 0.45, 0.475, 0.50],
        metavar="H,H,...",
        help="shoulder heights [m], comma separated, increasing",
    )
    add_list_option(
        p,
        "--velocities",
        default=[0.0, 15.0],
        metavar="V,V,...",
        help="speed range [m/s]: the table answers speeds from the smallest to the largest",
    )
    add_list_option(
        p,
        "--x",
        count=3,
        default=[-0.30, 0.30, 50],
        metavar="START,STOP,COUNT",
        help="shoulder positions [m] relative to the foot: COUNT equally spaced from START to "
        "STOP (negative: shoulder behind the foot; --x -0.3,0.3,50 or --x=-0.3,0.3,50)",
    )
    add_list_option(
        p,
        "--limits",
        count=2,
        default=None,
        metavar="TS,TK",
        help="actuator torque limits shoulder,knee [N m] (default: the leg's peak limits)",
    )
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        required=True,
        help="output .sptable path (the folder must exist; an existing file is kept unless "
        "--force: it is replaced only then, atomically)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an existing output file (written to a temporary file beside it, then "
        "renamed over it: an interrupted run leaves the old file intact)",
    )
    p.add_argument(
        "--max-cells",
        type=int,
        default=MAX_CELLS,
        help="refuse tables of more cells (heights x positions) than this",
    )
    p.add_argument(
        "--format-version",
        type=int,
        choices=(1, 2),
        default=1,
        help="table format: 1 (default), or 2 with the joint rates a supply limit needs "
        "(docs/supply.md)",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="hide the progress bar (drawn when tqdm is installed)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the written table's path, size and grid as JSON on stdout",
    )


def run(args: argparse.Namespace) -> int:
    """Tabulate and save the table; bad input raises :class:`StrideplanError`."""
    from ..tabulate import tabulate

    if args.x[2] != int(args.x[2]) or args.x[2] < 2:
        raise StrideplanError("--x takes START,STOP,COUNT with an integer COUNT >= 2")
    if not args.x[0] < args.x[1]:
        raise StrideplanError(f"--x needs START < STOP, got {args.x[0]:g} and {args.x[1]:g}")
    limits = torque_limits(args)
    n = int(args.x[2])
    check_size(
        "table cells (heights x positions)", len(args.heights) * n, args.max_cells, "--max-cells"
    )
    out = check_output_file(args.output)
    keep_existing(out, args.force, "-o")
    leg = load_leg(args.leg)
    x = np.linspace(args.x[0], args.x[1], n)
    table = tabulate(
        leg,
        heights=args.heights,
        velocities=args.velocities,
        x=x,
        limits=limits,
        progress=show_progress(args),
        format_version=args.format_version,
    )
    path = table.save(out)
    if args.json:
        print_json(
            {
                "path": str(path),
                "bytes": path.stat().st_size,
                "leg": leg.name,
                "format_version": table.format_version,
                "heights": [float(h) for h in table.heights],
                "x": {"start": float(x[0]), "stop": float(x[-1]), "count": n},
                "velocities": [table.v_min, table.v_max],
                "limits": [table.ts_max, table.tk_max],
                "valid_cells": int(np.count_nonzero(table.valid)),
                "cells": int(np.size(table.valid)),
            }
        )
    else:
        print(f"wrote {path} ({path.stat().st_size} bytes): {table}")
    return 0
