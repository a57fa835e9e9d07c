"""Shared pieces of the strideplan benchmarks (bench/README.md).

* the benchmark cases (tables, heights, speeds and stride demands), written to a plain-text case file
  that ``bench/cpp/bench_plan.cpp`` reads, so C++ and Python time exactly the same plans;
* the numpy reference planner (baseline b): the whole capability matrix with array
  operations from the table's coefficients, then the diagonal search;
* the direct planner (baseline c): the SDFE recomputed each plan from the leg's dynamics with
  :func:`strideplan.sdfe_points` (no table), then the same tests;
* the per-state Pinocchio loop used as the tabulation baseline, and the state it computes
  (:func:`pin_leg_state`), which the feasibility bench gives pycapacity.

Cross-validated: the reference and direct planners against the C++ planner (same touchdown,
same capability matrix) in ``test_bench_planner.py``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

import strideplan as sp

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("STRIDEPLAN_BENCH_BUILD", ROOT / "build" / "bench"))
SHIPPED_FRONT = ROOT / "tables" / "front_leg.sptable"
LARGE_TABLE = BUILD / "front_p200.sptable"
FRONT_V2 = BUILD / "front_leg_v2.sptable"
CASE_FILE = BUILD / "cases.txt"

FloatArray = NDArray[np.float64]


# ----------------------------------------------------------------------------- cases
@dataclass(frozen=True)
class Demand:
    """One plan() input: shoulder height and speed, and the (s, 2) body-force samples."""

    height: float
    velocity: float
    forces: FloatArray


@dataclass(frozen=True)
class Case:
    """A benchmark case: a table file and the demands cycled through by the timing loop."""

    name: str
    table: Path
    positions: int
    samples: int
    demands: tuple[Demand, ...]


def large_table(path: Path = LARGE_TABLE) -> Path:
    """The P = 200 table of the larger case (front leg, x = linspace(-0.30, 0.30, 200)).

    Tabulated once and cached in the build directory (the file is regenerated when missing).
    """
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        table = sp.tabulate(
            sp.Leg.front(),
            heights=np.round(np.arange(0.35, 0.50 + 1e-9, 0.025), 6),
            velocities=[0.0, 15.0],
            x=np.linspace(-0.30, 0.30, 200),
        )
        table.save(path)
    return path


def front_v2_table(path: Path = FRONT_V2) -> Path:
    """The shipped front table's grid in format version 2 (its joint rates added, the other 32
    coefficients bit for bit the shipped ones), for the supply-limited case; cached."""
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        t = sp.load_table(SHIPPED_FRONT)
        table = sp.tabulate(
            t.leg,
            heights=t.heights,
            velocities=[t.v_min, t.v_max],
            x=t.x,
            format_version=2,
        )
        if not np.array_equal(table.coeffs[..., :32], t.coeffs):
            raise RuntimeError("the version-2 front table does not reproduce the shipped one")
        table.save(path)
    return path


def stride_demand(
    table: sp.Table, height: float, velocity: float, s: int, k0: int, peak: float, fore_aft: float
) -> FloatArray:
    """A stride demand that touchdown ``k0`` can just about deliver.

    ``F_j = F_zf(x_{k0+j}) + d_j``: the leg's own zero-foot-force body force along touchdown
    ``k0``'s stride plus a foot force ``d`` of the thesis's shape (``profiles``): a parabolic
    vertical of peak ``peak`` [N] and a zero-impulse cubic fore-aft (braking then propulsion)
    of ``fore_aft`` times the vertical, sampled at the middle of each of the ``s`` intervals
    ``tau_j = (j + 1/2) / s`` (the endpoints of the parabola are zero foot force, which the
    strict contact test of docs/design.md rejects).
    """
    tau = (np.arange(s) + 0.5) / s
    p = 4.0 * tau * (1.0 - tau)  # unit-peak parabola
    c = -(1.0 - 2.0 * tau) * p  # braking first, |F_x| <= fore_aft F_y
    d = np.stack([fore_aft * peak * c, peak * p], axis=1)
    c_tab, _ = table.cells(height)
    v2 = velocity * velocity
    fzf = c_tab[k0 : k0 + s, 8:10] + v2 * c_tab[k0 : k0 + s, 10:12]
    return np.ascontiguousarray(fzf + d)


def build_cases(quick: bool = False, shipped_only: bool = False) -> list[Case]:
    """The benchmark cases: the thesis case (P = 50, s = 20) and P = 200, s = 40; and the
    thesis case on the version-2 front table with the 48 V supply limit (``thesis_supply``:
    bench_plan.cpp sets the thesis's HT05001 drives for a case named ``*_supply``; same demands).

    Each has 8 demands (speeds 3..8 m/s, touchdowns spread over the workspace, vertical peaks
    300..800 N, fore-aft 0.2..0.4 of it) cycled by the timing loop so that the branch predictor
    cannot learn one input. Thesis case: all 8 feasible, 1..8 feasible touchdowns of 31; large
    case: 5 of 8 feasible (the others scan every touchdown and find none). ``shipped_only``: the
    cases on the shipped table (thesis, thesis_blend), without tabulating the large and the
    version-2 tables.
    """
    del quick  # same inputs in quick mode: only the iteration counts change
    out = []
    specs = [
        ("thesis", SHIPPED_FRONT, 20, 0.45),  # on a height row
        ("thesis_blend", SHIPPED_FRONT, 20, 0.4375),  # between two rows: blended coefficients
    ]
    if not shipped_only:
        specs.append(("thesis_supply", front_v2_table(), 20, 0.45))  # the thesis case, 48 V
        specs.append(("large", large_table(), 40, 0.45))
    for name, path, s, h in specs:
        table = sp.load_table(path)
        p = table.n_positions
        rng = np.random.default_rng(4)
        demands = []
        for n in range(8):
            v = 3.0 + 5.0 * n / 7.0
            k0 = round((0.25 + 0.5 * rng.random()) * (p - s))
            peak = float(rng.uniform(300.0, 800.0))
            fore_aft = float(rng.uniform(0.2, 0.4))
            demands.append(Demand(h, v, stride_demand(table, h, v, s, k0, peak, fore_aft)))
        out.append(Case(name, path, p, s, tuple(demands)))
    return out


def write_case_file(cases: list[Case], path: Path = CASE_FILE) -> Path:
    """Plain-text cases for bench_plan.cpp: ``case NAME TABLE P S N`` then N ``demand`` lines
    ``demand H V fx0 fy0 fx1 fy1 ...`` (``%.17g``, so C++ reads the same doubles)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["# strideplan benchmark cases (bench/python/benchlib.py); regenerated by bench/run.sh"]
    for c in cases:
        lines.append(f"case {c.name} {c.table} {c.positions} {c.samples} {len(c.demands)}")
        for d in c.demands:
            vals = " ".join(f"{v:.17g}" for v in d.forces.ravel())
            lines.append(f"demand {d.height:.17g} {d.velocity:.17g} {vals}")
    path.write_text("\n".join(lines) + "\n")
    return path


# ----------------------------------------------------------------------------- reference planner
@dataclass(frozen=True)
class RefPlan:
    """Result of a reference plan (same meaning as strideplan's Plan)."""

    feasible: bool
    touchdown: int
    torques: FloatArray | None
    effort: float
    capability: NDArray[np.bool_]


def _test_all(
    tinv: FloatArray,
    fza: FloatArray,
    fzf: FloatArray,
    valid: NDArray[np.bool_],
    forces: FloatArray,
    limits: tuple[float, float, float],
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """Capability matrix (P, s) and torques of every (position, sample) pair, vectorised."""
    tsm, tkm, mu = limits
    fx = forces[None, :, 0]
    fy = forces[None, :, 1]
    ax = fx - fza[:, 0, None]
    ay = fy - fza[:, 1, None]
    ts = tinv[:, 0, None] * ax + tinv[:, 1, None] * ay
    tk = tinv[:, 2, None] * ax + tinv[:, 3, None] * ay
    dx = fx - fzf[:, 0, None]
    dy = fy - fzf[:, 1, None]
    cap = (np.abs(ts) <= tsm) & (np.abs(tk) <= tkm) & (dy > 0.0) & (np.abs(dx) <= mu * dy)
    cap &= valid[:, None]
    return cap, ts, tk


def _select(
    cap: NDArray[np.bool_], ts: FloatArray, tk: FloatArray, tsm: float, tkm: float
) -> RefPlan:
    """Diagonal search of the capability matrix: feasible touchdowns, least effort."""
    p, s = cap.shape
    k = np.arange(p - s + 1)[:, None]
    j = np.arange(s)[None, :]
    rows = k + j
    ok = cap[rows, j].all(axis=1)
    if not ok.any():
        return RefPlan(False, -1, None, 0.0, cap)
    e = (
        (tsm * tsm - ts[rows, j] ** 2) / (2 * tsm * tsm)
        + (tkm * tkm - tk[rows, j] ** 2) / (2 * tkm * tkm)
    ).sum(axis=1)
    e = np.where(ok, e, -np.inf)
    best = int(np.argmax(e))  # ties: the smallest k
    tq = np.stack([ts[best + np.arange(s), np.arange(s)], tk[best + np.arange(s), np.arange(s)]], 1)
    return RefPlan(True, best, tq, float(e[best]), cap)


class ReferencePlanner:
    """The numpy reference planner on a table's coefficients (baseline b).

    Per plan: blend the height rows, build ``F_za``, ``F_zf`` for the speed, test every
    (position, sample) pair with array operations, then search the diagonals.
    """

    def __init__(self, table: sp.Table) -> None:
        self.table = table
        self.limits = (table.ts_max, table.tk_max, table.mu)

    def plan(self, forces: FloatArray, height: float, velocity: float) -> RefPlan:
        c, valid = self.table.cells(height)
        v2 = velocity * velocity
        fza = c[:, 4:6] + v2 * c[:, 6:8]
        fzf = c[:, 8:10] + v2 * c[:, 10:12]
        cap, ts, tk = _test_all(c[:, 0:4], fza, fzf, valid, forces, self.limits)
        return _select(cap, ts, tk, self.limits[0], self.limits[1])


class DirectPlanner:
    """The SDFE computed directly each plan, without tables (baseline c).

    Per plan: :func:`strideplan.sdfe_points` for the P positions at (h, v) (inverse kinematics,
    joint rates, screw-theory dynamics), then the same tests and search as the reference.
    """

    def __init__(self, table: sp.Table) -> None:
        self.leg = table.leg
        self.x = table.x
        self.limits = (table.ts_max, table.tk_max, table.mu)

    def plan(self, forces: FloatArray, height: float, velocity: float) -> RefPlan:
        pts = sp.sdfe_points(self.leg, self.x, height, velocity)
        tinv = pts["Tinv"].reshape(-1, 4)
        cap, ts, tk = _test_all(tinv, pts["F_za"], pts["F_zf"], pts["valid"], forces, self.limits)
        return _select(cap, ts, tk, self.limits[0], self.limits[1])


# ----------------------------------------------------------------------------- pinocchio loop
def front_leg_pin_model() -> object:
    """Pinocchio model of the front leg's stance chain (bench/cpp/bench_plan.cpp builds the same
    one in C++): prismatic x and y shoulder carriers, revolute shoulder and knee, armature = drive
    inertias, gravity -y."""
    import pinocchio as pin

    leg = sp.Leg.front()
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    jx = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "carrier_x")
    jy = model.addJoint(jx, pin.JointModelPY(), pin.SE3.Identity(), "carrier_y")
    parent = jy
    place = pin.SE3.Identity()
    for k, link in enumerate(leg.links):
        jid = model.addJoint(parent, pin.JointModelRZ(), place, f"joint{k}")
        inertia = np.diag([1e-12, 1e-12, link.inertia])
        model.appendBodyToJoint(
            jid, pin.Inertia(link.mass, np.array([link.com, 0.0, 0.0]), inertia), pin.SE3.Identity()
        )
        place = pin.SE3(np.eye(3), np.array([link.length, 0.0, 0.0]))
        parent = jid
    model.armature = np.array([0.0, 0.0, *leg.drive_inertia])
    return model


def pin_leg_state(
    model: object, data: object, lengths: tuple[float, float], x: float, h: float, v: float
) -> tuple[FloatArray, FloatArray] | None:
    """The front leg's stance state at shoulder ``(x, h)``, speed ``v``, with Python Pinocchio.

    Closed-form inverse kinematics of the 2-link leg (elbow behind), joint rates and accelerations
    from the pinned foot, one RNEA (armature included) at zero foot force. Returns the foot
    Jacobian w.r.t. the actuated joints ``J`` (2, 2) and the generalised forces
    ``n = (n_s, n_u)`` (4,), or None out of reach (or on the straight, singular leg); joint limits
    and the Jacobian's condition are not checked.
    """
    import pinocchio as pin

    l1, l2 = lengths
    dxf, dyf = -x, -h  # foot relative to the shoulder
    c2 = (dxf * dxf + dyf * dyf - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if not -1.0 < c2 < 1.0:
        return None
    q2 = math.acos(c2)
    q1 = math.atan2(dyf, dxf) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    s1, c1 = math.sin(q1), math.cos(q1)
    s12, c12 = math.sin(q1 + q2), math.cos(q1 + q2)
    jac = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    ud = -np.linalg.solve(jac, np.array([v, 0.0]))
    w1, w12 = ud[0], ud[0] + ud[1]
    bias = -np.array(
        [l1 * c1 * w1 * w1 + l2 * c12 * w12 * w12, l1 * s1 * w1 * w1 + l2 * s12 * w12 * w12]
    )
    udd = -np.linalg.solve(jac, bias)
    q = np.array([x, h, q1, q2])
    qd = np.array([v, 0.0, ud[0], ud[1]])
    qdd = np.array([0.0, 0.0, udd[0], udd[1]])
    return jac, np.asarray(pin.rnea(model, data, q, qd, qdd))


def pin_four_points_loop(model: object, xs: FloatArray, hs: FloatArray, v: float) -> FloatArray:
    """The four SDFE points of each state, one state at a time with Python Pinocchio.

    Per state (:func:`pin_leg_state`; states out of reach are skipped and left zero): the
    generalised forces ``n`` at zero foot force, then ``F_zf = -n_s``, ``F_g = J_u^-T (n_u - tau)``,
    ``F_b = F_g - n_s`` for ``tau`` = 0, (1, 0), (0, 1). Returns (N, 4, 2):
    F_zf, F_za, F_10, F_01.
    """
    data = model.createData()  # type: ignore[attr-defined]
    leg = sp.Leg.front()
    lengths = (leg.links[0].length, leg.links[1].length)
    out = np.zeros((xs.size, 4, 2))
    e1 = np.array([1.0, 0.0])
    e2 = np.array([0.0, 1.0])
    for n in range(xs.size):
        state = pin_leg_state(model, data, lengths, float(xs[n]), float(hs[n]), v)
        if state is None:
            continue  # an invalid state: zeros
        jac, gen = state
        n_s, n_u = gen[:2], gen[2:]
        jt = jac.T
        out[n, 0] = -n_s
        out[n, 1] = np.linalg.solve(jt, n_u) - n_s
        out[n, 2] = np.linalg.solve(jt, n_u - e1) - n_s
        out[n, 3] = np.linalg.solve(jt, n_u - e2) - n_s
    return out


def merge_results(path: Path, key: str, value: object) -> None:
    """Add ``key: value`` to the JSON summary the Python benches share with bench/run.sh."""
    data = json.loads(path.read_text()) if path.is_file() else {}
    data[key] = value
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


#: ``report`` (bench/run.sh --report-times, what CI runs): a missed wall-time goal is listed in
#: BUILD/time_misses.txt and the report instead of failing the bench.
REPORT_TIMES = os.environ.get("STRIDEPLAN_BENCH_TIMES", "") == "report"


def time_goal(met: bool, what: str, summary: object = None) -> None:
    """Assert a wall-time budget or ratio ``what``, or under ``--report-times`` record a miss.

    Only wall times go through here: on a shared host another job's load moves them, so CI
    reports them; agreement checks and counts are plain asserts and always fail the bench.
    """
    if met:
        return
    if REPORT_TIMES:
        BUILD.mkdir(parents=True, exist_ok=True)
        with (BUILD / "time_misses.txt").open("a") as f:
            f.write(f"{what} (missed)\n")
        print(f"wall-time goal missed, reported: {what}: {summary}")
        return
    raise AssertionError(f"{what}: {summary}")


if __name__ == "__main__":
    # `python bench/python/benchlib.py [CASE_FILE]`: (re)write the case file for bench_plan.cpp
    # (tabulating the P = 200 table first if it is missing).
    import sys

    print(write_case_file(build_cases(), Path(sys.argv[1]) if len(sys.argv) > 1 else CASE_FILE))
