"""Weighted force map throughput (thesis 5.1, fig 5-4): C++ core vs a numpy brute force.

Run: ``pytest bench/python/test_bench_forcemap.py`` (pytest-benchmark). The case is a
500 x 500 force grid over 400 workspace configurations of the front leg at 2 m/s. Reported:
configuration x force tests per second (``extra_info``), the C++ time, the numpy time measured in
the same run, and their ratio. Budgets: the C++ map well under a second (< 0.25 s asserted) and
at least 20x faster than numpy. Cross-validated: both give the same counts.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import strideplan as sp
from strideplan import forcemap as fmod

# The numpy reference lives with the tests (tests/python/reference), outside the package.
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "python"))
import benchlib as bl
from reference.forcemap import numpy_counts

GRID = (500, 500)
N_CONFIGS = 400


@pytest.fixture(scope="module")
def case() -> dict[str, Any]:
    leg = sp.Leg.front()
    ws = fmod.workspace_states(leg, N_CONFIGS)[1]
    fm = fmod.force_map(leg, 2.0, grid=(10, 10), shoulder=ws)
    assert fm.n_configs >= N_CONFIGS
    zf, za, ti = fm.F_zf[:N_CONFIGS], fm.F_za[:N_CONFIGS], fm.Tinv[:N_CONFIGS]
    auto = fmod.force_map(leg, 2.0, grid=GRID, shoulder=ws[:N_CONFIGS])
    g = auto.grid
    return {
        "zf": zf,
        "za": za,
        "ti": ti,
        "ts": fm.ts_max,
        "tk": fm.tk_max,
        "mu": fm.mu,
        "grid": g,
        "fx": auto.fx,
        "fy": auto.fy,
    }


def _core(c: dict[str, Any]) -> np.ndarray:
    return fmod.count_forces(
        c["zf"], c["za"], c["ti"], ts_max=c["ts"], tk_max=c["tk"], mu=c["mu"], **c["grid"]
    )


def test_bench_forcemap_core_vs_numpy(benchmark: Any, case: dict[str, Any]) -> None:
    counts = benchmark.pedantic(_core, args=(case,), rounds=20, iterations=1, warmup_rounds=2)
    t_core = benchmark.stats.stats.min
    t0 = time.perf_counter()
    ref = numpy_counts(
        case["zf"],
        case["za"],
        case["ti"],
        case["ts"],
        case["tk"],
        case["mu"],
        case["fx"],
        case["fy"],
    )
    t_numpy = time.perf_counter() - t0
    np.testing.assert_array_equal(counts, ref)
    tests = N_CONFIGS * GRID[0] * GRID[1]
    ratio = t_numpy / t_core
    benchmark.extra_info.update(
        {
            "configs": N_CONFIGS,
            "grid": list(GRID),
            "tests_per_second_core": tests / t_core,
            "tests_per_second_numpy": tests / t_numpy,
            "core_s": t_core,
            "numpy_s": t_numpy,
            "ratio": ratio,
        }
    )
    print(
        f"\nforce map {GRID[0]}x{GRID[1]}x{N_CONFIGS}: C++ {t_core * 1e3:.2f} ms "
        f"({tests / t_core:.3g} tests/s), numpy {t_numpy * 1e3:.0f} ms "
        f"({tests / t_numpy:.3g} tests/s), ratio {ratio:.0f}x"
    )
    bl.time_goal(t_core < 0.25, "force map on the C++ core < 0.25 s", {"core_s": t_core})
    bl.time_goal(ratio >= 20.0, "force map, C++ core / numpy >= 20x", {"ratio": ratio})
