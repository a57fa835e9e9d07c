"""The closed loop (strideplan.sim.simulate): each controller variant bounds at 2 m/s in MuJoCo
without falling, the same seed gives the same trajectory bit for bit (and another seed another),
the applied torques never leave the motor bank's interval, the robot stays up with a heavier
trunk and across a 2 cm step down it is not told of, a ramp's command follows its rule and its
levels are held, and bad input raises SimInputError with a message naming the argument."""

from __future__ import annotations

import math

import mujoco  # noqa: F401  # a test dependency: a missing engine must fail the suite, never skip it
import numpy as np
import pytest

from strideplan.errors import SimInputError, StrideplanError
from strideplan.sim import simulate
from strideplan.sim.loop import FALL_HEIGHT, FALL_PITCH, HOLD, RAMP_STEP, SimResult
from strideplan.sim.robot import RobotSpec


def _stays_up(res: SimResult, seconds: float) -> None:
    assert not res.fell, f"{res.controller} fell at {res.fell_at} s"
    assert math.isclose(res.t[-1], seconds - 1e-3, abs_tol=1e-9)  # every tick was run
    assert res.y.min() > FALL_HEIGHT
    assert np.abs(res.pitch).max() < FALL_PITCH
    # It moved forward near the commanded speed (a bound, not a stumble in place).
    assert 0.8 * res.speed < res.mean_speed < 1.3 * res.speed


@pytest.fixture(scope="module")
def box_run() -> SimResult:
    return simulate("box", speed=2.0, seconds=3.0, seed=0)


def test_box_stays_up_at_2_m_s(box_run: SimResult) -> None:
    _stays_up(box_run, 3.0)


def test_sdfe_raibert_stays_up_at_2_m_s() -> None:
    res = simulate("sdfe-raibert", speed=2.0, seconds=3.0, seed=0)
    _stays_up(res, 3.0)
    # Nearly every stance tick's state lay in the table's reachable cells (the torque map's).
    assert res.counters["torque_map_fallbacks"] < 0.01 * len(res.t)


def test_sdfe_stays_up_at_2_m_s() -> None:
    res = simulate("sdfe", speed=2.0, seconds=3.0, seed=0)
    assert res.counters["plans"] > 0  # the planner chose the touchdowns
    _stays_up(res, 3.0)


def test_applied_torques_stay_in_the_motor_interval(box_run: SimResult) -> None:
    r = box_run
    assert np.all(r.tau_applied >= r.tau_lo - 1e-9)
    assert np.all(r.tau_applied <= r.tau_hi + 1e-9)
    # Where the command fits the interval it is applied unchanged; elsewhere the nearer end.
    assert np.array_equal(r.tau_applied, np.clip(r.tau_cmd, r.tau_lo, r.tau_hi))
    limits = np.array([23.2, 23.2 * 5.8, 23.2 * 5.8, 23.2 * 5.8])
    peak = np.abs(r.tau_cmd).max(axis=0) / limits
    names = ("front_shoulder", "front_knee", "rear_shoulder", "rear_knee")
    assert np.allclose([r.max_torque_ratio[n] for n in names], peak)


def test_same_seed_same_bits_other_seed_other_bits() -> None:
    a = simulate("sdfe-raibert", speed=2.0, seconds=0.5, seed=7)
    b = simulate("sdfe-raibert", speed=2.0, seconds=0.5, seed=7)
    c = simulate("sdfe-raibert", speed=2.0, seconds=0.5, seed=8)
    for name in ("x", "y", "pitch", "vx", "qpos", "tau_cmd", "tau_applied"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.qpos.tobytes() != c.qpos.tobytes()


def test_heavier_trunk_stays_up() -> None:
    m = 1.1 * RobotSpec.thesis().body_mass
    res = simulate("sdfe-raibert", speed=2.0, seconds=3.0, body_mass=m)
    assert math.isclose(res.body_mass, m)
    _stays_up(res, 3.0)


@pytest.mark.parametrize("controller", ["box", "sdfe"])
def test_a_step_down_the_controller_does_not_see(controller: str) -> None:
    res = simulate(controller, speed=2.0, seconds=3.0, ground_step=(2.0, 0.02))
    assert res.x[-1] > 2.5  # it crossed the step
    _stays_up(res, 3.0)


def test_json_has_the_interface_keys(box_run: SimResult) -> None:
    d = box_run.to_dict()
    for key in ("fell", "mean_speed", "max_torque_ratio", "max_speed_held", "tick_us", "mpc_ms"):
        assert key in d
    # A 3 s run is shorter than a level's hold (HOLD = 4 s): no speed is held.
    assert box_run.levels == []
    assert d["max_speed_held"] == 0.0
    assert box_run.to_json().startswith("{")


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [
        ({"controller": "mit"}, "controller"),
        ({"speed": -1.0}, "speed"),
        ({"speed": math.nan}, "speed"),
        ({"speed": 50.0}, "speed"),
        ({"speed": "2"}, "speed"),
        ({"seconds": 0.0}, "seconds"),
        ({"seconds": math.inf}, "seconds"),
        ({"body_mass": -3.0}, "body_mass"),
        ({"body_mass": math.nan}, "body_mass"),
        ({"bus_voltage": 0.0}, "bus_voltage"),
        ({"bus_voltage": math.nan}, "bus_voltage"),
        ({"ramp": -0.5}, "ramp"),
        ({"ramp": math.inf}, "ramp"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"seed": True}, "seed"),
        ({"ground_step": (1.0,)}, "ground_step"),
        ({"ground_step": (1.0, 0.5)}, "ground_step"),
    ],
)
def test_bad_input_raises_sim_input_error(kwargs: dict[str, object], word: str) -> None:
    with pytest.raises(SimInputError, match=word) as info:
        simulate(**kwargs)  # type: ignore[arg-type]
    assert isinstance(info.value, StrideplanError)
    assert isinstance(info.value, ValueError)


def test_ramp_command_levels_and_held_speed() -> None:
    """The command holds each level HOLD seconds and rises between levels at the ramp's rate;
    both levels of a 1 -> 1.5 m/s ramp are held by the closed loop."""
    rate = 2.0
    res = simulate("box", speed=1.0, seconds=2 * HOLD + RAMP_STEP / rate + 0.5, ramp=rate)
    t, cmd = res.t, res.command_speed
    rise = RAMP_STEP / rate
    expect = np.where(
        t < HOLD,
        1.0,
        np.where(t < HOLD + rise, 1.0 + rate * (t - HOLD), 1.0 + RAMP_STEP),
    )
    second_rise = (t >= 2 * HOLD + rise) & (t < 2 * (HOLD + rise))
    expect = np.where(second_rise, 1.0 + RAMP_STEP + rate * (t - 2 * HOLD - rise), expect)
    expect = np.where(t >= 2 * (HOLD + rise), 1.0 + 2 * RAMP_STEP, expect)
    assert np.allclose(cmd, expect, atol=1e-9)
    assert [lv["level"] for lv in res.levels] == [1.0, 1.0 + RAMP_STEP]
    assert all(lv["held"] for lv in res.levels)
    assert res.max_speed_held == 1.0 + RAMP_STEP
