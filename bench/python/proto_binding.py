"""Where ``strideplan.Planner.plan`` spends its time on top of the C++ call (issue 4).

``python bench/python/proto_binding.py [--json PATH]`` times (best of 5 x 20000 calls, thesis
case, one demand) the public call and each piece of it, so that the owner of
python/strideplan/planner.py and bind_planner.cpp can see what the remaining overhead is made of.
Also measured, for the record, the costs this bench first reported and the planner has since
removed: the ``binding`` list of pybind11 enums with ``.name`` per sample (replaced by int8 codes
and names on access) and the frozen-dataclass ``Plan`` (now a NamedTuple).

Not a test: a measurement (the asserted overhead is in test_bench_planner.py).
"""

from __future__ import annotations

import argparse
import importlib
import json
import timeit
from pathlib import Path

import benchlib as bl

import strideplan as sp


def run() -> dict[str, float]:
    case = next(c for c in bl.build_cases() if c.name == "thesis")
    d = case.demands[3]
    planner = sp.Planner(case.table, max_samples=case.samples)
    pm = importlib.import_module("strideplan.planner")
    core, out = planner._core, planner._out
    opt = planner._options[False]
    env = {"planner": planner, "core": core, "out": out, "opt": opt, "d": d, "pm": pm}
    stmts = {
        "public_plan": "planner.plan(d.forces, height=d.height, velocity=d.velocity, "
        "capability=False)",
        "core_plan": "core.plan(d.forces, d.height, d.velocity, out, opt)",
        "core_plan_and_int_status": "int(core.plan(d.forces, d.height, d.velocity, out, opt))",
        "as_forces": "pm._as_forces(d.forces)",
        "result_unpack": "out.unpack()",
        "plan_record": "pm.Plan(True, 1, 1.0, None, 1.0, None, None, None, 1.0, 1.0, 1.0)",
        "binding_enum_list": "out.binding",
        "binding_enum_names": "[c.name for c in out.binding]",
    }
    res = {}
    for name, stmt in stmts.items():
        t = min(timeit.repeat(stmt, globals=env, number=20000, repeat=5)) / 20000
        res[name + "_us"] = t * 1e6
        print(f"{name:26s} {t * 1e6:8.3f} us")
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
