"""Plan one stride of the front leg for the thesis's demand case (thesis 5.2.3-5.2.4).

A 30 kg quadruped at 5 m/s, one leg in stance on average, duty factor 0.2, 2.5 strides/s: the
foot-force profile is sized by the impulse balance of eq. 1.1/1.2 on the shipped front table's
grid (``dt = dx / v``, docs/design.md "Planning"), a 20 N vertical preload keeps the foot loaded
at touchdown and lift-off, and the demanded body force is that foot force plus the leg's own
``F_zf`` along the stride that touches down in the middle of the reachable positions.
The C++ counterpart, 01_plan_stride.cpp, does the same steps with the C++ core.
"""

from __future__ import annotations

import numpy as np

import strideplan as sp

HEIGHT, SPEED = 0.45, 5.0  # shoulder height [m], forward speed [m/s]
MASS, LEGS_IN_STANCE, DUTY, FREQ = 30.0, 1.0, 0.2, 2.5  # the gait (eq. 1.1/1.2)
PRELOAD = 20.0  # vertical foot force added to every sample [N]

table = sp.load_table(sp.shipped_table("front"))
profile = sp.from_gait(MASS, LEGS_IN_STANCE, DUTY, FREQ, speed=SPEED, table_dx=table.dx)
foot = np.asarray(profile.forces) + np.array([0.0, PRELOAD])
s = foot.shape[0]

# Demand: the foot force on top of F_zf along the stride of the middle reachable touchdown.
_, valid = table.cells(HEIGHT)
reachable = np.flatnonzero(valid)
k_mid = int(reachable[0] + (reachable.size - s) // 2)
forces = table.f_zf(HEIGHT, SPEED)[k_mid : k_mid + s] + foot

plan = sp.Planner(table).plan(forces, height=HEIGHT, velocity=SPEED)
print(f"table: {table.n_heights} heights x {table.n_positions} positions, dx = {table.dx:.4f} m")
print(f"demand: {s} samples every {plan.dt * 1e3:.3f} ms, peak F_y {forces[:, 1].max():.1f} N")
if not plan.feasible:
    raise SystemExit("no feasible touchdown")
peak = np.abs(plan.torques).max(axis=0)
print(f"touchdown: k = {plan.touchdown}, x = {plan.touchdown_x:.4f} m")
print(f"effort: {plan.effort:.4f}")
print(f"peak torques: shoulder {peak[0]:.3f} N m, knee {peak[1]:.3f} N m")
