"""A model predictive controller's constraint rows from the stride planner (thesis 5.2.2-5.2.3).

Plans one stride of the front leg, writes the SDFE halfspaces of its samples as the constraint
rows of a force-sequence QP (``z = (F_0x, F_0y, F_1x, ...)``, ``l <= A z <= u``, the CSC layout
OSQP takes; docs/constraints.md), then asks OSQP for the forces nearest to three times the demand that
the leg can deliver from the same touchdown. The C++ counterpart is
cpp/examples/mpc_constraints.cpp (the same rows, allocation-free, in a 1 kHz loop).
"""

from __future__ import annotations

import numpy as np
import osqp
import scipy.sparse

import strideplan as sp

table = sp.load_table(sp.shipped_table("front"))
s, height, speed = 20, float(table.heights[table.n_heights // 2]), 2.0
t = (np.arange(s) + 0.5) / s
peak = 100.0  # body demand [N]: a small fore-aft push, a parabolic vertical force
forces = np.column_stack([0.1 * peak * (2 * t - 1), 4 * peak * t * (1 - t)])

plan = sp.Planner(table).plan(forces, height=height, velocity=speed)
if not plan.feasible:
    raise SystemExit("no feasible touchdown")
A, b = plan.constraints()  # (s, 8, 2), (s, 8): A[j] @ F_j <= b[j]
qp = sp.constraints.osqp_layout(A, b)
print(f"stride h={height:g} m v={speed:g} m/s s={s}: touchdown k={plan.touchdown}")
print(f"QP {qp.A.shape[0]} x {qp.A.shape[1]}, {qp.A.nnz} nonzeros")
z = forces.ravel()
print(f"smallest slack of the demanded forces {np.min(qp.u - qp.A @ z):.4g} (>= 0: inside)")

# The deliverable forces nearest to three times the demand: min |z - 3 z_d|^2 s.t. l <= A z <= u.
target = 3.0 * z
solver = osqp.OSQP()
solver.setup(
    P=scipy.sparse.identity(2 * s, format="csc"),
    q=-target,
    A=qp.A,
    l=qp.l,
    u=qp.u,
    verbose=False,
    eps_abs=1e-9,
    eps_rel=1e-9,
)
res = solver.solve()
z_star = res.x
print(f"OSQP: {res.info.status}, largest row excess {max(0.0, np.max(qp.A @ z_star - qp.u)):.1e}")
print(f"distance to three times the demand {np.linalg.norm(z_star - target):.2f} N")
print(f"peak vertical force delivered {z_star[1::2].max():.1f} N of {target[1::2].max():.1f} N")
