# Cross-validated: the swing dynamics against the numpy screw theory of
# reference.dynamics (itself checked against Pinocchio), energy conservation (closed
# form), the shoulder reaction force against Newton's second law on the leg's centre of mass, and
# the optimiser against the qualitative findings of thesis 4.2.3 (the leg collapses before it
# swings, figure 4-21; bang-bang torques as w -> 0); the foot constraints on an independent
# re-simulation (DOP853 at a finer output grid than the optimiser's checks), not on the
# optimiser's own constraint values.
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest
from reference import dynamics as dyn

import strideplan as sp
from strideplan.chain import GRAVITY, Chain
from strideplan.errors import ClearanceError, StrideplanError, UnreachableStateError
from strideplan.profiles import MpcGait
from strideplan.protraction import (
    ProtractionError,
    ProtractionResult,
    optimize_protraction,
    plot_protraction,
    protraction_speeds,
    reachable_clearance,
    simulate_swing,
    swing_accelerations,
    swing_endpoint,
)
from strideplan.stance import reachable_x
from strideplan.supply import Supply, required_bus_voltage, torque_interval

FAST = {"n_knots": 6, "n_steps": 30}
# The thesis's swing (4.2.3): lift-off with the foot 0.3 m behind the shoulder, touchdown 0.3 m
# ahead of it, h = 0.45 m (the default endpoints are the gait's stance, +-0.15 m).
THESIS_START, THESIS_TARGET = (0.3, 0.45), (-0.3, 0.45)


def _leg_chain(leg: sp.Leg, gravity: float = GRAVITY) -> Chain:
    lk = leg.links
    return Chain.make(
        [k.joint for k in lk],
        [k.length for k in lk],
        [k.com for k in lk],
        [k.mass for k in lk],
        [k.inertia for k in lk],
        gravity=gravity,
    )


def _saturation(opt: sp.protraction.ProtractionOptimum, limits: tuple[float, float]) -> float:
    tau = np.abs(opt.trajectory.tau)
    return float(np.mean(np.any(tau >= 0.95 * np.asarray(limits), axis=1)))


@pytest.fixture(scope="module")
def reported() -> tuple[ProtractionResult, list[tuple[int, int]]]:
    """An optimisation of three seeds, and the (done, total) steps its progress callback got:
    the thesis's swing (figure 4-21), from 0.3 m behind the shoulder to 0.3 m ahead of it."""
    steps: list[tuple[int, int]] = []
    res = optimize_protraction(
        sp.Leg.front(),
        THESIS_START,
        THESIS_TARGET,
        w=0.01,
        n_seeds=3,
        seed=1,
        progress=lambda d, n: steps.append((d, n)),
        **FAST,
    )
    return res, steps


@pytest.fixture(scope="module")
def result(reported: tuple[ProtractionResult, list[tuple[int, int]]]) -> ProtractionResult:
    return reported[0]


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_swing_dynamics_match_screw_theory(leg: sp.Leg) -> None:
    rng = np.random.default_rng(0)
    u = rng.uniform(-2, 2, (7, 2))
    ud = rng.uniform(-10, 10, (7, 2))
    tau = rng.uniform(-20, 20, (7, 2))
    chain, c = _leg_chain(leg), leg.C
    q, qd = u @ c.T, ud @ c.T
    m_u = np.einsum("ia,bij,jc->bac", c, dyn.mass_matrix(chain, q), c)
    m_u += np.diag(leg.drive_inertia)
    rhs = tau + (dyn.gravity_forces(chain, q) - dyn.bias_forces(chain, q, qd)) @ c
    ref = np.linalg.solve(m_u, rhs[..., None])[..., 0]
    np.testing.assert_allclose(swing_accelerations(leg, u, ud, tau), ref, rtol=1e-10, atol=1e-9)


@pytest.mark.parametrize("gravity", [0.0, GRAVITY])
@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_energy_conserved_without_torque(leg: sp.Leg, gravity: float) -> None:
    tr = simulate_swing(leg, [-2.0, 0.8], [6.0, -9.0], lambda _t: np.zeros(2), 0.4, gravity=gravity)
    energy = tr.kinetic + tr.potential
    assert np.ptp(tr.u[:, 1]) > 0.3  # the links exchange energy: the knee swings freely
    if gravity:
        assert np.ptp(tr.kinetic) > 0.1 * tr.kinetic[0]  # and kinetic <-> potential
    np.testing.assert_allclose(energy, energy[0], rtol=0, atol=1e-8 * max(1.0, abs(energy[0])))


@pytest.mark.parametrize("v", [0.0, 4.0])
@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_shoulder_force_is_newton(leg: sp.Leg, v: float) -> None:
    """F_b = m (g - a_com) with a_com from the links' COM Jacobians (closed form)."""
    knots = np.array([[8.0, -20.0], [-5.0, 10.0], [3.0, 15.0], [-9.0, -4.0]])
    tr = simulate_swing(leg, [-2.4, 0.5 * leg.knee_direction], [0.0, 0.0], knots, 0.15, v=v)
    chain, c = _leg_chain(leg), leg.C
    q, qd, qdd = tr.u @ c.T, tr.ud @ c.T, tr.udd @ c.T
    ma = np.zeros_like(tr.u)
    for k, link in enumerate(leg.links):
        jac = dyn.point_jacobian(chain, q, k, link.com)
        acc = np.einsum("bri,bi->br", jac, qdd) + dyn.point_jacobian_bias(chain, q, qd, k, link.com)
        ma += link.mass * acc
    expected = leg.mass * np.array([0.0, -GRAVITY]) - ma
    assert np.abs(ma).max() > 10.0  # a real swing, not a leg at rest
    np.testing.assert_allclose(tr.shoulder_force, expected, rtol=0, atol=1e-9)


def test_endpoints_follow_stride_speed() -> None:
    leg = sp.Leg.front()
    u, ud = swing_endpoint(leg, 0.3, 0.45, v=3.0)
    chain = _leg_chain(leg)
    jac = dyn.point_jacobian(chain, u, 1, leg.links[1].length)[0]
    np.testing.assert_allclose(jac @ ud, [-3.0, 0.0], atol=1e-9)  # foot at rest on the ground
    u0, ud0 = swing_endpoint(leg, -0.3, 0.45)
    np.testing.assert_allclose(ud0, 0.0)
    assert u0[0] > u[0]  # the humerus points forward at touchdown


def test_optima_reach_target_within_limits(result: ProtractionResult) -> None:
    leg = result.leg
    assert result.n_converged >= 2
    costs = [o.cost for o in result.optima]
    assert costs == sorted(costs)
    assert result.weights[0] == pytest.approx(1.0)
    assert np.all((result.weights > 0) & (result.weights <= 1))
    lim = np.asarray(result.torque_limits)
    jl = np.asarray(leg.joint_limits)
    for opt in result.optima:
        tr = opt.trajectory
        assert np.abs(tr.u[-1] - result.target[0]).max() <= result.tol[0]
        assert np.abs(tr.ud[-1] - result.target[1]).max() <= result.tol[1]
        np.testing.assert_allclose(tr.u[0], result.start[0])
        assert np.all(np.abs(tr.tau) <= lim + 1e-9)
        assert np.all(tr.u >= jl[:, 0] - 1e-3)
        assert np.all(tr.u <= jl[:, 1] + 1e-3)
        assert opt.cost == pytest.approx(opt.duration + result.w * opt.effort)
        dt = np.diff(tr.t)
        sq = (tr.tau**2).sum(axis=1)
        assert opt.effort == pytest.approx(np.sum(0.5 * (sq[1:] + sq[:-1]) * dt), rel=1e-3)
        assert 0.05 < opt.duration < 0.5


def test_leg_collapses_before_it_swings(result: ProtractionResult) -> None:
    """Figure 4-21: the knee flexes early, before the humerus has swung far."""
    tr = result.best.trajectory
    bend = tr.knee_bend
    bend0, bend1 = abs(result.start[0][1]), abs(result.target[0][1])
    quarter = tr.t <= 0.25 * tr.duration
    assert bend[quarter].max() > bend0 + np.radians(15.0)
    assert bend.max() > max(bend0, bend1) + np.radians(45.0)
    swing = (tr.u[:, 0] - tr.u[0, 0]) / (tr.u[-1, 0] - tr.u[0, 0])
    assert swing[quarter].max() < 0.1  # the humerus has barely moved forward yet
    assert tr.t[np.argmax(bend)] < 0.65 * tr.duration


def test_bang_bang_as_w_goes_to_zero() -> None:
    """Minimum time with torque bounds only is bang-bang; the foot constraints (state constraints,
    with arcs that ride them) are off, as in the thesis's formulation."""
    leg = sp.Leg.front()
    free = {"above_ground": False, "clearance": None, **FAST}
    fast = optimize_protraction(leg, w=1e-4, n_seeds=2, seed=2, **free)
    slow = optimize_protraction(leg, w=0.1, n_seeds=2, seed=2, **free)
    sat_fast = _saturation(fast.best, fast.torque_limits)
    sat_slow = _saturation(slow.best, slow.torque_limits)
    assert sat_fast > 0.6
    assert sat_fast > sat_slow + 0.5
    assert fast.best.duration < 0.6 * slow.best.duration


def test_plot_and_cli(result: ProtractionResult, tmp_path: Path) -> None:
    from strideplan.cli import protraction as cli_protraction

    # SVG here, PNG through the CLI below; the three formats are the save every figure shares
    # (test_cli.py::test_every_figure_type).
    out = plot_protraction(result, tmp_path / "swing.svg")
    assert out.stat().st_size > 1000
    svg = out.read_text()
    for gid in ("swing_time_colorbar", "swing_pose_0", "torque_limit_shoulder"):
        assert f'id="{gid}"' in svg, gid  # the time key, the poses, the limits in the legend
    parser = argparse.ArgumentParser()
    cli_protraction.add_parser(parser.add_subparsers())
    png = tmp_path / "cli.png"
    args = parser.parse_args(
        [
            "protraction",
            "--seeds",
            "1",
            "--knots",
            "6",
            "--steps",
            "30",
            "--plot",
            str(png),
            "--no-progress",
        ]
    )
    assert args.func(args) == 0
    assert png.stat().st_size > 1000
    bad = parser.parse_args(["protraction", "--seeds", "1", "--w", "-1", "--no-progress"])
    assert bad.func(bad) == 2
    volts = parser.parse_args(["protraction", "--bus-voltage", "-3", "--no-progress"])
    assert volts.func(volts) == 2
    assert parser.parse_args(["protraction", "--bus-voltage", "unlimited"]).bus_voltage == np.inf


def test_bad_input(result: ProtractionResult) -> None:
    leg = sp.Leg.front()
    with pytest.raises(ProtractionError):
        optimize_protraction(leg, w=-1.0)
    with pytest.raises(ProtractionError):
        optimize_protraction(leg, n_knots=1)
    with pytest.raises(ProtractionError):
        optimize_protraction(leg, limits=(0.0, 10.0))
    with pytest.raises(ProtractionError):
        optimize_protraction(leg, start=[1.0, 2.0, 3.0])
    with pytest.raises(UnreachableStateError):
        optimize_protraction(leg, start=(0.6, 0.45))
    with pytest.raises(ProtractionError):
        simulate_swing(leg, [0.0, 0.5], [0.0, 0.0], np.zeros((1, 2)), 0.1)
    with pytest.raises(ProtractionError):
        simulate_swing(leg, [0.0, 0.5], [0.0, 0.0], np.zeros((3, 2)), -0.1)
    with pytest.raises(ProtractionError):
        plot_protraction(result, "x.jpg")
    assert issubclass(ProtractionError, StrideplanError)
    assert issubclass(ProtractionError, ValueError)


def _foot_heights(res: ProtractionResult, opt: sp.protraction.ProtractionOptimum) -> np.ndarray:
    """Foot height above the ground along an independent DOP853 re-simulation (2001 samples)."""
    tr = simulate_swing(
        res.leg, res.start[0], res.start[1], opt.knots, opt.duration, v=res.v, n_out=2001
    )
    ground = tr.foot[0, 1]
    return np.asarray(tr.foot[:, 1] - ground)


@pytest.mark.long  # four speeds by continuation: about ten seconds of SLSQP (pytest -m long)
def test_foot_clear_of_the_ground_at_four_speeds() -> None:
    """Continued in speed, the swing converges at 2, 5, 8 and 10 m/s from most starts, and the
    re-simulated foot stays at or above the ground (0.1 mm: the check's tolerance) with the
    mid-swing clearance met. Reduced: 2 random seeds per speed (docs: 12)."""
    leg = sp.Leg.front()
    steps: list[tuple[int, int]] = []
    results = protraction_speeds(
        leg, (2.0, 5.0, 8.0, 10.0), n_seeds=2, seed=0, progress=lambda d, n: steps.append((d, n))
    )
    assert steps == [(d, 8) for d in range(1, 9)]  # the random seeds of every speed
    assert len(repr(results)) < 4 * 500  # each result prints in one short line
    for res in results:
        starts = res.n_seeds + res.n_initial
        assert 2 * res.n_converged > starts, (res.v, res.n_converged, starts)
        assert res.n_random_converged >= 1, res.v
        for opt in res.optima:
            height = _foot_heights(res, opt)
            assert height.min() >= -1e-4, (res.v, height.min())
            mid = float(np.interp(0.5, np.linspace(0.0, 1.0, height.size), height))
            assert mid >= 0.03 - 1e-4
            # lift-off and touchdown are on the ground
            assert abs(height[0]) < 1e-12
            assert abs(height[-1]) < 1e-4
    # Faster strides cost more: the end rates grow with the speed.
    costs = [r.best.cost for r in results]
    assert costs == sorted(costs)


def test_without_foot_constraints_the_foot_digs_in() -> None:
    """The thesis's formulation (no ground) puts the foot below the ground for part of the swing;
    with the constraints the same seeds keep it above."""
    leg = sp.Leg.front()
    kw = {"n_seeds": 2, "seed": 0, "v": 2.0, **FAST}
    ends = (THESIS_START, THESIS_TARGET)
    free = optimize_protraction(
        leg, *ends, above_ground=False, clearance=None, below_shoulder=None, **kw
    )
    held = optimize_protraction(leg, *ends, below_shoulder=None, **kw)
    assert _foot_heights(free, free.best).min() < -1e-3
    assert _foot_heights(held, held.best).min() >= -1e-4
    assert held.best.cost >= free.best.cost - 1e-6  # a constraint cannot make it cheaper


def test_clearance_errors() -> None:
    leg = sp.Leg.front()
    u0 = swing_endpoint(leg, 0.3, 0.45)[0]
    last = len(leg.links) - 1
    ground = float(
        sp.protraction.model.SwingModel(leg, GRAVITY).point(u0[None], last, leg.links[last].length)[
            0, 1
        ]
    )
    reach = reachable_clearance(leg, ground)
    # the reach is where the joint-limit box puts the foot highest: no grid point beats it
    (a0, a1), (b0, b1) = leg.joint_limits
    grid = np.stack(np.meshgrid(np.linspace(a0, a1, 60), np.linspace(b0, b1, 60)), -1).reshape(
        -1, 2
    )
    y = sp.protraction.model.SwingModel(leg, GRAVITY).point(grid, last, leg.links[last].length)[
        :, 1
    ]
    assert y.max() - ground <= reach + 1e-9
    assert 0.1 < reach <= sum(lk.length for lk in leg.links) - ground
    with pytest.raises(ClearanceError, match="more than the front leg can lift"):
        optimize_protraction(leg, clearance=reach + 0.01, n_seeds=1)
    for bad in (-0.01, float("nan"), float("inf")):
        with pytest.raises(ClearanceError):
            optimize_protraction(leg, clearance=bad, n_seeds=1)
    with pytest.raises(ClearanceError, match="one level"):
        optimize_protraction(leg, start=(0.3, 0.45), target=(-0.3, 0.40), n_seeds=1)
    assert issubclass(ClearanceError, ProtractionError)


def test_result_prints_its_figures_not_its_trajectories(result: ProtractionResult) -> None:
    text = repr(result)
    assert "\n" not in text
    assert len(text) < 500
    assert text.startswith(f"ProtractionResult(n_converged={result.n_converged}, best_cost=")
    assert "ProtractionOptimum(" not in text  # the optima are summarised, not printed
    opt = repr(result.best)
    assert len(opt) < 500
    assert "trajectory=<SwingTrajectory>" in opt
    assert f"knots=<{result.best.knots.shape[0]} x 2 float64>" in opt


def test_optimize_protraction_reports_each_start(
    reported: tuple[ProtractionResult, list[tuple[int, int]]],
) -> None:
    assert reported[1] == [(1, 3), (2, 3), (3, 3)]


# 8 knots, 42 RK4 steps: 7 knot intervals of 6 steps, so the optimiser's nodes are every
# duration / 42 and its midpoints half-way between.
SUPPLY_FAST = {"n_knots": 8, "n_steps": 42}


def _nodes_and_midpoints(res: ProtractionResult, opt: sp.protraction.ProtractionOptimum) -> tuple:
    """An independent DOP853 re-simulation sampled at the optimiser's nodes and midpoints."""
    n = 2 * SUPPLY_FAST["n_steps"] + 1
    tr = simulate_swing(
        res.leg, res.start[0], res.start[1], opt.knots, opt.duration, v=res.v, n_out=n
    )
    return tr.tau, tr.ud


def test_swing_within_the_supply_at_48_volts() -> None:
    """The thesis's swing at 2 m/s needs more than 48 V at the knee (back-EMF); optimised with
    the 48 V supply, its re-simulated torques are inside the drive interval at every node and
    midpoint: by the C++ drive interval and by the numpy voltage and current of the drives."""
    leg = sp.Leg.front()
    supply = Supply.thesis("front", 48.0)
    kw = {"v": 2.0, "n_seeds": 2, "seed": 0, **SUPPLY_FAST}
    free = optimize_protraction(leg, THESIS_START, THESIS_TARGET, **kw)
    held = optimize_protraction(leg, THESIS_START, THESIS_TARGET, supply=supply, **kw)
    tau, ud = _nodes_and_midpoints(free, free.best)
    assert required_bus_voltage(supply, tau, ud) > 52.0  # the constraint matters
    assert held.converged
    assert held.supply is supply
    for opt in held.optima:
        tau, ud = _nodes_and_midpoints(held, opt)
        lo, hi = torque_interval(supply, ud, leg.torque_limits, table_limits=leg.torque_limits)
        assert int(np.sum((tau < lo) | (tau > hi))) == 0
        assert required_bus_voltage(supply, tau, ud) <= 48.0
        assert opt.required_voltage == pytest.approx(opt.required_bus_voltage(supply))
        assert 40.0 < opt.required_voltage <= 48.0 + 0.1  # the knee rides the bus voltage
    assert held.best.cost >= free.best.cost - 1e-6  # a constraint cannot make it cheaper


def test_no_swing_past_the_overcurrent_speed() -> None:
    """At 10 m/s the thesis's touchdown knee rate (77 rad/s) is past (V_bus + R i_max) / (N k_e),
    where the back-EMF alone drives more than the current limit: no swing, and it says so."""
    leg = sp.Leg.front()
    supply = Supply.thesis("front", 48.0)
    knee = supply.knee
    past = (48.0 + knee.resistance * knee.i_max) / (knee.gear_ratio * knee.kt)
    res = optimize_protraction(leg, THESIS_START, THESIS_TARGET, v=10.0, supply=supply, n_seeds=1)
    assert abs(res.target[1][1]) > past
    assert not res.converged
    assert res.n_converged == 0
    assert f"knee rate {abs(res.target[1][1]):.1f} rad/s is past the {past:.1f} rad/s" in res.reason
    with pytest.raises(ProtractionError, match="no swing within the 48 V supply"):
        _ = res.best


def test_apex_below_the_ceiling() -> None:
    """A ceiling 7 cm above the ground binds (the free apex is higher) and the independent
    re-simulation's foot stays under it."""
    leg = sp.Leg.front()
    kw = {"v": 2.0, "n_seeds": 2, "seed": 0, **FAST}
    free = optimize_protraction(leg, below_shoulder=None, **kw)
    low = optimize_protraction(leg, below_shoulder=0.45 - 0.07, **kw)
    assert _foot_heights(free, free.best).max() > 0.07 + 1e-3
    assert low.converged
    for opt in low.optima:
        height = _foot_heights(low, opt)
        assert height.max() <= 0.07 + 1e-4
        assert opt.max_foot_height == pytest.approx(height.max(), abs=1e-4)
    with pytest.raises(ClearanceError, match=r"not above the 0\.03 m clearance"):
        optimize_protraction(leg, below_shoulder=0.43, n_seeds=1)


def test_endpoints_are_the_gaits_stance() -> None:
    """The default swing lifts off where the gait's stance ends and touches down where the next
    begins: the feet 0.30 m apart relative to the shoulder, centred on the leg's reach."""
    for leg in (sp.Leg.front(), sp.Leg.rear()):
        model = sp.protraction.model.SwingModel(leg, GRAVITY)
        last = model.chain.n - 1
        x_lift, x_td = sp.protraction.default_endpoints(leg, 0.45)
        feet = model.point(
            np.stack([swing_endpoint(leg, x_lift, 0.45)[0], swing_endpoint(leg, x_td, 0.45)[0]]),
            last,
            leg.links[last].length,
        )
        lo, hi = reachable_x(leg, 0.45)
        # the shoulder is at (x, h) relative to the foot: the foot is at (-x, -h) from it
        np.testing.assert_allclose(feet[:, 1], -0.45, atol=1e-9)
        assert feet[1, 0] - feet[0, 0] == pytest.approx(MpcGait().stance_length, abs=1e-9)
        assert -0.5 * (feet[0, 0] + feet[1, 0]) == pytest.approx(0.5 * (lo + hi), abs=1e-9)
    res = optimize_protraction(sp.Leg.front(), v=2.0, n_seeds=1, seed=0, **FAST)
    np.testing.assert_allclose(res.start[0], swing_endpoint(sp.Leg.front(), 0.15, 0.45, 2.0)[0])
    np.testing.assert_allclose(res.target[1], swing_endpoint(sp.Leg.front(), -0.15, 0.45, 2.0)[1])


def test_cli_reports_the_voltage_each_swing_needs(capsys: pytest.CaptureFixture[str]) -> None:
    """``--json``: within a 48 V bus each optimum needs at most 48 V (the re-simulation's
    largest terminal voltage); unlimited, the bus is null and the swing may need more."""
    from strideplan.cli import protraction as cli_protraction

    parser = argparse.ArgumentParser()
    cli_protraction.add_parser(parser.add_subparsers())
    common = ["protraction", "--seeds", "1", "--knots", "8", "--steps", "42", "--no-progress"]
    thesis = ["--x-liftoff", "0.3", "--x-touchdown", "-0.3", "--speed", "2", "--json"]
    needed = {}
    for bus in ("48", "unlimited"):
        args = parser.parse_args([*common, *thesis, "--bus-voltage", bus])
        assert args.func(args) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["bus_voltage"] == (48.0 if bus == "48" else None)
        needed[bus] = [o["required_bus_voltage"] for o in data["optima"]]
    assert 0.0 < max(needed["48"]) <= 48.0 + 0.1
    assert min(needed["unlimited"]) > 50.0  # the thesis's swing at 2 m/s: 59 V at the knee
