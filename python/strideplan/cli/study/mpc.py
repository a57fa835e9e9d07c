"""``strideplan study mpc``: a stance-force MPC (OSQP) with a force box vs the SDFE halfspaces.

Runs :func:`strideplan.mpc.mpc_study` over a speed grid: both variants' solutions checked by the
direct dynamics (peak torque / limit, samples over a limit, impulse error, OSQP solve time), the
speed where the SDFE variant becomes infeasible, MuJoCo replays of SDFE solutions. Prints the
table (or ``--json``), writes ``--csv`` and ``--plot``. Needs the ``mpc`` extra (OSQP, SciPy),
and the ``validate`` extra (MuJoCo) for the replays.

The gait options (:func:`add_gait_options`) are shared with ``study top-speed``; their defaults
are those of :class:`strideplan.profiles.MpcGait` (a profile, not a study module: registering the
verb imports no study).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..._extras import require_extra
from ...envelope import RATED_LOAD_FRONT
from ...errors import StrideplanError
from ...profiles import MpcGait
from ..common import (
    add_list_option,
    add_verb,
    check_figure,
    check_output_file,
    finite_float,
    json_safe,
    load_leg,
    print_json,
)
from ..legs import reports_bad_input

__all__ = ["add_gait_options", "add_parser", "gait_from_args", "run"]


def add_gait_options(p: argparse.ArgumentParser) -> None:
    """``--mass``, ``--legs``, ``--frequency``, ``--stance-length``, ``--fore-aft-impulse``,
    ``--preload``: the weight-supporting gait (:class:`strideplan.profiles.MpcGait`), its
    defaults those of ``MpcGait()``."""
    d = MpcGait()
    grp = p.add_argument_group("gait", "the weight-supporting stance demanded (eq. 1.1)")
    grp.add_argument("--mass", type=finite_float, default=d.body_mass, help="body mass [kg]")
    grp.add_argument("--legs", type=int, default=d.legs, help="legs sharing the weight")
    grp.add_argument(
        "--frequency", type=finite_float, default=d.stride_frequency, help="stride frequency [Hz]"
    )
    grp.add_argument(
        "--stance-length",
        type=finite_float,
        default=d.stance_length,
        help="shoulder travel in stance [m]",
    )
    grp.add_argument(
        "--fore-aft-impulse",
        type=finite_float,
        default=d.fore_aft_impulse,
        help="demanded net fore-aft foot impulse of the stance [N s]",
    )
    grp.add_argument(
        "--preload", type=finite_float, default=d.preload, help="least vertical foot force [N]"
    )


def gait_from_args(args: argparse.Namespace) -> MpcGait:
    """The :class:`strideplan.profiles.MpcGait` of the options of :func:`add_gait_options`."""
    return MpcGait(
        body_mass=args.mass,
        legs=args.legs,
        stride_frequency=args.frequency,
        stance_length=args.stance_length,
        fore_aft_impulse=args.fore_aft_impulse,
        preload=args.preload,
    )


def add_parser(kinds: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``study mpc``."""
    p = add_verb(
        kinds,
        "mpc",
        run,
        help="a stance-force MPC (OSQP) with a force box vs the SDFE halfspaces, over speed",
        description="""\
The stance-force MPC study: one leg's stance-force QP solved with OSQP twice per speed,
with a force box (friction pyramid, 0 <= F_y <= --f-max) and with the SDFE halfspaces, for
the same touchdown, cost and impulses; every solution checked by the leg's direct dynamics
(peak torque / limit, samples over a limit, impulse error [N s], solve time), SDFE
solutions replayed in MuJoCo. Prints the table (or --json); --csv and --plot write files.
Needs the mpc extra (OSQP, SciPy) and, for the replays, the validate extra (MuJoCo).""",
    )
    p.add_argument("--leg", default="front", help="front, rear, or a JSON file of Leg.to_dict()")
    p.add_argument("--height", type=finite_float, default=0.45, help="shoulder height [m]")
    add_list_option(
        p,
        "--speeds",
        default=None,
        metavar="V,V,...",
        help="speed grid [m/s], ascending (default: 2 to 9 m/s in 0.5 m/s steps)",
    )
    p.add_argument(
        "--table",
        default=None,
        help="table of the leg: front, rear or a .sptable (default: the --leg preset's)",
    )
    add_gait_options(p)
    p.add_argument(
        "--f-max",
        type=finite_float,
        default=RATED_LOAD_FRONT,
        help="F_max of the box variant [N] (the front leg's rated load, thesis Table 3.2)",
    )
    p.add_argument("--tracking", type=finite_float, default=0.1, help="tracking weight w")
    p.add_argument("--repeats", type=int, default=5, help="OSQP solves per QP (median time)")
    add_list_option(
        p,
        "--replay",
        allow_empty=True,
        default=None,
        metavar="V,V,...",
        help="speeds whose SDFE solution is replayed in MuJoCo; --replay alone: no replay "
        "(default: the lowest, a middle and the highest feasible speed)",
    )
    p.add_argument(
        "--no-box-touchdowns",
        action="store_true",
        help="skip the box variant at every touchdown (column best k)",
    )
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--plot", default=None, help="save the figure (.png, .svg or .pdf)")
    p.add_argument("--csv", default=None, help="write the rows as CSV")


@reports_bad_input("study mpc")
def run(args: argparse.Namespace) -> int:
    """Run ``strideplan study mpc``: the table on stdout (or JSON), the CSV and the figure."""
    plot = check_figure(args.plot)
    csv_path = None if args.csv is None else check_output_file(args.csv)
    require_extra("mpc", "osqp", "scipy", needed_by="study mpc")
    if args.replay is None or args.replay:
        require_extra(
            "validate",
            "mujoco",
            needed_by="the MuJoCo replays of study mpc (--replay alone skips them)",
        )
    from ...mpc import DEFAULT_SPEEDS, mpc_study
    from ...tabulate import load_table, shipped_table

    leg = load_leg(args.leg)
    spec = args.table if args.table is not None else args.leg
    if spec not in ("front", "rear") and args.table is None:
        raise StrideplanError("a leg from a file needs its table: give --table TABLE.sptable")
    table = load_table(shipped_table(spec) if spec in ("front", "rear") else Path(spec))
    speeds = DEFAULT_SPEEDS if args.speeds is None else tuple(args.speeds)
    for v in speeds:
        table.check_velocity(v)
        if v <= 0.0:
            raise StrideplanError(f"--speeds must be > 0 m/s, got {v:g}")
    if args.repeats < 1:
        raise StrideplanError(f"--repeats must be >= 1, got {args.repeats}")
    study = mpc_study(
        leg,
        table,
        speeds,
        height=args.height,
        gait=gait_from_args(args),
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
            json_safe(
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
