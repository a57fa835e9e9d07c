"""The bound's schedule and the swing legs (strideplan.sim.gait, strideplan.sim.swing): the stride
rule keeps a flight and fits the shipped tables at every speed, the time-based scheduler gives each
leg its duty factor and never two legs in stance at once, the MPC's contact schedule agrees with
the legs' phases, the swing path meets its ends with zero velocity and its clearance at mid-swing,
and the swing's gravity torques are MuJoCo's (an independent engine)."""

from __future__ import annotations

import math

import mujoco  # a test dependency: a missing engine must fail the suite, never skip it
import numpy as np
import pytest

from strideplan.planner import Planner
from strideplan.sim.gait import BoundScheduler, stride_rule
from strideplan.sim.loop import MAX_SPEED
from strideplan.sim.robot import Robot, RobotSpec
from strideplan.sim.swing import CLEARANCE, TOUCHDOWN_DEPTH, SwingPath, gravity_torques, min_jerk
from strideplan.tabulate import shipped_table

SPEEDS = np.linspace(0.1, MAX_SPEED, 80)


def test_stride_rule_has_a_flight_and_fits_the_tables() -> None:
    front = Planner(shipped_table("front")).x
    rear = Planner(shipped_table("rear")).x
    freq = [stride_rule(v).frequency for v in SPEEDS]
    assert np.all(np.diff(freq) > 0)  # the frequency rises with speed
    for v in SPEEDS:
        st = stride_rule(v)
        assert 0.0 < st.duty < 0.5  # two flights per stride
        assert math.isclose(st.stance_time + st.swing_time, st.period)
        assert math.isclose(st.stance_length, v * st.stance_time)
        # A stance centred on the shoulder: x from -L/2 to +L/2 inside both tables' positions.
        half = st.stance_length / 2
        assert front[0] <= -half
        assert half <= front[-1]
        assert rear[0] <= -half
        assert half <= rear[-1]


@pytest.mark.parametrize("speed", [1.0, 2.0, 3.0])
def test_scheduler_duty_and_no_double_stance(speed: float) -> None:
    sched = BoundScheduler(speed)
    dt = 1e-4
    n = round(5 * sched.stride.period / dt)
    stance = np.zeros((n, 2), dtype=bool)
    for t in range(n):
        stance[t] = [sched.leg_phase(i).stance for i in range(2)]
        sched.advance(dt, speed)
    duty = stance.mean(axis=0)
    assert np.allclose(duty, stride_rule(speed).duty, atol=2e-3)
    assert not np.any(stance.all(axis=1))  # never both legs at once
    assert np.any(~stance.any(axis=1))  # flights exist
    # The rear leg's stance starts half a stride after the front's.
    starts = [np.flatnonzero(np.diff(stance[:, i].astype(int)) == 1) for i in range(2)]
    rear_after = starts[1][starts[1] > starts[0][0]][0]
    gap = (rear_after - starts[0][0]) * dt
    assert math.isclose(gap, 0.5 * stride_rule(speed).period, abs_tol=2 * dt)


def test_contact_schedule_matches_the_leg_phases() -> None:
    sched = BoundScheduler(2.0, phase=0.37)
    n, dt = 40, 0.01
    sched_c = sched.contact_schedule(n, dt)
    for j in range(n):
        for i in range(2):
            assert sched_c[j, i] == sched.leg_phase(i, ahead=(j + 0.5) * dt).stance


def test_phase_fractions_and_times() -> None:
    sched = BoundScheduler(2.0, phase=0.1)
    st = sched.stride
    ph = sched.leg_phase(0)
    assert ph.stance
    assert math.isclose(ph.fraction, 0.1 / st.duty)
    assert math.isclose(ph.elapsed + ph.remaining, st.stance_time)
    assert math.isclose(sched.time_to_touchdown(0), 0.9 * st.period)
    rear = sched.leg_phase(1)
    assert not rear.stance
    assert math.isclose(rear.elapsed + rear.remaining, st.swing_time)


def test_swing_path_ends_and_clearance() -> None:
    path = SwingPath(start=(-0.07, 0.0), duration=0.12, target_x=0.09)
    p0, v0 = path.foot(0.0)
    p1, v1 = path.foot(0.12)
    pm, _ = path.foot(0.06)
    assert np.allclose(p0, [-0.07, 0.0])
    assert np.allclose(v0, 0.0)
    assert np.allclose(p1, [0.09, -TOUCHDOWN_DEPTH])
    assert np.allclose(v1, 0.0)
    assert math.isclose(pm[1], CLEARANCE - TOUCHDOWN_DEPTH / 2)
    # The rate is the derivative of the path (central differences).
    for t in (0.02, 0.05, 0.09):
        h = 1e-6
        fd = (path.foot(t + h)[0] - path.foot(t - h)[0]) / (2 * h)
        assert np.allclose(path.foot(t)[1], fd, rtol=1e-6, atol=1e-6)


def test_min_jerk_blend() -> None:
    assert min_jerk(0.0) == (0.0, 0.0)
    assert min_jerk(1.0) == (1.0, 0.0)
    b, db = min_jerk(0.5)
    assert math.isclose(b, 0.5)
    assert math.isclose(db, 1.875)


@pytest.mark.parametrize("pitch", [0.0, 0.2])
def test_gravity_torques_are_mujocos(pitch: float) -> None:
    """At rest, MuJoCo's bias force on the front leg's hinges is its links' gravity torque."""
    spec = RobotSpec.thesis()
    robot = Robot(spec)
    m, d = robot.model, robot.data
    rng = np.random.default_rng(1)
    lims = np.asarray(spec.front.joint_limits)
    for _ in range(5):
        u = rng.uniform(lims[:, 0], lims[:, 1])
        d.qpos[:] = m.key_qpos[0]
        d.qpos[2] = pitch
        adr = m.joint("front_q0").qposadr[0]
        d.qpos[adr : adr + 2] = u
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        dof = m.joint("front_q0").dofadr[0]
        ref = d.qfrc_bias[dof : dof + 2]
        assert np.allclose(gravity_torques(spec.front, u, pitch), ref, rtol=1e-9, atol=1e-12)
