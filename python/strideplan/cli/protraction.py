"""``strideplan protraction``: fast, low-effort swing torque profiles (thesis 4.2.3).

Needs the ``studies`` extra (SciPy's optimiser, threadpoolctl); ``--plot`` the ``plot`` extra.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from .._extras import require_extra
from ..errors import StrideplanError
from .common import (
    FIGURE_HELP,
    add_verb,
    check_figure,
    exit_2_on,
    finite_float,
    load_leg,
    note,
    print_json,
    show_progress,
)
from .simulate import bus_voltage

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``protraction`` verb."""
    p = add_verb(
        subparsers,
        "protraction",
        run,
        help="swing (protraction) torque profiles: fast and low-effort, from random seeds",
        description="""\
Optimise the swing of a preset leg (thesis 4.2.3): the joint torque profiles that bring the
foot from lift-off to touchdown, with the shoulder moving along the stride line, minimising
J = t + w * effort (time [s] plus the weighted integral of squared torques [N^2 m^2 s])
within the torque and joint limits, with the foot at or above the ground throughout, at
least --clearance above it at mid-swing and at least --below-shoulder below the shoulder
line, and each joint's torque within what its drive makes from a --bus-voltage bus at the
joint's rate (back-EMF and current limit; the thesis's HT05001 drives). The swing joins the
gait's stance (0.30 m, centred on the leg's reach) unless --x-liftoff / --x-touchdown say
otherwise. Each of --seeds random starting guesses is optimised; the converged optima are
printed by cost (duration [ms], J, effort, the bus voltage each needs; angles in degrees).
Needs the studies extra (SciPy, threadpoolctl); --plot the plot extra (matplotlib).

Exit code 0: some seed converged; 1: none did (or no swing exists within the supply, said
why); 2: bad input.""",
    )
    p.add_argument(
        "--leg", choices=("front", "rear"), default="front", help="preset leg: front or rear"
    )
    p.add_argument("--seeds", type=int, default=16, help="number of random starting guesses")
    p.add_argument(
        "--w",
        type=finite_float,
        default=0.01,
        help="effort weight w in J = t + w * effort [1/(N^2 m^2)]",
    )
    p.add_argument(
        "--knots", type=int, default=8, help="torque profile knots per joint (piecewise linear)"
    )
    p.add_argument(
        "--steps",
        type=int,
        default=None,
        help="RK4 steps of the shooting integrator (default: max(70, 14 * speed))",
    )
    p.add_argument("--seed", type=int, default=0, help="random generator seed")
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height h [m]")
    p.add_argument(
        "--x-liftoff",
        type=finite_float,
        default=None,
        help="shoulder x relative to the foot at lift-off [m] (default: the gait's stance end, "
        "+0.15 for the front leg at 0.45 m)",
    )
    p.add_argument(
        "--x-touchdown",
        type=finite_float,
        default=None,
        help="shoulder x relative to the foot at touchdown [m] (default: the gait's stance "
        "start, -0.15 for the front leg at 0.45 m)",
    )
    p.add_argument(
        "--speed",
        type=finite_float,
        default=0.0,
        help="shoulder speed v at lift-off and touchdown [m/s], where the foot is at rest on "
        "the ground (0: the leg starts and ends at rest)",
    )
    p.add_argument(
        "--no-joint-limits", action="store_true", help="do not enforce joint limits in the swing"
    )
    p.add_argument(
        "--clearance",
        type=finite_float,
        default=0.03,
        help="least foot height above the ground at mid-swing [m] (negative: none)",
    )
    p.add_argument(
        "--below-shoulder",
        type=finite_float,
        default=0.05,
        help="least distance of the foot below the shoulder line throughout the swing [m] "
        "(the ceiling; default 0.05: the trunk and the foot)",
    )
    p.add_argument("--no-ceiling", action="store_true", help="let the foot rise above the ceiling")
    p.add_argument(
        "--bus-voltage",
        type=bus_voltage,
        default=48.0,
        help="bus voltage of the leg's drives [V] (the thesis's HT05001 drives), or 'inf' / "
        "'unlimited' for no supply limit (default 48)",
    )
    p.add_argument(
        "--below-ground",
        action="store_true",
        help="let the foot go below the ground (off by default: the foot stays at or above it)",
    )
    p.add_argument("--plot", default=None, help=f"save the overlay figure {FIGURE_HELP}")
    p.add_argument("--json", action="store_true", help="print the optima as JSON on stdout alone")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


@exit_2_on(StrideplanError, verb="protraction")
def run(args: argparse.Namespace) -> int:
    """Optimise, print a summary of the optima; return 0, 1 if no seed converged, 2 on bad input."""
    plot = check_figure(args.plot)
    require_extra("studies", "scipy", "threadpoolctl", needed_by="protraction")
    from ..protraction import default_endpoints, optimize_protraction, plot_protraction
    from ..supply import Supply

    leg = load_leg(args.leg)
    limited = math.isfinite(args.bus_voltage)
    # The drives that make the torques; unlimited, their voltages are still reported.
    drives = Supply.thesis(args.leg, args.bus_voltage if limited else 48.0)
    x_lift, x_td = default_endpoints(leg, args.height)
    x_lift = x_lift if args.x_liftoff is None else args.x_liftoff
    x_td = x_td if args.x_touchdown is None else args.x_touchdown
    bar: Any = None
    if show_progress(args):
        from tqdm import tqdm

        bar = tqdm(total=args.seeds, desc="seeds", unit="seed")
    n_ok = 0

    def on_seed(_i: int, opt: Any) -> None:
        nonlocal n_ok
        n_ok += opt is not None
        if bar is not None:
            bar.update(1)
            bar.set_postfix(converged=n_ok)

    try:
        result = optimize_protraction(
            leg,
            start=(x_lift, args.height),
            target=(x_td, args.height),
            w=args.w,
            n_seeds=args.seeds,
            n_knots=args.knots,
            n_steps=args.steps,
            seed=args.seed,
            v=args.speed,
            joint_limits=not args.no_joint_limits,
            above_ground=not args.below_ground,
            clearance=None if args.clearance < 0 else args.clearance,
            below_shoulder=None if args.no_ceiling else args.below_shoulder,
            supply=drives if limited else None,
            on_seed=on_seed,
            progress=False,  # the verb's own bar, with the converged count
        )
    finally:
        if bar is not None:
            bar.close()
    if args.json:
        return _print_json(args, result, x_lift, x_td, drives, plot, plot_protraction)
    print(
        f"protraction of the {leg.name} leg: shoulder x {x_lift:+.3f} -> {x_td:+.3f} m at "
        f"h = {args.height:g} m, v = {args.speed:g} m/s, w = {args.w:g}, bus "
        f"{f'{args.bus_voltage:g} V' if limited else 'unlimited'}"
    )
    u0, u1 = (np.degrees(result.start[0]), np.degrees(result.target[0]))
    print(
        f"  lift-off u = ({u0[0]:.1f}, {u0[1]:.1f}) deg, touchdown u = ({u1[0]:.1f}, "
        f"{u1[1]:.1f}) deg; torque limits {result.torque_limits[0]:g}, "
        f"{result.torque_limits[1]:g} N m"
    )
    print(
        f"  converged {result.n_converged}/{result.n_seeds} seeds (terminal tolerance "
        f"{result.tol[0]:g} rad, {result.tol[1]:g} rad/s)"
    )
    if not result.optima:
        print(f"  {result.reason}")
        return 1
    print("  rank  seed  t_f [ms]  J [s]     effort [N^2 m^2 s]  weight  bus voltage needed [V]")
    for k, (opt, wgt) in enumerate(zip(result.optima, result.weights, strict=True)):
        print(
            f"  {k:4d}  {opt.seed:4d}  {1e3 * opt.duration:8.2f}  {opt.cost:.5f}  "
            f"{opt.effort:18.3f}  {wgt:.3f}  {opt.required_bus_voltage(drives):.1f}"
        )
    best = result.best
    print(
        f"  best: foot {1e3 * best.min_foot_height:.2f} mm above the ground at its lowest, "
        f"{1e3 * best.mid_foot_height:.1f} mm at mid-swing, {1e3 * best.max_foot_height:.1f} mm "
        "at its apex"
    )
    volts = np.max(np.abs(best.voltages(drives)), axis=0)
    print(
        f"  best: needs {best.required_bus_voltage(drives):.1f} V (shoulder {volts[0]:.1f} V, "
        f"knee {volts[1]:.1f} V)"
    )
    bend = np.degrees(best.trajectory.knee_bend)
    peak = float(np.max(np.abs(best.trajectory.shoulder_force), axis=0).max())
    print(
        f"  best: knee bend {bend[0]:.1f} -> max {bend.max():.1f} deg at "
        f"{1e3 * best.trajectory.t[int(np.argmax(bend))]:.1f} ms; peak |F_b| component "
        f"{peak:.1f} N"
    )
    if plot is not None:
        out = plot_protraction(result, plot)
        print(f"figure: {out}")
    return 0


def _print_json(
    args: argparse.Namespace,
    result: Any,
    x_lift: float,
    x_td: float,
    drives: Any,
    plot: Any,
    draw: Any,
) -> int:
    """``--json``: the problem and the optima (durations [s], costs, efforts, weights, the bus
    voltage [V] each needs: null past a current limit); ``bus_voltage`` null: unlimited."""

    def volts(x: float) -> float | None:
        return float(x) if math.isfinite(x) else None

    print_json(
        {
            "leg": args.leg,
            "height": args.height,
            "speed": args.speed,
            "w": args.w,
            "bus_voltage": volts(args.bus_voltage),
            "below_shoulder": None if args.no_ceiling else args.below_shoulder,
            "x_liftoff": x_lift,
            "x_touchdown": x_td,
            "n_seeds": result.n_seeds,
            "n_converged": result.n_converged,
            "reason": result.reason,
            "optima": [
                {
                    "seed": int(opt.seed),
                    "duration": float(opt.duration),
                    "cost": float(opt.cost),
                    "effort": float(opt.effort),
                    "weight": float(wgt),
                    "min_foot_height": float(opt.min_foot_height),
                    "mid_foot_height": float(opt.mid_foot_height),
                    "max_foot_height": float(opt.max_foot_height),
                    "required_bus_voltage": volts(opt.required_bus_voltage(drives)),
                }
                for opt, wgt in zip(result.optima, result.weights, strict=True)
            ],
        }
    )
    if plot is not None and result.optima:
        note(args, f"figure: {draw(result, plot)}")
    return 0 if result.optima else 1
