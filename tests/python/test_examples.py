"""Every program in examples/ runs headless from a fresh folder, quickly, and prints its results.

Each ``examples/*.py`` runs in a subprocess (matplotlib on the Agg backend, a temporary working
directory, the package from this interpreter's path) and must exit 0 within its time budget; its
output is checked for the figures that example promises (examples/README.md).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import strideplan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))
BUDGET_S = 10.0  # each takes 0.3-2 s on one core; generous for a loaded machine


def _run(script: Path, cwd: Path) -> str:
    env = dict(os.environ, MPLBACKEND="Agg")
    package_root = str(Path(strideplan.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH")]))
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(script)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    elapsed = time.perf_counter() - start
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout}\n{proc.stderr}"
    assert elapsed < BUDGET_S, f"{script.name} took {elapsed:.1f} s (budget {BUDGET_S} s)"
    return proc.stdout


def _number(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not in output:\n{text}"
    return float(m.group(1))


def test_every_example_is_listed() -> None:
    readme = (EXAMPLES / "README.md").read_text(encoding="utf-8")
    assert SCRIPTS
    for path in [*SCRIPTS, *EXAMPLES.glob("*.cpp")]:
        assert f"`{path.name}`" in readme, f"{path.name} is not in examples/README.md"


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.name for p in SCRIPTS])
def test_example_runs(script: Path, tmp_path: Path) -> None:
    out = _run(script, tmp_path)
    assert out.strip(), f"{script.name} printed nothing"


def test_plan_stride(tmp_path: Path) -> None:
    out = _run(EXAMPLES / "01_plan_stride.py", tmp_path)
    # The thesis demand case on the shipped front table: a feasible touchdown behind the foot,
    # torques within the front leg's limits (23.2 N m shoulder, 134.56 N m knee).
    assert _number(r"touchdown: k = (\d+)", out) >= 0
    assert _number(r"touchdown: k = \d+, x = (-?[\d.]+) m", out) < 0
    assert _number(r"effort: ([\d.]+)", out) > 0
    assert 0 < _number(r"shoulder ([\d.]+) N m", out) <= 23.2
    assert 0 < _number(r"knee ([\d.]+) N m", out) <= 23.2 * 5.8


def test_force_map(tmp_path: Path) -> None:
    out = _run(EXAMPLES / "02_force_map.py", tmp_path)
    assert _number(r"propulsive area: ([\d.e+]+)", out) > 0
    assert _number(r"maximum speed estimate: ([\d.]+)", out) > 5.0
    assert "relative change" in out
    assert (tmp_path / "force_map.png").stat().st_size > 0


def test_mpc_constraints(tmp_path: Path) -> None:
    out = _run(EXAMPLES / "03_mpc_constraints.py", tmp_path)
    assert "QP 140 x 40, 280 nonzeros" in out
    assert _number(r"smallest slack of the demanded forces (-?[\d.e+-]+)", out) >= 0
    assert "OSQP: solved" in out
    assert _number(r"largest row excess ([\d.e+-]+)", out) < 1e-6
