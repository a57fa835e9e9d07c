"""Every code block of the README and the docs runs as a reader would paste it, or says why not.

Pages: README.md, docs/*.md and the Markdown files they pull in with MyST's ``{include}``
(examples/README.md, tables/README.md). A block's language is its fence's info string, and every
block names one:

- ``python``: each block runs alone, as a script (``python snippet.py``) in a fresh interpreter. A
  reader may copy any one block without the others, so each block imports and defines what it
  uses; and a script is what a process pool imports again (Dask's local cluster spawns its
  workers), so a missing ``if __name__ == "__main__":`` fails here as it does for the reader.
- ``bash``, ``sh``, ``shell``: the block runs with ``bash -e -o pipefail``; ``console``: its
  ``$ `` lines do.
- A page's blocks run in document order in one temporary folder holding a copy of the
  repository's ``examples/`` and ``bench/`` (the paths the commands name), so a block may read
  what an earlier one wrote (docs/sweeps.md reads the results of the sweep its command ran).
  Commands find this interpreter first on ``PATH`` (its ``python``, ``python3`` and ``strideplan``
  script, as in an activated environment); figures go to matplotlib's Agg backend.
- ``text``: an output listing, a formula or a synopsis, not code.
- Any other block (C++, CMake), and a Python or shell block that cannot run here (installs, C++
  and cross builds, servers on several machines, benchmarks), has a marker on the line before
  its fence: ``<!-- ci: "STEP" REASON -->``, STEP the start of the name of the one ``.ci/run``
  step that runs the same commands, or ``<!-- no-run: REASON -->``. Nothing else is left out.

The facts a block shows are checked after it ran: Python code appended to a Python block
(``APPENDED``: it only reads the block's names and files), or a check of a block's output
(``OUTPUT``).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

import strideplan

ROOT = Path(__file__).resolve().parents[2]
RUN_LANGS = {"python": "python", "bash": "bash", "sh": "bash", "shell": "bash", "console": "bash"}
TEXT_LANGS = {"text"}
MARKER = re.compile(r"^<!--\s*(ci|no-run):\s*(.*?)\s*-->$")
FENCE = re.compile(r"^(`{3,}|~{3,})\s*(\S*)\s*(.*)$")
COPIED = ("examples", "bench")  # the repository folders the commands name, as a clone has them:
NOT_COPIED = shutil.ignore_patterns("*.parquet", "*.png", "__pycache__")  # outputs of earlier runs
TIMEOUT_S = 900  # the page test prints each block's time (pytest -rP)


@dataclass(frozen=True)
class Block:
    """One fenced code block of a page."""

    page: Path
    line: int  # 1-based line of the opening fence
    lang: str
    code: str
    marker: tuple[str, str] | None  # ("ci" | "no-run", text) from the line before the fence

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"

    @property
    def runs_here(self) -> bool:
        return self.lang in RUN_LANGS and self.marker is None


def _pages() -> list[Path]:
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    for page in list(pages):
        for m in re.finditer(
            r"^```\{include\}\s+(\S+\.md)\s*$", page.read_text(encoding="utf-8"), re.MULTILINE
        ):
            inc = (page.parent / m.group(1)).resolve()
            if inc not in pages:
                pages.append(inc)
    return pages


def _blocks(page: Path) -> list[Block]:
    """The page's fenced blocks; MyST directives (``{toctree}``, ``{literalinclude}``...) are
    not code blocks, except ``{code-block} LANG``."""
    lines = page.read_text(encoding="utf-8").splitlines()
    blocks: list[Block] = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, word, rest = m.groups()
        close = re.compile(re.escape(fence[0]) + f"{{{len(fence)},}}\\s*")
        end = next((k for k in range(i + 1, len(lines)) if close.fullmatch(lines[k])), None)
        assert end is not None, f"{page}:{i + 1}: unclosed code fence"
        lang = word
        if word in {"{code-block}", "{code}", "{sourcecode}"}:
            lang = rest.split()[0] if rest else ""
        if not word.startswith("{") or lang != word:
            prev = i - 1
            while prev >= 0 and not lines[prev].strip():
                prev -= 1
            mm = MARKER.match(lines[prev].strip()) if prev >= 0 else None
            blocks.append(
                Block(
                    page=page,
                    line=i + 1,
                    lang=lang,
                    code="\n".join(lines[i + 1 : end]) + "\n",
                    marker=(mm.group(1), mm.group(2)) if mm else None,
                )
            )
        i = end + 1
    return blocks


PAGES = _pages()
BLOCKS = {page: _blocks(page) for page in PAGES}
CI_STEPS = re.findall(
    r'^\s*step "([^"]+)"', (ROOT / ".ci" / "run").read_text(encoding="utf-8"), re.MULTILINE
)


def _page_table_rows(page: str, first_cells: tuple[str, ...]) -> list[str]:
    """The rows of a page's Markdown tables that start with these cells, as written."""
    text = (ROOT / page).read_text(encoding="utf-8")
    return [
        line.strip()
        for line in text.splitlines()
        if line.startswith("|") and line.split("|")[1].strip() in first_cells
    ]


# Facts the blocks show, keyed by (page, a phrase of the block). APPENDED: code run after the
# Python block, in its script.
APPENDED: dict[tuple[str, str], str] = {
    ("README.md", "planner.plan(forces"): """
import os
assert s == 34  # the comment's figure
assert plan.feasible
assert plan.torques.shape == (len(forces), 2)
assert np.all(np.abs(plan.torques) <= np.array(table.limits))
assert os.path.getsize("front.sptable") > 1000
assert A.shape == (len(forces), 8, 2) and qp.A.shape == (8 * len(forces), 2 * len(forces))
""",
    ("README.md", "force_map(leg"): """
import os
assert fm.propulsive_area > 0
assert f"{max_speed(leg):.1f}" == "29.6"  # the comment's force-map figure
assert os.path.getsize("map.png") > 10_000
""",
    ("docs/mpc.md", "mpc.mpc_study("): """
import os
assert repr(mpc.check(leg, prob, sol.forces)).startswith(
    "MpcCheck(peak tau/limit 1.000, 0/25 samples over"
)
assert os.path.getsize("mpc.png") > 10_000
""",
    ("docs/protraction.md", "protraction_speeds(sp.Leg.front()"): """
assert res.best.min_foot_height >= -1e-4  # above the ground, to height_tol
assert [r.v for r in sweep] == [2.0, 5.0, 8.0, 10.0]
""",
    ("docs/sweeps.md", "plot_scatter_matrix("): """
import os
assert len(res.column("top_speed")) == 64
assert os.path.getsize("parallel.png") > 10_000 and os.path.getsize("matrix.png") > 10_000
""",
    ("docs/sweeps.md", 'register_metric("leg_length"'): """
if __name__ == "__main__":
    res = sweep.read_results("out.parquet")
    assert len(res.column("leg_length")) == 256
    assert set(res.table.column("status").to_pylist()) <= {"ok", "invalid"}
""",
    ("docs/constraints.md", "solver.update("): """
assert plan.feasible and res.info.status == "solved", res.info.status
assert np.max(lay.A @ res.x - lay.u) < 1e-6  # the solution is inside every row
""",
    ("docs/structural-load.md", "set_load_limit(900.0)"): """
assert plan.feasible and planner.load_limit == 900.0
assert np.max(forces[:, 1] - table.f_zf(0.45, 3.0)[plan.touchdown : plan.touchdown + 13, 1]) <= 900
""",
    ("docs/supply.md", "required_bus_voltage()"): """
assert plan.feasible
assert f"{plan.required_bus_voltage():.1f}" == "41.6"  # the comment's figure
lo, hi = t2.envelope(0.45, 20, 8.0, supply=Supply.thesis("front", 48.0)).interval
assert np.all(np.asarray(lo) < np.asarray(hi))
""",
    ("docs/thermal.md", "est.update(current)"): """
assert f"{g.rms():.2f} {g.mean_dissipation(m.R):.1f}" == "20.06 318.4"  # the comments' figures
assert m.time_to_limit_profile(g, 23.6, method="simulate") == float("inf")
assert f"{T:.1f}" == "24.3"
""",
}


def _top_speed_rows(out: str, _work: Path) -> None:
    """The Results table of docs/top-speed.md is what its command prints, row for row."""
    rows = _page_table_rows(
        "docs/top-speed.md",
        ("front", "front, N^2 rotor inertia", "rear", "rear, N^2 rotor inertia"),
    )
    assert len(rows) == 4
    for row in rows:
        assert row in out, f"docs/top-speed.md says {row!r}; the command printed:\n{out}"


def _top_speed_study_rows(out: str, _work: Path) -> None:
    """The Python study gives the Results table's rows of the preset legs."""
    rows = _page_table_rows("docs/top-speed.md", ("front", "rear"))
    assert len(rows) == 2
    for row in rows:
        assert row in out, f"docs/top-speed.md says {row!r}; the study printed:\n{out}"


def _validate_error(out: str, _work: Path) -> None:
    """docs/validation.md: the body force within 4e-4 % of its peak, the foot inside the cone."""
    m = re.search(
        r"max error ([\d.e+-]+) % of peak .* max \|Fx\|/Fy ([\d.]+) \(mu = ([\d.]+)\)", out
    )
    assert m, out
    assert float(m.group(1)) <= 4e-4
    assert float(m.group(2)) <= float(m.group(3))


SWEEP_VARYING = ("dashboard:", "sweep: 100%", "time:", "  ...")  # port, progress, timings


def _sweep_listing(out: str, work: Path) -> None:
    """docs/sweeps.md's listing of the sweep is what it prints, but for the timings and the
    dashboard's port: the designs' statuses, the Pareto set, the files written."""
    (listing,) = [b for b in BLOCKS[ROOT / "docs/sweeps.md"] if b.lang == "text"]
    lines = [ln for ln in listing.code.splitlines() if not ln.startswith(SWEEP_VARYING)]
    assert len(lines) == 6
    for line in lines:
        assert line in out.splitlines(), f"docs/sweeps.md shows {line!r}; the sweep printed:\n{out}"
    assert (work / "examples" / "sweep_front.parquet").is_dir()
    assert (work / "examples" / "sweep_front.png").stat().st_size > 10_000


OUTPUT: dict[tuple[str, str], Callable[[str, Path], None]] = {
    ("docs/top-speed.md", "strideplan study top-speed --leg front,rear"): _top_speed_rows,
    ("docs/top-speed.md", "print(study.table())"): _top_speed_study_rows,
    ("docs/validation.md", "strideplan validate "): _validate_error,
    ("docs/sweeps.md", "strideplan sweep examples/sweep_front.toml"): _sweep_listing,
}


def _checks_of(block: Block) -> tuple[str, Callable[[str, Path], None] | None]:
    rel = str(block.page.relative_to(ROOT))
    code = [c for (page, phrase), c in APPENDED.items() if page == rel and phrase in block.code]
    out = [c for (page, phrase), c in OUTPUT.items() if page == rel and phrase in block.code]
    assert len(code) <= 1, f"{block.where}: two appended checks match"
    assert len(out) <= 1, f"{block.where}: two output checks match"
    return (code[0] if code else ""), (out[0] if out else None)


def _bin_dir(tmp: Path) -> Path:
    """A folder with this interpreter as ``python``/``python3`` and its ``strideplan`` script."""
    schemes = (sysconfig.get_default_scheme(), sysconfig.get_preferred_scheme("user"))
    scripts = [Path(sysconfig.get_path("scripts", scheme)) / "strideplan" for scheme in schemes]
    entry = next((s for s in scripts if s.is_file()), None)
    assert entry, f"no strideplan script in {[str(s.parent) for s in scripts]}: pip install it"
    bin_dir = tmp / "bin"
    bin_dir.mkdir()
    for name in ("python", "python3"):
        (bin_dir / name).symlink_to(sys.executable)
    (bin_dir / "strideplan").symlink_to(entry)
    return bin_dir


def _run(block: Block, work: Path, env: dict[str, str], index: int) -> str:
    """Run one block in ``work``; its stdout."""
    appended, _ = _checks_of(block)
    if RUN_LANGS[block.lang] == "python":
        script = work / f"snippet_{index}.py"
        script.write_text(block.code + appended, encoding="utf-8")
        cmd = [sys.executable, script.name]
    else:
        code = block.code
        if block.lang == "console":
            code = "\n".join(ln[2:] for ln in code.splitlines() if ln.startswith("$ ")) + "\n"
        script = work / f"snippet_{index}.sh"
        script.write_text(code, encoding="utf-8")
        cmd = ["bash", "-e", "-o", "pipefail", script.name]
    proc = subprocess.run(
        cmd, cwd=work, env=env, capture_output=True, text=True, timeout=TIMEOUT_S, check=False
    )
    assert proc.returncode == 0, (
        f"{block.where} ({block.lang}) exited {proc.returncode}:\n{block.code}{appended}\n"
        f"--- stdout\n{proc.stdout[-3000:]}\n--- stderr\n{proc.stderr[-3000:]}"
    )
    return proc.stdout


RUN_PAGES = [p for p in PAGES if any(b.runs_here for b in BLOCKS[p])]
# Pages whose examples are whole studies (a 256-design sweep, protraction over four speeds, the
# MPC, top-speed and closed-loop studies): seconds to minutes each, so they carry the ``long``
# mark, which ``python -m pytest`` deselects (pyproject.toml) and CI's long step runs
# (``pytest -m long``).
LONG_PAGES = {
    ROOT / "docs" / p
    for p in ("sweeps.md", "protraction.md", "mpc.md", "top-speed.md", "closed-loop.md")
}


@pytest.mark.parametrize(
    "page",
    [pytest.param(p, marks=[pytest.mark.long] if p in LONG_PAGES else []) for p in RUN_PAGES],
    ids=[str(p.relative_to(ROOT)) for p in RUN_PAGES],
)
def test_page_blocks_run(page: Path, tmp_path: Path) -> None:
    work = tmp_path / "work"
    work.mkdir()
    for folder in COPIED:
        shutil.copytree(ROOT / folder, work / folder, ignore=NOT_COPIED)
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PATH"] = os.pathsep.join([str(_bin_dir(tmp_path)), env.get("PATH", "")])
    # the package this test imports, wherever it comes from
    package_root = str(Path(strideplan.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH")]))
    for index, block in enumerate(BLOCKS[page]):
        if block.runs_here:
            start = time.perf_counter()
            out = _run(block, work, env, index)
            print(f"{block.where} ({block.lang}): {time.perf_counter() - start:.1f} s")
            check = _checks_of(block)[1]
            if check is not None:
                check(out, work)


def test_every_block_runs_or_says_why_not() -> None:
    problems = []
    for blocks in BLOCKS.values():
        for b in blocks:
            if not b.lang:
                problems.append(f"{b.where}: the block names no language (```text for output)")
            elif b.marker is not None:
                kind, text = b.marker
                m = re.fullmatch(r'"([^"]+)"\s+(\S.*)', text) if kind == "ci" else None
                if kind == "ci" and not m:
                    problems.append(f'{b.where}: write <!-- ci: "STEP" REASON -->')
                elif m and len([s for s in CI_STEPS if s.startswith(m.group(1))]) != 1:
                    problems.append(f"{b.where}: {m.group(1)!r} is not one step of .ci/run")
                elif kind == "no-run" and len(text.split()) < 3:
                    problems.append(f"{b.where}: a no-run marker needs its reason")
            elif b.lang not in RUN_LANGS and b.lang not in TEXT_LANGS:
                problems.append(f"{b.where}: a {b.lang} block needs a ci: or no-run: marker")
    assert not problems, "\n".join(problems)


def test_collector_sees_the_pages_and_their_checks() -> None:
    """The pages are found, and each check matches exactly one block that runs here."""
    rels = {str(p.relative_to(ROOT)) for p in PAGES}
    assert {"README.md", "docs/sweeps.md", "examples/README.md", "tables/README.md"} <= rels
    assert len(CI_STEPS) > 5
    for page, phrase in [*APPENDED, *OUTPUT]:
        hits = [b for b in BLOCKS[ROOT / page] if phrase in b.code and b.runs_here]
        assert len(hits) == 1, f"{page}: {len(hits)} blocks that run contain {phrase!r}"
        if (page, phrase) in APPENDED:
            assert hits[0].lang == "python", f"{page}: appended code needs a Python block"


def test_readme_first_command_plans_a_stride(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The README's first command after the install, ``strideplan plan``, in a fresh process:
    a feasible stride of the shipped table and its torque listing; ``--plot`` draws it and a
    speed outside the table exits 2 with one line saying so (both through ``main`` here)."""
    from strideplan.cli import main

    (setup,) = [
        b
        for b in BLOCKS[ROOT / "README.md"]
        if re.search(r"^pip install \. && strideplan plan\s", b.code, re.MULTILINE)
    ]
    assert setup.marker is not None
    assert setup.marker[0] == "ci"

    def plan(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-m", "strideplan", "plan", *args],
            capture_output=True,
            text=True,
            cwd=tmp_path,
            env=dict(os.environ, MPLBACKEND="Agg"),
            timeout=120,
            check=False,
        )

    run = plan()
    assert run.returncode == 0, run.stderr
    assert "result  : feasible; touchdown k =" in run.stdout
    assert "tau_s [Nm]" in run.stdout
    monkeypatch.chdir(tmp_path)
    fig = tmp_path / "plan.png"
    assert main(["plan", "--plot", str(fig)]) == 0
    assert fig.stat().st_size > 20_000
    capsys.readouterr()
    assert main(["plan", "--velocity", "40"]) == 2
    err = capsys.readouterr().err
    assert "outside the table's range" in err
    assert len(err.strip().splitlines()) == 1
