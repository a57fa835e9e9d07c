"""The bound of the half robot: one rule for the stride at every speed, and a time-based scheduler.

A bound with two flights per stride: front stance, flight, rear stance, flight. The front leg's
stance starts at phase 0, the rear leg's half a stride later (phase 0.5); a leg is in stance while
its phase is below the duty factor ``beta`` (< 0.5, so there is a flight between the stances).

The rule (:func:`stride_rule`), the same for every controller variant: at commanded speed ``v``

    f(v)    = 5.0 + 0.2 v          [Hz]   stride frequency, rising with speed
    beta(v) = clip(0.45 - 0.05 v, 0.25, 0.45)    duty factor of each leg
    t_s     = beta / f             [s]    stance time
    L       = v t_s                [m]    shoulder travel over a stance

At 1, 2, 3 m/s the stride takes 192, 185, 179 ms and the stance 77, 65, 54 ms over 0.08, 0.13,
0.16 m of shoulder travel. The stance is centred on the shoulder (touchdown at ``x = -L/2``,
lift-off at ``+L/2``), inside the shipped tables' positions (front ``[-0.30, 0.30]``, rear
``[-0.25, 0.25]`` m) at every speed up to 8 m/s (``L = 0.30`` m). Each stance supports
``m g / (2 beta)`` on average: 1.1 to 2 times the weight. The frequency is high for a 17.5 kg
body because each stance of a bound pitches the trunk (one leg at a time, 0.3 m from the centre
of mass) by an angle that grows with the square of the stride period: at 3 Hz the trunk pitched
by up to 30 deg at 3 m/s (the fall limit), at 5.6 Hz by 9 deg.

The scheduler is time based (no contact-triggered phase changes): the stride phase advances by
``f(v) dt`` every tick, so a change of commanded speed changes the frequency without a jump of the
phase. An early touchdown (contact during swing) keeps the swing's position command (the foot
presses on the ground through the swing PD); a late one (no contact at the scheduled touchdown)
gives no force until the foot meets the ground, since the stance force law pushes only through
the foot (:mod:`strideplan.sim.controller`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["LEGS", "BoundScheduler", "LegPhase", "Stride", "stride_rule"]

#: The legs of the half robot, in the order of every (2, ...) array: front, rear.
LEGS = ("front", "rear")
#: Phase offset of each leg's stance start in the stride [-].
PHASE_OFFSET = (0.0, 0.5)


@dataclass(frozen=True)
class Stride:
    """The stride at one commanded speed (module docstring).

    Attributes:
        speed: commanded forward speed [m/s].
        frequency: strides per second [Hz]; duty: each leg's duty factor [-].
    """

    speed: float
    frequency: float
    duty: float

    @property
    def period(self) -> float:
        """Stride period ``1 / f`` [s]."""
        return 1.0 / self.frequency

    @property
    def stance_time(self) -> float:
        """Stance time ``beta / f`` [s]."""
        return self.duty / self.frequency

    @property
    def swing_time(self) -> float:
        """Swing time of a leg ``(1 - beta) / f`` [s]."""
        return (1.0 - self.duty) / self.frequency

    @property
    def stance_length(self) -> float:
        """Shoulder travel over a stance ``v t_s`` [m]."""
        return self.speed * self.stance_time


def stride_rule(speed: float) -> Stride:
    """The stride at commanded speed ``speed`` [m/s] (module docstring)."""
    v = float(speed)
    return Stride(speed=v, frequency=5.0 + 0.2 * v, duty=min(0.45, max(0.25, 0.45 - 0.05 * v)))


@dataclass(frozen=True)
class LegPhase:
    """One leg's phase at one instant.

    Attributes:
        stance: the leg is scheduled in stance.
        fraction: how far through the present stance or swing [0, 1).
        elapsed: time since the present stance or swing began [s] (at the present stride).
        remaining: time until it ends [s].
    """

    stance: bool
    fraction: float
    elapsed: float
    remaining: float


class BoundScheduler:
    """Time-based bound scheduler: the stride phase ``phi`` in [0, 1) advances ``f(v) dt`` per
    call of :meth:`advance`; leg ``i`` is at phase ``phi + offset_i``."""

    def __init__(self, speed: float, phase: float = 0.0) -> None:
        self.stride = stride_rule(speed)
        self.phase = float(phase) % 1.0

    def advance(self, dt: float, speed: float) -> None:
        """Move on by ``dt`` [s] at commanded speed ``speed`` (the stride rule's frequency)."""
        self.stride = stride_rule(speed)
        self.phase = (self.phase + self.stride.frequency * dt) % 1.0

    def leg_phase(self, leg: int, ahead: float = 0.0) -> LegPhase:
        """Leg ``leg``'s phase (0 front, 1 rear) ``ahead`` seconds from now (present stride)."""
        st = self.stride
        p = (self.phase + PHASE_OFFSET[leg] + ahead * st.frequency) % 1.0
        if p < st.duty:
            elapsed = p / st.frequency
            return LegPhase(True, p / st.duty, elapsed, st.stance_time - elapsed)
        elapsed = (p - st.duty) / st.frequency
        return LegPhase(False, (p - st.duty) / (1.0 - st.duty), elapsed, st.swing_time - elapsed)

    def contact_schedule(self, n: int, dt: float) -> NDArray[np.bool_]:
        """(n, 2) scheduled stance of each leg at the middle of each of the next ``n`` steps of
        ``dt`` [s] (the MPC horizon)."""
        st = self.stride
        t = (np.arange(n) + 0.5) * dt
        out = np.empty((n, 2), dtype=bool)
        for i in range(2):
            p = np.mod(self.phase + PHASE_OFFSET[i] + t * st.frequency, 1.0)
            out[:, i] = p < st.duty
        return out

    def time_to_touchdown(self, leg: int) -> float:
        """Time [s] until leg ``leg``'s next touchdown (a full period while it is in stance)."""
        st = self.stride
        p = (self.phase + PHASE_OFFSET[leg]) % 1.0
        return (1.0 - p) / st.frequency if p > 0.0 else 0.0

    def stance_index(self, leg: int, ahead: float) -> int:
        """Which stance of leg ``leg`` the instant ``ahead`` seconds from now belongs to, counted
        from the present stride's (0: the one that begins at the present phase's stride start)."""
        st = self.stride
        return math.floor(self.phase + PHASE_OFFSET[leg] + ahead * st.frequency)
