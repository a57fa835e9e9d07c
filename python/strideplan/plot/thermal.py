"""Figure of the winding temperature over a run against the insulation limit (thesis 4.1)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._extras import require_extra
from .common import figure, save

if TYPE_CHECKING:
    from pathlib import Path

    from ..thermal import CurrentProfile, MotorThermal

__all__ = ["plot_limit_curve", "plot_run"]


def plot_run(
    motor: MotorThermal,
    profile: CurrentProfile,
    duration: float,
    path: str | Path,
    T_start: float | None = None,
    *,
    title: str | None = None,
    tempco_too: bool = True,
) -> Path:
    """Plot temperature over ``duration`` [s] of a repeated ``profile`` and save it to ``path``.

    The format follows the suffix (``.png``, ``.svg``, ``.pdf``). Shows the exact piecewise
    solution (ripple included), the mean-dissipation curve (eq. 4.3), optionally the model with
    the copper temperature coefficient, and the limit ``motor.T_limit``.
    """
    require_extra("plot", "matplotlib", needed_by="plot_run")
    t, T = motor.simulate_periodic(profile, duration, T_start)
    p = profile.mean_dissipation(motor.R)
    tm = np.linspace(0.0, float(t[-1]), 400)
    fig = figure((7.0, 4.0))
    ax = fig.add_subplot()
    ax.plot(t, T, lw=0.6, color="tab:red", label="winding (exact, per step)")
    ax.plot(
        tm,
        motor.step_response(tm, p, T_start),
        "--",
        color="k",
        lw=1.0,
        label=f"mean dissipation {p:.0f} W (eq. 4.3)",
    )
    if tempco_too:
        i = np.tile(profile.currents, int(np.ceil(duration / profile.duration)))[: t.size - 1]
        Tc = motor.simulate(i, profile.dt, T_start, tempco=True)  # a Python loop: keep dt coarse
        tc = profile.dt * np.arange(Tc.size)
        ax.plot(tc, Tc, lw=0.6, color="tab:orange", alpha=0.8, label="with copper tempco")
    ax.axhline(motor.T_limit, color="tab:blue", lw=1.2, label=f"limit {motor.T_limit:g} °C")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("winding temperature [°C]")
    ax.set_xlim(0.0, float(t[-1]))
    ax.set_ylim(min(float(T.min()), motor.T_ambient) - 5.0, motor.T_limit + 15.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(title or f"{motor.name or 'motor'}: RMS {profile.rms():.1f} A")
    return save(fig, path, dpi=None)


def plot_limit_curve(
    motor: MotorThermal,
    path: str | Path,
    T_starts: tuple[float, ...] = (23.6, 60.0, 100.0),
    *,
    currents: tuple[float, float] = (20.0, 120.0),
) -> Path:
    """Thermal limit curve: time to ``motor.T_limit`` [s] versus constant current [A].

    One line per starting temperature; the vertical line marks the continuous current
    ``sqrt(H theta_lim / R)`` below which the limit is never reached.
    """
    require_extra("plot", "matplotlib", needed_by="plot_limit_curve")
    i = np.linspace(currents[0], currents[1], 400)
    fig = figure((7.0, 4.0))
    ax = fig.add_subplot()
    for T0 in T_starts:
        ax.semilogy(i, motor.thermal_limit_curve(i, T0), label=f"from {T0:g} °C")
    ax.axvline(motor.continuous_current(), color="k", ls=":", lw=1.0, label="continuous current")
    ax.axvline(motor.peak_current, color="tab:red", ls="--", lw=1.0, label="demagnetisation")
    ax.set_xlabel("constant current [A]")
    ax.set_ylabel(f"time to {motor.T_limit:g} °C [s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{motor.name or 'motor'}: thermal limit curve")
    return save(fig, path, dpi=None)
