"""Planner latency through Python, beside the numpy reference and the direct SDFE.

Run: ``pytest bench/python/test_bench_planner.py`` (pytest-benchmark; ``bench/run.sh`` runs it
with the C++ bench first and passes its JSON in ``STRIDEPLAN_BENCH_CPP_JSON``). The plans are the
thesis case of ``bench/cpp/bench_plan.cpp`` (P = 50, s = 20, h = 0.45 m, 8 stride demands at
3..8 m/s, cycled), read from the same case generator (``benchlib.build_cases``).

Measured in one run, per plan: the C++ core through the binding (``_core.Planner.plan`` into a
reused ``PlanResult``, early exit and full capability), the public ``strideplan.Planner.plan``
(which also builds the ``Plan`` record), the harness alone (input cycling and the timer, subtracted
from both), the numpy reference planner and the SDFE recomputed from the leg's dynamics per plan
(``sdfe_points``, no table); a plan's results on demand: the first read of the lazy capability
matrix and ``Plan.required_bus_voltage``; between height rows, the blend beside
``between_rows="exact"`` at a kept height and at a new height each call. Asserted (goals of bench/README.md): the C++ plan is
>= 50x faster than the numpy reference; the binding adds <= 2 us to the C++ call and the public
call <= 1 us (measured against the C++ bench's median when its JSON is given, else the public call
against the binding call of this run); the first read <= 4 us; ``required_bus_voltage`` <= 5 us.

Cross-validated: the reference, the direct planner and the C++ core give the same touchdown and
the same full capability matrix on every demand.
"""

from __future__ import annotations

import json
import os
import timeit
from itertools import count, cycle
from pathlib import Path
from typing import Any

import benchlib as bl
import numpy as np
import pytest

import strideplan as sp
from strideplan import _core
from strideplan.supply import Supply

QUICK = os.environ.get("STRIDEPLAN_BENCH_QUICK", "") not in ("", "0")
# Absolute limits get this slack in quick (CI) mode; ratios are asserted as they are.
SLACK = float(os.environ.get("STRIDEPLAN_BENCH_SLACK", "4" if QUICK else "1"))
OVERHEAD_GOAL_US = 2.0
PUBLIC_OVERHEAD_GOAL_US = 1.0
FIRST_READ_GOAL_US = 4.0
BUS_VOLTAGE_GOAL_US = 5.0
NUMPY_RATIO_GOAL = 50.0
RESULTS: dict[str, float] = {}


@pytest.fixture(scope="module")
def case() -> bl.Case:
    return next(c for c in bl.build_cases() if c.name == "thesis")


@pytest.fixture(scope="module")
def table(case: bl.Case) -> sp.Table:
    return sp.load_table(case.table)


def _core_planner(case: bl.Case, full: bool) -> Any:
    status, tab = _core.load_table(str(case.table))
    assert int(status) == 0
    planner = _core.Planner(tab, _core.Capacity(tab.n_positions, case.samples))
    out = _core.PlanResult(planner.capacity)
    opt = _core.PlanOptions(full)
    inputs = cycle([(d.forces, d.height, d.velocity) for d in case.demands])

    def call() -> Any:
        f, h, v = next(inputs)
        return planner.plan(f, h, v, out, opt)

    return call, (planner, tab)


def test_agreement(case: bl.Case, table: sp.Table) -> None:
    """Reference, direct and C++ planners agree on every demand (touchdown and full R)."""
    ref = bl.ReferencePlanner(table)
    direct = bl.DirectPlanner(table)
    planner = sp.Planner(case.table, max_samples=case.samples)
    for d in case.demands:
        a = ref.plan(d.forces, d.height, d.velocity)
        b = direct.plan(d.forces, d.height, d.velocity)
        c = planner.plan(d.forces, height=d.height, velocity=d.velocity, capability=True)
        assert a.touchdown == b.touchdown == (c.touchdown if c.feasible else -1)
        np.testing.assert_array_equal(a.capability, c.capability)
        np.testing.assert_array_equal(b.capability, c.capability)
        if c.feasible:
            np.testing.assert_allclose(a.torques, c.torques, rtol=1e-12, atol=1e-9)
            assert a.effort == pytest.approx(c.effort, rel=1e-12)


@pytest.mark.parametrize("full", [False, True], ids=["early_exit", "full_capability"])
def test_plan_binding(benchmark: Any, case: bl.Case, full: bool) -> None:
    """The C++ plan through pybind11: ``_core.Planner.plan(forces, h, v, out, opt)``."""
    call, _keep = _core_planner(case, full)
    for _ in range(2000):
        call()  # warm-up
    status = benchmark(call)  # calibrated: many calls per round, median of the rounds
    assert int(status) == 0
    RESULTS["binding_full" if full else "binding"] = benchmark.stats.stats.median


def test_plan_public_api(benchmark: Any, case: bl.Case) -> None:
    """``strideplan.Planner.plan`` as called by default (input checks, Plan record, torques
    copied; the capability matrix left for first access)."""
    planner = sp.Planner(case.table, max_samples=case.samples)
    inputs = cycle(case.demands)

    def call() -> Any:
        d = next(inputs)
        return planner.plan(d.forces, height=d.height, velocity=d.velocity)

    plan = benchmark(call)
    assert plan.feasible
    RESULTS["public"] = benchmark.stats.stats.median


def test_plan_then_lazy_capability(benchmark: Any, case: bl.Case) -> None:
    """``strideplan.Planner.plan`` as by default, then the first read of ``plan.capability``
    (the full matrix evaluated on demand through the planner's reused result): beside the
    public call (early exit) and the binding's full-capability call."""
    planner = sp.Planner(case.table, max_samples=case.samples)
    inputs = cycle(case.demands)

    def call() -> Any:
        d = next(inputs)
        return planner.plan(d.forces, height=d.height, velocity=d.velocity).capability

    cap = benchmark(call)
    assert cap is not None
    assert cap.shape == (planner.table.n_positions, case.samples)
    RESULTS["public_lazy_capability"] = benchmark.stats.stats.median


def test_required_bus_voltage(benchmark: Any) -> None:
    """``Plan.required_bus_voltage()`` of the thesis case's feasible plans under the 48 V supply
    (``thesis_supply``: the table's rates read at each stride's positions only)."""
    case = next(c for c in bl.build_cases() if c.name == "thesis_supply")
    supply = Supply.thesis("front", 48.0)
    planner = sp.Planner(case.table, max_samples=case.samples, supply=supply)
    plans = [planner.plan(d.forces, height=d.height, velocity=d.velocity) for d in case.demands]
    feasible = [p for p in plans if p.feasible]
    assert feasible
    inputs = cycle(feasible)

    def call() -> float:
        return next(inputs).required_bus_voltage()

    volts = benchmark(call)
    assert 0.0 < volts <= 48.0
    RESULTS["required_bus_voltage"] = benchmark.stats.stats.median


@pytest.mark.parametrize("mode", ["blend", "exact", "exact_new_height"])
def test_plan_between_rows(benchmark: Any, mode: str) -> None:
    """The public call between height rows (``thesis_blend``: h = 0.4375 m, between the front
    table's 0.425 and 0.45 m rows): the default blend; ``between_rows="exact"`` at a kept height
    (its row from the direct dynamics computed once, then cached); and exact at a new height
    every call (each call computes its row: the cost a controller pays when the height moves)."""
    case = next(c for c in bl.build_cases(shipped_only=True) if c.name == "thesis_blend")
    table = sp.load_table(case.table)
    planner = sp.Planner(
        table, max_samples=case.samples, between_rows="blend" if mode == "blend" else "exact"
    )
    demands = cycle(case.demands)
    # New heights strictly between the two rows, all different (golden-ratio steps): no call
    # finds its height among the cached ones.
    fresh = (0.4255 + 0.024 * ((k * 0.6180339887498949) % 1.0) for k in count(1))

    def call() -> Any:
        d = next(demands)
        h = next(fresh) if mode == "exact_new_height" else d.height
        return planner.plan(d.forces, height=h, velocity=d.velocity)

    if mode == "exact_new_height":
        plan = benchmark.pedantic(call, rounds=200 if not QUICK else 20, warmup_rounds=2)
    else:
        plan = benchmark(call)
    # What was timed is a plan: some demands feasible, and every feasible plan's torques within
    # the table's limits (the exact rows keep them as the blend does).
    plans = [planner.plan(d.forces, height=d.height, velocity=d.velocity) for d in case.demands]
    assert any(q.feasible for q in plans)
    for q in [plan, *plans]:
        if q.feasible:
            assert np.all(np.abs(q.torques[:, 0]) <= table.ts_max)
            assert np.all(np.abs(q.torques[:, 1]) <= table.tk_max)
    RESULTS[f"between_{mode}"] = benchmark.stats.stats.median


def test_harness(benchmark: Any, case: bl.Case) -> None:
    """The harness alone (cycling the inputs, pytest-benchmark's timer): subtracted from the
    binding and public-API times to give the overheads of the call itself."""
    inputs = cycle([(d.forces, d.height, d.velocity) for d in case.demands])

    def call() -> Any:
        f, _h, _v = next(inputs)
        return f

    benchmark(call)
    RESULTS["harness"] = benchmark.stats.stats.median


def test_reference_numpy(benchmark: Any, case: bl.Case, table: sp.Table) -> None:
    """Baseline (b): the numpy reference planner, whole capability matrix per plan."""
    ref = bl.ReferencePlanner(table)
    inputs = cycle(case.demands)
    last: list[bl.Demand] = []

    def call() -> bl.RefPlan:
        d = next(inputs)
        last[:] = [d]
        return ref.plan(d.forces, d.height, d.velocity)

    benchmark.extra_info["what"] = "numpy reference planner (table coefficients)"
    res = benchmark.pedantic(call, rounds=50 if QUICK else 2000, iterations=1, warmup_rounds=20)
    assert _agrees_with_cpp(res, case, last[0])  # the timed plan is the right one
    RESULTS["numpy"] = benchmark.stats.stats.median


def test_direct_sdfe(benchmark: Any, case: bl.Case, table: sp.Table) -> None:
    """Baseline (c): SDFE recomputed per plan from the dynamics (sdfe_points), no table."""
    direct = bl.DirectPlanner(table)
    inputs = cycle(case.demands)
    last: list[bl.Demand] = []

    def call() -> bl.RefPlan:
        d = next(inputs)
        last[:] = [d]
        return direct.plan(d.forces, d.height, d.velocity)

    res = benchmark.pedantic(call, rounds=8 if QUICK else 64, iterations=1, warmup_rounds=1)
    assert _agrees_with_cpp(res, case, last[0])  # the timed plan is the right one
    RESULTS["direct"] = benchmark.stats.stats.median


def _agrees_with_cpp(res: bl.RefPlan, case: bl.Case, d: bl.Demand) -> bool:
    """Whether a baseline's plan for demand ``d`` is the C++ planner's: the same touchdown (-1:
    infeasible) and, when feasible, the same effort (test_agreement's tolerance)."""
    plan = sp.Planner(case.table, max_samples=case.samples).plan(
        d.forces, height=d.height, velocity=d.velocity
    )
    if not plan.feasible:
        return res.touchdown == -1
    return res.touchdown == plan.touchdown and res.effort == pytest.approx(plan.effort, rel=1e-12)


def _cpp_medians() -> dict[str, float] | None:
    path = os.environ.get("STRIDEPLAN_BENCH_CPP_JSON")
    if not path or not Path(path).is_file():
        return None
    data = json.loads(Path(path).read_text())
    out = {c["name"]: c["median_us"] * 1e-6 for c in data["cases"]}
    out.update(
        {
            c["name"] + ":quiet": c.get("block_median_min_us", c["median_us"]) * 1e-6
            for c in data["cases"]
        }
    )
    return out


def _quiet_binding_time(case: bl.Case) -> float:
    """Best of 7 x 5000 binding calls: the binding's time on a quiet machine (noise only adds)."""
    call, _keep = _core_planner(case, False)
    return min(timeit.repeat(call, number=5000, repeat=7)) / 5000


def _us(seconds: float | None) -> float | None:
    return None if seconds is None else seconds * 1e6


def test_ratios_and_overhead(case: bl.Case) -> None:
    """Goals measured in this run: C++ >= 50x the numpy reference; binding <= 2 us and public
    call <= 1 us over the C++ call; first read of the lazy matrix <= 4 us; bus voltage <= 5 us."""
    needed = (
        "binding",
        "binding_full",
        "public",
        "public_lazy_capability",
        "required_bus_voltage",
        "numpy",
        "direct",
        "harness",
    )
    if any(k not in RESULTS for k in needed):
        pytest.fail(
            "run the whole file: the ratios need every benchmark above (none may be deselected)"
        )
    cpp = _cpp_medians()
    # Without the C++ bench's figures the binding call is an upper bound of the C++ time.
    t_cpp = cpp["thesis"] if cpp else RESULTS["binding"]
    t_cpp_full = cpp["thesis_full"] if cpp else RESULTS["binding_full"]
    summary = {
        "python_binding_us": RESULTS["binding"] * 1e6,
        "python_binding_full_us": RESULTS["binding_full"] * 1e6,
        "python_public_api_us": RESULTS["public"] * 1e6,
        "numpy_reference_us": RESULTS["numpy"] * 1e6,
        "direct_sdfe_us": RESULTS["direct"] * 1e6,
        "cpp_us": t_cpp * 1e6,
        "cpp_full_us": t_cpp_full * 1e6,
        "cpp_source": "bench_plan.cpp JSON" if cpp else "binding call (upper bound)",
        "harness_us": RESULTS["harness"] * 1e6,
        # Overheads: Python time - harness time - C++ time.
        "binding_overhead_us": (RESULTS["binding"] - RESULTS["harness"] - t_cpp) * 1e6
        if cpp
        else None,
        # Quiet-machine estimate: best-of-repeats binding time minus the C++ bench's lowest block
        # median (both sides measured under the least interference).
        "binding_overhead_quiet_us": (_quiet_binding_time(case) - cpp["thesis:quiet"]) * 1e6
        if cpp
        else None,
        "binding_overhead_full_us": (RESULTS["binding_full"] - RESULTS["harness"] - t_cpp_full)
        * 1e6
        if cpp
        else None,
        "public_api_overhead_us": (RESULTS["public"] - RESULTS["harness"] - t_cpp) * 1e6
        if cpp
        else None,
        # The public call over the binding's plan call, both timed in this run.
        "public_over_binding_us": (RESULTS["public"] - RESULTS["binding"]) * 1e6,
        # Plan + first read of plan.capability, less the plan.
        "lazy_capability_first_read_us": (RESULTS["public_lazy_capability"] - RESULTS["public"])
        * 1e6,
        "required_bus_voltage_us": RESULTS["required_bus_voltage"] * 1e6,
        # Between height rows (thesis_blend): the blend, the exact mode at a kept height and at a
        # new height each call.
        "between_blend_us": _us(RESULTS.get("between_blend")),
        "between_exact_us": _us(RESULTS.get("between_exact")),
        "between_exact_new_height_us": _us(RESULTS.get("between_exact_new_height")),
        "numpy_over_cpp": RESULTS["numpy"] / t_cpp,
        "numpy_over_cpp_full": RESULTS["numpy"] / t_cpp_full,
        "direct_over_cpp": RESULTS["direct"] / t_cpp,
        "numpy_over_binding": RESULTS["numpy"] / RESULTS["binding"],
        "quick": QUICK,
        "slack": SLACK,
    }
    bl.merge_results(bl.BUILD / "python_summary.json", "planner", summary)
    print(json.dumps(summary, indent=2))
    bl.time_goal(
        summary["numpy_over_cpp"] >= NUMPY_RATIO_GOAL,
        f"numpy reference / plan() >= {NUMPY_RATIO_GOAL}x",
        summary,
    )
    if cpp:
        bl.time_goal(
            summary["binding_overhead_us"] <= OVERHEAD_GOAL_US * SLACK,
            f"binding overhead <= {OVERHEAD_GOAL_US * SLACK} us",
            summary,
        )
    # The public call: one binding call that plans and makes the Plan record.
    public_overhead = summary["public_api_overhead_us" if cpp else "public_over_binding_us"]
    bl.time_goal(
        public_overhead <= PUBLIC_OVERHEAD_GOAL_US * SLACK,
        f"public API overhead <= {PUBLIC_OVERHEAD_GOAL_US * SLACK} us "
        f"(over the {'C++' if cpp else 'binding'} call)",
        summary,
    )
    bl.time_goal(
        summary["lazy_capability_first_read_us"] <= FIRST_READ_GOAL_US * SLACK,
        f"first read of the lazy capability matrix <= {FIRST_READ_GOAL_US * SLACK} us",
        summary,
    )
    bl.time_goal(
        summary["required_bus_voltage_us"] <= BUS_VOLTAGE_GOAL_US * SLACK,
        f"Plan.required_bus_voltage <= {BUS_VOLTAGE_GOAL_US * SLACK} us",
        summary,
    )
