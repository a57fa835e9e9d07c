# Cross-validated: the planner's top speed against the leg's direct dynamics (Leg.envelope, not the
# table or the C++ planner): at the reported speed a touchdown delivers the gait's stance, just
# above it none does; tighter torque limits cannot raise it (the envelopes only shrink); the
# force-map criterion's failure without a support rule follows from F_zf being affine in v^2.
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import strideplan as sp
from strideplan.forcemap import _sdfe, propulsive_reach, workspace_states
from strideplan.mpc import touchdowns
from strideplan.profiles import MpcGait
from strideplan.topspeed import (
    ROTOR_INERTIA,
    feasible_touchdowns,
    peak_torque_planner,
    planner_top_speed,
    scaled_drive_inertia,
    supply_planner,
)

H = 0.45


def _direct_feasible(leg: sp.Leg, table: sp.Table, k: int, v: float, gait: MpcGait) -> bool:
    """Touchdown k delivers the gait's stance at v, by the direct dynamics of every sample."""
    prof = gait.profile(table.dx, v)
    foot = np.array(prof.forces)
    foot[:, 1] += gait.preload
    for j, f in enumerate(foot):
        env = leg.envelope(float(table.x[k + j]), H, v)
        if not env.contains(env.F_zf + f):
            return False
    return True


@pytest.fixture(scope="module", params=["front", "rear"])
def leg_table(request: pytest.FixtureRequest) -> tuple[sp.Leg, sp.Table, sp.Planner]:
    leg = sp.Leg.front() if request.param == "front" else sp.Leg.rear()
    table, planner = peak_torque_planner(leg, height=H, v_max=20.0)
    return leg, table, planner


def test_top_speed_is_where_the_direct_dynamics_stop(
    leg_table: tuple[sp.Leg, sp.Table, sp.Planner],
) -> None:
    leg, table, planner = leg_table
    gait = MpcGait()
    res = planner_top_speed(table, planner, height=H, step=1.0, tol=0.02)
    assert f"speeds=<{res.speeds.size} float64>" in repr(res)  # a short repr, not the arrays
    assert len(repr(res)) < 500
    assert not res.limited_by_table
    assert 3.0 < res.speed < 15.0
    assert 0 < res.next_infeasible - res.speed <= 0.02
    assert res.touchdowns
    for k in res.touchdowns:
        assert _direct_feasible(leg, table, k, res.speed, gait)
    s = gait.profile(table.dx, res.next_infeasible).n_samples
    for k in touchdowns(table, H, s):
        assert not _direct_feasible(leg, table, k, res.next_infeasible, gait)


def test_tighter_limits_cannot_raise_the_top_speed(
    leg_table: tuple[sp.Leg, sp.Table, sp.Planner],
) -> None:
    _, table, planner = leg_table
    ts, tk = planner.limits
    weak = sp.Planner(table, max_samples=planner.max_samples, limits=(0.8 * ts, 0.8 * tk))
    full = planner_top_speed(table, planner, height=H, step=1.0, tol=0.05)
    less = planner_top_speed(table, weak, height=H, step=1.0, tol=0.05)
    assert less.speed < full.speed
    # Speed by speed, the weaker planner's feasible touchdowns are a subset of the full one's.
    for v in (full.speed, 0.5 * (full.speed + less.speed), less.speed):
        assert set(feasible_touchdowns(table, weak, v, height=H)) <= set(
            feasible_touchdowns(table, planner, v, height=H)
        )


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_force_map_criterion_never_ends_without_support(leg: sp.Leg) -> None:
    """A state whose F_zf,x grows with v^2 keeps a forward force in its SDFE at any speed."""
    sh = workspace_states(leg, 400)[1]
    p0, p1 = _sdfe(leg, sh, 0.0), _sdfe(leg, sh, 1.0)
    slope = p1["F_zf"][:, 0] - p0["F_zf"][:, 0]  # exact: F_zf is affine in v^2
    assert slope.max() > 0
    ts, tk = leg.torque_limits
    for v in (50.0, 500.0):
        zf = p0["F_zf"] + v * v * (p1["F_zf"] - p0["F_zf"])
        za = p0["F_za"] + v * v * (p1["F_za"] - p0["F_za"])
        assert propulsive_reach(zf, za, p0["Tinv"], ts, tk, leg.friction, support=False) > 0
    assert math.isinf(sp.forcemap.max_speed(leg, support=False, v_max=400.0))


def test_scaled_drive_inertia() -> None:
    front, rear = sp.Leg.front(), sp.Leg.rear()
    n2 = 5.8**2 * ROTOR_INERTIA
    assert n2 == pytest.approx(7.4e-3, rel=0.01)
    assert scaled_drive_inertia(front).drive_inertia == pytest.approx((4.7e-3, n2))
    assert scaled_drive_inertia(rear).drive_inertia == pytest.approx((n2, n2))


@pytest.mark.parametrize("name", ["front", "rear"])
def test_supply_top_speed(name: str) -> None:
    """With the 48 V supply: lower than with the peak torques alone; at the reported speed a
    chosen stride needs at most 48 V (Plan.required_bus_voltage, from the drive equations), just
    above it no touchdown is left; a supply of 1e9 V gives the peak-torque top speed."""
    leg = sp.Leg.front() if name == "front" else sp.Leg.rear()
    gait = MpcGait()
    table, peak = peak_torque_planner(leg, height=H, v_max=20.0)
    v_peak = planner_top_speed(table, peak, height=H, step=1.0, tol=0.02).speed
    table2, supplied = supply_planner(leg, bus_voltage=48.0, height=H, v_max=20.0)
    res = planner_top_speed(table2, supplied, height=H, step=1.0, tol=0.02)
    assert 2.0 < res.speed < v_peak - 0.2
    foot = gait.profile(table2.dx, res.speed)
    s = foot.n_samples
    f = np.array(foot.forces, dtype=np.float64) + np.array([0.0, gait.preload])
    for k in res.touchdowns:
        plan = supplied.plan(table2.f_zf(H, res.speed)[k : k + s] + f, height=H, velocity=res.speed)
        assert plan.feasible
        assert plan.required_bus_voltage() <= 48.0 * (1 + 1e-9)
    assert not feasible_touchdowns(table2, supplied, res.next_infeasible, height=H)
    _, unlimited = supply_planner(leg, bus_voltage=1e9, height=H, v_max=20.0)
    assert planner_top_speed(table2, unlimited, height=H, step=1.0, tol=0.02).speed == v_peak


def test_cli(capsys: pytest.CaptureFixture[str]) -> None:
    from strideplan.__main__ import main

    assert main(["study", "top-speed", "--leg", "rear", "--step", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    row = out["rows"][0]
    assert row["leg"] == "rear"
    assert row["forcemap_all"] is None  # infinite: propulsion past the search range
    assert 3.0 < row["planner_peak"] < 15.0
    assert 2.0 < row["planner_supply_48V"] < row["planner_peak"]
    assert main(["study", "top-speed", "--step", "0"]) == 2
    assert "--step" in capsys.readouterr().err


def test_bad_input(leg_table: tuple[sp.Leg, sp.Table, sp.Planner]) -> None:
    _, table, planner = leg_table
    with pytest.raises(sp.errors.StrideplanError):
        planner_top_speed(table, planner, step=math.nan)
    with pytest.raises(sp.errors.VelocityOutOfRangeError):
        feasible_touchdowns(table, planner, 25.0, height=H)
