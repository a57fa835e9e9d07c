"""Protraction at 2, 5, 8 and 10 m/s: seeds converged, wall time and cost per speed.

``python bench/python/protraction_speeds.py [--leg front] [--seeds 12] [--bus-voltage 48]
[--stance-x X] [--no-ceiling]`` prints the Markdown table of docs/protraction.md: the optimiser continued in speed (each speed's
best optimum is the first starting guess of the next, beside the random seeds), the thesis's
w = 0.01, the default foot constraints (at or above the ground, 3 cm at mid-swing, 5 cm below the
shoulder line; ``--no-ceiling``: none), the gait's stance end points (``--stance-x X``: lift-off
with the shoulder ``X`` ahead of the foot, touchdown ``X`` behind it, at 0.45 m), 8 knots, and the thesis's HT05001 drives on a
``--bus-voltage`` bus (``inf``: no supply limit). Every kept optimum met the terminal tolerance,
the joint limits, the foot constraints and the supply interval on its DOP853 re-simulation; the
lowest foot height, the apex and the voltages are read from it. Also the shoulder torque's
accelerating and braking peaks of the best optimum (thesis 4.2.3: "the very small torques required
to halt protraction").
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import strideplan as sp
from strideplan.cli.simulate import bus_voltage
from strideplan.protraction import ProtractionResult, protraction_speeds
from strideplan.protraction.optimize import DEFAULT_BELOW_SHOULDER
from strideplan.supply import Supply


def halt_ratio(res: ProtractionResult) -> tuple[float, float]:
    """Peak shoulder torque driving the humerus forward and peak torque braking it [N m]."""
    tr = res.best.trajectory
    forward = np.sign(res.target[0][0] - res.start[0][0])
    tau = forward * tr.tau[:, 0]
    return float(tau.max()), float(-tau.min())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--leg", choices=("front", "rear"), default="front")
    ap.add_argument("--seeds", type=int, default=12)
    ap.add_argument("--speeds", type=float, nargs="+", default=[2.0, 5.0, 8.0, 10.0])
    ap.add_argument("--bus-voltage", type=bus_voltage, default=48.0)
    ap.add_argument("--stance-x", type=float, default=None)
    ap.add_argument("--no-ceiling", action="store_true")
    args = ap.parse_args()
    ends = {}
    if args.stance_x is not None:
        ends = {"start": (args.stance_x, 0.45), "target": (-args.stance_x, 0.45)}
    leg = sp.Leg.front() if args.leg == "front" else sp.Leg.rear()
    limited = math.isfinite(args.bus_voltage)
    drives = Supply.thesis(args.leg, args.bus_voltage if limited else 48.0)
    print(
        "| v [m/s] | random seeds converged | with the continuation start | wall time [s] | "
        "best J [s] | t_f [ms] | effort [N^2 m^2 s] | lowest foot [mm] | mid-swing foot [mm] | "
        "apex [mm] | bus voltage needed: shoulder / knee [V] | "
        "shoulder torque: drive / brake peak [N m] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")

    def row(v: float, r: ProtractionResult) -> None:
        if not r.optima:
            print(
                f"| {v:g} | 0/{r.n_seeds} | 0/{r.n_initial} | {r.elapsed:.1f} | "
                f"{r.reason} | - | - | - | - | - | - | - |",
                flush=True,
            )
            return
        b = r.best
        drive, brake = halt_ratio(r)
        warm = r.n_converged - r.n_random_converged
        volts = np.max(np.abs(b.voltages(drives)), axis=0)
        print(
            f"| {v:g} | {r.n_random_converged}/{r.n_seeds} | {warm}/{r.n_initial} | "
            f"{r.elapsed:.1f} | {b.cost:.4f} | {1e3 * b.duration:.1f} | {b.effort:.2f} | "
            f"{1e3 * min(o.min_foot_height for o in r.optima):.3f} | "
            f"{1e3 * b.mid_foot_height:.0f} | {1e3 * b.max_foot_height:.0f} | "
            f"{volts[0]:.1f} / {volts[1]:.1f} | {drive:.1f} / {brake:.1f} |",
            flush=True,
        )

    protraction_speeds(
        leg,
        args.speeds,
        n_seeds=args.seeds,
        seed=0,
        supply=drives if limited else None,
        below_shoulder=None if args.no_ceiling else DEFAULT_BELOW_SHOULDER,
        on_speed=row,
        progress=False,
        **ends,
    )


if __name__ == "__main__":
    main()
