"""Figure of a closed-loop run in MuJoCo (:func:`strideplan.sim.simulate`).

Panels: the trunk's forward speed against the commanded speed; for each of the four motors its
commanded and applied torque inside the interval the motor could give at each control tick (the
current limit and the bus voltage at the present joint rate allow,
:func:`strideplan.supply.torque_interval`, thesis 4.2.2: where the command leaves the band the
motor saturates); the foot placements, the
touchdown foot's x relative to its shoulder at each touchdown, per leg (the stance starts with
the foot ahead of the shoulder, docs/design.md "Conventions").
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._extras import require_extra
from .common import check_figure_path, figure, save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["JOINTS", "plot_closed_loop"]

#: The motors in the order of a run's torque columns.
JOINTS = ("front_shoulder", "front_knee", "rear_shoulder", "rear_knee")
_LEG_COLORS = {"front": "tab:blue", "rear": "tab:orange"}


def plot_closed_loop(result: Any, path: str | Path | None = None, *, dpi: int = 90) -> Figure:
    """Speed, the four motors' torques within their intervals, and the foot placements of
    ``result`` (a :class:`strideplan.sim.SimResult`), over time.

    Artists carry gids: ``speed`` and ``command`` (the speed panel), ``tau_cmd_<joint>``,
    ``tau_applied_<joint>``, ``interval_<joint>`` (the torque panels, joints of
    :data:`~strideplan.plot.closedloop.JOINTS`),
    ``touchdown_<leg>`` (the foot placements), ``fell`` (the time of the fall, when it fell).
    Saved to ``path`` (.png, .svg or .pdf) when given, the path checked before drawing; the
    figure is 10 x 10 inches (900 x 900 pixels at the default ``dpi``).
    """
    require_extra("plot", "matplotlib", needed_by="plot_closed_loop")
    target = None if path is None else check_figure_path(path)
    t = np.asarray(result.t, dtype=float)
    fig = figure((10.0, 10.0))
    axes = fig.subplot_mosaic(
        [["speed", "speed"], [JOINTS[0], JOINTS[1]], [JOINTS[2], JOINTS[3]], ["feet", "feet"]],
        sharex=True,
    )
    ax = axes["speed"]
    (ln,) = ax.plot(t, np.asarray(result.vx, dtype=float), color="tab:blue", lw=1.0, label="trunk")
    ln.set_gid("speed")
    (ln,) = ax.plot(
        t, np.asarray(result.command_speed, dtype=float), "k--", lw=1.0, label="command"
    )
    ln.set_gid("command")
    if result.fell and result.fell_at is not None:
        ax.axvline(float(result.fell_at), color="tab:red", lw=1.0, label="fell").set_gid("fell")
    ax.set_ylabel("forward speed [m/s]", fontsize=8)
    ax.set_title(
        f"{result.controller}: command {result.speed:g} m/s, bus "
        f"{_voltage(result.bus_voltage)}, mean {result.mean_speed:.2f} m/s"
        + (
            f", fell at {result.fell_at:.2f} s"
            if result.fell and result.fell_at is not None
            else ""
        ),
        fontsize=9,
    )
    ax.legend(fontsize=7, loc="lower right")
    cmd = np.asarray(result.tau_cmd, dtype=float)
    applied = np.asarray(result.tau_applied, dtype=float)
    lo = np.asarray(result.tau_lo, dtype=float)
    hi = np.asarray(result.tau_hi, dtype=float)
    for j, joint in enumerate(JOINTS):
        ax = axes[joint]
        band = ax.fill_between(
            t, lo[:, j], hi[:, j], color="0.85", lw=0, step="post", label="motor interval"
        )
        band.set_gid(f"interval_{joint}")
        (ln,) = ax.plot(t, cmd[:, j], color="tab:red", lw=0.8, label="commanded")
        ln.set_gid(f"tau_cmd_{joint}")
        (ln,) = ax.plot(t, applied[:, j], color="k", lw=0.8, label="applied")
        ln.set_gid(f"tau_applied_{joint}")
        ax.set_title(joint.replace("_", " "), fontsize=9)
        ax.set_ylabel("torque [N m]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[JOINTS[0]].legend(fontsize=6, loc="upper right")
    ax = axes["feet"]
    for leg, color in _LEG_COLORS.items():
        td = [
            (float(ti), float(foot) - float(sh))
            for ti, lg, foot, sh in result.touchdowns
            if lg == leg
        ]
        when = [ti for ti, _ in td]
        rel = [r for _, r in td]
        (ln,) = ax.plot(when, rel, "o", ms=3, color=color, label=f"{leg} leg")
        ln.set_gid(f"touchdown_{leg}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("foot x - shoulder x\nat touchdown [m]", fontsize=8)
    ax.set_xlabel("time [s]", fontsize=8)
    ax.legend(fontsize=7, loc="lower right")
    for a in axes.values():
        a.tick_params(labelsize=7)
    if target is not None:
        save(fig, target, dpi)
    return fig


def _voltage(volts: float) -> str:
    """A bus voltage for a title: ``48 V`` or ``unlimited``."""
    return f"{volts:g} V" if np.isfinite(volts) else "unlimited"
