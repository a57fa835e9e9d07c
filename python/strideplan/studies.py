"""Leg design studies: shoulder height, speed, and two designs side by side (thesis 4.2.2, 5.1).

* :func:`height_sweep` (figs 4-10..4-13): the along-stride envelopes at shoulder heights
  0.35..0.50 m; "a higher stride height reduces the range of angles through which the leg may
  sweep ... the cone of available body forces narrows".
* :func:`speed_sweep` (figs 4-14..4-17 and 5.1): the along-stride envelopes at 45 cm for speeds
  2..15 m/s, and the workspace force map's metrics; "as speed is increased the body force production
  cone rotates ... the capacity to produce propulsive forces is reduced".
* :func:`compare_designs`: the change in propulsive area and maximum-speed estimate between two
  designs; :func:`lengthen_link`, :func:`add_point_mass` and :func:`regear_knee` make the usual
  variants (+1 cm on a link, +100 g near the foot, another gear ratio).

Each returns a :class:`Study` (rows of metrics, the figure) and writes a CSV and the figure when
given paths. Each reports its steps as ``progress`` asks (:mod:`strideplan.progress`: a bar on
stderr by default, ``progress=False`` for none, or a callable ``progress(done, total)``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._extras import require_extra
from .errors import InvalidLegError, as_positive
from .forcemap import (
    DEFAULT_GRID,
    DEFAULT_HEIGHT,
    DEFAULT_VELOCITY,
    ForceMap,
    cone_spread,
    force_map,
    fx_extent,
    max_speed,
    stride_map,
    workspace_states,
)
from .leg import Leg, Link
from .outputs import write_csv
from .plot.common import figure, finish
from .plot.envelope import (
    MAX_OUTLINES,
    STRIDE_CMAP,
    count_key,
    count_legend,
    plot_stride_envelopes,
)
from .progress import ProgressArg, track
from .stance import stride_states
from .thermal import KNEE_GEAR_RATIO

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "Study",
    "add_point_mass",
    "compare_designs",
    "comparison_rows",
    "height_sweep",
    "lengthen_link",
    "regear_knee",
    "speed_sweep",
]

#: Thesis 4.2.2 heights [m] (figs 4-10..4-13) and speeds [m/s] (figs 4-14..4-17).
HEIGHTS = (0.35, 0.40, 0.45, 0.50)
SPEEDS = (2.0, 5.0, 10.0, 15.0)
#: Vertical force [N] at which the along-stride fore-aft range is reported.
FY_REF = 500.0
#: Knee gear ratio of the seed front leg (HT05001 through a 5.8:1 planetary).
SEED_KNEE_RATIO = KNEE_GEAR_RATIO


@dataclass(repr=False)
class Study:
    """Result of a study: one metrics dict per row, the figure, and the files written."""

    rows: list[dict[str, Any]]
    figure: Figure
    maps: list[ForceMap] = field(default_factory=list)
    csv_path: Path | None = None
    figure_path: Path | None = None

    def __repr__(self) -> str:
        names = [str(r.get("design", r.get("height", r.get("velocity", "")))) for r in self.rows]
        shown = ", ".join(names[:6]) + (", ..." if len(names) > 6 else "")
        files = [str(p) for p in (self.csv_path, self.figure_path) if p is not None]
        return (
            f"Study(rows={len(self.rows)} [{shown}], maps={len(self.maps)}, "
            f"files={files or 'none'})"
        )


def _save(study: Study, figure_path: str | Path | None, csv_path: str | Path | None) -> Study:
    if csv_path is not None:
        study.csv_path = write_csv(study.rows, csv_path)
    if figure_path is not None:
        finish(study.figure, figure_path)
        study.figure_path = Path(figure_path)
    return study


def _stride_row(fm: ForceMap) -> dict[str, float]:
    envs = fm.envelopes()
    lo, hi = fx_extent(envs, FY_REF)
    return {
        "stride_length": float(fm.shoulder[-1, 0] - fm.shoulder[0, 0]),
        "n_states": float(fm.n_configs),
        "cone_spread_deg": math.degrees(cone_spread(envs)),
        f"fx_min_at_{FY_REF:g}N": lo,
        f"fx_max_at_{FY_REF:g}N": hi,
        "stride_envelope_area": fm.envelope_area,
        "stride_propulsive_area": fm.propulsive_area,
        "stride_Fby_max": fm.Fby_max,
        "stride_vertical_impulse": fm.vertical_impulse,
    }


def _panels(n: int, extra: int = 0) -> tuple[Figure, list[Any]]:
    cols = min(math.ceil(math.sqrt(n + extra)), 3)
    rows = math.ceil((n + extra) / cols)
    fig = figure((4.6 * cols, 3.8 * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel().tolist()
    for ax in axes[n + extra :]:
        ax.set_visible(False)
    return fig, axes


def _share_limits(axes: Sequence[Any]) -> None:
    """One force scale for every envelope panel, so the cones compare at a glance."""
    xs = np.array([ax.get_xlim() for ax in axes])
    ys = np.array([ax.get_ylim() for ax in axes])
    for ax in axes:
        ax.set_xlim(xs[:, 0].min(), xs[:, 1].max())
        ax.set_ylim(ys[:, 0].min(), ys[:, 1].max())


def _stride_keys(fig: Figure, axes: Sequence[Any], n: int, x_range: tuple[float, float]) -> None:
    """The keys the stride panels share: one colour bar of shoulder x, one key of the greys."""
    import matplotlib as mpl
    from matplotlib import cm, colors

    sm = cm.ScalarMappable(norm=colors.Normalize(*x_range), cmap=mpl.colormaps[STRIDE_CMAP])
    cb = fig.colorbar(sm, ax=list(axes), label="shoulder x of the outlines [m]", shrink=0.8)
    cb.ax.set_gid("stride_colorbar")
    key = count_legend(
        fig,
        count_key(n)[2],
        f"grey: states reaching the force (of {n}); lines: {min(n, MAX_OUTLINES)} states' "
        "envelopes",
        loc="outside lower center",
    )
    key.set_gid("stride_counts_key")


def height_sweep(
    leg: Leg,
    heights: Sequence[float] = HEIGHTS,
    *,
    velocity: float = DEFAULT_VELOCITY,
    n: int = 50,
    figure_path: str | Path | None = None,
    csv_path: str | Path | None = None,
    progress: ProgressArg = True,
) -> Study:
    """Shoulder-height sweep (thesis 4.2.2, figs 4-10..4-13): for each height, the ``n`` states of
    a stride at ``velocity`` (default :data:`~strideplan.forcemap.DEFAULT_VELOCITY`, 5 m/s; the
    thesis does not state the speed of this study),
    their envelope outlines and weighted counts, one panel per height; rows hold the stride length,
    the cone's angular spread (:func:`~strideplan.forcemap.cone_spread`), the fore-aft range at
    ``F_by = 500 N``, and the along-stride areas, ``F_by,max`` and impulse estimate."""
    require_extra("plot", "matplotlib", needed_by="height_sweep (its figure)")
    fig, axes = _panels(len(heights))
    strides = {float(h): stride_states(leg, h, n) for h in heights}
    x_range = (
        min(float(sh[0, 0]) for sh in strides.values()),
        max(float(sh[-1, 0]) for sh in strides.values()),
    )
    rows, maps = [], []
    for ax, h in zip(axes, track(heights, progress, "height sweep", "height"), strict=False):
        sh = strides[float(h)]
        fm = stride_map(leg, h, velocity, n=n, shoulder=sh)
        maps.append(fm)
        rows.append({"height": float(h), "velocity": float(velocity)} | _stride_row(fm))
        plot_stride_envelopes(
            leg, h, velocity, n=n, ax=ax, shoulder=sh, colorbar=False, x_range=x_range
        )
        ax.set_title(f"h = {h:.2f} m  (spread {rows[-1]['cone_spread_deg']:.0f} deg)", fontsize=9)
        ax.set_gid(f"height_{h:.3f}")
    _share_limits(axes[: len(heights)])
    _stride_keys(fig, axes[: len(heights)], n, x_range)
    fig.suptitle(f"{leg.name} leg: body forces along a stride, v = {velocity:g} m/s")
    return _save(Study(rows, fig, maps), figure_path, csv_path)


def speed_sweep(
    leg: Leg,
    velocities: Sequence[float] = SPEEDS,
    *,
    height: float = DEFAULT_HEIGHT,
    n: int = 50,
    n_configs: int = 400,
    grid: tuple[int, int] = DEFAULT_GRID,
    figure_path: str | Path | None = None,
    csv_path: str | Path | None = None,
    progress: ProgressArg = True,
) -> Study:
    """Speed sweep (thesis 4.2.2 figs 4-14..4-17 at 45 cm, and 5.1): per speed, the along-stride
    envelopes at ``height`` (one panel each) and the workspace force map's envelope area,
    propulsive area, ``F_by,max`` and vertical impulse; a last panel plots the propulsive areas
    against speed with the force map's maximum-speed estimate
    (:func:`~strideplan.forcemap.max_speed`, row ``max_speed_estimate``) and, beside it, the
    planner's top speed for the default gait at ``height`` with the leg's peak torques
    (:func:`~strideplan.topspeed.planner_top_speed`, row ``planner_top_speed``): the force map
    counts any forward force, however little it supports the body, so it overstates the speed
    (docs/top-speed.md)."""
    require_extra("plot", "matplotlib", needed_by="speed_sweep (its figure)")
    fig, axes = _panels(len(velocities), extra=1)
    _, ws = workspace_states(leg, n_configs)
    sh = stride_states(leg, height, n)
    rows, maps = [], []
    for ax, v in zip(axes, track(velocities, progress, "speed sweep", "speed"), strict=False):
        fm = force_map(leg, v, grid=grid, shoulder=ws, height=height)
        st = stride_map(leg, height, v, n=n, grid=grid, shoulder=sh)
        maps.append(fm)
        row = {"velocity": float(v), "height": float(height)}
        row |= {k: val for k, val in fm.metrics().items() if k != "velocity"}
        row |= _stride_row(st)
        rows.append(row)
        plot_stride_envelopes(leg, height, v, n=n, ax=ax, shoulder=sh, colorbar=False)
        ax.set_title(f"v = {v:g} m/s", fontsize=9)
        ax.set_gid(f"speed_{v:g}")
    _share_limits(axes[: len(velocities)])
    _stride_keys(fig, axes[: len(velocities)], n, (float(sh[0, 0]), float(sh[-1, 0])))
    vmax = max_speed(leg, shoulder=ws)
    top = _planner_top_speed(leg, height)
    for r in rows:
        r["max_speed_estimate"] = vmax
        r["planner_top_speed"] = top.speed
    ax = axes[len(velocities)]
    vs = [r["velocity"] for r in rows]
    mega = 1e-6  # areas in 10^6 N^2: no offset label over the title
    (l1,) = ax.plot(vs, [mega * r["propulsive_area"] for r in rows], "o-", label="workspace")
    l1.set_gid("propulsive_area_workspace")
    (l2,) = ax.plot(
        vs,
        [mega * r["stride_propulsive_area"] for r in rows],
        "s-",
        label=f"stride at h = {height:.2f} m",
    )
    l2.set_gid("propulsive_area_stride")
    if np.isfinite(vmax):
        vl = ax.axvline(
            vmax,
            color="tab:red",
            ls="--",
            label=f"force map: propulsive area ends at {vmax:.1f} m/s\n"
            "(any forward force counts: an upper bound)",
        )
        vl.set_gid("max_speed")
    at_most = "at least " if top.limited_by_table else ""
    pl = ax.axvline(
        top.speed,
        color="tab:green",
        ls="-",
        lw=1.5,
        label=f"planner's top speed {at_most}{top.speed:.1f} m/s\n"
        f"(gallop stance carrying the body's weight, h = {height:.2f} m)",
    )
    pl.set_gid("planner_top_speed")
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("propulsive area [$10^6$ N$^2$]")
    ax.set_title("propulsive area (F_bx > 0, F_by > 0) and top speeds", fontsize=9)
    if len(axes) > len(velocities) + 1:  # a free panel beside it: the key there, off the data
        spare = axes[len(velocities) + 1]
        spare.set_visible(True)
        spare.set_axis_off()
        spare.legend(*ax.get_legend_handles_labels(), fontsize=8, loc="center left")
    else:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    fig.suptitle(f"{leg.name} leg: speed sweep")
    return _save(Study(rows, fig, maps), figure_path, csv_path)


def _planner_top_speed(leg: Leg, height: float) -> Any:
    """The planner's top speed of ``leg`` at ``height``: its peak torques, the default gait
    (:func:`strideplan.topspeed.planner_top_speed`, docs/top-speed.md)."""
    from .topspeed import peak_torque_planner, planner_top_speed

    table, planner = peak_torque_planner(leg, height=height)
    return planner_top_speed(table, planner, height=height)


# ---------------------------------------------------------------------------- design variants
def lengthen_link(leg: Leg, index: int, delta: float) -> Leg:
    """``leg`` with link ``index`` longer by ``delta`` [m]: same mass, the COM at the same
    fraction of the length, inertia scaled by ``(L'/L)^2`` (a uniformly stretched link)."""
    links = list(leg.links)
    lk = links[index]
    new_len = lk.length + float(delta)
    if new_len <= 0:
        raise InvalidLegError(f"link {lk.name!r} would have length {new_len} m")
    s = new_len / lk.length
    links[index] = Link(
        lk.name, new_len, lk.com * s, lk.mass, lk.inertia * s * s, lk.joint, lk.axis_angle
    )
    return leg.replace(links=links, name=f"{leg.name} {lk.name}{delta * 100:+g}cm")


def add_point_mass(leg: Leg, mass: float, *, link: int = -1, at: float | None = None) -> Leg:
    """``leg`` with a point mass [kg] on link ``link`` (default the distal one) at distance ``at``
    [m] from its proximal joint (default 90 % of its length: near the foot). The link's mass,
    COM and inertia about the new COM are combined exactly (parallel axis theorem)."""
    links = list(leg.links)
    idx = link % len(links)
    lk = links[idx]
    r = 0.9 * lk.length if at is None else float(at)
    if not 0 <= r <= lk.length or mass < 0:
        raise InvalidLegError(f"point mass {mass} kg at {r} m does not fit link {lk.name!r}")
    m = lk.mass + mass
    com = (lk.mass * lk.com + mass * r) / m
    inertia = lk.inertia + lk.mass * (lk.com - com) ** 2 + mass * (r - com) ** 2
    links[idx] = Link(lk.name, lk.length, com, m, inertia, lk.joint, lk.axis_angle)
    return leg.replace(links=links, name=f"{leg.name} +{mass * 1000:g}g@{lk.name}")


def regear_knee(leg: Leg, ratio: float, *, base_ratio: float = SEED_KNEE_RATIO) -> Leg:
    """``leg`` with the knee drive's gear ratio changed from ``base_ratio`` to ``ratio``: the knee
    torque limit scales by ``ratio / base_ratio`` and its reflected drive inertia by the square
    (same motor; thesis 4.1: 23.2 N m through 5.8:1)."""
    k = as_positive(ratio, "gear ratio", InvalidLegError) / as_positive(
        base_ratio, "base_ratio", InvalidLegError
    )
    ts, tk = leg.torque_limits
    d1, d2 = leg.drive_inertia
    return leg.replace(
        torque_limits=(ts, tk * k),
        drive_inertia=(d1, d2 * k * k),
        name=f"{leg.name} knee {ratio:g}:1",
    )


def comparison_rows(
    a: Mapping[str, float], b: Mapping[str, float], labels: tuple[str, str]
) -> list[dict[str, Any]]:
    """The rows of a design comparison: ``{"design": label} | metrics`` of designs A and B, then
    the change ``B - A`` and the relative change ``(B - A) / A`` of every metric (NaN where A's
    value is 0 or not finite). The rows of :func:`compare_designs` and of
    :meth:`strideplan.sweep.SweepResults.compare`; ``a`` and ``b`` have the same keys."""
    rows: list[dict[str, Any]] = [
        {"design": label} | dict(metrics) for label, metrics in zip(labels, (a, b), strict=True)
    ]
    delta: dict[str, Any] = {"design": "change (B - A)"}
    rel: dict[str, Any] = {"design": "relative change"}
    for key, va in a.items():
        vb = b[key]
        delta[key] = vb - va
        rel[key] = (vb - va) / va if va != 0 and np.isfinite(va) else math.nan
    return [*rows, delta, rel]


def compare_designs(
    leg_a: Leg,
    leg_b: Leg,
    *,
    velocity: float = DEFAULT_VELOCITY,
    labels: tuple[str, str] | None = None,
    n_configs: int = 400,
    grid: tuple[int, int] = DEFAULT_GRID,
    figure_path: str | Path | None = None,
    csv_path: str | Path | None = None,
    progress: ProgressArg = True,
) -> Study:
    """Two designs side by side (thesis 5.1: "a quantitative metric for comparing and evaluating
    leg designs"): both weighted force maps at ``velocity`` on one common grid, their metrics and
    maximum-speed estimates, and a row of changes (B - A, absolute and relative). The figure
    overlays both envelope boundaries and bars the relative changes. ``velocity`` and ``grid``
    default to :func:`~strideplan.forcemap.force_map`'s; the common grid spans both designs'
    envelopes, so a design's areas can differ from those of its own ``force_map`` by the grid's
    resolution (0.1 % for +100 g near the foot): ``study.maps`` holds the maps the rows are from."""
    require_extra("plot", "matplotlib", needed_by="compare_designs (its figure)")
    la, lb = labels or (leg_a.name, leg_b.name)
    ws = [workspace_states(leg, n_configs)[1] for leg in (leg_a, leg_b)]
    first = [
        force_map(leg, velocity, grid=(60, 60), shoulder=w)
        for leg, w in zip((leg_a, leg_b), ws, strict=True)
    ]
    fx_range = (min(m.fx[0] for m in first), max(m.fx[-1] for m in first))
    fy_range = (min(m.fy[0] for m in first), max(m.fy[-1] for m in first))
    maps: list[ForceMap] = []
    metrics: list[dict[str, float]] = []
    for leg, w in track([(leg_a, ws[0]), (leg_b, ws[1])], progress, "compare", "design"):
        fm = force_map(leg, velocity, grid=grid, fx_range=fx_range, fy_range=fy_range, shoulder=w)
        maps.append(fm)
        metrics.append(fm.metrics() | {"max_speed_estimate": max_speed(leg, shoulder=w)})
    rows = comparison_rows(metrics[0], metrics[1], (la, lb))
    rel = rows[3]

    fig = figure((16.0, 4.8))
    fig.get_layout_engine().set(wspace=0.06)  # type: ignore[call-arg, union-attr]
    ax0, axd, ax1 = fig.subplots(1, 3, width_ratios=(1.2, 1.3, 0.9))
    for fm, label, color, gid in (
        (maps[0], la, "tab:blue", "design_a"),
        (maps[1], lb, "tab:red", "design_b"),
    ):
        cs = ax0.contour(fm.fx, fm.fy, fm.counts, levels=[0.5], colors=color, linewidths=1.0)
        cs.set_gid(f"{gid}_boundary")
        (proxy,) = ax0.plot([], [], color=color, label=label)
        proxy.set_gid(f"{gid}_legend")
    ax0.axvline(0.0, color="k", ls="--", lw=0.8, label="F_bx = 0")
    ax0.set_xlabel("F_bx [N]")
    ax0.set_ylabel("F_by [N]")
    ax0.set_title(f"force envelopes at v = {velocity:g} m/s", fontsize=10)
    ax0.legend(fontsize=8)
    _difference_map(fig, axd, maps[0], maps[1])
    keys = ["propulsive_area", "envelope_area", "Fby_max", "max_speed_estimate"]
    vals = [100 * rel[k] if np.isfinite(rel[k]) else 0.0 for k in keys]
    bars = ax1.bar(
        range(len(keys)), vals, color=["tab:green" if v >= 0 else "tab:red" for v in vals]
    )
    for i, (b, v) in enumerate(zip(bars, vals, strict=True)):
        b.set_gid(f"change_{keys[i]}")
        ax1.annotate(
            f"{v:+.2f}%",
            (b.get_x() + b.get_width() / 2, v),
            ha="center",
            va="bottom" if v >= 0 else "top",
            fontsize=8,
        )
    ax1.axhline(0.0, color="k", lw=0.8)
    ax1.set_xticks(
        range(len(keys)),
        ["propulsive\narea", "envelope\narea", "F_by,max", "max speed\nestimate"],
        fontsize=8,
    )
    ax1.set_ylabel("change of B vs A [%]")
    ax1.set_title("relative change of the metrics", fontsize=10)
    fig.suptitle(f"A: {la}  vs  B: {lb}")
    for ax in (ax0, axd):
        _force_ticks(ax)
    return _save(Study(rows, fig, maps), figure_path, csv_path)


def _force_ticks(ax: Any) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))


def _difference_map(fig: Figure, ax: Any, a: ForceMap, b: ForceMap) -> None:
    """Configurations of B minus those of A per body force, on their common grid, with the
    forces only one design reaches outlined; a diverging map centred on no change."""
    from matplotlib.colors import TwoSlopeNorm

    diff = b.counts.astype(np.int64) - a.counts.astype(np.int64)
    # The scale of the typical change (a few cells change a lot where a boundary moves): the
    # 95th percentile of the changed cells, larger ones drawn at the colour bar's ends.
    changed = np.abs(diff[diff != 0])
    lim = max(1, int(np.ceil(np.percentile(changed, 95)))) if changed.size else 1
    hx, hy = 0.5 * (a.fx[1] - a.fx[0]), 0.5 * (a.fy[1] - a.fy[0])
    extent = (a.fx[0] - hx, a.fx[-1] + hx, a.fy[0] - hy, a.fy[-1] + hy)
    shown = np.ma.masked_where((a.counts == 0) & (b.counts == 0), diff)
    im = ax.imshow(
        shown,
        cmap="RdBu_r",
        norm=TwoSlopeNorm(vcenter=0.0, vmin=-lim, vmax=lim),
        origin="lower",
        extent=extent,
        aspect="auto",
        interpolation="nearest",
    )
    im.set_gid("difference_map")
    cb = fig.colorbar(im, ax=ax, label="configurations B - A", extend="both")
    cb.ax.set_gid("difference_colorbar")
    only_b = (b.counts > 0) & (a.counts == 0)
    only_a = (a.counts > 0) & (b.counts == 0)
    for mask, color, what, gid in (
        (only_b, "tab:red", f"only B ({only_b.sum()} cells)", "only_b"),
        (only_a, "tab:blue", f"only A ({only_a.sum()} cells)", "only_a"),
    ):
        if mask.any() and not mask.all():
            cs = ax.contour(
                a.fx, a.fy, mask.astype(float), levels=[0.5], colors=color, linewidths=0.8
            )
            cs.set_gid(f"{gid}_outline")
        (proxy,) = ax.plot([], [], color=color, lw=0.8, label=what)
        proxy.set_gid(f"{gid}_legend")
    ax.axvline(0.0, color="k", ls="--", lw=0.8)
    ax.set_xlabel("F_bx [N]")
    ax.set_ylabel("F_by [N]")
    ax.set_title("difference map (B - A)", fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
