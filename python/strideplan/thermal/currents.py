"""Winding current profiles of a stride (thesis 4.1, Figure 4-1): piecewise-constant currents and
the gallop's half-sine pulse."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import ThermalInputError
from ..summary import summary_repr
from .checks import current_array, finite_scalar

__all__ = ["CurrentProfile", "gallop_current", "half_sine_rms"]


@dataclass(frozen=True, repr=False)
class CurrentProfile:
    """Piecewise-constant winding current: ``currents[i]`` [A] held for ``dt`` [s].

    Repeated back to back it is a periodic profile of period ``duration``.
    """

    currents: NDArray[np.float64]
    dt: float

    def __repr__(self) -> str:
        return summary_repr(self, duration=self.duration, rms=self.rms())

    def __post_init__(self) -> None:
        object.__setattr__(self, "currents", current_array(self.currents))
        object.__setattr__(self, "dt", finite_scalar(self.dt, "dt", minimum=0.0, strict=True))
        if self.currents.size == 0:
            msg = "a current profile needs at least one sample"
            raise ThermalInputError(msg)

    @property
    def duration(self) -> float:
        """Period of the profile [s]."""
        return self.dt * self.currents.size

    @property
    def times(self) -> NDArray[np.float64]:
        """Start time of each step [s]."""
        return self.dt * np.arange(self.currents.size, dtype=np.float64)

    def mean_square(self) -> float:
        """Time mean of ``I^2`` over the period [A^2]."""
        return float(np.mean(self.currents**2))

    def rms(self) -> float:
        """RMS current over the period [A] (thesis 4.1: 20.1 A for the gallop)."""
        return math.sqrt(self.mean_square())

    def mean_dissipation(self, R: float) -> float:
        """Mean Joule heating ``<I^2> R`` [W] over the period (thesis 4.1: 318 W)."""
        return self.mean_square() * finite_scalar(R, "R", minimum=0.0)

    def scaled(self, factor: float) -> CurrentProfile:
        """The same shape with every current multiplied by ``factor``."""
        return CurrentProfile(self.currents * finite_scalar(factor, "factor"), self.dt)


def gallop_current(
    peak: float = 69.5, contact: float = 0.065, stride: float = 0.390, dt: float = 1e-4
) -> CurrentProfile:
    """One stride of the thesis's fast-gallop motor current (Figure 4-1).

    A half sine of amplitude ``peak`` [A] (69.5 A, the HT05001 demagnetisation current) during
    ``contact`` [s] (65 ms, Hildebrand's 60-70 ms footfall), zero for the rest of the ``stride``
    [s] (390 ms). Sampled at step midpoints; ``dt`` is rounded so the stride is a whole number of
    steps. RMS -> ``peak sqrt(contact / (2 stride))`` as ``dt -> 0``.
    """
    peak = finite_scalar(peak, "peak", minimum=0.0)
    stride = finite_scalar(stride, "stride", minimum=0.0, strict=True)
    contact = finite_scalar(contact, "contact", minimum=0.0, strict=True)
    dt = finite_scalar(dt, "dt", minimum=0.0, strict=True)
    if contact > stride:
        msg = f"contact ({contact} s) must not exceed the stride ({stride} s)"
        raise ThermalInputError(msg)
    n = max(1, round(stride / dt))
    h = stride / n
    mid = (np.arange(n) + 0.5) * h
    current = np.where(
        mid < contact, peak * np.sin(np.pi * np.minimum(mid, contact) / contact), 0.0
    )
    return CurrentProfile(current, h)


def half_sine_rms(peak: float, contact: float, stride: float) -> float:
    """Closed-form RMS [A] of a half sine of amplitude ``peak`` over ``contact`` of each ``stride``."""
    peak = finite_scalar(peak, "peak", minimum=0.0)
    contact = finite_scalar(contact, "contact", minimum=0.0)
    stride = finite_scalar(stride, "stride", minimum=0.0, strict=True)
    return peak * math.sqrt(contact / (2.0 * stride))
