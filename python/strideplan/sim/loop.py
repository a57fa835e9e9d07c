"""The closed loop: a controller variant drives the MuJoCo half robot, tick by tick.

Each 1 kHz control tick reads the robot's state (:class:`~strideplan.sim.robot.Robot`), the
controller (:class:`~strideplan.sim.controller.StrideController`) computes the commanded torques,
the motor bank (:class:`~strideplan.sim.motors.MotorBank`) clamps them to what the drives give at
the present joint rates (current, bus voltage, torque limit) and MuJoCo integrates the robot under
the applied torques for one tick (:meth:`Robot.step`). Nothing else reaches MuJoCo: no prescribed
motion, no planner output but through the torque command.

* **Start.** The trunk at the nominal height, level, moving at the commanded speed, the front foot
  on the ground at its touchdown point (``L / 2`` ahead of the shoulder), the rear foot on the
  ground ``L / 2`` behind its shoulder (the rear leg starts in swing). ``seed`` perturbs it:
  height by U(-5, 5) mm, pitch by U(-1, 1) deg, speed by U(-2, 2) %
  (``numpy.random.default_rng(seed)``); the same seed gives the same bits.
* **Fall.** The run stops as fallen when the trunk's COM is below :data:`FALL_HEIGHT` or its
  pitch beyond :data:`FALL_PITCH` (the model's trunk does not collide with the ground; at 0.25 m
  its COM is still 0.2 m above it).
* **Ramp.** ``ramp=A``: the command holds ``speed`` for :data:`HOLD` seconds, then rises at
  ``A`` m/s^2 by :data:`RAMP_STEP` to the next level, holds it :data:`HOLD` seconds, and so on until
  ``seconds`` is up. A level is *held* when its whole hold passed without a fall, with the mean
  speed over the hold (trunk displacement / time) within :data:`HELD_TOLERANCE` of the level;
  ``max_speed_held`` is the highest held level (0 when none). Without a ramp the run is one
  level: ``speed``, held over the last :data:`HOLD` seconds (the run must last that long).
  ``levels`` lists each level's hold: its mean speed, whether it was held and, over the hold
  alone, the peak torque ratios (largest over the joints, whole and stance), the saturated share
  and the cost of transport, so that a held speed is read apart from the fall that ends a ramp.
* **Metrics.** ``mean_speed``: trunk displacement / time over the second half of the run (up to
  the fall); ``max_torque_ratio``: peak ``|commanded torque| / limit`` per joint
  (``stance_torque_ratio``: the same over the ticks its leg is in stance, where the variants'
  force rows and torque maps act; ``stance`` records them per tick);
  ``saturated_share``: share of ticks at which the motor bank could not give some joint's command
  (per joint in ``saturated_share_joint``; ``swing_saturated_share``: the share of ticks at which
  a joint saturated while its leg swung); ``max_voltage``, ``max_winding_temp``: the motor
  bank's peaks; ``cost_of_transport``: electrical energy (the motor bank's power, no regeneration)
  over ``m g`` times the distance travelled; ``tick_us``: median and 99th percentile of the time
  spent in the controller's C++ calls per tick; ``mpc_ms``: the same of the MPC's solve times.
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._extras import require_extra
from ..chain import GRAVITY
from ..errors import SimInputError
from ..progress import Progress, check_progress
from .controller import CONTROLLERS, TICK, ControllerName, StrideController
from .gait import LEGS, stride_rule
from .motors import MotorBank
from .robot import Robot, RobotSpec

__all__ = [
    "FALL_HEIGHT",
    "FALL_PITCH",
    "HELD_TOLERANCE",
    "HOLD",
    "JOINTS",
    "MAX_SPEED",
    "RAMP_STEP",
    "SimResult",
    "simulate",
]

FloatArray = NDArray[np.float64]
#: The joints, in the order of the torque arrays.
JOINTS = ("front_shoulder", "front_knee", "rear_shoulder", "rear_knee")
#: Fallen: trunk COM below this height [m] ...
FALL_HEIGHT = 0.25
#: ... or pitch beyond this [rad] (30 deg).
FALL_PITCH = math.radians(30.0)
#: Seconds a speed level is held.
HOLD = 4.0
#: Step between the ramp's levels [m/s].
RAMP_STEP = 0.5
#: A level is held when the mean speed is within this share of it.
HELD_TOLERANCE = 0.05
#: Highest commanded speed [m/s] (the gait's stance stays inside the shipped tables up to here).
MAX_SPEED = 8.0
#: Longest run [s].
MAX_SECONDS = 600.0
#: Largest ramp rate [m/s^2].
MAX_RAMP = 20.0


# The fields of SimResult.to_dict, in order.
_JSON_KEYS = (
    "controller",
    "speed",
    "seconds",
    "seed",
    "bus_voltage",
    "body_mass",
    "ramp",
    "ground_step",
    "fell",
    "fell_at",
    "mean_speed",
    "max_speed_held",
    "max_torque_ratio",
    "stance_torque_ratio",
    "saturated_share",
    "saturated_share_joint",
    "swing_saturated_share",
    "max_voltage",
    "max_winding_temp",
    "cost_of_transport",
    "tick_us",
    "mpc_ms",
    "counters",
    "levels",
)


@dataclass(frozen=True, eq=False)
class SimResult:
    """One closed-loop run (module docstring for the metrics); arrays have one row per tick."""

    controller: str
    speed: float
    seconds: float
    seed: int
    bus_voltage: float
    body_mass: float
    ramp: float | None
    ground_step: tuple[float, float] | None
    fell: bool
    fell_at: float | None
    mean_speed: float
    max_speed_held: float
    max_torque_ratio: dict[str, float]
    stance_torque_ratio: dict[str, float]
    saturated_share: float
    saturated_share_joint: dict[str, float]
    swing_saturated_share: dict[str, float]
    max_voltage: float
    max_winding_temp: float
    cost_of_transport: float
    tick_us: dict[str, float]
    mpc_ms: dict[str, float]
    counters: dict[str, int]
    levels: list[dict[str, float | bool]]
    t: FloatArray = field(repr=False)
    command_speed: FloatArray = field(repr=False)
    x: FloatArray = field(repr=False)
    y: FloatArray = field(repr=False)
    pitch: FloatArray = field(repr=False)
    vx: FloatArray = field(repr=False)
    qpos: FloatArray = field(repr=False)
    tau_cmd: FloatArray = field(repr=False)
    tau_applied: FloatArray = field(repr=False)
    tau_lo: FloatArray = field(repr=False)
    tau_hi: FloatArray = field(repr=False)
    stance: NDArray[np.bool_] = field(repr=False)
    touchdowns: list[tuple[float, str, float, float]] = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """The scalars, dicts and the held levels (no arrays): the JSON of ``strideplan
        simulate``; infinities (an unlimited bus) as ``null``."""

        def clean(v: Any) -> Any:
            if isinstance(v, float) and not math.isfinite(v):
                return None
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            return v

        return {k: clean(getattr(self, k)) for k in _JSON_KEYS}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON."""
        return json.dumps(self.to_dict(), indent=2)


def _real(value: object, name: str, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        msg = f"{name} must be a real number ({what}), got {type(value).__name__} {value!r}"
        raise SimInputError(msg)
    v = float(value)
    if math.isnan(v):
        raise SimInputError(f"{name} must be a number ({what}), got NaN")
    return v


def _check(
    controller: object,
    speed: object,
    seconds: object,
    ramp: object,
    body_mass: object,
    bus_voltage: object,
    seed: object,
    ground_step: object,
) -> tuple[ControllerName, float, float, float | None, float | None, float, int, Any]:
    if controller not in CONTROLLERS:
        msg = f"controller must be one of {', '.join(CONTROLLERS)}, got {controller!r}"
        raise SimInputError(msg)
    v = _real(speed, "speed", f"m/s, in (0, {MAX_SPEED:g}]")
    if not 0.0 < v <= MAX_SPEED:
        raise SimInputError(f"speed must lie in (0, {MAX_SPEED:g}] m/s, got {v}")
    secs = _real(seconds, "seconds", f"s, in (0, {MAX_SECONDS:g}]")
    if not 0.0 < secs <= MAX_SECONDS:
        raise SimInputError(f"seconds must lie in (0, {MAX_SECONDS:g}] s, got {secs}")
    a: float | None = None
    if ramp is not None:
        a = _real(ramp, "ramp", f"m/s^2, in (0, {MAX_RAMP:g}], or None")
        if not 0.0 < a <= MAX_RAMP:
            raise SimInputError(f"ramp must lie in (0, {MAX_RAMP:g}] m/s^2 (or None), got {a}")
    m: float | None = None
    if body_mass is not None:
        m = _real(body_mass, "body_mass", "kg of the trunk, or None for the thesis's")
        if not 1.0 <= m <= 200.0:
            raise SimInputError(f"body_mass must lie in [1, 200] kg (or None), got {m}")
    u = _real(bus_voltage, "bus_voltage", "V, > 0; math.inf for an unlimited supply")
    if not u > 0.0:
        raise SimInputError(f"bus_voltage must be > 0 V (math.inf: unlimited), got {u}")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or int(seed) < 0:
        raise SimInputError(f"seed must be an integer >= 0, got {seed!r}")
    step = None
    if ground_step is not None:
        try:
            if not isinstance(ground_step, (tuple, list)):
                raise TypeError
            xs, drop = (float(g) for g in ground_step)
        except (TypeError, ValueError):
            msg = f"ground_step must be (x_step [m], drop [m]) or None, got {ground_step!r}"
            raise SimInputError(msg) from None
        if not (math.isfinite(xs) and math.isfinite(drop) and 0.0 <= drop <= 0.1):
            msg = f"ground_step must be finite, with a drop in [0, 0.1] m, got {ground_step!r}"
            raise SimInputError(msg)
        step = (xs, drop)
    return controller, v, secs, a, m, u, int(seed), step


def _levels(speed: float, seconds: float, ramp: float | None) -> list[tuple[float, float, float]]:
    """The held levels ``(level, start, end)`` of the command (module docstring)."""
    if ramp is None:
        return [(speed, seconds - HOLD, seconds)] if seconds >= HOLD - 1e-9 else []
    out = []
    t, level = 0.0, speed
    while t + HOLD <= seconds + 1e-9 and level <= MAX_SPEED + 1e-9:
        out.append((level, t, t + HOLD))
        t += HOLD + RAMP_STEP / ramp
        level += RAMP_STEP
    return out


def _command(t: float, speed: float, ramp: float | None) -> float:
    """The commanded speed at time ``t`` (module docstring)."""
    if ramp is None:
        return speed
    cycle = HOLD + RAMP_STEP / ramp
    n = math.floor(t / cycle)
    into = t - n * cycle
    level = speed + n * RAMP_STEP + max(0.0, into - HOLD) * ramp
    return min(MAX_SPEED, level)


def _stats(values: list[float], scale: float) -> dict[str, float]:
    if not values:
        return {"median": math.nan, "p99": math.nan}
    a = np.asarray(values, dtype=np.float64) * scale
    return {"median": float(np.median(a)), "p99": float(np.percentile(a, 99))}


def simulate(
    controller: str = "sdfe",
    speed: float = 2.0,
    seconds: float = 10.0,
    *,
    ramp: float | None = None,
    body_mass: float | None = None,
    bus_voltage: float = 48.0,
    seed: int = 0,
    ground_step: tuple[float, float] | None = None,
    progress: object = None,
) -> SimResult:
    """Run ``controller`` on the MuJoCo half robot for ``seconds`` (module docstring).

    Args:
        controller: ``"box"``, ``"sdfe"`` or ``"sdfe-raibert"``
            (:mod:`strideplan.sim.controller`).
        speed: commanded forward speed [m/s] (the ramp's first level).
        seconds: simulated time [s].
        ramp: None, or the ramp's rate [m/s^2] (module docstring).
        body_mass: the trunk's mass [kg] (motors included); None: the thesis's.
        bus_voltage: the drives' bus voltage [V]; ``math.inf``: no supply limit.
        seed: the start's perturbation (module docstring).
        ground_step: None, or ``(x_step, drop)``: the ground drops by ``drop`` [m] for
            ``x > x_step`` (the controller is not told).
        progress: :mod:`strideplan.progress` (one step per 0.1 s simulated).

    Raises:
        SimInputError: a bad argument (the message says which and what to fix).
        MissingExtraError: mujoco, osqp or scipy is not installed (the ``sim`` extra).
    """
    name, v, secs, a, m, u, sd, step = _check(
        controller, speed, seconds, ramp, body_mass, bus_voltage, seed, ground_step
    )
    check_progress(progress)
    require_extra("sim", "mujoco", "osqp", "scipy", needed_by="strideplan.sim.simulate")
    spec = RobotSpec.thesis(body_mass=m)
    robot = Robot(spec, ground_step=step)
    bank = MotorBank.thesis(spec, u)
    rng = np.random.default_rng(sd)
    half_l = stride_rule(v).stance_length / 2.0
    robot.reset(
        x=0.0,
        height=spec.nominal_height + float(rng.uniform(-0.005, 0.005)),
        pitch=math.radians(float(rng.uniform(-1.0, 1.0))),
        vx=v * (1.0 + float(rng.uniform(-0.02, 0.02))),
        feet={"front": half_l, "rear": -half_l},
    )
    ctl = StrideController(name, spec, u, v)
    n = round(secs / TICK)
    nq = int(robot.model.nq)
    rec_t = np.empty(n)
    rec_cmd = np.empty(n)
    rec_x = np.empty(n)
    rec_y = np.empty(n)
    rec_pitch = np.empty(n)
    rec_vx = np.empty(n)
    rec_q = np.empty((n, nq))
    tau_cmd = np.empty((n, 4))
    tau_app = np.empty((n, 4))
    tau_lo = np.empty((n, 4))
    tau_hi = np.empty((n, 4))
    saturated = np.zeros((n, 4), dtype=bool)
    stance = np.zeros((n, 2), dtype=bool)
    energy = np.zeros(n)
    max_volt = 0.0
    max_temp = -math.inf
    fell_at: float | None = None
    done = 0
    limits = np.array([*spec.front.torque_limits, *spec.rear.torque_limits])
    with Progress(progress, round(secs * 10), f"simulate {name}", "0.1 s") as bar:
        for tick in range(n):
            t = robot.time
            cmd = _command(t, v, a)
            body = robot.body()
            rec_t[tick] = t
            rec_cmd[tick] = cmd
            rec_x[tick], rec_y[tick], rec_pitch[tick], rec_vx[tick] = (
                body.x,
                body.y,
                body.pitch,
                body.vx,
            )
            rec_q[tick] = robot.data.qpos
            done = tick + 1
            if body.y < FALL_HEIGHT or abs(body.pitch) > FALL_PITCH:
                fell_at = t
                done = tick
                break
            tau = ctl.command(robot, cmd)
            rates = np.concatenate([robot.joint_rates(leg) for leg in LEGS])
            applied = bank.apply(tau, rates, TICK)
            tau_cmd[tick] = tau
            tau_app[tick] = applied
            tau_lo[tick] = bank.lo
            tau_hi[tick] = bank.hi
            saturated[tick] = bank.saturated
            stance[tick] = [leg.stance for leg in ctl.legs]
            max_volt = max(max_volt, float(np.max(np.abs(bank.voltage))))
            max_temp = max(max_temp, float(np.max(bank.temperature)))
            energy[tick] = bank.energy
            robot.step(applied)
            if (tick + 1) % 100 == 0:
                bar.step(note=f"t = {robot.time:.1f} s, v = {body.vx:.2f} m/s")
    k = done
    half = k // 2
    mean_speed = (
        float((rec_x[k - 1] - rec_x[half]) / (rec_t[k - 1] - rec_t[half]))
        if k - 1 > half
        else math.nan
    )
    levels: list[dict[str, float | bool]] = []
    held = 0.0
    ratio = np.abs(tau_cmd[:k]) / limits
    for level, start, end in _levels(v, secs, a):
        i0 = round(start / TICK)
        i1 = round(end / TICK) - 1
        ok = fell_at is None or fell_at > end
        entry: dict[str, float | bool] = {"level": level, "mean_speed": math.nan}
        if i1 < k and i1 > i0:
            # The hold's own figures, so that a ramp's table reads each level apart from the
            # fall that ends the run (a falling robot's commands say nothing of a held speed).
            hold = slice(i0, i1 + 1)
            travelled = float(rec_x[i1] - rec_x[i0])
            in_stance = np.repeat(stance[hold], 2, axis=1)
            entry["mean_speed"] = travelled / float(rec_t[i1] - rec_t[i0])
            entry["max_torque_ratio"] = float(np.max(ratio[hold]))
            entry["stance_torque_ratio"] = float(np.max(ratio[hold], initial=0.0, where=in_stance))
            entry["saturated_share"] = float(np.mean(np.any(saturated[hold], axis=1)))
            entry["cost_of_transport"] = (
                float(energy[i1] - energy[i0]) / (spec.total_mass * GRAVITY * travelled)
                if travelled > 0
                else math.inf
            )
        mean = float(entry["mean_speed"])
        ok = ok and i1 < k and abs(mean - level) <= HELD_TOLERANCE * level
        entry["held"] = bool(ok)
        levels.append(entry)
        if ok:
            held = max(held, level)
    sat = saturated[:k]
    distance = float(rec_x[k - 1] - rec_x[0]) if k else 0.0
    cot = bank.energy / (spec.total_mass * GRAVITY * distance) if distance > 0 else math.inf
    st = ctl.stats
    return SimResult(
        controller=name,
        speed=v,
        seconds=secs,
        seed=sd,
        bus_voltage=u,
        body_mass=spec.body_mass,
        ramp=a,
        ground_step=step,
        fell=fell_at is not None,
        fell_at=fell_at,
        mean_speed=mean_speed,
        max_speed_held=held,
        max_torque_ratio={
            j: float(np.max(np.abs(tau_cmd[:k, c])) / limits[c]) if k else 0.0
            for c, j in enumerate(JOINTS)
        },
        stance_torque_ratio={
            j: float(np.max(np.abs(tau_cmd[:k, c]), initial=0.0, where=stance[:k, c // 2]))
            / float(limits[c])
            for c, j in enumerate(JOINTS)
        },
        saturated_share=float(np.mean(np.any(sat, axis=1))) if k else 0.0,
        saturated_share_joint={
            j: float(np.mean(sat[:, c])) if k else 0.0 for c, j in enumerate(JOINTS)
        },
        swing_saturated_share={
            j: float(np.mean(sat[:, c] & ~stance[:k, c // 2])) if k else 0.0
            for c, j in enumerate(JOINTS)
        },
        max_voltage=max_volt,
        max_winding_temp=max_temp,
        cost_of_transport=cot,
        tick_us=_stats([float(x) for x in st.core_ns], 1e-3),
        mpc_ms=_stats(st.mpc_s, 1e3),
        counters={
            "mpc_updates": len(st.mpc_s),
            "mpc_fallbacks": st.mpc_fallbacks,
            "mpc_failures": st.mpc_failures,
            "plans": st.plans,
            "planner_fallbacks": st.planner_fallbacks,
            "torque_map_fallbacks": st.torque_map_fallbacks,
        },
        levels=levels,
        t=rec_t[:k],
        command_speed=rec_cmd[:k],
        x=rec_x[:k],
        y=rec_y[:k],
        pitch=rec_pitch[:k],
        vx=rec_vx[:k],
        qpos=rec_q[:k],
        tau_cmd=tau_cmd[:k],
        tau_applied=tau_app[:k],
        tau_lo=tau_lo[:k],
        tau_hi=tau_hi[:k],
        stance=stance[:k],
        touchdowns=list(ctl.touchdowns),
    )
