"""Thesis 4.2.3's "very small torques required to halt protraction", checked on the model.

``python bench/python/protraction_halt.py [--leg rear]`` optimises the front (or rear) leg's swing at rest (fixed
shoulder, w = 0.01, 4 seeds; the thesis's swing from the foot 0.3 m behind the shoulder to 0.3 m
ahead of it, pulled in to 95 % of the reach for the rear leg; no ceiling, no supply limit)
without and with the ground and clearance constraints and prints, for the best
optimum: the peak shoulder torque driving the humerus forward and braking it, their impulses, and
a free run (zero torque for 50 ms) from the instant of peak shoulder speed: whether the elbow
extends and the rotation about the shoulder (the shoulder-foot line's rate, beside the humerus
joint's) slows, the mechanism the thesis gives (docs/protraction.md).
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

import strideplan as sp
from strideplan.protraction import optimize_protraction, simulate_swing
from strideplan.stance import reachable_x


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--leg", choices=("front", "rear"), default="front")
    leg = sp.Leg.front() if ap.parse_args().leg == "front" else sp.Leg.rear()
    cases: list[tuple[str, dict[str, Any]]] = [
        ("no foot constraints (thesis)", {"above_ground": False, "clearance": None}),
        ("foot constraints (ground, clearance)", {}),
    ]
    lo, hi = reachable_x(leg, 0.45)
    ends = ((min(0.3, 0.95 * hi), 0.45), (max(-0.3, 0.95 * lo), 0.45))
    for name, kw in cases:
        res = optimize_protraction(leg, *ends, n_seeds=4, seed=0, below_shoulder=None, **kw)
        best = res.best
        tr = best.trajectory
        forward = np.sign(res.target[0][0] - res.start[0][0])
        tau = forward * tr.tau[:, 0]
        dt = np.gradient(tr.t)
        drive = float(np.sum(np.clip(tau, 0.0, None) * dt))
        brake = float(np.sum(np.clip(-tau, 0.0, None) * dt))
        print(f"{name}: J = {best.cost:.4f} s, t_f = {1e3 * best.duration:.1f} ms")
        print(
            f"  shoulder torque: drive peak {tau.max():.2f} N m, brake peak {-tau.min():.2f} N m; "
            f"impulses {drive:.3f} / {brake:.3f} N m s"
        )
        i = int(np.argmax(forward * tr.ud[:, 0]))
        free = simulate_swing(leg, tr.u[i], tr.ud[i], lambda _t: np.zeros(2), 0.05)
        rate = forward * free.ud[:, 0]
        bend = np.degrees(free.knee_bend)
        # The thesis's "rotation about the shoulder" is the shoulder-foot line's: its angle's rate,
        # signed so that protraction is positive (the humerus joint rate is a different thing).
        line = np.unwrap(np.arctan2(free.foot[:, 1], free.foot[:, 0]))
        line_rate = np.gradient(line, free.t)
        line_rate *= np.sign(line_rate[0]) if line_rate[0] != 0.0 else 1.0
        print(
            f"  free run from t = {1e3 * tr.t[i]:.0f} ms: shoulder joint {rate[0]:.1f} -> "
            f"{rate[-1]:.1f} rad/s in 50 ms, shoulder-foot line {line_rate[0]:.1f} -> "
            f"{line_rate[-1]:.1f} rad/s, knee bend {bend[0]:.0f} -> {bend[-1]:.0f} deg"
        )


if __name__ == "__main__":
    main()
