"""The closed-loop results of docs/closed-loop.md and the README, from one script.

* ``closed_loop_ramp.md``: one speed ramp per controller variant, at a 48 V bus and with an
  unlimited supply, each one run of the command line::

      strideplan simulate --controller C --speed 2 --ramp 1 --seconds 60 --bus-voltage U --json

  (hold 2 m/s for 4 s, rise at 1 m/s^2 by 0.5 m/s, hold each level 4 s, until a fall or 60 s).
  The torque, saturation and transport figures are those of the highest held level's hold.
* ``closed_loop_runs.md``: each variant 10 s at 1, 2 and 3 m/s at 48 V and unlimited.
* ``closed_loop_robust.md``: each variant 3 s at 2 m/s (48 V) with the trunk 10 % lighter and
  heavier and with a 2 cm step down 1 m after the start (the controller is not told).
* ``closed_loop.json``: every run's JSON (:meth:`strideplan.sim.SimResult.to_dict`).
* ``closed_loop_sdfe_2ms.png``: ``strideplan simulate --controller sdfe --speed 2 --seconds 3
  --plot ...``.

Run from the repository root (about ten minutes on one core)::

    python docs/figures/closed_loop.py
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

from strideplan import sim

HERE = Path(__file__).resolve().parent
CONTROLLERS = ("box", "sdfe-raibert", "sdfe")
SUPPLIES = (("48", 48.0, "48 V"), ("inf", math.inf, "unlimited"))
RAMP = ("--speed", "2", "--ramp", "1", "--seconds", "60", "--seed", "0", "--json", "--no-progress")
CLI = (sys.executable, "-m", "strideplan", "simulate")


def ramp(controller: str, bus: str) -> dict[str, Any]:
    """One ramp through the command line; its JSON (exit 1 is a fall, still a result)."""
    args = [*CLI, "--controller", controller, "--bus-voltage", bus, *RAMP]
    done = subprocess.run(args, capture_output=True, text=True, check=False)
    if done.returncode not in (0, 1):
        raise SystemExit(f"{controller} at {bus} V: exit {done.returncode}: {done.stderr.strip()}")
    result: dict[str, Any] = json.loads(done.stdout)
    return result


def ramp_row(r: dict[str, Any], supply: str) -> str:
    """Held speed, fall time, and the highest held level's torque ratios, saturation and CoT."""
    held = [lv for lv in r["levels"] if lv["held"]]
    top = max(held, key=lambda lv: lv["level"]) if held else None
    fell = f"{r['fell_at']:.1f} s" if r["fell"] else "no"
    figures = (
        f"{top['stance_torque_ratio']:.2f} | {top['max_torque_ratio']:.2f} | "
        f"{100 * top['saturated_share']:.0f} % | {top['cost_of_transport']:.2f}"
        if top
        else "- | - | - | -"
    )
    return (
        f"| `{r['controller']}` | {supply} | {r['max_speed_held']:.1f} | {fell} | {figures} | "
        f"{r['max_voltage']:.0f} | {r['max_winding_temp']:.0f} |"
    )


def run_row(r: sim.SimResult, supply: str) -> str:
    """A constant-speed run: fell, mean speed, torque ratios, saturation, CoT, counters."""
    d = r.to_dict()
    c = d["counters"]
    return (
        f"| `{r.controller}` | {supply} | {r.speed:g} | {'yes' if r.fell else 'no'} | "
        f"{r.mean_speed:.3f} | {max(d['stance_torque_ratio'].values()):.2f} | "
        f"{max(d['max_torque_ratio'].values()):.2f} | {100 * r.saturated_share:.0f} % | "
        f"{r.cost_of_transport:.2f} | {r.max_voltage:.0f} | {r.max_winding_temp:.0f} | "
        f"{c['planner_fallbacks']} / {c['plans']} | {c['mpc_fallbacks']} | "
        f"{c['torque_map_fallbacks']} |"
    )


def main() -> None:
    """Run everything and write the tables, the JSON and the figure."""
    out: dict[str, Any] = {"ramp": [], "runs": [], "robust": []}
    ramp_lines = [
        (
            "| variant | supply | highest held speed [m/s] | fell | max torque ratio, stance | "
            "max torque ratio, whole | saturated ticks | cost of transport | max voltage [V] | "
            "max winding temp. [C] |"
        ),
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for bus, _, supply in SUPPLIES:
        for controller in CONTROLLERS:
            r = ramp(controller, bus)
            out["ramp"].append(r)
            ramp_lines.append(ramp_row(r, supply))
            print(ramp_lines[-1], flush=True)
    run_lines = [
        (
            "| variant | supply | speed [m/s] | fell | mean speed [m/s] | max torque ratio, stance | "
            "max torque ratio, whole | saturated ticks | cost of transport | max voltage [V] | "
            "max winding temp. [C] | planner fallbacks / plans | MPC fallbacks | torque-map "
            "fallbacks |"
        ),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, volts, supply in SUPPLIES:
        for controller in CONTROLLERS:
            for speed in (1.0, 2.0, 3.0):
                r = sim.simulate(controller, speed, 10.0, bus_voltage=volts)
                out["runs"].append(r.to_dict())
                run_lines.append(run_row(r, supply))
                print(run_lines[-1], flush=True)
    robust_lines = [
        "| variant | case | fell | mean speed [m/s] | max torque ratio, stance | saturated ticks |",
        "|---|---|---|---|---|---|",
    ]
    mass = sim.RobotSpec.thesis().body_mass
    cases: tuple[tuple[str, dict[str, Any]], ...] = (
        ("trunk -10 %", {"body_mass": 0.9 * mass}),
        ("trunk +10 %", {"body_mass": 1.1 * mass}),
        ("2 cm step down at x = 1 m", {"ground_step": (1.0, 0.02)}),
    )
    for controller in CONTROLLERS:
        for case, kwargs in cases:
            r = sim.simulate(controller, 2.0, 3.0, **kwargs)
            d = r.to_dict()
            out["robust"].append(d)
            robust_lines.append(
                f"| `{controller}` | {case} | {'yes' if r.fell else 'no'} | {r.mean_speed:.3f} | "
                f"{max(d['stance_torque_ratio'].values()):.2f} | "
                f"{100 * r.saturated_share:.0f} % |"
            )
            print(robust_lines[-1], flush=True)
    (HERE / "closed_loop.json").write_text(json.dumps(out, indent=1) + "\n")
    (HERE / "closed_loop_ramp.md").write_text("\n".join(ramp_lines) + "\n")
    (HERE / "closed_loop_runs.md").write_text("\n".join(run_lines) + "\n")
    (HERE / "closed_loop_robust.md").write_text("\n".join(robust_lines) + "\n")
    figure = HERE / "closed_loop_sdfe_2ms.png"
    args = ["--speed", "2", "--seconds", "3", "--no-progress", "--force", "--plot", str(figure)]
    subprocess.run([*CLI, "--controller", "sdfe", *args], check=True, capture_output=True)


if __name__ == "__main__":
    main()
