"""Figure of the one-legged hopper study (thesis 2.1.2, figs. 2-5 to 2-8)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._extras import require_extra
from .common import figure, save

if TYPE_CHECKING:
    from pathlib import Path

    from ..hopper import HopperStudy

__all__ = ["plot_hopper_study"]


def plot_hopper_study(result: HopperStudy, path: str | Path) -> Path:
    """Plot apex height and speed deviations against the disturbance (spring black, damper red,
    as in thesis figs. 2-5 to 2-8) and save to ``path`` (format from its suffix)."""
    require_extra("plot", "matplotlib", needed_by="plot_hopper_study")
    fig = figure((9.0, 3.6))
    axes = fig.subplots(1, 2)
    x = result.magnitudes
    for ax, quantity, ylabel in (
        (axes[0], "height", "apex height deviation [m]"),
        (axes[1], "speed", "apex speed deviation [m/s]"),
    ):
        ax.plot(x, getattr(result, f"spring_{quantity}"), "k-o", ms=3, label="spring")
        ax.plot(x, getattr(result, f"damper_{quantity}"), "r-s", ms=3, label="damper")
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set(xlabel=f"{result.label} [{result.unit}]", ylabel=ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"One-legged hopper: {result.label} (thesis 2.1.2)")
    return save(fig, path)
