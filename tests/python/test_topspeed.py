# Cross-validated: the planner's top speed against the leg's direct dynamics (Leg.envelope, not the
# table or the C++ planner): at the reported speed a touchdown delivers the gait's stance, just
# above it none does; tighter torque limits cannot raise it (the envelopes only shrink); the
# force-map criterion's failure without a support rule follows from F_zf being affine in v^2. The
# free-gait top speed: the fixed gait is one point of its search, its gait within the bounds, the
# stance delivered by the direct dynamics at its speed and not just above it.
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
    FreeGaitTopSpeed,
    default_swing_time_min,
    feasible_touchdowns,
    free_gait_top_speed,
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


FREQS = (2.0, 2.5, 3.0, 3.5)
LENGTHS = (0.25, 0.30, 0.35)


@pytest.fixture(scope="module")
def free_gait(
    leg_table: tuple[sp.Leg, sp.Table, sp.Planner],
) -> tuple[sp.Leg, sp.Table, sp.Planner, FreeGaitTopSpeed]:
    leg, table, planner = leg_table
    res = free_gait_top_speed(
        table, planner, height=H, frequencies=FREQS, stance_lengths=LENGTHS, step=1.0, tol=0.02
    )
    return leg, table, planner, res


def test_free_gait_contains_the_fixed_gait(
    free_gait: tuple[sp.Leg, sp.Table, sp.Planner, FreeGaitTopSpeed],
) -> None:
    """The fixed gait (2.5 Hz, 0.30 m) is one point of the grid: its entry is exactly its
    planner_top_speed (its swing is long enough there), and the free-gait speed is the grid's
    best, so at least as high."""
    _, table, planner, res = free_gait
    fixed = planner_top_speed(table, planner, height=H, step=1.0, tol=0.02)
    i = FREQS.index(2.5)
    j = int(np.argmin(np.abs(res.stance_lengths - 0.30)))
    assert res.speeds[i, j] == fixed.speed
    assert res.speed >= fixed.speed
    assert res.speed == res.speeds.max()


def test_free_gait_within_its_bounds_and_no_faster(
    free_gait: tuple[sp.Leg, sp.Table, sp.Planner, FreeGaitTopSpeed],
) -> None:
    """The gait found is on the grid, its stance inside the reach, its swing at least the rule's;
    at its speed a touchdown delivers the stance by the direct dynamics, 0.02 m/s above it the
    gait has no feasible touchdown or too short a swing."""
    leg, table, planner, r = free_gait
    v = r.speed
    g = r.gait
    f, length = g.stride_frequency, g.stance_length
    assert f in FREQS
    assert min(abs(length - x) for x in LENGTHS) <= table.dx / 2 + 1e-12
    assert not r.limited_by_table
    assert r.stance_time == pytest.approx(length / v)
    assert r.duty_factor == pytest.approx(f * length / v)
    assert 0.0 < r.duty_factor < 1.0
    assert r.swing_time == pytest.approx(1.0 / f - length / v)
    assert r.swing_time >= default_swing_time_min(v, length)
    s = round(length / table.dx) + 1
    assert r.touchdowns
    for k in r.touchdowns:
        assert k + s <= table.n_positions  # both ends of the stance inside the table's positions
        assert _direct_feasible(leg, table, k, v, g)
    above = r.next_infeasible
    assert 0.0 < above - v <= 0.02
    swing_short = 1.0 / f - length / above < default_swing_time_min(above, length)
    assert swing_short or not feasible_touchdowns(table, planner, above, height=H, gait=g)


def test_free_gait_swing_rule_bounds_it(
    free_gait: tuple[sp.Leg, sp.Table, sp.Planner, FreeGaitTopSpeed],
) -> None:
    """Dropping the swing minimum can only raise each gait's top speed and the best."""
    _, table, planner, res = free_gait
    free = free_gait_top_speed(
        table,
        planner,
        height=H,
        frequencies=FREQS,
        stance_lengths=LENGTHS,
        swing_time_min=lambda _v, _length: 0.0,
        step=1.0,
        tol=0.02,
    )
    assert free.speed >= res.speed
    assert np.all(free.speeds >= res.speeds)


def test_free_gait_cli(capsys: pytest.CaptureFixture[str]) -> None:
    from strideplan.__main__ import main

    argv = ["study", "top-speed", "--leg", "rear", "--free-gait", "--step", "1"]
    grid = ["--frequencies", "2.5,3.5", "--stance-lengths", "0.25,0.30"]
    assert main([*argv, *grid, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["case"] for r in rows] == ["peak torques", "48 V, 23.6 C", "48 V, 113.3 C"]
    for r in rows:
        assert r["speed"] >= r["fixed_gait_speed"] > 0.0
        assert r["stride_frequency"] in (2.5, 3.5)
        assert r["swing_time"] >= r["swing_time_min"]
    assert rows[2]["speed"] <= rows[1]["speed"] <= rows[0]["speed"]  # hot <= cold <= no supply
    assert main([*argv, *grid]) == 0
    assert "| rear, peak torques |" in capsys.readouterr().out
    assert main([*argv, "--frequencies", "0"]) == 2
    assert "stride frequency" in capsys.readouterr().err


def test_free_gait_bad_input(leg_table: tuple[sp.Leg, sp.Table, sp.Planner]) -> None:
    _, table, planner = leg_table
    with pytest.raises(sp.errors.StrideplanError, match="reach"):
        free_gait_top_speed(table, planner, height=H, stance_lengths=[5.0])
    with pytest.raises(sp.errors.StrideplanError):
        free_gait_top_speed(table, planner, height=H, frequencies=[])
