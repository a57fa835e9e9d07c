"""Matplotlib figures of envelopes, force maps, plans and leg poses (thesis 4.2.2, 5.1, 5.2).

matplotlib is imported inside each function and figures are built on the Agg canvas
(``matplotlib.figure.Figure``, no pyplot state), so importing :mod:`strideplan` never needs it.
Every function returns the Figure and, given ``path``, saves it as PNG or SVG (by suffix).
The artists carry gids (``set_gid``: the ``id`` of their ``<g>`` element in SVG) and labels, so
tests and users can find them: see each function's "gids".
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .envelope import Envelope
from .errors import ShapeError, StrideplanError
from .leg import Leg

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .forcemap import ForceMap

__all__ = [
    "plot_capability",
    "plot_force_map",
    "plot_leg",
    "plot_sdfe",
    "plot_stride_envelopes",
    "plot_torque_profile",
]

_SUFFIXES = (".png", ".svg")


def _figure(figsize: tuple[float, float] = (6.4, 4.8)) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _fig_ax(ax: Axes | None, figsize: tuple[float, float] = (6.4, 4.8)) -> tuple[Figure, Axes]:
    if ax is None:
        fig = _figure(figsize)
        return fig, fig.add_subplot()
    root = ax.get_figure(root=True)
    if root is None:
        raise StrideplanError("the axes belong to no figure")
    return root, ax


def _finish(fig: Figure, path: str | Path | None, dpi: int = 120) -> Figure:
    if path is not None:
        p = Path(path)
        if p.suffix.lower() not in _SUFFIXES:
            raise StrideplanError(f"save figures as .png or .svg, got {p.name!r}")
        p.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(p, dpi=dpi)
    return fig


def _closed(poly: np.ndarray) -> np.ndarray:
    return np.vstack([poly, poly[:1]]) if len(poly) else poly


# ------------------------------------------------------------------------------- one SDFE
def plot_sdfe(
    env: Envelope,
    path: str | Path | None = None,
    *,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """One SDFE (thesis fig 5-9): the torque parallelogram, the friction cone at ``F_zf``, their
    intersection, and the points ``F_zf``, ``F_za``, ``F_10``, ``F_01``.

    gids: ``torque_parallelogram``, ``friction_cone``, ``sdfe``, ``F_zf``, ``F_za``, ``F_10``,
    ``F_01``.
    """
    fig, ax = _fig_ax(ax)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * [env.ts_max, env.tk_max]
    para = env.force(corners)
    (ln,) = ax.plot(*_closed(para).T, color="tab:blue", lw=1.5, label="torque limits")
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
    for name, pt, mk in (
        ("F_zf", env.F_zf, "o"),
        ("F_za", env.F_za, "s"),
        ("F_10", env.F_10, "^"),
        ("F_01", env.F_01, "v"),
    ):
        (m,) = ax.plot(pt[0], pt[1], mk, color="k", ms=6, label=name)
        m.set_gid(name)
        ax.annotate(
            name.replace("_", ""),
            (float(pt[0]), float(pt[1])),
            textcoords="offset points",
            xytext=(5, 5),
        )
    lo = np.minimum(para.min(0), env.F_zf) - 0.1 * span
    hi = np.maximum(para.max(0), env.F_zf) + 0.1 * span
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("F_bx [N]")
    ax.set_ylabel("F_by [N]")
    ax.set_title(title or "State dependent force production envelope")
    ax.legend(loc="best", fontsize=8)
    return _finish(fig, path)


# ------------------------------------------------------------------------- stride envelopes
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
) -> Figure:
    """The envelopes of every state of a stride at height ``h`` and speed ``velocity`` (thesis
    4.2.2, figs 4-10..4-17): the ``n`` SDFE outlines coloured by shoulder position over the
    weighted count of states that reach each force. ``shoulder``: the stride's states if known
    (:func:`strideplan.forcemap.stride_states`).

    gids: ``stride_counts`` (filled contours), ``envelope_<i>`` (outline of state ``i``),
    ``stride_colorbar``.
    """
    import matplotlib as mpl
    from matplotlib import cm, colors

    from .forcemap import stride_map

    sm = stride_map(
        leg, h, velocity, n=n, grid=(200, 200), limits=limits, friction=friction, shoulder=shoulder
    )
    fig, ax = _fig_ax(ax)
    levels = np.arange(0.5, max(1, int(sm.counts.max())) + 1.0)
    # vmin below 0 so that forces reached by a single state are visibly grey, not white.
    cs = ax.contourf(
        sm.fx,
        sm.fy,
        sm.counts,
        levels=levels,
        cmap="Greys",
        alpha=0.8,
        vmin=-0.4 * levels[-1],
        vmax=levels[-1],
    )
    cs.set_gid("stride_counts")
    norm = colors.Normalize(sm.shoulder[0, 0], sm.shoulder[-1, 0])
    cmap = mpl.colormaps["viridis"]
    for i, env in enumerate(sm.envelopes()):
        poly = env.polygon()
        if len(poly) == 0:
            continue
        x = sm.shoulder[i, 0]
        (ln,) = ax.plot(
            *_closed(poly).T, color=cmap(norm(x)), lw=0.5, alpha=0.8, label=f"x = {x:.3f} m"
        )
        ln.set_gid(f"envelope_{i}")
    ax.axvline(0.0, color="k", lw=0.5)
    ax.axhline(0.0, color="k", lw=0.5)
    if colorbar:
        cb = fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="shoulder x [m]")
        cb.ax.set_gid("stride_colorbar")
    ax.set_xlabel("F_bx [N]")
    ax.set_ylabel("F_by [N]")
    ax.set_title(f"{leg.name} leg: body forces along a stride, h = {h:.2f} m, v = {velocity:g} m/s")
    return _finish(fig, path)


# ------------------------------------------------------------------------------- force map
def plot_force_map(
    fm: ForceMap,
    path: str | Path | None = None,
    *,
    ax: Axes | None = None,
    title: str | None = None,
) -> Figure:
    """The weighted force map (thesis fig 5-4): configurations per body force, the envelope
    boundary, the line ``F_bx = 0`` and ``F_by,max`` on it, with the metrics.

    gids: ``force_map_counts``, ``envelope_boundary``, ``Fbx_zero``, ``Fby_max``, ``metrics``,
    ``force_map_colorbar``.
    """
    fig, ax = _fig_ax(ax, (7.0, 5.2))
    masked = np.ma.masked_equal(fm.counts, 0)
    hx, hy = 0.5 * (fm.fx[1] - fm.fx[0]), 0.5 * (fm.fy[1] - fm.fy[0])
    extent = (fm.fx[0] - hx, fm.fx[-1] + hx, fm.fy[0] - hy, fm.fy[-1] + hy)
    # A raster (also inside SVG): 250k vector cells would make a 50 MB file.
    from matplotlib.colors import LogNorm

    vmax = max(2, int(fm.counts.max()))
    mesh = ax.imshow(
        masked,
        cmap="jet",
        origin="lower",
        extent=extent,
        aspect="auto",
        interpolation="nearest",
        norm=LogNorm(vmin=1, vmax=vmax),
    )
    mesh.set_gid("force_map_counts")
    cb = fig.colorbar(mesh, ax=ax, label="configurations (log scale)")
    cb.ax.set_gid("force_map_colorbar")
    if fm.counts.max() > 0:
        cs = ax.contour(fm.fx, fm.fy, fm.counts, levels=[0.5], colors="k", linewidths=0.8)
        cs.set_gid("envelope_boundary")
    zl = ax.axvline(0.0, color="k", ls="--", lw=0.8, label="F_bx = 0")
    zl.set_gid("Fbx_zero")
    if np.isfinite(fm.Fby_max):
        (pk,) = ax.plot(0.0, fm.Fby_max, "w*", ms=12, mec="k", label="F_by,max")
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
    ax.set_xlabel("F_bx [N]")
    ax.set_ylabel("F_by [N]")
    ax.set_title(title or f"Weighted force map, v = {fm.velocity:g} m/s")
    ax.legend(loc="upper right", fontsize=8)
    return _finish(fig, path)


# ------------------------------------------------------------------------ capability matrix
def plot_capability(
    capability: ArrayLike,
    touchdown: int | None,
    path: str | Path | None = None,
    *,
    x: ArrayLike | None = None,
    ax: Axes | None = None,
) -> Figure:
    """The capability matrix ``R`` (p positions x s samples, thesis 5.2.3) with the chosen
    touchdown's diagonal (sample ``j`` at position ``touchdown + j``).

    gids: ``capability``, ``chosen_diagonal`` (absent when ``touchdown`` is None).
    """
    r = np.asarray(capability, dtype=bool)
    if r.ndim != 2:
        raise ShapeError(f"capability must be a (p, s) array, got shape {r.shape}")
    p, s = r.shape
    if touchdown is not None and not 0 <= int(touchdown) <= p - s:
        raise ShapeError(f"touchdown must lie in [0, {p - s}], got {touchdown}")
    fig, ax = _fig_ax(ax)
    im = ax.imshow(
        r.astype(float),
        origin="lower",
        aspect="auto",
        cmap="Greens",
        vmin=0,
        vmax=1,
        interpolation="nearest",
        label="feasible",
    )
    im.set_gid("capability")
    if touchdown is not None:
        j = np.arange(s)
        (ln,) = ax.plot(j, int(touchdown) + j, "r-", lw=2, label=f"touchdown k = {touchdown}")
        ln.set_gid("chosen_diagonal")
        ax.legend(loc="upper left", fontsize=8)
    else:
        ax.set_title("no feasible touchdown", color="tab:red")
    ax.set_xlabel("force sample j")
    ax.set_ylabel("position index i")
    if x is not None:
        xs = np.asarray(x, dtype=float)
        sec = ax.secondary_yaxis(
            "right",
            functions=(
                lambda i: np.interp(np.asarray(i, float), np.arange(len(xs)), xs),
                lambda v: np.interp(np.asarray(v, float), xs, np.arange(len(xs))),
            ),
        )
        sec.set_ylabel("shoulder x [m]")
    if touchdown is not None:
        ax.set_title("Capability matrix R and the chosen diagonal")
    return _finish(fig, path)


# ---------------------------------------------------------------------------- torque profile
def plot_torque_profile(
    torques: ArrayLike,
    limits: tuple[float, float],
    dt: float,
    path: str | Path | None = None,
) -> Figure:
    """Actuator torques of a stride (s, 2) against their limits (thesis 5.2.4).

    gids: ``tau_shoulder``, ``tau_knee``, ``limit_shoulder``, ``limit_knee`` (the +- lines).
    """
    tau = np.asarray(torques, dtype=float)
    if tau.ndim != 2 or tau.shape[1] != 2:
        raise ShapeError(f"torques must have shape (s, 2), got {tau.shape}")
    t = np.arange(tau.shape[0]) * float(dt)
    fig = _figure((6.4, 5.0))
    axes = fig.subplots(2, 1, sharex=True)
    for k, (name, ax) in enumerate(zip(("shoulder", "knee"), axes, strict=True)):
        (ln,) = ax.plot(t, tau[:, k], "o-", ms=3, label=f"tau_{name}")
        ln.set_gid(f"tau_{name}")
        lim = float(limits[k])
        lines = ax.plot([t[0], t[-1]], [lim, lim], "r--", [t[0], t[-1]], [-lim, -lim], "r--")
        for ll in lines:
            ll.set_gid(f"limit_{name}")
        lines[0].set_label(f"+-{lim:g} N m")
        ax.set_ylabel(f"{name} torque [N m]")
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time in stance [s]")
    axes[0].set_title("Actuator torques against their limits")
    return _finish(fig, path)


# ----------------------------------------------------------------------------------- the leg
def _joint_points(leg: Leg, x: float, h: float) -> np.ndarray:
    from .reference.dynamics import forward_kinematics
    from .stance import solve_ik, stance_chain

    u, ok = solve_ik(leg, [x], [h])
    if not ok[0]:
        from .errors import UnreachableStateError

        raise UnreachableStateError(f"the {leg.name} leg cannot reach x = {x} m at h = {h} m")
    chain, _ = stance_chain(leg)
    q = np.concatenate([np.zeros((1, 2)), u @ np.asarray(leg.C).T], axis=1)
    distal = forward_kinematics(chain, q)["distal"][0, 2:]
    shoulder = np.array([x, h])
    return np.vstack([shoulder, shoulder + distal])


def plot_leg(
    leg: Leg,
    x_td: float,
    x_lo: float,
    h: float,
    path: str | Path | None = None,
    *,
    ax: Axes | None = None,
) -> Figure:
    """The leg drawn at touchdown (shoulder at ``(x_td, h)``) and lift-off (``(x_lo, h)``), foot
    pinned at the origin, shoulder path between (thesis figs 5-1, 5-2).

    gids: ``leg_touchdown``, ``leg_liftoff``, ``shoulder_path``, ``ground``, ``foot``.
    """
    fig, ax = _fig_ax(ax)
    for gid, x, color in (("leg_touchdown", x_td, "tab:blue"), ("leg_liftoff", x_lo, "tab:red")):
        pts = _joint_points(leg, float(x), float(h))
        (ln,) = ax.plot(*pts.T, "o-", color=color, lw=3, label=f"{gid[4:]} x = {x:.3f} m")
        ln.set_gid(gid)
    (sp,) = ax.plot([x_td, x_lo], [h, h], "k:", label="shoulder path")
    sp.set_gid("shoulder_path")
    reach = sum(lk.length for lk in leg.links)
    (gl,) = ax.plot([-reach, reach], [0, 0], color="saddlebrown", lw=2, label="ground")
    gl.set_gid("ground")
    (ft,) = ax.plot(0, 0, "ks", ms=8, label="foot")
    ft.set_gid("foot")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{leg.name} leg at touchdown and lift-off, h = {h:.2f} m")
    ax.legend(loc="upper right", fontsize=8)
    return _finish(fig, path)


# ----------------------------------------------------------------------------- a whole plan
def plot_plan(
    table: Any,
    plan: Any,
    forces: ArrayLike,
    path: str | Path | None = None,
) -> Figure:
    """One planned stride (thesis 5.2.3-5.2.4): the capability matrix with the chosen diagonal,
    the demanded body forces, the torque profile against the limits and the leg at touchdown and
    lift-off.

    gids: those of :func:`plot_capability` and :func:`plot_leg`, plus ``force_x``, ``force_y``,
    ``tau_shoulder``, ``tau_knee``, ``limit_shoulder``, ``limit_knee``.
    """
    f = np.asarray(forces, dtype=float)
    s = f.shape[0]
    fig = _figure((11.0, 8.0))
    axes = fig.subplots(2, 2)
    if plan.capability is not None:
        plot_capability(plan.capability, plan.touchdown, x=table.x, ax=axes[0, 0])
    t = np.arange(s) * plan.dt * 1e3
    ax = axes[0, 1]
    for k, name in enumerate(("x", "y")):
        (ln,) = ax.plot(t, f[:, k], "o-", ms=3, label=f"F_b{name} demanded")
        ln.set_gid(f"force_{name}")
    ax.set_xlabel("time in stance [ms]")
    ax.set_ylabel("body force [N]")
    ax.set_title(f"demand at h = {plan.height} m, v = {plan.velocity} m/s")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    if plan.feasible:
        limits = (table.ts_max, table.tk_max)
        for k, (name, color) in enumerate((("shoulder", "tab:blue"), ("knee", "tab:orange"))):
            frac = plan.torques[:, k] / limits[k]
            (ln,) = ax.plot(
                t, frac, "o-", ms=3, color=color, label=f"tau_{name} / {limits[k]:g} N m"
            )
            ln.set_gid(f"tau_{name}")
            for sign in (1, -1):
                (lim,) = ax.plot([t[0], t[-1]], [sign, sign], "--", color="tab:red", lw=1)
                lim.set_gid(f"limit_{name}")
        ax.set_ylim(-1.1, 1.1)
        ax.set_ylabel("torque / limit")
        ax.legend(fontsize=8)
        plot_leg(
            table.leg,
            table.x[plan.touchdown],
            table.x[plan.touchdown + s - 1],
            plan.height,
            ax=axes[1, 1],
        )
    else:
        ax.set_title("infeasible: no torque profile", color="tab:red")
        axes[1, 1].set_axis_off()
    ax.set_xlabel("time in stance [ms]")
    return _finish(fig, path)
