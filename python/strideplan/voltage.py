"""The bus voltage a gallop needs, over speed (thesis 4.1, 4.2.2; docs/supply.md).

For each speed the thesis's gallop (:class:`strideplan.profiles.MpcGait`: 30 kg on four legs, 2.5 Hz,
0.30 m of stance) demands a stance force profile of one leg; the planner without a supply limit
chooses its stride, and :meth:`.Plan.required_bus_voltage` gives the lowest bus voltage at which
that stride's torques can be made at its joint rates. The planner with the supply at
``bus_voltage`` (48 V by default) is run on the same demand: where it finds no stride, the bus
is too low for the gallop at that speed (a different stride may still need less than the
unlimited planner's choice, so the two are reported side by side). ``winding_temperature``
gives the windings' resistance at that temperature (:meth:`.Supply.at_winding_temperature`):
hot windings need more volts.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._extras import require_extra
from .errors import ShapeError, StrideplanError
from .outputs import write_csv
from .planner import Planner
from .profiles import MpcGait
from .summary import summary_repr
from .supply import Supply
from .tabulate import Table, tabulate

if TYPE_CHECKING:
    from .leg import Leg

__all__ = ["DEFAULT_SPEEDS", "VoltageStudy", "gallop_demand", "voltage_study", "voltage_table"]

#: Speeds of the study [m/s]: the gallop's duty factor needs v > 0.75 m/s, and above ~6 m/s its
#: stance forces leave the front leg's envelopes even without a supply limit.
DEFAULT_SPEEDS = tuple(float(v) for v in np.arange(1.0, 8.01, 0.25))


@dataclass(frozen=True, repr=False)
class VoltageStudy:
    """Rows of :func:`voltage_study` (one dict per speed) and the files written."""

    rows: list[dict[str, Any]]
    bus_voltage: float
    leg: str
    height: float
    csv_path: Path | None = None
    figure_path: Path | None = None
    #: both windings' temperature [deg C]; None: the 0.791 ohm as measured (23.6 C)
    winding_temperature: float | None = None

    def __repr__(self) -> str:
        return summary_repr(self)

    def column(self, key: str) -> np.ndarray:
        """One column as a float array."""
        return np.array([float(r[key]) for r in self.rows])


def voltage_table(leg: Leg, *, height: float = 0.45, v_max: float = 15.0) -> Table:
    """A version-2 table of ``leg`` around ``height`` (the rows 0.40-0.50 m of the shipped
    tables, same x grid) for the study: the shipped tables are version 1."""
    x = (-0.30, 0.30) if leg.name != "rear" else (-0.25, 0.25)
    heights = sorted({0.40, 0.425, 0.45, 0.475, 0.50, float(height)})
    return tabulate(leg, heights, (0.0, v_max), np.linspace(*x, 50), format_version=2)


def gallop_demand(table: Table, gait: MpcGait, height: float, velocity: float) -> np.ndarray:
    """Body-force demand (s, 2) [N] of the gallop's stance at ``velocity``: the gait's foot force
    profile plus its preload, on ``F_zf`` of the middle of the reachable stride (as
    :func:`strideplan.mpc.setup_problem` does)."""
    prof = gait.profile(table.dx, velocity)
    foot = np.array(prof.forces)
    foot[:, 1] += gait.preload
    s = foot.shape[0]
    _, valid = table.cells(height)
    ok = np.flatnonzero(valid)
    if ok.size < s:
        raise StrideplanError(f"the stance has {s} samples, more than the {ok.size} reachable")
    mid = int(ok[0] + (ok.size - s) // 2)
    return np.asarray(foot + table.f_zf(height, velocity)[mid : mid + s])


def voltage_study(
    leg: Leg,
    speeds: Sequence[float] = DEFAULT_SPEEDS,
    *,
    height: float = 0.45,
    bus_voltage: float = 48.0,
    gait: MpcGait | None = None,
    table: Table | None = None,
    figure_path: str | Path | None = None,
    csv_path: str | Path | None = None,
    winding_temperature: float | None = None,
) -> VoltageStudy:
    """Required bus voltage of the gallop's planned stride over ``speeds`` (module docstring).

    Rows: ``velocity`` [m/s], ``samples``, ``feasible`` (planner without supply), ``touchdown``,
    ``v_shoulder``, ``v_knee``, ``v_required`` [V] (``max |R i + k_e N qd|`` per actuator and
    overall; nan when infeasible), ``feasible_at_bus`` and ``touchdown_at_bus`` (the planner with
    the supply at ``bus_voltage``). ``winding_temperature`` [deg C]: both windings' (the
    resistance at it, :meth:`.Supply.thesis`); None: the 0.791 ohm as measured.

    Raises:
        ShapeError: no speeds; StrideplanError: a speed the gait or table cannot take;
        SupplyInputError: a winding temperature outside -50..155 C.
    """
    if figure_path is not None:
        require_extra("plot", "matplotlib", needed_by="the figure of voltage_study")
    sp = [float(v) for v in speeds]
    if not sp:
        raise ShapeError("give at least one speed")
    sup = Supply.thesis(leg, bus_voltage, winding_temperature=winding_temperature)
    g = gait if gait is not None else MpcGait()
    tab = table if table is not None else voltage_table(leg, height=height, v_max=max(sp))
    n = max(g.profile(tab.dx, v).forces.shape[0] for v in sp)
    plain = Planner(tab, max_samples=n)
    limited = Planner(tab, max_samples=n, supply=sup)
    rows: list[dict[str, Any]] = []
    for v in sp:
        demand = gallop_demand(tab, g, height, v)
        plan = plain.plan(demand, height=height, velocity=v, capability=False)
        at_bus = limited.plan(demand, height=height, velocity=v, capability=False)
        vs = vk = vr = float("nan")
        if plan.feasible:
            assert plan.torques is not None
            rates = plan.joint_rates()
            volts = np.abs(sup.voltages(plan.torques, rates)).max(axis=0)
            vs, vk = float(volts[0]), float(volts[1])
            vr = plan.required_bus_voltage(sup)
        rows.append(
            {
                "velocity": v,
                "samples": int(demand.shape[0]),
                "feasible": bool(plan.feasible),
                "touchdown": -1 if plan.touchdown is None else int(plan.touchdown),
                "v_shoulder": vs,
                "v_knee": vk,
                "v_required": vr,
                "feasible_at_bus": bool(at_bus.feasible),
                "touchdown_at_bus": -1 if at_bus.touchdown is None else int(at_bus.touchdown),
            }
        )
    temp = None if winding_temperature is None else float(winding_temperature)
    study = VoltageStudy(
        rows, float(bus_voltage), leg.name, float(height), winding_temperature=temp
    )
    out_csv = write_csv(rows, csv_path) if csv_path is not None else None
    out_fig = None
    if figure_path is not None:
        from .plot.supply import plot_voltage_study

        out_fig = plot_voltage_study(study, figure_path)
    return VoltageStudy(rows, float(bus_voltage), leg.name, float(height), out_csv, out_fig, temp)
