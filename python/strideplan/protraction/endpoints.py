"""Lift-off and touchdown states of a swing (thesis 4.2.3).

Lift-off and touchdown are given as shoulder positions ``(x, h)`` relative to the foot
(docs/design.md, "Conventions": ``x > 0`` at lift-off, the shoulder ahead of the foot, which trails
behind it; ``x < 0`` at touchdown) or directly as ``(u, ud)``. The leg's rates at the ends follow
the stride speed ``v``: the foot at rest on the ground at both ends (lift-off without slip,
touchdown with ground-speed matching), i.e. ``ud`` from :func:`strideplan.stance.stance_state` with
``vx = v``. The default ``v = 0`` is the thesis's fixed shoulder: the leg at rest relative to the
shoulder at both ends.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ProtractionError, UnreachableStateError
from ..leg import Leg
from ..stance import reachable_x, stance_state

__all__ = ["default_endpoints", "resolve_endpoint", "swing_endpoint"]

FloatArray = NDArray[np.float64]


def swing_endpoint(leg: Leg, x: float, h: float, v: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """``(u, ud)`` of the leg with the shoulder at ``(x, h)`` above a foot at rest on the ground.

    The shoulder moves at ``(v, 0)``; ``v = 0`` gives the leg at rest relative to the shoulder.
    Raises :class:`~strideplan.errors.UnreachableStateError` outside the workspace.
    """
    st = stance_state(leg, [x], [h], vx=[v])
    if not st.valid[0]:
        raise UnreachableStateError(
            f"the {leg.name} leg cannot reach the shoulder position x = {x} m, h = {h} m"
        )
    return st.u[0].copy(), st.ud[0].copy()


def default_endpoints(leg: Leg, h: float = 0.45) -> tuple[float, float]:
    """Default lift-off and touchdown shoulder positions ``(x_liftoff, x_touchdown)`` at ``h``.

    ``+-0.3 m`` (foot 0.3 m behind / ahead of the shoulder), pulled in to 95 % of the reachable
    interval (:func:`~strideplan.stance.reachable_x`) for legs that cannot reach that far.
    """
    lo, hi = reachable_x(leg, h)
    return min(0.3, 0.95 * hi), max(-0.3, 0.95 * lo)


def resolve_endpoint(
    leg: Leg, value: Any, default_x: float, h: float, v: float, name: str
) -> tuple[FloatArray, FloatArray]:
    """``(u, ud)`` of a user's endpoint ``value``: ``(u, ud)`` (2, 2), ``(x, h)`` or None.

    ``None`` means the shoulder at ``(default_x, h)``; ``name`` labels the error messages.
    """
    if value is None:
        return swing_endpoint(leg, default_x, h, v)
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ProtractionError(f"{name} must be (u, ud) or a shoulder position (x, h)") from None
    if not np.all(np.isfinite(a)):
        raise ProtractionError(f"{name} must be finite, got {value!r}")
    if a.shape == (2, 2):
        return a[0].copy(), a[1].copy()
    if a.shape == (2,):
        return swing_endpoint(leg, float(a[0]), float(a[1]), v)
    raise ProtractionError(
        f"{name} must be (u, ud) with shape (2, 2) or a shoulder position (x, h), got {a.shape}"
    )
