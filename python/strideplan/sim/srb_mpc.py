"""Planar single-rigid-body force MPC of the half quadruped (convex MPC, Di Carlo et al. 2018).

The trunk is one rigid body in the sagittal plane, state ``s = (x, y, pitch, vx, vy, wz)`` of its
centre of mass (world; ``x`` forward, ``y`` up, pitch counter-clockwise about ``+z``). The inputs
of step ``k`` are the forces the two legs apply to the body, ``u_k = (F_front_x, F_front_y,
F_rear_x, F_rear_y)``: a leg is massless here and passes its force to the body; its moment about
the centre of mass is ``r x F = r_x F_y - r_y F_x`` with ``r`` = foot - centre of mass (world),
given per step and leg (the predicted lever arms). Pitch is small, so the inertia about ``+z`` is
constant and ``r`` is not rotated with the body. Gravity is ``(0, -g)``.

Over a step of ``dt`` the acceleration ``a_k = (sum F / m + (0, -g), sum r x F / I)`` is held
(zero-order hold), so the double integrator is discretised exactly::

    p_{k+1} = p_k + dt v_k + dt^2 / 2 a_k,    v_{k+1} = v_k + dt a_k       (p = (x, y, pitch))

The quadratic programme over the horizon ``N`` (OSQP, Stellato et al. 2020)::

    minimise  sum_{k=1..N} (s_k - ref_k)^T Q (s_k - ref_k)
              + sum_{k=0..N-1} (u_k - n_k)^T R (u_k - n_k)
              + smoothness sum_{k=1..N-1} |u_k - u_{k-1}|^2
    subject to  s_0 = state, the dynamics above,
                a leg not in contact at step k: F = 0;
                a leg in contact: its rows A F <= b (friction pyramid and load box, or
                strideplan's SDFE halfspaces; a row with b = +inf is inactive).

``n_k`` is the nominal force of step k (:meth:`SrbMpc.nominal`): the legs in contact carry the
weight, ``sum F = (0, m g)``, with the least moment about the centre of mass (none when two legs
are in contact), and of those forces the least ``R``-norm. Cheetah's cost ``u^T R u`` pulls
every force towards zero, so its optimum sags under the weight by an amount set by ``R``; about
``n_k`` a body at rest on its reference is held by exactly ``n_k`` at zero cost.

Unlike Cheetah's condensed QP (states eliminated, a dense Hessian rebuilt at every solve), the
states stay variables and the dynamics are equality rows: the matrices are sparse and their
pattern never changes, so :class:`SrbMpc` sets OSQP up once and each solve only writes new
numbers into it (the lever-arm entries of the dynamics, the halfspace rows, the bounds, the
linear cost) and starts from the previous solution.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._extras import require_extra
from ..chain import GRAVITY
from ..errors import NonFiniteError, ShapeError, SimInputError

if TYPE_CHECKING:
    import scipy.sparse

__all__ = ["OSQP_SETTINGS", "MpcSolution", "MpcWeights", "SrbMpc"]

FloatArray = NDArray[np.float64]

#: OSQP's settings of every solve. The problem is scaled by hand (forces in units of the robot's
#: weight, halfspace rows of unit normal, states in m, rad, m/s, rad/s: every variable and row of
#: order one), so OSQP's own scaling is off: it would be computed once, at set-up, from entries
#: that change at every solve. Tolerances 1e-6 on that scale (0.2 mN of force), checked every 5
#: iterations, then polishing (an active-set step after ADMM, which makes the active rows hold to
#: rounding; at 1e-5 it missed the active set of about one random instance in ten). rho adapts every 25 iterations, counted, never timed (OSQP can adapt it by wall
#: time), and there is no time limit: the iterates depend on the calls alone, never on the
#: machine's speed. 4000 iterations (OSQP's default) bound a solve that does not converge; it is
#: then reported, not raised.
OSQP_SETTINGS: dict[str, Any] = {
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "eps_prim_inf": 1e-6,
    "eps_dual_inf": 1e-6,
    "max_iter": 4000,
    "scaling": 0,
    "polishing": True,
    "polish_refine_iter": 3,
    "adaptive_rho": 1,
    "adaptive_rho_interval": 25,
    "check_termination": 5,
    "time_limit": 1e10,
    "warm_starting": True,
    "verbose": False,
}
#: OSQP statuses whose iterate is returned as the forces; any other status returns zero forces.
_USABLE = ("solved", "solved inaccurate")
_LEGS = 2
_STATE = 6
_INPUT = 4


def _weight_tuple(value: object, size: int, name: str, *, positive: bool) -> tuple[float, ...]:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        msg = f"MpcWeights.{name} must be {size} real numbers, got {value!r}"
        raise SimInputError(msg) from None
    if arr.shape != (size,):
        msg = f"MpcWeights.{name} must be {size} numbers, got shape {arr.shape}"
        raise SimInputError(msg)
    bad = ~np.isfinite(arr) | (arr <= 0.0 if positive else arr < 0.0)
    if bad.any():
        need = "finite and > 0" if positive else "finite and >= 0"
        msg = f"MpcWeights.{name} must be {need}, got {arr.tolist()}"
        raise SimInputError(msg)
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class MpcWeights:
    """Weights of the MPC's cost (module docstring), per step of the horizon.

    The defaults follow MIT Cheetah's convex MPC (``Q = (x 2, z 50, pitch 0.25, vx 0.2, vz 0.1,
    wy 0.3)``, ``R = 4e-5`` per N^2 for its 9 kg body), adapted to the 17.5 kg half robot with a
    0.9 kg m^2 trunk bounding at 1-4 m/s: ``R`` scaled by ``(9 / 17.5)^2``, so that the same
    accelerations cost the same; pitch weighted up from 0.25 to 50 and its rate from 0.3 to 1,
    since every stance of a bound pitches the trunk (one leg at a time, 0.3 m from the centre of
    mass), which a trot's diagonal pairs do not; speed weighted up from 0.2 to 1, as a bound's
    stances are short. On the MPC's own model, bounding at 1, 2 and 4 m/s (0.3 s stride, 0.1 s
    stances, horizon 12 of 25 ms, re-solved every 10 ms), these keep the pitch within 0.11 rad
    and the height within 6 cm below its reference.

    Attributes:
        q: diagonal of ``Q`` for ``(x, y, pitch, vx, vy, wz)`` [1/m^2, 1/rad^2, s^2/m^2,
            s^2/rad^2], each ``>= 0``.
        r: diagonal of ``R`` for ``(F_x, F_y)`` of each leg [1/N^2], each ``> 0`` (the QP is
            then strictly convex: one optimum); it weighs a force's distance from the nominal.
        smoothness: weight of ``|u_k - u_{k-1}|^2`` within the horizon [1/N^2], ``>= 0``; off by
            default, since a leg's force must drop to zero at lift-off.

    Raises:
        SimInputError: a weight of the wrong size, not finite or out of its range.
    """

    q: tuple[float, float, float, float, float, float] = (2.0, 50.0, 50.0, 1.0, 0.1, 1.0)
    r: tuple[float, float] = (1.06e-5, 1.06e-5)
    smoothness: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q", _weight_tuple(self.q, _STATE, "q", positive=False))
        object.__setattr__(self, "r", _weight_tuple(self.r, 2, "r", positive=True))
        s = _weight_tuple([self.smoothness], 1, "smoothness", positive=False)[0]
        object.__setattr__(self, "smoothness", s)


@dataclass(frozen=True, eq=False)
class MpcSolution:
    """One solve of :meth:`SrbMpc.solve`.

    Attributes:
        forces: (horizon, 2, 2) force of each leg (0 front, 1 rear) on the body at each step,
            ``(F_x, F_y)`` [N]; exactly 0 for a leg not in contact; all zeros when the solve
            failed (``status`` not ``"solved"`` or ``"solved inaccurate"``). Always finite.
        states: (horizon + 1, 6) the states these forces give from the initial state, by the
            MPC's own model (the exact discretisation above), ``states[0]`` the initial state.
        status: OSQP's status (``"solved"``, ``"solved inaccurate"``, ``"primal infeasible"``,
            ``"maximum iterations reached"``, ...).
        solve_ms: wall time of the whole :meth:`SrbMpc.solve` call [ms].
        iterations: OSQP's ADMM iterations.
    """

    forces: FloatArray
    states: FloatArray
    status: str
    solve_ms: float
    iterations: int

    @property
    def solved(self) -> bool:
        """Whether OSQP solved the QP to its tolerances (``status == "solved"``)."""
        return self.status == "solved"

    def __repr__(self) -> str:
        return (
            f"MpcSolution({self.status}, horizon {self.forces.shape[0]}, "
            f"{self.iterations} iterations, {self.solve_ms:.3f} ms)"
        )


def _real(value: object, name: str, *, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        msg = f"{name} must be a real number, got {type(value).__name__} {value!r}"
        raise SimInputError(msg)
    v = float(value)
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        msg = f"{name} must be finite and {'>= 0' if allow_zero else '> 0'}, got {v!r}"
        raise SimInputError(msg)
    return v


def _count(value: object, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < 1:
        msg = f"{name} must be an integer >= 1, got {value!r}"
        raise SimInputError(msg)
    return int(value)


def _array(
    value: ArrayLike,
    shape: tuple[int, ...],
    name: str,
    *,
    alternative: tuple[int, ...] | None = None,
) -> FloatArray:
    """``value`` as a float array of ``shape`` (or of ``alternative``); ShapeError otherwise.
    NaN and infinity are the caller's to check."""
    want = str(shape) if alternative is None else f"{shape} or {alternative}"
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        msg = f"{name} must be a real array of shape {want}"
        raise ShapeError(msg) from None
    if arr.shape not in (shape, alternative):
        msg = f"{name} must have shape {want}, got {arr.shape}"
        raise ShapeError(msg)
    return arr


def _finite(arr: FloatArray, name: str) -> FloatArray:
    if not np.isfinite(arr).all():
        msg = f"{name} must be finite (it holds NaN or infinity)"
        raise NonFiniteError(msg)
    return arr


class SrbMpc:
    """The force MPC of the half robot: one OSQP problem, set up once, solved at every call.

    Args:
        mass: the whole robot's mass [kg] (the single rigid body: legs included).
        inertia: its pitch inertia about the centre of mass [kg m^2].
        dt: step of the horizon [s].
        horizon: number of steps ``N``.
        weights: the cost (:class:`MpcWeights`).
        max_rows: halfspace rows per leg and step (unused rows: ``b = +inf``).
        gravity: magnitude of gravity along ``-y`` [m/s^2].

    Raises:
        SimInputError: a parameter not finite, not positive or not an integer where one is due.
        MissingExtraError: osqp or scipy is not installed (the ``sim`` extra).
    """

    def __init__(
        self,
        *,
        mass: float,
        inertia: float,
        dt: float,
        horizon: int,
        weights: MpcWeights = MpcWeights(),
        max_rows: int = 8,
        gravity: float = GRAVITY,
    ) -> None:
        require_extra("sim", "osqp", "scipy", needed_by="the force MPC (strideplan.sim)")
        import osqp

        if not isinstance(weights, MpcWeights):
            msg = f"weights must be an MpcWeights, got {type(weights).__name__}"
            raise SimInputError(msg)
        self.mass = _real(mass, "mass")
        self.inertia = _real(inertia, "inertia")
        self.dt = _real(dt, "dt")
        self.horizon = _count(horizon, "horizon")
        self.max_rows = _count(max_rows, "max_rows")
        self.gravity = _real(gravity, "gravity", allow_zero=True)
        self.weights = weights
        n, m = self.horizon, self.max_rows
        # Forces are solved for in units of the robot's weight (at least 1 N): every variable is
        # of order one, which OSQP's tolerances assume.
        self._fs = max(self.mass * max(self.gravity, 1.0), 1.0)
        self._ns = _STATE * (n + 1)
        self._nz = self._ns + _INPUT * n
        # Row blocks: the initial state, the dynamics, the force bounds, the halfspaces.
        self._r_dyn = _STATE
        self._r_bound = _STATE * (n + 1)
        self._r_half = self._r_bound + _INPUT * n
        self._nc = self._r_half + _LEGS * m * n
        P = self._cost_matrix()
        A, self._ids, self._vals = self._constraint_pattern()
        self._lever_slots, self._half_slots = self._slots()
        self._q = np.zeros(self._nz)
        self._l = np.zeros(self._nc)
        self._u = np.zeros(self._nc)
        self._l[self._r_half :] = -np.inf
        self._u[self._r_half :] = np.inf
        # The dynamics rows' right-hand side, gravity's share of the step, never changes.
        g = np.zeros(_STATE)
        g[1], g[4] = -0.5 * self.dt * self.dt * self.gravity, -self.dt * self.gravity
        self._l[self._r_dyn : self._r_bound] = np.tile(g, n)
        self._u[self._r_dyn : self._r_bound] = np.tile(g, n)
        self._q_state = -2.0 * np.asarray(weights.q)
        self._arm_scale = -np.array([0.5 * self.dt * self.dt, self.dt]) * (self._fs / self.inertia)
        self._solver: Any = osqp.OSQP()
        self._sigint = osqp.SolverStatus.OSQP_SIGINT
        self._solver.setup(P, self._q, A, self._l, self._u, **OSQP_SETTINGS)
        self._warm: tuple[FloatArray, FloatArray] | None = None
        self._r4 = np.array([weights.r[0], weights.r[1], weights.r[0], weights.r[1]])

    # --- set-up -------------------------------------------------------------------------------

    def _cost_matrix(self) -> scipy.sparse.csc_matrix:
        """``P`` of OSQP's ``1/2 z^T P z + q^T z`` (upper triangle), forces scaled by ``fs``."""
        import scipy.sparse as sps

        n, w = self.horizon, self.weights
        q_diag = np.concatenate([np.zeros(_STATE), np.tile(w.q, n)])
        r_diag = np.tile(np.array([w.r[0], w.r[1], w.r[0], w.r[1]]), n) * self._fs**2
        P = sps.diags(2.0 * np.concatenate([q_diag, r_diag]))
        if w.smoothness > 0.0 and n > 1:
            d = sps.diags([-np.ones(n - 1), np.ones(n - 1)], [0, 1], shape=(n - 1, n))
            smooth = sps.kron(d.T @ d, sps.eye(_INPUT)) * (2.0 * w.smoothness * self._fs**2)
            P = P + sps.block_diag([sps.csc_matrix((self._ns, self._ns)), smooth])
        return sps.csc_matrix(sps.triu(P, format="csc"))

    def _constraint_pattern(
        self,
    ) -> tuple[scipy.sparse.csc_matrix, NDArray[np.intp], FloatArray]:
        """The constraint matrix with every entry that can ever be non-zero, as entries
        ``(row, col, value)`` in a fixed order; returns the CSC matrix, the entry index of each
        CSC slot (``Ax = values[ids]``) and the entry values (lever arms and rows set per
        solve; at set-up values of the size they will have)."""
        import scipy.sparse as sps

        n, m, dt, fs = self.horizon, self.max_rows, self.dt, self._fs
        rows: list[int] = []
        cols: list[int] = []
        vals: list[float] = []

        def put(r: int, c: int, v: float) -> None:
            rows.append(r)
            cols.append(c)
            vals.append(v)

        for i in range(_STATE):
            put(i, i, 1.0)
        lin = fs / self.mass
        for k in range(n):
            r0, s0, s1, u0 = self._r_dyn + _STATE * k, _STATE * k, _STATE * (k + 1), self._u_col(k)
            for i in range(_STATE):
                put(r0 + i, s1 + i, 1.0)
                put(r0 + i, s0 + i, -1.0)
            for i in range(3):
                put(r0 + i, s0 + 3 + i, -dt)
            for leg in range(_LEGS):
                for axis in range(2):  # x rows take F_x, y rows F_y
                    put(r0 + axis, u0 + 2 * leg + axis, -0.5 * dt * dt * lin)
                    put(r0 + 3 + axis, u0 + 2 * leg + axis, -dt * lin)
        # Lever-arm entries last among the dynamics: (pitch, wz) rows x (F_x, F_y) per leg, at
        # set-up those of a 0.4 m arm.
        ang = fs / self.inertia * 0.4
        for k in range(n):
            r0, u0 = self._r_dyn + _STATE * k, self._u_col(k)
            for row, c in ((2, 0.5 * dt * dt * ang), (5, dt * ang)):
                for leg in range(_LEGS):
                    for axis in range(2):
                        put(r0 + row, u0 + 2 * leg + axis, -c)
        for j in range(_INPUT * n):
            put(self._r_bound + j, self._ns + j, 1.0)
        for k in range(n):
            for leg in range(_LEGS):
                for r in range(m):
                    row = self._r_half + (k * _LEGS + leg) * m + r
                    put(row, self._u_col(k) + 2 * leg, 1.0 if r % 2 == 0 else 0.0)
                    put(row, self._u_col(k) + 2 * leg + 1, 0.0 if r % 2 == 0 else 1.0)
        entry = np.arange(1, len(vals) + 1, dtype=np.float64)
        A = sps.csc_matrix((entry, (rows, cols)), shape=(self._nc, self._nz))
        A.sort_indices()
        ids = np.asarray(np.rint(A.data) - 1, dtype=np.intp)
        values = np.asarray(vals, dtype=np.float64)
        A.data = values[ids]
        return A, ids, values

    def _u_col(self, k: int) -> int:
        return self._ns + _INPUT * k

    def _slots(self) -> tuple[slice, slice]:
        """Where the lever-arm entries and the halfspace entries are in the entry list."""
        n, m = self.horizon, self.max_rows
        lever = 8 * n
        half = 2 * _LEGS * m * n
        end_lever = len(self._vals) - _INPUT * n - half
        return slice(end_lever - lever, end_lever), slice(len(self._vals) - half, None)

    # --- one solve ----------------------------------------------------------------------------

    def solve(
        self,
        state: ArrayLike,
        reference: ArrayLike,
        contact: ArrayLike,
        lever: ArrayLike,
        rows_A: ArrayLike,
        rows_b: ArrayLike,
    ) -> MpcSolution:
        """The forces over the horizon from ``state`` that follow ``reference``.

        Args:
            state: (6,) initial state ``(x, y, pitch, vx, vy, wz)``.
            reference: (horizon + 1, 6) states to follow (row 0, the initial state's, costs
                nothing), or (horizon, 6): the references of steps 1..horizon.
            contact: (horizon, 2) bool: leg (0 front, 1 rear) in contact during step k.
            lever: (horizon, 2, 2) foot - centre of mass of each leg at step k (world) [m].
            rows_A: (horizon, 2, max_rows, 2), rows_b: (horizon, 2, max_rows): the rows
                ``A F <= b`` of each leg at step k, in force of that leg on the body; used where
                the leg is in contact. ``b = +inf`` marks an unused row.

        Returns:
            The forces, the predicted states, OSQP's status; a failed solve (infeasible rows,
            too many iterations) returns zero forces and its status, and the next solve starts
            cold.

        Raises:
            ShapeError: an array of the wrong shape, or ``contact`` not bool.
            NonFiniteError: NaN or infinity in ``state``, ``reference``, ``lever``, ``rows_A``,
                NaN or ``-inf`` in ``rows_b``.
        """
        t0 = time.perf_counter()
        n, m = self.horizon, self.max_rows
        s0 = _finite(_array(state, (_STATE,), "state"), "state")
        ref = _array(reference, (n + 1, _STATE), "reference", alternative=(n, _STATE))
        ref = _finite(ref[-n:], "reference")
        on = np.asarray(contact)
        if on.shape != (n, _LEGS) or on.dtype != np.bool_:
            msg = f"contact must be a bool array of shape ({n}, 2), got {on.dtype} {on.shape}"
            raise ShapeError(msg)
        r = _finite(_array(lever, (n, _LEGS, 2), "lever"), "lever")
        a = _finite(_array(rows_A, (n, _LEGS, m, 2), "rows_A"), "rows_A")
        b = _array(rows_b, (n, _LEGS, m), "rows_b")
        if np.isnan(b).any() or (b == -np.inf).any():
            msg = "rows_b must hold no NaN and no -inf (+inf marks an unused row)"
            raise NonFiniteError(msg)
        self._write(s0, ref, on, r, a, b)
        res = self._solver.solve(raise_error=False)
        if res.info.status_val == self._sigint:
            # OSQP takes SIGINT over while it solves and returns "interrupted": a Ctrl-C.
            raise KeyboardInterrupt
        status = str(res.info.status)
        x = np.asarray(res.x, dtype=np.float64)
        if status in _USABLE and x.shape == (self._nz,) and np.isfinite(x).all():
            forces = x[self._ns :].reshape(n, _LEGS, 2) * self._fs
            forces[~on] = 0.0
            self._warm = (x.copy(), np.asarray(res.y, dtype=np.float64).copy())
        else:
            forces = np.zeros((n, _LEGS, 2))
            self._warm = None
        return MpcSolution(
            forces=forces,
            states=self._rollout(s0, forces, r),
            status=status,
            solve_ms=(time.perf_counter() - t0) * 1e3,
            iterations=int(res.info.iter),
        )

    def _write(
        self,
        s0: FloatArray,
        ref: FloatArray,
        on: NDArray[np.bool_],
        r: FloatArray,
        a: FloatArray,
        b: FloatArray,
    ) -> None:
        """Write this solve's numbers into the fixed pattern and warm-start OSQP."""
        fs = self._fs
        # Lever-arm entries, in the pattern's order (k, row pitch|wz, leg, axis): minus the
        # moment arm of F_x (-r_y) and F_y (r_x), times dt^2/2 (pitch) or dt (wz), over I.
        arm = np.stack([-r[:, :, 1], r[:, :, 0]], axis=-1)  # (n, leg, axis)
        self._vals[self._lever_slots] = (self._arm_scale[:, None, None] * arm[:, None]).ravel()
        # Halfspace rows normalised to unit normals in force units of fs; off where not in
        # contact or unused (b = +inf).
        norm = np.linalg.norm(a, axis=-1)
        active = on[:, :, None] & np.isfinite(b) & (norm > 0.0)
        safe = np.where(norm > 0.0, norm, 1.0)
        unit = np.where(active[..., None], a / safe[..., None], 0.0)
        self._vals[self._half_slots] = unit.ravel()
        upper = np.where(active, b / (safe * fs), np.inf)
        # A zero row with b < 0 cannot be met: kept, so OSQP reports the problem infeasible.
        upper = np.where(on[:, :, None] & (norm == 0.0) & (b < 0.0), b / fs, upper)
        self._u[self._r_half :] = upper.ravel()
        self._l[: self._r_dyn] = s0
        self._u[: self._r_dyn] = s0
        free = np.repeat(on, 2, axis=1).ravel()
        self._l[self._r_bound : self._r_half] = np.where(free, -np.inf, 0.0)
        self._u[self._r_bound : self._r_half] = np.where(free, np.inf, 0.0)
        self._q[_STATE : self._ns] = (self._q_state * ref).ravel()
        self._q[self._ns :] = (-2.0 * fs * self._r4 * self._nominal(on, r)).ravel()
        self._solver.update(q=self._q, l=self._l, u=self._u, Ax=self._vals[self._ids])
        if self._warm is None:
            self._solver.warm_start(x=np.zeros(self._nz), y=np.zeros(self._nc))
        else:
            self._solver.warm_start(x=self._warm[0], y=self._warm[1])

    def nominal(self, contact: ArrayLike, lever: ArrayLike) -> FloatArray:
        """The nominal forces (horizon, 2, 2) of the cost (module docstring) for ``contact``
        (horizon, 2) bool and ``lever`` (horizon, 2, 2) [m]; zero for a leg not in contact.

        Raises:
            ShapeError, NonFiniteError: as :meth:`solve`.
        """
        n = self.horizon
        on = np.asarray(contact)
        if on.shape != (n, _LEGS) or on.dtype != np.bool_:
            msg = f"contact must be a bool array of shape ({n}, 2), got {on.dtype} {on.shape}"
            raise ShapeError(msg)
        r = _finite(_array(lever, (n, _LEGS, 2), "lever"), "lever")
        return self._nominal(on, r).reshape(n, _LEGS, 2)

    def _nominal(self, on: NDArray[np.bool_], r: FloatArray) -> FloatArray:
        """(horizon, 4) nominal forces. One leg in contact carries the weight, ``(0, m g)``.
        Two legs: with ``F_front = (X, m g / 2 + y)``, ``F_rear = (-X, m g / 2 - y)`` the force
        rows hold, and the moment vanishes where ``p X + q y = c`` (``p = r_rear,y - r_front,y``,
        ``q = r_front,x - r_rear,x``, ``c = -m g (r_front,x + r_rear,x) / 2``); the least
        ``2 R_x X^2 + 2 R_y y^2`` on that line is ``(X, y) = c (p / R_x, q / R_y) / (p^2 / R_x
        + q^2 / R_y)``. Feet at one point (``p = q = 0``) cannot cancel the moment: half the
        weight each."""
        weight = self.mass * self.gravity
        front, rear = on[:, 0], on[:, 1]
        both = front & rear
        out = np.zeros((self.horizon, _INPUT))
        out[front & ~rear, 1] = weight
        out[rear & ~front, 3] = weight
        wx, wy = self.weights.r
        p = r[:, 1, 1] - r[:, 0, 1]
        q = r[:, 0, 0] - r[:, 1, 0]
        den = p * p / wx + q * q / wy
        apart = both & (np.hypot(p, q) > 1e-9)
        lam = np.where(apart, -0.5 * weight * (r[:, 0, 0] + r[:, 1, 0]), 0.0) / np.where(
            apart, den, 1.0
        )
        x, y = lam * p / wx, lam * q / wy
        half = 0.5 * weight
        out[both] = np.stack([x, half + y, -x, half - y], axis=1)[both]
        return out

    def predict(self, state: ArrayLike, forces: ArrayLike, lever: ArrayLike) -> FloatArray:
        """States (horizon + 1, 6) from ``state`` under ``forces`` (horizon, 2, 2) at the lever
        arms ``lever`` (horizon, 2, 2), by the MPC's exact zero-order-hold model."""
        n = self.horizon
        s0 = _finite(_array(state, (_STATE,), "state"), "state")
        f = _finite(_array(forces, (n, _LEGS, 2), "forces"), "forces")
        r = _finite(_array(lever, (n, _LEGS, 2), "lever"), "lever")
        return self._rollout(s0, f, r)

    def _rollout(self, s0: FloatArray, f: FloatArray, r: FloatArray) -> FloatArray:
        n = self.horizon
        acc = np.empty((n, 3))
        acc[:, :2] = f.sum(axis=1) / self.mass
        acc[:, 1] -= self.gravity
        acc[:, 2] = (r[:, :, 0] * f[:, :, 1] - r[:, :, 1] * f[:, :, 0]).sum(axis=1) / self.inertia
        v = s0[3:] + self.dt * np.vstack([np.zeros(3), np.cumsum(acc, axis=0)])
        step = self.dt * v[:-1] + 0.5 * self.dt * self.dt * acc
        p = s0[:3] + np.vstack([np.zeros(3), np.cumsum(step, axis=0)])
        return np.hstack([p, v])

    def __repr__(self) -> str:
        return (
            f"SrbMpc(mass={self.mass:g} kg, inertia={self.inertia:g} kg m^2, "
            f"dt={self.dt * 1e3:g} ms, horizon={self.horizon}, max_rows={self.max_rows})"
        )
