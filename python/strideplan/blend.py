"""Heights between a table's rows: the blend's error and the exact row (tables/README.md,
"Heights between rows").

Between two height rows a table answers with the linear blend ``(1 - w) c_r + w c_{r+1}`` of the
rows' coefficients, which is not the SDFE of the state (thesis 5.2.2): the points ``F_za`` and
``F_zf`` and the map ``Tinv`` are nonlinear in the height. :func:`blend_error` measures how far
the blend is from the direct dynamics (:func:`strideplan.envelope.sdfe_points`) over dense heights
between the rows, every grid position and dense speeds, in the units that matter: the forces
[N], and the torque [N m] by which the direct dynamics exceed the limits for a force the blended
envelope admits. What ``Planner(..., between_rows="exact")`` plans on between rows instead is
:meth:`strideplan.tabulate.Table.exact_row`, the row the direct dynamics give at that height
(docs/tables.md).
"""

from __future__ import annotations

import itertools
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .envelope import sdfe_points
from .errors import InvalidArgumentError
from .tabulate import Table

__all__ = ["REPORT_POSITIONS", "REPORT_SPEEDS", "BlendError", "blend_error", "blend_report"]

FloatArray = NDArray[np.float64]

# Relative tolerance of the vertex test in _admitted_excess: a candidate vertex of the blended
# envelope counts when it meets every blended row to this fraction of the row's scale.
_VERTEX_TOL = 1e-9


#: Speed ranges [m/s] of :func:`blend_report`: each shipped table's whole range (None), and the
#: speeds up to 5 m/s.
REPORT_SPEEDS: tuple[tuple[float, float] | None, ...] = (None, (0.0, 5.0))
#: Position ranges [m] of :func:`blend_report`: the whole grid (None), and the positions away
#: from the reach limits, ``|x| <= 0.2`` m.
REPORT_POSITIONS: tuple[tuple[float, float] | None, ...] = (None, (-0.2, 0.2))


class BlendError(NamedTuple):
    """The worst error of a table's blend between height rows against the direct dynamics, over
    the states :func:`blend_error` samples (valid in the blend and in the direct dynamics).

    Attributes:
        f_zf: worst ``|F_zf|`` error over both components [N].
        f_za: worst ``|F_za|`` error over both components [N].
        torque_excess: (shoulder, knee) worst excess [N m] of the direct dynamics' torque over the
            limit, ``|tau_j| - limit_j``, for a force the blended envelope admits (its torque box,
            contact and friction); 0 when no admitted force exceeds a limit.
        relative_excess: ``torque_excess`` over the limits [-].
        worst_state: ``(height, x, v)`` [m, m, m/s] of the largest relative excess.
        false_valid: states the blend calls valid that the direct dynamics cannot reach.
        states: states compared (height, position, speed).
    """

    f_zf: float
    f_za: float
    torque_excess: tuple[float, float]
    relative_excess: tuple[float, float]
    worst_state: tuple[float, float, float]
    false_valid: int
    states: int


def _admitted_excess(
    zf: FloatArray,
    za: FloatArray,
    tinv: FloatArray,
    tinv_true: FloatArray,
    za_true: FloatArray,
    limits: FloatArray,
    mu: float,
) -> FloatArray:
    """Per state (n,) and actuator, the largest ``|Tinv_true (F - F_za,true)| - limit`` over the
    forces ``F`` the blended envelope ``(zf, za, tinv)`` admits; -inf where it admits none.

    The excess is convex in ``F`` and the envelope a convex polygon (the torque parallelogram
    ``|tinv (F - za)| <= limits`` cut by the cone ``|d_x| <= mu d_y``, ``d = F - zf``), so the
    largest lies at a vertex: a corner of the parallelogram inside the cone, the cone's apex
    inside the parallelogram, or where a side of the parallelogram crosses a side of the cone.
    The corners use ``inv(tinv)``, the parallelogram the planner's torque rows bound.
    """
    n = zf.shape[0]
    t_map = np.linalg.inv(tinv)  # (n, 2, 2): torques -> body force increments of the blend
    signs = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]])
    corners = za[:, None, :] + np.einsum("nij,kj->nki", t_map, signs * limits)  # (n, 4, 2)
    candidates = [corners, zf[:, None, :]]
    tau_apex = np.einsum("nij,nj->ni", tinv, zf - za)  # blended torques at the apex
    for side in (1.0, -1.0):
        ray = np.array([side * mu, 1.0])
        rate = tinv @ ray  # (n, 2): blended torques per unit length along the cone's side
        for j in range(2):
            for bound in (1.0, -1.0):
                with np.errstate(divide="ignore", invalid="ignore"):
                    t = (bound * limits[j] - tau_apex[:, j]) / rate[:, j]
                t = np.where(np.isfinite(t) & (t >= 0.0), t, np.nan)
                candidates.append((zf + t[:, None] * ray)[:, None, :])
    pts = np.concatenate(candidates, axis=1)  # (n, 13, 2)
    tau_b = np.einsum("nij,nkj->nki", tinv, pts - za[:, None, :])
    d = pts - zf[:, None, :]
    scale_f = 1.0 + np.abs(d).max(axis=(1, 2), initial=0.0, where=np.isfinite(d))[:, None]
    inside = np.all(np.abs(tau_b) <= limits * (1.0 + _VERTEX_TOL), axis=-1) & (
        np.abs(d[..., 0]) <= mu * d[..., 1] + _VERTEX_TOL * scale_f
    )
    tau = np.einsum("nij,nkj->nki", tinv_true, pts - za_true[:, None, :])
    excess = np.where(inside[..., None], np.abs(tau) - limits, -np.inf)
    return np.asarray(excess.max(axis=1, initial=-np.inf), dtype=np.float64).reshape(n, 2)


def blend_error(
    table: Table,
    *,
    per_gap: int = 32,
    speeds: int = 16,
    limits: tuple[float, float] | None = None,
    speed_range: tuple[float, float] | None = None,
    x_range: tuple[float, float] | None = None,
) -> BlendError:
    """The worst error of ``table``'s blend between height rows against the direct dynamics.

    Compared at ``per_gap - 1`` equally spaced heights strictly inside each gap between rows,
    every grid position and ``speeds`` equally spaced speeds over the table's range (ends
    included), wherever the blend and the direct dynamics both give a valid state: the blended
    envelope is the planner's (:meth:`Table.cells`, ``P0 + v^2 P_xx``), the direct one
    :func:`strideplan.envelope.sdfe_points` at the same state. ``limits``: the torque limits
    [N m] the envelopes use, default the table's; ``speed_range``: ``(v_lo, v_hi)`` [m/s] to
    sample instead of the table's whole range (inside it); ``x_range``: ``(x_lo, x_hi)`` [m],
    only the grid positions inside it.

    Raises:
        InvalidArgumentError: ``per_gap`` or ``speeds`` below 2.
        VelocityOutOfRangeError: ``speed_range`` outside the table's speeds.
    """
    if per_gap < 2 or speeds < 2:
        msg = f"per_gap and speeds must be integers >= 2, got {per_gap!r} and {speeds!r}"
        raise InvalidArgumentError(msg)
    lim = np.asarray(limits if limits is not None else table.limits, dtype=np.float64)
    w = np.arange(1, per_gap) / per_gap
    hs = np.concatenate(
        [a + (b - a) * w for a, b in zip(table.heights[:-1], table.heights[1:], strict=True)]
    )
    v_lo, v_hi = speed_range if speed_range is not None else (table.v_min, table.v_max)
    table.check_velocity(v_lo)
    table.check_velocity(v_hi)
    vs = np.linspace(v_lo, v_hi, speeds)
    cells = [table.cells(float(h)) for h in hs]
    coeffs = np.stack([c for c, _ in cells])  # (heights, P, NC)
    ok = np.stack([v for _, v in cells])
    x = table.x
    if x_range is not None:
        keep = (x >= x_range[0]) & (x <= x_range[1])
        x = x[keep]
        coeffs, ok = coeffs[:, keep], ok[:, keep]
    n_pos = hs.size * x.size
    hh = np.repeat(hs, x.size)
    xx = np.tile(x, hs.size)
    direct = sdfe_points(
        table.leg, np.tile(xx, vs.size), np.tile(hh, vs.size), np.repeat(vs, n_pos), repeat=vs.size
    )
    c = np.tile(coeffs.reshape(n_pos, -1), (vs.size, 1))
    v2 = np.repeat(vs * vs, n_pos)[:, None]
    blend_ok = np.tile(ok.ravel(), vs.size)
    direct_ok = np.asarray(direct["valid"], dtype=bool)
    both = blend_ok & direct_ok
    zf = (c[:, 8:10] + v2 * c[:, 10:12])[both]
    za = (c[:, 4:6] + v2 * c[:, 6:8])[both]
    tinv = c[both, 0:4].reshape(-1, 2, 2)
    za_true = direct["F_za"][both]
    excess = _admitted_excess(zf, za, tinv, direct["Tinv"][both], za_true, lim, float(table.mu))
    worst = np.maximum(excess.max(axis=0, initial=-np.inf), 0.0)
    rel = np.maximum(excess / lim, 0.0).max(axis=1)
    at = int(np.argmax(rel)) if rel.size else 0
    states = np.flatnonzero(both)
    i = int(states[at]) if states.size else 0
    return BlendError(
        f_zf=float(np.abs(zf - direct["F_zf"][both]).max(initial=0.0)),
        f_za=float(np.abs(za - za_true).max(initial=0.0)),
        torque_excess=(float(worst[0]), float(worst[1])),
        relative_excess=(float(worst[0] / lim[0]), float(worst[1] / lim[1])),
        worst_state=(float(hh[i % n_pos]), float(xx[i % n_pos]), float(vs[i // n_pos])),
        false_valid=int(np.count_nonzero(blend_ok & ~direct_ok)),
        states=int(states.size),
    )


def blend_report() -> str:
    """The Markdown table of docs/tables.md, "Between height rows": :func:`blend_error` of each
    shipped table over each range of :data:`REPORT_POSITIONS` and :data:`REPORT_SPEEDS`."""
    from .tabulate import SHIPPED_TABLES, load_table, shipped_table

    lines = [
        (
            "| table | x [m] | speeds [m/s] | F_zf [N] | F_za [N] | shoulder excess [N m] | "
            "knee excess [N m] | worst at (h [m], x [m], v [m/s]) |"
        ),
        "|---|---|---|--:|--:|--:|--:|---|",
    ]
    for name in SHIPPED_TABLES:
        table = load_table(shipped_table(name))
        for xs, speeds in itertools.product(REPORT_POSITIONS, REPORT_SPEEDS):
            e = blend_error(table, speed_range=speeds, x_range=xs)
            lo, hi = speeds if speeds is not None else (table.v_min, table.v_max)
            where = "all" if xs is None else f"{xs[0]:g} to {xs[1]:g}"
            ts, tk = e.torque_excess
            rs, rk = e.relative_excess
            h, x, v = e.worst_state
            lines.append(
                f"| {name} | {where} | {lo:g} to {hi:g} | {e.f_zf:.3g} | {e.f_za:.3g} | "
                f"{ts:.3g} ({100 * rs:.3g} %) | {tk:.3g} ({100 * rk:.3g} %) | "
                f"({h:.4g}, {x:.3f}, {v:.3g}) |"
            )
    return "\n".join(lines)
