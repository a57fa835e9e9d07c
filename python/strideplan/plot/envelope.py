"""Figures of force production envelopes (thesis 4.2.2, 5.1, 5.2.2): one SDFE, the envelopes along
a stride, the weighted force map.

Every function returns the Figure and, given ``path``, saves it as PNG, SVG or PDF (by suffix);
the artists carry gids (the ``id`` of their ``<g>`` element in SVG): see each function's "gids".
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .._extras import require_extra
from .common import closed, fig_ax, finish

if TYPE_CHECKING:
    from pathlib import Path

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    from ..envelope import Envelope
    from ..forcemap import ForceMap
    from ..leg import Leg

__all__ = [
    "MAX_OUTLINES",
    "STRIDE_CMAP",
    "count_key",
    "count_legend",
    "count_levels",
    "plot_force_map",
    "plot_sdfe",
    "plot_stride_envelopes",
]


def _force_axes(ax: Axes, title: str) -> None:
    """Label ``ax`` as the body-force plane ``(F_bx, F_by)`` [N] and give it ``title``; at most
    six ticks per axis, so four-digit force labels never collide."""
    from matplotlib.ticker import MaxNLocator

    ax.set(xlabel="F_bx [N]", ylabel="F_by [N]", title=title)
    ax.xaxis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))


def plot_sdfe(
    env: Envelope,
    path: str | Path | None = None,
    *,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """One SDFE (thesis fig 5-9): the torque parallelogram, the friction cone at ``F_zf``, their
    intersection, and the points ``F_zf``, ``F_za``, ``F_10``, ``F_01``.

    The four points lie within a few newtons of each other while the envelope spans thousands, so
    an inset draws them at their own scale (with the unit-torque directions ``F_10 - F_za`` and
    ``F_01 - F_za``).

    gids: ``torque_parallelogram``, ``friction_cone``, ``sdfe``, ``F_zf``, ``F_za``, ``F_10``,
    ``F_01``, ``points_inset`` (its axes; its markers ``inset_F_zf``, ...).
    """
    require_extra("plot", "matplotlib", needed_by="plot_sdfe")
    fig, ax = fig_ax(ax)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * [env.ts_max, env.tk_max]
    para = env.force(corners)
    (ln,) = ax.plot(*closed(para).T, color="tab:blue", lw=1.5, label="torque limits")
    ln.set_gid("torque_parallelogram")
    poly = env.polygon()
    span = float(np.ptp(np.vstack([para, env.F_zf[None]]), axis=0).max()) or 1.0
    r = 1.2 * span
    mu = env.mu
    rays = env.F_zf + r / np.hypot(1, mu) * np.array([[-mu, 1.0], [0.0, 0.0], [mu, 1.0]])
    rays[1] = env.F_zf
    (cone,) = ax.plot(*rays.T, color="tab:green", lw=1.5, ls="--", label=f"friction cone mu={mu}")
    cone.set_gid("friction_cone")
    if len(poly):
        (fill,) = ax.fill(*poly.T, color="tab:orange", alpha=0.35, label="SDFE")
        fill.set_gid("sdfe")
    points = (
        ("F_zf", env.F_zf, "o", "tab:green"),
        ("F_za", env.F_za, "s", "tab:blue"),
        ("F_10", env.F_10, "^", "tab:purple"),
        ("F_01", env.F_01, "v", "tab:red"),
    )
    for name, pt, mk, color in points:
        (m,) = ax.plot(pt[0], pt[1], mk, color=color, mec="k", ms=6, label=name)
        m.set_gid(name)
    lo = np.minimum(para.min(0), env.F_zf) - 0.1 * span
    hi = np.maximum(para.max(0), env.F_zf) + 0.1 * span
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    _force_axes(ax, title or "State dependent force production envelope [N]")
    ax.legend(loc="lower left", fontsize=8)
    _points_inset(ax, points, env.F_za)
    return finish(fig, path)


def _points_inset(ax: Axes, points: Any, f_za: np.ndarray) -> None:
    """The four SDFE points at their own scale, in an inset of ``ax`` (upper right)."""
    from matplotlib.ticker import MaxNLocator

    pts = np.array([p[1] for p in points])
    lo, hi = pts.min(0), pts.max(0)
    pad = 0.25 * float(max(np.ptp(pts, axis=0).max(), 1e-9))
    ins = ax.inset_axes((0.6, 0.58, 0.38, 0.38))
    ins.set_gid("points_inset")
    for name, pt, mk, color in points:
        (m,) = ins.plot(pt[0], pt[1], mk, color=color, mec="k", ms=6)
        m.set_gid(f"inset_{name}")
        ins.annotate(
            name,
            (float(pt[0]), float(pt[1])),
            textcoords="offset points",
            xytext=(4, 3),
            fontsize=7,
        )
    for name in ("F_10", "F_01"):
        end = next(p[1] for p in points if p[0] == name)
        ins.annotate(
            "",
            tuple(end),
            (float(f_za[0]), float(f_za[1])),
            arrowprops={"arrowstyle": "->", "color": "0.4", "lw": 0.8},
        )
    ins.set_xlim(lo[0] - pad, hi[0] + pad)
    ins.set_ylim(lo[1] - pad, hi[1] + pad)
    ins.set_title(f"the four points [N] (span {np.ptp(pts, axis=0).max():.3g} N)", fontsize=7)
    ins.tick_params(labelsize=6)
    ins.xaxis.set_major_locator(MaxNLocator(nbins=3))
    ins.yaxis.set_major_locator(MaxNLocator(nbins=3))


#: Colour map of the stride figures' outlines, by shoulder x.
STRIDE_CMAP = "viridis"
#: Outlines drawn at most in a stride figure (evenly spread along the stride; the grey fill
#: counts every state): more hide the fill and each other.
MAX_OUTLINES = 10


def count_levels(n_states: int) -> list[float]:
    """Band edges of a stride figure's fill, between whole numbers of states: 1, 2, 5, 10, 20,
    50, ... up to ``n_states`` (few states reach most forces, many only those near the
    origin)."""
    top = max(1, n_states)
    starts = [m * 10**e for e in range(len(str(top)) + 1) for m in (1, 2, 5)]
    return [k - 0.5 for k in starts if k <= top] + [top + 0.5]


def count_key(n_states: int) -> tuple[list[float], list[Any], list[Any]]:
    """The fill of a stride figure of ``n_states`` states: its band edges
    (:func:`count_levels`), their greys (light: few states) and the legend patches naming
    each band's counts (1, 2-4, 5-9, ...)."""
    require_extra("plot", "matplotlib", needed_by="count_key")
    import matplotlib as mpl
    from matplotlib.patches import Patch

    levels = count_levels(n_states)
    greys = mpl.colormaps["Greys"]
    fills = [greys(t) for t in np.linspace(0.2, 0.75, len(levels) - 1)]
    patches = []
    for lo, hi, fill in zip(levels, levels[1:], fills, strict=False):
        a, b = int(lo + 0.5), int(hi - 0.5)
        patches.append(
            Patch(facecolor=fill, edgecolor="0.5", label=f"{a}" if a == b else f"{a}-{b}")
        )
    return levels, fills, patches


def count_legend(where: Any, patches: list[Any], title: str, **kw: Any) -> Any:
    """The key of a stride figure's grey bands on ``where`` (axes or figure), one row."""
    return where.legend(
        handles=patches,
        title=title,
        title_fontsize=7,
        fontsize=7,
        ncols=len(patches),
        handlelength=1.2,
        columnspacing=1.0,
        frameon=False,
        **kw,
    )


def plot_stride_envelopes(
    leg: Leg,
    h: float,
    velocity: float,
    path: str | Path | None = None,
    *,
    n: int = 50,
    limits: tuple[float, float] | None = None,
    friction: float | None = None,
    ax: Axes | None = None,
    shoulder: ArrayLike | None = None,
    colorbar: bool = True,
    outlines: int = MAX_OUTLINES,
    x_range: tuple[float, float] | None = None,
) -> Figure:
    """The envelopes of a stride at height ``h`` and speed ``velocity`` (thesis 4.2.2, figs
    4-10..4-17): in grey, how many of the ``n`` states reach each body force (bands of 1, 2-4,
    5-9, 10-19, ... states, keyed below the axes), and over it the SDFE outlines of ``outlines``
    states spread evenly along the stride (all when ``n`` is not larger), coloured by shoulder x,
    whose colour bar is the figure's one. ``colorbar=False`` leaves out the colour bar and the
    key of the greys (panels that share them: :func:`count_key`, :func:`count_legend`);
    ``x_range``: the colour scale's range [m], default the stride's. ``shoulder``: the stride's
    states if known (:func:`strideplan.stance.stride_states`).

    gids: ``stride_counts`` (the grey bands), ``stride_counts_key`` (their key, below the axes),
    ``envelope_<i>`` (outline of state ``i``), ``stride_colorbar`` (shoulder x of the outlines).
    """
    require_extra("plot", "matplotlib", needed_by="plot_stride_envelopes")
    import matplotlib as mpl
    from matplotlib import cm, colors

    from ..forcemap import stride_map

    sm = stride_map(
        leg, h, velocity, n=n, grid=(200, 200), limits=limits, friction=friction, shoulder=shoulder
    )
    fig, ax = fig_ax(ax)
    envs = sm.envelopes()
    levels, fills, bands = count_key(len(envs))
    cs = ax.contourf(sm.fx, sm.fy, sm.counts, levels=levels, colors=fills)
    cs.set_gid("stride_counts")
    lo, hi = x_range or (float(sm.shoulder[0, 0]), float(sm.shoulder[-1, 0]))
    norm = colors.Normalize(lo, hi)
    cmap = mpl.colormaps[STRIDE_CMAP]
    shown = np.unique(np.linspace(0, len(envs) - 1, min(len(envs), max(2, outlines))).round())
    for i in shown.astype(int):
        poly = envs[i].polygon()
        if len(poly) == 0:
            continue
        x = sm.shoulder[i, 0]
        (ln,) = ax.plot(*closed(poly).T, color=cmap(norm(x)), lw=1.0, label=f"x = {x:.3f} m")
        ln.set_gid(f"envelope_{i}")
    ax.axvline(0.0, color="k", lw=0.5)
    ax.axhline(0.0, color="k", lw=0.5)
    _force_axes(
        ax, f"{leg.name} leg: body forces along a stride, h = {h:.2f} m, v = {velocity:g} m/s"
    )
    if colorbar:
        cb = fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="shoulder x [m]")
        cb.ax.set_gid("stride_colorbar")
        key = count_legend(
            ax,
            bands,
            f"states reaching the force (of {len(envs)}); lines: {len(shown)} states' envelopes",
            loc="upper center",
            bbox_to_anchor=(0.5, -0.13),
        )
        key.set_gid("stride_counts_key")
    return finish(fig, path)


def plot_force_map(
    fm: ForceMap,
    path: str | Path | None = None,
    *,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """The weighted force map (thesis fig 5-4): the number of configurations that reach each
    body force (the colour, a count), the envelope boundary, the line ``F_bx = 0`` and
    ``F_by,max`` on it (named in the key below the axes), with the metrics.

    gids: ``force_map_counts``, ``envelope_boundary``, ``Fbx_zero``, ``Fby_max``, ``metrics``,
    ``force_map_colorbar``.
    """
    require_extra("plot", "matplotlib", needed_by="plot_force_map")
    fig, ax = fig_ax(ax, (7.0, 5.2))
    masked = np.ma.masked_equal(fm.counts, 0)
    hx, hy = 0.5 * (fm.fx[1] - fm.fx[0]), 0.5 * (fm.fy[1] - fm.fy[0])
    extent = (fm.fx[0] - hx, fm.fx[-1] + hx, fm.fy[0] - hy, fm.fy[-1] + hy)
    # A raster (also inside SVG): 250k vector cells would make a 50 MB file.
    from matplotlib.colors import LogNorm

    vmax = max(2, int(fm.counts.max()))
    mesh = ax.imshow(
        masked,
        cmap="viridis",
        origin="lower",
        extent=extent,
        aspect="auto",
        interpolation="nearest",
        norm=LogNorm(vmin=1, vmax=vmax),
    )
    mesh.set_gid("force_map_counts")
    cb = fig.colorbar(mesh, ax=ax, label="configurations reaching the force [count] (log scale)")
    cb.ax.set_gid("force_map_colorbar")
    if fm.counts.max() > 0:
        cs = ax.contour(fm.fx, fm.fy, fm.counts, levels=[0.5], colors="k", linewidths=0.8)
        cs.set_gid("envelope_boundary")
    zl = ax.axvline(0.0, color="k", ls="--", lw=0.8, label="F_bx = 0")
    zl.set_gid("Fbx_zero")
    if np.isfinite(fm.Fby_max):
        (pk,) = ax.plot(
            0.0,
            fm.Fby_max,
            "*",
            color="tab:red",
            ms=12,
            mec="k",
            label=f"F_by,max = {fm.Fby_max:.0f} N: the largest vertical force at F_bx = 0",
        )
        pk.set_gid("Fby_max")
    txt = ax.text(
        0.02,
        0.98,
        f"configurations {fm.n_configs}\n"
        f"envelope area {fm.envelope_area:.3g} N^2\n"
        f"propulsive area {fm.propulsive_area:.3g} N^2\n"
        f"F_by,max {fm.Fby_max:.0f} N\n"
        f"impulse {fm.vertical_impulse:.1f} N s (t_s {fm.stance_time:.3f} s)",
        transform=ax.transAxes,
        va="top",
        fontsize=8,
        bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none"},
    )
    txt.set_gid("metrics")
    _force_axes(
        ax,
        title
        or f"Weighted force map: configurations [count] per body force, v = {fm.velocity:g} m/s",
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8, ncols=2, frameon=False)
    return finish(fig, path)
