"""Prototype: where the tabulation time goes and what closes the issue-2 goal (bench/README.md).

``python bench/python/proto_tabulate.py [--json PATH]`` times, on the shipped front table's grid
(7 heights x 50 positions), ``strideplan.tabulate`` and three variants that copy its algorithm
(``tabulate._cell_coefficients`` -> ``sdfe_points`` -> ``stance_state`` -> ``solve_ik``) with one
change each, and checks that each gives the library's coefficients (max relative difference):

* ``batched``: every cell of every row in one call instead of one call per height row;
* ``ik_once``: + inverse kinematics solved once per cell; the library solves it for each of the 6
  basis states of a cell (``np.tile(x, 6)``), i.e. 6 times for the same (x, h);
* ``closed_form``: + the 2-link closed-form inverse kinematics (same branch and validity rule:
  joint limits, Jacobian condition, knee side) instead of grid search + 40 Newton steps.

Not a test: a measurement for the owner of python/strideplan/kinematics.py and tabulate.py.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import strideplan as sp
from strideplan import kinematics as kin
from strideplan.dynamics import (
    bias_forces,
    gravity_forces,
    mass_matrix,
    point_jacobian,
    point_jacobian_bias,
)

tabmod = importlib.import_module("strideplan.tabulate")  # the module (the package re-exports
# its function under the same name)
HEIGHTS = np.round(np.arange(0.35, 0.50 + 1e-9, 0.025), 6)
X = np.linspace(-0.30, 0.30, 50)
BASIS = np.array(
    [[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [1, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    dtype=float,
)


def _state_given_u(leg, x, h, u, valid, vx, vy, ax, ay):  # type: ignore[no-untyped-def]
    """kinematics.stance_state after its solve_ik call (copied), with u given."""
    chain, b = kin.stance_chain(leg)
    U = np.concatenate([np.stack([x, h], axis=1), u], axis=1)
    Q = U @ b.T
    last = chain.n - 1
    jac_u = (point_jacobian(chain, Q, last, chain.length[last]) @ b)[:, :, 2:]
    sd = np.stack([vx, vy], axis=1)
    sdd = np.stack([ax, ay], axis=1)
    safe_j = np.where(valid[:, None, None], jac_u, np.eye(2))
    ud = -np.linalg.solve(safe_j, sd[..., None])[..., 0]
    Ud = np.concatenate([sd, ud], axis=1)
    Qd = Ud @ b.T
    bias = point_jacobian_bias(chain, Q, Qd, last, chain.length[last])
    udd = -np.linalg.solve(safe_j, (sdd + bias)[..., None])[..., 0]
    Udd = np.concatenate([sdd, udd], axis=1)
    Ud[~valid, 2:] = 0.0
    Udd[~valid, 2:] = 0.0
    return kin.StanceState(U, Ud, Udd, Q, Ud @ b.T, Udd @ b.T, jac_u, valid)


def _points(leg, st):  # type: ignore[no-untyped-def]
    """envelope.sdfe_points after its stance_state call (copied): F_zf, F_za, T, Tinv."""
    chain, b = kin.stance_chain(leg)
    m_u = b.T @ mass_matrix(chain, st.Q) @ b
    m_u[:, 2, 2] += leg.drive_inertia[0]
    m_u[:, 3, 3] += leg.drive_inertia[1]
    gen = np.einsum("bij,bj->bi", m_u, st.Udd)
    gen += (bias_forces(chain, st.Q, st.Qd) - gravity_forces(chain, st.Q)) @ b
    n_s, n_u = gen[:, :2], gen[:, 2:]
    jac = np.where(st.valid[:, None, None], st.jac_u, np.eye(2))
    t_mat = -np.linalg.inv(np.swapaxes(jac, 1, 2))
    f_zf = -n_s
    f_za = f_zf - np.einsum("bij,bj->bi", t_mat, n_u)
    return f_zf, f_za, t_mat, -np.swapaxes(jac, 1, 2)


def _coefficients(leg, x, h, ik):  # type: ignore[no-untyped-def]
    """tabulate._cell_coefficients with the IK solved once per cell by ``ik``."""
    n = x.size
    u, valid = ik(leg, x, h)
    b = np.repeat(BASIS, n, axis=0)
    st = _state_given_u(leg, np.tile(x, 6), np.tile(h, 6), np.tile(u, (6, 1)),
                        np.tile(valid, 6), b[:, 0], b[:, 1], b[:, 2], b[:, 3])
    f_zf, f_za, t_mat, tinv = _points(leg, st)
    out = np.zeros((n, 32))
    for f, slots in ((f_za, tabmod._ZA), (f_zf, tabmod._ZF)):
        f = f.reshape(6, n, 2)
        p0 = f[0]
        pxx, pyy = f[1] - p0, f[2] - p0
        out[:, slots["P0"] : slots["P0"] + 2] = p0
        out[:, slots["xx"] : slots["xx"] + 2] = pxx
        out[:, slots["yy"] : slots["yy"] + 2] = pyy
        out[:, slots["xy"] : slots["xy"] + 2] = f[3] - p0 - pxx - pyy
        out[:, slots["ax"] : slots["ax"] + 2] = f[4] - p0
        out[:, slots["ay"] : slots["ay"] + 2] = f[5] - p0
    out[:, 0:4] = tinv[:n].reshape(n, 4)
    out[:, 12:16] = t_mat[:n].reshape(n, 4)
    out[~valid] = 0.0
    return out, valid


def closed_form_ik(leg: sp.Leg, x: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """2-link closed form on the leg's knee side, with solve_ik's validity rule."""
    l1, l2 = leg.links[0].length, leg.links[1].length
    dx, dy = -x, -h
    c2 = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    reach = np.abs(c2) <= 1.0
    q2 = leg.knee_direction * np.arccos(np.clip(c2, -1.0, 1.0))
    q1 = np.arctan2(dy, dx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    q1 = np.where(q1 < -math.pi, q1 + 2 * math.pi, q1)
    u = np.stack([q1, q2], axis=1)
    foot, knee, jac = kin._foot_rel(leg, u)
    sv = np.linalg.svd(jac, compute_uv=False)
    cond = sv[:, -1] / np.maximum(sv[:, 0], 1e-300)
    lims = np.asarray(leg.joint_limits)
    within = np.all((u >= lims[:, 0] - 1e-12) & (u <= lims[:, 1] + 1e-12), axis=1)
    valid = reach & within & (cond >= leg.singularity_tol) & kin._branch_ok(leg, foot, knee)
    return u, valid


def run() -> dict[str, dict[str, float]]:
    leg = sp.Leg.front()
    hh, xx = np.meshgrid(HEIGHTS, X, indexing="ij")
    xs, hs = xx.ravel(), hh.ravel()
    cells = xs.size

    def library() -> np.ndarray:
        return sp.tabulate(leg, heights=HEIGHTS, velocities=[0, 15], x=X).coeffs.reshape(-1, 32)

    def batched() -> np.ndarray:
        return tabmod._cell_coefficients(leg, xs, hs)[0]

    def ik_once() -> np.ndarray:
        return _coefficients(leg, xs, hs, kin.solve_ik)[0]

    def closed_form() -> np.ndarray:
        return _coefficients(leg, xs, hs, closed_form_ik)[0]

    variants: dict[str, Callable[[], np.ndarray]] = {
        "library": library, "batched": batched, "ik_once": ik_once, "closed_form": closed_form,
    }
    ref = library()
    scale = np.maximum(1.0, np.abs(ref))
    out: dict[str, dict[str, float]] = {}
    for name, fn in variants.items():
        fn()
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            c = fn()
            times.append(time.perf_counter() - t0)
        t = float(np.median(times))
        out[name] = {
            "seconds": t,
            "cells_per_second": cells / t,
            "speedup": out["library"]["seconds"] / t if out else 1.0,
            "max_rel_diff": float(np.max(np.abs(c - ref) / scale)),
        }
        print(f"{name:12s} {t * 1e3:9.2f} ms  {cells / t:10.0f} cells/s  "
              f"x{out[name]['speedup']:6.1f}  max rel diff {out[name]['max_rel_diff']:.1e}")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    res = run()
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()
