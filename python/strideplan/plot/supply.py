"""Figure of the bus voltage a gallop needs over speed, against the supply (thesis 4.1, 4.2.2)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._extras import require_extra
from .common import figure, save

if TYPE_CHECKING:
    from pathlib import Path

    from ..voltage import VoltageStudy

__all__ = ["plot_voltage_study"]


def _title(study: VoltageStudy) -> str:
    """The figure's title: leg, height and the windings' temperature the resistances hold at."""
    from ..supply import REFERENCE_TEMPERATURE

    temp = study.winding_temperature
    windings = (
        f"windings at {REFERENCE_TEMPERATURE:g} C (the thesis's resistance)"
        if temp is None
        else f"windings at {temp:g} C"
    )
    return (
        f"{study.leg} leg, gallop at h = {study.height:g} m, {windings}:\n"
        "bus voltage the planned stride needs"
    )


def plot_voltage_study(study: VoltageStudy, path: str | Path) -> Path:
    """Plot the required bus voltage per actuator and overall over speed, the bus voltage as a
    line, and the speeds where the supply-limited planner finds no stride; save to ``path``
    (``.png``, ``.svg``, ``.pdf``) and return it."""
    require_extra("plot", "matplotlib", needed_by="plot_voltage_study")
    v = study.column("velocity")
    fig = figure((7.0, 4.2))
    ax = fig.add_subplot()
    ax.plot(v, study.column("v_required"), "-", lw=4, alpha=0.3, color="k", label="required (max)")
    ax.plot(v, study.column("v_shoulder"), "--o", ms=3, color="tab:blue", label="shoulder")
    ax.plot(v, study.column("v_knee"), "--o", ms=3, color="tab:orange", label="knee")
    ax.axhline(study.bus_voltage, color="tab:red", lw=1.2, label=f"{study.bus_voltage:g} V bus")
    none = ~np.array([bool(r["feasible"]) for r in study.rows])
    if none.any():
        ax.plot(
            v[none],
            np.zeros(int(none.sum())),
            "s",
            color="0.5",
            ms=5,
            clip_on=False,
            label="no stride even without a supply limit",
        )
    bad = ~np.array([bool(r["feasible_at_bus"]) for r in study.rows]) & ~none
    if bad.any():
        ax.plot(
            v[bad],
            np.full(int(bad.sum()), study.bus_voltage),
            "x",
            color="tab:red",
            ms=7,
            label=f"no stride at {study.bus_voltage:g} V",
        )
    ax.set_xlabel("forward speed v [m/s]")
    ax.set_ylabel("voltage |R i + k_e N qd| [V]")
    ax.set_title(_title(study), fontsize=10)
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    return save(fig, path)
