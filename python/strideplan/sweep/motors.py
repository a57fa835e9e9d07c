"""The motor catalogue of design sweeps: each motor's winding thermal model (thesis 4.1).

The built-in catalogue holds the thesis's motor, the custom-wound Allied Motion HT05001 (Table
3.3; C and H fitted in 4.1), and two rewinds of it. A rewind with ``n`` times the turns in the same
copper volume has ``n`` times the torque constant, ``n^2`` times the terminal resistance and
``1/n`` of the demagnetisation current; its heat capacity, dissipation and peak torque are those of
the HT05001. So at a given joint torque it heats exactly as the HT05001 does (``I^2 R`` is the
same), while its back-EMF, and so the supply voltage it needs, scales with ``n``. Sweeps add their
own motors (``[motors.NAME]`` in a sweep config, or ``DesignSpace(motors=...)``).
"""

from __future__ import annotations

from dataclasses import asdict, replace
from typing import Any

from ..errors import SweepConfigError, ThermalInputError
from ..thermal import MotorThermal

__all__ = ["MOTORS", "motor_from_dict", "motor_to_dict", "rewind"]


def rewind(motor: MotorThermal, turns: float, name: str) -> MotorThermal:
    """``motor`` rewound with ``turns`` times the turns in the same copper volume: ``kt * n``,
    ``R * n^2``, peak current ``/ n``; thermal capacity and dissipation unchanged."""
    return replace(
        motor,
        kt=motor.kt * turns,
        R=motor.R * turns**2,
        peak_current=motor.peak_current / turns,
        name=name,
    )


_HT05001 = MotorThermal.ht05001()

#: The built-in catalogue, by name (each at gear ratio 1: the sweep applies the joint's ratio).
MOTORS: dict[str, MotorThermal] = {
    "HT05001": _HT05001,
    "HT05001-w0.8": rewind(_HT05001, 0.8, "HT05001-w0.8"),
    "HT05001-w1.25": rewind(_HT05001, 1.25, "HT05001-w1.25"),
}

_FIELDS = ("C", "H", "R", "kt", "alpha", "T_ambient", "T_limit", "peak_current")
_REQUIRED = ("C", "H", "R", "kt", "peak_current")


def motor_to_dict(motor: MotorThermal) -> dict[str, Any]:
    """The fields of a catalogue motor, JSON-able."""
    return {k: v for k, v in asdict(motor).items() if k in _FIELDS}


def motor_from_dict(name: str, d: dict[str, Any]) -> MotorThermal:
    """A motor from a config table ``[motors.NAME]``: the fields of
    :class:`~strideplan.thermal.MotorThermal`; ``C``, ``H``, ``R``, ``kt`` and ``peak_current``
    are required, ``alpha``, ``T_ambient`` and ``T_limit`` default to the HT05001's."""
    where = f"motors.{name}"
    unknown = sorted(set(d) - set(_FIELDS))
    if unknown:
        raise SweepConfigError(
            f"{where}: unknown key {unknown[0]!r}; the keys are {', '.join(_FIELDS)}"
        )
    for key in _REQUIRED:
        if key not in d:
            raise SweepConfigError(f"{where}: missing {key!r}")
    try:
        return MotorThermal(name=name, **{k: d[k] for k in _FIELDS if k in d})
    except ThermalInputError as exc:
        raise SweepConfigError(f"{where}: {exc}") from exc
