"""Online winding temperature estimate on the C++ core (thesis 4.1, eq. 4.2 stepped exactly)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import _core
from ..errors import raise_for_status
from .checks import current_array, finite_scalar

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = ["ThermalEstimator"]


class ThermalEstimator:
    """Online winding temperature, the C++ ``strideplan::ThermalEstimator`` (eq. 4.2 stepped exactly).

    Identical numbers to :meth:`MotorThermal.simulate`. Errors raise
    :exc:`~strideplan.errors.ThermalInputError`.
    """

    def __init__(self, C: float, H: float, R: float, T_ambient: float, dt: float) -> None:
        finite_scalar(C, "C", minimum=0.0, strict=True)
        finite_scalar(H, "H", minimum=0.0, strict=True)
        finite_scalar(R, "R", minimum=0.0)
        finite_scalar(T_ambient, "T_ambient")
        finite_scalar(dt, "dt", minimum=0.0, strict=True)
        self._core = _core.ThermalEstimator(
            float(C), float(H), float(R), float(T_ambient), float(dt)
        )
        if not self._core.valid:
            raise_for_status(_core.Status.ErrorThermalInput, "invalid thermal parameters")

    def update(self, current: float, dt: float | None = None) -> float:
        """Advance one step with ``current`` [A] held for the fixed period (or ``dt`` [s])."""
        s = self._core.update(current) if dt is None else self._core.update(current, dt)
        raise_for_status(s, _core.to_string(s), current=current, dt=dt)
        return self.temperature

    def run(self, currents: ArrayLike) -> NDArray[np.float64]:
        """Fixed-period updates over a current sequence; temperatures after each step [deg C]."""
        i = current_array(currents)
        return np.array([self.update(c) for c in i.tolist()])

    def reset(self, temperature: float) -> None:
        """Set the estimate [deg C] (e.g. from a resistance measurement, eq. 4.1)."""
        s = self._core.reset(temperature)
        raise_for_status(s, _core.to_string(s), temperature=temperature)

    @property
    def temperature(self) -> float:
        """Current estimate [deg C]."""
        return float(self._core.temperature)

    @property
    def dt(self) -> float:
        """Fixed control period [s]."""
        return float(self._core.dt)
