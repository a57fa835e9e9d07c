"""The robot's four drives: what each motor can give at its joint's present speed, and its winding's
temperature (thesis 4.1; docs/supply.md).

Every control tick :meth:`MotorBank.apply` takes the controller's commanded torques and the joint
rates and returns the torques the motors apply, in the order of :data:`strideplan.sim.robot.ACTUATORS`
(front shoulder, front knee, rear shoulder, rear knee):

* the interval: with a supply, each drive's torque interval at its joint rate, the C++ core's
  ``detail::drive_interval`` (:func:`strideplan.supply.torque_interval`, the planner's own): the
  drive's current limit ``|i| <= i_max`` and the bus voltage ``|R i + k_e N qd| <= V_bus``
  (back-EMF) with ``tau = N k_t i - b qd``, within the Leg's torque limit; without a supply (an
  unlimited bus) the torque limits alone.
* the clamp: a command outside the interval is *saturated* and the nearer end is applied. An empty
  interval (``lo > hi``: a joint so fast that the bus cannot hold even the current limit against
  the back-EMF) applies the current limit's braking end.
* the drive's current ``i = (tau + b qd) / (N k_t)`` and terminal voltage ``V = R i + k_e N qd``
  of the applied torque (the supply's drives; the thesis's HT05001 drives without a supply); the
  electrical power drawn is ``sum max(V i, 0)`` (no regeneration into the bus), for a cost of
  transport.
* each winding's temperature: the C++ ``ThermalEstimator`` (:class:`strideplan.thermal.ThermalEstimator`'s
  core; eq. 4.2 stepped exactly, the current held over the tick) of the HT05001's thermal model
  (:meth:`strideplan.thermal.MotorThermal.ht05001` at the direct shoulder,
  :meth:`~strideplan.thermal.MotorThermal.ht05001_knee` at the geared joints), from ``ambient``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _core
from ..errors import SimInputError, raise_for_status
from ..supply import Supply
from ..thermal import MotorThermal
from .robot import CONTROL_PERIOD, LEGS, RobotSpec

__all__ = ["MotorBank"]

FloatArray = NDArray[np.float64]


class MotorBank:
    """The four drives of a :class:`~strideplan.sim.robot.RobotSpec` (module docstring).

    Args:
        spec: the robot (its legs' torque limits).
        supply: ``(front, rear)`` supplies (:meth:`strideplan.supply.Supply.thesis`), or None
            for an unlimited bus (the torque limits alone).
        ambient: the windings' starting and ambient temperature [deg C].
        dt: the control tick the estimators step by default [s].

    After each :meth:`apply` the tick's figures are attributes (new arrays every tick, (4,) in
    actuator order): ``lo``, ``hi`` (the interval [N m]), ``saturated`` (bool), ``voltage`` [V],
    ``current`` [A], ``temperature`` (the windings [deg C]), ``power`` (the electrical power
    drawn [W], a float); ``energy`` is the electrical energy drawn since construction [J].

    Raises:
        SimInputError: a spec that is not a RobotSpec, a supply that is not two
            :class:`~strideplan.supply.Supply`, an ambient
            temperature outside -50..100 deg C, a tick that is not finite and positive.
        SupplyCurrentError: a drive's current limit implies more than its leg's torque limit.
    """

    def __init__(
        self,
        spec: RobotSpec,
        supply: Sequence[Supply] | None = None,
        ambient: float = 25.0,
        *,
        dt: float = CONTROL_PERIOD,
    ) -> None:
        try:
            t_amb = float(ambient)
            tick = float(dt)
        except (TypeError, ValueError):
            raise SimInputError(
                f"ambient and dt must be real numbers, got {ambient!r}, {dt!r}"
            ) from None
        if not (math.isfinite(t_amb) and -50.0 <= t_amb <= 100.0):
            raise SimInputError(f"ambient must be a temperature in -50..100 deg C, got {ambient!r}")
        if not (math.isfinite(tick) and 0.0 < tick <= 1.0):
            raise SimInputError(f"dt must be a tick in (0, 1] s, got {dt!r}")
        if not isinstance(spec, RobotSpec):
            raise SimInputError(f"spec must be a RobotSpec, got {type(spec).__name__}")
        limits = [spec.leg(name).torque_limits for name in LEGS]
        self.limits: FloatArray = np.array([*limits[0], *limits[1]], dtype=np.float64)
        self.supply: tuple[Supply, Supply] | None = None
        self._core: list[tuple[_core.Supply, _core.TorqueLimits]] = []
        if supply is not None:
            sup = tuple(supply)
            if len(sup) != 2 or not all(isinstance(s, Supply) for s in sup):
                raise SimInputError(
                    "supply must be (front, rear) strideplan.supply.Supply objects or None, "
                    f"got {supply!r}"
                )
            self.supply = (sup[0], sup[1])
            for s, lim in zip(self.supply, limits, strict=True):
                s.bounds(lim)  # SupplyCurrentError for a drive stronger than its torque limit
                self._core.append((s.to_core(), _core.TorqueLimits(*lim)))
        drives = [
            d
            for s in (self.supply or (Supply.thesis("front"), Supply.thesis("rear")))
            for d in s.drives
        ]
        self._nkt = [d.gear_ratio * d.kt for d in drives]
        self._b = [d.friction for d in drives]
        self._r = [d.resistance for d in drives]
        self._ken = [d.gear_ratio * (d.ke or d.kt) for d in drives]
        self._thermal = [
            (MotorThermal.ht05001 if d.gear_ratio == 1.0 else MotorThermal.ht05001_knee)(
                T_ambient=t_amb
            )
            for d in drives
        ]
        self.ambient = t_amb
        self.dt = tick
        # The C++ estimators themselves (ThermalEstimator's core), checked here once: the
        # per-tick update then costs a call each, its status tested without building a message.
        self._est = [
            _core.ThermalEstimator(m.C, m.H, m.R, m.T_ambient, tick) for m in self._thermal
        ]
        if not all(e.valid for e in self._est):  # pragma: no cover - the HT05001's constants
            raise SimInputError("invalid thermal parameters")
        self._neg_limits = (-self.limits).tolist()
        self._pos_limits = self.limits.tolist()
        self.lo: FloatArray = -self.limits
        self.hi: FloatArray = self.limits.copy()
        self.saturated: NDArray[np.bool_] = np.zeros(4, dtype=bool)
        self.voltage: FloatArray = np.zeros(4)
        self.current: FloatArray = np.zeros(4)
        self.temperature: FloatArray = np.full(4, t_amb)
        self.power = 0.0
        self.energy = 0.0

    @classmethod
    def thesis(cls, spec: RobotSpec, bus_voltage: float = 48.0, ambient: float = 25.0) -> MotorBank:
        """The thesis's HT05001 drives at ``bus_voltage`` [V] (``math.inf``: unlimited, the
        torque limits alone).

        Raises:
            SupplyInputError: a bus voltage that is not positive.
        """
        v = float(bus_voltage)
        if v == math.inf:
            return cls(spec, None, ambient)
        return cls(spec, (Supply.thesis("front", v), Supply.thesis("rear", v)), ambient)

    @property
    def thermal(self) -> tuple[MotorThermal, ...]:
        """The four windings' thermal models (actuator order)."""
        return tuple(self._thermal)

    def interval(self, rates: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """The torque interval ``(lo, hi)`` (4,) [N m] at joint rates ``rates`` (4,) [rad/s]."""
        q = np.asarray(rates, dtype=np.float64)
        if q.shape != (4,):
            raise SimInputError(f"rates must be four numbers, got {rates!r}")
        lo, hi = self._interval(q)
        return np.array(lo), np.array(hi)

    def _interval(self, q: FloatArray) -> tuple[list[float], list[float]]:
        if not self._core:
            return self._neg_limits, self._pos_limits
        rows = q.reshape(2, 2)
        (sf, lf), (sr, lr) = self._core
        s1, lo_f, hi_f = _core.torque_interval(sf, lf, lf, rows[:1])
        s2, lo_r, hi_r = _core.torque_interval(sr, lr, lr, rows[1:])
        ok = _core.Status.Ok
        if s1 != ok or s2 != ok:  # pragma: no cover - the supplies were checked at the start
            raise SimInputError(f"torque interval: {_core.to_string(s1 if s1 != ok else s2)}")
        return lo_f[0].tolist() + lo_r[0].tolist(), hi_f[0].tolist() + hi_r[0].tolist()

    def apply(self, commanded: ArrayLike, rates: ArrayLike, dt: float | None = None) -> FloatArray:
        """The torques (4,) [N m] the motors give for ``commanded`` (4,) at joint rates
        ``rates`` (4,) [rad/s], held for ``dt`` [s] (default the bank's tick); records the tick
        (class docstring).

        Raises:
            SimInputError: commands or rates that are not four finite numbers, a bad ``dt``.
        """
        c = np.asarray(commanded, dtype=np.float64)
        q = np.asarray(rates, dtype=np.float64)
        cl, ql = c.tolist(), q.tolist()
        if (
            c.shape != (4,)
            or q.shape != (4,)
            or not all(math.isfinite(v) for v in cl)
            or not all(math.isfinite(v) for v in ql)
        ):
            raise SimInputError(
                f"commanded torques and rates must be four finite numbers each, got {commanded!r}"
                f" and {rates!r}"
            )
        step = self.dt if dt is None else float(dt)
        if not (math.isfinite(step) and step > 0.0):
            raise SimInputError(f"dt must be finite and positive, got {dt!r}")
        lo, hi = self._interval(q)
        # Four drives: plain floats (numpy's per-call cost exceeds the arithmetic here).
        fixed = step == self.dt
        ok = _core.Status.Ok
        applied, current, voltage, temps, sat = [], [], [], [], []
        power = 0.0
        for k in range(4):
            a, l, h, qd = cl[k], lo[k], hi[k], ql[k]
            sat.append(a < l or a > h)
            # An empty interval applies the current limit's braking end.
            a = (l if qd > 0.0 else h) if l > h else min(max(a, l), h)
            i = (a + self._b[k] * qd) / self._nkt[k]
            v = self._r[k] * i + self._ken[k] * qd
            power += max(v * i, 0.0)
            est = self._est[k]
            status = est.update(i) if fixed else est.update(i, step)
            if status != ok:
                raise_for_status(status, _core.to_string(status), current=i, dt=step)
            applied.append(a)
            current.append(i)
            voltage.append(v)
            temps.append(est.temperature)
        self.lo, self.hi = np.array(lo), np.array(hi)
        self.saturated = np.array(sat)
        self.current, self.voltage = np.array(current), np.array(voltage)
        self.temperature = np.array(temps)
        self.power = power
        self.energy += power * step
        return np.array(applied)
