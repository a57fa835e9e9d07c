"""Figures of a design sweep: parallel coordinates and a scatter matrix, Pareto set highlighted.

Both draw the columns of :class:`~strideplan.sweep.SweepResults` (parameters and metrics), each
axis scaled to its own range, the designs in grey and the non-dominated ones
(:meth:`SweepResults.pareto <strideplan.sweep.SweepResults.pareto>`) in colour.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import SweepConfigError
from .common import figure, finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..sweep.results import SweepResults

__all__ = ["plot_parallel", "plot_scatter_matrix"]


def _columns(results: SweepResults, columns: list[str]) -> np.ndarray:
    if len(columns) < 2:
        raise SweepConfigError(f"a sweep figure needs at least 2 columns, got {columns}")
    if len(results) == 0:
        raise SweepConfigError("no designs to draw (none is ok)")
    return np.column_stack([results.column(c).astype(np.float64) for c in columns])


def _in_front(results: SweepResults, front: SweepResults | None) -> np.ndarray:
    if front is None:
        return np.zeros(len(results), dtype=bool)
    keep = set(front.column("hash").tolist())
    return np.array([h in keep for h in results.column("hash").tolist()])


def plot_parallel(
    results: SweepResults,
    columns: list[str],
    *,
    front: SweepResults | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Parallel coordinates: one vertical axis per column (its range printed at both ends), one
    polyline per design; the designs of ``front`` drawn on top in colour (gid
    ``"pareto"``, the others ``"designs"``)."""
    from matplotlib.collections import LineCollection

    v = _columns(results, columns)
    lo, hi = np.nanmin(v, axis=0), np.nanmax(v, axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    z = (v - lo) / span
    xs = np.arange(len(columns), dtype=np.float64)
    on = _in_front(results, front)
    fig = figure((1.6 * len(columns) + 1.5, 4.8))
    ax = fig.add_subplot()
    for mask, color, lw, alpha, gid, label in (
        (~on, "0.6", 0.5, 0.25, "designs", f"designs ({int((~on).sum())})"),
        (on, "tab:red", 1.4, 0.9, "pareto", f"Pareto set ({int(on.sum())})"),
    ):
        segs = [np.column_stack([xs, row]) for row in z[mask]]
        lc = LineCollection(segs, colors=color, linewidths=lw, alpha=alpha, label=label)
        lc.set_gid(gid)
        ax.add_collection(lc)
    for x, a, b in zip(xs, lo, hi, strict=True):
        ax.axvline(x, color="k", lw=0.8)
        ax.annotate(
            f"{b:.4g}", (x, 1.0), xytext=(0, 4), textcoords="offset points", ha="center", fontsize=7
        )
        ax.annotate(
            f"{a:.4g}",
            (x, 0.0),
            xytext=(0, -11),
            textcoords="offset points",
            ha="center",
            fontsize=7,
        )
    ax.set_xlim(-0.3, len(columns) - 0.7)
    ax.set_ylim(-0.08, 1.08)
    ax.set_xticks(xs, columns, rotation=20, fontsize=8)
    ax.set_yticks([])
    ax.set_title(f"{len(results)} designs", fontsize=10)
    if on.any():
        ax.legend(fontsize=8, loc="upper right")
    return finish(fig, path)


def plot_scatter_matrix(
    results: SweepResults,
    columns: list[str],
    *,
    front: SweepResults | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Every pair of columns as a scatter plot (lower triangle), each column's histogram on the
    diagonal; the designs of ``front`` in colour."""
    v = _columns(results, columns)
    on = _in_front(results, front)
    k = len(columns)
    fig = figure((2.1 * k, 2.1 * k))
    axes = fig.subplots(k, k, squeeze=False)
    for i in range(k):
        for j in range(k):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            if i == j:
                ax.hist(v[:, i][np.isfinite(v[:, i])], bins=20, color="0.6")
            else:
                ax.scatter(v[~on, j], v[~on, i], s=3, color="0.6", alpha=0.4, gid="designs")
                ax.scatter(v[on, j], v[on, i], s=8, color="tab:red", gid="pareto")
            if i == k - 1:
                ax.set_xlabel(columns[j], fontsize=7)
            else:
                ax.set_xticklabels([])
            if j == 0 and i > 0:
                ax.set_ylabel(columns[i], fontsize=7)
            ax.tick_params(labelsize=6)
    return finish(fig, path)
