"""Chain dynamics and the four SDFE points, cross-validated against Pinocchio and closed forms.

Under test: the numpy screw theory of ``reference.dynamics`` (mass matrix, ``H``,
inverse and forward dynamics; the compiled chain terms are held against it in
test_offline_dynamics.py), and the working path's stance state and four SDFE points
(``strideplan.stance.stance_state``, the compiled ``sdfe_points``) and inverse kinematics.
Independent references: Pinocchio (``pin``: CRBA mass matrix, RNEA inverse dynamics with an external
foot force, armature) on >= 1000 random states of the front leg and of a 3-link chain with a
prismatic joint; closed forms (static weight, massless leg = static Jacobian map); conservation of
energy under forward dynamics; the thesis's trends (figs 4-10..4-17).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest
from pin_models import pin_inverse_dynamics, pin_model
from reference.dynamics import (
    bias_forces,
    forward_dynamics,
    h_tensor,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    potential_energy,
)
from scipy.integrate import solve_ivp

import strideplan as sp
from strideplan.chain import Chain
from strideplan.envelope import sdfe_points
from strideplan.stance import solve_ik, stance_chain, stance_state

N_STATES = 1000


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def three_link() -> Chain:
    return Chain.make(
        ["revolute", "prismatic", "revolute"],
        [0.3, 0.25, 0.2],
        [0.12, 0.1, 0.09],
        [1.1, 0.6, 0.4],
        [0.011, 0.004, 0.002],
        axis_angle=[0.0, 0.35, 0.0],
        armature=[3e-3, 1e-3, 5e-4],
    )


def front_stance_chain() -> Chain:
    chain, _ = stance_chain(sp.Leg.front())
    leg = sp.Leg.front()
    return Chain.make(
        chain.kinds,
        chain.length,
        chain.com,
        chain.mass,
        chain.inertia,
        axis_angle=chain.axis_angle,
        armature=[0.0, 0.0, *leg.drive_inertia],
    )


@pytest.mark.parametrize("make", [three_link, front_stance_chain])
def test_mass_matrix_and_inverse_dynamics_match_pinocchio(make):
    chain = make()
    model, tips = pin_model(chain)
    data = model.createData()
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (N_STATES, chain.n))
    qd = rng.normal(0, 3, (N_STATES, chain.n))
    qdd = rng.normal(0, 30, (N_STATES, chain.n))
    force = rng.normal(0, 200, (N_STATES, 2))
    last = chain.n - 1
    m = mass_matrix(chain, q)
    tau = inverse_dynamics(chain, q, qd, qdd, point_forces=[(last, chain.length[last], force)])
    err_m = err_tau = 0.0
    for b in range(N_STATES):
        mp = pin.crba(model, data, q[b])
        mp = np.triu(mp) + np.triu(mp, 1).T
        err_m = max(err_m, _rel(m[b], mp))
        tp = pin_inverse_dynamics(model, tips[last], q[b], qd[b], qdd[b], force[b])
        err_tau = max(err_tau, _rel(tau[b], tp))
    assert err_m <= 1e-9
    assert err_tau <= 1e-9


def test_h_tensor_reproduces_velocity_product_torques():
    chain = three_link()
    rng = np.random.default_rng(3)
    q = rng.uniform(-2, 2, (50, 3))
    qd = rng.normal(0, 2, (50, 3))
    h = h_tensor(chain, q)
    assert np.allclose(
        np.einsum("bijl,bj,bl->bi", h, qd, qd), bias_forces(chain, q, qd), rtol=1e-12, atol=1e-12
    )


def _random_stance_states(leg: sp.Leg, seed: int) -> tuple[dict, object, np.ndarray]:
    """strideplan's SDFE and stance state of random states across the workspace (speeds to
    15 m/s, shoulder accelerations to 20 m/s^2), and N_STATES indices of valid ones."""
    rng = np.random.default_rng(seed)
    n = 2 * N_STATES
    x = rng.uniform(-0.3, 0.3, n)
    h = rng.uniform(0.35, 0.5, n)
    vx, vy = rng.uniform(0, 15, n), rng.uniform(-1, 1, n)
    ax, ay = rng.uniform(-20, 20, n), rng.uniform(-20, 20, n)
    pts = sdfe_points(leg, x, h, vx, vy, ax, ay)
    st = stance_state(leg, x, h, vx, vy, ax, ay)
    ok = np.flatnonzero(pts["valid"])[:N_STATES]
    assert ok.size == N_STATES
    return pts, st, ok


def test_four_points_match_pinocchio_on_random_stance_states():
    """F_zf, F_za, F_10, F_01 from strideplan vs RNEA solved for the body and foot forces."""
    leg = sp.Leg.front()
    chain = front_stance_chain()
    model, tips = pin_model(chain)
    pts, st, ok = _random_stance_states(leg, seed=11)
    worst = 0.0
    for b in ok:
        q, qd, qdd = st.Q[b], st.Qd[b], st.Qdd[b]

        def generalised(foot: np.ndarray, q=q, qd=qd, qdd=qdd) -> np.ndarray:
            return pin_inverse_dynamics(model, tips[-1], q, qd, qdd, foot)  # [-F_b ; tau]

        env = sp.Envelope(pts["F_zf"][b], pts["F_za"][b], pts["T"][b], pts["Tinv"][b], 1, 1, 1)
        for mine, ref in zip(
            (env.F_zf, env.F_za, env.F_10, env.F_01), _four_points(generalised), strict=True
        ):
            worst = max(worst, _rel(mine, ref))
    assert worst <= 1e-9


def _four_points(generalised: Callable[[np.ndarray], np.ndarray]) -> list[np.ndarray]:
    """F_zf, F_za, F_10, F_01 from generalised forces ``[-F_b ; tau](F_g)`` (linear in the foot
    force F_g): zero foot force gives F_zf; the foot force that makes tau zero, (1, 0) or (0, 1)
    gives the other three (three 2x2 solves)."""
    t0 = generalised(np.zeros(2))
    jt = np.stack([generalised(e) - t0 for e in np.eye(2)], axis=1)  # d [-F_b ; tau] / d F_g
    points = [-t0[:2]]
    for tau in (np.zeros(2), np.array([1.0, 0.0]), np.array([0.0, 1.0])):
        points.append(-(t0[:2] + jt[:2] @ np.linalg.solve(jt[2:], tau - t0[2:])))
    return points


def test_static_leg_weighs_its_mass_downward():
    leg = sp.Leg.front()
    x = np.linspace(-0.25, 0.25, 11)
    pts = sdfe_points(leg, x, 0.45)
    assert pts["valid"].all()
    assert np.allclose(pts["F_zf"], [[0.0, -leg.mass * 9.81]] * 11, atol=1e-12)


def test_massless_leg_is_the_static_jacobian_map():
    leg = sp.Leg.front()
    links = [sp.Link(lk.name, lk.length, lk.com, 0.0, 0.0) for lk in leg.links]
    massless = sp.Leg(
        [*links[:-1], sp.Link("tip", links[-1].length, links[-1].com, 1e-300, 0.0)],
        drive_inertia=(0.0, 0.0),
        torque_limits=leg.torque_limits,
        joint_limits=leg.joint_limits,
    )
    env = massless.envelope(0.05, 0.42, v=8.0)
    assert np.allclose(env.F_zf, 0.0, atol=1e-12)
    assert np.allclose(env.F_za, 0.0, atol=1e-12)
    # Static map: F_b = F_g and tau = -J_u^T F_g.
    st = stance_state(massless, 0.05, 0.42)
    f = np.array([40.0, 600.0])
    assert np.allclose(env.torques(f), -(st.jac_u[0].T @ f), rtol=1e-12)


def test_forward_dynamics_conserves_energy():
    chain = three_link()
    q0 = np.array([-1.2, 0.05, 0.9])
    qd0 = np.array([2.0, -0.3, -4.0])

    def rhs(_t, y):
        return np.concatenate([y[3:], forward_dynamics(chain, y[:3], y[3:], np.zeros(3))[0]])

    sol = solve_ivp(
        rhs, (0.0, 1.0), np.concatenate([q0, qd0]), rtol=1e-11, atol=1e-12, method="DOP853"
    )
    energy = kinetic_energy(chain, sol.y[:3].T, sol.y[3:].T) + potential_energy(chain, sol.y[:3].T)
    scale = kinetic_energy(chain, q0, qd0)[0] + abs(potential_energy(chain, q0)[0])
    assert np.max(np.abs(energy - energy[0])) / scale <= 1e-6


def test_points_are_exactly_affine_in_v_squared():
    leg = sp.Leg.front()
    v = np.array([0.0, 2.0, 5.0, 10.0, 15.0])
    pts = sdfe_points(leg, 0.1, 0.45, v)
    for key in ("F_zf", "F_za"):
        slope = (pts[key][-1] - pts[key][0]) / v[-1] ** 2
        assert np.allclose(pts[key], pts[key][0] + np.outer(v**2, slope), rtol=1e-12, atol=1e-9)
    assert np.allclose(pts["T"], pts["T"][0], rtol=1e-14)


def _centroid_x(poly: np.ndarray) -> tuple[float, float]:
    x, y = poly[:, 0], poly[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = cross.sum() / 2
    return float(((x + np.roll(x, -1)) * cross).sum() / (6 * area)), float(abs(area))


def test_envelope_shrinks_and_moves_backward_with_speed():
    """Thesis figs 4-14..4-17 at h = 0.45 m: the envelopes shrink, their area-weighted centroid
    moves toward -F_bx and the propulsive area (F_bx > 0) falls as v goes 2, 5, 10, 15 m/s."""
    from strideplan.envelope import _clip

    leg = sp.Leg.front()
    x = np.linspace(*leg.reachable_x(0.45), 41)[1:-1]
    areas, centres, propulsive = [], [], []
    for v in (2.0, 5.0, 10.0, 15.0):
        polys = [leg.envelope(xi, 0.45, v).polygon() for xi in x]
        polys = [p for p in polys if len(p) > 2]
        cs = [_centroid_x(p) for p in polys]
        total = sum(a for _, a in cs)
        areas.append(total)
        centres.append(sum(c * a for c, a in cs) / total)
        fwd = [_clip(p, np.array([1.0, 0.0]), np.zeros(2)) for p in polys]
        propulsive.append(sum(_centroid_x(p)[1] for p in fwd if len(p) > 2))
    for series in (areas, centres, propulsive):
        assert all(a > b for a, b in itertools.pairwise(series)), series


def test_higher_shoulder_narrows_reachable_range():
    """Thesis 4.2.2: leg length limits the sweep, so a higher stride narrows the x range.

    Below about 0.37 m the seed's humerus limit (-170 deg) clips the forward side first, so the
    trend is checked where leg length binds, and over the whole 0.35-0.50 m band with the
    shoulder limit opened.
    """
    leg = sp.Leg.front()
    widths = [np.diff(leg.reachable_x(h))[0] for h in (0.375, 0.40, 0.45, 0.50)]
    assert all(a > b for a, b in itertools.pairwise(widths))
    (lo, hi), knee = leg.joint_limits
    open_leg = leg.replace(joint_limits=((lo - 0.5, hi), knee))
    widths = [np.diff(open_leg.reachable_x(h))[0] for h in (0.35, 0.40, 0.45, 0.50)]
    assert all(a > b for a, b in itertools.pairwise(widths))


def test_unreachable_state_is_flagged_not_nan():
    leg = sp.Leg.front()
    pts = sdfe_points(leg, [0.0, 0.9, 0.0], [0.45, 0.45, 0.9])
    assert pts["valid"].tolist() == [True, False, False]
    assert np.all(np.isfinite(pts["F_za"]))
    with pytest.raises(sp.errors.UnreachableStateError, match="must lie in"):
        leg.envelope(0.9, 0.45)


def test_inverse_kinematics_on_documented_branch():
    leg = sp.Leg.front()
    st = stance_state(leg, np.linspace(-0.25, 0.25, 9), 0.45)
    assert st.valid.all()
    knee = st.u[:, 1]
    assert np.all((knee > np.radians(10)) & (knee < np.radians(117)))
    # Elbow behind the shoulder-foot line: x of the elbow below the line's x at its height.
    l1 = leg.links[0].length
    elbow = np.stack([np.cos(st.u[:, 0]), np.sin(st.u[:, 0])], axis=1) * l1
    foot = -np.stack([np.linspace(-0.25, 0.25, 9), np.full(9, 0.45)], axis=1)
    line_x = foot[:, 0] * elbow[:, 1] / foot[:, 1]
    assert np.all(elbow[:, 0] < line_x)


@pytest.mark.parametrize("make", [sp.Leg.front, sp.Leg.rear])
def test_closed_form_ik_agrees_with_general_newton(make):
    """Two-link-equivalent legs use the law of cosines; any chain can use grid + Newton."""
    leg = make()
    rng = np.random.default_rng(5)
    x, h = rng.uniform(-0.6, 0.6, 4000), rng.uniform(0.2, 0.6, 4000)
    u_fast, ok_fast = solve_ik(leg, x, h)
    u_gen, ok_gen = solve_ik(leg, x, h, general=True)
    assert ok_fast.sum() > 1000
    assert np.array_equal(ok_fast, ok_gen)
    assert np.max(np.abs(u_fast[ok_fast] - u_gen[ok_fast])) < 1e-10


def test_four_points_of_the_coupled_rear_leg_match_pinocchio():
    """The rear leg's four-bar (three members, two actuated coordinates, Q = B U): Pinocchio's
    RNEA on the uncoupled chain at Q = B U, Qd = B Ud, Qdd = B Udd, mapped to the actuated
    coordinates by B^T (virtual work) plus the drive inertias, against strideplan's four points."""
    leg = sp.Leg.rear()
    chain, b = stance_chain(leg)
    assert b.shape == (5, 4)
    assert not np.allclose(b, np.eye(5, 4))  # the coupling is really exercised
    model, tips = pin_model(chain)
    pts, st, ok = _random_stance_states(leg, seed=12)
    drive = np.diag([0.0, 0.0, *leg.drive_inertia])
    worst = 0.0
    for k in ok:
        q, qd, qdd = st.Q[k], st.Qd[k], st.Qdd[k]
        u_dd = np.linalg.lstsq(b, qdd, rcond=None)[0]
        assert np.allclose(b @ u_dd, qdd, atol=1e-12)

        def generalised(foot: np.ndarray, q=q, qd=qd, qdd=qdd, u_dd=u_dd) -> np.ndarray:
            tau = pin_inverse_dynamics(model, tips[-1], q, qd, qdd, foot)
            return b.T @ tau + drive @ u_dd  # [-F_b ; tau_u]

        env = sp.Envelope(pts["F_zf"][k], pts["F_za"][k], pts["T"][k], pts["Tinv"][k], 1, 1, 1)
        for mine, ref in zip(
            (env.F_zf, env.F_za, env.F_10, env.F_01), _four_points(generalised), strict=True
        ):
            worst = max(worst, _rel(mine, ref))
    assert worst <= 1e-9
