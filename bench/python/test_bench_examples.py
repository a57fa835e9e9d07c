"""Wall time of each program in examples/, headless in a fresh interpreter, against its budget.

Run: ``pytest bench/python/test_bench_examples.py`` (part of bench/run.sh). Each
``examples/*.py`` runs once in a subprocess (matplotlib on the Agg backend, a temporary working
directory, the package from this interpreter's path), as tests/python/test_examples.py runs it;
that test checks what the examples print, this one how long they take: at most BUDGET_S each
(bench/README.md; they take 0.3-2 s on one core, the budget is generous for a loaded machine).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import benchlib as bl
import pytest

import strideplan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))
#: Seconds per example (bench/README.md); a caller may pass another budget.
BUDGET_S = float(os.environ.get("STRIDEPLAN_BENCH_EXAMPLE_BUDGET_S", "10"))


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.name for p in SCRIPTS])
def test_example_within_budget(benchmark: Any, script: Path, tmp_path: Path) -> None:
    env = dict(os.environ, MPLBACKEND="Agg")
    package_root = str(Path(strideplan.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH")]))

    def run() -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, str(script)],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )

    proc = benchmark.pedantic(run, rounds=1, iterations=1)
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout}\n{proc.stderr}"
    elapsed = benchmark.stats.stats.max
    benchmark.extra_info["budget_s"] = BUDGET_S
    bl.time_goal(elapsed < BUDGET_S, f"{script.name} took {elapsed:.1f} s (budget {BUDGET_S} s)")
