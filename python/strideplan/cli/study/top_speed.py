"""``strideplan study top-speed``: both top-speed criteria for one or more legs (docs/top-speed.md).

Runs :func:`strideplan.topspeed.top_speed_study`: the force-map criterion of thesis 5.1 (over the
workspace with and without the support rule, and over one stride) and the planner's (the highest
speed at which the planner delivers the gait's weight-supporting stance), the latter with the
peak torque limits and with the supply limit of ``--bus-voltage``. Prints the Markdown table (or
``--json``) and writes ``--csv``. The gait options are those of ``study mpc``.
"""

from __future__ import annotations

import argparse
import math

from ...errors import StrideplanError
from ..common import add_verb, check_output_file, finite_float, load_leg, print_json
from ..legs import reports_bad_input
from .mpc import add_gait_options, gait_from_args

__all__ = ["add_parser", "run"]


def add_parser(kinds: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``study top-speed``."""
    p = add_verb(
        kinds,
        "top-speed",
        run,
        help="the force-map and planner top-speed estimates of one or more legs",
        description="""\
Both top-speed criteria of one or more legs [m/s]: the force map's (the speed at which the
propulsive area vanishes, thesis 5.1: over the workspace with and without the support rule,
and over one stride) and the planner's (the highest speed at which the planner delivers the
gait's weight-supporting stance, scanned in --step increments), with the peak torque limits
and with the supply limit of --bus-voltage. Prints a Markdown table (or --json); --csv
writes the rows.""",
    )
    p.add_argument(
        "--leg",
        default="front",
        help="legs, comma separated: front, rear or JSON files of Leg.to_dict()",
    )
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height [m]")
    add_gait_options(p)
    p.add_argument(
        "--step", type=finite_float, default=0.25, help="speed step of the planner's scan [m/s]"
    )
    p.add_argument(
        "--bus-voltage",
        type=finite_float,
        default=48.0,
        help="supply voltage of the planner's supply-limited variant [V]",
    )
    p.add_argument(
        "--scaled-inertia",
        action="store_true",
        help="add a row per leg with the N^2-scaled rotor inertia at the geared joints "
        "(5.8^2 * 2.2e-4 = 7.4e-3 kg m^2 instead of the thesis's 9.9e-4)",
    )
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--csv", default=None, help="write the rows as CSV")


@reports_bad_input("study top-speed")
def run(args: argparse.Namespace) -> int:
    """Run ``strideplan study top-speed``: the table on stdout (or JSON) and the CSV."""
    from ...topspeed import (
        peak_torque_planner,
        scaled_drive_inertia,
        supply_planner,
        top_speed_study,
    )

    csv_path = None if args.csv is None else check_output_file(args.csv)
    if not args.step > 0:
        raise StrideplanError(f"--step must be > 0 m/s, got {args.step:g}")
    legs = [load_leg(name.strip()) for name in str(args.leg).split(",") if name.strip()]
    if not legs:
        raise StrideplanError("--leg: give at least one leg (front, rear or a JSON file)")
    if args.scaled_inertia:
        legs = [v for leg in legs for v in (leg, scaled_drive_inertia(leg))]
    gait = gait_from_args(args)
    volts = float(args.bus_voltage)
    if not volts > 0:
        raise StrideplanError(f"--bus-voltage must be a voltage > 0 V, got {volts:g}")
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
