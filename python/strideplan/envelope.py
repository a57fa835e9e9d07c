"""The state dependent force production envelope (SDFE) of one leg state (thesis 5.2.2).

Body force is affine in the actuator torques (eq. 5.1, 5.2): ``F_b = F_za + T tau``. With the foot
pinned and the shoulder's motion prescribed, the stance equations (eq. 4.31 in the coordinates
``U = (sx, sy, u1, u2)``, see :mod:`strideplan.stance`) read

    M_U U_ddot + B^T (qd^T H qd - tau_g) = [-F_b ; tau] + J_U^T F_g ,   J_U = [I | J_u]

so with ``n = M_U U_ddot + B^T (c - tau_g)``: the foot force is ``F_g = J_u^-T (n_u - tau)`` and
``F_b = F_g - n_s``. Hence ``F_zf = -n_s`` (zero foot force), ``T = -J_u^-T`` and
``Tinv = -J_u^T`` (configuration only), and ``F_za = F_zf + J_u^-T n_u``. :func:`sdfe_points`
evaluates them in the compiled core; ``tests/python/reference/stance.py`` is their numpy reference.

A force is inside the SDFE when the torques it needs lie in the torque box and its foot force
``F - F_zf`` pushes on the ground inside the friction cone: :func:`sdfe_contains` (vectorised over
forces and states, decided by the compiled core's ``Envelope``), with :func:`sdfe_torques` and
:func:`sdfe_margins`. :meth:`Envelope.halfspaces` writes the same envelope as eight halfspaces
``A F <= b`` (rows :data:`ROW_NAMES`, from the compiled core, the load row included) for a QP.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .errors import (
    InvalidArgumentError,
    LoadLimitError,
    NonFiniteError,
    ShapeError,
    UnreachableStateError,
    as_real,
    raise_for_status,
)
from .stance import as_state_batch, block_size, reachable_x, stance_arguments

if TYPE_CHECKING:
    from .leg import Leg

__all__ = [
    "CONSTRAINTS",
    "RATED_LOAD_FRONT",
    "RATED_LOAD_REAR",
    "ROW_CONSTRAINTS",
    "ROW_CONSTRAINT_CODES",
    "ROW_NAMES",
    "TORQUE_LIMIT_RANGE",
    "Envelope",
    "Halfspaces",
    "envelope_of_state",
    "leg_axis",
    "load_limit_value",
    "sdfe_contains",
    "sdfe_margins",
    "sdfe_points",
    "sdfe_torques",
    "torque_limit_valid",
    "torque_limits",
]

FloatArray = NDArray[np.float64]

#: Names of the constraints, indexed like the C++ ``Constraint`` enum.
CONSTRAINTS = ("shoulder_torque", "knee_torque", "contact", "friction", "unreachable", "load")

#: Rated structural loads of the thesis's legs [N] (Tables 3.2, 3.4; the C++ ``kRatedLoadFront``,
#: ``kRatedLoadRear``): the largest axial force (along the shoulder-foot line) each leg is built
#: to carry, for a load limit (docs/structural-load.md).
RATED_LOAD_FRONT = float(_core.RATED_LOAD_FRONT)
RATED_LOAD_REAR = float(_core.RATED_LOAD_REAR)


def load_limit_value(load_limit: object) -> float:
    """A structural load limit as the ``load_max`` of the envelope test [N]: ``inf`` for None
    (no limit), else the limit itself, which must be a finite force > 0.

    Raises:
        LoadLimitError: ``load_limit`` is not a real number, or NaN, infinite, zero or negative.
    """
    if load_limit is None:
        return float(np.inf)
    value = as_real(load_limit, "load_limit", LoadLimitError)
    if not (np.isfinite(value) and value > 0):
        msg = f"load_limit must be a finite force > 0 [N] (None: no limit), got {load_limit}"
        raise LoadLimitError(msg)
    return value


def leg_axis(x: ArrayLike, h: ArrayLike) -> FloatArray:
    """Unit vectors (..., 2) along the leg, from the foot to the shoulder, of stance states with
    the shoulder at ``(x, h)`` relative to the foot: ``(x, h) / sqrt(x^2 + h^2)``, the direction
    of the axial load a leg's rating limits (docs/structural-load.md). The same correctly rounded
    operations as the C++ ``leg_axis`` (``_core.leg_axis``): the same bits.
    """
    xs = np.asarray(x, dtype=np.float64)
    hs = np.asarray(h, dtype=np.float64)
    r = np.sqrt(xs * xs + hs * hs)
    return np.stack(np.broadcast_arrays(xs / r, hs / r), axis=-1)


def _check_axis(axis: FloatArray | None, load_max: float) -> None:
    """A finite load limit needs the states' axes."""
    if axis is None and np.isfinite(load_max):
        msg = "a load limit needs axis (the unit vectors along the leg, leg_axis(x, h))"
        raise InvalidArgumentError(msg)


# Column of the load margin in sdfe_margins (after the four SDFE constraints) -> its name's index.
_LOAD = CONSTRAINTS.index("load")

#: Physical range ``(min, max)`` of an actuator torque limit [N m], the C++ core's
#: ``kMinTorqueLimit``/``kMaxTorqueLimit`` (types.hpp): every limit strideplan accepts (tables,
#: planners, force maps, tabulation) lies in it, so no effort or envelope overflows.
TORQUE_LIMIT_RANGE = (float(_core.MIN_TORQUE_LIMIT), float(_core.MAX_TORQUE_LIMIT))


def torque_limit_valid(limit: float) -> bool:
    """True when ``limit`` [N m] lies in :data:`TORQUE_LIMIT_RANGE` (NaN does not)."""
    lo, hi = TORQUE_LIMIT_RANGE
    return bool(lo <= limit <= hi)


def torque_limits(limits: object, what: str = "torque limits") -> tuple[float, float]:
    """``(ts_max, tk_max)`` [N m] as floats, checked against :data:`TORQUE_LIMIT_RANGE`.

    Raises:
        InvalidArgumentError: not two real numbers, or one outside the physical range.
    """
    given: Any = limits
    try:
        ts, tk = given
        if isinstance(ts, (str, bytes)) or isinstance(tk, (str, bytes)):
            raise TypeError
        pair = (float(ts), float(tk))
    except OverflowError:  # an int too large for a float (its repr may be too long to print)
        msg = (
            f"{what} must be two numbers a float can hold (ts_max, tk_max) [N m], got a larger one"
        )
        raise InvalidArgumentError(msg) from None
    except (TypeError, ValueError):
        msg = f"{what} must be two numbers (ts_max, tk_max) [N m], got {limits!r}"
        raise InvalidArgumentError(msg) from None
    if not all(torque_limit_valid(v) for v in pair):
        lo, hi = TORQUE_LIMIT_RANGE
        msg = (
            f"{what} must lie in the physical range [{lo:g}, {hi:g}] N m, got {pair}; pass the "
            "actuators' torque limits in N m"
        )
        raise InvalidArgumentError(msg)
    return pair


_ROWS = sorted(_core.ConstraintRow.__members__.values(), key=int)
#: Names of the rows of an SDFE's halfspaces ``A F <= b``, indexed like the C++ ``ConstraintRow``
#: enum (thesis 5.2.2): both torque limits of each actuator, contact, both sides of the cone, the
#: load limit. The one list of row names: every ``A``, ``b`` strideplan writes has these rows.
ROW_NAMES = tuple(re.sub(r"(?<!^)(?=[A-Z])", "_", r.name).lower() for r in _ROWS)
#: The constraint (a name of :data:`CONSTRAINTS`, the vocabulary of :meth:`Envelope.margin`) each
#: row comes from.
ROW_CONSTRAINT_CODES = tuple(int(_core.constraint_of(r)) for r in _ROWS)
#: The constraint each row comes from, by name (:data:`CONSTRAINTS`).
ROW_CONSTRAINTS = tuple(CONSTRAINTS[c] for c in ROW_CONSTRAINT_CODES)


class Halfspaces(NamedTuple):
    """An SDFE (or one per sample of a stride) as halfspaces: ``F`` is inside iff ``A @ F <= b``.

    One state: ``A`` (m, 2), ``b`` (m,); a stride: ``A`` (s, m, 2), ``b`` (s, m), sample j inside
    iff ``A[j] @ F[j] <= b[j]``. Row r is :data:`ROW_NAMES` ``[r]`` (m = 8, whatever limits are
    set). The strict contact test ``d_y > 0`` is the non-strict row ``-F_y <= -F_zf_y``. The load
    row ``"load"`` is ``u . F <= u . F_zf + load_max``, ``u`` the unit vector along the leg
    (:func:`leg_axis`): ``b = +inf`` without a load limit (every force meets it; OSQP takes
    ``+inf`` as no bound). ``(b - A F) / |A row|`` is the signed distance
    [N] to each row's line; its minimum is :meth:`.Envelope.margin`. An unreachable state has
    ``A = 0``, ``b = -1`` (no force meets any row).
    """

    A: FloatArray
    b: FloatArray

    @property
    def names(self) -> tuple[str, ...]:
        """Name of each row (:data:`ROW_NAMES`)."""
        return ROW_NAMES

    @property
    def constraints(self) -> tuple[str, ...]:
        """The constraint each row comes from (:data:`ROW_CONSTRAINTS`)."""
        return ROW_CONSTRAINTS


def sdfe_points(
    leg: Leg,
    x: ArrayLike,
    h: ArrayLike,
    vx: ArrayLike = 0.0,
    vy: ArrayLike = 0.0,
    ax: ArrayLike = 0.0,
    ay: ArrayLike = 0.0,
    *,
    repeat: int = 1,
) -> dict[str, FloatArray]:
    """The SDFE parameters of many states at once (inputs broadcast together).

    The inverse kinematics of :func:`~strideplan.stance.stance_arguments`, then the stance
    equations above state by state in the compiled core (``_core.stance_sdfe``). ``repeat = r``:
    the states are ``r`` blocks over the same positions (see
    :func:`~strideplan.stance.stance_state`), so configuration terms are computed once.

    Returns a dict of arrays: ``F_zf``, ``F_za`` (N, 2), ``T``, ``Tinv`` (N, 2, 2), ``tau_zf``
    (N, 2) actuator torques at zero foot force, ``u``, ``ud``, ``udd`` (N, 2) and ``valid`` (N,).
    Invalid states have zeros in every field.
    """
    xs, hs, vxs, vys, axs, ays = as_state_batch(x, h, vx, vy, ax, ay)
    n_pos = block_size(xs.size, repeat)
    u_pos, valid_pos, args = stance_arguments(leg, xs[:n_pos], hs[:n_pos])
    status, ud, udd, f_zf, f_za, tau_zf, t_mat, tinv, _ = _core.stance_sdfe(
        *args,
        np.stack([vxs, vys], axis=1).reshape(repeat, n_pos, 2),
        np.stack([axs, ays], axis=1).reshape(repeat, n_pos, 2),
    )
    if status != _core.Status.Ok:
        raise ValueError(f"stance_sdfe failed: {status}")
    u = np.where(valid_pos[:, None], u_pos, 0.0)
    return {
        "F_zf": f_zf.reshape(-1, 2),
        "F_za": f_za.reshape(-1, 2),
        "T": np.tile(t_mat, (repeat, 1, 1)),
        "Tinv": np.tile(tinv, (repeat, 1, 1)),
        "tau_zf": tau_zf.reshape(-1, 2),
        "u": np.tile(u, (repeat, 1)),
        "ud": ud.reshape(-1, 2),
        "udd": udd.reshape(-1, 2),
        "valid": np.tile(valid_pos, repeat),
    }


# The SDFE test of thesis 5.2.2 on many forces and states: every argument broadcasts over leading
# axes (forces (..., 2), F_zf and F_za (..., 2), Tinv (..., 2, 2)), then the C++ core applies
# strideplan::Envelope's torques/contains/margin to each state in one call.
class _Batch(NamedTuple):
    """States and forces as the core's batch functions take them: forces (n, 2), F_zf, F_za
    (m, 2), Tinv (m, 2, 2), the torque interval's lo, hi (m, 2) or None and the unit vectors
    along the leg (m, 2) or None, with m = 1 (one state for every force, not copied) or m = n;
    ``shape`` is the broadcast shape (...) of the result."""

    shape: tuple[int, ...]
    F: FloatArray
    F_zf: FloatArray
    F_za: FloatArray
    Tinv: FloatArray
    lo: FloatArray | None
    hi: FloatArray | None
    axis: FloatArray | None


def _batch(
    F: ArrayLike,
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    interval: tuple[ArrayLike, ArrayLike] | None = None,
    axis: ArrayLike | None = None,
) -> _Batch:
    """The batch of forces, states, interval and axes broadcast together (states copied only
    when there are several)."""
    f, zf, za, ti = (np.asarray(a, dtype=np.float64) for a in (F, F_zf, F_za, Tinv))
    lo, hi = (None, None) if interval is None else (np.asarray(a, np.float64) for a in interval)
    u = None if axis is None else np.asarray(axis, dtype=np.float64)
    if u is not None and u.shape[-1:] != (2,):
        raise ShapeError(f"axis must have shape (..., 2), got {u.shape}")
    one = zf.ndim == 1 and za.ndim == 1 and ti.ndim == 2
    if one and all(a is None or a.ndim == 1 for a in (lo, hi, u)):
        return _Batch(
            f.shape[:-1],
            f.reshape(-1, 2),
            zf[None],
            za[None],
            ti[None],
            None if lo is None else lo[None],
            None if hi is None else hi[None],
            None if u is None else u[None],
        )
    leading = [f.shape[:-1], zf.shape[:-1], za.shape[:-1], ti.shape[:-2]]
    leading += [a.shape[:-1] for a in (lo, hi, u) if a is not None]
    shape = np.broadcast_shapes(*leading)

    def flat(a: FloatArray, tail: tuple[int, ...]) -> FloatArray:
        return np.broadcast_to(a, shape + tail).reshape(-1, *tail)

    return _Batch(
        shape,
        flat(f, (2,)),
        flat(zf, (2,)),
        flat(za, (2,)),
        flat(ti, (2, 2)),
        None if lo is None else flat(lo, (2,)),
        None if hi is None else flat(hi, (2,)),
        None if u is None else np.ascontiguousarray(flat(u, (2,))),
    )


def sdfe_torques(F: ArrayLike, F_za: ArrayLike, Tinv: ArrayLike) -> FloatArray:
    """Actuator torques ``tau = Tinv (F - F_za)`` (..., 2) of body forces ``F`` (eq. 5.2)."""
    b = _batch(F, F_za, F_za, Tinv)
    return np.asarray(_core.sdfe_torques(b.F, b.F_za, b.Tinv)).reshape(*b.shape, 2)


def sdfe_contains(
    F: ArrayLike,
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    ts_max: float,
    tk_max: float,
    mu: float,
    *,
    interval: tuple[ArrayLike, ArrayLike] | None = None,
    load_max: float = np.inf,
    axis: ArrayLike | None = None,
) -> NDArray[np.bool_]:
    """Whether body forces ``F`` are inside their SDFEs (...,): the torque box
    ``|tau_s| <= ts_max``, ``|tau_k| <= tk_max``, then contact ``d_y > 0`` and friction
    ``|d_x| <= mu d_y`` of the foot force ``d = F - F_zf`` (thesis 5.2.2; docs/design.md, "The
    SDFE and its membership rule"), decided by the C++ ``Envelope::contains``.

    ``interval = (lo, hi)`` (..., 2) [N m]: the torque test is ``lo <= tau <= hi`` per actuator
    instead (a supply limit, :mod:`strideplan.supply`; the C++ ``sdfe_inside_interval``).
    ``load_max`` [N]: the structural load limit along the leg ``u . d <= load_max``, tested last
    (``inf``: none, docs/structural-load.md), with ``axis`` (..., 2) the unit vectors ``u`` of
    the states (:func:`leg_axis`; needed with a finite limit, InvalidArgumentError otherwise).
    """
    b = _batch(F, F_zf, F_za, Tinv, interval, axis)
    lim = (float(ts_max), float(tk_max), float(mu), float(load_max))
    _check_axis(b.axis, lim[3])
    inside = _core.sdfe_contains(b.F, b.F_zf, b.F_za, b.Tinv, *lim, b.lo, b.hi, b.axis)
    return np.asarray(inside).reshape(b.shape)


def sdfe_margins(
    F: ArrayLike,
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    ts_max: float,
    tk_max: float,
    mu: float,
    *,
    interval: tuple[ArrayLike, ArrayLike] | None = None,
    load_max: float = np.inf,
    axis: ArrayLike | None = None,
) -> tuple[FloatArray, NDArray[np.intp]]:
    """Signed margins [N] (...,) of body forces ``F`` to their SDFE boundaries and the index into
    :data:`CONSTRAINTS` of the binding constraint (ties to the earlier one).

    Distances in force space to each constraint line: torque limits
    ``(ts_max - |tau_s|) / |Tinv row 0|``, ``(tk_max - |tau_k|) / |Tinv row 1|``, contact ``d_y``,
    friction ``(mu d_y - |d_x|) / sqrt(1 + mu^2)`` with ``d = F - F_zf``; the margin is the
    smallest (positive inside): the C++ ``Envelope::margin``. With ``interval = (lo, hi)`` the
    torque distances are to the nearer end, ``min(hi - tau, tau - lo) / |Tinv row|``. With a load
    limit the last candidate is ``load_max - u . d`` (``axis`` as in :func:`sdfe_contains`; index
    of ``"load"``; ``inf`` without one, so it never binds).
    """
    b = _batch(F, F_zf, F_za, Tinv, interval, axis)
    shape = b.shape
    lim = (float(ts_max), float(tk_max), float(mu), float(load_max))
    _check_axis(b.axis, lim[3])
    u = b.axis
    if b.lo is None or b.hi is None:
        val, code = _core.sdfe_margins(b.F, b.F_zf, b.F_za, b.Tinv, *lim, u)
        return np.asarray(val).reshape(shape), np.asarray(code, dtype=np.intp).reshape(shape)
    # The interval's distances (the core's Envelope has a symmetric box only), on its torques.
    tau = np.asarray(_core.sdfe_torques(b.F, b.F_za, b.Tinv))
    d = b.F - b.F_zf
    rows = np.linalg.norm(b.Tinv, axis=-1)
    lo, hi = b.lo, b.hi
    axial = np.zeros(len(d)) if u is None else u[:, 0] * d[:, 0] + u[:, 1] * d[:, 1]
    m = np.stack(
        [
            np.minimum(hi[:, 0] - tau[:, 0], tau[:, 0] - lo[:, 0]) / rows[:, 0],
            np.minimum(hi[:, 1] - tau[:, 1], tau[:, 1] - lo[:, 1]) / rows[:, 1],
            d[:, 1],
            (mu * d[:, 1] - np.abs(d[:, 0])) / np.sqrt(1 + mu**2),
            load_max - axial,
        ],
        axis=-1,
    )
    idx = np.argmin(m, axis=-1)
    val = np.take_along_axis(m, idx[:, None], axis=-1)[:, 0]
    return val.reshape(shape), np.where(idx == 4, _LOAD, idx).reshape(shape)


def _forces(f: ArrayLike) -> tuple[FloatArray, bool]:
    arr = np.asarray(f, dtype=float)
    single = arr.ndim == 1
    arr = np.atleast_2d(arr)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ShapeError(f"forces must have shape (2,) or (n, 2), got {np.shape(f)}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError("forces must be finite (no NaN or inf)")
    return arr, single


@dataclass(frozen=True)
class Envelope:
    """SDFE of one state: the four points, both affine maps, limits and friction (thesis 5.2.2).

    ``F_10`` is the body force with ``tau = (1, 0)`` N m (shoulder), ``F_01`` with ``(0, 1)``
    (knee); ``T`` maps torques to body force increments, ``Tinv`` back.

    ``tau_lo``, ``tau_hi`` (2,) [N m]: when set (a supply limit at this state's joint rates,
    :mod:`strideplan.supply`), the torque box is ``tau_lo <= tau <= tau_hi`` instead of
    ``|tau_s| <= ts_max``, ``|tau_k| <= tk_max``.

    ``load_max`` [N]: the structural load limit on the foot force along the leg,
    ``axis . d <= load_max`` (``inf``, the default: none; e.g. :data:`RATED_LOAD_FRONT`;
    docs/structural-load.md). ``axis`` (2,): the unit vector along the leg, foot to shoulder, of
    the state (:func:`leg_axis` of its ``(x, h)``;
    :meth:`strideplan.tabulate.Table.envelope` and :meth:`.Leg.envelope` set it; the default
    ``(0, 1)`` is a straight leg).
    """

    F_zf: FloatArray
    F_za: FloatArray
    T: FloatArray
    Tinv: FloatArray
    ts_max: float
    tk_max: float
    mu: float
    tau_lo: FloatArray | None = None
    tau_hi: FloatArray | None = None
    load_max: float = np.inf
    axis: FloatArray = field(default_factory=lambda: np.array([0.0, 1.0]))

    @property
    def interval(self) -> tuple[FloatArray, FloatArray]:
        """The torque interval ``(lo, hi)`` (2,) each [N m] of the torque box."""
        if self.tau_lo is None or self.tau_hi is None:
            lim = np.array([self.ts_max, self.tk_max])
            return -lim, lim
        return np.asarray(self.tau_lo), np.asarray(self.tau_hi)

    def _interval_arg(self) -> tuple[FloatArray, FloatArray] | None:
        return None if self.tau_lo is None else self.interval

    @property
    def F_10(self) -> FloatArray:
        """Body force with unit shoulder torque and zero knee torque [N]."""
        return self.F_za + self.T[:, 0]

    @property
    def F_01(self) -> FloatArray:
        """Body force with zero shoulder torque and unit knee torque [N]."""
        return self.F_za + self.T[:, 1]

    @property
    def tau_zf(self) -> FloatArray:
        """Actuator torques that move the leg with zero foot force [N m]."""
        return self.Tinv @ (self.F_zf - self.F_za)

    def force(self, tau: ArrayLike) -> FloatArray:
        """Body force for actuator torques ``tau`` ((2,) or (n, 2)), eq. 5.2."""
        t = np.asarray(tau, dtype=float)
        force: FloatArray = self.F_za + t @ self.T.T
        return force

    def torques(self, F: ArrayLike) -> FloatArray:
        """Actuator torques ``(tau_s, tau_k)`` for body force ``F`` ((2,) or (n, 2)) [N m]."""
        arr, single = _forces(F)
        tau = sdfe_torques(arr, self.F_za, self.Tinv)
        return tau[0] if single else tau

    def contains(self, F: ArrayLike) -> bool | NDArray[np.bool_]:
        """Whether ``F`` is inside the SDFE (torque box, contact, friction, load; thesis 5.2.2)."""
        arr, single = _forces(F)
        inside = sdfe_contains(
            arr,
            self.F_zf,
            self.F_za,
            self.Tinv,
            self.ts_max,
            self.tk_max,
            self.mu,
            interval=self._interval_arg(),
            load_max=self.load_max,
            axis=self.axis,
        )
        return bool(inside[0]) if single else inside

    def margin(self, F: ArrayLike) -> tuple[FloatArray | float, list[str] | str]:
        """Signed margin [N] of ``F`` and the binding constraint's name (:func:`sdfe_margins`)."""
        arr, single = _forces(F)
        val, idx = sdfe_margins(
            arr,
            self.F_zf,
            self.F_za,
            self.Tinv,
            self.ts_max,
            self.tk_max,
            self.mu,
            interval=self._interval_arg(),
            load_max=self.load_max,
            axis=self.axis,
        )
        names = [CONSTRAINTS[i] for i in idx]
        return (float(val[0]), names[0]) if single else (val, names)

    def halfspaces(self) -> Halfspaces:
        """The SDFE as eight halfspaces ``A F <= b`` (``A`` (8, 2), ``b`` (8,)), rows
        :data:`ROW_NAMES`, computed by the compiled core from ``Tinv``, ``F_za``, ``F_zf``, the
        limits, ``mu`` and ``load_max`` (thesis 5.2.2): a force is inside exactly when every row
        holds, as :meth:`contains` decides (to rounding; the contact row admits ``d_y = 0``).
        The last row is the load limit along the leg ``axis . F <= axis . F_zf + load_max``
        (``b = +inf`` when ``load_max`` is ``inf``).

        With a torque interval the rows are those of the symmetric envelope centred on it:
        ``F_za`` moved by ``T m`` (``m`` the interval's centre), half-widths as limits; an empty
        interval gives the unreachable rows ``0 <= -1``.

        Raises:
            InvalidArgumentError: a non-finite map or point, limits not finite and positive, or
                ``load_max`` not > 0.
        """
        e = _core.Envelope()
        e.F_zf = np.asarray(self.F_zf, dtype=np.float64)
        e.T = np.asarray(self.T, dtype=np.float64)
        e.Tinv = np.asarray(self.Tinv, dtype=np.float64)
        if self.tau_lo is not None:
            lo, hi = self.interval
            half = 0.5 * (hi - lo)
            if not np.all(half > 0):
                A = np.zeros((len(ROW_NAMES), 2))
                return Halfspaces(A, -np.ones(len(ROW_NAMES)))
            e.F_za = np.asarray(self.F_za + self.T @ (0.5 * (hi + lo)), dtype=np.float64)
            e.ts_max = float(half[0])
            e.tk_max = float(half[1])
        else:
            e.F_za = np.asarray(self.F_za, dtype=np.float64)
            e.ts_max = float(self.ts_max)
            e.tk_max = float(self.tk_max)
        e.mu = float(self.mu)
        e.load_max = float(self.load_max)
        e.axis = np.asarray(self.axis, dtype=np.float64)
        e.valid = True
        status, A, b = _core.halfspaces(e)
        raise_for_status(
            status,
            _core.to_string(status),
            ts_max=self.ts_max,
            tk_max=self.tk_max,
            mu=self.mu,
            load_max=self.load_max,
        )
        return Halfspaces(A, b)

    def polygon(self) -> FloatArray:
        """Vertices (m, 2), counter-clockwise, of the SDFE: the torque parallelogram cut by the
        friction cone at ``F_zf`` (empty (0, 2) if they do not meet)."""
        lo, hi = self.interval
        if np.any(lo > hi):
            return np.zeros((0, 2))
        corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
        poly = self.force(corners)
        if np.linalg.det(self.T) < 0:
            poly = poly[::-1]
        mu = self.mu
        # Half-planes a . (F - F_zf) >= 0 of the friction cone.
        for a in (np.array([-1.0, mu]), np.array([1.0, mu])):
            poly = _clip(poly, a, self.F_zf)
            if len(poly) == 0:
                break
        return poly

    def area(self) -> float:
        """Area of the SDFE [N^2]."""
        p = self.polygon()
        if len(p) < 3:
            return 0.0
        x, y = p[:, 0], p[:, 1]
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _clip(poly: FloatArray, a: FloatArray, origin: FloatArray) -> FloatArray:
    """Sutherland-Hodgman clip of a convex polygon by ``a . (p - origin) >= 0``."""
    out: list[FloatArray] = []
    n = len(poly)
    s = (poly - origin) @ a
    for i in range(n):
        j = (i + 1) % n
        if s[i] >= 0:
            out.append(poly[i])
        if (s[i] >= 0) != (s[j] >= 0):
            t = s[i] / (s[i] - s[j])
            out.append(poly[i] + t * (poly[j] - poly[i]))
    return np.array(out).reshape(-1, 2)


def envelope_of_state(
    leg: Leg,
    x: float,
    h: float,
    v: float = 0.0,
    vy: float = 0.0,
    ax: float = 0.0,
    ay: float = 0.0,
    *,
    limits: tuple[float, float] | None = None,
    load_limit: float | None = None,
) -> Envelope:
    """:meth:`.Leg.envelope`: the SDFE of one state computed directly from the dynamics.

    ``load_limit`` [N]: the structural load limit along the leg ``u . d <= load_limit``
    (:func:`load_limit_value`; ``u`` = :func:`leg_axis` ``(x, h)``).
    """
    load_max = load_limit_value(load_limit)
    for name, val in (("x", x), ("h", h), ("v", v), ("vy", vy), ("ax", ax), ("ay", ay)):
        if np.ndim(val) != 0:
            raise ShapeError(f"{name} must be a scalar; use sdfe_points() for many states")
        if not np.isfinite(val):
            raise NonFiniteError(f"{name} must be finite, got {val}")
    pts = sdfe_points(leg, x, h, v, vy, ax, ay)
    if not pts["valid"][0]:
        lo, hi = _reach_hint(leg, h)
        raise UnreachableStateError(
            f"the {leg.name} leg cannot reach shoulder position x = {x} m at h = {h} m within its "
            f"joint limits (or is too close to a singularity); {hi}"
            if lo is None
            else f"the {leg.name} leg cannot reach shoulder position x = {x} m at h = {h} m within "
            f"its joint limits; at this height x must lie in [{lo:.4f}, {hi:.4f}] m"
        )
    ts, tk = limits if limits is not None else leg.torque_limits
    return Envelope(
        pts["F_zf"][0],
        pts["F_za"][0],
        pts["T"][0],
        pts["Tinv"][0],
        float(ts),
        float(tk),
        leg.friction,
        load_max=load_max,
        axis=leg_axis(x, h),
    )


def _reach_hint(leg: Leg, h: float) -> tuple[float | None, float | str]:
    try:
        lo, hi = reachable_x(leg, h)
    except UnreachableStateError:
        return None, f"no position is reachable at h = {h} m"
    return lo, hi
