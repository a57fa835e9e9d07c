"""The stance-force MPC study's findings, recomputed from OSQP's solutions (docs/mpc.md).

Checked against: the leg's direct dynamics (``leg.envelope(x_{k+j}, h, v).torques(F_j)`` at every
sample, never the halfspaces the SDFE variant was solved with, never stored numbers) for the torque
findings; the trapezoid impulse of the solved forces against the demanded impulses (eq. 1.1 weight
support ``m g T / legs``, the demanded fore-aft impulse, plus ``F_zf``'s); MuJoCo (an independent
engine) for one replay. Findings: the box variant is within the limits at 2 and 4 m/s and over
them at 6 and 8 m/s (also at its best touchdown at 6 m/s); the SDFE variant has no sample over a
limit at every feasible speed tested and is infeasible at 9 m/s; a MuJoCo replay reproduces the
body force within 1 % of its peak with the foot in the friction cone; the CLI's input checks.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import strideplan as sp
from strideplan import mpc
from strideplan.cli import main
from strideplan.profiles import MpcGait

SPEEDS = (2.0, 4.0, 6.0, 8.0, 9.0)


@pytest.fixture(scope="module")
def leg() -> sp.Leg:
    return sp.Leg.front()


@pytest.fixture(scope="module")
def table() -> sp.Table:
    return sp.load_table(sp.shipped_table("front"))


@pytest.fixture(scope="module")
def study(leg: sp.Leg, table: sp.Table) -> mpc.MpcStudy:
    return mpc.mpc_study(leg, table, SPEEDS, repeats=1, replay_speeds=[6.0], box_touchdowns=False)


def _direct_ratio(leg: sp.Leg, prob: mpc.MpcProblem, forces: np.ndarray) -> np.ndarray:
    """Peak |tau| / tau_max per sample, from the direct dynamics (independent of mpc.check)."""
    lim = np.array(leg.torque_limits)
    tau = np.array(
        [
            leg.envelope(float(x), prob.height, prob.velocity).torques(f)
            for x, f in zip(prob.x, forces, strict=True)
        ]
    )
    return np.asarray((np.abs(tau) / lim).max(axis=1))


def _forces(
    study: mpc.MpcStudy, v: float, variant: mpc.Variant
) -> tuple[mpc.MpcProblem, np.ndarray]:
    i = next(i for i, p in enumerate(study.problems) if p.velocity == v)
    sol = study.solutions[i][variant]
    assert sol.forces is not None, f"{variant} unsolved at {v} m/s: {sol.status}"
    return study.problems[i], sol.forces


def test_box_variant_is_within_limits_at_low_speed_and_over_them_at_6_and_8(
    study: mpc.MpcStudy, leg: sp.Leg
) -> None:
    for v in (2.0, 4.0):
        prob, f = _forces(study, v, "box")
        assert _direct_ratio(leg, prob, f).max() < 1.0
    for v in (6.0, 8.0):
        prob, f = _forces(study, v, "box")
        ratio = _direct_ratio(leg, prob, f)
        assert ratio.max() > 1.3, (v, ratio.max())
        assert (ratio > 1.0 + mpc.OVER_TOLERANCE).mean() > 0.4
    assert study.box_first_over == 6.0  # the first speed of this grid over a limit


def test_box_variant_over_limits_at_every_touchdown_at_6(
    leg: sp.Leg, table: sp.Table, study: mpc.MpcStudy
) -> None:
    prob, _ = _forces(study, 6.0, "box")
    ratio, k = mpc.best_touchdown(leg, table, prob, "box", planner=sp.Planner(table))
    assert k is not None
    assert ratio > 1.0 + mpc.OVER_TOLERANCE


def test_sdfe_variant_has_no_sample_over_a_limit_up_to_its_feasibility_limit(
    study: mpc.MpcStudy, leg: sp.Leg
) -> None:
    feasible = [
        p.velocity
        for p, s in zip(study.problems, study.solutions, strict=True)
        if s["sdfe"].feasible
    ]
    assert feasible == [2.0, 4.0, 6.0, 8.0]
    assert study.sdfe_limit == 8.0
    assert study.first_infeasible == 9.0
    for v in feasible:
        prob, f = _forces(study, v, "sdfe")
        ratio = _direct_ratio(leg, prob, f)
        assert ratio.max() <= 1.0 + mpc.OVER_TOLERANCE, (v, ratio.max())
    # At 6 and 8 m/s the limit binds: the SDFE variant uses the torque the box variant overdraws.
    for v in (6.0, 8.0):
        prob, f = _forces(study, v, "sdfe")
        assert _direct_ratio(leg, prob, f).max() > 0.999


def test_impulses_met_and_foot_force_inside_the_cone(study: mpc.MpcStudy, leg: sp.Leg) -> None:
    gait = MpcGait()
    for prob, sols in zip(study.problems, study.solutions, strict=True):
        assert prob.foot_impulse[1] == pytest.approx(
            gait.body_mass * 9.81 / (gait.stride_frequency * gait.legs)
        )
        for sol in sols.values():
            if sol.forces is None:
                continue
            c = np.full(prob.n_samples, prob.dt)
            c[[0, -1]] /= 2
            foot = sol.forces - np.array(
                [leg.envelope(float(x), prob.height, prob.velocity).F_zf for x in prob.x]
            )
            assert c @ foot == pytest.approx(prob.foot_impulse, abs=1e-6)
            assert np.all(foot[:, 1] >= gait.preload - 1e-6)
            assert np.all(np.abs(foot[:, 0]) <= leg.friction * foot[:, 1] + 1e-6)


def test_mujoco_replay_within_one_percent_of_peak(study: mpc.MpcStudy) -> None:
    r = study.replays[6.0]
    _, f = _forces(study, 6.0, "sdfe")
    assert np.array_equal(r.demanded, f)
    assert r.max_error_pct < 1.0
    assert bool(r.in_cone.all())


def test_rows_table_and_figure(study: mpc.MpcStudy, tmp_path) -> None:
    assert {r["variant"] for r in study.rows} == {"box", "sdfe"}
    assert len(study.rows) == 2 * len(SPEEDS)
    assert "sdfe feasible up to 8 m/s" in study.table()
    assert "MpcStudy(5 speeds" in repr(study)
    out = mpc.write_csv(study, tmp_path / "mpc.csv")
    assert out.read_text().count("\n") == 1 + 2 * len(SPEEDS)
    fig = sp.plot.plot_mpc_study(study, tmp_path / "mpc.svg")
    gids = {a.get_gid() for ax in fig.axes for a in ax.get_lines()}
    assert {"ratio_box_knee_6", "ratio_sdfe_shoulder_8", "peak_box", "peak_sdfe"} <= gids


def test_cli_json_and_bad_input(tmp_path, capsys) -> None:
    assert main(["study", "mpc", "--speeds", "3", "--repeats", "1", "--replay", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["sdfe_limit"] == 3.0
    assert {r["variant"] for r in out["rows"]} == {"box", "sdfe"}
    for argv in (
        ["study", "mpc", "--plot", str(tmp_path / "x.gif")],
        ["study", "mpc", "--csv", str(tmp_path / "no" / "x.csv")],
        ["study", "mpc", "--speeds", "20"],
        ["study", "height", "--mass", "50"],  # an option of another study kind
    ):
        assert main(argv) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1
        assert "error: " in lines[0]
    assert not (tmp_path / "x.gif").exists()
