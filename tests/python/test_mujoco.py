"""Validation of planned strides in MuJoCo, a dynamics engine strideplan did not write.

The leg is an MJCF model with the foot pinned to the ground and the shoulder carried along the
stride line (:mod:`strideplan.mujoco_model`); the planner's torques are applied and the force the
leg puts on the shoulder (the body force) and the ground's force on the foot are measured.
"""

from __future__ import annotations

import argparse

import mujoco  # a test dependency: a missing engine must fail the suite, never skip it
import numpy as np
import pytest

import strideplan as sp
from strideplan.cli import validate as cli_validate
from strideplan.cli.validate import stride_demand
from strideplan.mujoco_model import build_model, leg_mjcf, validate_in_mujoco
from strideplan.planner import Planner
from strideplan.tabulate import shipped_table
from strideplan.verify import stride_torques

assert mujoco.__version__

LEG = sp.Leg.front()


@pytest.fixture(scope="module")
def table() -> sp.Table:
    return sp.load_table(shipped_table("front"))


@pytest.fixture(scope="module")
def planner(table: sp.Table) -> Planner:
    return Planner(table)


def _demand(table, h, v, s, peak):
    c = (table.x.size - s) // 2
    return stride_demand(LEG, table.x[c : c + s], h, v, peak=peak)


# (height, speed, samples, peak vertical foot force): two heights x two speeds, on table rows.
CASES = [
    (0.45, 2.0, 17, 700.0),
    (0.45, 6.0, 13, 800.0),
    (0.40, 2.0, 11, 500.0),
    (0.40, 6.0, 15, 500.0),
]


@pytest.mark.parametrize(("h", "v", "s", "peak"), CASES)
def test_measured_body_force_matches_demand(table, planner, h, v, s, peak):
    forces = _demand(table, h, v, s, peak)
    plan = planner.plan(forces, height=h, velocity=v)
    assert plan.feasible
    val = validate_in_mujoco(LEG, plan, forces, h, v)
    assert repr(val).startswith("MujocoValidation(max_error_pct=")  # figures, not the arrays
    assert f"body_force=<{s} x 2 float64>" in repr(val)
    assert len(repr(val)) < 600
    assert val.peak > 0.9 * peak
    # Within 1 % of the peak at every sample (in practice ~1e-4 %).
    assert val.max_error_pct < 1.0, val.table()
    assert np.all(val.error_pct < 1.0)
    # The leg followed the stride: foot pinned, joints on the exact inverse kinematics.
    assert val.foot_drift < 1e-6
    assert val.joint_error < 1e-5
    # Feasible plan: the foot force pushes on the ground inside the friction cone.
    assert np.all(val.in_cone), val.friction_ratio
    assert val.max_friction_ratio < LEG.friction
    # Independent check of the SDFE relation F_g = F_b - F_zf.
    fzf = sp.sdfe_points(LEG, val.x, h, v)["F_zf"]
    assert np.allclose(val.foot_force, val.body_force - fzf, rtol=0, atol=1e-2 * peak / 100)


def test_infeasible_demand_shows_predicted_friction_violation(table, planner):
    h, v, s = 0.45, 4.0, 13
    forces = _demand(table, h, v, s, 600.0)
    good = planner.plan(forces, height=h, velocity=v)
    assert good.feasible
    k, j_bad = good.touchdown, 0
    bad = forces.copy()
    bad[j_bad, 0] -= 45.0  # touchdown foot force ~ (-45, 20) N: |Fx|/Fy ~ 2.2 > mu
    plan = planner.plan(bad, height=h, velocity=v)
    assert not plan.feasible
    # The capability matrix marks exactly that sample as outside at the forced touchdown ...
    diag = plan.capability[k + np.arange(s), np.arange(s)]
    assert list(np.flatnonzero(~diag)) == [j_bad]
    # ... and the SDFE says friction binds there.
    st = stride_torques(LEG, bad, h, v, table.x[k], table.dx)
    assert list(np.flatnonzero(~st.inside)) == [j_bad]
    assert st.binding[j_bad] == "friction"
    # MuJoCo, applying those torques: the body force is delivered, the foot force leaves the cone.
    val = validate_in_mujoco(LEG, st, bad, h, v)
    assert val.max_error_pct < 1.0
    assert not val.in_cone[j_bad]
    assert val.friction_ratio[j_bad] > LEG.friction
    assert np.all(np.delete(val.in_cone, j_bad))


def test_model_conventions():
    xml = leg_mjcf(LEG, 0.45)
    assert 'gravity="0 -9.81 0"' in xml
    assert 'axis="0 0 1"' in xml
    ml = build_model(LEG, 0.45)
    m = ml.model
    assert m.nu == 2
    assert m.neq == 1
    assert m.dof_armature[list(ml.joint_dof)] == pytest.approx(LEG.drive_inertia)
    masses = [m.body(lk.name).mass[0] for lk in LEG.links]
    assert masses == pytest.approx([lk.mass for lk in LEG.links])


def test_rear_leg_with_coupling():
    """The rear leg's four-bar (q3 = -q2) as a joint equality: one stride, torques from the
    inverse dynamics."""
    leg = sp.Leg.rear()
    h, v, s = 0.42, 3.0, 9
    lo, hi = leg.reachable_x(h)
    dx = 0.01
    x = 0.5 * (lo + hi) + dx * (np.arange(s) - (s - 1) / 2)
    forces = stride_demand(leg, x, h, v, peak=400.0)
    st = stride_torques(leg, forces, h, v, x[0], dx)
    val = validate_in_mujoco(leg, st, forces, h, v)
    assert val.max_error_pct < 1.0
    assert build_model(leg, h).model.neq == 2


def test_cli_validate(capsys):
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    cli_validate.add_parser(sub)
    args = parser.parse_args(
        [
            "validate",
            "--height",
            "0.45",
            "--velocity",
            "5",
            "--samples",
            "11",
            "--peak",
            "500",
            "--refine",
            "2",
        ]
    )
    assert args.func(args) == 0
    out = capsys.readouterr().out
    for word in ("touchdown", "max error", "MuJoCo"):
        assert word in out
