"""``strideplan study voltage``: the bus voltage the gallop's planned stride needs over speed.

Runs :func:`strideplan.voltage.voltage_study` (docs/supply.md): per speed the planner's stride
for the thesis's gallop without a supply limit, the lowest bus voltage that stride needs, and
whether the planner with the supply at ``--bus-voltage`` still finds a stride, the windings at
``--winding-temp`` (default: the 0.791 ohm as measured, 23.6 C). Writes ``voltage_study.csv`` and
``voltage_study.<format>`` into ``--out``.
"""

from __future__ import annotations

import argparse
import math

from ...errors import StrideplanError
from ..common import (
    add_list_option,
    add_verb,
    finite_float,
    load_leg,
    print_json,
)
from ..legs import add_figure_and_csv_options, figure_and_csv, reports_bad_input
from .top_speed import winding_temperature

__all__ = ["add_parser", "run"]


def add_parser(kinds: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``study voltage``."""
    p = add_verb(
        kinds,
        "voltage",
        run,
        help="the bus voltage the gallop's planned stride needs over speed",
        description="""\
The bus voltage [V] the thesis's gallop needs over speed: per speed the planner's stride
without a supply limit, the lowest bus voltage that stride needs (back-EMF and winding
drop), and whether the planner with the supply at --bus-voltage still finds a stride.
Front and rear legs (their drives). --winding-temp sets the windings' temperature: their
resistance follows copper's coefficient (0.00393 /K) from the 0.791 ohm at 23.6 C. Writes voltage_study.csv and voltage_study.<format>
into --out (existing files are replaced) and prints a summary (or --json).""",
    )
    p.add_argument("--leg", default="front", help="front or rear")
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height [m]")
    add_list_option(
        p,
        "--speeds",
        default=None,
        metavar="V,V,...",
        help="speeds [m/s], in (0, 15] (default: 1 to 8 m/s in 0.25 m/s steps)",
    )
    p.add_argument(
        "--bus-voltage",
        type=finite_float,
        default=48.0,
        help="supply voltage to mark and plan with [V]",
    )
    p.add_argument(
        "--winding-temp",
        type=finite_float,
        default=None,
        metavar="T",
        help="both windings' temperature [C], -50 to 155 (class F) "
        "(default: 23.6 C, the 0.791 ohm as measured)",
    )
    add_figure_and_csv_options(p, "print the rows as JSON", progress=False)


@reports_bad_input("study voltage")
def run(args: argparse.Namespace) -> int:
    """Run ``strideplan study voltage``: the CSV and the figure into ``--out``."""
    bus = float(args.bus_voltage)
    if not bus > 0:
        raise StrideplanError(f"--bus-voltage must be a voltage > 0 V, got {bus:g}")
    if args.winding_temp is not None:
        winding_temperature(args.winding_temp)
    fig, csv_path = figure_and_csv(args, "voltage_study")
    from ...voltage import DEFAULT_SPEEDS, voltage_study

    speeds = DEFAULT_SPEEDS if args.speeds is None else tuple(float(v) for v in args.speeds)
    for v in speeds:
        if not (math.isfinite(v) and 0 < v <= 15.0):
            raise StrideplanError(f"--speeds must lie in (0, 15] m/s, got {v:g}")
    leg = load_leg(args.leg)
    if leg.name not in ("front", "rear"):
        raise StrideplanError("study voltage knows the drives of the front and rear legs only")
    temp = args.winding_temp
    st = voltage_study(
        leg,
        speeds,
        height=args.height,
        bus_voltage=bus,
        figure_path=fig,
        csv_path=csv_path,
        winding_temperature=temp,
    )
    if args.json:
        print_json(
            {
                "bus_voltage": bus,
                "winding_temperature": temp,
                "rows": st.rows,
                "csv": str(csv_path),
                "figure": str(fig),
            }
        )
        return 0
    need = [r["v_required"] for r in st.rows if r["feasible"]]
    short = [r["velocity"] for r in st.rows if not r["feasible_at_bus"]]
    span = f"{min(need):.1f} to {max(need):.1f} V" if need else "none (no feasible stride)"
    at = "" if temp is None else f" with the windings at {temp:g} C"
    print(
        f"{len(st.rows)} speeds{at}; required bus voltage {span}; "
        f"no stride at {bus:g} V at {len(short)} speeds"
        + (f" (from {min(short):g} m/s)" if short else "")
        + f"; wrote {csv_path} and {fig}"
    )
    return 0
