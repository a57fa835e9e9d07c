"""Figures of a planned stride (thesis 5.2.3-5.2.4, figs 5-1, 5-2): the capability matrix, the
torque profile against the limits, the leg at touchdown and lift-off, and all of them together.

Every function returns the Figure and, given ``path``, saves it as PNG, SVG or PDF (by suffix);
the artists carry gids (the ``id`` of their ``<g>`` element in SVG): see each function's "gids".
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .._extras import require_extra
from ..chain import chain_point_terms
from ..errors import ShapeError, UnreachableStateError
from ..stance import solve_ik, stance_chain
from .common import fig_ax, figure, finish

if TYPE_CHECKING:
    from pathlib import Path

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    from ..leg import Leg

__all__ = ["plot_capability", "plot_leg", "plot_plan", "plot_torque_profile"]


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

    A key below the axes names the two colours (sample inside / outside its envelope at that
    position) and the diagonal.

    gids: ``capability``, ``capability_key`` (the legend), ``chosen_diagonal`` (absent when
    ``touchdown`` is None).
    """
    require_extra("plot", "matplotlib", needed_by="plot_capability")
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    r = np.asarray(capability, dtype=bool)
    if r.ndim != 2:
        raise ShapeError(f"capability must be a (p, s) array, got shape {r.shape}")
    p, s = r.shape
    if touchdown is not None and not 0 <= int(touchdown) <= p - s:
        raise ShapeError(f"touchdown must lie in [0, {p - s}], got {touchdown}")
    fig, ax = fig_ax(ax)
    inside, outside = "tab:green", "0.92"
    im = ax.imshow(
        r.astype(float),
        origin="lower",
        aspect="auto",
        cmap=ListedColormap([outside, inside]),
        vmin=0,
        vmax=1,
        interpolation="nearest",
    )
    im.set_gid("capability")
    handles: list[Any] = [
        Patch(facecolor=inside, edgecolor="0.5", label="inside its envelope"),
        Patch(facecolor=outside, edgecolor="0.5", label="outside"),
    ]
    if touchdown is not None:
        j = np.arange(s)
        (ln,) = ax.plot(
            j, int(touchdown) + j, "r-", lw=2, label=f"chosen touchdown k = {touchdown}"
        )
        ln.set_gid("chosen_diagonal")
        handles.append(ln)
    # Below the axes: inside, any corner hides entries of the matrix.
    key = ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.14),
        ncols=len(handles),
        fontsize=7,
        frameon=False,
    )
    key.set_gid("capability_key")
    if touchdown is None:
        ax.set_title("no feasible touchdown", color="tab:red")
    ax.set_xlabel("force sample j")
    ax.set_ylabel("position index i")
    ax.xaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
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
    return finish(fig, path)


def plot_torque_profile(
    torques: ArrayLike,
    limits: tuple[float, float],
    dt: float,
    path: str | Path | None = None,
) -> Figure:
    """Actuator torques of a stride (s, 2) against their limits (thesis 5.2.4).

    gids: ``tau_shoulder``, ``tau_knee``, ``limit_shoulder``, ``limit_knee`` (the +- lines).
    """
    require_extra("plot", "matplotlib", needed_by="plot_torque_profile")
    tau = np.asarray(torques, dtype=float)
    if tau.ndim != 2 or tau.shape[1] != 2:
        raise ShapeError(f"torques must have shape (s, 2), got {tau.shape}")
    t = np.arange(tau.shape[0]) * float(dt)
    fig = figure((6.4, 5.0))
    axes = fig.subplots(2, 1, sharex=True)
    for k, (name, ax) in enumerate(zip(("shoulder", "knee"), axes, strict=True)):
        (ln,) = ax.plot(t, tau[:, k], "o-", ms=3, label=f"tau_{name}")
        ln.set_gid(f"tau_{name}")
        lim = float(limits[k])
        lines = ax.plot([t[0], t[-1]], [lim, lim], "r--", [t[0], t[-1]], [-lim, -lim], "r--")
        for ll in lines:
            ll.set_gid(f"limit_{name}")
        lines[0].set_label(f"limit +-{lim:g} N m")
        ax.set_ylabel(f"{name} torque [N m]")
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time in stance [s]")
    axes[0].set_title("Actuator torques against their limits")
    return finish(fig, path)


def _joint_points(leg: Leg, x: float, h: float) -> np.ndarray:
    """Shoulder, then every link's distal joint, with the shoulder at ``(x, h)`` (N = links + 1)."""
    u, ok = solve_ik(leg, [x], [h])
    if not ok[0]:
        raise UnreachableStateError(f"the {leg.name} leg cannot reach x = {x} m at h = {h} m")
    chain, _ = stance_chain(leg)
    q = np.concatenate([np.zeros((1, 2)), u @ np.asarray(leg.C).T], axis=1)
    # Links 0 and 1 of the stance chain are the massless carriers at the shoulder.
    distal = [
        chain_point_terms(chain, q, None, k, chain.length[k])[0][0] for k in range(2, chain.n)
    ]
    shoulder = np.array([x, h])
    return np.vstack([shoulder, shoulder + np.array(distal)])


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
    require_extra("plot", "matplotlib", needed_by="plot_leg")
    fig, ax = fig_ax(ax)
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
    ax.set(
        xlabel="x [m]",
        ylabel="y [m]",
        title=f"{leg.name} leg at touchdown and lift-off, h = {h:.2f} m",
    )
    ax.legend(loc="best", fontsize=7)
    return finish(fig, path)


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
    require_extra("plot", "matplotlib", needed_by="plot_plan")
    f = np.asarray(forces, dtype=float)
    s = f.shape[0]
    fig = figure((11.0, 8.0))
    axes = fig.subplots(2, 2)
    if plan.capability is not None:
        plot_capability(plan.capability, plan.touchdown, x=table.x, ax=axes[0, 0])
    t = np.arange(s) * plan.dt * 1e3
    ax = axes[0, 1]
    for k, name in enumerate(("x", "y")):
        (ln,) = ax.plot(t, f[:, k], "o-", ms=3, label=f"F_b{name} demanded")
        ln.set_gid(f"force_{name}")
    ax.set(
        xlabel="time in stance [ms]",
        ylabel="body force [N]",
        title=f"demand at h = {plan.height} m, v = {plan.velocity} m/s",
    )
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
                if k == 0 and sign == 1:
                    lim.set_label("limits (|torque| = limit)")
        ax.set_ylim(-1.1, 1.1)
        ax.set_ylabel("torque / limit")
        ax.set_title("actuator torques against their limits")
        ax.legend(fontsize=7, loc="lower left")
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
    return finish(fig, path)
