"""A video of a closed-loop run: the recorded trajectory replayed on the robot's model.

:func:`write_video` draws one frame every ``1 / fps`` seconds of the run (the control tick at or
before each frame's time), with the time and the trunk's speed in a corner, by one of two
renderers:

* ``mujoco``: MuJoCo's offscreen OpenGL renderer (the renderer of ``mujoco.Renderer``) on the
  robot's model, from a camera beside the sagittal plane that follows the robot's centre of mass
  (looking along ``-z``, ``x`` to the right, ``y`` up, tilted down by :data:`CAMERA_TILT` so the
  ground shows). It needs a headless OpenGL: EGL (Debian ``libegl1`` with Mesa's
  ``libegl-mesa0`` and ``libgl1-mesa-dri``) or OSMesa (``libosmesa6``). ``MUJOCO_GL`` chooses
  one (``egl``, ``osmesa``, ``glfw`` on a desktop; ``disable`` forces the stick figure); unset, EGL
  then OSMesa are tried.
* ``matplotlib``: where no OpenGL context can be made, a stick figure of the same trajectory:
  each link of the model (a capsule) a line, the trunk, the feet and the ground, their positions
  from MuJoCo's forward kinematics of the recorded coordinates (no OpenGL needed), drawn on
  matplotlib's Agg canvas (the ``plot`` extra).

Formats, by the path's suffix (:data:`VIDEO_SUFFIXES`): ``.gif`` (Pillow, which matplotlib
brings; a looping animation), ``.mp4`` (H.264 by the ``ffmpeg`` program: the one on ``PATH``,
Debian's ``ffmpeg``, else the one the ``imageio-ffmpeg`` wheel ships). The path, its suffix and
what the format and a renderer need are checked before any frame is drawn
(:func:`check_video`); the file is written atomically (:func:`strideplan.outputs.atomic_write`).
"""

from __future__ import annotations

import ctypes.util
import functools
import importlib
import io
import math
import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._extras import has_module, require_extra
from ..errors import MissingExtraError, OutputPathError, SimInputError, SizeLimitError
from ..outputs import atomic_write, check_output
from ..progress import Progress, ProgressArg

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = [
    "CAMERA_TILT",
    "MAX_FRAMES",
    "RENDERERS",
    "VIDEO_SUFFIXES",
    "VIEW_DROP",
    "VIEW_HEIGHT",
    "Video",
    "check_video",
    "ffmpeg_program",
    "frame_count",
    "frame_ticks",
    "gl_backend",
    "write_video",
]

#: File types of videos, chosen by the path's suffix.
VIDEO_SUFFIXES = (".gif", ".mp4")
#: The renderers of :func:`write_video`, in the order tried.
RENDERERS = ("mujoco", "matplotlib")
#: Most frames of one video (two minutes at 30 frames per second): a GIF holds every frame
#: in memory while it is written.
MAX_FRAMES = 3600
#: Downward tilt of the camera from the horizontal [deg], so the ground plane shows.
CAMERA_TILT = 12.0
#: Height of the view's centre above the robot's centre of mass [m] (negative: below it, so that
#: the feet and the ground are in view).
VIEW_DROP = -0.2
#: Height of the stick figure's view [m] (its width follows from the frame's shape).
VIEW_HEIGHT = 1.2
# Camera distance from the centre of mass [m]: the half robot (0.6 m between the shoulders,
# 0.42 m high) fills about half of a 16:9 frame.
_CAMERA_DISTANCE = 1.9
# The model's extent [m] for rendering: the half robot's size (as MuJoCo finds it on a flat
# ground).
_EXTENT = 1.2
_GL_BACKENDS = ("egl", "osmesa", "glfw")
# Colours of the legs' links (the first part of their bodies' names) and of the trunk.
_LEG_RGBA = {"front": (0.12, 0.47, 0.71, 1.0), "rear": (1.0, 0.5, 0.05, 1.0)}
_TRUNK_RGBA = (0.25, 0.25, 0.28, 1.0)
# The shared library each headless backend loads (looked up before its module is imported: once
# PyOpenGL is imported for one platform, another cannot be tried in the same process).
_GL_LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}

Frame = NDArray[np.uint8]


@dataclass(frozen=True)
class Video:
    """A written video: its path, the renderer that drew it (``mujoco (egl)``,
    ``mujoco (osmesa)``, ``matplotlib``), its frames, frame rate [1/s] and size [pixels]."""

    path: Path
    renderer: str
    frames: int
    fps: float
    width: int
    height: int


def _check_size(fps: float, width: int, height: int) -> None:
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and 0 < fps <= 240):
        raise SimInputError(f"fps must be a number in (0, 240] frames per second, got {fps!r}")
    for name, n in (("width", width), ("height", height)):
        if not (isinstance(n, int) and not isinstance(n, bool) and 16 <= n <= 4096):
            raise SimInputError(f"the video {name} must be a whole number of pixels in [16, 4096]")


def frame_count(seconds: float, fps: float) -> int:
    """Frames of a video of a run ``seconds`` long: one at its start, then one every ``1/fps``
    seconds up to its end."""
    return math.floor(seconds * fps + 1e-9) + 1


def frame_ticks(t: ArrayLike, fps: float) -> NDArray[np.intp]:
    """The control tick shown in each frame of a run recorded at times ``t`` (ascending): the
    last tick at or before ``t[0] + k / fps``, for the :func:`frame_count` frames ``k``."""
    rec = np.asarray(t, dtype=float)
    if rec.ndim != 1 or rec.size == 0:
        raise SimInputError("the run has no recorded ticks to show")
    n = frame_count(float(rec[-1] - rec[0]), fps)
    times = rec[0] + np.arange(n) / fps
    idx = np.searchsorted(rec, times + 1e-9, side="right") - 1
    return np.asarray(np.clip(idx, 0, rec.size - 1), dtype=np.intp)


def ffmpeg_program() -> str | None:
    """The ffmpeg program for ``.mp4``: ``ffmpeg`` on ``PATH``, else imageio-ffmpeg's, else None."""
    found = shutil.which("ffmpeg")
    if found is not None:
        return found
    if has_module("imageio_ffmpeg"):
        import imageio_ffmpeg

        try:
            return str(imageio_ffmpeg.get_ffmpeg_exe())
        except RuntimeError:  # the wheel's binary is missing for this platform
            return None
    return None


def _gl_order() -> tuple[str, ...]:
    """The OpenGL backends to try: ``MUJOCO_GL``'s alone when it names one, none when it says
    ``disable``, else EGL then OSMesa (the headless ones)."""
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen in _GL_BACKENDS:
        return (chosen,)
    if chosen in ("disable", "disabled", "off", "false", "0"):
        return ()
    return tuple(b for b in ("egl", "osmesa") if ctypes.util.find_library(_GL_LIBRARIES[b]))


def _gl_context(backend: str, width: int, height: int) -> Any:
    """A current OpenGL context of MuJoCo's ``backend`` module (``mujoco.egl``, ...)."""
    module = importlib.import_module(f"mujoco.{backend}")
    ctx = module.GLContext(width, height)
    ctx.make_current()
    return ctx


def _renders(backend: str) -> bool:
    """Whether MuJoCo renders a frame of a one-geom model through ``backend``."""
    import mujoco

    try:
        ctx = _gl_context(backend, 16, 16)
        try:
            model = mujoco.MjModel.from_xml_string(
                "<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>"
            )
            data = mujoco.MjData(model)
            mujoco.mj_forward(model, data)
            with _Scene(model, 16, 16) as scene:
                scene.render(data, mujoco.MjvCamera(), "")
        finally:
            ctx.free()
    except Exception:  # noqa: BLE001 - no such library, no display, no driver: not this one
        return False
    return True


@functools.cache
def gl_backend() -> str | None:
    """The OpenGL backend MuJoCo renders with here (``egl``, ``osmesa``, ``glfw``): the first
    of ``MUJOCO_GL``'s choice, else EGL and OSMesa, that renders a test frame; None when none
    does or mujoco is not installed (then :func:`write_video` draws the stick figure). Tried
    once per process."""
    if not has_module("mujoco"):
        return None
    return next((b for b in _gl_order() if _renders(b)), None)


def check_video(path: str | os.PathLike[str], *, renderer: str | None = None) -> tuple[Path, str]:
    """``path`` and the renderer :func:`write_video` will use, checked before any work: the
    suffix (:data:`VIDEO_SUFFIXES`) and folder, Pillow for ``.gif``, an ffmpeg program for
    ``.mp4``, an OpenGL context for ``mujoco`` or matplotlib for the stick figure.

    Args:
        path: the video file.
        renderer: ``mujoco``, ``matplotlib`` or None (MuJoCo's when OpenGL works, else the
            stick figure).

    Raises:
        OutputPathError: an unknown suffix, a missing or read-only folder, not a file.
        MissingExtraError: what the format or renderer needs is not installed.
        SimInputError: an unknown ``renderer``.
    """
    p = check_output(path, VIDEO_SUFFIXES)
    if renderer is not None and renderer not in RENDERERS:
        raise SimInputError(f"renderer must be one of {', '.join(RENDERERS)}, got {renderer!r}")
    if p.suffix.lower() == ".gif":
        require_extra("plot", "PIL", needed_by="a .gif video (Pillow)")
    elif ffmpeg_program() is None:
        raise MissingExtraError(
            f"an .mp4 video needs the ffmpeg program (none on PATH, imageio-ffmpeg not "
            f"installed): apt-get install ffmpeg, or pip install imageio-ffmpeg; or write a .gif "
            f"(got {str(p)!r})",
            "sim",
            ("imageio_ffmpeg",),
        )
    require_extra("sim", "mujoco", needed_by="a video of a run")
    if renderer == "mujoco" or (renderer is None and gl_backend() is not None):
        backend = gl_backend()
        if backend is None:
            raise MissingExtraError(
                "the mujoco renderer needs an OpenGL context and none could be made: install "
                "Debian's libegl1 libegl-mesa0 libgl1-mesa-dri (EGL) or libosmesa6 (OSMesa), or "
                "set MUJOCO_GL; or use the matplotlib stick figure",
                "sim",
            )
        return p, f"mujoco ({backend})"
    require_extra(
        "plot",
        "matplotlib",
        needed_by="a video without OpenGL (no EGL or OSMesa context: the stick figure)",
    )
    return p, "matplotlib"


def write_video(
    result: Any,
    path: str | os.PathLike[str],
    *,
    fps: float = 30,
    width: int = 640,
    height: int = 360,
    renderer: str | None = None,
    progress: ProgressArg = None,
) -> Video:
    """Write a video of ``result`` (a :class:`strideplan.sim.SimResult`; or any object with its
    ``t``, ``qpos`` (ticks, nq) and ``vx``, and ``body_mass`` and ``ground_step`` of the
    run's robot, None for the thesis's trunk and a flat ground) to ``path``.

    Args:
        result: the run.
        path: ``.gif`` or ``.mp4`` (module docstring); the folder must exist; an existing file
            is replaced, atomically.
        fps: frames per second of run time (:func:`frame_count` frames).
        width, height: frame size [pixels], 16 to 4096.
        renderer: ``mujoco``, ``matplotlib`` or None: MuJoCo's offscreen renderer when an
            OpenGL context can be made (:func:`gl_backend`), else the stick figure.
        progress: a progress bar over the frames (:mod:`strideplan.progress`).

    Returns:
        the :class:`Video` written, with the renderer that drew it.

    Raises:
        OutputPathError, MissingExtraError, SimInputError: as :func:`check_video`, before any
            frame is drawn; SimInputError also for a bad ``fps``, ``width`` or ``height``.
        SizeLimitError: more than :data:`MAX_FRAMES` frames.
    """
    _check_size(fps, width, height)
    p, used = check_video(path, renderer=renderer)
    t = np.asarray(result.t, dtype=float)
    qpos = np.asarray(result.qpos, dtype=float)
    if qpos.ndim != 2 or qpos.shape[0] != t.size:
        raise SimInputError(f"qpos must hold one row per tick ({t.size}), got {qpos.shape}")
    ticks = frame_ticks(t, fps)
    if ticks.size > MAX_FRAMES:
        raise SizeLimitError(
            f"a video of {ticks.size:,} frames exceeds the limit of {MAX_FRAMES:,}; lower fps or "
            "film a shorter run"
        )
    model = _model(result, width, height)
    if qpos.shape[1] != model.nq:
        raise SimInputError(
            f"qpos rows must hold the robot's {model.nq} coordinates, got {qpos.shape[1]}"
        )
    draw = _mujoco_frames if used.startswith("mujoco") else _stick_frames
    vx = np.asarray(result.vx, dtype=float)
    labels = [f"t = {t[i]:6.3f} s   v = {vx[i]:+5.2f} m/s" for i in ticks]

    def frames() -> Iterator[Frame]:
        with Progress(progress, int(ticks.size), "video", "frame") as bar:
            for frame in draw(model, qpos[ticks], labels, width, height):
                yield frame
                bar.step()

    encode = _write_gif if p.suffix.lower() == ".gif" else _write_mp4
    encode(p, frames(), fps, width, height)
    return Video(p, used, int(ticks.size), float(fps), width, height)


# --- the model --------------------------------------------------------------------------------


def _model(result: Any, width: int, height: int) -> Any:
    """The run's robot model (:func:`strideplan.sim.robot.robot_mjcf` of the thesis's robot with
    the run's trunk mass and ground) with the tracking camera (``strideplan_track``) on its trunk
    and an offscreen buffer of at least ``width`` x ``height``."""
    import mujoco

    from .robot import RobotSpec, robot_mjcf

    xml = robot_mjcf(RobotSpec.thesis(body_mass=result.body_mass), ground_step=result.ground_step)
    spec = mujoco.MjSpec.from_string(xml)
    spec.visual.global_.offwidth = max(int(spec.visual.global_.offwidth), width)
    spec.visual.global_.offheight = max(int(spec.visual.global_.offheight), height)
    root = spec.worldbody.first_body()
    if root is None:
        raise SimInputError("the run's model has no body to follow")
    _dress(mujoco, spec, root)
    a = math.radians(CAMERA_TILT)
    # The camera looks along its -z: x to the right, y up, turned about x by -a (looking down).
    root.add_camera(
        name="strideplan_track",
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[0.0, VIEW_DROP + _CAMERA_DISTANCE * math.sin(a), _CAMERA_DISTANCE * math.cos(a)],
        quat=[math.cos(a / 2), -math.sin(a / 2), 0.0, 0.0],
    )
    model = spec.compile()
    # MuJoCo scales the clipping planes and the shadows' reach by the model's extent, which a
    # ground step's kilometre-long box would make a kilometre: the near plane 10 m out, past
    # the robot. The robot's own size instead.
    model.stat.extent = _EXTENT
    for g in range(model.ngeom):
        body = model.body(int(model.geom_bodyid[g])).name
        side = body.partition("_")[0]
        if side in _LEG_RGBA:
            model.geom_rgba[g] = _LEG_RGBA[side]
        elif model.geom_bodyid[g] != 0:
            model.geom_rgba[g] = _TRUNK_RGBA
    return model


def _dress(mujoco: Any, spec: Any, root: Any) -> None:
    """A sky, a checkered ground (0.25 m squares, so that the motion shows in a camera that
    follows the robot) and a light above the robot that follows it, casting its shadow."""
    spec.add_texture(
        name="strideplan_sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.55, 0.7, 0.9],
        rgb2=[0.95, 0.97, 1.0],
        width=64,
        height=384,
    )
    spec.add_texture(
        name="strideplan_checker",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.62, 0.62, 0.58],
        rgb2=[0.48, 0.48, 0.45],
        width=64,
        height=64,
    )
    mat = spec.add_material(name="strideplan_ground", texrepeat=[2.0, 2.0], texuniform=True)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "strideplan_checker"
    for geom in spec.worldbody.geoms:
        geom.material = "strideplan_ground"
    spec.visual.quality.shadowsize = 1024  # MuJoCo's 4096 triples a software renderer's time
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.4, 0.4, 0.4]
    root.add_light(
        name="strideplan_sun",
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[0.5, 3.0, 1.5],
        dir=[-0.15, -1.0, -0.5],
        cutoff=45.0,
        diffuse=[0.6, 0.6, 0.6],
        castshadow=True,
    )


# --- MuJoCo's renderer ------------------------------------------------------------------------


@final
class _Scene:
    """MuJoCo's scene and offscreen render context of ``model`` in the current OpenGL context
    (what ``mujoco.Renderer`` holds, with the context chosen here rather than by ``MUJOCO_GL``
    at MuJoCo's import)."""

    def __init__(self, model: Any, width: int, height: int) -> None:
        import mujoco

        self._mj = mujoco
        self.model = model
        self.scene = mujoco.MjvScene(model, maxgeom=1000)
        self.option = mujoco.MjvOption()
        self.perturb = mujoco.MjvPerturb()
        self.rect = mujoco.MjrRect(0, 0, width, height)
        self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.pixels = np.empty((height, width, 3), dtype=np.uint8)

    def render(self, data: Any, camera: Any, label: str) -> Frame:
        """One frame (height, width, 3) of ``data`` seen by ``camera``, ``label`` top left."""
        mj = self._mj
        mj.mjv_updateScene(
            self.model, data, self.option, self.perturb, camera, mj.mjtCatBit.mjCAT_ALL, self.scene
        )
        mj.mjr_render(self.rect, self.scene, self.context)
        if label:
            mj.mjr_overlay(
                mj.mjtFont.mjFONT_NORMAL,
                mj.mjtGridPos.mjGRID_TOPLEFT,
                self.rect,
                label,
                "",
                self.context,
            )
        mj.mjr_readPixels(self.pixels, None, self.rect, self.context)
        return np.ascontiguousarray(self.pixels[::-1])  # OpenGL's rows run bottom to top

    def __enter__(self) -> _Scene:
        return self

    def __exit__(self, *_: object) -> None:
        self.context.free()


def _mujoco_frames(
    model: Any, qpos: NDArray[np.float64], labels: Sequence[str], width: int, height: int
) -> Iterator[Frame]:
    """The frames of MuJoCo's renderer, the tracking camera following the robot."""
    import mujoco

    backend = gl_backend()
    if backend is None:  # checked by check_video; the context went away since
        raise MissingExtraError("no OpenGL context for the mujoco renderer", "sim")
    data = mujoco.MjData(model)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
    camera.fixedcamid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "strideplan_track")
    ctx = _gl_context(backend, width, height)
    try:
        with _Scene(model, width, height) as scene:
            for q, label in zip(qpos, labels, strict=True):
                data.qpos[:] = q
                mujoco.mj_forward(model, data)
                yield scene.render(data, camera, label)
    finally:
        ctx.free()


# --- the stick figure -------------------------------------------------------------------------


def _segment(data: Any, model: Any, g: int) -> NDArray[np.float64]:
    """A capsule's or cylinder's axis (2 ends, x-y)."""
    centre = data.geom_xpos[g]
    axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
    half = float(model.geom_size[g, 1])
    return np.array([centre - half * axis, centre + half * axis])[:, :2]


def _box(data: Any, model: Any, g: int) -> NDArray[np.float64]:
    """A box's outline in the x-y plane (4 corners)."""
    rot = data.geom_xmat[g].reshape(3, 3)
    size = model.geom_size[g]
    corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    pts = [
        data.geom_xpos[g] + sx * size[0] * rot[:, 0] + sy * size[1] * rot[:, 1]
        for sx, sy in corners
    ]
    return np.array(pts)[:, :2]


def _ground_line(data: Any, model: Any, g: int) -> NDArray[np.float64]:
    """A plane's trace in the x-y plane (an infinite plane: 200 m of it)."""
    rot = data.geom_xmat[g].reshape(3, 3)
    half = float(model.geom_size[g, 0]) or 100.0
    centre = data.geom_xpos[g]
    return np.array([centre - half * rot[:, 0], centre + half * rot[:, 0]])[:, :2]


def _stick_frames(
    model: Any, qpos: NDArray[np.float64], labels: Sequence[str], width: int, height: int
) -> Iterator[Frame]:
    """The frames of the stick figure: the model's geoms in the x-y plane (capsules as lines,
    boxes as outlines, spheres as dots, in the model's colours), from MuJoCo's forward kinematics
    of each frame's coordinates, in a view 1.2 m high that follows the robot's centre of mass;
    the ground striped every 0.25 m so that the motion shows."""
    import mujoco
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon, Rectangle

    data = mujoco.MjData(model)
    G = mujoco.mjtGeom
    dpi = 100
    view = VIEW_HEIGHT
    points_per_metre = height / view * 72 / dpi
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    mujoco.mj_kinematics(model, data)
    x_lo = float(qpos[:, 0].min()) - 2.0 * view * width / height
    x_hi = float(qpos[:, 0].max()) + 2.0 * view * width / height
    artists: list[tuple[int, int, Any]] = []
    art: Any
    for g in range(model.ngeom):
        kind = int(model.geom_type[g])  # an enum is no member of a tuple of numpy ints
        rgba = tuple(float(c) for c in model.geom_rgba[g])
        if model.geom_bodyid[g] == 0:  # the world's geoms do not move: drawn once
            if kind == G.mjGEOM_PLANE:
                (a, b) = _ground_line(data, model, g)
                y = 0.5 * (a[1] + b[1])
                for k, x in enumerate(np.arange(math.floor(x_lo / 0.25) * 0.25, x_hi, 0.25)):
                    shade = "0.55" if k % 2 else "0.75"
                    ax.add_patch(Rectangle((x, y - 0.04), 0.25, 0.04, fc=shade, lw=0))
                ax.plot([a[0], b[0]], [a[1], b[1]], color="0.45", lw=1.5)
            elif kind == G.mjGEOM_BOX:
                ax.add_patch(Polygon(_box(data, model, g), closed=True, fc="0.8", ec="0.3", lw=1.0))
            continue
        if kind in (G.mjGEOM_CAPSULE, G.mjGEOM_CYLINDER):
            lw = max(1.5, 2.0 * float(model.geom_size[g, 0]) * points_per_metre)
            (art,) = ax.plot([], [], "-", color=rgba, lw=lw, solid_capstyle="round")
        elif kind == G.mjGEOM_BOX:
            art = ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc=rgba, ec="k", lw=1.0))
        elif kind in (G.mjGEOM_SPHERE, G.mjGEOM_ELLIPSOID):
            ms = max(3.0, 2.0 * float(model.geom_size[g, 0]) * points_per_metre)
            (art,) = ax.plot([], [], "o", color="k", ms=ms)
        else:
            continue
        artists.append((g, kind, art))
    text = ax.text(0.01, 0.97, "", transform=ax.transAxes, va="top", family="monospace", fontsize=9)
    root = 1  # the trunk: the first body after the world
    span = view * width / height
    for q, label in zip(qpos, labels, strict=True):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        for g, kind, art in artists:
            if kind == G.mjGEOM_BOX:
                art.set_xy(_box(data, model, g))
            elif kind in (G.mjGEOM_SPHERE, G.mjGEOM_ELLIPSOID):
                art.set_data([data.geom_xpos[g, 0]], [data.geom_xpos[g, 1]])
            else:
                art.set_data(*_segment(data, model, g).T)
        cx, cy = data.subtree_com[root, :2]
        ax.set_xlim(cx - span / 2, cx + span / 2)
        ax.set_ylim(cy + VIEW_DROP - view / 2, cy + VIEW_DROP + view / 2)
        text.set_text(label)
        raw = io.BytesIO()
        fig.savefig(raw, format="rgba", dpi=dpi)
        yield np.frombuffer(raw.getvalue(), dtype=np.uint8).reshape(height, width, 4)[:, :, :3]


# --- the encoders -----------------------------------------------------------------------------


def _write_gif(path: Path, frames: Iterator[Frame], fps: float, _w: int, _h: int) -> None:
    """A looping GIF of ``frames`` (Pillow: each frame's own palette), written atomically."""
    from PIL import Image

    images = (Image.fromarray(f) for f in frames)
    first = next(images)
    data = io.BytesIO()
    # GIF delays are whole hundredths of a second.
    first.save(
        data,
        format="GIF",
        save_all=True,
        append_images=images,
        duration=max(10, round(100 / fps) * 10),
        loop=0,
    )
    atomic_write(path, lambda fh: fh.write(data.getbuffer()))


def _write_mp4(path: Path, frames: Iterator[Frame], fps: float, width: int, height: int) -> None:
    """An H.264 MP4 of ``frames`` by ffmpeg (streamed to it, written to a scratch file, then
    copied atomically into place)."""
    program = ffmpeg_program()
    if program is None:
        raise MissingExtraError(
            "an .mp4 video needs the ffmpeg program", "sim", ("imageio_ffmpeg",)
        )
    with tempfile.TemporaryDirectory(prefix="strideplan-video-") as scratch:
        out = Path(scratch) / "video.mp4"
        cmd = [
            program, "-nostdin", "-y", "-loglevel", "error",
            "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", f"{fps:g}",
            "-i", "-",
            "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p",
            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",  # yuv420p: even sizes
            "-movflags", "+faststart", str(out),
        ]  # fmt: skip
        with subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
            assert proc.stdin is not None
            try:
                for f in frames:
                    proc.stdin.write(f.tobytes())
                proc.stdin.close()
            except BrokenPipeError:
                pass  # ffmpeg stopped: its message follows
            except BaseException:
                proc.kill()
                raise
            err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
            code = proc.wait()
        if code != 0:
            last = (err.strip().splitlines() or [f"exit status {code}"])[-1]
            raise OutputPathError(f"ffmpeg could not write {str(path)!r}: {last}")

        def copy(fh: IO[bytes]) -> None:
            with out.open("rb") as src:
                shutil.copyfileobj(src, fh)

        atomic_write(path, copy)
