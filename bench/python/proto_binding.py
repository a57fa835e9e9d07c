"""Prototype: where strideplan.Planner.plan spends its time on top of the C++ call (issue 4).

``python bench/python/proto_binding.py [--json PATH]`` times (best of 5 x 20000 calls, thesis
case, one demand) the pieces of the public ``Planner.plan`` and a wrapper that differs in one way:
``Plan`` built as a plain class with ``__slots__`` instead of a frozen dataclass (whose
``__init__`` goes through ``object.__setattr__`` for each of its 11 fields). Also measured, for the
record, the two costs the planner already avoids since this bench first reported them: the
``binding`` list of pybind11 enums with ``.name`` per sample (now ``binding_codes``, an int8
array, and a tuple of names) and a ``PlanOptions`` built per call (now two cached instances).

Not a test: a measurement for the owners of python/strideplan/planner.py and bind_planner.cpp.
"""

from __future__ import annotations

import argparse
import importlib
import json
import timeit
from pathlib import Path
from typing import Any

import benchlib as bl
import numpy as np

import strideplan as sp
from strideplan import _core

NAMES = ("ShoulderTorque", "KneeTorque", "Contact", "Friction", "Unreachable")


class SlotPlan:
    """Same fields as strideplan's Plan, built without the frozen dataclass's setattr calls."""

    __slots__ = (
        "binding",
        "capability",
        "dt",
        "effort",
        "feasible",
        "height",
        "margins",
        "torques",
        "touchdown",
        "touchdown_x",
        "velocity",
    )

    def __init__(self, *args: Any) -> None:
        (
            self.feasible,
            self.touchdown,
            self.touchdown_x,
            self.torques,
            self.effort,
            self.capability,
            self.margins,
            self.binding,
            self.velocity,
            self.height,
            self.dt,
        ) = args


def run() -> dict[str, float]:
    case = next(c for c in bl.build_cases() if c.name == "thesis")
    d = case.demands[3]
    planner = sp.Planner(case.table, max_samples=case.samples)
    core, out = planner._core, planner._out
    opts = (_core.PlanOptions(False), _core.PlanOptions(True))
    dx = float(planner.table.dx)
    core.plan(d.forces, d.height, d.velocity, out, opts[0])
    codes = np.array([int(c) for c in out.binding], dtype=np.int8)
    as_forces = importlib.import_module("strideplan.planner")._as_forces

    def proposed(
        forces: np.ndarray, height: float, velocity: float, lazy: bool = False
    ) -> SlotPlan:
        """Planner.plan's feasible path with a __slots__ record (lazy: binding codes kept, the
        names made on access, as a property of the record would)."""
        f = as_forces(forces)
        h, v = float(height), float(velocity)
        status = core.plan(f, h, v, out, opts[0])
        if int(status) < 0:
            raise RuntimeError(status)
        return SlotPlan(
            True,
            int(out.touchdown),
            float(out.touchdown_x),
            out.torques,
            float(out.effort),
            None,
            out.margins,
            out.binding_codes if lazy else [NAMES[c] for c in out.binding_codes.tolist()],
            v,
            h,
            dx / v,
        )

    env = {
        "planner": planner,
        "core": core,
        "out": out,
        "opts": opts,
        "d": d,
        "codes": codes,
        "NAMES": NAMES,
        "proposed": proposed,
        "_core": _core,
        "SlotPlan": SlotPlan,
        "Plan": importlib.import_module("strideplan.planner").Plan,
    }
    stmts = {
        "public_plan": "planner.plan(d.forces, height=d.height, velocity=d.velocity, "
        "capability=False)",
        "core_plan": "core.plan(d.forces, d.height, d.velocity, out, opts[0])",
        "plan_options_per_call": "_core.PlanOptions(False)",
        "binding_enum_list": "out.binding",
        "binding_enum_names": "[c.name for c in out.binding]",
        "binding_codes_array": "out.binding_codes",
        "binding_codes_names": "[NAMES[c] for c in out.binding_codes.tolist()]",
        "frozen_plan_record": "Plan(True, 1, 1.0, None, 1.0, None, None, None, 1.0, 1.0, 1.0)",
        "slots_plan_record": "SlotPlan(True, 1, 1.0, None, 1.0, None, None, None, 1.0, 1.0, 1.0)",
        "proposed_plan": "proposed(d.forces, d.height, d.velocity)",
        "proposed_plan_lazy_names": "proposed(d.forces, d.height, d.velocity, lazy=True)",
    }
    res = {}
    for name, stmt in stmts.items():
        t = min(timeit.repeat(stmt, globals=env, number=20000, repeat=5)) / 20000
        res[name + "_us"] = t * 1e6
        print(f"{name:24s} {t * 1e6:8.3f} us")
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    res = run()
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()
