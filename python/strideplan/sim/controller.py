"""The half robot's controller: a bound (:mod:`.gait`), a planar single-rigid-body MPC beside the
stride planner, swing legs (:mod:`.swing`) and three ways of turning the MPC's forces into
stance torques and touchdowns.

Every variant shares the gait, the MPC (horizon, cost, update rate), the swing gains and the
preload; they differ only in the three places named below.

* ``"box"``: the box rows, the Raibert touchdown, the massless-leg torques;
* ``"sdfe-raibert"``: strideplan's halfspaces, the Raibert touchdown, the SDFE's torque map;
* ``"sdfe"``: strideplan's halfspaces, the planner's touchdown, the SDFE's torque map.

* **Box rows** (today's practice, the MIT Cheetah's convex MPC): ``|F_x| <= mu F_y`` and
  ``PRELOAD <= F_y <= F_max`` with ``F_max`` the leg's rated load
  (:data:`strideplan.envelope.RATED_LOAD_FRONT`, ``RATED_LOAD_REAR``), as
  :mod:`strideplan.mpc`'s box variant.
* **Tables**: the shipped tables (``tables/front_leg.sptable``, ``rear_leg.sptable``); they are
  format version 1, without the joint rates a supply limit needs, so their grid is tabulated
  again in version 2 once per process (:func:`supply_table`, under a second; the first 32
  coefficients of each cell equal the shipped file's bit for bit).
* **Halfspaces**: :meth:`strideplan.Planner.constraints` (the C++ core) of the table cell nearest
  the shoulder position the MPC predicts for that step (the shoulder relative to the planted or
  planned foot, advancing at the commanded speed; the present shoulder height for the present
  stance, the nominal height for a coming one), with the supply limit of the bus voltage
  (:meth:`strideplan.Planner.set_supply`), the contact row tightened by the preload. The rows
  bound the body force: torques, contact, friction and load.
* **Raibert touchdown**: the foot lands ``v T_s / 2 + k (v - v_cmd)`` ahead of the shoulder
  (``v`` the measured speed, ``T_s`` the stance time, ``k =`` :data:`RAIBERT_GAIN`).
* **Planned touchdown** (``"sdfe"``): once per stride, at the first MPC update of the swing at
  which the coming stance lies inside the MPC horizon, the MPC's predicted body forces of that
  stance are resampled to the table's sampling (``dt = dx / v``, ``s = round(L / dx) + 1``
  samples, held per MPC step) and :meth:`strideplan.Planner.plan` picks the feasible touchdown of
  largest effort; when none is feasible the Raibert point is used (counted:
  ``planner_fallbacks``).
* **Massless-leg torques**: ``tau = -J^T F`` with ``J`` the foot Jacobian of the present
  configuration (docs/design.md, "The SDFE": ``Tinv = -J_u^T``; the torques that make the foot
  push the body with ``F``).
* **SDFE torque map**: the table's envelope at the present state (the core's
  ``EnvelopeTable.envelope`` of the two cells around the shoulder's position relative to the
  foot, in the trunk frame, at its present velocity; blended linearly between the cells):
  ``tau = Tinv (F - F_za)``, the leg's own dynamics included.

**What the planned touchdown does to a bound.** The planner picks the touchdown of least torque
for the MPC's forces, blind to the body's balance. With fore-aft forces as cheap as vertical ones
in the MPC's cost, the MPC held the pitch by braking with the front leg; the least-torque
touchdown for a braking force puts the front foot far ahead (0.13-0.17 m at 2 m/s against
Raibert's 0.06 m), which adds nose-up moment, which the MPC answered with more braking, which the
front shoulder's torque rows cannot give: the trunk pitched up stride after stride and fell
within 1-3 s. With ``F_x`` twenty times dearer (:data:`MPC_WEIGHTS`) the MPC balances the pitch
with the two legs' vertical impulses, and the planned touchdowns stay near Raibert's: at 2 m/s
the front foot 0.055-0.080 m ahead of the shoulder (Raibert 0.067 m), the rear 0.107-0.128 m
(0.067 m). From 3 m/s the planner finds no feasible touchdown for about half the strides' force
profiles (the Raibert point is used, ``planner_fallbacks``).

**Where the tables end.** A bound rides the rear leg close to full extension (0.50 m), where
the shipped rear table's reachable cells (the singularity tolerance) shrink: ``x`` in [-0.15,
0.15] m at a shoulder height of 0.46 m, [-0.005, 0.005] m from 0.48 m. There the torque map falls
back to the massless leg (``torque_map_fallbacks``) and the halfspaces are those of the nearest
reachable cell. With the trunk's height held tightly (:data:`MPC_WEIGHTS`) this is 170 of 7000
stance ticks in 10 s at 2 m/s (1460 with the height weight at 50). The trunk still runs 5-12 deg
nose-down (the feet land ahead of both shoulders, so the legs' levers about the centre of mass
differ); an integral of the pitch error in the reference removed that at constant speed but
made the ramps fall a level or two earlier, so it is not used.

The MPC runs every :data:`MPC_EVERY` control ticks (100 Hz) over :data:`HORIZON` steps of
:data:`MPC_DT`; between updates each leg gets the force of the step the present time falls in.
Its reference: the commanded speed (plus the speed error's integral), the nominal shoulder height
above the ground, zero pitch. The controller does not see the ground: it estimates the ground's
height from the feet in contact (:data:`GROUND_FILTER`), for the height reference and the swing
paths; without it a 2 cm step down left the shoulders 2 cm higher and the rear leg, near full
extension, outside its table, and both ``"sdfe"`` variants fell.
When the QP is infeasible (the halfspaces at a state the robot has been pushed into), the same QP
is solved with the box rows (counted: ``mpc_fallbacks``); when that fails too, the last forces
are kept.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..envelope import RATED_LOAD_FRONT, RATED_LOAD_REAR
from ..leg import Leg
from ..planner import Planner
from ..stance import solve_ik
from ..supply import Supply
from ..tabulate import Table, load_table, shipped_table, tabulate
from .gait import LEGS, BoundScheduler
from .robot import Robot, RobotSpec
from .srb_mpc import MpcWeights, SrbMpc
from .swing import SWING_GAINS, SwingPath, SwingTracker

__all__ = [
    "CONTROLLERS",
    "GROUND_FILTER",
    "HORIZON",
    "MPC_DT",
    "MPC_EVERY",
    "MPC_WEIGHTS",
    "PRELOAD",
    "RAIBERT_GAIN",
    "SPEED_INTEGRAL_GAIN",
    "SPEED_INTEGRAL_MAX",
    "ControllerName",
    "ControllerStats",
    "StrideController",
    "supply_table",
]

FloatArray = NDArray[np.float64]
#: A controller variant's name (module docstring).
ControllerName = Literal["box", "sdfe", "sdfe-raibert"]
#: The variants, in the order of the reports.
CONTROLLERS: tuple[ControllerName, ...] = ("box", "sdfe-raibert", "sdfe")

#: Control ticks per MPC update (1 kHz control, 100 Hz MPC).
MPC_EVERY = 10
#: MPC steps: 15 of :data:`MPC_DT` = 0.3 s, about a stride at 1 m/s, more above.
HORIZON = 15
#: Length of an MPC step [s].
MPC_DT = 0.02
#: The MPC's cost (:class:`strideplan.sim.srb_mpc.MpcWeights`): height and speed tracked, pitch
#: weighted lightly, since every stance of a bound pitches the trunk (one leg at a time, 0.3 m
#: from the centre of mass) and holding it level asks the front leg for braking forces its
#: shoulder (23.2 N m) cannot give; the forward position is not tracked (speed is); fore-aft
#: forces cost twenty times vertical ones (module docstring, "What the planned touchdown does").
#: Tuned at 1-4.5 m/s and on the ramp: pitch weight 50 (the MPC's default) asked the front shoulder for 5-8 times
#: its limit; speed weight 1 let the mean speed run 15-25 % over the command; height weight 50
#: (vertical speed 0.1) let the trunk ride up to 4 cm high, the rear leg out of its table.
MPC_WEIGHTS = MpcWeights(q=(0.0, 200.0, 0.5, 20.0, 1.0, 0.05), r=(2e-4, 1.06e-5))
#: Integral gain [1/s] and bound [m/s] of the speed error added to the MPC's speed reference (the
#: MPC alone settles 3-5 % below the command: each touchdown costs momentum it does not model).
SPEED_INTEGRAL_GAIN = 2.0
SPEED_INTEGRAL_MAX = 0.5
#: Least vertical foot force of a stance step [N] (both row sets).
PRELOAD = 10.0
#: Raibert gain ``k`` [s] of the speed error term.
RAIBERT_GAIN = 0.03
#: Share of the way the ground estimate moves towards a planted foot's height at each MPC update
#: (the controller does not see the ground; it takes it from the feet in contact).
GROUND_FILTER = 0.2
#: Control tick [s].
TICK = 1e-3
# Box rows on the force (F_x, F_y): F_x - mu F_y <= 0, -F_x - mu F_y <= 0, F_y in [preload, F_max].
_RATED = (RATED_LOAD_FRONT, RATED_LOAD_REAR)
_CONTACT_ROW = 4
# OSQP's statuses whose forces are used.
_USABLE = ("solved", "solved inaccurate")


@functools.cache
def supply_table(name: str) -> Table:
    """The shipped table of leg ``name`` with the joint rates a supply limit needs: its grid
    (heights, speeds, positions) tabulated again in format version 2, whose first 32
    coefficients per cell are the shipped file's (format version 1) bit for bit."""
    shipped = load_table(shipped_table(name))
    return tabulate(
        shipped.leg,
        shipped.heights,
        [shipped.v_min, shipped.v_max],
        shipped.x,
        format_version=2,
    )


@dataclass
class ControllerStats:
    """Counters and timings of one run.

    Attributes:
        core_ns: per tick, the time spent in the controller's C++ calls [ns]: halfspaces
            (``Planner.constraints``), plans (``Planner.plan``), envelopes
            (``EnvelopeTable.envelope``) and inverse kinematics (``solve_ik``), each timed
            around its Python call.
        mpc_s: per MPC update, the QP solve time [s].
        mpc_fallbacks: MPC updates solved with the box rows because the halfspaces were
            infeasible; mpc_failures: updates that kept the last forces.
        planner_fallbacks: planned touchdowns that fell back to the Raibert point;
        plans: touchdowns planned by :meth:`strideplan.Planner.plan`.
        torque_map_fallbacks: stance ticks whose state lay outside the table's reachable cells
            at its height (massless-leg torques used instead).
    """

    core_ns: list[int] = field(default_factory=list)
    mpc_s: list[float] = field(default_factory=list)
    mpc_fallbacks: int = 0
    mpc_failures: int = 0
    planner_fallbacks: int = 0
    plans: int = 0
    torque_map_fallbacks: int = 0


class _LegState:
    """What the controller keeps of one leg between ticks."""

    def __init__(self, index: int) -> None:
        self.index = index
        self.stance = False
        self.foot_world = np.zeros(2)  # planted foot (present stance)
        self.swing: SwingPath | None = None
        self.planned = False  # the coming stance's touchdown came from Planner.plan
        self.plan_tried = False  # Planner.plan was called for the coming stance
        self.plan_k: int | None = None


class StrideController:
    """One controller variant driving a :class:`~strideplan.sim.robot.Robot` (module docstring).

    Args:
        variant: ``"box"``, ``"sdfe"`` or ``"sdfe-raibert"``.
        spec: the robot.
        bus_voltage: the drives' bus voltage [V] (``math.inf``: no supply limit in the planners).
        speed: the commanded speed at the start [m/s] (the gait's phase starts at front
            touchdown).
    """

    def __init__(
        self, variant: ControllerName, spec: RobotSpec, bus_voltage: float, speed: float
    ) -> None:
        self.variant = variant
        self.spec = spec
        self.scheduler = BoundScheduler(speed)
        self.mpc = SrbMpc(
            mass=spec.total_mass,
            inertia=spec.pitch_inertia,
            dt=MPC_DT,
            horizon=HORIZON,
            weights=MPC_WEIGHTS,
        )
        self.planners = tuple(Planner(supply_table(name), max_samples=64) for name in LEGS)
        if math.isfinite(bus_voltage):
            for name, planner in zip(LEGS, self.planners, strict=True):
                planner.set_supply(Supply.thesis(name, bus_voltage))
        self.legs = (_LegState(0), _LegState(1))
        self.trackers = tuple(SwingTracker(spec.leg(name), SWING_GAINS[name]) for name in LEGS)
        self.stats = ControllerStats()
        self.forces = np.zeros((HORIZON, 2, 2))
        self.forces_time = -1.0  # no solution yet
        self.ticks = 0
        self.speed_integral = 0.0
        self.ground = 0.0  # the ground's height under the robot, from the planted feet
        self.mu = spec.friction
        self.shoulder_x = tuple(spec.shoulder_x(name) for name in LEGS)
        self._valid = tuple(_valid_ranges(p) for p in self.planners)
        self._core_ns = 0
        self.touchdowns: list[tuple[float, str, float, float]] = []

    # ------------------------------------------------------------------ helpers
    def _timed(self, fn: Any, *args: Any, **kwargs: Any) -> Any:
        """Call a C++-backed function, adding its duration to this tick's core time."""
        t0 = time.perf_counter_ns()
        out = fn(*args, **kwargs)
        self._core_ns += time.perf_counter_ns() - t0
        return out

    def _ik(self, leg: Leg, x: list[float], h: list[float]) -> Any:
        """strideplan's inverse kinematics (the C++ closed form), timed."""
        return self._timed(solve_ik, leg, x, h)

    def _table_index(self, leg: int, x: float, height: float) -> int:
        """The table cell nearest shoulder position ``x`` (relative to the foot), inside the
        cells the leg reaches at ``height``."""
        planner = self.planners[leg]
        i = round((x - float(planner.x[0])) / float(planner.table.dx))
        lo, hi = self._valid[leg](height)
        return min(hi, max(lo, i))

    def _height(self, leg: int, h: float) -> float:
        hs = self.planners[leg].heights
        return min(float(hs[-1]), max(float(hs[0]), h))

    def _velocity(self, leg: int, v: float) -> float:
        p = self.planners[leg]
        return min(p.v_max, max(p.v_min, 0.05, v))

    # ------------------------------------------------------------------ the tick
    def command(self, robot: Robot, command_speed: float) -> FloatArray:
        """The commanded torques (4,) ``[front_s, front_k, rear_s, rear_k]`` of this tick."""
        self._core_ns = 0
        t = robot.time
        body = robot.body()
        if self.ticks > 0:
            self.scheduler.advance(TICK, command_speed)
        phases = [self.scheduler.leg_phase(i) for i in range(2)]
        for i, name in enumerate(LEGS):
            st = self.legs[i]
            if phases[i].stance and not st.stance:
                st.stance = True
                st.foot_world = robot.foot(name).copy()
                st.swing = None
                sh = robot.shoulder(name)
                self.touchdowns.append((t, name, float(st.foot_world[0]), float(sh[0])))
            elif not phases[i].stance and (st.stance or st.swing is None):
                st.stance = False
                rel = robot.foot(name) - robot.shoulder(name)
                st.swing = SwingPath(
                    (float(rel[0]), float(robot.foot(name)[1]) - self.ground),
                    self.scheduler.stride.swing_time,
                    self._raibert(body.vx, command_speed),
                )
                st.planned = False
                st.plan_tried = False
                st.plan_k = None
        if self.ticks > 0:
            err = command_speed - body.vx
            self.speed_integral = min(
                SPEED_INTEGRAL_MAX,
                max(-SPEED_INTEGRAL_MAX, self.speed_integral + SPEED_INTEGRAL_GAIN * err * TICK),
            )
        if self.ticks % MPC_EVERY == 0:
            self._update_mpc(robot, body, command_speed)
        k = min(HORIZON - 1, int((t - self.forces_time) / MPC_DT))
        tau = np.zeros(4)
        for i, name in enumerate(LEGS):
            st = self.legs[i]
            u = robot.joints(name)
            ud = robot.joint_rates(name)
            if st.stance:
                tau[2 * i : 2 * i + 2] = self._stance_torques(robot, i, self.forces[k, i])
                continue
            assert st.swing is not None
            if not st.planned:
                st.swing.target_x = self._raibert(body.vx, command_speed)
            foot, rate = st.swing.foot(phases[i].elapsed)
            shoulder = robot.shoulder(name)
            target, target_rate = self.trackers[i].joint_targets(
                foot,
                rate,
                float(shoulder[1]) - self.ground,
                body.pitch,
                robot.foot_jacobian(name),
                self._ik,
            )
            tau[2 * i : 2 * i + 2] = self.trackers[i].torques(
                u, ud, target, target_rate, body.pitch
            )
        self.stats.core_ns.append(self._core_ns)
        self.ticks += 1
        return tau

    def _raibert(self, vx: float, command_speed: float) -> float:
        """The Raibert touchdown point ahead of the shoulder [m] (module docstring)."""
        st = self.scheduler.stride
        return float(vx * st.stance_time / 2.0 + RAIBERT_GAIN * (vx - command_speed))

    # ------------------------------------------------------------------ stance torques
    def _stance_torques(self, robot: Robot, i: int, force: FloatArray) -> FloatArray:
        name = LEGS[i]
        if self.variant == "box":
            jac = robot.foot_jacobian(name)
            out: FloatArray = -jac.T @ force
            return out
        pitch = robot.body().pitch
        cp, sp = math.cos(pitch), math.sin(pitch)
        rot = np.array([[cp, sp], [-sp, cp]])  # world axes -> trunk frame
        rel = rot @ (robot.shoulder(name) - robot.foot(name))
        vel = rot @ (robot.shoulder_velocity(name) - robot.foot_velocity(name))
        h = self._height(i, float(rel[1]))
        planner = self.planners[i]
        pos = (float(rel[0]) - float(planner.x[0])) / float(planner.table.dx)
        lo, hi = self._valid[i](h)
        jac = robot.foot_jacobian(name)
        massless: FloatArray = -jac.T @ force
        if not lo <= pos <= hi:  # the state lies outside the table's reachable cells
            self.stats.torque_map_fallbacks += 1
            return massless
        i0 = min(hi - 1, math.floor(pos))
        w = pos - i0
        f_trunk = rot @ force
        tau = np.zeros(2)
        for cell, weight in ((i0, 1.0 - w), (i0 + 1, w)):
            status, env = self._timed(
                planner.table.envelope, h, cell, float(vel[0]), float(vel[1]), 0.0, 0.0
            )
            if int(status) != 0 or not env.valid:
                self.stats.torque_map_fallbacks += 1
                return massless
            tinv = np.asarray(env.Tinv)
            tau += weight * (tinv @ (f_trunk - np.asarray(env.F_za).ravel()))
        return tau

    # ------------------------------------------------------------------ the MPC
    def _update_mpc(self, robot: Robot, body: Any, command_speed: float) -> None:
        t = robot.time
        n = HORIZON
        contact = self.scheduler.contact_schedule(n, MPC_DT)
        times = (np.arange(n) + 0.5) * MPC_DT
        state = np.array([body.x, body.y, body.pitch, body.vx, body.vy, body.wz])
        ref = np.zeros((n + 1, 6))
        ref[:, 0] = body.x + command_speed * np.arange(n + 1) * MPC_DT
        for i, name in enumerate(LEGS):
            if self.legs[i].stance and robot.in_contact(name):
                self.ground += GROUND_FILTER * (float(robot.foot(name)[1]) - self.ground)
        ref[:, 1] = self.ground + self.spec.nominal_height
        ref[:, 3] = command_speed + self.speed_integral
        com_x = body.x + command_speed * times
        lever = np.zeros((n, 2, 2))
        current = np.zeros((n, 2), dtype=bool)
        h_nom = self.spec.nominal_height
        for i, name in enumerate(LEGS):
            st = self.legs[i]
            if st.stance:  # the planted foot where it is (a late touchdown lands after the tick)
                st.foot_world = robot.foot(name)
            stance_now = self.scheduler.stance_index(i, 0.0)
            next_td = self.scheduler.time_to_touchdown(i)
            target = (
                st.swing.target_x if st.swing is not None else self._raibert(body.vx, command_speed)
            )
            shoulder_td = body.x + self.shoulder_x[i] + command_speed * next_td
            for j in range(n):
                if not contact[j, i]:
                    continue
                current[j, i] = st.stance and self.scheduler.stance_index(i, times[j]) == stance_now
                # The planted foot, or the coming stance's: the shoulder at touchdown plus the
                # chosen point.
                fx = float(st.foot_world[0]) if current[j, i] else shoulder_td + target
                lever[j, i] = (fx - com_x[j], -h_nom)
        if self.variant == "sdfe" and self.forces_time >= 0.0:
            self._plan_touchdowns(robot, command_speed)
        if self.variant == "box":
            rows_a, rows_b = self._box_rows()
        else:
            rows_a, rows_b = self._halfspace_rows(robot, contact, current, lever)
        res = self.mpc.solve(state, ref, contact, lever, rows_a, rows_b)
        self.stats.mpc_s.append(res.solve_ms * 1e-3)
        if res.status not in _USABLE and self.variant != "box":
            self.stats.mpc_fallbacks += 1
            rows_a, rows_b = self._box_rows()
            res = self.mpc.solve(state, ref, contact, lever, rows_a, rows_b)
            self.stats.mpc_s.append(res.solve_ms * 1e-3)
        if res.status not in _USABLE:
            self.stats.mpc_failures += 1
            return
        self.forces = np.asarray(res.forces, dtype=np.float64)
        self.forces_time = t

    def _box_rows(self) -> tuple[FloatArray, FloatArray]:
        """The box rows ``A F <= b`` of every step and leg (module docstring), padded to the
        MPC's eight rows with unused ones (``b = +inf``)."""
        mu = self.mu
        a = np.zeros((HORIZON, 2, 8, 2))
        b = np.full((HORIZON, 2, 8), np.inf)
        a[:, :, 0] = (1.0, -mu)
        a[:, :, 1] = (-1.0, -mu)
        a[:, :, 2] = (0.0, -1.0)
        a[:, :, 3] = (0.0, 1.0)
        b[:, :, 0] = b[:, :, 1] = 0.0
        b[:, :, 2] = -PRELOAD
        for i in range(2):
            b[:, i, 3] = _RATED[i]
        return a, b

    def _halfspace_rows(
        self,
        robot: Robot,
        contact: NDArray[np.bool_],
        current: NDArray[np.bool_],
        lever: FloatArray,
    ) -> tuple[FloatArray, FloatArray]:
        """strideplan's halfspaces of every stance step (module docstring)."""
        a = np.zeros((HORIZON, 2, 8, 2))
        b = np.full((HORIZON, 2, 8), np.inf)
        for i, name in enumerate(LEGS):
            st = self.legs[i]
            planner = self.planners[i]
            v = self._velocity(i, self.scheduler.stride.speed)
            h_now = self._height(i, float(robot.shoulder(name)[1] - st.foot_world[1]))
            h_nom = self._height(i, self.spec.nominal_height)
            for j in np.flatnonzero(contact[:, i]):
                h = h_now if current[j, i] else h_nom
                # The shoulder relative to the foot at the step (the lever is foot - COM).
                x_rel = self.shoulder_x[i] - float(lever[j, i, 0])
                cell = self._table_index(i, x_rel, h)
                rows_a, rows_b = self._timed(planner.constraints, cell, 1, height=h, velocity=v)
                a[j, i] = rows_a[0]
                b[j, i] = rows_b[0]
                b[j, i, _CONTACT_ROW] -= PRELOAD
        return a, b

    def _plan_touchdowns(self, robot: Robot, command_speed: float) -> None:
        """``"sdfe"``: plan each swinging leg's coming touchdown once per stride (module
        docstring), from the last MPC solution's forces of that stance."""
        stride = self.scheduler.stride
        for i in range(2):
            st = self.legs[i]
            if st.stance or st.plan_tried or st.swing is None:
                continue
            next_td = self.scheduler.time_to_touchdown(i)
            if next_td + stride.stance_time > HORIZON * MPC_DT - MPC_DT:
                continue
            planner = self.planners[i]
            v = self._velocity(i, command_speed)
            h = self._height(i, self.spec.nominal_height)
            dt_table = float(planner.table.dx) / v
            s = max(2, round(stride.stance_length / float(planner.table.dx)) + 1)
            s = min(s, len(planner.x))
            # The last solution's forces, held per MPC step, sampled at touchdown + j dt.
            age = robot.time - self.forces_time
            sample_t = age + next_td + np.arange(s) * dt_table
            steps = np.clip((sample_t / MPC_DT).astype(int), 0, HORIZON - 1)
            profile = np.ascontiguousarray(self.forces[steps, i, :])
            plan = self._timed(planner.plan, profile, height=h, velocity=v, capability=False)
            st.plan_tried = True
            if plan.feasible and plan.touchdown_x is not None:
                st.planned = True
                st.swing.target_x = -float(plan.touchdown_x)
                st.plan_k = plan.touchdown
                self.stats.plans += 1
            else:
                self.stats.planner_fallbacks += 1


def _valid_ranges(planner: Planner) -> Any:
    """A function ``height -> (lo, hi)``: the cells the leg reaches at ``height``, the longest
    run of cells valid in both table rows around it (a blended cell is valid where both rows'
    are, tables/README.md)."""
    valid = np.asarray(planner.table.valid)
    heights = planner.heights

    def longest_run(row: NDArray[np.bool_]) -> tuple[int, int]:
        best = (0, -1)
        start = None
        for j, ok in enumerate([*row.tolist(), False]):
            if ok and start is None:
                start = j
            elif not ok and start is not None:
                if j - 1 - start > best[1] - best[0]:
                    best = (start, j - 1)
                start = None
        return best

    def ranges(height: float) -> tuple[int, int]:
        r1 = int(np.searchsorted(heights, height))
        r0 = max(0, min(len(heights) - 1, r1 - 1 if r1 > 0 else 0))
        r1 = min(len(heights) - 1, r1)
        if math.isclose(float(heights[r0]), height) or r0 == r1:
            return longest_run(valid[r0])
        return longest_run(valid[r0] & valid[r1])

    return ranges
