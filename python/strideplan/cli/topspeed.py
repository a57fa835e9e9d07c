"""``strideplan study top-speed``: both top-speed criteria for one or more legs (docs/top-speed.md).

Runs :func:`strideplan.topspeed.top_speed_study`: the force-map criterion of thesis 5.1 (over the
workspace with and without the support rule, and over one stride) and the planner's (the highest
speed at which the planner delivers the gait's weight-supporting stance). Prints the Markdown
table (or ``--json``) and writes ``--csv``. The gait comes from the ``study mpc`` gait options
(``--mass``, ``--legs``, ``--frequency``, ``--stance-length``, ``--preload``); the options of
its own are registered on the ``study`` verb (:mod:`strideplan.cli.forcemap`) in their own group.
"""

from __future__ import annotations

import argparse
import math

from ..errors import StrideplanError
from .common import check_output_file, load_leg, print_json
from .mpc import gait_from_args

__all__ = ["add_options", "run"]


def add_options(p: argparse.ArgumentParser) -> None:
    """Add the ``study top-speed`` options to the ``study`` parser, in a group of their own."""
    grp = p.add_argument_group(
        "study top-speed",
        "both top-speed criteria (also uses --leg as a comma list, --height, the gait options "
        "of study mpc, --json and --csv; the planner's with and without the supply limit of "
        "--bus-voltage, default 48 V)",
    )
    grp.add_argument(
        "--step", type=float, default=0.25, help="speed step of the planner's scan [m/s]"
    )
    grp.add_argument(
        "--scaled-inertia",
        action="store_true",
        help="add a row per leg with the N^2-scaled rotor inertia at the geared joints "
        "(5.8^2 * 2.2e-4 = 7.4e-3 kg m^2 instead of the thesis's 9.9e-4)",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``strideplan study top-speed``: the table on stdout (or JSON) and the CSV."""
    from ..topspeed import (
        peak_torque_planner,
        scaled_drive_inertia,
        supply_planner,
        top_speed_study,
    )

    csv_path = None if args.csv is None else check_output_file(args.csv)
    if not (math.isfinite(args.step) and args.step > 0):
        raise StrideplanError(f"--step must be > 0 m/s, got {args.step:g}")
    legs = [load_leg(name.strip()) for name in str(args.leg).split(",") if name.strip()]
    if not legs:
        raise StrideplanError("--leg: give at least one leg (front, rear or a JSON file)")
    if args.scaled_inertia:
        legs = [v for leg in legs for v in (leg, scaled_drive_inertia(leg))]
    gait = gait_from_args(args)
    volts = 48.0 if args.bus_voltage is None else float(args.bus_voltage)
    if not (math.isfinite(volts) and volts > 0):
        raise StrideplanError(f"--bus-voltage must be a finite voltage > 0 V, got {volts:g}")
    h = args.height
    variants = {
        "peak": lambda leg: peak_torque_planner(leg, height=h),
        f"supply_{volts:g}V": lambda leg: supply_planner(leg, bus_voltage=volts, height=h),
    }
    study = top_speed_study(legs, variants=variants, height=h, gait=gait, step=args.step)
    if csv_path is not None:
        study.write_csv(csv_path)
    if args.json:
        # An infinite force-map speed (propulsion past the search range) is null in JSON.
        rows = [
            {k: None if isinstance(v, float) and math.isinf(v) else v for k, v in r.items()}
            for r in study.rows
        ]
        print_json({"height": study.height, "rows": rows})
    else:
        print(study.table())
        if csv_path is not None:
            print(f"wrote CSV {csv_path}")
    return 0
