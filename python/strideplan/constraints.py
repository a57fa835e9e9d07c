"""SDFE halfspaces of a stride in the sparse layout of a force-sequence QP (OSQP).

An SDFE is convex (thesis 5.2.2): the torque parallelogram of ``tau = Tinv (F - F_za)`` cut by
the contact line and the friction cone at ``F_zf``. :meth:`strideplan.Planner.constraints` and
:meth:`strideplan.Plan.constraints` write the envelope of every sample of a stride as eight
halfspaces ``A[j] @ F[j] <= b[j]`` (rows :data:`ROW_NAMES`, the numbers the planner tests, thesis
5.2.3; always eight: the load row's ``b`` is ``+inf`` without a load limit, which OSQP takes as
no bound); :func:`osqp_layout` stacks them for a QP over the force sequence

    z = (F_0x, F_0y, F_1x, F_1y, ..., F_{s-1}x, F_{s-1}y)          (2 s decision variables)

    l <= A_qp z <= u,   A_qp = blockdiag(A[0], ..., A[s-1])       (s m x 2 s, CSC)
                        l = -inf,  u = (b[0], ..., b[s-1])

Row ``m j + r`` of ``A_qp`` is row r of sample j; it touches columns ``2 j`` and ``2 j + 1`` only.
Every block is stored dense (m x 2, structural zeros kept), so the sparsity pattern depends on
``s`` alone (and the row names on the rows given, never on a count): a controller sets the
problem up once and each cycle replaces the values (``solver.update(Ax=layout.A.data,
u=layout.u)`` in OSQP), also when a load limit is set or cleared; see docs/constraints.md.
"""

from __future__ import annotations

import operator
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._extras import require_extra
from .envelope import ROW_CONSTRAINT_CODES, ROW_CONSTRAINTS, ROW_NAMES, Halfspaces
from .errors import NonFiniteError, ShapeError

if TYPE_CHECKING:
    from collections.abc import Sequence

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
        u: (s m,) upper bounds, ``b`` flattened sample by sample (``+inf``: no bound, the load
            row without a load limit).
        names: (s m) row names ``"<row name>[j]"``, e.g. ``"contact[3]"``.
        sample: (s m,) sample index j of each row.
        row: (s m,) index into :data:`ROW_NAMES` of each row.
    """

    A: scipy.sparse.csc_matrix
    l: NDArray[np.float64]
    u: NDArray[np.float64]
    names: tuple[str, ...]
    sample: NDArray[np.intp]
    row: NDArray[np.intp]


def osqp_layout(
    A: ArrayLike | Halfspaces, b: ArrayLike | None = None, *, rows: Sequence[int] | None = None
) -> OsqpLayout:
    """Stack per-sample halfspaces ``A`` (s, m, 2), ``b`` (s, m) into the block-diagonal
    CSC matrix, bounds and row names OSQP takes for ``z = (F_0x, F_0y, F_1x, ...)``.

    ``A`` may also be the ``(A, b)`` pair :meth:`strideplan.Planner.constraints` returns, with
    ``b`` omitted. See the module docstring for the layout.

    Args:
        A, b: the halfspaces, m = 8 rows per sample (:data:`ROW_NAMES`), or the rows ``rows``.
        rows: which rows of :data:`ROW_NAMES` ``A`` and ``b`` hold, in their order (a selection,
            e.g. ``(4, 5, 6)`` for contact and friction); None (default): all of them. The
            names come from this list, never from a count of rows.

    Raises:
        ShapeError: shapes are not (s, m, 2) and (s, m) with s >= 1, m not the number of rows
            named (8, or ``len(rows)``), ``rows`` not indices of :data:`ROW_NAMES`, or not real
            numbers.
        NonFiniteError: ``A`` holds NaN or infinity, or ``b`` NaN or ``-inf`` (``+inf`` is no
            bound).
        MissingExtraError: scipy is not installed (the ``mpc`` extra).
    """
    require_extra("mpc", "scipy", needed_by="osqp_layout")
    import scipy.sparse  # loaded on first use: `import strideplan` stays quick

    if b is None:
        if not (isinstance(A, tuple) and len(A) == 2):
            msg = "pass A and b, or the (A, b) pair of Planner.constraints / Plan.constraints"
            raise ShapeError(msg)
        A, b = A
    index = _row_indices(rows)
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
    s, m = bb.shape
    if m != len(index):
        what = "rows=" + repr(tuple(index)) if rows is not None else "ROW_NAMES"
        msg = (
            f"A and b have {m} rows per sample, {what} names {len(index)}: pass all "
            f"{len(ROW_NAMES)} rows of Planner.constraints, or name the ones kept with rows="
        )
        raise ShapeError(msg)
    if not (np.isfinite(a).all() and (np.isfinite(bb) | (bb == np.inf)).all()):
        msg = "A must be finite and b finite or +inf (no bound): no NaN, no -inf"
        raise NonFiniteError(msg)
    # CSC: column 2 j + c holds A[j, :, c] at rows m j .. m j + m - 1.
    data = np.ascontiguousarray(a.transpose(0, 2, 1)).reshape(-1)
    rows_qp = (m * np.arange(s)[:, None, None] + np.arange(m)[None, None, :]).repeat(2, axis=1)
    indptr = np.arange(0, 2 * s * m + 1, m)
    A_qp = scipy.sparse.csc_matrix((data, rows_qp.reshape(-1), indptr), shape=(s * m, 2 * s))
    names = [ROW_NAMES[r] for r in index]
    return OsqpLayout(
        A=A_qp,
        l=np.full(s * m, -np.inf),
        u=bb.reshape(-1).copy(),
        names=tuple(f"{names[r]}[{j}]" for j in range(s) for r in range(m)),
        sample=np.repeat(np.arange(s), m),
        row=np.tile(np.asarray(index, dtype=np.intp), s),
    )


def _row_indices(rows: Sequence[int] | None) -> list[int]:
    """``rows`` as indices into :data:`ROW_NAMES` (all of them for None), each once."""
    if rows is None:
        return list(range(len(ROW_NAMES)))
    try:
        index = [operator.index(r) for r in rows]
    except TypeError:
        msg = f"rows must be indices into ROW_NAMES (0..{len(ROW_NAMES) - 1}), got {rows!r}"
        raise ShapeError(msg) from None
    if not all(0 <= r < len(ROW_NAMES) for r in index) or len(set(index)) != len(index):
        msg = (
            f"rows must be distinct indices into ROW_NAMES (0..{len(ROW_NAMES) - 1}), got {rows!r}"
        )
        raise ShapeError(msg)
    return index
