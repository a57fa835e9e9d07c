"""Figure of the stance-force MPC study: torque / limit along the stride, both variants.

One panel per chosen speed: ``|tau| / tau_max`` of the shoulder and the knee at each sample of the
stance (direct dynamics, :func:`strideplan.mpc.check`) for the box variant and the SDFE variant,
with the limit at 1 (thesis 5.2.2: the torque box of the SDFE); a last panel gives the peak ratio
of both variants against speed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._extras import require_extra
from ..errors import StrideplanError
from .common import check_figure_path, figure, save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..mpc import MpcStudy

__all__ = ["PANEL_SPEEDS", "plot_mpc_study"]

#: Speeds [m/s] given a panel when the study has them.
PANEL_SPEEDS = (2.0, 4.0, 6.0, 8.0)
_COLORS = {"box": "tab:red", "sdfe": "tab:blue"}
_LABELS = {"box": "box (friction + 0 <= F_y <= F_max)", "sdfe": "SDFE halfspaces"}


def _panel_speeds(study: MpcStudy, speeds: Sequence[float] | None) -> list[int]:
    vs = [p.velocity for p in study.problems]
    if speeds is not None:
        want = [float(v) for v in speeds]
    else:
        want = [v for v in PANEL_SPEEDS if any(math.isclose(v, u) for u in vs)]
        if not want:
            want = [vs[i] for i in sorted({0, len(vs) // 3, 2 * len(vs) // 3, len(vs) - 1})]
    out = []
    for v in want:
        i = next((i for i, u in enumerate(vs) if math.isclose(u, v)), None)
        if i is None:
            msg = f"the study has no speed {v} m/s to plot (speeds {vs})"
            raise StrideplanError(msg)
        out.append(i)
    return out


def plot_mpc_study(
    study: MpcStudy,
    path: str | Path | None = None,
    *,
    speeds: Sequence[float] | None = None,
    dpi: int = 90,
) -> Figure:
    """Torque / limit of both variants along the stride at ``speeds`` (default those of
    :data:`~strideplan.plot.mpc.PANEL_SPEEDS` in the study), and the peak ratio against speed.

    Artists carry gids: ``ratio_<variant>_<joint>_<v>`` (lines), ``limit`` (the line at 1),
    ``peak_<variant>`` (summary). Saved to ``path`` (.png, .svg or .pdf) when given.
    """
    require_extra("plot", "matplotlib", needed_by="plot_mpc_study")
    target = None if path is None else check_figure_path(path)
    idx = _panel_speeds(study, speeds)
    n = len(idx) + 1
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig = figure((3.6 * cols, 2.7 * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel().tolist()
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax, i in zip(axes, idx, strict=False):
        prob = study.problems[i]
        t = 1e3 * prob.dt * np.arange(prob.n_samples)
        for variant, chk in study.checks[i].items():
            for j, (joint, ls) in enumerate((("shoulder", "--"), ("knee", "-"))):
                (ln,) = ax.plot(
                    t,
                    chk.ratio[:, j],
                    ls,
                    color=_COLORS[variant],
                    lw=2.4 if variant == "box" else 1.1,
                    alpha=0.6 if variant == "box" else 1.0,
                    label=f"{variant} {joint}",
                )
                ln.set_gid(f"ratio_{variant}_{joint}_{prob.velocity:g}")
        if "sdfe" not in study.checks[i]:
            ax.text(0.5, 0.9, "SDFE: infeasible", transform=ax.transAxes, ha="center", fontsize=8)
        lim = ax.axhline(1.0, color="k", lw=0.8)
        lim.set_gid("limit")
        ax.set_title(f"v = {prob.velocity:g} m/s (k = {prob.touchdown})", fontsize=9)
        ax.set_xlabel("time since touchdown [ms]", fontsize=8)
        ax.set_ylabel("|tau| / tau_max", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=6, loc="upper left")
    ax = axes[len(idx)]
    vs = np.array([p.velocity for p in study.problems])
    for variant in ("box", "sdfe"):
        peak = np.array([c[variant].peak_ratio if variant in c else np.nan for c in study.checks])
        (ln,) = ax.plot(vs, peak, "o-", ms=3, color=_COLORS[variant], label=_LABELS[variant])
        ln.set_gid(f"peak_{variant}")
    best = [r["best_touchdown_peak_ratio"] for r in study.rows if r["variant"] == "box"]
    if np.isfinite(best).any():
        (ln,) = ax.plot(vs, best, ":", color=_COLORS["box"], label="box, best touchdown")
        ln.set_gid("peak_box_best_touchdown")
    ax.set_yscale("log")
    ax.axhline(1.0, color="k", lw=0.8)
    if study.first_infeasible is not None:
        ax.axvline(study.first_infeasible, color="tab:blue", ls=":", lw=1.0)
    ax.set_xlabel("speed [m/s]", fontsize=8)
    ax.set_ylabel("peak |tau| / tau_max", fontsize=8)
    ax.set_title("peak over the stance", fontsize=9)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="upper left")
    if target is not None:
        save(fig, target, dpi)
    return fig
