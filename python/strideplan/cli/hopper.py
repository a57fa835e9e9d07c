"""``strideplan hopper``: the one-legged hopper study of thesis 2.1.2 (spring vs damper leg).

Needs the ``studies`` extra (SciPy's integrator); ``--plot`` the ``plot`` extra.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._extras import require_extra
from ..errors import HopperError, StrideplanError
from ..outputs import FIGURE_SUFFIXES
from .common import (
    add_verb,
    check_folder,
    exit_2_on,
    finite_float,
    print_json,
    require_figures,
    show_progress,
)

if TYPE_CHECKING:
    from ..hopper import Disturbance

__all__ = ["DISTURBANCE_NAMES", "add_parser", "run"]

#: The keys of :data:`strideplan.hopper.DISTURBANCES`, written out so that registering the verb
#: does not import SciPy (a test holds them equal).
DISTURBANCE_NAMES = ("horizontal_force", "mass", "velocity", "vertical_force")


def _disturbances(text: str) -> list[str]:
    """``--disturbance``: one name or several separated by commas."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in DISTURBANCE_NAMES]
    if bad or not names:
        raise argparse.ArgumentTypeError(
            f"invalid choice {text!r}: choose from {', '.join(DISTURBANCE_NAMES)}"
        )
    return names


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``hopper`` verb."""
    p = add_verb(
        subparsers,
        "hopper",
        run,
        help="one-legged hopper: spring vs damper leg under four disturbances",
        description="""\
A one-legged hopper (thesis 2.1.2) with a spring leg and with a damper leg, both tuned to
the same nominal hop, is disturbed four ways (a horizontal and a vertical body force, a
change of forward velocity, a change of body mass). Printed per disturbance: the deviation
of the apex height [m] and speed [m/s] after one hop for both legs, and which leg is
disturbed less. With --plot FOLDER, one figure per disturbance (spring black, damper red)
is written there as hopper_<disturbance>.<format> (existing files are replaced).
Needs the studies extra (SciPy); --plot the plot extra (matplotlib).

The hopper has its own nominal hop (forward speed --speed, 3 m/s by default), independent
of the 5 m/s default of the leg verbs.""",
    )
    p.add_argument(
        "--disturbance",
        action="append",
        type=_disturbances,
        default=None,
        metavar="NAME[,NAME...]",
        help=f"run only these studies: {', '.join(DISTURBANCE_NAMES)} (commas or repeated; "
        "default: all four)",
    )
    p.add_argument("--mass", type=finite_float, default=20.0, help="body mass [kg]")
    p.add_argument("--leg-length", type=finite_float, default=1.0, help="rest leg length [m]")
    p.add_argument(
        "--angle",
        type=finite_float,
        default=30.0,
        help="touchdown angle of the leg from the vertical [deg], in (0, 90)",
    )
    p.add_argument("--apex", type=finite_float, default=1.0, help="nominal apex height [m]")
    p.add_argument("--speed", type=finite_float, default=3.0, help="nominal forward speed [m/s]")
    p.add_argument(
        "--damping-ratio",
        type=finite_float,
        default=1.0,
        help="damping ratio zeta of the damper leg (gain b = 2 zeta sqrt(k m))",
    )
    p.add_argument(
        "--force-during",
        choices=("stride", "stance"),
        default="stride",
        help="when the disturbance forces act",
    )
    p.add_argument(
        "--plot",
        metavar="FOLDER",
        default=None,
        help="save one figure per study into this existing folder (default: no figures)",
    )
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png", help="figure type")
    p.add_argument("--json", action="store_true", help="print the studies as JSON on stdout alone")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


@exit_2_on(HopperError, verb="hopper")
def run(args: argparse.Namespace) -> int:
    """Run the studies and print the apex deviations; return 0, or 2 on bad input."""
    out_dir = None
    if args.plot is not None:
        plot = Path(args.plot)
        if not plot.is_dir() and plot.suffix.lower() in FIGURE_SUFFIXES:
            raise StrideplanError(
                f"--plot takes a folder (one figure per study), got the file name {args.plot!r}; "
                "choose the file type with --format"
            )
        out_dir = check_folder(plot)
        require_figures()
    if not 0.0 < args.angle < 90.0:
        raise StrideplanError(f"--angle must be in (0, 90) degrees, got {args.angle:g}")
    require_extra("studies", "scipy", needed_by="hopper")
    from ..hopper import DISTURBANCES, design_hopper, hopper_study, plot_hopper_study

    kinds = [k for names in args.disturbance for k in names] if args.disturbance else None
    kinds = list(dict.fromkeys(kinds or DISTURBANCES))
    design = design_hopper(
        args.mass,
        args.leg_length,
        math.radians(args.angle),
        args.apex,
        args.speed,
        damping_ratio=args.damping_ratio,
    )

    def study(kind: Disturbance) -> Any:
        return hopper_study(kind, design=design, force_during=args.force_during)

    if show_progress(args):
        from tqdm import tqdm

        with tqdm(kinds, desc="hopper studies", unit="study") as bar:  # closed on Ctrl-C too
            results = [study(kind) for kind in bar]
    else:
        results = [study(kind) for kind in kinds]
    figures = {}
    if out_dir is not None:
        for r in results:
            figures[r.disturbance] = plot_hopper_study(
                r, out_dir / f"hopper_{r.disturbance}.{args.format}"
            )
    d = design
    if args.json:
        print_json(
            {
                "design": {
                    "mass": d.mass,
                    "leg_length": d.leg_length,
                    "touchdown_angle_deg": math.degrees(d.touchdown_angle),
                    "apex_height": d.apex_height,
                    "speed": d.speed,
                    "stiffness": d.stiffness,
                    "damping": d.damping,
                    "stance_time": d.stance_time,
                    "peak_force": d.peak_force,
                    "max_compression": d.max_compression,
                },
                "force_during": args.force_during,
                "studies": [
                    {
                        "disturbance": r.disturbance,
                        "unit": r.unit,
                        "magnitudes": [float(x) for x in r.magnitudes],
                        "spring_height": [float(x) for x in r.spring_height],
                        "damper_height": [float(x) for x in r.damper_height],
                        "spring_speed": [float(x) for x in r.spring_speed],
                        "damper_speed": [float(x) for x in r.damper_speed],
                        "figure": str(figures[r.disturbance]) if r.disturbance in figures else None,
                    }
                    for r in results
                ],
            }
        )
        return 0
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
        if r.disturbance in figures:
            print(f"  figure: {figures[r.disturbance]}")
    return 0
