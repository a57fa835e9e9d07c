"""Figures of the protraction optimisation (thesis 4.2.3, figures 4-18 to 4-21)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._extras import require_extra
from ..errors import ProtractionError
from .common import check_suffix, figure, save

if TYPE_CHECKING:
    from pathlib import Path

    from ..protraction import ProtractionResult

__all__ = ["plot_protraction"]


def plot_protraction(result: ProtractionResult, path: str | Path, *, n_poses: int = 9) -> Path:
    """Figures 4-19 to 4-21: weighted overlays of the torque profiles and the leg through the swing.

    Top: shoulder and knee torques of every optimum (opacity = weight, limits dashed). Bottom left:
    the cheapest optimum's leg drawn at ``n_poses`` instants with the foot path (shoulder fixed at
    the origin), coloured by time with its key; bottom right: its shoulder reaction force ``F_b``
    (fig 4-18). PNG, SVG or PDF by the suffix of ``path``
    (:class:`~strideplan.errors.ProtractionError` otherwise). Returns the path written.

    gids: ``torque_limit_<joint>``, ``swing_pose_<n>``, ``swing_time_colorbar``.
    """
    require_extra("plot", "matplotlib", needed_by="plot_protraction")
    import matplotlib as mpl
    from matplotlib import cm, colors

    out = check_suffix(path, ProtractionError)
    fig = figure((11, 8), layout="tight")
    axes = fig.subplots(2, 2)
    names = ("shoulder", "knee")
    for j, ax in enumerate(axes[0]):
        for opt, wgt in zip(reversed(result.optima), reversed(result.weights), strict=True):
            tr = opt.trajectory
            ax.plot(1e3 * tr.t, tr.tau[:, j], color="k", alpha=float(0.1 + 0.9 * wgt), lw=1.2)
        lim = result.torque_limits[j]
        for sign in (1, -1):
            ln = ax.axhline(sign * lim, color="r", ls="--", lw=0.8)
            ln.set_gid(f"torque_limit_{names[j]}")
            if sign == 1:
                ln.set_label(f"limit +-{lim:g} N m")
        ax.plot([], [], color="k", lw=1.2, label="optima (opacity = weight)")
        ax.legend(fontsize=7, loc="upper right")
        ax.set(
            xlabel="time [ms]",
            ylabel=f"{names[j]} torque [N m]",
            title=f"{names[j]} torque, {result.n_converged}/{result.n_seeds} optima, "
            f"w = {result.w:g}",
        )
    ax = axes[1, 0]
    ax.set_aspect("equal")
    ax.set(
        title="leg through the swing (cheapest optimum)",
        xlabel="x relative to the shoulder [m]",
        ylabel="y [m]",
    )
    ax2 = axes[1, 1]
    ax2.set(xlabel="time [ms]", ylabel="shoulder reaction force F_b [N]")
    if result.optima:
        tr = result.best.trajectory
        idx = np.linspace(0, tr.t.size - 1, n_poses).round().astype(int)
        cmap = mpl.colormaps["viridis"]
        norm = colors.Normalize(0.0, 1e3 * float(tr.t[-1]))
        for n, i in enumerate(idx):
            pts = np.array([[0.0, 0.0], tr.knee[i], tr.foot[i]])
            (pose,) = ax.plot(pts[:, 0], pts[:, 1], "-o", color=cmap(norm(1e3 * tr.t[i])), ms=3)
            pose.set_gid(f"swing_pose_{n}")
        cb = fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="time [ms]")
        cb.ax.set_gid("swing_time_colorbar")
        ax.plot(tr.foot[:, 0], tr.foot[:, 1], ":", color="0.4", lw=1)
        ax.plot(0.0, 0.0, "ks", ms=6)
        ax2.plot(1e3 * tr.t, tr.shoulder_force[:, 0], label="F_bx")
        ax2.plot(1e3 * tr.t, tr.shoulder_force[:, 1], label="F_by")
        ax2.legend()
        ax2.set_title(f"t_f = {1e3 * result.best.duration:.1f} ms, J = {result.best.cost:.4f} s")
    return save(fig, out)
