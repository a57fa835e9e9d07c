"""``strideplan hopper``: the one-legged hopper study of thesis 2.1.2 (spring vs damper leg).

Runs the four disturbance sweeps (horizontal and vertical body force, forward velocity, body mass),
prints the apex deviations after one hop for both leg impedances, and with ``--plot DIR`` saves the
figures (like thesis figs. 2-5 to 2-8: spring black, damper red).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..hopper import DISTURBANCES, HopperError, design_hopper, hopper_study, plot_hopper_study
from .common import add_verb, exit_2_on

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``hopper`` verb."""
    p = add_verb(
        subparsers,
        "hopper",
        run,
        help="one-legged hopper (thesis 2.1.2): spring vs damper leg under four disturbances",
        description=__doc__,
    )
    p.add_argument(
        "--disturbance",
        action="append",
        choices=sorted(DISTURBANCES),
        default=None,
        help="run only this study (repeatable; default: all four)",
    )
    p.add_argument("--mass", type=float, default=20.0, help="body mass [kg]")
    p.add_argument("--leg-length", type=float, default=1.0, help="leg length l_0 = l_c [m]")
    p.add_argument("--angle", type=float, default=30.0, help="touchdown angle from vertical [deg]")
    p.add_argument("--apex", type=float, default=1.0, help="nominal apex height [m]")
    p.add_argument("--speed", type=float, default=3.0, help="nominal forward speed [m/s]")
    p.add_argument(
        "--damping-ratio",
        type=float,
        default=1.0,
        help="damper gain b = 2 zeta sqrt(k m): this zeta",
    )
    p.add_argument(
        "--force-during",
        choices=("stride", "stance"),
        default="stride",
        help="when the disturbance forces act",
    )
    p.add_argument("--plot", metavar="DIR", default=None, help="save one figure per study here")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


@exit_2_on(HopperError, prefix="strideplan hopper: ")
def run(args: argparse.Namespace) -> int:
    """Run the studies and print the apex deviations; return 0, or 2 on bad input."""
    import math

    from tqdm import tqdm

    kinds = args.disturbance or list(DISTURBANCES)
    design = design_hopper(
        args.mass,
        args.leg_length,
        math.radians(args.angle),
        args.apex,
        args.speed,
        damping_ratio=args.damping_ratio,
    )
    results = [
        hopper_study(kind, design=design, force_during=args.force_during)
        for kind in tqdm(kinds, desc="hopper studies", unit="study", disable=args.no_progress)
    ]
    d = design
    print(
        f"hopper: m = {d.mass:g} kg, l_0 = {d.leg_length:g} m, touchdown "
        f"{math.degrees(d.touchdown_angle):g} deg from vertical, apex {d.apex_height:g} m at "
        f"{d.speed:g} m/s"
    )
    print(
        f"  spring k = {d.stiffness:.2f} N/m (periodic orbit), damper b = {d.damping:.1f} N s/m; "
        f"nominal stance {d.stance_time:.4f} s, peak force {d.peak_force:.0f} N, compression "
        f"{d.max_compression:.3f} m; forces act during the {args.force_during}"
    )
    for r in results:
        print(f"\n{r.label} [{r.unit}]: apex deviation after one hop")
        print(
            f"  {'value':>8s} {'spring dy':>10s} {'damper dy':>10s} {'spring dv':>10s} "
            f"{'damper dv':>10s}   [m, m/s]"
        )
        for i, x in enumerate(r.magnitudes):
            print(
                f"  {x:8.3g} {r.spring_height[i]:10.4f} {r.damper_height[i]:10.4f} "
                f"{r.spring_speed[i]:10.4f} {r.damper_speed[i]:10.4f}"
            )
        s, dmp = r.max_deviation("spring"), r.max_deviation("damper")
        less = "spring" if s < dmp else "damper"
        print(f"  max |dy|: spring {s:.4f} m, damper {dmp:.4f} m -> {less} disturbed less")
        if args.plot:
            out_dir = Path(args.plot)
            out_dir.mkdir(parents=True, exist_ok=True)
            out = plot_hopper_study(r, out_dir / f"hopper_{r.disturbance}.png")
            print(f"  figure: {out}")
    return 0
