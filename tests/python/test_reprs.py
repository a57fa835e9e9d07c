"""Result objects print in one short line: their key figures and the shapes of their arrays,
never the arrays (strideplan.summary). The studies' results are checked in their own tests
(test_protraction, test_hopper, test_mujoco, test_topspeed, test_supply)."""

from __future__ import annotations

import numpy as np
import pytest

import strideplan as sp
from strideplan.protraction import simulate_swing
from strideplan.summary import summary_repr
from strideplan.thermal import gallop_current
from strideplan.verify import stride_torques, verify_plan

LONGEST = 500  # characters of a result's repr


def short(obj: object) -> str:
    """``repr(obj)``, asserted to be one line of at most LONGEST characters."""
    text = repr(obj)
    assert "\n" not in text
    assert len(text) <= LONGEST, text
    return text


@pytest.fixture(scope="module")
def stride() -> tuple[sp.Table, np.ndarray, sp.Plan]:
    table = sp.load_table(sp.shipped_table("front"))
    profile = sp.from_gait(30.0, 1.0, 0.2, 2.5, speed=5.0, table_dx=table.dx)
    forces = table.f_zf(0.45, 5.0)[8 : 8 + profile.n_samples] + profile.forces + [0.0, 20.0]
    plan = sp.Planner(table).plan(forces, height=0.45, velocity=5.0)
    assert plan.feasible
    return table, forces, plan


def test_profile_and_verification(stride: tuple[sp.Table, np.ndarray, sp.Plan]) -> None:
    table, forces, plan = stride
    s = len(forces)
    prof = sp.from_gait(30.0, 1.0, 0.2, 2.5, speed=5.0, table_dx=table.dx)
    assert f"StrideProfile(n_samples={s}, peak_vertical=" in short(prof)
    assert f"forces=<{s} x 2 float64>" in short(prof)
    ver = verify_plan(table.leg, plan, forces, 0.45, 5.0, refine=4)
    text = short(ver)
    assert text.startswith("Verification(feasible=True, max_abs_error=")
    assert f"torques_dynamics=<{s} x 2 float64>" in text
    assert f"effort={plan.effort:.6g}" in text
    assert "refined=<Refinement>" in text
    assert short(ver.refined).startswith("Refinement(feasible=True, first_violation=None")
    st = stride_torques(table.leg, forces, 0.45, 5.0, plan.touchdown_x, table.dx)
    assert short(st).startswith(f"StrideTorques(feasible={st.feasible}")


def test_current_profile_and_swing() -> None:
    cur = gallop_current()
    assert short(cur).startswith(f"CurrentProfile(duration={cur.duration:.6g}, rms=")
    assert f"currents=<{cur.currents.size} float64>" in short(cur)
    leg = sp.Leg.front()
    traj = simulate_swing(leg, [0.3, 1.2], [0.0, 0.0], np.zeros((2, 2)), 0.05, n_out=301)
    assert short(traj).startswith("SwingTrajectory(duration=0.05, t=<301 float64>")


def test_summary_shows_numbers_and_summarises_the_rest() -> None:
    """The formatting rules on one dataclass of every kind of field."""
    from dataclasses import dataclass, field

    @dataclass(repr=False)
    class Result:
        a: np.ndarray
        n: int
        x: float
        name: str
        text: str
        pair: tuple[float, float]
        rows: list[dict[str, float]]
        hidden: list[int] = field(repr=False, default_factory=list)

    r = Result(np.zeros((3, 4)), 7, 1 / 3, "front", "y" * 500, (1.0, 2.0), [{"v": 1.0}] * 9)
    assert summary_repr(r, ok=True) == (
        "Result(ok=True, a=<3 x 4 float64>, n=7, x=0.333333, name='front', "
        "text=<str of 500 chars>, pair=(1, 2), rows=<9 items>)"
    )
