"""Supply (bus voltage) and back-EMF limits on the actuator torques (thesis 4.1, 4.2.2).

The thesis sets the planner's limits to the thermally limited torques and notes (4.2.2) that "the
battery voltage must be high enough to overcome the back electromotive force that would be present
at this speed". Each actuator here is a motor behind a gear of ratio ``N``, modelled as the
equivalent DC motor seen between two terminals (docs/supply.md):

    V = R i + k_e w_m,   w_m = N qd,   tau = N k_t i - b qd

with ``R`` the terminal-to-terminal resistance (the thesis's 0.791 ohm for the HT05001), ``k_e =
k_t`` in SI units, ``b`` an optional viscous drive friction at the joint. A drive applies ``|V| <=
V_bus`` and ``|i| <= i_max``, so at joint rate ``qd`` the joint torque lies in

    max(-ic - b qd, -av - kv qd) <= tau <= min(ic - b qd, av - kv qd)
    ic = N k_t i_max,   av = N k_t V_bus / R,   kv = b + N^2 k_t k_e / R

intersected with the planner's torque limits (peak or thermal budget). Motoring (``tau qd > 0``)
is limited by the back-EMF, braking is not. On the stride primitive the joint rates are ``qd = g v``
with ``g`` per unit forward speed stored in a version-2 table, so the interval at any speed takes a
few operations per position (the C++ planner's ``Planner::set_supply``; this module's
:func:`torque_interval` asks the same C++ ``detail::drive_interval``, so both decide alike).

Hot windings (docs/supply.md, "Hot windings"): copper's resistance grows with temperature,
``R(T) = R_ref (1 + alpha (T - T_ref))`` (thesis eq. 4.1 solved for ``R``; ``alpha = 0.00393 /K``,
annealed copper, IEC 60028), the thesis's 0.791 ohm holding at its 23.6 C ambient. At 155 C it is
1.20 ohm, and the supply limit tightens with it: :meth:`Supply.at_winding_temperature` (the C++
``supply_at_winding_temperature``, which a controller calls each stride with its
``ThermalEstimator`` temperatures before ``Planner::set_supply``). The torque constant is kept:
the motor data give no drift for it.

Closed forms (tests/python/test_supply.py): at ``qd = 0`` the interval is ``|tau| <= min(tau_max,
ic, av)``, so the supply changes nothing when ``V_bus >= R tau_max / (N k_t)``; with ``V_bus ->
inf`` only the current and torque limits remain; at a motor speed ``w_m = V_bus / k_e`` (and ``b =
0``) the motoring torque is zero.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .errors import SupplyInputError, TableNoJointRatesError, raise_for_status
from .thermal import MotorThermal

if TYPE_CHECKING:
    from .leg import Leg
    from .tabulate import Table

__all__ = [
    "COPPER_ALPHA",
    "REFERENCE_TEMPERATURE",
    "WINDING_TEMPERATURE_MAX",
    "WINDING_TEMPERATURE_MIN",
    "Drive",
    "Supply",
    "joint_rates",
    "required_bus_voltage",
    "torque_interval",
]

FloatArray = NDArray[np.float64]

#: Copper's temperature coefficient of resistance [1/K]: standard annealed copper at 20 C
#: (IEC 60028), the value of thesis eq. 4.1 and of :attr:`MotorThermal.alpha`.
COPPER_ALPHA: float = float(_core.COPPER_ALPHA)
#: Temperature at which the HT05001's 0.791 ohm holds [deg C]: the ambient of the thesis's thermal
#: test (4.1), :attr:`MotorThermal.T_ambient`.
REFERENCE_TEMPERATURE: float = float(_core.HT05001_REFERENCE_TEMPERATURE)
#: Winding temperatures :meth:`Supply.at_winding_temperature` accepts [deg C]: -50 C to the
#: HT05001's insulation class F limit, 155 C.
WINDING_TEMPERATURE_MIN: float = float(_core.WINDING_TEMPERATURE_MIN)
WINDING_TEMPERATURE_MAX: float = float(_core.WINDING_TEMPERATURE_MAX)


def _positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SupplyInputError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise SupplyInputError(f"{name} must be finite and {bound}, got {v}")
    return v


@dataclass(frozen=True)
class Drive:
    """One actuator's motor, gear and drive.

    Attributes:
        kt: torque constant [N m/A].
        resistance: winding resistance between the two terminals the current flows through
            [ohm] (terminal to terminal, as the thesis's 0.791 ohm).
        gear_ratio: motor turns per joint turn [-].
        i_max: the drive's current limit [A].
        ke: back-EMF constant [V s/rad]; None: ``kt`` (equal in SI units).
        friction: viscous drive friction at the joint [N m s/rad], ``>= 0``.
    """

    kt: float
    resistance: float
    gear_ratio: float
    i_max: float
    ke: float | None = None
    friction: float = 0.0

    def __post_init__(self) -> None:
        for f in ("kt", "resistance", "gear_ratio", "i_max"):
            object.__setattr__(self, f, _positive(f, getattr(self, f)))
        object.__setattr__(self, "ke", _positive("ke", self.kt if self.ke is None else self.ke))
        object.__setattr__(self, "friction", _positive("friction", self.friction, allow_zero=True))

    @classmethod
    def from_motor(cls, motor: MotorThermal, *, friction: float = 0.0) -> Drive:
        """The drive of a :class:`~strideplan.thermal.MotorThermal` (its ``kt``, ``R``,
        ``gear_ratio``; current limit its demagnetisation current ``peak_current``)."""
        return cls(motor.kt, motor.R, motor.gear_ratio, motor.peak_current, friction=friction)

    def to_core(self) -> _core.MotorDrive:
        """The C++ ``MotorDrive``."""
        assert self.ke is not None
        return _core.MotorDrive(
            self.kt, self.ke, self.resistance, self.gear_ratio, self.i_max, self.friction
        )

    def voltage(self, torque: ArrayLike, rate: ArrayLike) -> FloatArray:
        """Terminal voltage ``R i + k_e N qd`` [V] that makes joint torque ``torque`` [N m] at
        joint rate ``rate`` [rad/s], ``i = (tau + b qd) / (N k_t)``."""
        assert self.ke is not None
        qd = np.asarray(rate, dtype=np.float64)
        i = self.current(torque, qd)
        return np.asarray(self.resistance * i + self.ke * self.gear_ratio * qd)

    def current(self, torque: ArrayLike, rate: ArrayLike) -> FloatArray:
        """Motor current ``(tau + b qd) / (N k_t)`` [A] of joint torque and rate."""
        tau = np.asarray(torque, dtype=np.float64)
        qd = np.asarray(rate, dtype=np.float64)
        return np.asarray((tau + self.friction * qd) / (self.gear_ratio * self.kt))


@dataclass(frozen=True)
class Supply:
    """The bus voltage and both actuators' drives of one leg."""

    bus_voltage: float
    shoulder: Drive
    knee: Drive

    def __post_init__(self) -> None:
        object.__setattr__(self, "bus_voltage", _positive("bus_voltage", self.bus_voltage))
        for f in ("shoulder", "knee"):
            if not isinstance(getattr(self, f), Drive):
                raise SupplyInputError(f"{f} must be a Drive, got {type(getattr(self, f))}")

    @classmethod
    def thesis(
        cls,
        leg: Leg | str = "front",
        bus_voltage: float = 48.0,
        *,
        winding_temperature: float | None = None,
    ) -> Supply:
        """The HT05001 drives of the thesis's legs (Tables 3.3, 3.4; the constants of
        :meth:`MotorThermal.ht05001`): front shoulder direct drive, front knee and both rear
        joints through 5.8:1; current limit 69.5 A (demagnetisation).

        Args:
            leg: ``"front"``, ``"rear"`` or a leg of that name.
            bus_voltage: V_bus [V].
            winding_temperature: both windings' temperature [deg C]
                (:meth:`at_winding_temperature`); None: the 0.791 ohm as measured, at
                :data:`REFERENCE_TEMPERATURE` (23.6 C).

        Raises:
            SupplyInputError: another leg, or a temperature outside -50..155 C.
        """
        name = leg if isinstance(leg, str) else leg.name
        direct = Drive.from_motor(MotorThermal.ht05001())
        geared = Drive.from_motor(MotorThermal.ht05001_knee())
        if name == "front":
            sup = cls(bus_voltage, direct, geared)
        elif name == "rear":
            sup = cls(bus_voltage, geared, geared)
        else:
            raise SupplyInputError(f"Supply.thesis knows the 'front' and 'rear' legs, got {name!r}")
        return (
            sup if winding_temperature is None else sup.at_winding_temperature(winding_temperature)
        )

    def at_winding_temperature(
        self,
        shoulder: float,
        knee: float | None = None,
        *,
        reference_temperature: float = REFERENCE_TEMPERATURE,
        alpha: float = COPPER_ALPHA,
    ) -> Supply:
        """The same drives with each winding at its temperature [deg C] (``knee`` None: the
        shoulder's): ``R(T) = R (1 + alpha (T - T_ref))``, this supply's resistances holding at
        ``reference_temperature`` (thesis eq. 4.1; the C++ ``supply_at_winding_temperature``,
        the same bits as :meth:`MotorThermal.resistance_at`). Torque and back-EMF constants,
        gear, current limit and bus voltage are kept. At ``T = reference_temperature`` the
        supply is this one, bit for bit.

        Raises:
            SupplyInputError: a temperature that is not a number in -50..155 C (155 C: the
                HT05001's insulation class F limit), a coefficient that is not finite and
                ``>= 0``, or a resistance it would take to zero or below.
        """
        temps = []
        for name, value in (("shoulder", shoulder), ("knee", shoulder if knee is None else knee)):
            try:
                t = float(value)
            except (TypeError, ValueError):
                raise SupplyInputError(
                    f"the {name} winding temperature must be a number [deg C], got {value!r}"
                ) from None
            if not WINDING_TEMPERATURE_MIN <= t <= WINDING_TEMPERATURE_MAX:
                raise SupplyInputError(
                    f"the {name} winding temperature must lie in {WINDING_TEMPERATURE_MIN:g}.."
                    f"{WINDING_TEMPERATURE_MAX:g} C (155 C: the insulation class F limit), "
                    f"got {t:g}"
                )
            temps.append(t)
        status, hot = _core.supply_at_winding_temperature(
            self.to_core(), temps[0], temps[1], float(reference_temperature), float(alpha)
        )
        if status != _core.Status.Ok:
            raise SupplyInputError(
                f"no supply at {temps[0]:g} / {temps[1]:g} C from a reference at "
                f"{reference_temperature!r} C with alpha {alpha!r} /K: give a finite reference "
                "temperature and a coefficient >= 0 that keeps the resistances > 0"
            )
        return replace(
            self,
            shoulder=replace(self.shoulder, resistance=hot.shoulder.resistance),
            knee=replace(self.knee, resistance=hot.knee.resistance),
        )

    def with_voltage(self, bus_voltage: float) -> Supply:
        """The same drives at another bus voltage [V]."""
        return replace(self, bus_voltage=bus_voltage)

    @property
    def drives(self) -> tuple[Drive, Drive]:
        """``(shoulder, knee)``."""
        return (self.shoulder, self.knee)

    def to_core(self) -> _core.Supply:
        """The C++ ``Supply``."""
        return _core.Supply(self.bus_voltage, self.shoulder.to_core(), self.knee.to_core())

    def bounds(self, limits: Sequence[float]) -> FloatArray:
        """Interval constants ``(ic, av, kv, b)`` per actuator (2, 4), computed by the C++ core
        (``strideplan::supply_bounds``) against the torque limits ``(ts_max, tk_max)`` [N m] the
        table was made with.

        Raises:
            SupplyCurrentError: a current limit implies more than its torque limit (beyond the
                ``SUPPLY_CURRENT_TOLERANCE`` of the thesis's rounding), ``N k_t i_max > tau_max``.
        """
        ts, tk = (float(x) for x in limits)
        status, sh, kn = _core.supply_bounds(self.to_core(), _core.TorqueLimits(ts, tk))
        raise_for_status(
            status,
            _core.to_string(status),
            bus_voltage=self.bus_voltage,
            shoulder_torque_from_current=self.shoulder.gear_ratio
            * self.shoulder.kt
            * self.shoulder.i_max,
            knee_torque_from_current=self.knee.gear_ratio * self.knee.kt * self.knee.i_max,
            limits=(ts, tk),
        )
        return np.array([sh, kn], dtype=np.float64)

    def voltages(self, torques: ArrayLike, rates: ArrayLike) -> FloatArray:
        """Terminal voltages (..., 2) [V] of actuator torques and joint rates (..., 2)."""
        tau = np.asarray(torques, dtype=np.float64)
        qd = np.asarray(rates, dtype=np.float64)
        return np.stack(
            [d.voltage(tau[..., a], qd[..., a]) for a, d in enumerate(self.drives)], axis=-1
        )

    def currents(self, torques: ArrayLike, rates: ArrayLike) -> FloatArray:
        """Motor currents (..., 2) [A] of actuator torques and joint rates (..., 2)."""
        tau = np.asarray(torques, dtype=np.float64)
        qd = np.asarray(rates, dtype=np.float64)
        return np.stack(
            [d.current(tau[..., a], qd[..., a]) for a, d in enumerate(self.drives)], axis=-1
        )


def torque_interval(
    supply: Supply, rates: ArrayLike, limits: Sequence[float], *, table_limits: Sequence[float]
) -> tuple[FloatArray, FloatArray]:
    """Torque interval ``(lo, hi)`` (..., 2) [N m] at joint rates ``rates`` (..., 2) [rad/s]
    within the torque limits in use ``limits`` (peak or thermal), the supply checked against the
    table's limits ``table_limits``: the C++ ``detail::drive_interval`` of each actuator, the
    planner's own. Empty where ``lo > hi``.

    Raises:
        SupplyCurrentError, SupplyInputError: as :meth:`Supply.bounds`.
    """
    qd = np.asarray(rates, dtype=np.float64)
    shape = np.broadcast_shapes(qd.shape, (2,))
    ts, tk = (float(x) for x in table_limits)
    status, lo, hi = _core.torque_interval(
        supply.to_core(),
        _core.TorqueLimits(ts, tk),
        _core.TorqueLimits(float(limits[0]), float(limits[1])),
        np.broadcast_to(qd, shape).reshape(-1, 2),
    )
    if status != _core.Status.Ok:
        supply.bounds((ts, tk))  # raises the status's error, with the supply's figures
    return np.asarray(lo).reshape(shape), np.asarray(hi).reshape(shape)


def joint_rates(table: Table, height: float, velocity: float) -> FloatArray:
    """Actuated joint rates (P, 2) [rad/s] along the table's x grid on the stride primitive at
    ``height`` and forward speed ``velocity``: the version-2 rates per unit speed (blended between
    rows as every coefficient) times ``velocity``; zeros at invalid cells
    (:meth:`strideplan.Table.joint_rates`, the C++ core's).

    Raises:
        TableNoJointRatesError: a version-1 table.
        HeightOutOfRangeError: ``height`` outside the table's rows.
    """
    if table.format_version < 2:
        raise TableNoJointRatesError(
            "this table has no joint rates (format version 1); tabulate it with "
            "format_version=2 (strideplan tabulate --format-version 2) for a supply limit"
        )
    return table.joint_rates(height, velocity)


def required_bus_voltage(
    supply: Supply,
    torques: ArrayLike,
    rates: ArrayLike,
) -> float:
    """The lowest bus voltage [V] at which a stride's torques (s, 2) at its joint rates (s, 2)
    stay within the drives: ``max |R i + k_e N qd|`` over samples and actuators, or ``inf`` when a
    current ``|i| = |tau + b qd| / (N k_t)`` exceeds its drive's ``i_max`` (no voltage helps).
    ``supply.bus_voltage`` is not used."""
    tau = np.asarray(torques, dtype=np.float64)
    qd = np.asarray(rates, dtype=np.float64)
    if tau.shape != qd.shape or tau.ndim != 2 or tau.shape[1] != 2:
        raise SupplyInputError(
            f"torques and rates must both have shape (s, 2), got {tau.shape} and {qd.shape}"
        )
    i = supply.currents(tau, qd)
    i_max = np.array([d.i_max for d in supply.drives])
    if np.any(np.abs(i) > i_max):
        return math.inf
    return float(np.max(np.abs(supply.voltages(tau, qd)), initial=0.0))
