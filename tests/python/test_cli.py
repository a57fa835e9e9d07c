"""The command line as a user meets it: errors, JSON output, help pages, output files.

Checked: every bad input of the error table ends with exit code 2 and one line on stderr (no
traceback, nothing on stdout); every verb with ``--json`` prints JSON and nothing else on stdout,
also with a figure; list options take negative numbers; output paths are checked before the work
and written whole; every verb's help has a description and no markup; each study kind has its own
options. Options (list options, finite numbers), the extras and Ctrl-C: test_cli_options.py,
test_cli_extras.py.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import strideplan as sp
from strideplan.cli import build_parser, main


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
    (["forcemap", "--grid", "100,100,3"], "expected 2 numbers NX,NY"),
    (["forcemap", "--grid", "100,1.5"], "whole numbers"),
    (["forcemap", "--configs", "10000000"], "--max-configs"),
    (["forcemap", "--limits", "-1,2", "--configs", "20", "--grid", "20", "20"], "--limits"),
    (["envelope", "--n", "0"], "--n"),
    (["envelope", "--velocity", "-1"], "--velocity"),
    (["envelope", "--height", "0.2"], "no stance"),
    (["envelope", "--height", "inf"], "must be a finite number"),
    (["study"], "KIND"),
    (["study", "height", "--mass", "50", "--out", "{d}"], "unrecognized arguments: --mass 50"),
    (["study", "top-speed", "--out", "st"], "unrecognized arguments: --out st"),
    (["study", "mpc", "--heights", "0.4"], "unrecognized arguments: --heights"),
    (["study", "voltage", "--replay", "--out", "{d}"], "unrecognized arguments: --replay"),
    (["study", "mpc", "--speeds", "2,x"], "expected numbers"),
    (["study", "height", "--heights", "0.1", "0.2", "--out", "{d}"], "no stance"),
    (["study", "speed", "--velocities", "0", "--out", "{d}"], "--velocities"),
    (["study", "height", "--out", "{d}/missing"], "does not exist"),
    (["compare", "--variant", "link:9:0.01", "--out", "{d}"], "no link 9"),
    (["compare", "--variant", "gear:x", "--out", "{d}"], "bad variant"),
    (["compare", "--variant", "wings:2", "--out", "{d}"], "bad variant"),
    (["compare", "--out", "{d}"], "--variant"),
    (["compare", "--other", "{d}/missing.json", "--out", "{d}"], "does not exist"),
    (["compare", "--other", "nowhere", "--out", "{d}"], "unknown leg"),
    (["plan", "--preload", "-100"], "--preload"),
    (["plan", "--velocity", "50"], "outside the table's range"),
    (["plan", "--velocity", "nan"], "--velocity: must be a finite number, got 'nan'"),
    (["plan", "--velocity", "-inf"], "must be a finite number"),
    (["plan", "--gait", "30,1,0.2"], "expected 4 numbers"),
    (["plan", "--forces", "{d}/empty.csv"], "no force samples"),
    (["plan", "--forces", "{d}/three.csv"], "two numbers"),
    (["plan", "--forces", "{d}/words.csv"], "line 2: Fy = 'a' is not a number"),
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
    (["hopper", "--disturbance", "mass,wind", "--no-progress"], "invalid choice"),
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
    command = " ".join(argv[:2]) if argv[0] == "study" and len(argv) > 1 else argv[0]
    assert lines[0].startswith(f"strideplan {command}: error: "), err
    assert words in lines[0], err
    assert "Traceback" not in err
    assert not (files / "missing").exists()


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
#: Cheap arguments of every command that has --json (a command added without an entry fails
#: below); ``{tmp}`` is a fresh folder.
JSON_ARGS: dict[str, list[str]] = {
    "plan": [],
    "envelope": ["--x", "-0.1"],
    "forcemap": ["--configs", "30", "--grid", "40,40", "--max-speed"],
    "compare": ["--variant", "mass:0.1", "--configs", "30", "--no-progress", "--out", "{tmp}"],
    "thermal": ["--duration", "20"],
    "validate": ["--samples", "5"],
    "protraction": ["--seeds", "1", "--knots", "4", "--steps", "30", "--no-progress"],
    "hopper": ["--disturbance", "mass", "--no-progress"],
    "study height": ["--heights", "0.45", "--no-progress", "--out", "{tmp}"],
    "study speed": ["--velocities", "5", "--no-progress", "--out", "{tmp}"],
    "study mpc": ["--speeds", "4", "--repeats", "1"],
    "study top-speed": ["--step", "2"],
    "study voltage": ["--speeds", "3", "--out", "{tmp}"],
    "tabulate": ["--heights", "0.45", "--x", "-0.2,0.2,9", "-o", "{tmp}/t.sptable"],
    "export-c": [str(sp.shipped_table("front")), "-o", "{tmp}/front.h"],
    "sweep": ["{tmp}/sweep.toml", "--serial", "--no-progress"],
    "simulate": ["--seconds", "0.2", "--no-progress"],
}
#: The sweep's config for JSON_ARGS: two designs, two cheap metrics.
SWEEP_TOML = """
[sweep]
sampling = "grid"
[parameters]
point_mass = { values = [0.0, 0.1] }
[metrics]
names = ["leg_mass", "foot_inertia"]
[output]
path = "out"
"""


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
    return {} if sub is None else dict(sub.choices)


def _verbs() -> dict[str, argparse.ArgumentParser]:
    """Every command's parser: the verbs, and each study kind as ``"study KIND"``."""
    verbs = _subparsers(build_parser())
    kinds = {f"study {k}": p for k, p in _subparsers(verbs["study"]).items()}
    return {**verbs, **kinds}


def _options(parser: argparse.ArgumentParser) -> set[str]:
    return {s for a in parser._actions for s in a.option_strings}


def _json_verbs() -> list[str]:
    return sorted(name for name, p in _verbs().items() if "--json" in _options(p))


def test_every_json_verb_has_cheap_arguments() -> None:
    assert set(_json_verbs()) == set(JSON_ARGS)


def _plot_verbs() -> list[str]:
    """The --json commands whose --plot takes a figure file (the hopper's takes a folder)."""
    return [v for v in _json_verbs() if "--plot" in _options(_verbs()[v]) and v != "hopper"]


@pytest.mark.parametrize(
    ("verb", "plot"),
    [(v, False) for v in _json_verbs()] + [(v, True) for v in _plot_verbs()],
    ids=[f"{v}-text" for v in _json_verbs()] + [f"{v}-with_plot" for v in _plot_verbs()],
)
def test_json_is_all_of_stdout(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, verb: str, plot: bool
) -> None:
    (tmp_path / "sweep.toml").write_text(SWEEP_TOML)
    argv = [*verb.split(), *(a.replace("{tmp}", str(tmp_path)) for a in JSON_ARGS[verb]), "--json"]
    if plot:
        argv += ["--plot", str(tmp_path / "figure.png")]
    code, out, _err = _run(capsys, argv)
    assert code in (0, 1)
    data = json.loads(out)  # the whole of stdout, nothing before or after
    assert isinstance(data, dict)
    assert (tmp_path / "figure.png").exists() == plot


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
    code, out, _err = _run(capsys, [*verb.split(), "--help"])
    assert code == 0
    for markup in ("`", ":func:", ":class:", ":mod:", "design.md", "issue", "(default: None)"):
        assert markup not in out, (verb, markup)
    for action in parser._actions:
        if action.option_strings and action.dest != "help":
            assert action.help, (verb, action.option_strings)


def test_one_default_speed() -> None:
    """Every leg verb defaults to the thesis's 5 m/s (the hopper has its own nominal hop)."""
    verbs = _verbs()
    for verb in ("plan", "validate", "envelope", "forcemap", "study height", "compare"):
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


def test_top_level_help_lists_every_verb_and_study_kind(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _err = _run(capsys, ["--help"])
    assert code == 0
    verbs = _subparsers(build_parser())
    for verb in verbs:
        assert f"\n    {verb} " in out, verb  # its line: name, then the one-line summary
    assert {"export-c", "sweep"} <= set(verbs)
    code, out, _err = _run(capsys, ["study", "--help"])
    assert code == 0
    for kind in ("height", "speed", "mpc", "top-speed", "voltage"):
        assert f"\n  {kind} " in out, kind


#: Options of one study kind that no other kind has.
KIND_OPTIONS = {
    "height": "--heights",
    "speed": "--velocities",
    "mpc": "--replay",
    "top-speed": "--scaled-inertia",
    "voltage": "--out",
}


@pytest.mark.parametrize("kind", sorted(KIND_OPTIONS))
def test_study_help_shows_only_its_kinds_options(
    capsys: pytest.CaptureFixture[str], kind: str
) -> None:
    code, out, _err = _run(capsys, ["study", kind, "--help"])
    assert code == 0
    assert KIND_OPTIONS[kind] in out
    mine = _options(_verbs()[f"study {kind}"])
    for other, option in KIND_OPTIONS.items():
        if other != kind and option not in mine:
            assert option not in out, (kind, option)


def test_study_defaults_are_the_librarys() -> None:
    """The study options' defaults are the library's: the gait's read from MpcGait, the others
    written out in the CLI (so registering imports no study module)."""
    from strideplan.cli.hopper import DISTURBANCE_NAMES
    from strideplan.envelope import RATED_LOAD_FRONT
    from strideplan.hopper import DISTURBANCES
    from strideplan.mpc import RATED_FORCE_FRONT
    from strideplan.profiles import MpcGait

    mpc = {a.dest: a.default for a in _verbs()["study mpc"]._actions}
    gait = MpcGait()
    assert (mpc["mass"], mpc["legs"], mpc["frequency"]) == (
        gait.body_mass,
        gait.legs,
        gait.stride_frequency,
    )
    assert (mpc["stance_length"], mpc["fore_aft_impulse"], mpc["preload"]) == (
        gait.stance_length,
        gait.fore_aft_impulse,
        gait.preload,
    )
    assert mpc["f_max"] == RATED_FORCE_FRONT == RATED_LOAD_FRONT
    assert tuple(sorted(DISTURBANCES)) == DISTURBANCE_NAMES


# ------------------------------------------------------------------------------- output contents
def test_infeasible_plan_names_its_first_failure(capsys: pytest.CaptureFixture[str]) -> None:
    """A heavier body makes the gait infeasible; the output names the touchdown closest to
    feasible and the constraint its first failing sample breaks, which the leg's envelope at
    that state (a separate code path: Envelope.margin) confirms."""
    argv = ["plan", "--gait", "60,1,0.2,2.5"]
    code, out, err = _run(capsys, [*argv, "--json"])
    assert code == 1, err
    data = json.loads(out)
    fail = data["first_failure"]
    k, j = fail["touchdown"], fail["sample"]
    table = sp.load_table(sp.shipped_table("front"))
    forces = np.asarray(data["forces"])
    plan = sp.Planner(table, max_samples=64).plan(forces, height=0.45, velocity=5.0)
    cap = plan.capability
    assert cap is not None
    s = forces.shape[0]
    held = [
        next((i for i in range(s) if not cap[kk + i, i]), s) for kk in range(cap.shape[0] - s + 1)
    ]
    assert j == held[k] == max(held)
    margin, name = table.envelope(0.45, k + j, 5.0).margin(forces[j])
    assert name == fail["constraint"]
    assert margin == pytest.approx(fail["margin"], rel=1e-6, abs=1e-6)
    assert margin < 0
    code, out, _err = _run(capsys, argv)
    assert code == 1
    assert f"closest : touchdown {k} " in out
    assert f"fails   : sample {j} " in out
    assert f"on {name}, {-margin:.2f} N outside its envelope" in out


def test_feasible_plan_has_no_failure(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _err = _run(capsys, ["plan", "--json"])
    assert code == 0
    assert json.loads(out)["first_failure"] is None


def test_envelope_prints_the_state_it_used(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["envelope", "--x", "-0.1", "--height", "0.42", "--velocity", "3", "--friction", "0.6"]
    code, out, _err = _run(capsys, argv)
    assert code == 0
    assert out.splitlines()[0].startswith(
        "state : front leg, x = -0.1 m, h = 0.42 m, v = 3 m/s, mu = 0.6, |tau| <= 23.2, 134.56 N m"
    )
    code, out, _err = _run(capsys, [*argv, "--json"])
    data = json.loads(out)
    assert (data["x"], data["height"], data["velocity"], data["friction"]) == (-0.1, 0.42, 3, 0.6)
    env = sp.Leg.front().replace(friction=0.6).envelope(-0.1, 0.42, 3.0)
    np.testing.assert_allclose(data["F_zf"], env.F_zf)
    code, out, _err = _run(capsys, ["envelope", "--height", "0.42"])
    assert out.startswith("state : front leg, 50 states along the stride at h = 0.42 m, v = 5 m/s")


def test_forcemap_prints_units_and_counts_as_integers(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["forcemap", "--configs", "30", "--grid", "40,40"]
    code, out, _err = _run(capsys, [*argv, "--json"])
    assert code == 0
    data = json.loads(out)
    assert isinstance(data["n_configs"], int)
    assert isinstance(data["max_count"], int)
    code, out, _err = _run(capsys, argv)
    rows = {line.split()[0]: line.split()[1:] for line in out.splitlines()}
    assert rows["n_configs"] == [str(data["n_configs"]), "configurations"]
    assert rows["max_count"] == [str(data["max_count"]), "configurations"]
    assert rows["envelope_area"][1] == "N^2"
    assert rows["Fby_max"][1] == "N"
    assert rows["vertical_impulse"][1:] == ["N", "s"]
    assert rows["stance_time"][1] == "s"


def test_validate_explains_its_columns(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _err = _run(capsys, ["validate", "--samples", "5"])
    assert code == 0
    header = next(line for line in out.splitlines() if line.split()[:2] == ["j", "t"])
    legend = out[out.index("columns:") :]
    for column in header.replace("[s]", "").replace("[m]", "").split():
        assert column in legend, column


def test_validate_json_holds_both_checks(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = _run(capsys, ["validate", "--samples", "5", "--json"])
    assert code == 0, err
    data = json.loads(out)
    assert data["validated"] is True
    assert data["planner"]["feasible"] is True
    assert data["verification"]["min_margin"] > 0
    assert data["mujoco"]["max_error_pct"] <= 1.0
    assert len(data["mujoco"]["body_force"]) == len(data["forces"]) == 5
