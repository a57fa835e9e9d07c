"""Force maps: what body forces a leg can produce over its workspace at a speed (thesis 5.1).

The workspace is swept in joint space with the foot pinned at the origin (thesis fig 5-2): a
cell-centred grid over the joint-limit box of the actuated coordinates ``u``, the shoulder placed by
forward kinematics (``shoulder = -foot_rel(u)``), states kept when they are valid
(:func:`strideplan.stance.solve_ik`) and the shoulder is above the ground (``h > 0``). Each
state moves on the stride primitive of 5.1: velocity ``(v, 0)``, no acceleration. The *weighted*
force map (fig 5-4) counts, for every body force of a regular grid, how many of those states'
SDFEs contain it; the C++ core (``_core.force_map_counts``) does the counting with
exactly the test of :func:`strideplan.envelope.sdfe_contains`.

Metrics (5.1, lines 1061-1066): envelope area, propulsive area (``F_bx > 0``), the largest ``F_by``
on ``F_bx = 0``, the vertical impulse estimate ``(2/3) F_by,max t_s`` (parabolic vertical force over
a stance of ``t_s``), and the maximum-speed estimate: the speed at which the propulsive area
vanishes (:func:`max_speed`).

The same machinery serves the along-stride envelopes of 4.2.2 (figs 4-10..4-17):
:func:`stride_envelopes` / :func:`stride_map` use the states of one stride
(:func:`strideplan.stance.stride_states`: the shoulder on the line ``y = h`` across
:func:`~strideplan.stance.reachable_x`, fifty positions as in the thesis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .envelope import Envelope, leg_axis, load_limit_value, sdfe_points, torque_limits
from .errors import (
    InvalidArgumentError,
    LoadLimitError,
    NonFiniteError,
    ShapeError,
    StrideplanError,
    as_real,
    raise_for_status,
)
from .stance import foot_rel, reachable_x, solve_ik, stride_states

if TYPE_CHECKING:
    from .leg import Leg

__all__ = [
    "DEFAULT_GRID",
    "DEFAULT_HEIGHT",
    "DEFAULT_VELOCITY",
    "METRIC_UNITS",
    "ForceMap",
    "cone_spread",
    "count_forces",
    "force_map",
    "fx_extent",
    "max_speed",
    "propulsive_reach",
    "sdfe_vertices",
    "stride_envelopes",
    "stride_map",
    "workspace_states",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int32]

#: Default stride height [m] (thesis 4.2.2: "a suitable stride height seems to be around 45 cm").
DEFAULT_HEIGHT = 0.45
#: Default forward shoulder speed [m/s] of the force maps, the design studies and every
#: ``strideplan`` verb: the planner's demand case (a 30 kg quadruped at 5 m/s, thesis chapter 5),
#: so that a map and a plan made with the defaults describe the same stride. The thesis's
#: weighted force map (fig 5-4) is at 2 m/s: pass ``velocity=2.0`` to reproduce it.
DEFAULT_VELOCITY = 5.0
#: Default force grid ``(nx, ny)`` of every force map (:func:`force_map`, :func:`stride_map`,
#: the studies' maps, ``strideplan forcemap``): its areas are within 0.4 % of a 2000 x 2000
#: grid's for the front leg at 2 and 5 m/s, in about 11 ms a map.
DEFAULT_GRID = (500, 500)
#: Unit of each scalar metric of a force map: the keys of :meth:`ForceMap.metrics`, in its order,
#: then ``max_speed_estimate`` (:func:`max_speed`). ``n_configs`` and ``max_count`` count workspace
#: configurations. ``strideplan forcemap`` prints these units and the sweep's columns declare them.
METRIC_UNITS = {
    "velocity": "m/s",
    "n_configs": "configurations",
    "envelope_area": "N^2",
    "propulsive_area": "N^2",
    "propulsive_area_any": "N^2",
    "Fby_max": "N",
    "stance_time": "s",
    "vertical_impulse": "N s",
    "max_count": "configurations",
    "max_speed_estimate": "m/s",
}
#: Relative margin added around the envelopes' bounding box when the grid range is automatic.
_RANGE_MARGIN = 0.03


# ------------------------------------------------------------------------------------- states
def workspace_states(leg: Leg, n_configs: int = 400) -> tuple[FloatArray, FloatArray]:
    """Configurations of the workspace sweep (thesis 5.1, fig 5-2): ``(u, shoulder)``, (N, 2) each.

    A cell-centred ``k x k`` grid over the joint-limit box; ``k`` is chosen (two passes) so that
    about ``n_configs`` states are valid with the shoulder above the foot (``h > 0``).
    """
    if int(n_configs) < 1:
        raise StrideplanError(f"n_configs must be >= 1, got {n_configs}")
    n = int(n_configs)
    k = max(2, math.ceil(math.sqrt(n)))
    tried: dict[int, tuple[FloatArray, FloatArray, NDArray[np.bool_]]] = {}
    for _ in range(3):
        tried[k] = _joint_grid(leg, k)
        frac = tried[k][2].mean()
        if frac == 0:
            raise StrideplanError(
                f"no valid configuration of the {leg.name} leg has its shoulder above the foot"
            )
        k = max(2, round(math.sqrt(n / frac)))
        if k in tried:
            break
    best = min(tried, key=lambda kk: (abs(int(tried[kk][2].sum()) - n), kk))
    u, sh, ok = tried[best]
    return u[ok], sh[ok]


def _joint_grid(leg: Leg, k: int) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    (a0, a1), (b0, b1) = leg.joint_limits
    centres = (np.arange(k) + 0.5) / k
    uu = np.stack(
        np.meshgrid(a0 + centres * (a1 - a0), b0 + centres * (b1 - b0), indexing="ij"), axis=-1
    ).reshape(-1, 2)
    foot, _, _ = foot_rel(leg, uu)
    sh = -foot
    _, valid = solve_ik(leg, sh[:, 0], sh[:, 1])
    return uu, sh, valid & (sh[:, 1] > 0)


def _speed(velocity: float, name: str = "velocity") -> float:
    """A forward shoulder speed [m/s]: a finite real ``>= 0`` (the shoulder moves in +x)."""
    if isinstance(velocity, (str, bytes)):
        raise StrideplanError(f"{name} must be a real number [m/s], got {velocity!r}")
    v = float(velocity)
    if not np.isfinite(v):
        raise NonFiniteError(f"{name} must be finite, got {velocity}")
    if v < 0:
        raise StrideplanError(
            f"{name} must be >= 0 m/s (the shoulder moves forward, in +x), got {velocity}"
        )
    return v


def _sdfe(leg: Leg, shoulder: FloatArray, velocity: float) -> dict[str, FloatArray]:
    pts = sdfe_points(leg, shoulder[:, 0], shoulder[:, 1], float(velocity))
    ok = np.asarray(pts["valid"], dtype=bool)
    return {key: pts[key][ok] for key in ("F_zf", "F_za", "T", "Tinv")} | {"valid": ok}


def stride_envelopes(
    leg: Leg,
    h: float,
    velocity: float,
    *,
    n: int = 50,
    limits: tuple[float, float] | None = None,
    friction: float | None = None,
) -> list[Envelope]:
    """The SDFE of every state along a stride at height ``h`` and speed ``velocity`` (4.2.2)."""
    if int(n) < 2:
        raise StrideplanError(f"a stride needs n >= 2 states, got {n}")
    v = _speed(velocity)
    sh = stride_states(leg, h, n)
    p = _sdfe(leg, sh, v)
    ts, tk, mu = _limits(leg, limits, friction)
    valid = np.asarray(p["valid"], dtype=bool)
    u = leg_axis(sh[valid, 0], sh[valid, 1])
    return [
        Envelope(p["F_zf"][i], p["F_za"][i], p["T"][i], p["Tinv"][i], ts, tk, mu, axis=u[i])
        for i in range(len(p["F_zf"]))
    ]


def _limits(
    leg: Leg, limits: tuple[float, float] | None, friction: float | None
) -> tuple[float, float, float]:
    ts, tk = torque_limits(limits if limits is not None else leg.torque_limits)
    mu = float(leg.friction if friction is None else friction)
    if not (math.isfinite(mu) and mu >= 0.0):
        raise StrideplanError(f"friction must be finite and >= 0, got {mu}")
    return ts, tk, mu


# ------------------------------------------------------------------------- SDFE vertex geometry
def sdfe_vertices(
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    ts_max: float,
    tk_max: float,
    mu: float,
    *,
    extra_line: tuple[float, float, float] | None = None,
    min_fy: float | None = None,
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Candidate vertices (N, m, 2) of many SDFEs and a mask of the feasible ones (thesis 5.2.2).

    The SDFE is bounded by six lines: the four torque limits ``Tinv_r (F - F_za) = +-lim_r`` and
    the two friction-cone rays ``d_x = +-mu d_y`` (``d = F - F_zf``). Its vertices are among their
    pairwise intersections (15 per state); a linear function attains its maximum over the SDFE at
    one of the feasible ones. ``extra_line = (a, b, c)`` instead intersects the six lines with
    ``a F_x + b F_y = c`` (the SDFE's chord on that line). ``min_fy`` adds the half-plane
    ``F_y >= min_fy`` (its line joins the six, 21 candidates).
    """
    zf = np.asarray(F_zf, dtype=float).reshape(-1, 2)
    za = np.asarray(F_za, dtype=float).reshape(-1, 2)
    ti = np.asarray(Tinv, dtype=float).reshape(-1, 2, 2)
    n = zf.shape[0]
    # Lines a . F = c, shape (N, 6, 2) and (N, 6).
    a = np.empty((n, 6, 2))
    c = np.empty((n, 6))
    for r, lim in ((0, ts_max), (1, tk_max)):
        base = np.einsum("ni,ni->n", ti[:, r], za)
        a[:, 2 * r] = ti[:, r]
        c[:, 2 * r] = base + lim
        a[:, 2 * r + 1] = ti[:, r]
        c[:, 2 * r + 1] = base - lim
    for k, s in ((4, 1.0), (5, -1.0)):
        a[:, k] = np.stack([np.ones(n), -s * mu * np.ones(n)], axis=1)
        c[:, k] = zf[:, 0] - s * mu * zf[:, 1]
    if min_fy is not None:
        a = np.concatenate([a, np.broadcast_to([0.0, 1.0], (n, 1, 2))], axis=1)
        c = np.concatenate([c, np.full((n, 1), float(min_fy))], axis=1)
    m = a.shape[1]
    if extra_line is None:
        pairs = [(i, j) for i in range(m) for j in range(i + 1, m)]
        a1, c1 = a[:, [p[0] for p in pairs]], c[:, [p[0] for p in pairs]]
        a2, c2 = a[:, [p[1] for p in pairs]], c[:, [p[1] for p in pairs]]
    else:
        ea = np.broadcast_to(np.asarray(extra_line[:2], dtype=float), (n, m, 2))
        a1, c1 = ea, np.full((n, m), float(extra_line[2]))
        a2, c2 = a, c
    det = a1[..., 0] * a2[..., 1] - a1[..., 1] * a2[..., 0]
    ok = np.abs(det) > 1e-12 * np.linalg.norm(a1, axis=-1) * np.linalg.norm(a2, axis=-1)
    sdet = np.where(ok, det, 1.0)
    px = (c1 * a2[..., 1] - c2 * a1[..., 1]) / sdet
    py = (a1[..., 0] * c2 - a2[..., 0] * c1) / sdet
    pts = np.stack([px, py], axis=-1)
    tau = np.einsum("nrj,nmj->nmr", ti, pts - za[:, None, :])
    d = pts - zf[:, None, :]
    # The candidates lie on boundary lines by construction, so they are tested with a tolerance
    # (and contact as d_y >= 0), not with the strict membership test of sdfe_contains.
    scale = 1.0 + np.abs(pts).max(axis=-1)
    tol = 1e-9
    feas = (
        ok
        & (np.abs(tau[..., 0]) <= ts_max * (1 + tol) + tol)
        & (np.abs(tau[..., 1]) <= tk_max * (1 + tol) + tol)
        & (d[..., 1] >= -tol * scale)
        & (np.abs(d[..., 0]) <= mu * d[..., 1] + tol * scale)
    )
    if min_fy is not None:
        feas &= pts[..., 1] >= float(min_fy) - tol * scale
    return pts, feas


def propulsive_reach(
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    ts_max: float,
    tk_max: float,
    mu: float,
    *,
    support: bool = True,
) -> float:
    """Largest ``F_bx`` [N] any of the SDFEs reaches (``-inf`` if all are empty).

    The union has a propulsive part (``F_bx > 0``) of positive area exactly when this is > 0
    (each SDFE is a convex polygon), so its zero crossing in speed is the maximum-speed estimate.
    With ``support`` only forces with ``F_by >= 0`` count (see :class:`ForceMap`).
    """
    pts, feas = sdfe_vertices(F_zf, F_za, Tinv, ts_max, tk_max, mu, min_fy=0.0 if support else None)
    fx = np.where(feas, pts[..., 0], -np.inf)
    return float(fx.max()) if fx.size else -math.inf


def _fby_on_zero(
    F_zf: FloatArray, F_za: FloatArray, Tinv: FloatArray, ts: float, tk: float, mu: float
) -> float:
    pts, feas = sdfe_vertices(F_zf, F_za, Tinv, ts, tk, mu, extra_line=(1.0, 0.0, 0.0))
    fy = np.where(feas, pts[..., 1], -np.inf)
    best = float(fy.max()) if fy.size else -math.inf
    return best if np.isfinite(best) else math.nan


def cone_spread(
    envelopes: list[Envelope], *, min_fraction: float = 0.2, min_force: float | None = None
) -> float:
    """Angular spread [rad] of the union of SDFEs seen from the origin (thesis 4.2.2).

    The smallest arc of directions that holds every vertex, of every envelope, whose magnitude is
    at least ``min_force`` [N] (default ``min_fraction`` times the largest vertex magnitude): the
    small forces around ``F_zf``, which sits by the origin, have no meaningful direction. "A higher
    stride height reduces the range of angles through which the leg may sweep ... the cone of
    available body forces narrows" (figs 4-10..4-13).
    """
    polys = [env.polygon() for env in envelopes]
    polys = [p for p in polys if len(p)]
    if not polys:
        return 0.0
    allv = np.concatenate(polys)
    norms = np.linalg.norm(allv, axis=1)
    floor = float(min_force) if min_force is not None else float(min_fraction) * norms.max()
    big = allv[norms >= floor]
    a = np.sort(np.arctan2(big[:, 1], big[:, 0]))
    if a.size < 2:
        return 0.0
    gaps = np.diff(np.concatenate([a, [a[0] + 2 * np.pi]]))
    return float(2 * np.pi - gaps.max())


def fx_extent(envelopes: list[Envelope], fy: float) -> tuple[float, float]:
    """The range ``(min, max)`` of ``F_bx`` [N] the union of SDFEs covers at ``F_by = fy``."""
    if not envelopes:
        return (math.nan, math.nan)
    zf = np.array([e.F_zf for e in envelopes])
    za = np.array([e.F_za for e in envelopes])
    ti = np.array([e.Tinv for e in envelopes])
    e0 = envelopes[0]
    pts, feas = sdfe_vertices(
        zf, za, ti, e0.ts_max, e0.tk_max, e0.mu, extra_line=(0.0, 1.0, float(fy))
    )
    fx = pts[..., 0][feas]
    return (float(fx.min()), float(fx.max())) if fx.size else (math.nan, math.nan)


# ------------------------------------------------------------------------------ the count grid
def _axis(lo: float, hi: float, n: int) -> tuple[float, float]:
    if n < 2 or not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        raise ShapeError(f"a force axis needs n >= 2 and finite lo < hi, got ({lo}, {hi}, {n})")
    return float(lo), (float(hi) - float(lo)) / (n - 1)


def count_forces(
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    *,
    ts_max: float,
    tk_max: float,
    mu: float,
    fx0: float,
    dfx: float,
    nx: int,
    fy0: float,
    dfy: float,
    ny: int,
    load_max: float = math.inf,
    axis: ArrayLike | None = None,
) -> IntArray:
    """Weighted force map counts (ny, nx) of given SDFEs on the grid ``fx0 + i dfx``,
    ``fy0 + j dfy`` (thesis 5.1, fig 5-4), computed by the C++ core; ``load_max`` [N]: the
    structural load limit along the leg ``u . d <= load_max`` of
    :func:`strideplan.envelope.sdfe_contains` (``inf``: none), ``axis`` (n, 2) the unit vectors
    ``u`` of the configurations (:func:`strideplan.envelope.leg_axis`; needed with a limit).

    Raises:
        LoadLimitError: ``load_max`` NaN or not > 0.
        InvalidArgumentError: a finite ``load_max`` without ``axis``.
    """
    zf = np.ascontiguousarray(F_zf, dtype=np.float64).reshape(-1, 2)
    za = np.ascontiguousarray(F_za, dtype=np.float64).reshape(-1, 2)
    ti = np.ascontiguousarray(Tinv, dtype=np.float64).reshape(-1, 2, 2)
    if not (zf.shape[0] == za.shape[0] == ti.shape[0]):
        raise ShapeError("F_zf, F_za and Tinv must describe the same number of configurations")
    for name, arr in (("F_zf", zf), ("F_za", za), ("Tinv", ti)):
        if not np.all(np.isfinite(arr)):
            raise NonFiniteError(f"{name} must be finite")
    load = as_real(load_max, "load_limit", LoadLimitError)
    u = None if axis is None else np.ascontiguousarray(axis, dtype=np.float64).reshape(-1, 2)
    if u is None and 0.0 < load < math.inf:  # a bad limit: the core's LoadLimitError
        msg = "a load limit needs axis (the unit vectors along the leg, leg_axis(x, h))"
        raise InvalidArgumentError(msg)
    if u is not None and u.shape[0] != zf.shape[0]:
        raise ShapeError("axis must hold one unit vector per configuration")
    status, counts = _core.force_map_counts(
        ti,
        za,
        zf,
        float(ts_max),
        float(tk_max),
        float(mu),
        float(fx0),
        float(dfx),
        int(nx),
        float(fy0),
        float(dfy),
        int(ny),
        load,
        u,
    )
    raise_for_status(
        status, _core.to_string(status), nx=nx, ny=ny, dfx=dfx, dfy=dfy, load_limit=load_max
    )
    return np.asarray(counts)


@dataclass(frozen=True, repr=False)
class ForceMap:
    """A weighted force map (thesis 5.1, fig 5-4) and its metrics.

    Attributes:
        counts: (ny, nx) int32; ``counts[j, i]`` configurations whose SDFE contains
            ``(fx[i], fy[j])``.
        fx, fy: the grid axes [N] (``fx0 + i dfx``, exactly as the core builds them).
        velocity: shoulder speed [m/s] (motion ``(v, 0)``, no acceleration).
        shoulder: (N, 2) shoulder positions of the configurations [m] (foot at the origin).
        F_zf, F_za, Tinv: their SDFE parameters (N, 2), (N, 2), (N, 2, 2).
        ts_max, tk_max, mu: limits [N m] and friction used.
        envelope_area: area [N^2] of the cells with count > 0.
        propulsive_area: the part of it with ``F_bx > 0`` and ``F_by > 0`` [N^2]. The thesis's
            "area to the right of ``F_bx = 0``" (5.1); forces that also pull the body into the
            ground (``F_by < 0``) are left out: they cannot propel a runner, and at high speed
            some low, retracted states reach them at any speed (they would make the maximum-speed
            estimate infinite).
        propulsive_area_any: every cell with ``F_bx > 0`` [N^2] (no support condition).
        Fby_max: the largest ``F_by`` [N] on ``F_bx = 0`` over all SDFEs (NaN if none meets it).
        stance_time: ``t_s`` [s] of the impulse estimate.
        vertical_impulse: ``(2/3) Fby_max t_s`` [N s].
    """

    counts: IntArray
    fx: FloatArray
    fy: FloatArray
    velocity: float
    shoulder: FloatArray
    F_zf: FloatArray
    F_za: FloatArray
    Tinv: FloatArray
    ts_max: float
    tk_max: float
    mu: float
    envelope_area: float
    propulsive_area: float
    propulsive_area_any: float
    Fby_max: float
    stance_time: float
    vertical_impulse: float
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    def __repr__(self) -> str:
        ny, nx = self.counts.shape
        return (
            f"ForceMap(velocity={self.velocity:g} m/s, configs={self.n_configs}, grid={nx}x{ny}, "
            f"F_bx=[{self.fx[0]:.1f}, {self.fx[-1]:.1f}] N, F_by=[{self.fy[0]:.1f}, "
            f"{self.fy[-1]:.1f}] N, envelope_area={self.envelope_area:.4g} N^2, "
            f"propulsive_area={self.propulsive_area:.4g} N^2, Fby_max={self.Fby_max:.4g} N)"
        )

    @property
    def n_configs(self) -> int:
        """Number of configurations counted."""
        return int(self.shoulder.shape[0])

    @property
    def cell_area(self) -> float:
        """Area of one grid cell [N^2]."""
        return float((self.fx[1] - self.fx[0]) * (self.fy[1] - self.fy[0]))

    @property
    def grid(self) -> dict[str, float | int]:
        """The grid as ``fx0, dfx, nx, fy0, dfy, ny``."""
        return {
            "fx0": float(self.fx[0]),
            "dfx": float(self.fx[1] - self.fx[0]),
            "nx": len(self.fx),
            "fy0": float(self.fy[0]),
            "dfy": float(self.fy[1] - self.fy[0]),
            "ny": len(self.fy),
        }

    def envelopes(self) -> list[Envelope]:
        """The SDFE of each configuration."""
        t = np.linalg.inv(self.Tinv)
        u = leg_axis(self.shoulder[:, 0], self.shoulder[:, 1])
        return [
            Envelope(
                self.F_zf[i],
                self.F_za[i],
                t[i],
                self.Tinv[i],
                self.ts_max,
                self.tk_max,
                self.mu,
                axis=u[i],
            )
            for i in range(self.n_configs)
        ]

    def metrics(self) -> dict[str, float]:
        """The scalar metrics, for tables and CSV rows (units: :data:`METRIC_UNITS`)."""
        return {
            "velocity": self.velocity,
            "n_configs": float(self.n_configs),
            "envelope_area": self.envelope_area,
            "propulsive_area": self.propulsive_area,
            "propulsive_area_any": self.propulsive_area_any,
            "Fby_max": self.Fby_max,
            "stance_time": self.stance_time,
            "vertical_impulse": self.vertical_impulse,
            "max_count": float(self.counts.max()) if self.counts.size else 0.0,
        }


def force_map(
    leg: Leg,
    velocity: float = DEFAULT_VELOCITY,
    *,
    grid: tuple[int, int] = DEFAULT_GRID,
    fx_range: tuple[float, float] | None = None,
    fy_range: tuple[float, float] | None = None,
    n_configs: int = 400,
    limits: tuple[float, float] | None = None,
    friction: float | None = None,
    stance_time: float | None = None,
    stance_length: float | None = None,
    height: float = DEFAULT_HEIGHT,
    shoulder: ArrayLike | None = None,
    load_limit: float | None = None,
) -> ForceMap:
    """The weighted force map of ``leg`` over its workspace at shoulder speed ``velocity`` (5.1).

    Args:
        leg: the design.
        velocity: forward shoulder speed [m/s]; the shoulder moves at ``(v, 0)``, no acceleration
            (default :data:`DEFAULT_VELOCITY`, 5 m/s; the thesis's fig 5-4 is at 2 m/s).
        grid: ``(nx, ny)`` grid points along ``F_bx`` and ``F_by`` (default
            :data:`DEFAULT_GRID`, 500 x 500).
        fx_range, fy_range: ``(lo, hi)`` [N] (endpoints included); default: the envelopes'
            bounding box plus 3 %.
        n_configs: about this many workspace configurations (:func:`workspace_states`).
        limits: ``(ts_max, tk_max)`` [N m] instead of ``leg.torque_limits``.
        friction: instead of ``leg.friction``.
        stance_time: ``t_s`` [s] of the impulse estimate; default ``stance_length / velocity``.
        stance_length: [m]; default the reachable stride length at ``height``.
        height: stride height [m] for the default stance length.
        shoulder: (N, 2) shoulder positions to use instead of the workspace sweep (e.g. reuse
            :func:`workspace_states` across speeds).
        load_limit: structural load limit [N] on the foot force along the leg ``u . d``
            (docs/structural-load.md; ``u`` the unit vector from the foot to the shoulder of
            each configuration): counts and areas admit only ``u . d <= load_limit``
            (``Fby_max`` and the impulse estimate do not use it). None: no limit.

    Raises:
        LoadLimitError: ``load_limit`` not a finite force > 0.
    """
    load_max = load_limit_value(load_limit)
    shoulders = workspace_states(leg, n_configs)[1] if shoulder is None else _shoulders(shoulder)
    v = _speed(velocity)
    nx, ny = (int(g) for g in grid)
    ts, tk, mu = _limits(leg, limits, friction)
    p = _sdfe(leg, shoulders, v)
    sh = shoulders[np.asarray(p["valid"], dtype=bool)]
    zf, za, ti = p["F_zf"], p["F_za"], p["Tinv"]
    if fx_range is None or fy_range is None:
        pts, feas = sdfe_vertices(zf, za, ti, ts, tk, mu)
        good = pts[feas]
        if good.size == 0:
            good = np.array([[-1.0, -1.0], [1.0, 1.0]])
        lo, hi = good.min(axis=0), good.max(axis=0)
        pad = _RANGE_MARGIN * (hi - lo) + 1e-6
        fx_range = fx_range or (float(lo[0] - pad[0]), float(hi[0] + pad[0]))
        fy_range = fy_range or (float(lo[1] - pad[1]), float(hi[1] + pad[1]))
    fx0, dfx = _axis(*fx_range, nx)
    fy0, dfy = _axis(*fy_range, ny)
    counts = count_forces(
        zf,
        za,
        ti,
        ts_max=ts,
        tk_max=tk,
        mu=mu,
        fx0=fx0,
        dfx=dfx,
        nx=nx,
        fy0=fy0,
        dfy=dfy,
        ny=ny,
        load_max=load_max,
        axis=leg_axis(sh[:, 0], sh[:, 1]),
    )
    fx = fx0 + dfx * np.arange(nx, dtype=np.float64)
    fy = fy0 + dfy * np.arange(ny, dtype=np.float64)
    cell = dfx * dfy
    covered = counts > 0
    env_area = float(covered.sum() * cell)
    prop_area = float(covered[fy > 0][:, fx > 0].sum() * cell)
    prop_any = float(covered[:, fx > 0].sum() * cell)
    fby = _fby_on_zero(zf, za, ti, ts, tk, mu) if len(zf) else math.nan
    if stance_time is None:
        if stance_length is None:
            lo_x, hi_x = reachable_x(leg, height)
            stance_length = hi_x - lo_x
        stance_time = float(stance_length) / v if v > 0 else math.inf
    impulse = (2.0 / 3.0) * fby * float(stance_time) if np.isfinite(fby) else math.nan
    return ForceMap(
        counts=counts,
        fx=fx,
        fy=fy,
        velocity=v,
        shoulder=sh,
        F_zf=zf,
        F_za=za,
        Tinv=ti,
        ts_max=ts,
        tk_max=tk,
        mu=mu,
        envelope_area=env_area,
        propulsive_area=prop_area,
        propulsive_area_any=prop_any,
        Fby_max=fby,
        stance_time=float(stance_time),
        vertical_impulse=impulse,
    )


def _shoulders(shoulder: ArrayLike) -> FloatArray:
    sh = np.asarray(shoulder, dtype=float)
    if sh.ndim != 2 or sh.shape[1] != 2 or sh.shape[0] < 1:
        raise ShapeError(f"shoulder must have shape (N, 2) with N >= 1, got {sh.shape}")
    if not np.all(np.isfinite(sh)):
        raise NonFiniteError("shoulder positions must be finite")
    return sh


def stride_map(
    leg: Leg,
    height: float,
    velocity: float,
    *,
    n: int = 50,
    grid: tuple[int, int] = DEFAULT_GRID,
    fx_range: tuple[float, float] | None = None,
    fy_range: tuple[float, float] | None = None,
    limits: tuple[float, float] | None = None,
    friction: float | None = None,
    shoulder: ArrayLike | None = None,
) -> ForceMap:
    """Weighted map of the ``n`` states of one stride at ``height`` (thesis 4.2.2, figs 4-10..4-17:
    "contours of greater magnitude indicating that forces ... may be generated in a larger number
    of configurations"). The stance time is the stride length over the speed. ``shoulder``: the
    stride's states if already known (:func:`~strideplan.stance.stride_states`)."""
    sh = stride_states(leg, height, n) if shoulder is None else _shoulders(shoulder)
    return force_map(
        leg,
        velocity,
        grid=grid,
        fx_range=fx_range,
        fy_range=fy_range,
        limits=limits,
        friction=friction,
        stance_length=float(sh[-1, 0] - sh[0, 0]),
        height=height,
        shoulder=sh,
    )


# ----------------------------------------------------------------------------- max speed
def max_speed(
    leg: Leg,
    *,
    n_configs: int = 400,
    limits: tuple[float, float] | None = None,
    friction: float | None = None,
    shoulder: ArrayLike | None = None,
    v_max: float = 200.0,
    tol: float = 1e-4,
    support: bool = True,
) -> float:
    """Maximum-speed estimate [m/s]: the speed at which the propulsive area vanishes (thesis 5.1).

    "When this area vanishes altogether it becomes impossible to maintain the current velocity" (an
    overestimate). Found by bisection on the largest ``F_bx`` any configuration's SDFE reaches
    (:func:`propulsive_reach`), which is > 0 exactly while the propulsive area is. On the stride
    primitive ``F_zf`` and ``F_za`` are exactly affine in ``v^2`` and ``Tinv`` does not depend on
    ``v`` (docs/design.md, "A fact worth using"), so the dynamics are evaluated twice and each
    bisection step is exact. ``shoulder`` (N, 2) replaces the workspace sweep (e.g.
    :func:`~strideplan.stance.stride_states`); ``support`` as in :func:`propulsive_reach` (the
    definition of :class:`ForceMap`'s ``propulsive_area``). Returns 0 if there is no propulsion
    even at rest and ``inf`` if it persists past ``v_max``.
    """
    v_max = _speed(v_max, "v_max")
    if not (np.isfinite(tol) and tol > 0):
        raise StrideplanError(f"tol must be finite and > 0 m/s, got {tol}")
    sh = workspace_states(leg, n_configs)[1] if shoulder is None else _shoulders(shoulder)
    ts, tk, mu = _limits(leg, limits, friction)
    p0 = _sdfe(leg, sh, 0.0)
    p1 = _sdfe(leg, sh, 1.0)

    def reach(v: float) -> float:
        v2 = v * v
        zf = p0["F_zf"] + v2 * (p1["F_zf"] - p0["F_zf"])
        za = p0["F_za"] + v2 * (p1["F_za"] - p0["F_za"])
        return propulsive_reach(zf, za, p0["Tinv"], ts, tk, mu, support=support)

    if not reach(0.0) > 0:
        return 0.0
    lo, hi = 0.0, 5.0
    while reach(hi) > 0:
        lo, hi = hi, 2 * hi
        if hi > v_max:
            return math.inf
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if reach(mid) > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
