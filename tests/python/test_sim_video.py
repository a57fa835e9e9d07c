"""Videos of closed-loop runs (strideplan.sim.video), from trajectories recorded on the robot model.

The trajectories are made here with :class:`strideplan.sim.robot.Robot` alone: the standing
start, carried forward at a constant speed (the trunk's ``x`` coordinate only), so a camera that
follows the robot sees the robot still and the ground moving under it. Checked: the number of
frames (one every ``1/fps`` seconds of the run), their size, that they change, that the robot
stays where the following view puts it (the stick figure's trunk where its projection says, the
rendered legs in the same place in every frame), the renderer chosen without OpenGL, MP4 frames
decoded by ffmpeg, bad paths and arguments refused before any work, and an interrupted write
leaving an existing file as it was.
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from strideplan.errors import MissingExtraError, OutputPathError, SimInputError, SizeLimitError
from strideplan.sim import video
from strideplan.sim.loop import simulate
from strideplan.sim.robot import Robot, RobotSpec

W, H = 320, 180
FPS = 20.0
SPEED = 2.0  # m/s of the carried robot
TRUNK_RGB = np.array([64, 64, 71])  # video's trunk colour, 0.25 0.25 0.28
FRONT_RGB = np.array([31, 120, 181])  # the front leg's, 0.12 0.47 0.71


@pytest.fixture(scope="module")
def run() -> SimpleNamespace:
    """0.3 s at 1 kHz (ticks at 1 ms ... 300 ms) of the standing robot carried forward."""
    robot = Robot(RobotSpec.thesis())
    robot.reset(feet={"front": 0.05, "rear": -0.05})
    q0 = np.array(robot.data.qpos, dtype=float)
    t = np.arange(1, 301) * 1e-3
    qpos = np.tile(q0, (t.size, 1))
    qpos[:, 0] += SPEED * t
    return SimpleNamespace(
        t=t, qpos=qpos, vx=np.full(t.size, SPEED), body_mass=None, ground_step=None
    )


def _frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB"), dtype=int))
        return out


def _near(frame: np.ndarray, rgb: np.ndarray, tol: float = 30.0) -> np.ndarray:
    return np.asarray(np.linalg.norm(frame - rgb, axis=2) < tol)


def test_frame_count_and_ticks() -> None:
    # 0.299 s from the first tick to the last: frames at 0, 50, ..., 250 ms after the first.
    t = np.arange(1, 301) * 1e-3
    ticks = video.frame_ticks(t, FPS)
    assert ticks.tolist() == [0, 50, 100, 150, 200, 250]
    assert video.frame_count(0.299, FPS) == 6
    assert video.frame_count(0.3, FPS) == 7  # a frame at the very end
    assert video.frame_count(0.0, FPS) == 1


def test_stick_figure_gif_follows_the_robot(run: SimpleNamespace, tmp_path: Path) -> None:
    out = video.write_video(
        run, tmp_path / "run.gif", fps=FPS, width=W, height=H, renderer="matplotlib"
    )
    assert out.renderer == "matplotlib"
    assert out.frames == 6
    frames = _frames(out.path)
    assert len(frames) == 6
    assert all(f.shape == (H, W, 3) for f in frames)
    below = slice(H // 2, H)  # the ground, below the text line
    for a, b in itertools.pairwise(frames):
        assert np.abs(a[below] - b[below]).sum() > 0  # the ground moves under the robot
    # The trunk (a capsule between the shoulders, its middle com_offset behind the COM) is drawn
    # where the view that follows the COM puts it: 1.2 m of the frame's height, the COM
    # VIEW_DROP above the frame's middle.
    spec = RobotSpec.thesis()
    scale = H / 1.2
    robot = Robot(spec)
    robot.reset(feet={"front": 0.05, "rear": -0.05})
    com = robot.com()
    mid = np.array(robot.data.qpos[:2]) - [spec.com_offset, 0.0]
    want_x = W / 2 + (mid[0] - com[0]) * scale
    want_y = H / 2 - (mid[1] - com[1] - video.VIEW_DROP) * scale
    for f in frames:
        ys, xs = np.nonzero(_near(f, TRUNK_RGB, tol=15.0))
        assert xs.size > 50
        assert xs.mean() == pytest.approx(want_x, abs=3.0)
        assert ys.mean() == pytest.approx(want_y, abs=3.0)


def test_mujoco_gif_follows_the_robot(run: SimpleNamespace, tmp_path: Path) -> None:
    out = video.write_video(
        run, tmp_path / "run.gif", fps=FPS, width=W, height=H, renderer="mujoco"
    )
    assert out.renderer.startswith("mujoco (")
    frames = _frames(out.path)
    assert len(frames) == out.frames == 6
    below = slice(H // 2, H)
    for a, b in itertools.pairwise(frames):
        assert np.abs(a[below] - b[below]).sum() > 0
    # The camera follows the COM: the front leg's pixels stay put while the robot travels
    # 0.5 m (some 60 pixels at this distance) between the first frame and the last.
    centres = []
    for f in frames:
        ys, xs = np.nonzero(_near(f, FRONT_RGB, tol=60.0))
        assert xs.size > 20
        centres.append((xs.mean(), ys.mean()))
    spread = np.ptp(np.array(centres), axis=0)
    assert spread.max() < 2.0


@pytest.mark.parametrize("renderer", ["mujoco", "matplotlib"])
def test_a_ground_step_keeps_the_robot_in_view(
    run: SimpleNamespace, tmp_path: Path, renderer: str
) -> None:
    # The step's ground is a box a kilometre long: the robot (0.1 m past the step's edge, 5 cm
    # lower) must still be drawn, not clipped away.
    stepped = SimpleNamespace(**{**vars(run), "ground_step": (-0.1, 0.05)})
    stepped.qpos = run.qpos.copy()
    stepped.qpos[:, 1] -= 0.05
    out = video.write_video(
        stepped, tmp_path / "step.gif", fps=FPS, width=W, height=H, renderer=renderer
    )
    for f in _frames(out.path):
        assert _near(f, FRONT_RGB, tol=60.0).sum() > 20


def test_a_runs_ground_step_is_filmed(tmp_path: Path) -> None:
    # The stick figure fills the step's raised ground (a box) in light grey, 0.8; a flat ground
    # has no box.
    step_grey = np.array([204, 204, 204])
    for ground_step, drawn in (((0.2, 0.05), True), (None, False)):
        result = simulate("sdfe", 2.0, 0.1, ground_step=ground_step)
        out = video.write_video(
            result, tmp_path / "run.gif", fps=FPS, width=W, height=H, renderer="matplotlib"
        )
        first = _frames(out.path)[0]
        assert bool(_near(first, step_grey, tol=8.0).sum() > 500) == drawn
        out.path.unlink()


def test_without_opengl_the_stick_figure_is_drawn(
    run: SimpleNamespace, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(video, "gl_backend", lambda: None)
    out = video.write_video(run, tmp_path / "run.gif", fps=FPS, width=W, height=H)
    assert out.renderer == "matplotlib"


def test_mujoco_gl_disable_means_no_opengl() -> None:
    code = "from strideplan.sim.video import gl_backend; print(gl_backend())"
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "MUJOCO_GL": "disable"},
    )
    assert proc.stdout.strip() == "None"


def test_mp4_frames_decode(run: SimpleNamespace, tmp_path: Path) -> None:
    out = video.write_video(run, tmp_path / "run.mp4", fps=FPS, width=W, height=H)
    program = video.ffmpeg_program()
    assert program is not None
    raw = subprocess.run(
        [program, "-v", "error", "-i", str(out.path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
        capture_output=True,
        check=True,
    ).stdout
    assert len(raw) == out.frames * W * H * 3
    frames = np.frombuffer(raw, dtype=np.uint8).reshape(out.frames, H, W, 3).astype(int)
    assert np.abs(frames[0, H // 2 :] - frames[-1, H // 2 :]).sum() > 0


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("run.avi", "must end in .gif, .mp4"),
        ("missing/run.gif", "does not exist"),
        ("folder.gif", "is a folder"),
    ],
)
def test_bad_paths_are_refused_before_any_work(tmp_path: Path, name: str, words: str) -> None:
    (tmp_path / "folder.gif").mkdir()
    # The run is never read: an object without its attributes would fail with AttributeError.
    with pytest.raises(OutputPathError, match=words):
        video.write_video(object(), tmp_path / name)
    assert [p.name for p in tmp_path.iterdir()] == ["folder.gif"]
    assert list((tmp_path / "folder.gif").iterdir()) == []


@pytest.mark.parametrize(
    ("kw", "words"),
    [
        ({"fps": 0.0}, "fps"),
        ({"fps": float("nan")}, "fps"),
        ({"width": 8}, "width"),
        ({"height": 320.5}, "height"),
    ],
)
def test_bad_sizes_are_refused(tmp_path: Path, kw: dict[str, float], words: str) -> None:
    with pytest.raises(SimInputError, match=words):
        video.write_video(object(), tmp_path / "run.gif", **kw)  # type: ignore[arg-type]
    assert sorted(tmp_path.iterdir()) == []


def test_a_qpos_of_another_model_is_refused(run: SimpleNamespace, tmp_path: Path) -> None:
    bad = SimpleNamespace(**{**vars(run), "qpos": run.qpos[:, :5]})
    with pytest.raises(SimInputError, match="coordinates"):
        video.write_video(bad, tmp_path / "run.gif", renderer="matplotlib")
    assert sorted(tmp_path.iterdir()) == []


def test_too_many_frames_are_refused(run: SimpleNamespace, tmp_path: Path) -> None:
    # 16 s at 240 frames per second: 3,841 frames.
    t = np.linspace(0.0, 16.0, 1601)
    long = SimpleNamespace(**{**vars(run), "t": t, "qpos": np.tile(run.qpos[0], (t.size, 1))})
    with pytest.raises(SizeLimitError, match="3,841 frames"):
        video.write_video(long, tmp_path / "run.gif", fps=240.0, renderer="matplotlib")
    assert sorted(tmp_path.iterdir()) == []


def test_mp4_without_ffmpeg_is_one_clear_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(video, "ffmpeg_program", lambda: None)
    with pytest.raises(MissingExtraError, match="ffmpeg") as err:
        video.check_video(tmp_path / "run.mp4")
    assert "\n" not in str(err.value)
    assert sorted(tmp_path.iterdir()) == []


def test_no_opengl_and_no_matplotlib_is_one_clear_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(video, "gl_backend", lambda: None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingExtraError, match=r'pip install "\.\[plot\]"'):
        video.check_video(tmp_path / "run.gif")
    with pytest.raises(MissingExtraError, match="OpenGL"):
        video.check_video(tmp_path / "run.gif", renderer="mujoco")


def test_an_interrupted_write_keeps_the_old_file(run: SimpleNamespace, tmp_path: Path) -> None:
    path = tmp_path / "run.gif"
    path.write_bytes(b"old")

    def stop(done: int, _total: int) -> None:
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        video.write_video(run, path, fps=FPS, width=W, height=H, progress=stop)
    assert path.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.gif"]  # no temporary left
