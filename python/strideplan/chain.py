"""Planar serial chains and their compiled evaluation (thesis 4.2.1, eq. 4.4-4.32).

A :class:`Chain` is a list of links joined by revolute or prismatic joints, rooted at the world
origin. Its terms are evaluated by the compiled core (``_core.chain_point``,
``_core.chain_dynamics``: the screw-theory influence coefficients ``G_k``, ``G*_k`` of eq. 4.9 and
4.14, the mass matrix of eq. 4.27, the velocity-product torques ``qd^T H qd`` of eq. 4.28 and the
gravity torques of eq. 4.30), batched over states. The numpy implementation of the same equations,
which the tests hold these against, is ``tests/python/reference/dynamics.py``.

Joint coordinates: a revolute joint's coordinate is the link's counter-clockwise angle relative to
the previous link (the first link's is absolute, from ``+x``); a prismatic joint's coordinate is the
slide along an axis at ``axis_angle`` from the previous link's direction, and the link keeps the
previous link's orientation.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core

__all__ = [
    "GRAVITY",
    "Chain",
    "chain_dynamics_terms",
    "chain_point_terms",
    "planar_chain",
    "rate_blocks",
]

FloatArray = NDArray[np.float64]
#: Gravitational acceleration ``g`` [m/s^2]: the package's one value (chains, gait profiles, the
#: hopper, the MuJoCo model).
GRAVITY = 9.81


@dataclass(frozen=True)
class Chain:
    """A planar serial chain rooted at the origin.

    Attributes:
        kinds: ``"revolute"`` or ``"prismatic"`` per joint.
        axis_angle: prismatic axis relative to the previous link's direction [rad] (unused for
            revolute joints).
        length, com, mass, inertia: per link [m, m, kg, kg m^2]; ``com`` from the proximal joint.
        armature: rotor inertia reflected to each joint coordinate, added to ``M``'s diagonal.
        gravity: magnitude of gravity along ``-y`` [m/s^2].
    """

    kinds: tuple[str, ...]
    axis_angle: tuple[float, ...]
    length: tuple[float, ...]
    com: tuple[float, ...]
    mass: tuple[float, ...]
    inertia: tuple[float, ...]
    armature: tuple[float, ...]
    gravity: float = GRAVITY

    @classmethod
    def make(
        cls,
        kinds: Sequence[str],
        length: Sequence[float],
        com: Sequence[float],
        mass: Sequence[float],
        inertia: Sequence[float],
        *,
        axis_angle: Sequence[float] | None = None,
        armature: Sequence[float] | None = None,
        gravity: float = GRAVITY,
    ) -> Chain:
        """Build a chain from per-link sequences (zeros for omitted axis angles/armature)."""
        n = len(kinds)
        for k in kinds:
            if k not in ("revolute", "prismatic"):
                raise ValueError(f"joint kind must be 'revolute' or 'prismatic', got {k!r}")
        fields = [length, com, mass, inertia]
        if any(len(f) != n for f in fields):
            raise ValueError("every per-link sequence must have one value per joint")
        ax = tuple(float(a) for a in (axis_angle if axis_angle is not None else [0.0] * n))
        arm = tuple(float(a) for a in (armature if armature is not None else [0.0] * n))
        return cls(
            tuple(kinds),
            ax,
            tuple(float(v) for v in length),
            tuple(float(v) for v in com),
            tuple(float(v) for v in mass),
            tuple(float(v) for v in inertia),
            arm,
            float(gravity),
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.kinds)


@functools.lru_cache(maxsize=64)
def planar_chain(chain: Chain) -> Any:
    """The compiled description of ``chain`` (``_core.PlanarChain``), built once per chain."""
    return _core.PlanarChain(
        [0 if k == "revolute" else 1 for k in chain.kinds],
        list(chain.axis_angle),
        list(chain.length),
        list(chain.com),
        list(chain.mass),
        list(chain.inertia),
        list(chain.armature),
        chain.gravity,
    )


def rate_blocks(q: FloatArray, qd: ArrayLike | None) -> FloatArray:
    """Joint rates as ``R`` blocks (R, N, n) over the configurations ``q`` (N, n): ``qd`` of shape
    (N, n) or (R, N, n) as contiguous float64; ``None`` gives R = 0."""
    if qd is None:
        return np.zeros((0, *q.shape))
    return np.ascontiguousarray(qd, dtype=np.float64).reshape(-1, *q.shape)


def chain_point_terms(
    chain: Chain, q: ArrayLike, qd: ArrayLike | None, link: int, offset: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Position (N, 2) and Jacobian (N, 2, n) of the point ``offset`` along ``link`` at
    configurations ``q`` (N, n), and ``J-dot qd`` (R, N, 2) for ``qd`` (R, N, n): ``R`` blocks of
    rates over the same configurations (``None``: R = 0)."""
    q = np.ascontiguousarray(np.atleast_2d(np.asarray(q, dtype=np.float64)))
    status, pos, jac, jbias = _core.chain_point(
        planar_chain(chain), link, offset, q, rate_blocks(q, qd)
    )
    if status != _core.Status.Ok:
        raise ValueError(f"chain_point failed: {status}")
    return pos, jac, jbias


def chain_dynamics_terms(
    chain: Chain, q: ArrayLike, qd: ArrayLike | None
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``M`` (N, n, n), gravity torques (N, n) at ``q`` (N, n) and ``qd^T H qd`` (R, N, n) for
    ``qd`` (R, N, n) (see :func:`chain_point_terms`)."""
    q = np.ascontiguousarray(np.atleast_2d(np.asarray(q, dtype=np.float64)))
    status, m, tau_g, bias = _core.chain_dynamics(planar_chain(chain), q, rate_blocks(q, qd))
    if status != _core.Status.Ok:
        raise ValueError(f"chain_dynamics failed: {status}")
    return m, tau_g, bias
