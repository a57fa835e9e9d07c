"""Figures of a design sweep: parallel coordinates and a scatter matrix, Pareto set highlighted.

Both draw columns of :class:`~strideplan.sweep.SweepResults` (parameters and metrics): the
designs of status ``ok`` in grey and the non-dominated ones
(:meth:`SweepResults.pareto <strideplan.sweep.SweepResults.pareto>`) in colour, each column
labelled with its unit (the parameter's, or the one its metric declares); a text column
(``motor``) is drawn as one position per name. The title counts the designs drawn and those left
out (status ``invalid`` or ``error``); the legend sits outside the axes.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._extras import require_extra
from ..errors import SweepConfigError
from .common import figure, finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..sweep.results import SweepResults

__all__ = ["axis_label", "plot_parallel", "plot_scatter_matrix"]

_GREY, _RED = "0.6", "tab:red"
#: Behind the range labels: legible over the lines.
_BOX = {"boxstyle": "square,pad=0.1", "facecolor": "white", "edgecolor": "none", "alpha": 0.8}


def axis_label(results: SweepResults, column: str) -> str:
    """``column [unit]`` (:meth:`strideplan.sweep.results.SweepResults.unit`); a text column
    (``motor``) and a column of no declared unit by name alone."""
    unit = results.unit(column)
    if unit == "name":
        return column
    return f"{column} [{unit}]" if unit else column


def _column(results: SweepResults, name: str) -> tuple[np.ndarray, list[str] | None]:
    """A column as floats; a text column as the index of each row's name among the sorted names
    (and those names)."""
    raw = results.column(name)
    if raw.dtype != object:
        return raw.astype(np.float64), None
    names = sorted({str(v) for v in raw})
    code = {n: float(i) for i, n in enumerate(names)}
    return np.array([code[str(v)] for v in raw], dtype=np.float64), names


def _drawn(
    results: SweepResults, columns: list[str], front: SweepResults | None
) -> tuple[SweepResults, np.ndarray, list[list[str] | None], np.ndarray, str]:
    """The ok designs, their columns (n, k), each column's names (text columns), which are in
    ``front``, and the title counting what is drawn and what is not."""
    if len(columns) < 2:
        raise SweepConfigError(f"a sweep figure needs at least 2 columns, got {columns}")
    ok = results.ok()
    if len(ok) == 0:
        raise SweepConfigError("no designs to draw (none is ok)")
    cols = [_column(ok, c) for c in columns]
    values = np.column_stack([c[0] for c in cols])
    on = np.zeros(len(ok), dtype=bool)
    if front is not None:
        keep = set(front.column("hash").tolist())
        on = np.array([h in keep for h in ok.column("hash").tolist()])
    status = results.column("status")
    n_invalid, n_error = int((status == "invalid").sum()), int((status == "error").sum())
    title = (
        f"{len(results)} designs: {len(ok)} ok drawn, "
        f"{n_invalid} invalid and {n_error} error not drawn"
    )
    return ok, values, [c[1] for c in cols], on, title


def _legend(fig: Figure, on: np.ndarray, handles: list[Any]) -> None:
    """The key of the grey designs and the Pareto set, below the axes (outside the data)."""
    labels = [f"designs ({int((~on).sum())})", f"Pareto set ({int(on.sum())})"]
    key = fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=8)
    key.set_gid("sweep_key")


def plot_parallel(
    results: SweepResults,
    columns: list[str],
    *,
    front: SweepResults | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Parallel coordinates of the ok designs of ``results``: one vertical axis per column (its
    range printed at both ends, a text column's names at their positions), one polyline per
    design; the designs of ``front`` drawn on top in colour.

    gids: ``designs``, ``pareto`` (the polylines), ``sweep_key`` (the legend).
    """
    require_extra("plot", "matplotlib", needed_by="plot_parallel")
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    ok, v, names, on, title = _drawn(results, columns, front)
    lo, hi = np.nanmin(v, axis=0), np.nanmax(v, axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    z = (v - lo) / span
    xs = np.arange(len(columns), dtype=np.float64)
    fig = figure((1.7 * len(columns) + 1.5, 5.0))
    ax = fig.add_subplot()
    for mask, color, lw, alpha, gid in (
        (~on, _GREY, 0.5, 0.35, "designs"),
        (on, _RED, 1.4, 0.9, "pareto"),
    ):
        segs = [np.column_stack([xs, row]) for row in z[mask]]
        lc = LineCollection(segs, colors=color, linewidths=lw, alpha=alpha)
        lc.set_gid(gid)
        ax.add_collection(lc)
    for x, a, b, cats in zip(xs, lo, hi, names, strict=True):
        ax.axvline(x, color="k", lw=0.8)
        if cats is not None:
            for i, name in enumerate(cats):
                y = (i - a) / (b - a) if b > a else 0.0
                ax.annotate(
                    name, (x, y), xytext=(3, 0), textcoords="offset points", fontsize=7, bbox=_BOX
                )
            continue
        for val, y, dy in ((b, 1.0, 4), (a, 0.0, -11)):
            ax.annotate(
                f"{val:.4g}",
                (x, y),
                xytext=(0, dy),
                textcoords="offset points",
                ha="center",
                fontsize=7,
                bbox=_BOX,
            )
    ax.set_xlim(-0.3, len(columns) - 0.7)
    ax.set_ylim(-0.08, 1.08)
    ax.set_xticks(xs, [axis_label(ok, c) for c in columns], rotation=20, fontsize=8, ha="right")
    ax.set_yticks([])
    ax.set_title(title, fontsize=10, loc="left")
    _legend(
        fig,
        on,
        [Line2D([], [], color=_GREY, lw=0.8), Line2D([], [], color=_RED, lw=1.4)],
    )
    return finish(fig, path)


def plot_scatter_matrix(
    results: SweepResults,
    columns: list[str],
    *,
    front: SweepResults | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Every pair of columns of the ok designs of ``results`` as a scatter plot (lower
    triangle), each column's histogram on the diagonal; the designs of ``front`` in colour.

    gids: ``designs``, ``pareto`` (the points of each panel), ``sweep_key`` (the legend).
    """
    require_extra("plot", "matplotlib", needed_by="plot_scatter_matrix")
    ok, v, names, on, title = _drawn(results, columns, front)
    k = len(columns)
    fig = figure((2.2 * k + 0.4, 2.2 * k + 0.6))
    axes = fig.subplots(k, k, squeeze=False)
    handles: list[Any] = []
    for i in range(k):
        for j in range(k):
            ax = axes[i, j]
            if j > i:
                ax.set_visible(False)
                continue
            row_names, col_names = names[i], names[j]
            if i == j:
                col = v[:, i][np.isfinite(v[:, i])]
                if row_names:  # one bar per name
                    ax.hist(col, bins=np.arange(len(row_names) + 1) - 0.5, color=_GREY, rwidth=0.8)
                else:
                    ax.hist(col, bins=20, color=_GREY)
                ax.set_yticks([])
            else:
                a = ax.scatter(v[~on, j], v[~on, i], s=4, color=_GREY, alpha=0.5, gid="designs")
                b = ax.scatter(v[on, j], v[on, i], s=10, color=_RED, gid="pareto")
                handles = handles or [a, b]
                if row_names:
                    ax.set_yticks(range(len(row_names)), row_names)
            if col_names:
                ax.set_xticks(range(len(col_names)), col_names, rotation=20)
            if i == k - 1:
                ax.set_xlabel(axis_label(ok, columns[j]), fontsize=7)
            else:
                ax.set_xticklabels([])
            if j == 0 and i > 0:
                ax.set_ylabel(axis_label(ok, columns[i]), fontsize=7)
            elif i != j:
                ax.set_yticklabels([])
            ax.tick_params(labelsize=6)
    fig.suptitle(f"{title}; diagonal: histograms", fontsize=9, x=0.02, ha="left")
    if handles:
        _legend(fig, on, handles)
    return finish(fig, path)
