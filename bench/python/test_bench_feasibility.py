"""One feasibility check: is this body force inside the SDFE of this state?

Run: ``pytest bench/python/test_bench_feasibility.py`` (pytest-benchmark; ``bench/run.sh`` runs it
after the C++ bench and passes its JSON in ``STRIDEPLAN_BENCH_CPP_JSON``).

The planner answers P x s such questions per plan (its capability matrix R: entry (i, j) is
"sample j's force inside the SDFE at position i", thesis 5.2.3), so its cost per check is the
full-R plan's time over the P s entries, the state taken from the table included. The
alternatives a user would pick for one check, each given what it needs of the state once
(outside the timing), in the same run:

* numpy: ``np.all(A @ F <= b)`` on the state's eight rows (:meth:`strideplan.Planner.constraints`
  at ``k = i``, one sample: docs/constraints.md);
* OSQP: the nearest force inside the same rows, ``min |z - F|^2 / 2`` s.t. ``A z <= b``, set up
  once (:func:`strideplan.constraints.osqp_layout`'s fixed pattern) and per check updated
  (``q``, ``Ax``, ``u``) and solved; inside iff the solution is ``F`` (within 1e-6 N);
* scipy ``linprog`` (HiGHS): the feasibility LP ``A z <= b`` with ``z`` bounded to ``F``, the
  load row left out when it is ``+inf`` (``linprog`` takes no infinite bound); inside iff
  optimal;
* pycapacity's force polytope (``pycapacity.robot.force_polytope``, then ``find_halfplanes`` and
  ``H f <= d``): ``{f : tau_min <= J^T f + tau_bias <= tau_max}`` from the foot Jacobian ``J``,
  the torque limits and ``tau_bias = n_u``, both from Python Pinocchio at the state
  (:func:`benchlib.pin_leg_state`), with ``f = -(F + n_s)`` the force the foot applies to the
  ground. It models the torque box only: not the contact and friction rows, the load or supply
  limits, nor (pycapacity has no such term) the body-force offset ``F_zf = -n_s``, which is added
  here. Its agreement is checked where comparable: with the planner's torque rows (0..3), at
  valid states.

The test set: pairs (position, sample) of the thesis case's 8 demands (P = 50, s = 20,
h = 0.45 m, where every position is a valid state), 200 inside and 200 outside by the
planner's full R, drawn with a fixed seed from the pairs farther than 1e-3 N from every
constraint line (room for the solvers' tolerances: OSQP's 1e-9, HiGHS's 1e-7; docs/constraints.md:
within 1e-9 of a boundary the rows and the test may differ). Asserted: every alternative gives
the planner's answer on every pair of the set. Reported: how many of the candidate pairs the
band left out, and on how many pairs of the set the torque box alone (pycapacity's model)
differs from the SDFE (where contact or friction decides).
"""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from itertools import cycle
from pathlib import Path
from typing import Any

import benchlib as bl
import numpy as np
import osqp
import pytest
import scipy.optimize
import scipy.sparse
from numpy.typing import NDArray

import strideplan as sp
from strideplan import _core

with warnings.catch_warnings():
    # pycapacity imports numpy.matlib, which warns when imported (pycapacity 2.1).
    warnings.filterwarnings("ignore", "Importing from numpy.matlib", PendingDeprecationWarning)
    import pycapacity.robot

QUICK = os.environ.get("STRIDEPLAN_BENCH_QUICK", "") not in ("", "0")
BAND_N = 1e-3  # pairs closer than this to a constraint line [N] are left out of the test set
N_EACH = 200  # inside and outside pairs in the test set
RESULTS: dict[str, float] = {}


@dataclass(frozen=True)
class Pair:
    """One check: body force ``force`` at position ``i`` of demand ``d`` (height, speed), the
    planner's answer, the state's eight rows, and the state's foot Jacobian and generalised
    forces from Pinocchio (None where the planner's state is invalid)."""

    d: int
    i: int
    j: int
    force: NDArray[np.float64]
    inside: bool
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    jac: NDArray[np.float64] | None
    gen: NDArray[np.float64] | None


def _distance_to_lines(
    A: NDArray[np.float64], b: NDArray[np.float64], f: NDArray[np.float64]
) -> float:
    """Smallest distance [N] from ``f`` to the line of a finite, nonzero row (inf: none)."""
    norms = np.linalg.norm(A, axis=1)
    ok = np.isfinite(b) & (norms > 0.0)
    if not ok.any():
        return float("inf")
    return float(np.min(np.abs(b[ok] - A[ok] @ f) / norms[ok]))


@pytest.fixture(scope="module")
def case() -> bl.Case:
    return next(c for c in bl.build_cases(shipped_only=True) if c.name == "thesis")


@pytest.fixture(scope="module")
def pairs(case: bl.Case) -> list[Pair]:
    """The test set (module docstring), 2 N_EACH pairs, inside and outside alternating."""
    planner = sp.Planner(case.table, max_samples=case.samples)
    table = sp.load_table(case.table)
    leg = sp.Leg.front()  # the model of bl.front_leg_pin_model
    assert table.leg == leg
    lengths = (leg.links[0].length, leg.links[1].length)
    model = bl.front_leg_pin_model()
    data = model.createData()  # type: ignore[attr-defined]
    x = table.x
    inside: list[Pair] = []
    outside: list[Pair] = []
    for d, dm in enumerate(case.demands):
        plan = planner.plan(dm.forces, height=dm.height, velocity=dm.velocity, capability=True)
        cap = np.asarray(plan.capability)
        for i in range(case.positions):
            A, b = planner.constraints(i, 1, height=dm.height, velocity=dm.velocity)
            valid = bool(np.any(A[0] != 0.0))  # unreachable states: A = 0, b = -1
            state = bl.pin_leg_state(model, data, lengths, float(x[i]), dm.height, dm.velocity)
            assert valid <= (state is not None)
            for j in range(case.samples):
                f = dm.forces[j]
                if valid and _distance_to_lines(A[0], b[0], f) < BAND_N:
                    continue
                p = Pair(
                    d,
                    i,
                    j,
                    np.ascontiguousarray(f),
                    bool(cap[i, j]),
                    A[0].copy(),
                    b[0].copy(),
                    state[0] if valid and state else None,
                    state[1] if valid and state else None,
                )
                (inside if p.inside else outside).append(p)
    rng = np.random.default_rng(28)
    assert len(inside) >= N_EACH
    assert len(outside) >= N_EACH
    ins = [inside[k] for k in rng.choice(len(inside), N_EACH, replace=False)]
    outs = [outside[k] for k in rng.choice(len(outside), N_EACH, replace=False)]
    RESULTS["candidates"] = len(inside) + len(outside)
    RESULTS["band_excluded"] = case.positions * case.samples * len(case.demands) - (
        len(inside) + len(outside)
    )
    return [p for pair in zip(ins, outs, strict=True) for p in pair]


# ----------------------------------------------------------------------------- the checks
def numpy_check(p: Pair) -> bool:
    """All eight rows met: ``A F <= b``."""
    return bool(np.all(p.A @ p.force <= p.b))


class OsqpCheck:
    """The projection QP of one state's rows, set up once, updated per check."""

    def __init__(self) -> None:
        zero = (np.zeros((1, 8, 2)), np.zeros((1, 8)))
        self.layout = sp.constraints.osqp_layout(zero)
        self.solver = osqp.OSQP()
        self.solver.setup(
            scipy.sparse.identity(2, format="csc"),
            np.zeros(2),
            self.layout.A,
            self.layout.l,
            self.layout.u,
            verbose=False,
            eps_abs=1e-9,
            eps_rel=1e-9,
            polishing=False,
        )
        self.solved = osqp.SolverStatus.OSQP_SOLVED

    def prepared(
        self, p: Pair
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The update of a check: ``q = -F``, the CSC values of ``A``, ``u = b``."""
        lay = sp.constraints.osqp_layout((p.A[None], p.b[None]))
        assert np.array_equal(lay.A.indices, self.layout.A.indices)
        return -p.force, lay.A.data.copy(), lay.u.copy()

    def __call__(
        self, q: NDArray[np.float64], ax: NDArray[np.float64], u: NDArray[np.float64]
    ) -> bool:
        self.solver.update(q=q, Ax=ax, u=u)
        res = self.solver.solve(raise_error=False)
        if res.info.status_val != self.solved:
            return False  # primal infeasible: an unreachable state
        return bool(np.max(np.abs(res.x + q)) <= 1e-6)


def linprog_prepared(p: Pair) -> dict[str, Any]:
    """linprog's arguments for a check: the finite rows, ``z`` bounded to ``F``."""
    keep = np.isfinite(p.b)
    return {
        "c": np.zeros(2),
        "A_ub": p.A[keep],
        "b_ub": p.b[keep],
        "bounds": [(float(p.force[0]),) * 2, (float(p.force[1]),) * 2],
        "method": "highs",
    }


def linprog_check(kw: dict[str, Any]) -> bool:
    """Feasible (status 0) or not (status 2: infeasible)."""
    res = scipy.optimize.linprog(**kw)
    assert res.status in (0, 2), res.message
    return bool(res.status == 0)


def pycapacity_prepared(p: Pair, limits: tuple[float, float]) -> tuple[Any, ...]:
    """pycapacity's inputs for a check: ``J``, the torque limits, ``tau_bias = n_u`` and the
    force the foot applies to the ground, ``f = -(F + n_s)``."""
    assert p.jac is not None
    assert p.gen is not None
    tmax = np.array(limits)
    return p.jac, tmax, -tmax, p.gen[2:].copy(), -(p.force + p.gen[:2])


def pycapacity_check(
    jac: NDArray[np.float64],
    tmax: NDArray[np.float64],
    tmin: NDArray[np.float64],
    bias: NDArray[np.float64],
    f: NDArray[np.float64],
) -> bool:
    """The state's force polytope, its halfplanes, then ``H f <= d``."""
    poly = pycapacity.robot.force_polytope(jac, tmax, tmin, bias)
    poly.find_halfplanes()
    return bool(np.all(poly.H @ f <= poly.d.ravel()))


def torque_rows_check(p: Pair) -> bool:
    """The planner's torque rows only (0..3): what pycapacity's polytope models."""
    return bool(np.all(p.A[:4] @ p.force <= p.b[:4]))


# ----------------------------------------------------------------------------- agreement
def test_agreement(pairs: list[Pair], case: bl.Case) -> None:
    """Each alternative gives the planner's answer on every pair of the test set (pycapacity:
    the planner's torque rows, at valid states)."""
    table = sp.load_table(case.table)
    osqp_check = OsqpCheck()
    assert sum(p.inside for p in pairs) == N_EACH
    for p in pairs:
        assert numpy_check(p) == p.inside, (p.d, p.i, p.j)
        assert osqp_check(*osqp_check.prepared(p)) == p.inside, (p.d, p.i, p.j)
        assert linprog_check(linprog_prepared(p)) == p.inside, (p.d, p.i, p.j)
    comparable = [p for p in pairs if p.jac is not None]
    limits = (table.ts_max, table.tk_max)
    box = [torque_rows_check(p) for p in comparable]
    assert any(box)
    assert not all(box)
    for p, want in zip(comparable, box, strict=True):
        assert pycapacity_check(*pycapacity_prepared(p, limits)) == want, (p.d, p.i, p.j)
    RESULTS["pycapacity_pairs"] = len(comparable)
    RESULTS["pycapacity_torque_box_differs_from_R"] = sum(
        w != p.inside for p, w in zip(comparable, box, strict=True)
    )


# ----------------------------------------------------------------------------- timing
def _cycled(items: list[Any], check: Callable[..., bool], star: bool) -> Callable[[], bool]:
    it = cycle(items)
    if star:
        return lambda: check(*next(it))
    return lambda: check(next(it))


def test_planner_full_capability(benchmark: Any, case: bl.Case) -> None:
    """The planner's plan with the full R through the binding (``_core.Planner.plan``): per check,
    this over P s (an upper bound of the C++ figure, which bench_plan.cpp's JSON gives)."""
    status, tab = _core.load_table(str(case.table))
    assert int(status) == 0
    planner = _core.Planner(tab, _core.Capacity(tab.n_positions, case.samples))
    out = _core.PlanResult(planner.capacity)
    opt = _core.PlanOptions(True)
    inputs = cycle([(d.forces, d.height, d.velocity) for d in case.demands])

    def call() -> Any:
        f, h, v = next(inputs)
        return planner.plan(f, h, v, out, opt)

    for _ in range(2000):
        call()
    assert int(benchmark(call)) == 0
    RESULTS["binding_full"] = benchmark.stats.stats.median


def test_numpy_halfspaces(benchmark: Any, pairs: list[Pair]) -> None:
    """numpy: ``np.all(A @ F <= b)`` on the state's rows."""
    benchmark(_cycled(pairs, numpy_check, star=False))
    RESULTS["numpy"] = benchmark.stats.stats.median


def test_osqp(benchmark: Any, pairs: list[Pair]) -> None:
    """OSQP: update and solve the projection QP (set up once)."""
    check = OsqpCheck()
    benchmark(_cycled([check.prepared(p) for p in pairs], check, star=True))
    RESULTS["osqp"] = benchmark.stats.stats.median


def test_pycapacity(benchmark: Any, pairs: list[Pair], case: bl.Case) -> None:
    """pycapacity: the state's force polytope, its halfplanes and the membership test."""
    table = sp.load_table(case.table)
    limits = (table.ts_max, table.tk_max)
    items = [pycapacity_prepared(p, limits) for p in pairs if p.jac is not None]
    benchmark.pedantic(
        _cycled(items, pycapacity_check, star=True),
        rounds=50 if QUICK else 400,
        iterations=1,
        warmup_rounds=5,
    )
    RESULTS["pycapacity"] = benchmark.stats.stats.median


def test_linprog(benchmark: Any, pairs: list[Pair]) -> None:
    """scipy.optimize.linprog (HiGHS): the feasibility LP."""
    items = [linprog_prepared(p) for p in pairs]
    benchmark.pedantic(
        _cycled(items, linprog_check, star=False),
        rounds=50 if QUICK else 400,
        iterations=1,
        warmup_rounds=5,
    )
    RESULTS["linprog"] = benchmark.stats.stats.median


def _cpp_full_median_us() -> float | None:
    """The C++ full-R plan's median [us] from bench_plan.cpp's JSON, when bench/run.sh gave it."""
    path = os.environ.get("STRIDEPLAN_BENCH_CPP_JSON")
    if not path or not Path(path).is_file():
        return None
    cases = {c["name"]: c for c in json.loads(Path(path).read_text())["cases"]}
    return float(cases["thesis_full"]["median_us"]) if "thesis_full" in cases else None


def test_summary(case: bl.Case) -> None:
    """Per check: the planner's cost per entry and each alternative's, written for report.py."""
    needed = ("binding_full", "numpy", "osqp", "pycapacity", "linprog", "pycapacity_pairs")
    if any(k not in RESULTS for k in needed):
        pytest.fail("run the whole file: the summary needs every test above")
    entries = case.positions * case.samples
    cpp_full = _cpp_full_median_us()
    per_entry_us = (cpp_full if cpp_full is not None else RESULTS["binding_full"] * 1e6) / entries
    summary: dict[str, Any] = {
        "entries_per_plan": entries,
        "planner_full_us": cpp_full if cpp_full is not None else RESULTS["binding_full"] * 1e6,
        "planner_source": "bench_plan.cpp JSON (thesis_full)"
        if cpp_full is not None
        else "binding call (upper bound)",
        "planner_binding_full_us": RESULTS["binding_full"] * 1e6,
        "planner_per_entry_ns": per_entry_us * 1e3,
        "test_pairs": 2 * N_EACH,
        "candidates": RESULTS["candidates"],
        "band_excluded": RESULTS["band_excluded"],
        "band_n": BAND_N,
        "pycapacity_pairs": RESULTS["pycapacity_pairs"],
        "pycapacity_torque_box_differs_from_R": RESULTS["pycapacity_torque_box_differs_from_R"],
        "quick": QUICK,
    }
    for key in ("numpy", "osqp", "pycapacity", "linprog"):
        summary[f"{key}_us"] = RESULTS[key] * 1e6
        summary[f"{key}_over_planner_entry"] = RESULTS[key] * 1e6 / per_entry_us
    bl.merge_results(bl.BUILD / "python_summary.json", "feasibility", summary)
    print(json.dumps(summary, indent=2))
