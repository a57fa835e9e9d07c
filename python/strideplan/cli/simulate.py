"""``strideplan simulate``: a closed-loop run of the half quadruped in MuJoCo.

Runs :func:`strideplan.sim.simulate` (one controller variant: ``box``, ``sdfe`` or
``sdfe-raibert``, at a commanded speed, optionally ramped) and prints its metrics as a short
table or, with ``--json``, :meth:`strideplan.sim.SimResult.to_dict`. ``--plot`` draws the run
(:func:`strideplan.plot.closedloop.plot_closed_loop`), ``--video`` films it
(:func:`strideplan.sim.video.write_video`). ``--export-model FILE`` writes the robot's MJCF
(:func:`strideplan.sim.robot.robot_mjcf`) and runs nothing.

Every output path, its suffix and what it needs (matplotlib for ``--plot``; an OpenGL context or
matplotlib, Pillow or ffmpeg for ``--video``) is checked before the simulation starts, and an
existing file is kept unless ``--force``. Exit code 0: the robot kept its feet for the whole run;
1: it fell (the metrics are still printed); 2: bad input.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from .._extras import require_extra
from ..errors import StrideplanError
from ..outputs import atomic_write
from .common import (
    FIGURE_HELP,
    add_verb,
    check_figure,
    check_output_file,
    finite_float,
    json_safe,
    keep_existing,
    note,
    print_json,
    show_progress,
)

__all__ = ["CONTROLLERS", "DEFAULTS", "add_parser", "bus_voltage", "run"]

#: The controller variants (:mod:`strideplan.sim.controller`).
CONTROLLERS = ("box", "sdfe", "sdfe-raibert")
#: The options' defaults: those of :func:`strideplan.sim.simulate` (kept here so that
#: registering the verb imports no simulation module).
DEFAULTS: dict[str, Any] = {
    "controller": "sdfe",
    "speed": 2.0,
    "seconds": 10.0,
    "bus_voltage": 48.0,
    "seed": 0,
}
_UNLIMITED = ("inf", "unlimited")


def bus_voltage(text: str) -> float:
    """The type of ``--bus-voltage``: a number [V], or ``inf`` / ``unlimited`` for a supply
    without a voltage limit (``math.inf``). Its range is checked by the simulation."""
    if text.strip().lower() in _UNLIMITED:
        return math.inf
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a voltage [V] or 'inf' (unlimited), got {text!r}"
        ) from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite voltage or 'inf', got {text!r}")
    return value


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``simulate`` verb."""
    p = add_verb(
        subparsers,
        "simulate",
        run,
        help="run a controller on the half quadruped in MuJoCo (closed loop); film and plot it",
        description="""\
A closed-loop run of the thesis's half quadruped (front and rear leg, planar) in MuJoCo:
the controller --controller commands the four motors at 1 kHz, each motor gives what its
current limit and the bus voltage allow at the present joint rate, and MuJoCo moves the
robot. Variants of the controller's force MPC: box (forces inside a friction pyramid and
a load box, Raibert touchdown), sdfe (inside the legs' SDFE halfspaces, the planner's
touchdown), sdfe-raibert (the SDFE halfspaces with the Raibert touchdown).

Prints the run's metrics: whether and when it fell; mean speed [m/s] over the second half;
the highest ramp level held [m/s] (--ramp A: the command holds --speed, then rises at
A m/s^2 by 0.5 m/s steps, each level held 4 s); the peak commanded torque over the
limit per joint; the share of ticks a motor saturated; the peak drive voltage [V] and
winding temperature [deg C]; the cost of transport (electrical energy / (m g distance));
the controller's time per tick [us] and the MPC's solve time [ms] (median, p99).
--json prints them as JSON on stdout alone.

--plot FILE draws speed, torques against the motors' intervals and foot placements;
--video FILE films the run (.gif or .mp4; MuJoCo's renderer when an OpenGL context can be
made, EGL or OSMesa, else a matplotlib stick figure; the line says which). Existing files
are kept unless --force. --export-model FILE writes the robot's MuJoCo model (MJCF) with
the --body-mass given and runs nothing.

Needs the sim extra: pip install ".[sim]" (MuJoCo, OSQP, SciPy).
Exit code 0: ran without a fall; 1: the robot fell (the metrics are printed all the same);
2: bad input.""",
    )
    p.add_argument(
        "--controller",
        choices=CONTROLLERS,
        default=DEFAULTS["controller"],
        help="the controller variant",
    )
    p.add_argument(
        "--speed",
        type=finite_float,
        default=DEFAULTS["speed"],
        help="commanded forward speed [m/s], in (0, 8] (with --ramp: the first level)",
    )
    p.add_argument(
        "--seconds",
        type=finite_float,
        default=DEFAULTS["seconds"],
        help="simulated time [s], in (0, 600]",
    )
    p.add_argument(
        "--ramp",
        type=finite_float,
        default=None,
        help="raise the command by 0.5 m/s steps at this rate [m/s^2], in (0, 20], each level "
        "held 4 s (default: a constant command)",
    )
    p.add_argument(
        "--body-mass",
        type=finite_float,
        default=None,
        help="the trunk's mass [kg], motors included, in [1, 200] (default: the thesis's, "
        "16.62 kg of the 17.5 kg half robot)",
    )
    p.add_argument(
        "--bus-voltage",
        type=bus_voltage,
        default=DEFAULTS["bus_voltage"],
        metavar="U",
        help="the drives' bus voltage [V], > 0; 'inf' or 'unlimited' for no voltage limit",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=DEFAULTS["seed"],
        help="seed of the start's perturbation (height, pitch, speed), >= 0",
    )
    p.add_argument("--json", action="store_true", help="print the metrics as JSON on stdout alone")
    p.add_argument(
        "--plot",
        default=None,
        help="draw the run: speed, torques in the motor intervals, foot placements "
        + FIGURE_HELP.replace("an existing file is replaced", "an existing file needs --force"),
    )
    p.add_argument(
        "--video",
        default=None,
        help="film the run (.gif or .mp4; the folder must exist; an existing file needs --force)",
    )
    p.add_argument(
        "--export-model",
        default=None,
        metavar="FILE",
        help="write the robot's MuJoCo model (MJCF, with --body-mass) to FILE and run nothing",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace existing output files (atomically: an interrupted run leaves them intact)",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="hide the progress bars (drawn on stderr when tqdm is installed)",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``strideplan simulate``: 0 when the robot did not fall, 1 when it fell; bad input
    raises :class:`~strideplan.errors.StrideplanError` (reported in one line, exit code 2)."""
    if args.export_model is not None:
        return _export_model(args)
    plot = check_figure(args.plot)
    if plot is not None:
        keep_existing(plot, args.force, "--plot")
    video: tuple[Path, str] | None = None
    if args.video is not None:
        from ..sim.video import check_video

        video = check_video(args.video)
        keep_existing(video[0], args.force, "--video")
    require_extra("sim", "mujoco", "osqp", "scipy", needed_by="simulate")
    from ..sim.loop import simulate

    result = simulate(
        args.controller,
        args.speed,
        args.seconds,
        ramp=args.ramp,
        body_mass=args.body_mass,
        bus_voltage=args.bus_voltage,
        seed=args.seed,
        progress=show_progress(args),
    )
    if args.json:
        print_json(json_safe(result.to_dict()))
    else:
        print(report(result))
    if plot is not None:
        from ..plot.closedloop import plot_closed_loop

        plot_closed_loop(result, plot)
        note(args, f"wrote figure {plot}")
    if video is not None:
        from ..sim.video import write_video

        made = write_video(result, video[0], progress=show_progress(args))
        note(args, f"wrote video {made.path} ({made.frames} frames, {made.renderer})")
    return 1 if result.fell else 0


def _export_model(args: argparse.Namespace) -> int:
    """``--export-model FILE``: the robot's MJCF, written atomically; nothing simulated."""
    given = [o for o, v in (("--plot", args.plot), ("--video", args.video)) if v is not None]
    if given:
        raise StrideplanError(
            f"--export-model writes the model and runs nothing: drop {' and '.join(given)}"
        )
    out = check_output_file(args.export_model)
    keep_existing(out, args.force, "--export-model")
    from ..sim.robot import RobotSpec, robot_mjcf

    spec = RobotSpec.thesis(body_mass=args.body_mass)
    text = robot_mjcf(spec).encode()
    atomic_write(out, lambda fh: fh.write(text))
    if args.json:
        print_json({"path": str(out), "bytes": len(text), "total_mass": spec.total_mass})
    else:
        print(f"wrote {out} ({len(text)} bytes): the half robot, {spec.total_mass:.3f} kg")
    return 0


def report(result: Any) -> str:
    """The metrics of a :class:`strideplan.sim.SimResult` as a short table."""
    volts = "unlimited" if not math.isfinite(result.bus_voltage) else f"{result.bus_voltage:g} V"
    head = (
        f"{result.controller} at {result.speed:g} m/s"
        + ("" if result.ramp is None else f", ramp {result.ramp:g} m/s^2")
        + f", {result.seconds:g} s, bus {volts}, trunk {result.body_mass:.2f} kg, "
        f"seed {result.seed}"
    )
    fell = f"yes, at {result.fell_at:.3f} s" if result.fell else "no"
    ratios = ", ".join(f"{j.replace('_', ' ')} {r:.2f}" for j, r in result.max_torque_ratio.items())
    sat = ", ".join(
        f"{j.replace('_', ' ')} {100 * s:.1f} %" for j, s in result.saturated_share_joint.items()
    )
    rows = [
        ("fell", fell),
        ("mean speed", f"{result.mean_speed:.3f} m/s"),
        ("max speed held", f"{result.max_speed_held:g} m/s"),
        ("torque / limit", ratios),
        ("saturated", f"{100 * result.saturated_share:.1f} % of ticks ({sat})"),
        ("max voltage", f"{result.max_voltage:.1f} V"),
        ("max winding temp", f"{result.max_winding_temp:.1f} deg C"),
        ("cost of transport", f"{result.cost_of_transport:.3f}"),
        ("tick", _stats(result.tick_us, "us")),
        ("MPC solve", _stats(result.mpc_ms, "ms")),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join([head, *(f"  {k:<{width}}  {v}" for k, v in rows)])


def _stats(stats: dict[str, float], unit: str) -> str:
    """``median X UNIT, p99 Y UNIT`` (``-`` for a statistic without samples)."""
    digits = 0 if unit == "us" else 2

    def one(v: float) -> str:
        return f"{v:.{digits}f} {unit}" if math.isfinite(v) else "-"

    return f"median {one(stats['median'])}, p99 {one(stats['p99'])}"
