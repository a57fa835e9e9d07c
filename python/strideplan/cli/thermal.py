"""``strideplan thermal``: gallop RMS current, dissipation, time to the limit, thermal torque limits."""

from __future__ import annotations

import argparse
import math

from ..errors import ThermalInputError
from ..thermal import MotorThermal, gallop_current, half_sine_rms
from .common import FIGURE_HELP, add_verb, check_figure, exit_2_on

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
    p.add_argument("--peak", type=float, default=69.5, help="half-sine current amplitude [A]")
    p.add_argument("--contact", type=float, default=0.065, help="contact time per stride [s]")
    p.add_argument("--stride", type=float, default=0.390, help="stride period [s]")
    p.add_argument("--t-start", type=float, default=23.6, help="starting winding temperature [C]")
    p.add_argument("--t-limit", type=float, default=155.0, help="winding limit [C] (class F)")
    p.add_argument("--t-ambient", type=float, default=23.6, help="ambient temperature [C]")
    p.add_argument("--run-time", type=float, default=300.0, help="run time for torque limits [s]")
    p.add_argument(
        "--duty", type=float, default=None, help="duty cycle (default: contact / stride)"
    )
    p.add_argument("--C", dest="C", type=float, default=170.7, help="heat capacity [J/K]")
    p.add_argument("--H", dest="H", type=float, default=4.802, help="dissipation factor [W/K]")
    p.add_argument("--R", dest="R", type=float, default=0.791, help="winding resistance [ohm]")
    p.add_argument("--plot", default=None, help=f"save a temperature-vs-time figure {FIGURE_HELP}")
    p.add_argument("--duration", type=float, default=300.0, help="plotted run length [s]")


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
    print(f"motor {m.name}: C = {m.C:g} J/K, H = {m.H:g} W/K, tau = {m.tau:.1f} s, R = {m.R:g} ohm")
    print(
        f"gallop: {args.peak:g} A half sine, {1e3 * args.contact:g} ms of {1e3 * args.stride:g} ms"
    )
    print(f"  RMS current        {rms:.2f} A")
    print(f"  mean dissipation   {p:.1f} W")
    print(f"  steady state       {th_ss:.1f} C (limit {m.T_limit:g} C)")
    for label, t in (
        ("mean dissipation", m.time_to_limit(p, args.t_start)),
        ("exact (ripple)", m.time_to_limit_profile(g, args.t_start, method="simulate")),
        ("with copper tempco", m.time_to_limit(p, args.t_start, tempco=True)),
    ):
        print(f"  time to limit from {args.t_start:g} C, {label}: {_fmt_time(t)}")
    print(f"  continuous current (never reaches limit): {m.continuous_current():.1f} A")
    print(
        f"thermal torque limits for duty {duty:.3f}, {args.run_time:g} s from "
        f"{args.t_start:g} C (half sine, exact):"
    )
    for name, motor in (("shoulder", m), ("knee", knee)):
        lim = motor.torque_limits(
            duty, args.run_time, args.t_start, method="simulate", stride=args.stride
        )
        print(
            f"  {name:8s} {lim.torque:7.2f} N m  (peak {lim.peak_current:.1f} A, "
            f"RMS {lim.rms_current:.1f} A, {lim.power:.0f} W, {lim.limited_by})"
        )
    if plot is not None:
        from ..plot.thermal import plot_run

        out = plot_run(m, g, args.duration, plot, args.t_start)
        print(f"figure: {out}")
    return 0
