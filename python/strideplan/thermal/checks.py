"""Input checks of the thermal model (thesis 4.1): finite reals, raising ``ThermalInputError``."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..errors import ThermalInputError

__all__ = ["MAX_CURRENT", "current_array", "current_scalar", "finite_array", "finite_scalar"]

#: Largest winding current magnitude the thermal model accepts [A] (the C++ ``kMaxCurrent``):
#: beyond it ``I^2 R`` would overflow to inf and the temperatures to inf or NaN.
MAX_CURRENT = float(_core.MAX_CURRENT)


def finite_scalar(
    x: Any, name: str, *, minimum: float | None = None, strict: bool = False
) -> float:
    """A finite float, optionally ``>= minimum`` (``> minimum`` when ``strict``)."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        msg = f"{name} must be a real number, got {x!r}"
        raise ThermalInputError(msg) from None
    if not math.isfinite(v):
        msg = f"{name} must be finite, got {v!r}"
        raise ThermalInputError(msg)
    if minimum is not None and (v <= minimum if strict else v < minimum):
        rel = ">" if strict else ">="
        msg = f"{name} must be {rel} {minimum}, got {v!r}"
        raise ThermalInputError(msg)
    return v


def finite_array(x: Any, name: str, *, ndim: int = 1, minimum: float | None = None) -> NDArray[Any]:
    """A finite float64 array of the given ndim (``ThermalInputError`` otherwise)."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        msg = f"{name} must be an array of real numbers"
        raise ThermalInputError(msg) from None
    if a.ndim != ndim:
        msg = f"{name} must be {ndim}-D, got shape {a.shape}"
        raise ThermalInputError(msg)
    if not np.all(np.isfinite(a)):
        msg = f"{name} must be finite (holds NaN or inf)"
        raise ThermalInputError(msg)
    if minimum is not None and a.size and a.min() < minimum:
        msg = f"{name} must be >= {minimum}, smallest is {a.min()!r}"
        raise ThermalInputError(msg)
    return a


def current_scalar(x: Any, name: str = "current") -> float:
    """A winding current [A]: finite, ``|x| <= MAX_CURRENT`` (``ThermalInputError`` otherwise)."""
    v = finite_scalar(x, name)
    if abs(v) > MAX_CURRENT:
        msg = f"{name} must be within +-{MAX_CURRENT:g} A, got {v!r}"
        raise ThermalInputError(msg)
    return v


def current_array(x: Any, name: str = "currents") -> NDArray[Any]:
    """Winding currents [A]: a finite 1-D array within ``+-MAX_CURRENT``."""
    a = finite_array(x, name)
    if a.size and float(np.max(np.abs(a))) > MAX_CURRENT:
        msg = f"{name} must be within +-{MAX_CURRENT:g} A, largest is {float(np.max(np.abs(a)))!r}"
        raise ThermalInputError(msg)
    return a
