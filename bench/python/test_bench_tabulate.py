"""Tabulation throughput beside a per-state Pinocchio loop, in the same run.

Run: ``pytest bench/python/test_bench_tabulate.py`` (pytest-benchmark; part of bench/run.sh).
The job is the shipped front table's grid: 7 heights (0.35..0.50 m) x 50 positions
(x = linspace(-0.30, 0.30, 50)) = 350 cells. ``strideplan.tabulate`` computes every cell's
coefficient set (exact for any speed, from 6 basis evaluations of the dynamics per cell); the
baseline computes the four SDFE points (F_zf, F_za, F_10, F_01) of the same 350 states at one
speed, one state at a time with Python Pinocchio (closed-form IK, one RNEA, three 2x2 solves:
``benchlib.pin_four_points_loop``). Throughput is states (cells) per second; the goal (bench/README.md)
is tabulation >= 20x the Pinocchio loop.

Cross-validated: the loop's four points equal the table's envelope at 5 m/s (relative 1e-9).
"""

from __future__ import annotations

import os
from typing import Any

import benchlib as bl
import numpy as np
import pytest

import strideplan as sp

QUICK = os.environ.get("STRIDEPLAN_BENCH_QUICK", "") not in ("", "0")
# The tabulation goal (bench/README.md), asserted by CI as it is (bench/run.sh).
GOAL_RATIO = float(os.environ.get("STRIDEPLAN_BENCH_TAB_RATIO", "20"))
HEIGHTS = np.round(np.arange(0.35, 0.50 + 1e-9, 0.025), 6)
X = np.linspace(-0.30, 0.30, 50)
V = 5.0
RESULTS: dict[str, float] = {}


@pytest.fixture(scope="module")
def grid() -> tuple[np.ndarray, np.ndarray]:
    hh, xx = np.meshgrid(HEIGHTS, X, indexing="ij")
    return xx.ravel(), hh.ravel()


def test_tabulate(benchmark: Any) -> None:
    leg = sp.Leg.front()
    sp.tabulate(leg, heights=HEIGHTS[:1], velocities=[0.0, 15.0], x=X)  # warm caches

    def job() -> sp.Table:
        return sp.tabulate(leg, heights=HEIGHTS, velocities=[0.0, 15.0], x=X)

    table = benchmark.pedantic(job, rounds=7 if QUICK else 15, iterations=1, warmup_rounds=1)
    cells = table.valid.size
    t = benchmark.stats.stats.median
    benchmark.extra_info.update(
        {
            "cells": cells,
            "cells_per_second": cells / t,
            "basis_evaluations_per_second": 6 * cells / t,
        }
    )
    RESULTS["tabulate_s"] = t
    RESULTS["cells"] = cells


def test_pinocchio_loop(benchmark: Any, grid: tuple[np.ndarray, np.ndarray]) -> None:
    xs, hs = grid
    model = bl.front_leg_pin_model()
    n = xs.size if not QUICK else 100
    pts = benchmark.pedantic(
        bl.pin_four_points_loop,
        args=(model, xs[:n], hs[:n], V),
        rounds=5 if QUICK else 7,
        iterations=1,
        warmup_rounds=1,
    )
    t = benchmark.stats.stats.median
    benchmark.extra_info.update({"states": n, "states_per_second": n / t})
    RESULTS["pin_state_s"] = t / n
    # Agreement with the table at this speed on the valid cells.
    table = sp.load_table(bl.SHIPPED_FRONT)
    worst = 0.0
    for m in range(n):
        r = int(np.argmin(np.abs(table.heights - hs[m])))
        i = int(np.argmin(np.abs(table.x - xs[m])))
        if not table.valid[r, i]:
            continue
        env = table.envelope(float(table.heights[r]), i, V)
        ref = np.array([env.F_zf, env.F_za, env.F_10, env.F_01])
        worst = max(worst, float(np.max(np.abs(pts[m] - ref)) / max(1.0, np.max(np.abs(ref)))))
    benchmark.extra_info["max_rel_error_vs_table"] = worst
    assert worst <= 1e-9


def test_tabulate_ratio() -> None:
    """Goal: tabulation (cells/s) >= 20x the per-state Pinocchio loop (states/s)."""
    if "tabulate_s" not in RESULTS or "pin_state_s" not in RESULTS:
        pytest.fail("run the whole file: the ratio needs test_tabulate and test_pinocchio_loop")
    cells_per_s = RESULTS["cells"] / RESULTS["tabulate_s"]
    pin_per_s = 1.0 / RESULTS["pin_state_s"]
    summary = {
        "cells": RESULTS["cells"],
        "tabulate_s": RESULTS["tabulate_s"],
        "tabulate_cells_per_s": cells_per_s,
        "tabulate_basis_evaluations_per_s": 6 * cells_per_s,
        "pin_loop_states_per_s": pin_per_s,
        "ratio": cells_per_s / pin_per_s,
        "goal": GOAL_RATIO,
    }
    bl.merge_results(bl.BUILD / "python_summary.json", "tabulate", summary)
    print(summary)
    bl.time_goal(
        summary["ratio"] >= GOAL_RATIO,
        f"tabulation is {summary['ratio']:.2f}x the Pinocchio loop, goal {GOAL_RATIO}x "
        "(bench/README.md: where the time goes)",
        summary,
    )
