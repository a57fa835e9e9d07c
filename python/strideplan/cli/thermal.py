"""``strideplan thermal``: gallop RMS current, dissipation, time to the limit, thermal torque limits."""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..errors import ThermalInputError
from ..thermal import MotorThermal, gallop_current, half_sine_rms
from .common import FIGURE_HELP, add_verb, check_figure, exit_2_on, finite_float, note, print_json

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``thermal`` verb."""
    p = add_verb(
        subparsers,
        "thermal",
        run,
        help="motor thermal model: gallop RMS current, time to the limit, torque limits",
        description="""\
The motor thermal model of thesis 4.1 (one time constant: heat capacity C, dissipation
factor H, winding resistance R; defaults: the HT05001 motor, insulation class F) for a
gallop's current, a half sine of --peak amperes for --contact seconds every --stride
seconds. Printed: the RMS current [A], the mean dissipation [W], the steady-state
temperature [C], the time to the winding limit from --t-start [s], the continuous current
[A], and the shoulder and knee torque limits [N m] that reach the limit after --run-time.""",
    )
    p.add_argument(
        "--peak", type=finite_float, default=69.5, help="half-sine current amplitude [A]"
    )
    p.add_argument(
        "--contact", type=finite_float, default=0.065, help="contact time per stride [s]"
    )
    p.add_argument("--stride", type=finite_float, default=0.390, help="stride period [s]")
    p.add_argument(
        "--t-start", type=finite_float, default=23.6, help="starting winding temperature [C]"
    )
    p.add_argument(
        "--t-limit", type=finite_float, default=155.0, help="winding limit [C] (class F)"
    )
    p.add_argument("--t-ambient", type=finite_float, default=23.6, help="ambient temperature [C]")
    p.add_argument(
        "--run-time", type=finite_float, default=300.0, help="run time for torque limits [s]"
    )
    p.add_argument(
        "--duty", type=finite_float, default=None, help="duty cycle (default: contact / stride)"
    )
    p.add_argument("--C", dest="C", type=finite_float, default=170.7, help="heat capacity [J/K]")
    p.add_argument(
        "--H", dest="H", type=finite_float, default=4.802, help="dissipation factor [W/K]"
    )
    p.add_argument(
        "--R", dest="R", type=finite_float, default=0.791, help="winding resistance [ohm]"
    )
    p.add_argument("--plot", default=None, help=f"save a temperature-vs-time figure {FIGURE_HELP}")
    p.add_argument("--duration", type=finite_float, default=300.0, help="plotted run length [s]")
    p.add_argument(
        "--json",
        action="store_true",
        help="print the summary as JSON on stdout alone (times to the limit: null for never)",
    )


def _fmt_time(t: float) -> str:
    return "never (steady state below the limit)" if math.isinf(t) else f"{t:.1f} s"


@exit_2_on(ThermalInputError, verb="thermal")
def run(args: argparse.Namespace) -> int:
    """Print the thermal summary; return 0, or 2 on bad input."""
    plot = check_figure(args.plot)
    m = MotorThermal.ht05001(
        C=args.C, H=args.H, R=args.R, T_ambient=args.t_ambient, T_limit=args.t_limit
    )
    knee = MotorThermal.ht05001_knee(
        C=args.C, H=args.H, R=args.R, T_ambient=args.t_ambient, T_limit=args.t_limit
    )
    g = gallop_current(args.peak, args.contact, args.stride, dt=1e-3)
    duty = args.contact / args.stride if args.duty is None else args.duty
    rms = half_sine_rms(args.peak, args.contact, args.stride)
    p = rms * rms * m.R
    th_ss = m.T_ambient + p / m.H
    times = {
        "mean_dissipation": m.time_to_limit(p, args.t_start),
        "exact": m.time_to_limit_profile(g, args.t_start, method="simulate"),
        "copper_tempco": m.time_to_limit(p, args.t_start, tempco=True),
    }
    limits = {
        name: motor.torque_limits(
            duty, args.run_time, args.t_start, method="simulate", stride=args.stride
        )
        for name, motor in (("shoulder", m), ("knee", knee))
    }
    if args.json:
        print_json(
            {
                "motor": {"name": m.name, "C": m.C, "H": m.H, "R": m.R, "tau": m.tau},
                "rms_current": rms,
                "mean_dissipation": p,
                "steady_state": th_ss,
                "t_limit": m.T_limit,
                "t_start": args.t_start,
                "time_to_limit": {k: None if math.isinf(v) else v for k, v in times.items()},
                "continuous_current": m.continuous_current(),
                "duty": duty,
                "run_time": args.run_time,
                "torque_limits": {
                    name: {
                        "torque": lim.torque,
                        "peak_current": lim.peak_current,
                        "rms_current": lim.rms_current,
                        "power": lim.power,
                        "limited_by": lim.limited_by,
                    }
                    for name, lim in limits.items()
                },
            }
        )
    else:
        _print_summary(args, m, rms, p, th_ss, times, duty, limits)
    if plot is not None:
        from ..plot.thermal import plot_run

        out = plot_run(m, g, args.duration, plot, args.t_start)
        note(args, f"figure: {out}")
    return 0


def _print_summary(
    args: argparse.Namespace,
    m: MotorThermal,
    rms: float,
    p: float,
    th_ss: float,
    times: dict[str, float],
    duty: float,
    limits: dict[str, Any],
) -> None:
    print(f"motor {m.name}: C = {m.C:g} J/K, H = {m.H:g} W/K, tau = {m.tau:.1f} s, R = {m.R:g} ohm")
    print(
        f"gallop: {args.peak:g} A half sine, {1e3 * args.contact:g} ms of {1e3 * args.stride:g} ms"
    )
    print(f"  RMS current        {rms:.2f} A")
    print(f"  mean dissipation   {p:.1f} W")
    print(f"  steady state       {th_ss:.1f} C (limit {m.T_limit:g} C)")
    labels = {
        "mean_dissipation": "mean dissipation",
        "exact": "exact (ripple)",
        "copper_tempco": "with copper tempco",
    }
    for key, t in times.items():
        print(f"  time to limit from {args.t_start:g} C, {labels[key]}: {_fmt_time(t)}")
    print(f"  continuous current (never reaches limit): {m.continuous_current():.1f} A")
    print(
        f"thermal torque limits for duty {duty:.3f}, {args.run_time:g} s from "
        f"{args.t_start:g} C (half sine, exact):"
    )
    for name, lim in limits.items():
        print(
            f"  {name:8s} {lim.torque:7.2f} N m  (peak {lim.peak_current:.1f} A, "
            f"RMS {lim.rms_current:.1f} A, {lim.power:.0f} W, {lim.limited_by})"
        )
