"""Threads: a ``strideplan.Planner`` shared by threads gives every call its own results, and the
binding releases the GIL for the C++ work (docs/plan-a-stride.md, "Threads").

The shared-planner test runs 100,000 plans (the large profile; a tenth in the unit suite) on two threads sharing one planner, each thread with
its own profiles and heights (so the other thread's results would differ), every result checked
against the same plan made alone beforehand: touchdown, effort, torques, margins and the
capability matrix (with the plan, evaluated lazily, or not at all). That the binding releases the
GIL is checked without a clock; the throughput of planners on separate threads and how soon
another thread runs inside a call are measured in bench/python/test_bench_threads.py.
"""

from __future__ import annotations

import sys
import threading

import numpy as np
import pytest
from conftest import examples

import strideplan as sp
from strideplan import _core

N_CALLS = examples(100_000)  # scaled with the Hypothesis profile (conftest.examples)
N_THREADS = 2


@pytest.fixture(scope="module")
def table() -> sp.Table:
    return sp.tabulate(
        sp.Leg.front(),
        heights=[0.40, 0.45, 0.50],
        velocities=[0, 15],
        x=np.linspace(-0.25, 0.25, 24),
    )


def _profiles(table: sp.Table, thread: int) -> list[tuple[np.ndarray, float, float]]:
    """Per thread: two (forces, height, speed) cases, feasible, unlike the other thread's."""
    out = []
    for case in range(2):
        h = (0.42, 0.47)[thread] + 0.01 * case
        v = 2.0 + thread + 0.5 * case
        s = 6 + 2 * thread + case
        t = (np.arange(s) + 0.5) / s
        f = table.f_zf(h, v)[4 : 4 + s] + np.c_[np.full(s, 10.0 * thread), 150 * t * (1 - t) + 5]
        out.append((np.ascontiguousarray(f), h, v))
    return out


def _fields(plan: sp.Plan) -> tuple[object, ...]:
    cap = plan.capability
    return (
        plan.touchdown,
        plan.effort,
        None if plan.torques is None else plan.torques.tobytes(),
        None if plan.margins is None else plan.margins.tobytes(),
        plan.binding,
        None if cap is None else cap.tobytes(),
    )


def test_a_shared_planner_gives_each_call_its_own_results(table):
    planner = sp.Planner(table, max_samples=16)
    modes = (True, None, False)  # capability with the plan, lazily, never
    cases = [_profiles(table, t) for t in range(N_THREADS)]
    expected = {
        (t, c, m): _fields(planner.plan(f, height=h, velocity=v, capability=modes[m]))
        for t in range(N_THREADS)
        for c, (f, h, v) in enumerate(cases[t])
        for m in range(len(modes))
    }
    assert all(e[0] is not None for e in expected.values())  # feasible: results to compare
    # the two threads' results differ, so a crossed result would be seen
    assert expected[(0, 0, 0)] != expected[(1, 0, 0)]
    wrong = [0] * N_THREADS
    errors: list[BaseException] = []
    start = threading.Barrier(N_THREADS)

    def work(t: int) -> None:
        try:
            start.wait()
            for n in range(N_CALLS // N_THREADS):
                c, m = n % 2, (n // 2) % 3
                f, h, v = cases[t][c]
                got = _fields(planner.plan(f, height=h, velocity=v, capability=modes[m]))
                if got != expected[(t, c, m)]:
                    wrong[t] += 1
        except BaseException as exc:  # noqa: BLE001  # reported below, not lost in the thread
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(t,)) for t in range(N_THREADS)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert errors == []
    assert wrong == [0] * N_THREADS


def test_the_binding_releases_the_gil_while_planning():
    """While the main thread is inside the binding call the public ``Planner.plan`` makes
    (``plan_unpacked``: a large profile, the full capability matrix, a few ms of C++), another
    thread runs Python. No clock: before each call the main thread wakes a witness thread, which
    records how many calls had returned when it ran. The switch interval is set far longer than
    a call, so the main thread gives the GIL up only where it blocks: inside the call if the
    binding releases it, else at the wait after it. A record of ``k`` returned calls, made
    while call ``k + 1`` was under way, is a witness that ran inside it; with the GIL held for
    the call there can be none, however the threads are scheduled. Released, the witness needs
    a core while the call runs: the test plans until one call has a witness, at most 200 calls
    (the time the witness takes to wake is in bench/python/test_bench_threads.py)."""
    big = sp.tabulate(
        sp.Leg.front(), heights=[0.45], velocities=[0, 5], x=np.linspace(-0.3, 0.3, 1200)
    )
    planner = sp.Planner(big, max_samples=600)
    s = 600
    t = (np.arange(s) + 0.5) / s
    f = np.ascontiguousarray(big.f_zf(0.45, 2.0)[:s] + np.c_[np.zeros(s), 100 * t * (1 - t) + 5])
    core, out, opt = planner._core, _core.PlanResult(planner._capacity), _core.PlanOptions(True)
    returned = [0]  # calls returned so far (written by the main thread, holding the GIL)
    records: list[int] = []
    wake, recorded = threading.Event(), threading.Event()
    stop = False

    def witness() -> None:
        while True:
            wake.wait()
            wake.clear()
            if stop:
                return
            records.append(returned[0])
            recorded.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)  # no forced GIL hand-off between the wake-up and the call
    other = threading.Thread(target=witness)
    other.start()
    inside = 0
    try:
        while inside == 0 and returned[0] < 200:
            recorded.clear()
            wake.set()
            assert core.plan_unpacked(f, 0.45, 2.0, out, opt)[0] == 0
            returned[0] += 1
            recorded.wait()
            inside += records[-1] == returned[0] - 1
    finally:
        stop = True
        wake.set()
        other.join()
        sys.setswitchinterval(interval)
    assert len(records) == returned[0]
    assert inside == 1, returned[0]
