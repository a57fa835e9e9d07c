"""The library with its optional dependencies missing: every module imports, and every call that
needs an extra raises :class:`~strideplan.errors.MissingExtraError` naming it.

One fresh interpreter blocks every optional module of the extras (``sys.modules[name] = None``:
``import name`` fails as if it were not installed) before importing :mod:`strideplan`, imports
every module of the package, makes one representative call per place that needs an extra and
prints what happened as JSON; the tests read that. Checked: the error's class, its ``extra`` and
``missing``, the ``pip install ".[EXTRA]"`` in its message, that it comes before the work (no
output file written, checked before the bad-input errors), and that what needs no extra (grid
sampling, the progress of a sweep without tqdm) still works.
"""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys
from typing import Any

import pytest

import strideplan as sp
from strideplan import sweep

#: Every optional module of the extras (pyproject.toml).
OPTIONAL = (
    "scipy",
    "matplotlib",
    "mujoco",
    "osqp",
    "threadpoolctl",
    "dask",
    "distributed",
    "pyarrow",
    "tqdm",
    "bokeh",
)

_CHILD = """\
import contextlib, io, json, pkgutil, importlib, sys, traceback
from pathlib import Path

for name in sys.argv[1].split(","):
    sys.modules[name] = None

import numpy as np
import strideplan as sp

out = {"imported": [], "import_errors": {}, "calls": {}, "other": {}}


def walk_error(name):
    out["import_errors"][name] = traceback.format_exc(limit=1)


for info in pkgutil.walk_packages(sp.__path__, "strideplan.", onerror=walk_error):
    try:
        importlib.import_module(info.name)
    except BaseException as exc:
        out["import_errors"][info.name] = f"{type(exc).__name__}: {exc}"
    else:
        out["imported"].append(info.name)

from strideplan import mpc, mujoco_model, studies, sweep, voltage
from strideplan.constraints import osqp_layout
from strideplan.errors import MissingExtraError
from strideplan.hopper import design_hopper, hopper_study, simulate_hop
from strideplan.plot.envelope import plot_sdfe
from strideplan.plot.plan import plot_torque_profile
from strideplan.protraction import optimize_protraction, protraction_speeds, simulate_swing
from strideplan.protraction.optimize import reachable_clearance
from strideplan.sweep.execution import _progress_bar
from strideplan.thermal import MotorThermal
from strideplan.verify import stride_torques

leg = sp.Leg.front()
table = sp.tabulate(
    leg, heights=[0.40, 0.45, 0.50], velocities=[1, 15], x=np.linspace(-0.25, 0.25, 50)
)
forces = np.tile([0.0, 300.0], (20, 1))
A, b = sp.Planner(table).constraints(10, 20, height=0.45, velocity=5.0)
space = sweep.DesignSpace([sweep.Parameter("gear.knee", 4.0, 9.0)])
t = np.linspace(0.0, 600.0, 61)
trace = 25.0 + 40.0 * (1.0 - np.exp(-t / 200.0))


def call(name, fn, written=None):
    try:
        fn()
    except MissingExtraError as exc:
        result = {"error": "MissingExtraError", "extra": exc.extra, "missing": list(exc.missing),
                  "message": str(exc)}
    except BaseException as exc:
        result = {"error": type(exc).__name__, "message": str(exc)}
    else:
        result = {"error": None}
    if written is not None:
        result["written"] = Path(written).exists()
    out["calls"][name] = result


call("design_hopper", design_hopper)
call("simulate_hop", simulate_hop)
call("hopper_study", lambda: hopper_study("velocity"))
call("optimize_protraction", lambda: optimize_protraction(leg, n_seeds=1, progress=False))
call("protraction_speeds", lambda: protraction_speeds(leg, (2.0,), n_seeds=1, progress=False))
call("reachable_clearance", lambda: reachable_clearance(leg, -0.45))
call("simulate_swing", lambda: simulate_swing(leg, (0.3, -0.6), (0.0, 0.0), [[0, 0], [0, 0]], 0.1))
call("build_model", lambda: mujoco_model.build_model(leg, 0.45))
call(
    "validate_in_mujoco",
    lambda: mujoco_model.validate_in_mujoco(
        leg, stride_torques(leg, forces, 0.45, 5.0, -0.1, 0.01), forces, 0.45, 5.0
    ),
)
call("osqp_layout", lambda: osqp_layout(A, b))
call("mpc.setup_problem", lambda: mpc.setup_problem(table, 5.0))
call(
    "mpc_study",
    lambda: mpc.mpc_study(leg, table, (5.0,), csv_path="mpc.csv"),
    written="mpc.csv",
)
call("MotorThermal.fit", lambda: MotorThermal.fit(t, trace, 20.0))
call("sobol sample", lambda: space.sample(8, "sobol"))
call("halton sample", lambda: space.sample(8, "halton"))
call("read_results", lambda: sweep.read_results("no-such-sweep"))
call(
    "sweep.run serial",
    lambda: sweep.run(space, space.grid(), ["top_speed"], "out", scheduler="serial"),
    written="out",
)
call("plot_sdfe", lambda: plot_sdfe(leg.envelope(0.0, 0.45, 5.0)))
call("plot_torque_profile", lambda: plot_torque_profile(np.zeros((5, 2)), (10.0, 10.0), 0.01))
call(
    "height_sweep",
    lambda: studies.height_sweep(leg, (0.45,), n=5, csv_path="h.csv", progress=False),
    written="h.csv",
)
call(
    "voltage_study figure",
    lambda: voltage.voltage_study(leg, (5.0,), figure_path="v.png", csv_path="v.csv"),
    written="v.csv",
)

# What needs no extra still works with every optional module blocked.
out["other"]["grid designs"] = len(space.sample(8, "grid"))
err = io.StringIO()
with contextlib.redirect_stderr(err):
    bar = _progress_bar(total=3, desc="sweep")
    bar.update(2)
    bar.close()
out["other"]["sweep bar stderr"] = err.getvalue()
print(json.dumps(out))
"""

#: Call -> (the extra its error must name, modules that must be among those it says are missing).
EXPECTED: dict[str, tuple[str, tuple[str, ...]]] = {
    "design_hopper": ("studies", ("scipy",)),
    "simulate_hop": ("studies", ("scipy",)),
    "hopper_study": ("studies", ("scipy",)),
    "optimize_protraction": ("studies", ("scipy", "threadpoolctl")),
    "protraction_speeds": ("studies", ("scipy", "threadpoolctl")),
    "reachable_clearance": ("studies", ("scipy",)),
    "simulate_swing": ("studies", ("scipy",)),
    "build_model": ("validate", ("mujoco",)),
    "validate_in_mujoco": ("validate", ("mujoco",)),
    "osqp_layout": ("mpc", ("scipy",)),
    "mpc.setup_problem": ("mpc", ("osqp", "scipy")),
    "mpc_study": ("mpc", ("osqp", "scipy")),
    "MotorThermal.fit": ("studies", ("scipy",)),
    "sobol sample": ("sweep", ("scipy",)),
    "halton sample": ("sweep", ("scipy",)),
    "read_results": ("sweep", ("pyarrow",)),  # before: no such folder is a SweepDatasetError
    "sweep.run serial": ("sweep", ("pyarrow",)),
    "plot_sdfe": ("plot", ("matplotlib",)),
    "plot_torque_profile": ("plot", ("matplotlib",)),
    "height_sweep": ("plot", ("matplotlib",)),
    "voltage_study figure": ("plot", ("matplotlib",)),
}


@pytest.fixture(scope="module")
def blocked(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """What the interpreter with every optional module blocked reported (module docstring)."""
    cwd = tmp_path_factory.mktemp("blocked")
    proc = subprocess.run(
        [sys.executable, "-c", _CHILD, ",".join(OPTIONAL)],
        capture_output=True,
        text=True,
        check=False,
        cwd=cwd,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    result: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


def test_every_module_imports_without_the_extras(blocked: dict[str, Any]) -> None:
    """Every module of the package (as this interpreter, with the extras, finds them) imports."""
    assert blocked["import_errors"] == {}
    here = sorted(m.name for m in pkgutil.walk_packages(sp.__path__, "strideplan."))
    assert sorted(blocked["imported"]) == here
    assert "strideplan.hopper" in here
    assert "strideplan.protraction.optimize" in here


def test_every_case_was_run(blocked: dict[str, Any]) -> None:
    assert sorted(blocked["calls"]) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_call_names_its_extra(blocked: dict[str, Any], name: str) -> None:
    extra, modules = EXPECTED[name]
    got = blocked["calls"][name]
    assert got["error"] == "MissingExtraError", got
    assert got["extra"] == extra
    assert set(modules) <= set(got["missing"])
    assert f'pip install ".[{extra}]"' in got["message"]
    assert got.get("written", False) is False  # refused before writing anything


def test_what_needs_no_extra_still_works(blocked: dict[str, Any]) -> None:
    # The grid of one parameter's default grid values, sampled without scipy.
    space = sweep.DesignSpace([sweep.Parameter("gear.knee", 4.0, 9.0)])
    assert blocked["other"]["grid designs"] == len(space.grid()) > 0
    # A sweep without tqdm shows no bar rather than failing.
    assert blocked["other"]["sweep bar stderr"] == ""
