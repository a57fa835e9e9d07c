"""``strideplan study voltage``: the bus voltage the gallop's planned stride needs over speed.

Runs :func:`strideplan.voltage.voltage_study` (docs/supply.md): per speed the planner's stride
for the thesis's gallop without a supply limit, the lowest bus voltage that stride needs, and
whether the planner with the supply at ``--bus-voltage`` still finds a stride. Writes
``voltage_study.csv`` and ``voltage_study.<format>`` into ``--out``. The options are registered
on the ``study`` verb (:mod:`strideplan.cli.forcemap`) in their own group.
"""

from __future__ import annotations

import argparse
import math

from ..errors import StrideplanError
from .common import check_folder, load_leg

__all__ = ["VOLTAGE_ONLY", "add_options", "run"]

#: Options (``dest``) of ``study voltage`` alone, with their unset values.
VOLTAGE_ONLY = {"bus_voltage": None}


def add_options(p: argparse.ArgumentParser) -> None:
    """Add the ``study voltage`` options to the ``study`` parser, in a group of their own."""
    grp = p.add_argument_group(
        "study voltage",
        "bus voltage the gallop needs over speed (also uses --leg, --height, --speeds, --out, "
        "--format; --speeds default 1 to 8 m/s in 0.25 m/s steps)",
    )
    grp.add_argument(
        "--bus-voltage",
        type=float,
        default=None,
        help="supply voltage to mark and plan with [V] (default 48)",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``strideplan study voltage``: the CSV and the figure into ``--out``."""
    from ..voltage import DEFAULT_SPEEDS, voltage_study

    bus = 48.0 if args.bus_voltage is None else float(args.bus_voltage)
    if not (math.isfinite(bus) and bus > 0):
        raise StrideplanError(f"--bus-voltage must be a voltage > 0 V, got {bus:g}")
    speeds = DEFAULT_SPEEDS if args.speeds is None else tuple(float(v) for v in args.speeds)
    for v in speeds:
        if not (math.isfinite(v) and 0 < v <= 15.0):
            raise StrideplanError(f"--speeds must lie in (0, 15] m/s, got {v:g}")
    leg = load_leg(args.leg)
    if leg.name not in ("front", "rear"):
        raise StrideplanError("study voltage knows the drives of the front and rear legs only")
    out = check_folder(args.out)
    fig, csv_path = out / f"voltage_study.{args.format}", out / "voltage_study.csv"
    st = voltage_study(
        leg, speeds, height=args.height, bus_voltage=bus, figure_path=fig, csv_path=csv_path
    )
    need = [r["v_required"] for r in st.rows if r["feasible"]]
    short = [r["velocity"] for r in st.rows if not r["feasible_at_bus"]]
    print(
        f"{len(st.rows)} speeds; required bus voltage {min(need):.1f} to {max(need):.1f} V; "
        f"no stride at {bus:g} V at {len(short)} speeds"
        + (f" (from {min(short):g} m/s)" if short else "")
        + f"; wrote {csv_path} and {fig}"
    )
    return 0
