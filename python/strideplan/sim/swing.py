"""Swing legs: a foot path from lift-off to the next touchdown point, tracked by joint PD.

The path is written relative to the shoulder, in the frame that moves with the shoulder and keeps
the world's axes (``x`` forward, ``y`` up); the foot's height is measured from the ground line the
controller estimates from its planted feet (it does not see the ground;
:data:`strideplan.sim.controller.GROUND_FILTER`). With ``s`` the swing's time fraction and
``b(s) = 10 s^3 - 15 s^4 + 6 s^5`` (minimum jerk, zero velocity and acceleration at both ends):

    x(s) = x_0 + (x_1 - x_0) b(s)                       foot ahead of the shoulder
    z(s) = z_0 + (z_1 - z_0) b(s) + c 16 s^2 (1 - s)^2  foot above the ground

``x_0, z_0``: the foot at lift-off; ``x_1``: the touchdown point ahead of the shoulder at the
scheduled touchdown (the controller's choice, updated while the leg swings); ``z_1 =``
:data:`TOUCHDOWN_DEPTH` below the ground, so the foot meets the ground at the scheduled instant
or a little after it; ``c =`` :data:`CLEARANCE` the ground clearance added at mid-swing.

Foot targets become joint targets by the Leg's inverse kinematics (strideplan's, the C++ closed
form, on the leg's knee branch: :func:`strideplan.stance.solve_ik`) in the trunk frame (the joints
are measured relative to the trunk, so the target is turned by ``-pitch``), then clamped inside
the Leg's joint limits (:data:`LIMIT_MARGIN` inside them); a target the IK cannot reach keeps the
last reachable one; the target rate is the foot's rate through the inverse of the present foot
Jacobian. The joint torque is PD on the joint error plus the gravity torque of the
leg's links at the present configuration (:func:`gravity_torques`), and goes through the same
motor clamp as every torque (the supply), so a swing cannot exceed it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..chain import GRAVITY
from ..leg import Leg
from ..stance import solve_ik

__all__ = [
    "CLEARANCE",
    "LIMIT_MARGIN",
    "MAX_TARGET_RATE",
    "SWING_GAINS",
    "TOUCHDOWN_DEPTH",
    "SwingGains",
    "SwingPath",
    "SwingTracker",
    "gravity_torques",
    "min_jerk",
]

FloatArray = NDArray[np.float64]

#: Ground clearance added at mid-swing [m].
CLEARANCE = 0.05
#: The swing's end point lies this far below the ground line [m] (the foot reaches the ground).
TOUCHDOWN_DEPTH = 0.01
#: Joint targets are kept this far inside the Leg's joint limits [rad].
LIMIT_MARGIN = math.radians(2.0)
#: Largest joint target rate [rad/s] (near a singular configuration ``J^-1`` grows without bound).
MAX_TARGET_RATE = 40.0


@dataclass(frozen=True)
class SwingGains:
    """Joint PD gains of a swing leg, (shoulder, knee): ``kp`` [N m/rad], ``kd`` [N m s/rad]."""

    kp: tuple[float, float]
    kd: tuple[float, float]


#: The swing gains of every controller variant, by leg: the front shoulder (23.2 N m, direct
#: drive) is held softer than the geared joints (134.56 N m).
SWING_GAINS = {
    "front": SwingGains(kp=(80.0, 200.0), kd=(2.5, 3.0)),
    "rear": SwingGains(kp=(200.0, 200.0), kd=(5.0, 3.0)),
}


def min_jerk(s: float) -> tuple[float, float]:
    """``b(s)`` and ``db/ds`` of the minimum-jerk blend, ``s`` clipped to [0, 1]."""
    s = min(1.0, max(0.0, s))
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s), 30.0 * s * s * (1.0 - s) ** 2


@dataclass
class SwingPath:
    """One swing: lift-off point, duration and the (updatable) touchdown point (module docstring).

    Attributes:
        start: (x_0, z_0) the foot at lift-off, ahead of the shoulder and above the ground [m].
        duration: the scheduled swing time [s].
        target_x: x_1, the touchdown point ahead of the shoulder [m].
    """

    start: tuple[float, float]
    duration: float
    target_x: float

    def foot(self, elapsed: float) -> tuple[FloatArray, FloatArray]:
        """Foot ``(x ahead of the shoulder, z above the ground)`` and its rate at ``elapsed``."""
        s = elapsed / self.duration if self.duration > 0.0 else 1.0
        b, db = min_jerk(s)
        sc = min(1.0, max(0.0, s))
        x0, z0 = self.start
        z1 = -TOUCHDOWN_DEPTH
        bump = CLEARANCE * 16.0 * sc * sc * (1.0 - sc) ** 2
        dbump = CLEARANCE * 32.0 * sc * (1.0 - sc) * (1.0 - 2.0 * sc) if 0.0 < s < 1.0 else 0.0
        pos = np.array([x0 + (self.target_x - x0) * b, z0 + (z1 - z0) * b + bump])
        rate = np.array([(self.target_x - x0) * db, (z1 - z0) * db + dbump])
        if 0.0 < s < 1.0:
            rate /= self.duration
        else:
            rate[:] = 0.0
        return pos, rate


def gravity_torques(leg: Leg, u: FloatArray, pitch: float) -> FloatArray:
    """Actuator torques (2,) [N m] that hold the leg's links against gravity at actuated
    coordinates ``u`` on a trunk pitched by ``pitch``: ``dV/du`` with ``V`` the links' potential
    energy (chain angles ``q = C u`` relative to the trunk, each link's absolute angle the sum of
    the chain angles before it plus the pitch)."""
    c = np.asarray(leg.coupling, dtype=np.float64)
    q = c @ u
    absolute = np.cumsum(q) + pitch
    dabs = np.cumsum(c, axis=0)  # d(absolute angle of link i) / du
    tau = np.zeros(2)
    cos_prev = np.zeros(2)  # d(y of the link's proximal joint)/du
    for i, lk in enumerate(leg.links):
        ca = math.cos(absolute[i])
        tau += lk.mass * GRAVITY * (cos_prev + lk.com * ca * dabs[i])
        cos_prev = cos_prev + lk.length * ca * dabs[i]
    return tau


class SwingTracker:
    """Joint targets and torques of one swinging leg (module docstring)."""

    def __init__(self, leg: Leg, gains: SwingGains) -> None:
        self.leg = leg
        self.kp = np.array(gains.kp)
        self.kd = np.array(gains.kd)
        lims = np.asarray(leg.joint_limits, dtype=np.float64)
        self.lo = lims[:, 0] + LIMIT_MARGIN
        self.hi = lims[:, 1] - LIMIT_MARGIN
        self.last_target: FloatArray | None = None

    def joint_targets(
        self,
        foot: FloatArray,
        rate: FloatArray,
        shoulder_height: float,
        pitch: float,
        jacobian: FloatArray,
        ik: Callable[[Leg, list[float], list[float]], tuple[FloatArray, NDArray[np.bool_]]] = (
            solve_ik
        ),
    ) -> tuple[FloatArray, FloatArray]:
        """Joint targets and their rates for the foot ``(x ahead, z above ground)`` and its rate,
        the shoulder ``shoulder_height`` above the ground line, the trunk at ``pitch`` and the
        leg's foot Jacobian ``d(foot - shoulder)/du`` (world) of the present configuration (the
        target rate is ``J^-1`` of the foot's rate relative to the shoulder, limited to
        :data:`MAX_TARGET_RATE`); ``ik``: the inverse kinematics (``solve_ik``'s signature; the
        controller passes a timed one)."""
        cp, sp = math.cos(pitch), math.sin(pitch)
        rel_x, rel_y = foot[0], foot[1] - shoulder_height
        # World-axes vector -> trunk frame (rotate by -pitch).
        tx = cp * rel_x + sp * rel_y
        ty = -sp * rel_x + cp * rel_y
        u, ok = ik(self.leg, [-tx], [-ty])
        if ok[0]:
            target = np.clip(u[0], self.lo, self.hi)
        elif self.last_target is not None:
            target = self.last_target
        else:
            target = np.clip(u[0], self.lo, self.hi)
        self.last_target = target
        try:
            target_rate = np.linalg.solve(jacobian, rate)
        except np.linalg.LinAlgError:
            target_rate = np.zeros(2)
        return target, np.clip(target_rate, -MAX_TARGET_RATE, MAX_TARGET_RATE)

    def torques(
        self,
        u: FloatArray,
        ud: FloatArray,
        target: FloatArray,
        target_rate: FloatArray,
        pitch: float,
    ) -> FloatArray:
        """PD + gravity torques (2,) [N m] towards ``target`` at the joint state ``u, ud``."""
        out: FloatArray = (
            self.kp * (target - u)
            + self.kd * (target_rate - ud)
            + gravity_torques(self.leg, u, pitch)
        )
        return out
