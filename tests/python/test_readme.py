"""The README's Python snippets run as written (a user copies them first)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.DOTALL)


def test_tour_runs_and_plans_a_feasible_stride(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scope: dict[str, object] = {}
    exec(compile(_blocks()[0], "README tour", "exec"), scope)  # noqa: S102
    plan = scope["plan"]
    assert plan.feasible
    assert plan.torques.shape == (len(scope["forces"]), 2)
    assert np.all(np.abs(plan.torques) <= np.array(scope["table"].limits))
    assert (tmp_path / "front.sptable").stat().st_size > 1000


def test_design_tools_snippet_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scope: dict[str, object] = {}
    exec(  # noqa: S102
        compile(
            "import strideplan as sp\nleg = sp.Leg.front()\n" + _blocks()[1],
            "README design tools",
            "exec",
        ),
        scope,
    )
    assert scope["fm"].propulsive_area > 0
    assert (tmp_path / "map.png").stat().st_size > 10_000


def test_first_command_plans_a_stride_from_the_shipped_table(tmp_path):
    """`strideplan plan` (README's first command) as a user runs it, in a fresh process."""
    import subprocess
    import sys

    fig = tmp_path / "plan.png"
    run = subprocess.run(
        [sys.executable, "-m", "strideplan", "plan", "--plot", str(fig)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    assert "result  : feasible; touchdown k =" in run.stdout
    assert "tau_s [Nm]" in run.stdout
    assert fig.stat().st_size > 20_000
    bad = subprocess.run(
        [sys.executable, "-m", "strideplan", "plan", "--velocity", "40"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
        check=False,
    )
    assert bad.returncode == 2
    assert "outside the table's range" in bad.stderr
