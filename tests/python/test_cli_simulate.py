"""``strideplan simulate`` as a user meets it, and the figure of a closed-loop run.

Checked: the JSON of a short run is :meth:`SimResult.to_dict` of :func:`strideplan.sim.simulate`
called with the same arguments (the same seed, the same numbers; the wall-clock timings aside),
alone on stdout, and the exit code says whether the robot fell; ``--plot`` writes a PNG of the
figure's size whose lines are the run's arrays; ``--video`` a GIF of one frame per 1/30 s of the
run; ``--export-model`` an MJCF that MuJoCo loads with the robot's total mass; every bad input is
exit code 2 with one line on stderr, nothing written and, for a bad output path, nothing
simulated; an existing file is kept without ``--force``; a missing extra names it; Ctrl-C is exit
code 130.
"""

from __future__ import annotations

import contextlib
import inspect
import io
import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
from PIL import Image

from strideplan.cli import main
from strideplan.cli.simulate import DEFAULTS, bus_voltage
from strideplan.plot.closedloop import JOINTS, plot_closed_loop
from strideplan.sim import video
from strideplan.sim.loop import SimResult, simulate
from strideplan.sim.robot import RobotSpec, robot_mjcf

SECONDS = 0.5
SEED = 3
#: Keys the JSON must have (the verb's documented metrics).
KEYS = (
    "fell",
    "mean_speed",
    "max_speed_held",
    "max_torque_ratio",
    "saturated_share",
    "max_voltage",
    "max_winding_temp",
    "cost_of_transport",
    "tick_us",
    "mpc_ms",
)
#: Wall-clock measurements: the same run gives other numbers.
TIMINGS = ("tick_us", "mpc_ms")


def _main(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's usage errors
            code = int(exc.code or 0)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def direct() -> SimResult:
    return simulate("sdfe", 2.0, SECONDS, seed=SEED)


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, str, str, Path]:
    d = tmp_path_factory.mktemp("simulate")
    argv = ["simulate", "--seconds", str(SECONDS), "--seed", str(SEED), "--no-progress"]
    argv += ["--json", "--plot", str(d / "run.png"), "--video", str(d / "run.gif")]
    return (*_main(argv), d)


# ------------------------------------------------------------------------------- a run
def test_json_is_the_results_dict(cli_run: tuple[int, str, str, Path], direct: SimResult) -> None:
    code, out, _err, _d = cli_run
    data = json.loads(out)  # the whole of stdout
    for key in KEYS:
        assert key in data
    want = json.loads(json.dumps(direct.to_dict()))
    assert set(data) == set(want)
    for key in set(want) - set(TIMINGS):
        assert data[key] == want[key], key
    assert set(data["max_torque_ratio"]) == set(JOINTS)
    assert code == (1 if data["fell"] else 0)


def test_json_run_reports_its_files_on_stderr(cli_run: tuple[int, str, str, Path]) -> None:
    _code, _out, err, d = cli_run
    lines = err.splitlines()
    assert f"wrote figure {d / 'run.png'}" in lines
    (line,) = [ln for ln in lines if ln.startswith("wrote video")]
    assert "(15 frames, " in line
    assert line.endswith(("mujoco (egl))", "mujoco (osmesa))", "mujoco (glfw))", "matplotlib)"))


def test_plot_is_a_png_of_the_figures_size(cli_run: tuple[int, str, str, Path]) -> None:
    with Image.open(cli_run[3] / "run.png") as im:
        assert im.format == "PNG"
        assert im.size == (900, 900)  # 10 x 10 inches at 90 dpi


def test_video_has_a_frame_per_thirtieth_of_a_second(
    cli_run: tuple[int, str, str, Path], direct: SimResult
) -> None:
    # The ticks run from 0 to 0.499 s: frames at 0, 1/30, ..., 14/30 s.
    span = float(direct.t[-1] - direct.t[0])
    assert span == pytest.approx(SECONDS - 1e-3)
    want = int(np.floor(span * 30.0)) + 1
    assert want == 15
    with Image.open(cli_run[3] / "run.gif") as im:
        assert im.n_frames == want
        assert im.size == (640, 360)
        frames = []
        for k in (0, want - 1):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=int))
    assert np.abs(frames[0] - frames[1]).sum() > 0


def test_human_output_is_a_table_of_the_metrics(tmp_path: Path) -> None:
    code, out, err = _main(["simulate", "--seconds", "0.2", "--no-progress"])
    assert err == ""
    lines = out.splitlines()
    assert lines[0].startswith("sdfe at 2 m/s, 0.2 s, bus 48 V")
    rows = dict(ln.strip().split("  ", 1) for ln in lines[1:])
    assert list(rows) == [
        "fell",
        "mean speed",
        "max speed held",
        "torque / limit",
        "saturated",
        "max voltage",
        "max winding temp",
        "cost of transport",
        "tick",
        "MPC solve",
    ]
    assert code == (1 if rows["fell"].strip().startswith("yes") else 0)
    assert list(tmp_path.iterdir()) == []


def test_unlimited_bus(direct: SimResult) -> None:
    assert bus_voltage("inf") == bus_voltage("unlimited") == bus_voltage(" INF ") == math.inf
    assert bus_voltage("36") == 36.0
    code, out, err = _main(
        ["simulate", "--seconds", "0.2", "--bus-voltage", "unlimited", "--json", "--no-progress"]
    )
    assert code in (0, 1), err
    data = json.loads(out)
    assert data["bus_voltage"] is None  # infinity in JSON
    want = simulate("sdfe", 2.0, 0.2, bus_voltage=math.inf).to_dict()
    assert data["saturated_share"] == want["saturated_share"]
    assert data["max_voltage"] == want["max_voltage"]


def test_defaults_are_the_simulations() -> None:
    params = inspect.signature(simulate).parameters
    for name, value in DEFAULTS.items():
        assert params[name].default == value, name


def test_figure_lines_are_the_runs_arrays(direct: SimResult) -> None:
    fig = plot_closed_loop(direct)
    lines = {ln.get_gid(): ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid()}
    np.testing.assert_array_equal(lines["speed"].get_ydata(), direct.vx)
    np.testing.assert_array_equal(lines["command"].get_ydata(), direct.command_speed)
    for j, joint in enumerate(JOINTS):
        np.testing.assert_array_equal(lines[f"tau_cmd_{joint}"].get_ydata(), direct.tau_cmd[:, j])
        np.testing.assert_array_equal(
            lines[f"tau_applied_{joint}"].get_ydata(), direct.tau_applied[:, j]
        )
    for leg in ("front", "rear"):
        td = np.array([(t, foot - sh) for t, lg, foot, sh in direct.touchdowns if lg == leg])
        drawn = lines[f"touchdown_{leg}"]
        np.testing.assert_allclose(np.asarray(drawn.get_xdata(), dtype=float), td[:, 0])
        np.testing.assert_allclose(np.asarray(drawn.get_ydata(), dtype=float), td[:, 1])
    assert direct.touchdowns  # the run stepped
    bands = {c.get_gid() for ax in fig.axes for c in ax.collections}
    assert {f"interval_{j}" for j in JOINTS} <= bands


# ------------------------------------------------------------------------------- the model
def test_export_model_loads_with_the_robots_mass(tmp_path: Path) -> None:
    out = tmp_path / "robot.xml"
    code, stdout, err = _main(["simulate", "--export-model", str(out), "--body-mass", "20"])
    assert code == 0, err
    assert f"wrote {out}" in stdout
    spec = RobotSpec.thesis(body_mass=20.0)
    assert out.read_text() == robot_mjcf(spec)
    model = mujoco.MjModel.from_xml_path(str(out))
    assert float(model.body_mass.sum()) == pytest.approx(spec.total_mass, rel=1e-12)
    assert spec.total_mass == pytest.approx(17.5 - RobotSpec.thesis().body_mass + 20.0)
    # Kept without --force; replaced with it.
    out.write_text("old")
    code, _out, err = _main(["simulate", "--export-model", str(out)])
    assert code == 2
    assert len(err.splitlines()) == 1
    assert "--force" in err
    assert out.read_text() == "old"
    code, _out, err = _main(["simulate", "--export-model", str(out), "--force", "--json"])
    assert code == 0, err
    model = mujoco.MjModel.from_xml_path(str(out))
    assert float(model.body_mass.sum()) == pytest.approx(17.5, rel=1e-12)


def test_export_model_needs_no_extra(tmp_path: Path) -> None:
    code = (
        "import sys\n"
        "for name in ('mujoco', 'osqp', 'scipy', 'matplotlib'):\n"
        "    sys.modules[name] = None\n"
        "from strideplan.cli import main\n"
        "sys.exit(main(['simulate', '--export-model', 'robot.xml']))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "robot.xml").read_text() == robot_mjcf(RobotSpec.thesis())


# ------------------------------------------------------------------------------- bad input
#: (arguments, words of the one-line message); ``{d}`` is an empty folder.
BAD_INPUT = [
    (["--speed", "-1"], "speed"),
    (["--speed", "0"], "speed"),
    (["--speed", "100"], "speed"),
    (["--speed", "nan"], "finite"),
    (["--seconds", "0"], "seconds"),
    (["--seconds", "1e6"], "seconds"),
    (["--ramp", "-0.5"], "ramp"),
    (["--ramp", "1e3"], "ramp"),
    (["--body-mass", "0"], "body_mass"),
    (["--body-mass", "1e5"], "body_mass"),
    (["--bus-voltage", "-48"], "bus_voltage"),
    (["--bus-voltage", "0"], "bus_voltage"),
    (["--bus-voltage", "lots"], "expected a voltage"),
    (["--seed", "-1"], "seed"),
    (["--controller", "pid"], "invalid choice"),
    (["--export-model", "{d}/robot.xml", "--body-mass", "-3"], "body_mass"),
    (["--export-model", "{d}/missing/robot.xml"], "does not exist"),
    (["--export-model", "{d}/robot.xml", "--plot", "{d}/p.png"], "runs nothing"),
]
#: Bad outputs: refused before anything is simulated.
BAD_OUTPUT = [
    (["--plot", "{d}/missing/p.png"], "does not exist"),
    (["--plot", "{d}/p.txt"], "must end in .png"),
    (["--plot", "{d}/folder.png"], "is a folder"),
    (["--video", "{d}/v.avi"], "must end in .gif, .mp4"),
    (["--video", "{d}/missing/v.gif"], "does not exist"),
    (["--video", "{d}/folder.gif"], "is a folder"),
]


def _refuses(argv: list[str], words: str, d: Path) -> None:
    before = sorted(d.rglob("*"))
    code, out, err = _main(["simulate", *(a.replace("{d}", str(d)) for a in argv)])
    assert code == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err  # no traceback
    assert lines[0].startswith("strideplan simulate: error: ")
    assert words in lines[0]
    assert sorted(d.rglob("*")) == before  # nothing written


@pytest.mark.parametrize(("argv", "words"), BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
def test_bad_input_is_one_line(tmp_path: Path, argv: list[str], words: str) -> None:
    _refuses(
        [*argv, "--plot", "{d}/p.png"] if "--export-model" not in argv else argv, words, tmp_path
    )


def _no_simulation(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    calls: list[Any] = []
    # The module (the package's attribute of that name is the function).
    module = sys.modules["strideplan.sim.loop"]
    monkeypatch.setattr(module, "simulate", lambda *a, **k: calls.append((a, k)))
    return calls


@pytest.mark.parametrize(("argv", "words"), BAD_OUTPUT, ids=[" ".join(a) for a, _ in BAD_OUTPUT])
def test_bad_output_is_refused_before_the_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, argv: list[str], words: str
) -> None:
    calls = _no_simulation(monkeypatch)
    (tmp_path / "folder.png").mkdir()
    (tmp_path / "folder.gif").mkdir()
    _refuses(argv, words, tmp_path)
    assert calls == []


@pytest.mark.parametrize("option", ["--plot", "--video"])
def test_an_existing_output_is_kept_without_force(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, option: str
) -> None:
    calls = _no_simulation(monkeypatch)
    path = tmp_path / ("old.png" if option == "--plot" else "old.gif")
    path.write_bytes(b"old")
    code, out, err = _main(["simulate", option, str(path)])
    assert code == 2
    assert out == ""
    assert len(err.splitlines()) == 1
    assert "exists; pass --force" in err
    assert path.read_bytes() == b"old"
    assert calls == []


def test_no_opengl_and_no_matplotlib_is_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls = _no_simulation(monkeypatch)
    monkeypatch.setattr(video, "gl_backend", lambda: None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    code, out, err = _main(["simulate", "--video", str(tmp_path / "v.gif")])
    assert code == 2
    assert out == ""
    assert len(err.splitlines()) == 1
    assert 'install the plot extra: pip install ".[plot]"' in err
    assert list(tmp_path.iterdir()) == []
    assert calls == []


def test_mp4_without_ffmpeg_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    calls = _no_simulation(monkeypatch)
    monkeypatch.setattr(video, "ffmpeg_program", lambda: None)
    code, _out, err = _main(["simulate", "--video", str(tmp_path / "v.mp4")])
    assert code == 2
    assert len(err.splitlines()) == 1
    assert "ffmpeg" in err
    assert calls == []


def test_without_the_sim_extra_is_one_line(tmp_path: Path) -> None:
    code = (
        "import sys\n"
        "sys.modules['mujoco'] = None\n"
        "from strideplan.cli import main\n"
        "sys.exit(main(['simulate', '--plot', 'p.png']))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, check=False
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    (line,) = proc.stderr.splitlines()
    assert line.startswith("strideplan simulate: error: ")
    assert 'install the sim extra: pip install ".[sim]"' in line
    assert "mujoco" in line
    assert list(tmp_path.iterdir()) == []


# Where the child stops to say it is there: between ticks (after the 100th), or inside an MPC
# solve made to run for minutes (OSQP takes SIGINT over while it solves and returns
# "interrupted" instead of raising).
_CTRL_C_AT = {
    "tick": (
        "from strideplan.sim.robot import Robot\n"
        "step, ticks = Robot.step, [0]\n"
        "def hook(self, tau):\n"
        "    step(self, tau)\n"
        "    ticks[0] += 1\n"
        "    if ticks[0] == 100:\n"
        "        print('there', flush=True)\n"
        "Robot.step = hook\n"
    ),
    "mpc_solve": (
        "from strideplan.sim.srb_mpc import SrbMpc\n"
        "solve, calls = SrbMpc.solve, [0]\n"
        "def hook(self, *args):\n"
        "    calls[0] += 1\n"
        "    if calls[0] == 3:\n"
        "        self._solver.update_settings(eps_abs=1e-300, eps_rel=0.0, max_iter=10**9)\n"
        "        print('there', flush=True)\n"
        "    return solve(self, *args)\n"
        "SrbMpc.solve = hook\n"
    ),
}


@pytest.mark.parametrize("where", sorted(_CTRL_C_AT))
def test_ctrl_c_is_one_line_and_exit_130(tmp_path: Path, where: str) -> None:
    """SIGINT once the simulation runs, between ticks or inside an MPC solve: one line on
    stderr, exit code 130, no figure."""
    code = (
        "import signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "from strideplan.cli import main\n" + _CTRL_C_AT[where] + "print('running', flush=True)\n"
        "sys.exit(main(sys.argv[1:]))\n"
    )
    argv = ["simulate", "--seconds", "600", "--no-progress", "--plot", "p.png"]
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline() == "running\n"
        assert proc.stdout.readline() == "there\n"
        if where == "mpc_solve":
            time.sleep(0.3)  # well inside the solve, which runs for minutes unless interrupted
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130
    assert err.splitlines() == ["strideplan simulate: interrupted"]
    assert list(tmp_path.iterdir()) == []
