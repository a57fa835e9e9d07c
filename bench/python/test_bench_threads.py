"""Python planners on threads: throughput of 2 threads against 1, in the same run.

Run: ``pytest bench/python/test_bench_threads.py`` (part of bench/run.sh). The public
``strideplan.Planner.plan`` releases the GIL for the C++ work (the plan, and the copy of the
capability matrix into the numpy bool array the Plan keeps), so planners on separate threads plan
in parallel; the Python work of a call (argument checks, the Plan record) still holds it. A call
takes no fresh pages either (asserted: at most 30 minor page faults per call, 0 measured): a fresh
0.5 MB matrix per call costs its page faults and, when freed, an unmapping that interrupts the
other core. Two sizes of call:

* ``large``: a 1 x 1200 table (x = linspace(-0.30, 0.30, 1200)), 400-sample profiles, full
  capability matrix (``capability=True``: 320,400 entries, about 1 ms of C++ per call) — the work
  is long beside the ~3 us of Python, so two threads can nearly double the throughput when the
  machine has a second core free. Goal (bench/README.md): >= 1.7x one thread's; when the
  machine gives less at the moment, >= 0.9x the sha256 baseline's ratio and >= 0.95x the C++
  work's ratio (both below), whichever is lowest;
* ``thesis``: the shipped front table, 20 samples, early exit (about 0.5 us of C++) — the
  Python part dominates, so threads do not scale; reported, not asserted.

Each figure is the median of 7 rounds; a round times N calls on one thread (one planner), then
N calls on each of 2 threads (a planner each) started together, again N calls on one thread (the
one-thread figure is the mean of the two: the machine's speed drifts between rounds), and one
planner shared by the 2 threads (its calls take turns: about 1x, reported). Throughput = calls /
wall time. Two baselines in the same rounds: ``hashlib.sha256`` of 16 MiB on 2 threads against
1 (compute-bound, GIL released: what the cores offer) and the C++ work alone, the binding's
``_core.Planner.plan`` into a caller-owned result (GIL released, no Plan record: what the same
work gets from two threads now; it dips to about 1.6x while other guests load the host's shared
cache, the public API with it).

Cross-validated: every threaded call's touchdown and effort equal the single-thread plan's.

The GIL hand-off inside a call (``test_gil_hand_off_inside_a_call``): while the main thread makes
the binding call of a large plan (``plan_unpacked``, full capability matrix, a few ms), a second
thread takes time stamps holding the GIL. Reported: the share of calls with a stamp in their
middle half and, median over the calls with one, how far into the call the first stamp came (a
share of the call: how soon another thread runs Python once the GIL is released). Goal: 5 calls
of the 100 (40 quick) with a stamp inside (a call holding the GIL can have none); that it is
released at all is a unit test without a clock, tests/python/test_threads.py.
"""

from __future__ import annotations

import hashlib
import os
import resource
import statistics
import sys
import threading
import time
from collections.abc import Callable

import benchlib as bl
import numpy as np
import pytest

import strideplan as sp
from strideplan import _core

QUICK = os.environ.get("STRIDEPLAN_BENCH_QUICK", "") not in ("", "0")
#: 2 threads against 1 (bench/README.md); a caller may pass another guard.
GOAL_RATIO = float(os.environ.get("STRIDEPLAN_BENCH_THREADS_SPEEDUP", "1.7"))
ROUNDS = 7
RESULTS: dict[str, dict[str, float]] = {}


def _profile(table: sp.Table, s: int, h: float, v: float) -> np.ndarray:
    t = (np.arange(s) + 0.5) / s
    start = (table.n_positions - s) // 3
    f = table.f_zf(h, v)[start : start + s] + np.c_[np.zeros(s), 150 * t * (1 - t) + 5.0]
    return np.ascontiguousarray(f)


def _cases() -> dict[str, tuple[sp.Table, np.ndarray, bool, int]]:
    large = sp.tabulate(
        sp.Leg.front(), heights=[0.45], velocities=[0, 10], x=np.linspace(-0.3, 0.3, 1200)
    )
    thesis = sp.load_table(bl.SHIPPED_FRONT)
    return {
        # name: (table, forces, full capability, calls per thread and round)
        "large": (large, _profile(large, 400, 0.45, 3.0), True, 40 if QUICK else 200),
        "thesis": (thesis, _profile(thesis, 20, 0.45, 5.0), False, 5000 if QUICK else 50_000),
    }


def _wall(workers: list[Callable[[], None]]) -> float:
    """Wall time of running ``workers`` on threads started together."""
    gate = threading.Barrier(len(workers) + 1)

    def run(work: Callable[[], None]) -> None:
        gate.wait()
        work()

    threads = [threading.Thread(target=run, args=(w,)) for w in workers]
    for t in threads:
        t.start()
    gate.wait()
    t0 = time.perf_counter()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


@pytest.mark.parametrize("name", ["large", "thesis"])
def test_two_threads_against_one(name: str) -> None:
    table, forces, full, n = _cases()[name]
    planners = [sp.Planner(table, max_samples=forces.shape[0]) for _ in range(2)]
    ref = planners[0].plan(forces, height=0.45, velocity=3.0 if name == "large" else 5.0)
    assert ref.feasible
    v = ref.velocity
    wrong = [0]

    def calls(planner: sp.Planner) -> Callable[[], None]:
        def work() -> None:
            for _ in range(n):
                p = planner.plan(forces, height=0.45, velocity=v, capability=full)
                if p.touchdown != ref.touchdown or p.effort != ref.effort:
                    wrong[0] += 1

        return work

    def core_calls(planner: sp.Planner) -> Callable[[], None]:
        out, opt = _core.PlanResult(planner._capacity), _core.PlanOptions(full)

        def work() -> None:
            for _ in range(n):
                planner._core.plan(forces, 0.45, v, out, opt)

        return work

    one, two, shared, machine, core = [], [], [], [], []
    for _ in range(ROUNDS):
        t1 = _wall([calls(planners[0])])
        t2 = _wall([calls(planners[0]), calls(planners[1])])
        t1 = 0.5 * (t1 + _wall([calls(planners[0])]))
        ts = _wall([calls(planners[0]), calls(planners[0])])
        one.append(n / t1)
        two.append(2 * n / t2)
        shared.append(2 * n / ts)
        machine.append(2 * _wall([_hash_work]) / _wall([_hash_work, _hash_work]))
        c1 = _wall([core_calls(planners[0])])
        c2 = _wall([core_calls(planners[0]), core_calls(planners[1])])
        core.append((c1 + _wall([core_calls(planners[0])])) / c2)
    assert wrong == [0]
    faults = _faults_per_call(planners[0], forces, v, full, n)
    res = {
        "calls_per_s_1_thread": statistics.median(one),
        "calls_per_s_2_threads": statistics.median(two),
        "calls_per_s_2_threads_shared": statistics.median(shared),
        "ratio_2_over_1": statistics.median([b / a for a, b in zip(one, two, strict=True)]),
        "ratio_shared_over_1": statistics.median([b / a for a, b in zip(one, shared, strict=True)]),
        "us_per_call_1_thread": 1e6 / statistics.median(one),
        "positions": float(table.n_positions),
        "samples": float(forces.shape[0]),
        "full_capability": float(full),
        "machine_ratio": statistics.median(machine),
        "core_ratio": statistics.median(core),
        "minor_faults_per_call": faults,
    }
    # The goal holds when the machine gives two threads a second core (both baselines at
    # >= 1.7 / 0.9 and 1.7 / 0.95); else the planners must scale 0.9 times as far as sha256 and
    # 0.95 times as far as their own C++ work does at the moment.
    res["goal"] = min(GOAL_RATIO, 0.9 * res["machine_ratio"], 0.95 * res["core_ratio"])
    RESULTS[name] = res
    bl.merge_results(bl.BUILD / "python_summary.json", "threads", RESULTS)
    print(name, res)
    if name == "large":
        assert res["minor_faults_per_call"] <= 30, res
        bl.time_goal(
            res["ratio_2_over_1"] >= res["goal"],
            f"2 threads / 1 thread >= {res['goal']:.2f}x",
            res,
        )


def _faults_per_call(
    planner: sp.Planner, forces: np.ndarray, v: float, full: bool, n: int
) -> float:
    """Minor page faults per call at steady state, each call's Plan dropped before the next."""
    for _ in range(n):  # warm: the allocator holds the arrays' pages from here on
        planner.plan(forces, height=0.45, velocity=v, capability=full)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(n):
        planner.plan(forces, height=0.45, velocity=v, capability=full)
    return (resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / n


def _hash_work() -> None:
    """The baseline's unit of work: sha256 of 16 MiB twice (the GIL released)."""
    for _ in range(2):
        hashlib.sha256(_HASH_DATA).digest()


_HASH_DATA = b"\x5a" * (1 << 24)


def test_machine_baseline_two_threads() -> None:
    """What two threads get on this machine now: sha256 (GIL released) on 2 threads vs 1."""
    data = b"\x5a" * (1 << 24)
    n = 2 if QUICK else 8

    def work() -> None:
        for _ in range(n):
            hashlib.sha256(data).digest()

    ratios = []
    for _ in range(ROUNDS):
        t1 = _wall([work])
        t2 = _wall([work, work])
        ratios.append(2 * t1 / t2)
    RESULTS["machine_sha256"] = {"ratio_2_over_1": statistics.median(ratios)}
    bl.merge_results(bl.BUILD / "python_summary.json", "threads", RESULTS)
    print("machine", RESULTS["machine_sha256"])


def test_gil_hand_off_inside_a_call() -> None:
    """Stamps of a ticking thread inside the binding calls of a large plan (module docstring)."""
    big = sp.tabulate(
        sp.Leg.front(), heights=[0.45], velocities=[0, 5], x=np.linspace(-0.3, 0.3, 1200)
    )
    planner = sp.Planner(big, max_samples=600)
    s = 600
    t = (np.arange(s) + 0.5) / s
    f = np.ascontiguousarray(big.f_zf(0.45, 2.0)[:s] + np.c_[np.zeros(s), 100 * t * (1 - t) + 5])
    core, out, opt = planner._core, _core.PlanResult(planner._capacity), _core.PlanOptions(True)
    ticks: list[float] = []
    running = threading.Event()
    stop = threading.Event()

    def tick() -> None:
        running.set()
        while not stop.is_set():
            ticks.append(time.perf_counter())

    n = 40 if QUICK else 100
    interval = sys.getswitchinterval()
    sys.setswitchinterval(0.02)  # longer than a call: no forced GIL hand-off inside one
    other = threading.Thread(target=tick)
    other.start()
    durations, delays = [], []
    inside = 0
    try:
        running.wait()
        for _ in range(n):
            n0 = len(ticks)  # the stamps of this call are among those taken after this
            t0 = time.perf_counter()
            assert core.plan_unpacked(f, 0.45, 2.0, out, opt)[0] == 0
            t1 = time.perf_counter()
            stamps = np.asarray(ticks[n0:])
            lo, hi = t0 + 0.25 * (t1 - t0), t0 + 0.75 * (t1 - t0)
            inside += bool(np.any((stamps > lo) & (stamps < hi)))
            during = stamps[(stamps > t0) & (stamps < t1)]
            if during.size:
                delays.append(float(during[0] - t0) / (t1 - t0))
            durations.append(t1 - t0)
    finally:
        stop.set()
        other.join()
        sys.setswitchinterval(interval)
    res = {
        "calls": float(n),
        "share_with_a_stamp_inside": inside / n,
        "ms_per_call": 1e3 * statistics.median(durations),
        "first_stamp_at": statistics.median(delays) if delays else float("nan"),
    }
    RESULTS["gil_hand_off"] = res
    bl.merge_results(bl.BUILD / "python_summary.json", "threads", RESULTS)
    print("gil hand-off", res)
    bl.time_goal(inside >= 5, f"GIL hand-off: >= 5 of {n} calls with a stamp inside", res)
