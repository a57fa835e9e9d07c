"""``strideplan study mpc``: a stance-force MPC (OSQP) with a force box vs the SDFE halfspaces.

Runs :func:`strideplan.mpc.mpc_study` over a speed grid: both variants' solutions checked by the
direct dynamics (peak torque / limit, samples over a limit, impulse error, OSQP solve time), the
speed where the SDFE variant becomes infeasible, MuJoCo replays of SDFE solutions. Prints the
table (or ``--json``), writes ``--csv`` and ``--plot``. The options are registered on the
``study`` verb (:mod:`strideplan.cli.forcemap`) in their own group.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import StrideplanError
from .common import load_leg, print_json

if TYPE_CHECKING:
    from ..mpc import MpcGait

__all__ = ["MPC_ONLY", "add_options", "gait_from_args", "run"]

#: Options (``dest``) of ``study mpc`` alone, with their unset values.
MPC_ONLY = {"json": False, "plot": None, "csv": None, "speeds": None, "replay": None}


def gait_from_args(args: argparse.Namespace) -> MpcGait:
    """The :class:`strideplan.mpc.MpcGait` of the gait options registered by :func:`add_options`
    (``--mass``, ``--legs``, ``--frequency``, ``--stance-length``, ``--fore-aft-impulse``,
    ``--preload``)."""
    from ..mpc import MpcGait

    return MpcGait(
        body_mass=args.mass,
        legs=args.legs,
        stride_frequency=args.frequency,
        stance_length=args.stance_length,
        fore_aft_impulse=args.fore_aft_impulse,
        preload=args.preload,
    )


def add_options(p: argparse.ArgumentParser) -> None:
    """Add the ``study mpc`` options to the ``study`` parser, in a group of their own."""
    from ..mpc import DEFAULT_SPEEDS, RATED_FORCE_FRONT, MpcGait

    g = MpcGait()
    grp = p.add_argument_group(
        "study mpc",
        "stance-force MPC over a speed grid (also uses --leg and --height)",
    )
    grp.add_argument(
        "--speeds",
        type=float,
        nargs="+",
        default=None,
        help=f"speed grid [m/s], ascending; None: {DEFAULT_SPEEDS[0]:g} to "
        f"{DEFAULT_SPEEDS[-1]:g} in 0.5 m/s steps",
    )
    grp.add_argument(
        "--table",
        default=None,
        help="table of the leg: front, rear or a .sptable; None: the --leg preset's",
    )
    grp.add_argument("--mass", type=float, default=g.body_mass, help="body mass [kg]")
    grp.add_argument("--legs", type=int, default=g.legs, help="legs sharing the weight")
    grp.add_argument(
        "--frequency", type=float, default=g.stride_frequency, help="stride frequency [Hz]"
    )
    grp.add_argument(
        "--stance-length", type=float, default=g.stance_length, help="shoulder travel in stance [m]"
    )
    grp.add_argument(
        "--fore-aft-impulse",
        type=float,
        default=g.fore_aft_impulse,
        help="demanded net fore-aft foot impulse of the stance [N s]",
    )
    grp.add_argument(
        "--preload", type=float, default=g.preload, help="least vertical foot force [N]"
    )
    grp.add_argument(
        "--f-max",
        type=float,
        default=RATED_FORCE_FRONT,
        help="F_max of the box variant [N] (the front leg's rated load, thesis Table 3.2)",
    )
    grp.add_argument("--tracking", type=float, default=0.1, help="tracking weight w")
    grp.add_argument("--repeats", type=int, default=5, help="OSQP solves per QP (median time)")
    grp.add_argument(
        "--replay",
        type=float,
        nargs="*",
        default=None,
        help="speeds whose SDFE solution is replayed in MuJoCo; None: the lowest, a middle "
        "and the highest feasible speed; an empty list: no replay",
    )
    grp.add_argument(
        "--no-box-touchdowns",
        action="store_true",
        help="skip the box variant at every touchdown (column best k)",
    )
    grp.add_argument("--json", action="store_true", help="print the results as JSON")
    grp.add_argument("--plot", default=None, help="save the figure (.png, .svg or .pdf)")
    grp.add_argument("--csv", default=None, help="write the rows as CSV")


def _output(path: str | None, what: str) -> Path | None:
    """``path`` checked before any work: its folder must exist and it must not be a folder."""
    if path is None:
        return None
    p = Path(path)
    if p.is_dir():
        raise StrideplanError(f"{what} {p} is a folder; give a file name")
    if not p.parent.is_dir():
        raise StrideplanError(f"the folder of {what} {p} does not exist")
    return p


def _clean(value: Any) -> Any:
    """JSON-safe: NaN and infinity as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    return value


def run(args: argparse.Namespace) -> int:
    """Run ``strideplan study mpc``: the table on stdout (or JSON), the CSV and the figure."""
    from ..mpc import DEFAULT_SPEEDS, mpc_study
    from ..plot.common import check_figure_path
    from ..tabulate import load_table, shipped_table

    plot = _output(args.plot, "--plot")
    if plot is not None:
        check_figure_path(plot)
    csv_path = _output(args.csv, "--csv")
    leg = load_leg(args.leg)
    spec = args.table if args.table is not None else args.leg
    if spec not in ("front", "rear") and args.table is None:
        raise StrideplanError("a leg from a file needs its table: give --table TABLE.sptable")
    table = load_table(shipped_table(spec) if spec in ("front", "rear") else Path(spec))
    speeds = DEFAULT_SPEEDS if args.speeds is None else tuple(args.speeds)
    for v in speeds:
        table.check_velocity(v)
        if v <= 0.0:
            raise StrideplanError(f"speeds must be > 0 m/s, got {v:g}")
    if args.repeats < 1:
        raise StrideplanError(f"--repeats must be >= 1, got {args.repeats}")
    gait = gait_from_args(args)
    study = mpc_study(
        leg,
        table,
        speeds,
        height=args.height,
        gait=gait,
        f_max=args.f_max,
        tracking=args.tracking,
        repeats=args.repeats,
        replay_speeds=args.replay,
        box_touchdowns=not args.no_box_touchdowns,
        figure_path=plot,
        csv_path=csv_path,
    )
    if args.json:
        print_json(
            _clean(
                {
                    "sdfe_limit": study.sdfe_limit,
                    "first_infeasible": study.first_infeasible,
                    "box_first_over": study.box_first_over,
                    "rows": study.rows,
                    "replays": {
                        f"{v:g}": {
                            "max_error_pct": r.max_error_pct,
                            "in_cone": bool(r.in_cone.all()),
                            "max_friction_ratio": r.max_friction_ratio,
                        }
                        for v, r in study.replays.items()
                    },
                }
            )
        )
    else:
        print(study.table())
        for v, r in study.replays.items():
            print(
                f"MuJoCo replay at {v:g} m/s: body force within {r.max_error_pct:.4f} % of its "
                f"peak {r.peak:.1f} N, foot in the friction cone: {bool(r.in_cone.all())}"
            )
        for what, p in (("CSV", csv_path), ("figure", plot)):
            if p is not None:
                print(f"wrote {what} {p}")
    return 0
