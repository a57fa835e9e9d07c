"""The half robot in MuJoCo (strideplan.sim.robot): its dynamics are the Legs' own (mass matrix and
bias terms against strideplan's chain dynamics), its masses and pitch inertia the thesis's weight
budget (Table 3.1) by an independent sum, its feet the Legs' forward kinematics; a standing robot's
contact forces carry its weight, a ground step lowers the contact, free flight is free fall, and
bad input raises SimInputError."""

from __future__ import annotations

import math

import mujoco  # a test dependency: a missing engine must fail the suite, never skip it
import numpy as np
import pytest

from strideplan.chain import GRAVITY, Chain, chain_dynamics_terms
from strideplan.errors import SimInputError, UnreachableStateError
from strideplan.leg import Leg
from strideplan.sim.robot import ACTUATORS, LEGS, Robot, RobotSpec, robot_mjcf
from strideplan.stance import foot_rel

SPEC = RobotSpec.thesis()
# Thesis Table 3.1 for the 35 kg robot, halved: one front leg, one rear leg, half of the rest.
FRONT_BUDGET, REAR_BUDGET = 3.50, 3.75
SHARED = (1.25 + 5.25 + 3.50 + 10.50) / 2
SPACING = 0.60


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot(SPEC)


def _rot(th: float) -> np.ndarray:
    return np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])


def _set_state(robot: Robot, leg: str, u, ud, *, pitch: float = 0.0) -> None:
    """Trunk at rest at (0.3, 0.5, pitch), the other leg at its stand pose, ``leg`` at u, ud."""
    m, d = robot.model, robot.data
    d.qpos[:] = m.key_qpos[0]
    d.qvel[:] = 0.0
    d.qpos[:3] = (0.3, 0.5, pitch)
    c = robot.spec.leg(leg).C
    adr = [m.joint(f"{leg}_q{i}").qposadr[0] for i in range(c.shape[0])]
    dof = [m.joint(f"{leg}_q{i}").dofadr[0] for i in range(c.shape[0])]
    d.qpos[adr] = c @ u
    d.qvel[dof] = c @ ud
    mujoco.mj_forward(m, d)
    robot._invalidate()


def _leg_dofs(robot: Robot, leg: str) -> list[int]:
    n = robot.spec.leg(leg).n_links
    return [int(robot.model.joint(f"{leg}_q{i}").dofadr[0]) for i in range(n)]


def _random_states(leg: Leg, rng: np.random.Generator, n: int):
    lims = np.asarray(leg.joint_limits)
    for _ in range(n):
        yield rng.uniform(lims[:, 0], lims[:, 1]), rng.normal(0.0, 8.0, 2)


def test_mjcf_is_deterministic_and_loads():
    xml = robot_mjcf(SPEC)
    assert xml == robot_mjcf(RobotSpec.thesis())
    assert robot_mjcf(SPEC, ground_step=(0.5, 0.05)) == robot_mjcf(SPEC, ground_step=(0.5, 0.05))
    assert robot_mjcf(SPEC, ground_step=(0.5, 0.05)) != xml
    assert robot_mjcf(RobotSpec.thesis(1.2)) != xml
    m = mujoco.MjModel.from_xml_string(xml)
    assert (m.nq, m.nv, m.nu, m.neq) == (8, 8, 4, 1)
    assert m.opt.timestep == SPEC.timestep
    assert tuple(m.opt.gravity) == (0.0, -GRAVITY, 0.0)
    assert [m.actuator(i).name for i in range(m.nu)] == list(ACTUATORS)
    for leg_name in LEGS:
        leg = SPEC.leg(leg_name)
        for i in range(2):
            j = m.joint(f"{leg_name}_q{i}")
            assert bool(j.limited[0])
            assert tuple(j.range) == pytest.approx(leg.joint_limits[i], rel=0, abs=0)
            assert j.armature[0] == leg.drive_inertia[i]
            assert tuple(j.axis) == (0.0, 0.0, 1.0)
    # MuJoCo applies every torque it is given: no control or force clamp.
    assert not m.actuator_ctrllimited.any()
    assert not m.actuator_forcelimited.any()
    assert np.all(m.dof_damping == 0.0)


def test_total_mass_is_the_half_robot_budget():
    expected = FRONT_BUDGET + REAR_BUDGET + SHARED
    assert expected == pytest.approx(17.5, abs=1e-12)
    assert SPEC.total_mass == pytest.approx(expected, abs=1e-12)
    m = Robot(SPEC).model
    assert mujoco.mj_getTotalmass(m) == pytest.approx(expected, abs=1e-12)
    links = {
        lk: m.body(f"{name}_{lk.name}").mass[0] for name in LEGS for lk in SPEC.leg(name).links
    }
    assert links == {lk: pytest.approx(lk.mass, abs=0) for lk in links}


def test_trunk_mass_distribution_and_pitch_inertia():
    """The trunk's mass, COM and pitch inertia from Table 3.1 by a direct sum over its pieces
    (motor point masses at the shoulders, a rod of 2001 equal points between them), against the
    model's trunk and the shoulders' places in it."""
    m_f = FRONT_BUDGET - Leg.front().mass
    m_r = REAR_BUDGET - Leg.rear().mass
    pts = np.linspace(-SPACING / 2, SPACING / 2, 2001)
    w = np.full(pts.size, SHARED / (pts.size - 1))
    w[[0, -1]] /= 2  # trapezoidal weights: the uniform rod's moments exactly to O(1/n^2)
    xs = np.concatenate([pts, [SPACING / 2, -SPACING / 2]])
    ms = np.concatenate([w, [m_f, m_r]])
    mass = ms.sum()
    com = (ms * xs).sum() / mass
    inertia = (ms * (xs - com) ** 2).sum()
    r = Robot(SPEC)
    trunk = r.model.body("trunk")
    assert trunk.mass[0] == pytest.approx(mass, rel=1e-12)
    assert SPEC.body_mass == pytest.approx(16.62, rel=1e-12)
    assert trunk.inertia[2] == pytest.approx(inertia, rel=1e-6)
    assert SPEC.pitch_inertia == pytest.approx(inertia, rel=1e-6)
    assert tuple(trunk.ipos) == (0.0, 0.0, 0.0)  # the body frame is the trunk COM
    r.reset(x=0.0, height=0.42)
    for name, x_world in (("front", SPACING / 2), ("rear", -SPACING / 2)):
        # Shoulders SPACING apart, the trunk COM (qpos x = 0) at `com` from their midpoint.
        assert r.shoulder(name)[0] == pytest.approx(x_world - com, abs=1e-12)
        assert r.shoulder(name)[1] == pytest.approx(0.42, abs=1e-12)
    # Scaling the body keeps its distribution.
    heavy = RobotSpec.thesis(body_mass=2 * SPEC.body_mass)
    assert heavy.pitch_inertia == pytest.approx(2 * SPEC.pitch_inertia, rel=1e-12)
    assert heavy.com_offset == SPEC.com_offset
    assert RobotSpec.thesis(1.5).body_mass == pytest.approx(1.5 * SPEC.body_mass, rel=1e-12)


def test_whole_robot_pitch_inertia_at_a_pose(robot):
    """MuJoCo's pitch entry of the mass matrix: the trunk's inertia plus every link's inertia and
    m r^2 about the trunk COM, the link COMs from a planar forward kinematics written here."""
    rng = np.random.default_rng(7)
    for _ in range(5):
        pitch = rng.uniform(-0.4, 0.4)
        d = robot.data
        d.qpos[:3] = (0.1, 0.6, pitch)
        total = SPEC.pitch_inertia
        for name in LEGS:
            leg = SPEC.leg(name)
            u = rng.uniform(*np.asarray(leg.joint_limits).T)
            q = leg.C @ u
            adr = [robot.model.joint(f"{name}_q{i}").qposadr[0] for i in range(leg.n_links)]
            d.qpos[adr] = q
            p = np.array([SPEC.shoulder_x(name), 0.0])  # in the trunk frame
            angle = 0.0
            for lk, qi in zip(leg.links, q, strict=True):
                angle += qi
                e = np.array([math.cos(angle), math.sin(angle)])
                c = p + lk.com * e
                total += lk.inertia + lk.mass * (c @ c)
                p = p + lk.length * e
        mujoco.mj_forward(robot.model, d)
        full = np.zeros((robot.model.nv, robot.model.nv))
        mujoco.mj_fullM(robot.model, d, full)
        assert full[2, 2] == pytest.approx(total, rel=1e-12)


@pytest.mark.parametrize("leg_name", LEGS)
def test_leg_dynamics_are_the_chain_dynamics(robot, leg_name):
    """With the trunk at rest and level, MuJoCo's leg block of M and its bias forces, projected
    on the actuated coordinates through C, are strideplan's chain dynamics (C^T M C + drive
    inertias, C^T (c - tau_g)) at 25 random joint states and rates."""
    leg = SPEC.leg(leg_name)
    chain = Chain.make(
        [lk.joint for lk in leg.links],
        [lk.length for lk in leg.links],
        [lk.com for lk in leg.links],
        [lk.mass for lk in leg.links],
        [lk.inertia for lk in leg.links],
    )
    c = leg.C
    dofs = _leg_dofs(robot, leg_name)
    nv = robot.model.nv
    rng = np.random.default_rng(11 if leg_name == "front" else 12)
    for u, ud in _random_states(leg, rng, 25):
        _set_state(robot, leg_name, u, ud)
        full = np.zeros((nv, nv))
        mujoco.mj_fullM(robot.model, robot.data, full)
        m_mj = c.T @ full[np.ix_(dofs, dofs)] @ c
        b_mj = c.T @ robot.data.qfrc_bias[dofs]
        m_q, tau_g, bias = chain_dynamics_terms(chain, (c @ u)[None], (c @ ud)[None, None])
        m_sp = c.T @ m_q[0] @ c + np.diag(leg.drive_inertia)
        b_sp = c.T @ (bias[0, 0] - tau_g[0])
        np.testing.assert_allclose(m_mj, m_sp, rtol=1e-9, atol=1e-9 * np.abs(m_sp).max())
        np.testing.assert_allclose(b_mj, b_sp, rtol=1e-9, atol=1e-9 * np.abs(b_sp).max())


@pytest.mark.parametrize("leg_name", LEGS)
def test_foot_is_the_legs_forward_kinematics(robot, leg_name):
    """foot() - shoulder() and foot_jacobian() are strideplan's foot_rel turned by the pitch;
    foot_velocity() and shoulder_velocity() are finite differences of the positions along qvel."""
    leg = SPEC.leg(leg_name)
    rng = np.random.default_rng(3)
    for u, ud in _random_states(leg, rng, 20):
        pitch = rng.uniform(-0.5, 0.5)
        _set_state(robot, leg_name, u, ud, pitch=pitch)
        robot.data.qvel[:3] = rng.normal(0.0, 1.0, 3)
        mujoco.mj_forward(robot.model, robot.data)
        robot._invalidate()
        foot, _, jac = foot_rel(leg, u[None])
        rot = _rot(pitch)
        np.testing.assert_allclose(
            robot.foot(leg_name) - robot.shoulder(leg_name), rot @ foot[0], rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(robot.foot_jacobian(leg_name), rot @ jac[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.joints(leg_name), u, rtol=0, atol=0)
        np.testing.assert_allclose(robot.joint_rates(leg_name), ud, rtol=0, atol=0)
        v_foot, v_sh = robot.foot_velocity(leg_name), robot.shoulder_velocity(leg_name)
        p_foot, p_sh = robot.foot(leg_name), robot.shoulder(leg_name)
        eps = 1e-7
        qpos = robot.data.qpos.copy()
        mujoco.mj_integratePos(robot.model, robot.data.qpos, robot.data.qvel, eps)
        mujoco.mj_forward(robot.model, robot.data)
        robot._invalidate()
        np.testing.assert_allclose((robot.foot(leg_name) - p_foot) / eps, v_foot, atol=1e-5)
        np.testing.assert_allclose((robot.shoulder(leg_name) - p_sh) / eps, v_sh, atol=1e-5)
        robot.data.qpos[:] = qpos


def test_reset_puts_the_feet_on_the_ground_at_rest():
    r = Robot(SPEC)
    r.reset(x=1.0, height=0.45, pitch=0.05, vx=2.0, feet={"front": 0.08, "rear": -0.05})
    b = r.body()
    assert (b.x, b.y, b.pitch, b.vx, b.vy, b.wz) == (1.0, 0.45, 0.05, 2.0, 0.0, 0.0)
    assert r.time == 0.0
    for name, dx in (("front", 0.08), ("rear", -0.05)):
        foot = r.foot(name)
        assert foot[1] == pytest.approx(0.0, abs=1e-10)
        assert foot[0] - r.shoulder(name)[0] == pytest.approx(dx, abs=1e-10)
        np.testing.assert_allclose(r.foot_velocity(name), 0.0, atol=1e-10)  # stance: feet still
        lims = np.asarray(SPEC.leg(name).joint_limits)
        assert np.all((r.joints(name) >= lims[:, 0]) & (r.joints(name) <= lims[:, 1]))
    # The knee branches of Leg.knee_direction: the front elbow behind, the rear knee ahead.
    for name, sign in (("front", -1.0), ("rear", 1.0)):
        sh = r.shoulder(name)
        knee = sh + SPEC.leg(name).links[0].length * np.array(
            [
                math.cos(r.body().pitch + r.joints(name)[0]),
                math.sin(r.body().pitch + r.joints(name)[0]),
            ]
        )
        assert sign * (knee[0] - sh[0]) > 0
    with pytest.raises(UnreachableStateError, match="cannot reach"):
        r.reset(feet={"front": 0.6, "rear": 0.0})
    r.reset(height=0.8, joints={"front": (-1.6, 0.8), "rear": (-1.5, -1.0)})
    np.testing.assert_allclose(r.joints("rear"), (-1.5, -1.0), atol=0)
    assert not r.in_contact("front")
    assert not r.in_contact("rear")


def _stand(r: Robot, seconds: float) -> None:
    """Hold the reset joint angles with a stiff PD law."""
    hold = {name: r.joints(name) for name in LEGS}
    for _ in range(round(seconds / 1e-3)):
        tau = np.concatenate(
            [400.0 * (hold[n] - r.joints(n)) - 8.0 * r.joint_rates(n) for n in LEGS]
        )
        r.step(tau)


def test_standing_robot_contact_forces_carry_its_weight():
    r = Robot(SPEC)
    r.reset()
    start = {n: r.foot(n) for n in LEGS}
    _stand(r, 2.0)
    assert r.time == pytest.approx(2.0, abs=1e-12)
    b = r.body()
    assert max(abs(b.vx), abs(b.vy), abs(b.wz)) < 2e-3  # at rest
    assert all(r.in_contact(n) for n in LEGS)
    total = r.contact_force("front") + r.contact_force("rear")
    weight = SPEC.total_mass * GRAVITY
    assert total[1] == pytest.approx(weight, rel=1e-2)
    assert abs(total[0]) < 1e-2 * weight
    for n in LEGS:  # each foot pushes down, inside the friction cone, and stays put
        f = r.contact_force(n)
        assert f[1] > 0.3 * weight
        assert abs(f[0]) <= SPEC.friction * f[1]
        assert abs(r.foot(n)[1]) < 1e-3  # sub-millimetre penetration
        assert abs(r.foot(n)[0] - start[n][0]) < 1e-3  # no creep (noslip)
        np.testing.assert_allclose(r.foot_velocity(n), 0.0, atol=1e-3)


def test_ground_step_lowers_the_contact():
    drop = 0.05
    r = Robot(SPEC, ground_step=(0.0, drop))
    assert r.ground_height(0.1) == -drop
    assert r.ground_height(-0.1) == 0.0
    r.reset(x=0.0, height=0.42)  # front foot at x = +0.30 past the step, rear at -0.30 before it
    assert r.foot("front")[1] == pytest.approx(-drop, abs=1e-10)
    assert r.foot("rear")[1] == pytest.approx(0.0, abs=1e-10)
    _stand(r, 0.5)
    d, m = r.data, r.model
    heights = {}
    for i in range(d.ncon):
        geoms = set(d.contact.geom[i].tolist())
        for n in LEGS:
            if m.geom(f"{n}_foot").id in geoms:
                heights[n] = d.contact.pos[i][1]
    radius = SPEC.foot_radius
    assert heights["front"] == pytest.approx(-drop - radius, abs=1e-3)
    assert heights["rear"] == pytest.approx(-radius, abs=1e-3)
    # The same start without the step: the front foot would sit 5 cm below the ground.
    flat = Robot(SPEC)
    flat.reset(x=0.0, height=0.42)
    assert flat.foot("front")[1] == pytest.approx(0.0, abs=1e-10)


def test_free_flight_is_free_fall():
    """High above the ground with zero torques and the legs at rest, nothing but gravity acts:
    the trunk follows the semi-implicit Euler free fall exactly and keeps its speed."""
    r = Robot(SPEC)
    r.reset(x=0.0, height=3.0, vx=1.5, joints={"front": (-1.6, 1.0), "rear": (-1.4, -1.2)})
    n_steps = 0
    dt = SPEC.timestep
    for _ in range(100):
        r.step(np.zeros(4))
        n_steps += round(1e-3 / dt)
        b = r.body()
        assert not r.in_contact("front")
        assert b.vy == pytest.approx(-GRAVITY * n_steps * dt, rel=1e-12)
        drop = GRAVITY * dt * dt * n_steps * (n_steps + 1) / 2
        assert b.y == pytest.approx(3.0 - drop, abs=1e-12)
        assert b.x == pytest.approx(1.5 * n_steps * dt, abs=1e-12)
        assert b.pitch == pytest.approx(0.0, abs=1e-12)


def test_simulation_is_deterministic_and_contact_forces_are_the_present_states():
    """Equal runs give equal states bit for bit, whether or not the controller asks for the
    contact forces (computed on demand); those are mj_forward's of the present state."""
    runs = []
    for ask in (True, False, True):
        r = Robot(SPEC)
        r.reset(height=0.44, vx=0.2)
        hold = {n: r.joints(n) for n in LEGS}
        rng = np.random.default_rng(5)
        for _ in range(300):  # a stiff stance with noise on the torques
            tau = np.concatenate(
                [400.0 * (hold[n] - r.joints(n)) - 8.0 * r.joint_rates(n) for n in LEGS]
            )
            r.step(tau + rng.normal(0.0, 2.0, 4))
            if ask:
                r.contact_force("front")
        runs.append(r.data.qpos.copy())
        assert r.in_contact("front")
        lazy = r.contact_force("front"), r.contact_force("rear")
        mujoco.mj_forward(r.model, r.data)
        r._invalidate()
        np.testing.assert_allclose(lazy[0], r.contact_force("front"), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(lazy[1], r.contact_force("rear"), rtol=1e-9, atol=1e-9)
        assert lazy[0][1] > 10.0
    assert np.array_equal(runs[0], runs[1])
    assert np.array_equal(runs[0], runs[2])


@pytest.mark.parametrize(
    "kwargs",
    [
        {"body_mass_scale": math.nan},
        {"body_mass_scale": -1.0},
        {"body_mass_scale": 0.0},
        {"body_mass_scale": math.inf},
        {"body_mass": -3.0},
        {"body_mass": 1e6},
        {"body_mass": math.nan},
    ],
)
def test_thesis_refuses_bad_body_mass(kwargs):
    with pytest.raises(SimInputError, match="body_mass"):
        RobotSpec.thesis(**kwargs)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("body_mass", math.nan),
        ("body_mass", -1.0),
        ("body_mass", 5e3),
        ("pitch_inertia", math.inf),
        ("pitch_inertia", 0.0),
        ("hip_spacing", -0.6),
        ("hip_spacing", math.nan),
        ("hip_spacing", 60.0),
        ("friction", -0.1),
        ("timestep", 3e-4),  # does not divide 1 ms
        ("timestep", 2e-3),
        ("com_offset", 0.5),
        ("foot_radius", 0.0),
    ],
)
def test_spec_refuses_bad_fields(field, value):
    kw = {
        "front": Leg.front(),
        "rear": Leg.rear(),
        "body_mass": 16.62,
        "pitch_inertia": 0.88,
        "hip_spacing": 0.6,
        field: value,
    }
    with pytest.raises(SimInputError, match=field):
        RobotSpec(**kw)


def test_budget_refuses_links_heavier_than_the_leg():
    with pytest.raises(SimInputError, match="front_leg_mass"):
        RobotSpec.from_budget(
            Leg.front(),
            Leg.rear(),
            front_leg_mass=0.1,
            rear_leg_mass=3.75,
            shared_mass=10.0,
            hip_spacing=0.6,
        )


@pytest.mark.parametrize(
    "step", [(0.0, -0.05), (0.0, math.nan), (math.inf, 0.05), (0.0, 0.0), (0.0, 5.0), (1.0,), "x"]
)
def test_bad_ground_step(step):
    with pytest.raises(SimInputError, match="ground_step"):
        robot_mjcf(SPEC, ground_step=step)


def test_bad_robot_input(robot):
    with pytest.raises(SimInputError, match="spec"):
        robot_mjcf("thesis")  # type: ignore[arg-type]
    with pytest.raises(SimInputError, match="tau"):
        robot.step([0.0, math.nan, 0.0, 0.0])
    with pytest.raises(SimInputError, match="tau"):
        robot.step(np.zeros(3))
    with pytest.raises(SimInputError, match="leg"):
        robot.foot("middle")
    with pytest.raises(SimInputError, match="height"):
        robot.reset(height=math.nan)
    with pytest.raises(SimInputError, match="not both"):
        robot.reset(feet={"front": 0.0}, joints={"front": (0, 1), "rear": (0, 1)})
    with pytest.raises(SimInputError, match="joints"):
        robot.reset(joints={"front": (-1.6, 1.0)})
    with pytest.raises(SimInputError, match="leg"):
        SPEC.leg("middle")
