"""``strideplan study top-speed``: both top-speed criteria for one or more legs (docs/top-speed.md).

Runs :func:`strideplan.topspeed.top_speed_study`: the force-map criterion of thesis 5.1 (over the
workspace with and without the support rule, and over one stride) and the planner's (the highest
speed at which the planner delivers the gait's weight-supporting stance), the latter with the
peak torque limits and with the supply limit of ``--bus-voltage`` (one column per
``--winding-temp``, the windings' resistance at that temperature). Prints the Markdown table (or
``--json``) and writes ``--csv``. The gait options are those of ``study mpc``.

``--free-gait`` instead frees the gait (:func:`strideplan.topspeed.free_gait_top_speed`): for each
leg, with the peak torques alone and with the ``--bus-voltage`` supply, the windings cold
(23.6 C) and at each ``--winding-temp`` (default: the gallop's steady temperature), the top speed
over ``--frequencies`` and ``--stance-lengths`` and the gait that reaches it, beside the fixed
gait's.
"""

from __future__ import annotations

import argparse
import functools
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import StrideplanError
from ..common import (
    add_list_option,
    add_verb,
    check_output_file,
    finite_float,
    load_leg,
    print_json,
)
from ..legs import reports_bad_input
from .mpc import add_gait_options, gait_from_args

if TYPE_CHECKING:
    from ...leg import Leg
    from ...profiles import MpcGait
    from ...topspeed import PlannerFactory

__all__ = ["add_parser", "gallop_winding_temperature", "run", "winding_temperature"]


def gallop_winding_temperature() -> float:
    """The thermal model's steady winding temperature under the thesis's gallop [deg C]: the
    HT05001 running the gallop's current (69.5 A half sines, 65 ms of each 390 ms stride) from
    23.6 C, its resistance rising with temperature (113.3 C, docs/thermal.md)."""
    from ...thermal import MotorThermal, gallop_current

    return MotorThermal.ht05001().steady_temperature(gallop_current())


def winding_temperature(value: float) -> float:
    """``value`` checked as a ``--winding-temp`` [deg C]: -50 to 155 C (the insulation class F
    limit of the HT05001)."""
    from ...supply import WINDING_TEMPERATURE_MAX, WINDING_TEMPERATURE_MIN

    if not WINDING_TEMPERATURE_MIN <= value <= WINDING_TEMPERATURE_MAX:
        raise StrideplanError(
            f"--winding-temp must lie in {WINDING_TEMPERATURE_MIN:g} to "
            f"{WINDING_TEMPERATURE_MAX:g} C (155 C: the windings' insulation class F limit), "
            f"got {value:g}"
        )
    return value


def _winding_temperatures(text: str) -> list[float]:
    """``--winding-temp``'s list: numbers [deg C] or ``gallop``, comma separated."""
    out: list[float] = []
    for part in text.replace(",", " ").split():
        if part == "gallop":
            out.append(gallop_winding_temperature())
            continue
        try:
            value = float(part)
        except ValueError:
            raise StrideplanError(
                f"--winding-temp takes temperatures [C] or 'gallop', got {part!r}"
            ) from None
        out.append(winding_temperature(value))
    if not out:
        raise StrideplanError("--winding-temp: give at least one temperature [C] or 'gallop'")
    return out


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
and with the supply limit of --bus-voltage, the windings at each --winding-temp (their
resistance from the 0.791 ohm at 23.6 C by copper's 0.00393 /K). Prints a Markdown table
(or --json); --csv writes the rows.""",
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
        "--winding-temp",
        default=None,
        metavar="T,T,...",
        help="winding temperatures [C] of the supply-limited variant, one column each, -50 to "
        "155 (class F); 'gallop': the thermal model's steady gallop temperature, 113.3 C "
        "(default: 23.6 C, the 0.791 ohm as measured)",
    )
    p.add_argument(
        "--scaled-inertia",
        action="store_true",
        help="add a row per leg with the N^2-scaled rotor inertia at the geared joints "
        "(5.8^2 * 2.2e-4 = 7.4e-3 kg m^2 instead of the thesis's 9.9e-4)",
    )
    p.add_argument(
        "--free-gait",
        action="store_true",
        help="free the gait: the planner's top speed over --frequencies and --stance-lengths, "
        "each swing at least 0.12 s + 0.015 s^2/m v (docs/top-speed.md), with the peak torques "
        "and with the supply cold and at each --winding-temp (default: gallop), and the gait "
        "found (--frequency and --stance-length are then the fixed gait beside it)",
    )
    add_list_option(
        p,
        "--frequencies",
        default=None,
        metavar="F,F,...",
        help="stride frequencies of --free-gait [Hz] (default 1.5 to 5 every 0.125)",
    )
    add_list_option(
        p,
        "--stance-lengths",
        default=None,
        metavar="L,L,...",
        help="stance lengths of --free-gait [m] (default every 0.025 from 0.10 to the reach)",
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
    variants: dict[str, PlannerFactory] = {
        "peak": lambda leg: peak_torque_planner(leg, height=h),
    }
    temps: list[float | None] = (
        [None] if args.winding_temp is None else list(_winding_temperatures(args.winding_temp))
    )
    for temp in temps:
        name = f"supply_{volts:g}V" + ("" if temp is None else f"_{temp:.1f}C")
        variants[name] = functools.partial(
            supply_planner, bus_voltage=volts, height=h, winding_temperature=temp
        )
    if args.free_gait:
        if args.winding_temp is None:
            temps.append(gallop_winding_temperature())
        supplies: dict[str, PlannerFactory] = {
            _case(volts, t): functools.partial(
                supply_planner, bus_voltage=volts, height=h, winding_temperature=t
            )
            for t in temps
        }
        cases = {"peak torques": variants["peak"], **supplies}
        return _free_gait(args, legs, cases, gait, csv_path)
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


def _case(volts: float, temp: float | None) -> str:
    """The name of a supply-limited case: its bus voltage and winding temperature."""
    return f"{volts:g} V, {23.6 if temp is None else temp:.1f} C"


def _free_gait(
    args: argparse.Namespace,
    legs: list[Leg],
    cases: dict[str, PlannerFactory],
    gait: MpcGait,
    csv_path: Path | None,
) -> int:
    """``--free-gait``: the free-gait top speed of each leg and case, its gait, and the fixed
    gait's top speed; a Markdown table (or ``--json``) and ``--csv``."""
    from ...outputs import write_csv
    from ...topspeed import DEFAULT_FREQUENCIES, free_gait_top_speed, planner_top_speed

    freqs = DEFAULT_FREQUENCIES if args.frequencies is None else args.frequencies
    rows: list[dict[str, Any]] = []
    for leg in legs:
        for case, make in cases.items():
            table, planner = make(leg)
            fixed = planner_top_speed(table, planner, height=args.height, gait=gait, step=args.step)
            res = free_gait_top_speed(
                table,
                planner,
                height=args.height,
                gait=gait,
                frequencies=freqs,
                stance_lengths=args.stance_lengths,
                step=args.step,
            )
            rows.append(
                {"leg": leg.name, "case": case, "fixed_gait_speed": fixed.speed, **res.row()}
            )
    if csv_path is not None:
        write_csv(rows, csv_path)
    if args.json:
        print_json({"height": args.height, "rows": rows})
        return 0
    print(
        f"| leg, limits | fixed gait ({gait.stride_frequency:g} Hz, {gait.stance_length:g} m) "
        "[m/s] | free gait [m/s] | f [Hz] | L [m] | duty factor | stance [ms] | swing [ms] "
        "| shortest swing allowed [ms] |"
    )
    print("|---" * 9 + "|")
    for r in rows:
        top = f"{r['speed']:.2f}" if not r["limited_by_table"] else f">= {r['speed']:.2f}"
        print(
            f"| {r['leg']}, {r['case']} | {r['fixed_gait_speed']:.2f} | {top} "
            f"| {r['stride_frequency']:g} | {r['stance_length']:.2f} | {r['duty_factor']:.3f} "
            f"| {1e3 * r['stance_time']:.1f} | {1e3 * r['swing_time']:.1f} "
            f"| {1e3 * r['swing_time_min']:.1f} |"
        )
    if csv_path is not None:
        print(f"wrote CSV {csv_path}")
    return 0
