"""The command line as a user meets it: errors, JSON output, help pages, output files.

Checked: every bad input of the error table ends with exit code 2 and one line on stderr (no
traceback, nothing on stdout); every verb with ``--json`` prints JSON and nothing else on stdout,
also with a figure; list options take negative numbers; output paths are checked before the work
and written whole; every verb's help has a description and no markup.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import strideplan as sp
from strideplan.cli import build_parser, main
from strideplan.cli import validate as cli_validate


def _run(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse: usage errors, --help
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("cli")
    (d / "not-json.txt").write_text("{\n")
    (d / "not-leg.json").write_text('{"name": "x"}')
    (d / "empty.csv").write_text("")
    (d / "three.csv").write_text("Fx,Fy,Fz\n1,2,3\n")
    (d / "words.csv").write_text("Fx,Fy\n1,a\n")
    (d / "junk.sptable").write_bytes(b"not a table")
    return d


#: (argv, words the one-line message must contain). ``{d}`` is the folder of the files above.
BAD_INPUT = [
    (["tabulate", "--leg", "{d}/not-json.txt", "-o", "{d}/t.sptable"], "not JSON"),
    (["tabulate", "--leg", "{d}/not-leg.json", "-o", "{d}/t.sptable"], "does not describe a leg"),
    (["tabulate", "--leg", "nowhere", "-o", "{d}/t.sptable"], "unknown leg"),
    (["tabulate", "--x=-0.3,0.3,100000", "-o", "{d}/t.sptable"], "--max-cells"),
    (["tabulate", "--x", "-0.3,0.3", "-o", "{d}/t.sptable"], "START,STOP,COUNT"),
    (["tabulate", "--x", "0.3,-0.3,10", "-o", "{d}/t.sptable"], "START < STOP"),
    (["tabulate", "--x", "a,b,c", "-o", "{d}/t.sptable"], "expected numbers"),
    (["tabulate", "-o", "{d}/missing/t.sptable"], "does not exist"),
    (["tabulate", "-o", "{d}"], "is a folder"),
    (["tabulate"], "required"),
    (["tabulate", "--bogus", "-o", "{d}/t.sptable"], "unrecognized"),
    (["validate", "--timestep", "0", "--no-mujoco"], "--timestep"),
    (["validate", "--refine", "0", "--no-mujoco"], "--refine"),
    (["validate", "--samples", "1", "--no-mujoco"], "--samples"),
    (["forcemap", "--velocity", "-2"], "--velocity"),
    (["forcemap", "--velocity", "500", "--configs", "20", "--grid", "20", "20"], "hold the body"),
    (["forcemap", "--grid", "100000", "100000"], "--max-cells"),
    (["forcemap", "--configs", "10000000"], "--max-configs"),
    (["forcemap", "--limits", "-1,2", "--configs", "20", "--grid", "20", "20"], "--limits"),
    (["envelope", "--n", "0"], "--n"),
    (["envelope", "--velocity", "-1"], "--velocity"),
    (["envelope", "--height", "0.2"], "no stance"),
    (["study", "height", "--heights", "0.1", "0.2", "--out", "{d}"], "no stance"),
    (["study", "speed", "--velocities", "0", "--out", "{d}"], "--velocities"),
    (["study", "height", "--out", "{d}/missing"], "does not exist"),
    (["compare", "--variant", "link:9:0.01", "--out", "{d}"], "no link 9"),
    (["compare", "--variant", "gear:x", "--out", "{d}"], "bad variant"),
    (["compare", "--variant", "wings:2", "--out", "{d}"], "bad variant"),
    (["compare", "--out", "{d}"], "--variant"),
    (["plan", "--preload", "-100"], "--preload"),
    (["plan", "--velocity", "50"], "outside the table's range"),
    (["plan", "--forces", "{d}/empty.csv"], "no force samples"),
    (["plan", "--forces", "{d}/three.csv"], "two numbers"),
    (["plan", "--forces", "{d}/words.csv"], "two numbers"),
    (["plan", "--forces", "{d}/nothing.csv"], "cannot read"),
    (["plan", "--table", "{d}/junk.sptable"], "table"),
    (["plan", "--plot", "/nonexistent/dir/x.png"], "does not exist"),
    (["plan", "--plot", "{d}/x.jpg"], ".pdf"),
    (["plan", "--max-samples", "10"], "--max-samples"),
    (["plan", "--load-limit", "-3"], "finite force > 0"),
    (["plan", "--load-limit", "nan"], "finite force > 0"),
    (["plan", "--load-limit", "heavy"], "'front'/'rear'"),
    (["hopper", "--angle", "95", "--no-progress"], "degrees"),
    (["hopper", "--plot", "hop.png", "--no-progress"], "folder"),
    (["hopper", "--leg-length", "-1", "--no-progress"], "leg_length"),
    (["thermal", "--stride", "-1"], "stride"),
    (["thermal", "--plot", "{d}/t.gif"], ".pdf"),
    (["protraction", "--leg", "middle"], "invalid choice"),
    (["protraction", "--plot", "{d}/missing/p.png"], "does not exist"),
]


@pytest.mark.parametrize(("argv", "words"), BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
def test_bad_input_is_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str], files: Path, argv: list[str], words: str
) -> None:
    code, out, err = _run(capsys, [a.replace("{d}", str(files)) for a in argv])
    assert code == 2, (out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"strideplan {argv[0]}: error: "), err
    assert words in lines[0], err
    assert "Traceback" not in err
    assert not (files / "missing").exists()


def test_validate_without_mujoco_says_what_to_install(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(
        cli_validate.importlib.util,
        "find_spec",
        lambda name, *a: None if name == "mujoco" else real(name, *a),
    )
    code, out, err = _run(capsys, ["validate"])
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert "pip install 'mujoco>=3'" in err
    assert "--no-mujoco" in err


def test_a_real_process_reports_one_line(tmp_path: Path) -> None:
    """The installed entry point: exit code 2 and one stderr line, no traceback."""
    bad = tmp_path / "leg.txt"
    bad.write_text("{")
    proc = subprocess.run(
        [sys.executable, "-m", "strideplan", "tabulate", "--leg", str(bad), "-o", "t.sptable"],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1
    assert "Traceback" not in proc.stderr


# ------------------------------------------------------------------------------- JSON output
#: Cheap arguments of every verb that has --json (a verb added without an entry fails below).
JSON_ARGS: dict[str, list[str]] = {
    "plan": [],
    "forcemap": ["--configs", "30", "--grid", "40", "40", "--max-speed"],
    "study": ["mpc", "--speeds", "4", "--repeats", "1"],
}


def _verbs() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def _json_verbs() -> list[str]:
    return sorted(
        name
        for name, p in _verbs().items()
        if any("--json" in a.option_strings for a in p._actions)
    )


def test_every_json_verb_has_cheap_arguments() -> None:
    assert set(_json_verbs()) == set(JSON_ARGS)


@pytest.mark.parametrize("verb", _json_verbs())
@pytest.mark.parametrize("plot", [False, True], ids=["text", "with_plot"])
def test_json_is_all_of_stdout(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, verb: str, plot: bool
) -> None:
    argv = [verb, *JSON_ARGS[verb], "--json"]
    if plot:
        argv += ["--plot", str(tmp_path / f"{verb}.png")]
    code, out, _err = _run(capsys, argv)
    assert code in (0, 1)
    data = json.loads(out)  # the whole of stdout, nothing before or after
    assert isinstance(data, dict)
    assert (tmp_path / f"{verb}.png").exists() == plot


# ------------------------------------------------------------------------------- list options
def test_list_options_take_negative_numbers(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "t.sptable"
    for x_args in (["--x", "-0.25,0.25,12"], ["--x=-0.25,0.25,12"]):
        code, stdout, err = _run(
            capsys,
            [
                "tabulate",
                *x_args,
                "--heights",
                "0.45",
                "--limits",
                "20,100",
                "-o",
                str(out),
                "--force",  # the second spelling replaces the first one's table
                "--no-progress",
            ],
        )
        assert code == 0, err
        assert "wrote" in stdout
        table = sp.load_table(out)
        assert table.x[0] == pytest.approx(-0.25)
        assert table.n_positions == 12
        assert table.limits == (20.0, 100.0)


def test_plan_reads_a_csv_with_the_header_its_help_names(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    table = sp.load_table(sp.shipped_table("front"))
    forces = table.f_zf(0.45, 5.0)[20:30] + np.array([0.0, 300.0])
    csv = tmp_path / "forces.csv"
    csv.write_text("Fx,Fy\n" + "\n".join(f"{fx},{fy}" for fx, fy in forces) + "\n")
    code, out, err = _run(capsys, ["plan", "--forces", str(csv), "--json"])
    assert code in (0, 1), err
    np.testing.assert_allclose(json.loads(out)["forces"], forces)


def test_plan_load_limit_is_the_planners_and_holds_every_sample(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """``--load-limit L`` plans as ``Planner(load_limit=L)``: just below the largest vertical
    foot force of the unlimited plan the stride moves or is lost; every sample's d_y <= L."""
    table = sp.load_table(sp.shipped_table("front"))
    code, out, err = _run(capsys, ["plan", "--json"])
    assert code == 0, err
    free = json.loads(out)
    f = np.asarray(free["forces"])
    s = f.shape[0]

    def d_y(k: int) -> np.ndarray:
        return np.asarray(f[:, 1] - table.f_zf(0.45, 5.0)[k : k + s, 1])

    limit = 0.999 * float(d_y(free["touchdown"]).max())
    code, out, err = _run(capsys, ["plan", "--json", "--load-limit", repr(limit)])
    assert code in (0, 1), err
    capped = json.loads(out)
    assert capped["load_limit"] == limit
    ref = sp.Planner(table, max_samples=64, load_limit=limit).plan(f, height=0.45, velocity=5.0)
    assert capped["feasible"] == ref.feasible
    assert capped["touchdown"] == ref.touchdown
    if ref.feasible:
        assert ref.touchdown != free["touchdown"]
        assert d_y(ref.touchdown).max() <= limit
    code, out, err = _run(capsys, ["plan", "--json", "--load-limit", "front"])
    assert code == 0, err
    assert json.loads(out)["load_limit"] == sp.envelope.RATED_LOAD_FRONT == 1000.0


# ------------------------------------------------------------------------------- output files
def test_an_existing_figure_is_replaced_whole(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    fig = tmp_path / "plan.svg"
    fig.write_text("old")
    code, _out, err = _run(capsys, ["plan", "--plot", str(fig)])
    assert code == 0, err
    assert fig.read_text().lstrip().startswith("<?xml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.svg"]  # no temporary left


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_every_figure_type(capsys: pytest.CaptureFixture[str], tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"env{suffix}"
    code, _out, err = _run(capsys, ["envelope", "--x", "-0.1", "--plot", str(out)])
    assert code == 0, err
    assert out.stat().st_size > 1000


# ------------------------------------------------------------------------------- help pages
@pytest.mark.parametrize("verb", sorted(_verbs()))
def test_help_is_written_for_users(capsys: pytest.CaptureFixture[str], verb: str) -> None:
    parser = _verbs()[verb]
    assert parser.description, f"{verb} has no description"
    code, out, _err = _run(capsys, [verb, "--help"])
    assert code == 0
    for markup in ("`", ":func:", ":class:", ":mod:", "design.md", "issue", "(default: None)"):
        assert markup not in out, (verb, markup)
    for action in parser._actions:
        if action.option_strings and action.dest != "help":
            assert action.help, (verb, action.option_strings)


def test_one_default_speed() -> None:
    """Every leg verb defaults to the thesis's 5 m/s (the hopper has its own nominal hop)."""
    verbs = _verbs()
    for verb in ("plan", "validate", "envelope", "forcemap", "study", "compare"):
        (action,) = [a for a in verbs[verb]._actions if a.dest == "velocity"]
        assert action.default == 5.0, verb
        assert "5 m/s" in (action.help or ""), verb


@pytest.mark.parametrize(
    ("option", "marker"),
    [
        ("--cmake-dir", "lib/cmake/strideplan/strideplanConfig.cmake"),
        ("--include-dir", "include/strideplan/strideplan.hpp"),
    ],
)
def test_cpp_package_dirs(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    option: str,
    marker: str,
) -> None:
    """``--cmake-dir`` / ``--include-dir`` print the wheel's C++ package directories and exit 0;
    without the package (a source tree) one line on stderr and exit code 2."""
    from strideplan import commands

    monkeypatch.setattr(commands, "_PACKAGE", tmp_path)
    code, out, err = _run(capsys, [option])
    assert code == 2
    assert out == ""
    assert err.startswith("strideplan: error: ")
    assert err.count("\n") == 1
    (tmp_path / marker).parent.mkdir(parents=True)
    (tmp_path / marker).write_text("")
    code, out, err = _run(capsys, [option])
    assert (code, err) == (0, "")
    assert Path(out.strip()) == (tmp_path / marker).parents[1 if option == "--include-dir" else 0]
