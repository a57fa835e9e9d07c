"""Lift-off and touchdown states of a swing (thesis 4.2.3).

Lift-off and touchdown are given as shoulder positions ``(x, h)`` relative to the foot
(docs/design.md, "Conventions": ``x > 0`` at lift-off, the shoulder ahead of the foot, which trails
behind it; ``x < 0`` at touchdown) or directly as ``(u, ud)``. The leg's rates at the ends follow
the stride speed ``v``: the foot at rest on the ground at both ends (lift-off without slip,
touchdown with ground-speed matching), i.e. ``ud`` from :func:`strideplan.stance.stance_state` with
``vx = v``. The default ``v = 0`` is the thesis's fixed shoulder: the leg at rest relative to the
shoulder at both ends.

By default the swing joins the stance of the gait the rest of the package plans
(:class:`strideplan.profiles.MpcGait`, the MPC, top-speed and supply-voltage studies): it lifts off
where that stance ends and touches down where the next begins, ``stance_length`` apart and centred
on the leg's reach at the shoulder height (:func:`default_endpoints`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ProtractionError, UnreachableStateError
from ..leg import Leg
from ..profiles import MpcGait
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


def default_endpoints(
    leg: Leg, h: float = 0.45, gait: MpcGait | None = None
) -> tuple[float, float]:
    """Lift-off and touchdown shoulder positions ``(x_liftoff, x_touchdown)`` at ``h``: the
    stance end points of ``gait`` (default :class:`~strideplan.profiles.MpcGait`, 0.30 m).

    The stance covers ``gait.stance_length`` of shoulder travel centred on the leg's reach at
    ``h`` (:func:`~strideplan.stance.reachable_x`), as the supply-voltage study places it
    (:func:`strideplan.voltage.gallop_demand`): touchdown at ``centre - L / 2`` (shoulder behind
    the foot), lift-off at ``centre + L / 2``, for the front leg at ``h = 0.45`` m
    ``-0.15`` and ``+0.15`` m. Raises :class:`~strideplan.errors.UnreachableStateError` when
    the stance is longer than the reach.
    """
    g = MpcGait() if gait is None else gait
    lo, hi = reachable_x(leg, h)
    half = 0.5 * float(g.stance_length)
    if not half < 0.5 * (hi - lo):
        raise UnreachableStateError(
            f"the gait's {2 * half:g} m stance is longer than the {leg.name} leg's reach at "
            f"h = {h:g} m ({hi - lo:.3f} m); give a shorter stance_length or the endpoints"
        )
    centre = 0.5 * (lo + hi)
    return centre + half, centre - half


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
