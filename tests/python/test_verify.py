"""Verification of plans by inverse dynamics (thesis 5.2.4) against the table method.

Reference: the direct dynamics (``sdfe_points``, checked against Pinocchio in test_dynamics.py).
The table is exact in speed on its height rows, so the planner's torques must match the inverse
dynamics to round-off there; between rows the table interpolates and is only approximate.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import strideplan as sp
from strideplan.cli.validate import stride_demand
from strideplan.planner import Planner
from strideplan.tabulate import shipped_table
from strideplan.verify import stride_torques, verify_plan


@pytest.fixture(scope="module")
def table() -> sp.Table:
    return sp.load_table(shipped_table("front"))


@pytest.fixture(scope="module")
def planner(table: sp.Table) -> Planner:
    return Planner(table)


LEG = sp.Leg.front()


def _plan(table, planner, h, v, s, peak):
    x = table.x
    c = (x.size - s) // 2
    forces = stride_demand(LEG, x[c : c + s], h, v, peak=peak)
    plan = planner.plan(forces, height=h, velocity=v)
    assert plan.feasible, (h, v, s, peak)
    return plan, forces


@pytest.mark.parametrize("h", [0.40, 0.425, 0.45, 0.475])
@pytest.mark.parametrize("v", [1.0, 4.0, 9.0])
def test_table_torques_match_inverse_dynamics_on_rows(table, planner, h, v):
    plan, forces = _plan(table, planner, h, v, 13, 450.0)
    ver = verify_plan(LEG, plan, forces, h, v)
    assert ver.max_rel_error < 1e-6
    assert np.all(ver.rel_error < 1e-6)
    assert ver.max_abs_error < 1e-6 * np.abs(ver.torques_dynamics).max()
    assert np.allclose(
        ver.x, table.x[plan.touchdown : plan.touchdown + forces.shape[0]], rtol=0, atol=1e-12
    )
    # The exactly computed SDFE agrees with the planner on feasibility and margins.
    assert ver.feasible
    assert np.all(ver.inside)
    assert np.allclose(ver.margins, plan.margins, rtol=1e-6, atol=1e-6)
    assert ver.effort == pytest.approx(plan.effort, rel=1e-9)


def test_between_rows_is_approximate_but_close(table, planner):
    h, v = 0.4375, 3.0
    plan, forces = _plan(table, planner, h, v, 13, 450.0)
    ver = verify_plan(LEG, plan, forces, h, v)
    assert ver.max_rel_error < 0.05  # interpolated rows: small, not round-off


@pytest.mark.parametrize("interpolate", ["linear", "foot"])
def test_refinement_keeps_original_instants(table, planner, interpolate):
    h, v = 0.45, 3.0
    plan, forces = _plan(table, planner, h, v, 15, 600.0)
    base = verify_plan(LEG, plan, forces, h, v)
    for r in (2, 4, 8):
        ver = verify_plan(LEG, plan, forces, h, v, refine=r, interpolate=interpolate)
        ref = ver.refined
        assert ref is not None
        assert ref.factor == r
        assert ref.t.size == r * (forces.shape[0] - 1) + 1
        assert np.allclose(ref.t[::r], base.t, rtol=0, atol=1e-15)
        assert np.allclose(ref.forces[::r], forces, rtol=0, atol=1e-9)
        assert np.allclose(ref.torques[::r], base.torques_dynamics, rtol=0, atol=1e-9)
        assert np.allclose(ref.margins[::r], base.margins, rtol=0, atol=1e-9)


def test_refinement_converges_with_analytic_profile(table, planner):
    """With the exact profile as a callable the refined margin converges (nested grids)."""
    h, v, s, peak = 0.45, 3.0, 15, 600.0
    plan, forces = _plan(table, planner, h, v, s, peak)
    dt = plan.dt
    ts = (s - 1) * dt
    amp = (2 / 3) * peak * (s - 1) * table.dx / (2 * h)

    def profile(t):
        # The demand's continuous form: F_zf of the centred reference stride + the foot part.
        tau = np.asarray(t) / ts
        c = (table.x.size - s) // 2
        fzf_ref = sp.sdfe_points(LEG, table.x[c] + v * np.asarray(t), h, v)["F_zf"]
        foot = np.stack(
            [amp * -6 * tau * (1 - tau) * (1 - 2 * tau), 20.0 + 4 * peak * tau * (1 - tau)], axis=1
        )
        return fzf_ref + foot

    mins = []
    for r in (1, 2, 4, 8, 16):
        ver = verify_plan(LEG, plan, forces, h, v, refine=r, interpolate=profile)
        m = ver.margins if ver.refined is None else ver.refined.margins
        if ver.refined is not None:
            assert np.allclose(ver.refined.torques[::r], ver.torques_dynamics, atol=1e-9)
        mins.append(float(m.min()))
    assert all(b <= a + 1e-9 for a, b in itertools.pairwise(mins))  # nested instants
    steps = np.abs(np.diff(mins))
    assert steps[-1] <= steps[-2] + 1e-9


def test_refinement_finds_violation_between_samples(table, planner):
    h, v, s = 0.45, 3.0, 15
    plan, forces = _plan(table, planner, h, v, s, 600.0)
    t = plan.dt * np.arange(s)
    mid = 0.5 * (t[6] + t[7])

    def spiky(tt):
        base = np.stack([np.interp(tt, t, forces[:, i]) for i in range(2)], axis=1)
        base[np.isclose(tt, mid), 1] += 3000.0  # only between samples 6 and 7
        return base

    ver = verify_plan(LEG, plan, forces, h, v, refine=2, interpolate=spiky)
    assert np.all(ver.inside)
    assert not ver.refined.feasible
    assert not ver.feasible
    assert ver.refined.first_violation == pytest.approx(mid)


def test_stride_torques_reports_friction_violation(table, planner):
    h, v, s = 0.45, 3.0, 15
    plan, forces = _plan(table, planner, h, v, s, 600.0)
    k = plan.touchdown
    st = stride_torques(LEG, forces, h, v, table.x[k], table.dx)
    assert st.feasible
    assert np.allclose(st.torques, plan.torques, rtol=0, atol=1e-9)
    bad = forces.copy()
    bad[0, 0] -= 40.0  # foot force at touchdown: 20 N up, ~40 N back: beyond mu = 0.9
    st = stride_torques(LEG, bad, h, v, table.x[k], table.dx)
    assert not st.feasible
    assert list(np.flatnonzero(~st.inside)) == [0]
    assert st.binding[0] == "friction"


def test_errors(table, planner):
    h, v = 0.45, 3.0
    plan, forces = _plan(table, planner, h, v, 15, 600.0)
    with pytest.raises(ValueError, match="refine"):
        verify_plan(LEG, plan, forces, h, v, refine=0)
    with pytest.raises(ValueError, match="interpolate"):
        verify_plan(LEG, plan, forces, h, v, refine=2, interpolate="cubic")
    with pytest.raises(sp.errors.ShapeError):
        verify_plan(LEG, plan, forces[:-1], h, v)
    infeasible = planner.plan(forces * 10.0, height=h, velocity=v)
    assert not infeasible.feasible
    with pytest.raises(ValueError, match="infeasible"):
        verify_plan(LEG, infeasible, forces * 10.0, h, v)
