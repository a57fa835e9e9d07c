"""The command line with optional dependencies missing, its imports, and Ctrl-C.

Each check runs the CLI in a fresh interpreter whose optional modules are blocked
(``sys.modules[name] = None``: ``import name`` fails as if it were not installed) before
``strideplan.cli.main`` is called; the commands that block the same modules share one interpreter,
each called in a folder of its own with its stdout and stderr captured (a blocked module stays
blocked for all of them, so none can hide another's import). Checked: a verb that needs an extra exits 2 with one line on
stderr naming it (``install the EXTRA extra: pip install ".[EXTRA]"``) before doing any work;
``plan``, ``tabulate``, ``envelope``, ``export-c`` and the others that need none run with every
optional module blocked; importing the CLI and building its parser import none of them; Ctrl-C
is one line on stderr and exit code 130.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pytest

import strideplan as sp

#: Every optional module of the extras (pyproject.toml).
OPTIONAL = (
    "scipy",
    "matplotlib",
    "mujoco",
    "osqp",
    "tqdm",
    "dask",
    "distributed",
    "pyarrow",
    "threadpoolctl",
    "bokeh",
)

#: Blocks the modules of argv[1], then runs each (folder, argv) of the JSON list argv[2] through
#: ``main`` in its folder; prints each call's exit code, stdout and stderr as one JSON list.
_RUN = """\
import contextlib, io, json, os, sys, traceback
for name in sys.argv[1].split(","):
    if name:
        sys.modules[name] = None
from strideplan.cli import main
results = []
for cwd, argv in json.loads(sys.argv[2]):
    os.chdir(cwd)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
        except BaseException:
            traceback.print_exc()
            code = 1
    results.append([code or 0, out.getvalue(), err.getvalue()])
sys.__stdout__.write(json.dumps(results))
"""


@dataclass(frozen=True)
class Run:
    """One CLI call of a shared interpreter: exit code, stdout, stderr."""

    returncode: int
    stdout: str
    stderr: str


def _cli(blocked: tuple[str, ...], calls: Sequence[tuple[Path, list[str]]]) -> list[Run]:
    """Runs ``calls`` (folder, argv) one after another in one fresh interpreter that has the
    ``blocked`` modules blocked."""
    jobs = json.dumps([[str(cwd), argv] for cwd, argv in calls])
    proc = subprocess.run(
        [sys.executable, "-c", _RUN, ",".join(blocked), jobs],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    return [Run(code, out, err) for code, out, err in json.loads(proc.stdout)]


def _by_blocked(
    cases: Sequence[tuple[tuple[str, ...], list[str]]], tmp: pytest.TempPathFactory
) -> list[tuple[Run, Path]]:
    """Each case (blocked modules, argv) run in a folder of its own, the cases that block the
    same modules in one interpreter; argv's ``{config}`` is an empty sweep.toml in the folder."""
    folders = [tmp.mktemp("cli") for _ in cases]
    for folder in folders:
        (folder / "sweep.toml").write_text("")  # never read: the extra is checked first
    results: list[tuple[Run, Path] | None] = [None] * len(cases)
    for blocked in dict.fromkeys(b for b, _ in cases):
        mine = [i for i, (b, _) in enumerate(cases) if b == blocked]
        calls = [
            (
                folders[i],
                [a.replace("{config}", str(folders[i] / "sweep.toml")) for a in cases[i][1]],
            )
            for i in mine
        ]
        for i, run in zip(mine, _cli(blocked, calls), strict=True):
            results[i] = (run, folders[i])
    return [r for r in results if r is not None]


#: (command, the extra it needs, the modules blocked, a file it must not write).
NEEDS_EXTRA = [
    (["validate"], "validate", ("mujoco",), None),
    (["study", "mpc", "--csv", "m.csv"], "mpc", ("osqp",), "m.csv"),
    (["study", "mpc", "--speeds", "3", "--csv", "m.csv"], "validate", ("mujoco",), "m.csv"),
    (["protraction", "--seeds", "1"], "studies", ("scipy",), None),
    (["protraction", "--seeds", "1"], "studies", ("threadpoolctl",), None),
    (["hopper"], "studies", ("scipy",), None),
    (["sweep", "{config}"], "sweep", ("dask", "distributed"), "out"),
    (["sweep", "{config}", "--serial"], "sweep", ("pyarrow",), "out"),
    (["plan", "--plot", "p.png"], "plot", ("matplotlib",), "p.png"),
    (["envelope", "--plot", "e.png"], "plot", ("matplotlib",), "e.png"),
    (["forcemap", "--plot", "f.png"], "plot", ("matplotlib",), "f.png"),
    (["thermal", "--plot", "t.png"], "plot", ("matplotlib",), "t.png"),
    (["protraction", "--plot", "s.png"], "plot", ("matplotlib",), "s.png"),
    (["hopper", "--plot", "."], "plot", ("matplotlib",), "hopper_mass.png"),
    (["study", "height"], "plot", ("matplotlib",), "height_sweep.csv"),
    (["study", "speed"], "plot", ("matplotlib",), "speed_sweep.csv"),
    (["study", "voltage"], "plot", ("matplotlib",), "voltage_study.csv"),
    (["compare", "--variant", "mass:0.1"], "plot", ("matplotlib",), "compare.csv"),
]


@pytest.fixture(scope="module")
def needs_extra_runs(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[Run, Path]]:
    return _by_blocked([(blocked, argv) for argv, _, blocked, _ in NEEDS_EXTRA], tmp_path_factory)


@pytest.mark.parametrize(
    ("case", "argv", "extra", "blocked", "unwritten"),
    [(i, *case) for i, case in enumerate(NEEDS_EXTRA)],
    ids=[f"{' '.join(a)} without {','.join(b)}" for a, _, b, _ in NEEDS_EXTRA],
)
def test_a_missing_extra_is_one_line_naming_it(
    needs_extra_runs: list[tuple[Run, Path]],
    case: int,
    argv: list[str],
    extra: str,
    blocked: tuple[str, ...],
    unwritten: str | None,
) -> None:
    proc, folder = needs_extra_runs[case]
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    command = " ".join(argv[:2]) if argv[0] == "study" else argv[0]
    assert lines[0].startswith(f"strideplan {command}: error: ")
    assert f'install the {extra} extra: pip install ".[{extra}]"' in lines[0]
    assert any(name in lines[0] for name in blocked)
    if unwritten is not None:
        assert not (folder / unwritten).exists()


#: Commands that need no extra, with cheap arguments; ``{table}`` is a table they write or read.
NUMPY_ONLY = [
    ["plan"],
    ["plan", "--json"],
    ["tabulate", "--heights", "0.45", "--x", "-0.2,0.2,12", "-o", "{table}"],
    ["envelope"],
    ["envelope", "--x", "-0.1", "--json"],
    ["export-c", "{shipped}", "-o", "front.h"],
    ["forcemap", "--configs", "30", "--grid", "40,40"],
    ["thermal"],
    ["validate", "--no-mujoco"],
    ["study", "top-speed", "--step", "2"],
]


@pytest.fixture(scope="module")
def numpy_only_runs(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[Run, Path]]:
    shipped = str(sp.shipped_table("front"))
    words = [
        [a.replace("{table}", "t.sptable").replace("{shipped}", shipped) for a in argv]
        for argv in NUMPY_ONLY
    ]
    return _by_blocked([(OPTIONAL, w) for w in words], tmp_path_factory)


@pytest.mark.parametrize(
    ("case", "argv"), list(enumerate(NUMPY_ONLY)), ids=[" ".join(a) for a in NUMPY_ONLY]
)
def test_runs_with_every_optional_module_blocked(
    numpy_only_runs: list[tuple[Run, Path]], case: int, argv: list[str]
) -> None:
    proc, tmp_path = numpy_only_runs[case]
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stdout
    if "--json" in argv:
        assert isinstance(json.loads(proc.stdout), dict)
    if argv[0] == "tabulate":
        assert sp.load_table(tmp_path / "t.sptable").n_positions == 12
    if argv[0] == "export-c":
        assert "alignas(8)" in (tmp_path / "front.h").read_text()


def test_building_the_parser_imports_no_optional_module() -> None:
    code = (
        "import sys\n"
        "import strideplan.cli\n"
        "strideplan.cli.build_parser().format_help()\n"
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {OPTIONAL!r}))\n"
        "print(sorted(m for m in sys.modules if m.startswith('strideplan.')))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded, ours = (eval(line) for line in proc.stdout.splitlines())
    assert loaded == []
    for study in ("hopper", "protraction", "mpc", "topspeed", "voltage", "studies", "sweep"):
        assert not any(
            m == f"strideplan.{study}" or m.startswith(f"strideplan.{study}.") for m in ours
        ), study


@pytest.mark.parametrize("delay", [0.0, 0.1, 0.3, 1.0])
def test_ctrl_c_is_one_line_and_exit_130(tmp_path: Path, delay: float) -> None:
    """SIGINT while a long verb runs (a protraction of many seeds), ``delay`` seconds after
    SciPy's libraries appear in the process: during SciPy's imports (where an extension module
    turns the interrupt into an ImportError) and in the optimiser (where an interrupt landing in
    a finalizer would be dropped), it ends the verb with one line on stderr and exit code 130."""
    # Python's Ctrl-C handler as in a terminal's job, whatever this test inherited (a shell's
    # background job has SIGINT ignored, and Python then installs no handler).
    code = (
        "import signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "from strideplan.cli import main\n"
        "print('running', flush=True)\n"
        "sys.exit(main(sys.argv[1:]))\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "protraction", "--seeds", "500", "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline() == "running\n"
        # The verb's work starts after its imports: wait for SciPy's libraries to be mapped
        # (numpy's own "libscipy_openblas" is not under a scipy/ folder).
        probe = Path(f"/proc/{proc.pid}/maps")
        for _ in range(600):
            if "/scipy/" in probe.read_text() or proc.poll() is not None:
                break
            time.sleep(0.1)
        time.sleep(delay)
        assert proc.poll() is None, "the protraction ended before it was interrupted"
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()  # reaped, its pipes closed
    assert proc.returncode == 130, err
    assert err == "strideplan protraction: interrupted\n"
    assert "Traceback" not in err
