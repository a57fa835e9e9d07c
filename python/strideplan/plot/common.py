"""Helpers shared by the figure modules: Agg figures without pyplot, axes, saving.

matplotlib is imported inside each function, and figures are built as
``matplotlib.figure.Figure`` (no pyplot state, no global backend switch; saving renders on the
Agg canvas), so importing :mod:`strideplan` never needs matplotlib.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from .._extras import require_extra
from ..errors import StrideplanError
from ..outputs import FIGURE_SUFFIXES, atomic_write, check_output

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "SUFFIXES",
    "check_figure_path",
    "check_suffix",
    "closed",
    "fig_ax",
    "figure",
    "finish",
    "save",
]

#: File formats of :func:`finish` (chosen by the path's suffix).
SUFFIXES = FIGURE_SUFFIXES


def figure(
    figsize: tuple[float, float] = (6.4, 4.8),
    layout: Literal["constrained", "tight"] = "constrained",
) -> Figure:
    """A new figure of ``figsize`` [inches], laid out when drawn, outside pyplot."""
    require_extra("plot", "matplotlib", needed_by="a figure")
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout=layout)


def fig_ax(ax: Axes | None, figsize: tuple[float, float] = (6.4, 4.8)) -> tuple[Figure, Axes]:
    """``ax`` and its root figure, or a new figure of ``figsize`` with one axes if ``ax`` is None."""
    if ax is None:
        fig = figure(figsize)
        return fig, fig.add_subplot()
    root = ax.get_figure(root=True)
    if root is None:
        raise StrideplanError("the axes belong to no figure")
    return root, ax


def check_suffix(path: str | Path, error: type[StrideplanError] = StrideplanError) -> Path:
    """``path`` as a Path; raises ``error`` unless it ends in one of :data:`SUFFIXES`."""
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise error(f"save figures as .png, .svg or .pdf, got {p.name!r}")
    return p


def check_figure_path(path: str | Path) -> Path:
    """``path`` checked to be a writable figure file (suffix and folder) before any work is done.

    Raises :class:`~strideplan.errors.OutputPathError`.
    """
    return check_output(path, SUFFIXES)


def save(fig: Figure, path: str | Path, dpi: int | None = 120) -> Path:
    """Write ``fig`` to ``path`` atomically (format from its suffix; an existing file is
    replaced); the path. The folder must exist (:class:`~strideplan.errors.OutputPathError`).

    ``dpi=None``: matplotlib's ``savefig.dpi`` setting.
    """
    fmt = Path(path).suffix.lower().lstrip(".")
    return atomic_write(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi), SUFFIXES)


def finish(fig: Figure, path: str | Path | None, dpi: int = 120) -> Figure:
    """``fig``, saved first as PNG, SVG or PDF if ``path`` is given (other suffixes raise)."""
    if path is not None:
        save(fig, check_suffix(path), dpi)
    return fig


def closed(poly: np.ndarray) -> np.ndarray:
    """A polygon's vertices (k, 2) with the first repeated at the end, to draw its outline."""
    return np.vstack([poly, poly[:1]]) if len(poly) else poly
