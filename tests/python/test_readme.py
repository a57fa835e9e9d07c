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
