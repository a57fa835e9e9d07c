"""Every program in examples/ runs headless from a fresh folder and prints its results.

Each ``examples/*.py`` runs once, in a subprocess (matplotlib on the Agg backend, a temporary
working directory, the package from this interpreter's path), and must exit 0; its output is
checked for the figures that example promises (examples/README.md). Their time budget is a
benchmark: bench/python/test_bench_examples.py.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

import strideplan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))


def _run(script: Path, cwd: Path) -> str:
    env = dict(os.environ, MPLBACKEND="Agg")
    package_root = str(Path(strideplan.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH")]))
    proc = subprocess.run(
        [sys.executable, str(script)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


@pytest.fixture(scope="module")
def example(tmp_path_factory: pytest.TempPathFactory) -> Callable[[str], tuple[str, Path]]:
    """Runs an example once (in a folder of its own) and gives its output and folder."""
    done: dict[str, tuple[str, Path]] = {}

    def run(name: str) -> tuple[str, Path]:
        if name not in done:
            cwd = tmp_path_factory.mktemp(Path(name).stem)
            done[name] = (_run(EXAMPLES / name, cwd), cwd)
        return done[name]

    return run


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
def test_example_runs(example: Callable[[str], tuple[str, Path]], script: Path) -> None:
    out, _ = example(script.name)
    assert out.strip(), f"{script.name} printed nothing"


def test_plan_stride(example: Callable[[str], tuple[str, Path]]) -> None:
    out, _ = example("01_plan_stride.py")
    # The thesis demand case on the shipped front table: a feasible touchdown behind the foot,
    # torques within the front leg's limits (23.2 N m shoulder, 134.56 N m knee).
    assert _number(r"touchdown: k = (\d+)", out) >= 0
    assert _number(r"touchdown: k = \d+, x = (-?[\d.]+) m", out) < 0
    assert _number(r"effort: ([\d.]+)", out) > 0
    assert 0 < _number(r"shoulder ([\d.]+) N m", out) <= 23.2
    assert 0 < _number(r"knee ([\d.]+) N m", out) <= 23.2 * 5.8


def test_force_map(example: Callable[[str], tuple[str, Path]]) -> None:
    out, folder = example("02_force_map.py")
    assert _number(r"propulsive area: ([\d.e+]+)", out) > 0
    assert _number(r"maximum speed estimate: ([\d.]+)", out) > 5.0
    assert "relative change" in out
    assert (folder / "force_map.png").stat().st_size > 0


def test_mpc_constraints(example: Callable[[str], tuple[str, Path]]) -> None:
    out, _ = example("03_mpc_constraints.py")
    assert "QP 160 x 40, 320 nonzeros" in out  # 8 rows per sample, the load row included
    assert _number(r"smallest slack of the demanded forces (-?[\d.e+-]+)", out) >= 0
    assert "OSQP: solved" in out
    assert _number(r"largest row excess ([\d.e+-]+)", out) < 1e-6
