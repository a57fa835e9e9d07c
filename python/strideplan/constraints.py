"""SDFE halfspaces of a stride in the sparse layout of a force-sequence QP (OSQP).

An SDFE is convex (thesis 5.2.2): the torque parallelogram of ``tau = Tinv (F - F_za)`` cut by
the contact line and the friction cone at ``F_zf``. :meth:`strideplan.Planner.constraints` and
:meth:`strideplan.Plan.constraints` write the envelope of every sample of a stride as seven
halfspaces ``A[j] @ F[j] <= b[j]`` (rows :data:`ROW_NAMES`, the numbers the planner tests, thesis
5.2.3); :func:`osqp_layout` stacks them for a QP over the force sequence

    z = (F_0x, F_0y, F_1x, F_1y, ..., F_{s-1}x, F_{s-1}y)          (2 s decision variables)

    l <= A_qp z <= u,   A_qp = blockdiag(A[0], ..., A[s-1])       (s m x 2 s, CSC)
                        l = -inf,  u = (b[0], ..., b[s-1])

Row ``m j + r`` of ``A_qp`` is row r of sample j; it touches columns ``2 j`` and ``2 j + 1`` only.
Every block is stored dense (m x 2, structural zeros kept), so the sparsity pattern depends on
``s`` alone: a controller sets the problem up once and each cycle replaces the values
(``solver.update(Ax=layout.A.data, u=layout.u)`` in OSQP), see docs/constraints.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._extras import require_extra
from .envelope import ROW_CONSTRAINT_CODES, ROW_CONSTRAINTS, ROW_NAMES, Halfspaces
from .errors import NonFiniteError, ShapeError

if TYPE_CHECKING:
    import scipy.sparse

__all__ = [
    "ROW_CONSTRAINTS",
    "ROW_CONSTRAINT_CODES",
    "ROW_NAMES",
    "Halfspaces",
    "OsqpLayout",
    "osqp_layout",
]


class OsqpLayout(NamedTuple):
    """Constraints ``l <= A z <= u`` of a force-sequence QP, ``z = (F_0x, F_0y, F_1x, ...)``.

    Attributes:
        A: ``scipy.sparse.csc_matrix`` (s m, 2 s), block-diagonal, row ``m j + r`` = row r of
            sample j (dense blocks: ``A.data`` has 2 s m entries, column ``2 j + c`` holding
            ``A[j, :, c]``).
        l: (s m,) lower bounds, all ``-inf``.
        u: (s m,) upper bounds, ``b`` flattened sample by sample.
        names: (s m) row names ``"<row name>[j]"``, e.g. ``"contact[3]"``.
        sample: (s m,) sample index j of each row.
        row: (s m,) index r into :data:`ROW_NAMES` of each row.
    """

    A: scipy.sparse.csc_matrix
    l: NDArray[np.float64]
    u: NDArray[np.float64]
    names: tuple[str, ...]
    sample: NDArray[np.intp]
    row: NDArray[np.intp]


def osqp_layout(A: ArrayLike | Halfspaces, b: ArrayLike | None = None) -> OsqpLayout:
    """Stack per-sample halfspaces ``A`` (s, m, 2), ``b`` (s, m) into the block-diagonal
    CSC matrix, bounds and row names OSQP takes for ``z = (F_0x, F_0y, F_1x, ...)``.

    ``A`` may also be the ``(A, b)`` pair :meth:`strideplan.Planner.constraints` returns, with
    ``b`` omitted. See the module docstring for the layout.

    Raises:
        ShapeError: shapes are not (s, m, 2) and (s, m) with s >= 1, or not real numbers.
        NonFiniteError: ``A`` or ``b`` holds NaN or infinity.
        MissingExtraError: scipy is not installed (the ``mpc`` extra).
    """
    require_extra("mpc", "scipy", needed_by="osqp_layout")
    import scipy.sparse  # loaded on first use: `import strideplan` stays quick

    if b is None:
        if not (isinstance(A, tuple) and len(A) == 2):
            msg = "pass A and b, or the (A, b) pair of Planner.constraints / Plan.constraints"
            raise ShapeError(msg)
        A, b = A
    try:
        a = np.asarray(A, dtype=np.float64)
        bb = np.asarray(b, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        msg = "A and b must be real numeric arrays of shapes (s, m, 2) and (s, m)"
        raise ShapeError(msg) from exc
    if a.ndim != 3 or a.shape[2] != 2 or a.shape[0] < 1 or bb.shape != a.shape[:2]:
        msg = (
            f"A must have shape (s, m, 2) with s >= 1 and b shape (s, m); got A {a.shape}, "
            f"b {bb.shape}"
        )
        raise ShapeError(msg)
    if not (np.isfinite(a).all() and np.isfinite(bb).all()):
        msg = "A and b must be finite (no NaN or inf)"
        raise NonFiniteError(msg)
    s, m = bb.shape
    # CSC: column 2 j + c holds A[j, :, c] at rows m j .. m j + m - 1.
    data = np.ascontiguousarray(a.transpose(0, 2, 1)).reshape(-1)
    rows = (m * np.arange(s)[:, None, None] + np.arange(m)[None, None, :]).repeat(2, axis=1)
    indptr = np.arange(0, 2 * s * m + 1, m)
    A_qp = scipy.sparse.csc_matrix((data, rows.reshape(-1), indptr), shape=(s * m, 2 * s))
    if m == len(ROW_NAMES):
        names = ROW_NAMES
    elif m == len(ROW_NAMES) + 1:  # a planner with a load limit: the load row last
        names = (*ROW_NAMES, "load")
    else:
        names = tuple(f"row{r}" for r in range(m))
    return OsqpLayout(
        A=A_qp,
        l=np.full(s * m, -np.inf),
        u=bb.reshape(-1).copy(),
        names=tuple(f"{names[r]}[{j}]" for j in range(s) for r in range(m)),
        sample=np.repeat(np.arange(s), m),
        row=np.tile(np.arange(m), s),
    )
