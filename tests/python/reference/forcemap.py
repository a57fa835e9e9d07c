"""Brute-force weighted force map counts (thesis 5.1, fig 5-4): the references of the C++ counter.

:func:`strideplan.forcemap.count_forces` (``_core.force_map_counts``) intersects each SDFE with the
grid analytically; these test every grid force against every configuration instead.
:func:`brute_force_counts` recomputes each SDFE from its shoulder state with :meth:`.Leg.envelope`
and tests with :meth:`~strideplan.envelope.Envelope.contains` (the library's Python test);
:func:`numpy_counts` writes the test out on its own, vectorised over the grid (also the
benchmark's baseline).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from strideplan.envelope import envelope_of_state

if TYPE_CHECKING:
    from strideplan.forcemap import ForceMap
    from strideplan.leg import Leg

__all__ = ["brute_force_counts", "numpy_counts"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int32]


def brute_force_counts(leg: Leg, fm: ForceMap, *, stride: int = 1) -> IntArray:
    """Counts of ``fm``'s grid made with :meth:`.Leg.envelope` and :meth:`.Envelope.contains` on
    every ``stride``-th grid point: each configuration's SDFE is recomputed from its shoulder state,
    and every grid force is tested."""
    fx, fy = fm.fx[::stride], fm.fy[::stride]
    forces = np.stack(np.meshgrid(fx, fy, indexing="xy"), axis=-1).reshape(-1, 2)
    lg = leg.replace(friction=fm.mu) if fm.mu != leg.friction else leg
    out = np.zeros(forces.shape[0], dtype=np.int32)
    for x, h in fm.shoulder:
        env = envelope_of_state(lg, float(x), float(h), fm.velocity, limits=(fm.ts_max, fm.tk_max))
        out += np.asarray(env.contains(forces), dtype=np.int32)
    return out.reshape(len(fy), len(fx))


def numpy_counts(
    F_zf: FloatArray,
    F_za: FloatArray,
    Tinv: FloatArray,
    ts: float,
    tk: float,
    mu: float,
    fx: FloatArray,
    fy: FloatArray,
) -> IntArray:
    """Counts (ny, nx) on the grid ``fx`` x ``fy`` of the SDFEs ``(F_zf, F_za, Tinv)``, the SDFE
    test (docs/design.md, "The SDFE and its membership rule") written out per configuration."""
    gx, gy = np.meshgrid(fx, fy, indexing="xy")
    out = np.zeros(gx.shape, dtype=np.int32)
    for c in range(F_zf.shape[0]):
        ex, ey = gx - F_za[c, 0], gy - F_za[c, 1]
        t0 = ex * Tinv[c, 0, 0] + ey * Tinv[c, 0, 1]
        t1 = ex * Tinv[c, 1, 0] + ey * Tinv[c, 1, 1]
        dx, dy = gx - F_zf[c, 0], gy - F_zf[c, 1]
        out += (np.abs(t0) <= ts) & (np.abs(t1) <= tk) & (dy > 0) & (np.abs(dx) <= mu * dy)
    return out
