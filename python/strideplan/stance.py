"""The stance model of a leg: the 4.2.2 stance simulator ("moment method") in one place.

The foot is pinned at the origin and the shoulder is at ``(x, h)`` with velocity ``(vx, vy)`` and
acceleration ``(ax, ay)`` (docs/design.md, "Conventions"). For the stance dynamics the shoulder's
motion is modelled as two massless prismatic "carrier" joints (along ``x`` then ``y``) at the root
of the chain (:func:`stance_chain`), so the general screw-theory chain of :mod:`strideplan.chain`
handles the moving base with no special case: the generalised force on the carriers is the force the
body applies to the leg, ``-F_b``. This module turns shoulder states into joint states
(:func:`solve_ik`, :func:`stance_state`), bounds the stride (:func:`reachable_x`,
:func:`stride_states`) and prepares the compiled stance equations that give the SDFE
(:func:`stance_arguments`, used by :func:`strideplan.envelope.sdfe_points` and
:func:`strideplan.tabulate.tabulate`).

Branch and validity. Inverse kinematics is solved on the branch selected by
``Leg.knee_direction`` (``+1``: the knee lies on the ``-x`` side of the shoulder-foot line): in
closed form by the compiled core for legs equivalent to two links, otherwise by Newton's method
from the best point of a grid over the joint-limit box. A state is *valid* when the solution
converges (foot residual < 1e-10 m), lies within the joint limits, and the foot Jacobian's
condition (smallest / largest singular value) is at least ``Leg.singularity_tol``
(:func:`newton_ik`). Invalid states are flagged, never returned as NaN: their joint values are the
starting guess.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .chain import Chain, chain_point_terms, planar_chain
from .errors import NonFiniteError, UnreachableStateError

if TYPE_CHECKING:
    from .leg import Leg

__all__ = [
    "FootFunction",
    "StanceArgs",
    "StanceState",
    "as_state_batch",
    "block_size",
    "branch_ok",
    "foot_rel",
    "ik_targets",
    "newton_ik",
    "reachable_x",
    "solve_ik",
    "stance_arguments",
    "stance_chain",
    "stance_state",
    "stride_states",
    "two_link_equivalent",
]

FloatArray = NDArray[np.float64]
#: ``foot_rel``-like evaluation: actuated coordinates (N, 2) -> foot relative to the shoulder
#: (N, 2), knee point (N, 2), d foot / d u (N, 2, 2).
FootFunction = Callable[["Leg", FloatArray], tuple[FloatArray, FloatArray, FloatArray]]
#: Leading arguments of the compiled stance calls: chain, coupling B, foot link, foot offset,
#: drive inertias, configurations q, validity.
StanceArgs = tuple[Any, FloatArray, int, float, FloatArray, FloatArray, NDArray[np.uint8]]
_GRID = 48
_NEWTON_ITERS = 40
_RESIDUAL_TOL = 1e-10


def stance_chain(leg: Leg) -> tuple[Chain, FloatArray]:
    """The chain (carriers + links) and ``B`` with ``Q = B U``, ``U = (sx, sy, u1, u2)``.

    Drive inertias are not in the chain (they act on actuated coordinates ``u``): add
    ``diag(0, 0, I_d1, I_d2)`` to ``B^T M B``.
    """
    cached = leg._cache.get("stance_chain")
    if cached is not None:
        return cached  # type: ignore[no-any-return]
    links = leg.links
    chain = Chain.make(
        ["prismatic", "prismatic"] + [lk.joint for lk in links],
        [0.0, 0.0] + [lk.length for lk in links],
        [0.0, 0.0] + [lk.com for lk in links],
        [0.0, 0.0] + [lk.mass for lk in links],
        [0.0, 0.0] + [lk.inertia for lk in links],
        axis_angle=[0.0, np.pi / 2] + [lk.axis_angle for lk in links],
    )
    n = leg.n_links
    b = np.zeros((n + 2, 4))
    b[0, 0] = b[1, 1] = 1.0
    b[2:, 2:] = leg.C
    leg._cache["stance_chain"] = (chain, b)
    return chain, b


def foot_rel(leg: Leg, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Foot position relative to the shoulder (N, 2), the knee point (N, 2) and d foot / d u
    (N, 2, 2) at actuated coordinates ``u`` (N, 2)."""
    chain, b = stance_chain(leg)
    q = np.concatenate([np.zeros((u.shape[0], 2)), u @ leg.C.T], axis=1)
    last = chain.n - 1
    foot, jac, _ = chain_point_terms(chain, q, None, last, chain.length[last])
    knee = chain_point_terms(chain, q, None, 2, chain.length[2])[0]
    return foot, knee, (jac @ b)[:, :, 2:]


def branch_ok(leg: Leg, foot: FloatArray, knee: FloatArray) -> NDArray[np.bool_]:
    """Whether the knee lies on the side of the shoulder-foot line ``Leg.knee_direction`` names."""
    cross = foot[..., 0] * knee[..., 1] - foot[..., 1] * knee[..., 0]
    return (-leg.knee_direction * cross) > 0 if leg.knee_direction else np.ones_like(cross, bool)


def _grid(leg: Leg) -> tuple[FloatArray, FloatArray, FloatArray]:
    cached = leg._cache.get("ik_grid")
    if cached is not None:
        return cached  # type: ignore[no-any-return]
    axes = []
    for lo, hi in leg.joint_limits:
        pad = 0.15 * (hi - lo)
        axes.append(np.linspace(lo - pad, hi + pad, _GRID))
    uu = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    foot, knee, _ = foot_rel(leg, uu)
    ok = branch_ok(leg, foot, knee)
    out = (uu[ok], foot[ok], knee[ok])
    leg._cache["ik_grid"] = out
    return out


def two_link_equivalent(leg: Leg) -> tuple[float, float] | None:
    """``(L1, L2)`` if the foot is ``L1 e(u1) + L2 e(u1 + u2)`` (closed-form IK), else None.

    True for revolute chains whose coupling gives every link the absolute angle ``u1`` or
    ``u1 + u2``: the plain two-link front leg and the rear leg's parallel four-bar.
    """
    if "two_link" not in leg._cache:
        leg._cache["two_link"] = _find_two_link_equivalent(leg)
    out: tuple[float, float] | None = leg._cache["two_link"]
    return out


def _find_two_link_equivalent(leg: Leg) -> tuple[float, float] | None:
    if any(lk.joint != "revolute" for lk in leg.links):
        return None
    absolute = np.cumsum(leg.C, axis=0)
    l1 = l2 = 0.0
    for row, lk in zip(absolute, leg.links, strict=True):
        if np.array_equal(row, [1.0, 0.0]):
            l1 += lk.length
        elif np.array_equal(row, [1.0, 1.0]):
            l2 += lk.length
        else:
            return None
    return (l1, l2) if l1 > 0 and l2 > 0 else None


def ik_targets(x: ArrayLike, h: ArrayLike) -> FloatArray:
    """Foot positions relative to the shoulder (N, 2) for shoulders at ``(x, h)`` (broadcast)."""
    x = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
    h = np.atleast_1d(np.asarray(h, dtype=float)).ravel()
    return -np.stack(np.broadcast_arrays(x, h), axis=-1)


def solve_ik(
    leg: Leg, x: ArrayLike, h: ArrayLike, *, general: bool = False
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Actuated coordinates ``u`` (N, 2) placing the shoulder at ``(x, h)`` above the foot.

    Returns ``(u, valid)``; see the module docstring for the validity rule. Two-link-equivalent
    legs are solved in closed form by the compiled core (``_core.stance_ik_two_link``);
    ``general=True`` forces the grid + Newton path used for any other chain (the tests check both
    agree).
    """
    target = ik_targets(x, h)
    lengths = None if general else two_link_equivalent(leg)
    if lengths is None:
        gu, gfoot, _ = _grid(leg)
        u = np.empty((target.shape[0], 2))
        g2 = (gfoot**2).sum(axis=1)
        for start in range(0, target.shape[0], 2048):
            t = target[start : start + 2048]
            # |g - t|^2 = |g|^2 - 2 g.t + |t|^2; the last term does not change the argmin.
            d2 = g2[None, :] - 2.0 * (t @ gfoot.T)
            u[start : start + 2048] = gu[np.argmin(d2, axis=1)]
        return newton_ik(leg, target, u)
    chain, b = stance_chain(leg)
    last = chain.n - 1
    status, u_c, valid_c = _core.stance_ik_two_link(
        planar_chain(chain),
        b,
        last,
        chain.length[last],
        2,
        lengths[0],
        lengths[1],
        int(leg.knee_direction),
        np.asarray(leg.joint_limits, dtype=np.float64),
        float(leg.singularity_tol),
        np.ascontiguousarray(target),
    )
    if status != _core.Status.Ok:
        raise ValueError(f"stance_ik_two_link failed: {status}")
    return u_c, valid_c


def newton_ik(
    leg: Leg,
    target: FloatArray,
    u: FloatArray,
    *,
    iterations: int = _NEWTON_ITERS,
    foot: FootFunction = foot_rel,
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Newton's method from ``u`` (N, 2) towards the foot positions ``target`` (N, 2), then the
    validity rule of the module docstring: returns ``(u, valid)``, invalid states at their start.

    ``iterations = 0`` only applies the rule (to a start that is already exact, such as a closed
    form); ``foot`` evaluates the foot (default :func:`foot_rel`).
    """
    u = u.copy()
    u0 = u.copy()
    active = np.arange(u.shape[0] if iterations > 0 else 0)
    for _ in range(iterations):
        pos, _, jac = foot(leg, u[active])
        r = pos - target[active]
        moving = np.any(np.abs(r) >= 1e-14, axis=1)
        active, r, jac = active[moving], r[moving], jac[moving]
        if active.size == 0:
            break
        det = np.linalg.det(jac)
        safe = np.abs(det) > 1e-14
        step = np.zeros_like(r)
        step[safe] = np.linalg.solve(jac[safe], r[safe][..., None])[..., 0]
        # Limit each Newton step (0.3 rad) so the iterate stays on its branch.
        scale = np.maximum(1.0, np.abs(step).max(axis=1) / 0.3)
        u[active] -= step / scale[:, None]
    pos, knee, jac = foot(leg, u)
    res = np.linalg.norm(pos - target, axis=1)
    sv = np.linalg.svd(jac, compute_uv=False)
    cond = sv[:, -1] / np.maximum(sv[:, 0], 1e-300)
    lims = np.asarray(leg.joint_limits)
    within = np.all((u >= lims[:, 0] - 1e-12) & (u <= lims[:, 1] + 1e-12), axis=1)
    valid = (
        (res < _RESIDUAL_TOL)
        & within
        & (cond >= leg.singularity_tol)
        & branch_ok(leg, pos, knee)
        & np.all(np.isfinite(u), axis=1)
    )
    u = np.where(valid[:, None] & np.isfinite(u), u, u0)
    return u, valid


@dataclass(frozen=True)
class StanceState:
    """Joint state of a batch of stance states (arrays with leading axis N).

    ``U = (sx, sy, u1, u2)`` and its rates; ``Q = B U`` are the chain coordinates;
    ``jac_u`` is the foot Jacobian with respect to ``u`` (N, 2, 2); ``valid`` flags states the leg
    can reach (see the module docstring).
    """

    U: FloatArray
    Ud: FloatArray
    Udd: FloatArray
    Q: FloatArray
    Qd: FloatArray
    Qdd: FloatArray
    jac_u: FloatArray
    valid: NDArray[np.bool_]

    @property
    def u(self) -> FloatArray:
        """Actuated coordinates (N, 2)."""
        return self.U[:, 2:]

    @property
    def ud(self) -> FloatArray:
        """Actuated rates (N, 2)."""
        return self.Ud[:, 2:]

    @property
    def udd(self) -> FloatArray:
        """Actuated accelerations (N, 2)."""
        return self.Udd[:, 2:]


def as_state_batch(*arrays: ArrayLike) -> list[FloatArray]:
    """Shoulder state arrays ``x, h, vx, vy, ax, ay`` (any leading subset) broadcast together and
    flattened; raises :class:`~strideplan.errors.NonFiniteError` for a NaN or infinite value."""
    out = [np.atleast_1d(np.asarray(a, dtype=float)) for a in arrays]
    out = [np.ravel(a) for a in np.broadcast_arrays(*out)]
    for name, a in zip(("x", "h", "vx", "vy", "ax", "ay"), out, strict=True):
        if not np.all(np.isfinite(a)):
            raise NonFiniteError(f"{name} must be finite, got {a[~np.isfinite(a)][:3]}")
    return out


def block_size(n_states: int, repeat: int) -> int:
    """States per block when ``n_states`` are ``repeat`` consecutive blocks over the same
    positions; raises ValueError unless ``repeat >= 1`` divides ``n_states``."""
    n_pos = n_states // repeat if repeat >= 1 else 0
    if repeat < 1 or n_pos * repeat != n_states:
        raise ValueError(f"repeat={repeat} does not divide the {n_states} states")
    return n_pos


def stance_state(
    leg: Leg,
    x: ArrayLike,
    h: ArrayLike,
    vx: ArrayLike = 0.0,
    vy: ArrayLike = 0.0,
    ax: ArrayLike = 0.0,
    ay: ArrayLike = 0.0,
    *,
    repeat: int = 1,
) -> StanceState:
    """Joint positions, rates and accelerations for shoulder states (broadcast together).

    The foot stays at rest: ``s_dot + J_u u_dot = 0`` and ``s_ddot + J_u u_ddot + J_dot u_dot = 0``.
    ``repeat = r`` declares that the states are ``r`` consecutive blocks over the same positions
    (one table cell at several velocities): the configuration is then solved once per position.
    """
    x, h, vx, vy, ax, ay = as_state_batch(x, h, vx, vy, ax, ay)
    chain, b = stance_chain(leg)
    n_pos = block_size(x.size, repeat)
    u_pos, valid_pos = solve_ik(leg, x[:n_pos], h[:n_pos])
    u, valid = np.tile(u_pos, (repeat, 1)), np.tile(valid_pos, repeat)
    U = np.concatenate([np.stack([x, h], axis=1), u], axis=1)
    Q = U @ b.T
    last = chain.n - 1
    jac_pos = chain_point_terms(chain, Q[:n_pos], None, last, chain.length[last])[1] @ b
    jac_u = np.tile(jac_pos[:, :, 2:], (repeat, 1, 1))
    sd = np.stack([vx, vy], axis=1)
    sdd = np.stack([ax, ay], axis=1)
    # J_u^-1 once per position, applied to the `repeat` blocks (s) of rates over the positions (b).
    inv_j = np.linalg.inv(np.where(valid_pos[:, None, None], jac_pos[:, :, 2:], np.eye(2)))
    ud = -np.einsum("bij,sbj->sbi", inv_j, sd.reshape(repeat, n_pos, 2)).reshape(-1, 2)
    Ud = np.concatenate([sd, ud], axis=1)
    Qd = Ud @ b.T
    # J-dot qd per state (the configuration is the same in every block).
    bias = chain_point_terms(chain, Q[:n_pos], Qd, last, chain.length[last])[2]
    rhs = (sdd + bias.reshape(Q.shape[0], 2)).reshape(repeat, n_pos, 2)
    udd = -np.einsum("bij,sbj->sbi", inv_j, rhs).reshape(-1, 2)
    Udd = np.concatenate([sdd, udd], axis=1)
    zero = ~valid
    if zero.any():
        Ud[zero, 2:] = 0.0
        Udd[zero, 2:] = 0.0
    return StanceState(U, Ud, Udd, Q, Ud @ b.T, Udd @ b.T, jac_u, valid)


def reachable_x(leg: Leg, h: float, *, samples: int = 801) -> tuple[float, float]:
    """The widest interval of shoulder positions ``x`` that are valid states at height ``h``.

    Found on a scan of ``samples`` points and refined by bisection to 1e-9 m, once per leg,
    height and ``samples`` (memoised on the immutable leg). Raises
    :class:`~strideplan.errors.UnreachableStateError` if no position is valid.
    """
    h = float(h)
    if not np.isfinite(h):
        raise NonFiniteError(f"h must be finite, got {h}")
    key = f"reachable_x:{h!r}:{int(samples)}"
    if key not in leg._cache:
        leg._cache[key] = _scan_reachable_x(leg, h, int(samples))
    out: tuple[float, float] = leg._cache[key]
    return out


def _scan_reachable_x(leg: Leg, h: float, samples: int) -> tuple[float, float]:
    reach = sum(lk.length for lk in leg.links)
    xs = np.linspace(-reach, reach, samples)
    _, ok = solve_ik(leg, xs, np.full_like(xs, h))
    if not ok.any():
        raise UnreachableStateError(
            f"the {leg.name} leg reaches no shoulder position at height h = {h} m"
        )
    # Longest run of valid samples.
    idx = np.flatnonzero(ok)
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    best = int(np.argmax(ends - starts))
    i0, i1 = int(starts[best]), int(ends[best])

    def refine(inside: float, outside: float) -> float:
        for _ in range(60):
            mid = 0.5 * (inside + outside)
            if solve_ik(leg, [mid], [h])[1][0]:
                inside = mid
            else:
                outside = mid
            if abs(outside - inside) < 1e-10:
                break
        return inside

    lo = refine(xs[i0], xs[i0 - 1]) if i0 > 0 else float(xs[0])
    hi = refine(xs[i1], xs[i1 + 1]) if i1 < samples - 1 else float(xs[-1])
    return float(lo), float(hi)


def stride_states(leg: Leg, h: float, n: int = 50) -> FloatArray:
    """Shoulder positions (n, 2) of one stride at height ``h``: ``n`` equally spaced ``x`` across
    :func:`reachable_x` (thesis 4.2.2 uses fifty)."""
    lo, hi = reachable_x(leg, h)
    pad = 1e-6 * (hi - lo)
    x = np.linspace(lo + pad, hi - pad, int(n))
    return np.stack([x, np.full_like(x, float(h))], axis=1)


def stance_arguments(
    leg: Leg, x: FloatArray, h: FloatArray
) -> tuple[FloatArray, NDArray[np.bool_], StanceArgs]:
    """Inverse kinematics of shoulder positions ``(x, h)`` (N,) and the leading arguments of the
    compiled stance equations (``_core.stance_sdfe``, ``_core.stance_coefficients``, thesis
    5.2.2): returns ``(u, valid, args)``, ``args`` = chain, coupling, foot link and offset, drive
    inertias, configurations ``q`` (N, n), validity (N) as uint8."""
    chain, b = stance_chain(leg)
    u, valid = solve_ik(leg, x, h)
    q = np.concatenate([np.stack([x, h], axis=1), u], axis=1) @ b.T
    last = chain.n - 1
    args = (
        planar_chain(chain),
        b,
        last,
        chain.length[last],
        np.asarray(leg.drive_inertia, dtype=np.float64),
        np.ascontiguousarray(q),
        valid.astype(np.uint8),
    )
    return u, valid, args
