"""Design-sweep throughput on Dask: designs/s with 1 and 2 local worker processes, same run.

Run: ``pytest bench/python/test_bench_sweep.py`` (part of bench/run.sh). The job: the same
designs of the front leg (radius length, a point mass near the foot, the knee gear ratio, the
shoulder height; scrambled Sobol) with the full metric set of ``examples/sweep_front.toml``
(leg mass, inertia at the foot, force maps at 2 and 5 m/s on a 200 x 200 grid over 200 workspace
configurations, the force-map top speed, the gallop winding temperature), run by
:func:`strideplan.sweep.run` on a ``LocalCluster`` of one worker process and then of two (workers
warmed up: strideplan imported before the clock starts; the clock covers submission, evaluation
and the Parquet writes). The goal (bench/README.md): two workers >= 1.7x one on this 2-core
machine. Cross-validated: both runs write the same rows, to the bit.

Also measured, in this process: the cost of one design broken down (building the leg; each
metric; and the tabulation of the shipped front table's grid, which a planner-based top speed
adds per design), medians over the designs.
"""

from __future__ import annotations

import os
import statistics
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import benchlib as bl
import numpy as np

import strideplan as sp
from strideplan import sweep

QUICK = os.environ.get("STRIDEPLAN_BENCH_QUICK", "") not in ("", "0")
#: Two workers against one (bench/README.md); a caller may pass another guard.
GOAL_SPEEDUP = float(os.environ.get("STRIDEPLAN_BENCH_SWEEP_SPEEDUP", "1.7"))
N_DESIGNS = 32 if QUICK else 96
METRICS = ["leg_mass", "foot_inertia", "force_map", "top_speed", "gallop_temperature"]
SETTINGS = sweep.Settings(speeds=(2.0, 5.0), grid=(200, 200), n_configs=200)
#: The shipped front table's grid (bench/python/test_bench_tabulate.py).
HEIGHTS = np.round(np.arange(0.35, 0.50 + 1e-9, 0.025), 6)
X = np.linspace(-0.30, 0.30, 50)


def _space() -> sweep.DesignSpace:
    return sweep.DesignSpace(
        [
            sweep.Parameter("length.radius", 0.28, 0.36),
            sweep.Parameter("point_mass", 0.0, 0.2),
            sweep.Parameter("gear.knee", 5.8, 8.0),
            sweep.Parameter("shoulder_height", 0.40, 0.47),
        ]
    )


def _timed_run(
    workers: int, designs: list[sweep.Design], settings: sweep.Settings, out: Path
) -> sweep.SweepReport:
    from dask.distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        client.wait_for_workers(workers)
        client.run(lambda: __import__("strideplan.sweep"))  # imports before the clock
        return sweep.run(
            _space(),
            designs,
            METRICS,
            out,
            settings=settings,
            scheduler=cluster.scheduler_address,
            progress=False,
        )


def test_bench_sweep_throughput(tmp_path: Path) -> None:
    space = _space()
    designs = space.sample(N_DESIGNS, "sobol", seed=1)
    fx, fy = sweep.default_force_range(space, SETTINGS)
    settings = replace(SETTINGS, fx_range=fx, fy_range=fy)

    # Cost of one design, in this process.
    cost: dict[str, list[float]] = {}
    mets = sweep.metrics.resolve_metrics(METRICS)
    for d in designs[: 4 if QUICK else 12]:
        tm: dict[str, float] = {}
        t0 = time.perf_counter()
        row = sweep.evaluate(d, space, mets, settings, timings=tm)
        tm["total"] = time.perf_counter() - t0
        assert row["status"] == "ok", row["error"]
        leg, _, _ = sweep.build_leg(space, d)
        t0 = time.perf_counter()
        sp.tabulate(leg, heights=HEIGHTS, velocities=[0.0, 15.0], x=X)
        tm["tabulate"] = time.perf_counter() - t0
        for k, v in tm.items():
            cost.setdefault(k, []).append(v)
    per_design = {k: statistics.median(v) for k, v in cost.items()}

    reports = {n: _timed_run(n, designs, settings, tmp_path / f"w{n}") for n in (1, 2)}
    rows = {
        n: {r["hash"]: r for r in sweep.read_results(tmp_path / f"w{n}").rows()} for n in (1, 2)
    }
    assert rows[1].keys() == rows[2].keys()
    for h, r in rows[1].items():
        for k, v in r.items():
            w = rows[2][h][k]
            same = (
                np.float64(v).tobytes() == np.float64(w).tobytes()
                if isinstance(v, float)
                else v == w
            )
            assert same, (k, v, w)
    rate = {n: rep.designs_per_s for n, rep in reports.items()}
    speedup = rate[2] / rate[1]
    summary: dict[str, Any] = {
        "designs": N_DESIGNS,
        "metrics": METRICS,
        "grid": list(SETTINGS.grid),
        "n_configs": SETTINGS.n_configs,
        "speeds": list(SETTINGS.speeds),
        "designs_per_s_1": rate[1],
        "designs_per_s_2": rate[2],
        "seconds_1": reports[1].seconds,
        "seconds_2": reports[2].seconds,
        "speedup": speedup,
        "goal_speedup": GOAL_SPEEDUP,
        "cost_s": per_design,
        "cores": len(os.sched_getaffinity(0)),
    }
    bl.merge_results(bl.BUILD / "python_summary.json", "sweep", summary)
    print(
        f"\nsweep of {N_DESIGNS} designs: 1 worker {rate[1]:.2f} designs/s, 2 workers "
        f"{rate[2]:.2f} designs/s, speedup {speedup:.2f}x; per design "
        + ", ".join(f"{k} {1e3 * v:.1f} ms" for k, v in per_design.items())
    )
    assert speedup >= GOAL_SPEEDUP, summary
