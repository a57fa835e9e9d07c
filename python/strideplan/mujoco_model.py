"""Validation of a planned stride in MuJoCo, an engine independent of strideplan's dynamics.

Model (:func:`leg_mjcf`). MuJoCo works in 3-D; the leg moves in MuJoCo's ``x-y`` plane, which *is*
strideplan's sagittal plane with no remapping: ``x`` forward, ``y`` up, gravity ``(0, -g, 0)``
with ``g`` = :data:`strideplan.chain.GRAVITY`, every hinge about ``+z = x cross y``, so a MuJoCo
hinge angle is strideplan's joint coordinate and a positive motor torque turns the distal link
counter-clockwise (docs/design.md, "Conventions").

* ``carrier``: the shoulder, a body on a single ``slide`` joint along ``x`` at the fixed height
  ``y = h`` (the stride line; ``vy = 0``, so no vertical carrier is needed: the world holds the
  height through the joint itself, exactly). Its mass is :data:`CARRIER_MASS` (1e9 kg), so the
  leg's forces (~1e3 N) change its speed by ~1e-7 m/s^2 and it moves at the constant speed ``v``
  of the stride primitive; in addition its ``qpos``/``qvel`` are reset to ``x_k + v t`` and ``v``
  before every step, removing even that drift. The carrier's motion is thus prescribed, and the
  force the leg applies to it is measured, not imposed.
* one body per link hanging from the carrier, ``hinge`` about ``z`` at its proximal joint, link
  along the body's local ``+x``; mass, inertia ``izz`` about the COM and the COM at ``com`` along
  the link from the Leg; joint ``armature`` = the Leg's drive inertia on the actuated joints.
  Couplings ``q_i = c u_m`` (the rear leg's four-bar) become ``joint`` equality constraints.
* the foot (the last link's distal end, a site) is pinned to the world origin by a site-to-site
  ``connect`` equality constraint, made as stiff as MuJoCo allows (``solimp`` 0.9999, time
  constant four time steps). Contacts are disabled; the model has no geoms that collide.
* two ``motor`` actuators, gear 1, unlimited, on the actuated joints (shoulder, knee); or, with a
  :class:`strideplan.supply.Supply`, two ``general`` actuators whose control is the terminal
  voltage ``V`` and whose force is MuJoCo's own back-EMF motor law ``tau = (N k_t / R) V - (N^2
  k_t k_e / R + b) qd`` (``gainprm`` and the velocity term of an affine ``biasprm``; docs/supply.md),
  the control clamped by MuJoCo to ``|V| <= V_bus`` (``ctrlrange``).

With the shoulder prescribed and the foot pinned the stance chain has no free degree of freedom, so
whatever torques are applied, the leg follows the stride's kinematics and the torques only decide
the forces: exactly the setting of the SDFE.

Measurement (:func:`validate_in_mujoco`). The planned torques are applied, linear in time between
the samples (``ctrl`` updated every step), from the exact state of the touchdown (inverse
kinematics of strideplan; velocities from the foot constraint). At each sample instant
``t_j = j dt`` (an integer number of steps) ``mj_forward`` + ``mj_rnePostConstraint`` give

* body force ``F_b`` = the force the leg applies to the carrier = minus the interaction force the
  carrier applies to the first link's subtree, ``-cfrc_int[link 0][3:5]`` (world orientation);
* foot force ``F_g`` = the ground's force on the foot = the connect constraint's force
  ``efc_force`` of its x and y rows (MuJoCo applies ``J^T f`` with ``J`` the foot point's Jacobian,
  so ``f`` acts on the foot).

These are compared with the demanded body forces and the friction cone ``|F_gx| <= mu F_gy``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._extras import require_extra
from .chain import GRAVITY
from .errors import ShapeError, UnreachableStateError
from .stance import stance_state
from .summary import summary_repr

if TYPE_CHECKING:
    from .leg import Leg
    from .supply import Supply
    from .verify import PlanLike

__all__ = [
    "CARRIER_MASS",
    "MujocoLeg",
    "MujocoValidation",
    "build_model",
    "coupling_rows",
    "leg_mjcf",
    "link_bodies",
    "validate_in_mujoco",
]

FloatArray = NDArray[np.float64]

#: Mass of the shoulder carrier [kg]: large enough that the leg cannot change its speed.
CARRIER_MASS = 1e9


def coupling_rows(leg: Leg) -> list[tuple[int, float]]:
    """For each chain joint ``i``: the actuated coordinate ``m`` and factor ``c`` of ``q_i = c u_m``.

    Raises:
        NotImplementedError: a coupling MuJoCo joint equalities cannot express (actuators not on
            the first two joints, or a row with more than one term).
    """
    c = leg.C
    if not np.allclose(c[:2], np.eye(2), rtol=0, atol=0):
        raise NotImplementedError(
            "the MuJoCo model needs q_1 = u_1 and q_2 = u_2 (actuators on the first two joints); "
            f"this leg's coupling is {c.tolist()}"
        )
    rows: list[tuple[int, float]] = [(0, 1.0), (1, 1.0)]
    for i in range(2, leg.n_links):
        nz = np.flatnonzero(c[i])
        if nz.size != 1:
            raise NotImplementedError(
                f"the MuJoCo model supports couplings q_i = c u_m only; row {i} is {c[i].tolist()}"
            )
        rows.append((int(nz[0]), float(c[i, nz[0]])))
    return rows


def link_bodies(
    leg: Leg,
    indent: str,
    *,
    prefix: str = "",
    origin: str = "0 0 0",
    limited: bool = False,
    foot: Sequence[str] = (),
) -> list[str]:
    """MJCF lines of ``leg``'s links as nested bodies, to be placed in the body that carries the
    shoulder, the first joint at ``origin`` (that body's coordinates, MJCF ``pos`` text).

    One body per link (name ``prefix + link name``), a ``hinge`` about ``z`` at its proximal
    joint (``prefix + "q" + index``), the link along the body's local ``+x``: mass, inertia
    ``izz`` about the COM (also on ``x`` and ``y``, which a planar motion never uses) and COM at
    ``com`` from the Leg, masses and inertias at least 1e-9; ``armature`` = the Leg's drive
    inertia on the actuated joints (the first two), with ``limited`` their joint limits as
    MuJoCo ranges; a visual capsule per link. The last body holds the site ``prefix + "foot"``
    at the foot point and the lines ``foot`` (each indented here).
    """
    lines = []
    for i, lk in enumerate(leg.links):
        pos = origin if i == 0 else f"{leg.links[i - 1].length!r} 0 0"
        extra = ""
        if i < 2:
            extra = f' armature="{leg.drive_inertia[i]!r}"'
            if limited:
                lo, hi = leg.joint_limits[i]
                extra += f' limited="true" range="{lo!r} {hi!r}"'
        inertia = max(lk.inertia, 1e-9)
        lines += [
            f'{indent}<body name="{prefix}{lk.name}" pos="{pos}">',
            f'{indent}  <joint name="{prefix}q{i}" type="hinge" axis="0 0 1"{extra}/>',
            (
                f'{indent}  <inertial pos="{lk.com!r} 0 0" mass="{max(lk.mass, 1e-9)!r}" '
                f'diaginertia="{inertia!r} {inertia!r} {inertia!r}"/>'
            ),
            f'{indent}  <geom type="capsule" fromto="0 0 0 {lk.length!r} 0 0" size="0.01"/>',
        ]
        indent += "  "
    lines.append(
        f'{indent}<site name="{prefix}foot" pos="{leg.links[-1].length!r} 0 0" size="0.01"/>'
    )
    lines += [f"{indent}{line}" for line in foot]
    for _ in leg.links:
        indent = indent[:-2]
        lines.append(f"{indent}</body>")
    return lines


def _actuator_lines(supply: Supply | None) -> list[str]:
    if supply is None:
        return [
            '    <motor name="shoulder" joint="q0" gear="1"/>',
            '    <motor name="knee" joint="q1" gear="1"/>',
        ]
    lines = []
    for name, joint, d in (("shoulder", "q0", supply.shoulder), ("knee", "q1", supply.knee)):
        assert d.ke is not None
        gain = d.gear_ratio * d.kt / d.resistance
        damping = d.gear_ratio * d.gear_ratio * d.kt * d.ke / d.resistance + d.friction
        v = supply.bus_voltage
        lines.append(
            f'    <general name="{name}" joint="{joint}" gear="1" dyntype="none" '
            f'gaintype="fixed" gainprm="{gain!r}" biastype="affine" '
            f'biasprm="0 0 {-damping!r}" ctrllimited="true" ctrlrange="{-v!r} {v!r}"/>'
        )
    return lines


def leg_mjcf(
    leg: Leg, height: float, *, timestep: float = 1e-5, supply: Supply | None = None
) -> str:
    """The MJCF text of ``leg`` in stance at shoulder height ``height`` (module docstring);
    with ``supply`` the actuators are voltage-controlled back-EMF motors.

    Raises:
        NotImplementedError: a prismatic link or a coupling MuJoCo joint equalities cannot express.
    """
    for lk in leg.links:
        if lk.joint != "revolute":
            raise NotImplementedError(f"link {lk.name!r}: only revolute links are modelled")
    rows = coupling_rows(leg)
    tc = 4.0 * timestep
    lines = [
        f'<mujoco model="strideplan_{leg.name}">',
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        (
            f'  <option timestep="{timestep!r}" gravity="0 {-GRAVITY!r} 0" integrator="Euler" '
            'solver="Newton" iterations="200" tolerance="1e-14" ls_tolerance="1e-12">'
        ),
        '    <flag contact="disable"/>',
        "  </option>",
        "  <default>",
        '    <geom contype="0" conaffinity="0" group="1"/>',
        f'    <equality solref="{tc!r} 1" solimp="0.9999 0.9999 0.001 0.5 2"/>',
        "  </default>",
        "  <worldbody>",
        '    <site name="ground" pos="0 0 0" size="0.01"/>',
        f'    <body name="carrier" pos="0 {float(height)!r} 0">',
        '      <joint name="carrier_x" type="slide" axis="1 0 0"/>',
        f'      <inertial pos="0 0 0" mass="{CARRIER_MASS!r}" diaginertia="1 1 1"/>',
    ]
    lines += link_bodies(leg, "      ")
    lines += [
        "    </body>",
        "  </worldbody>",
        "  <equality>",
        '    <connect name="foot_pin" site1="foot" site2="ground"/>',
    ]
    for i, (m, c) in enumerate(rows):
        if i >= 2:
            lines.append(f'    <joint joint1="q{i}" joint2="q{m}" polycoef="0 {c!r} 0 0 0"/>')
    lines += [
        "  </equality>",
        "  <actuator>",
        *_actuator_lines(supply),
        "  </actuator>",
        "</mujoco>",
    ]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True, eq=False, repr=False)
class MujocoLeg:
    """A compiled MuJoCo model of a leg in stance and the indices validation needs."""

    leg: Leg
    height: float
    xml: str
    model: Any  # mujoco.MjModel
    carrier_dof: int
    joint_qpos: tuple[int, ...]
    joint_dof: tuple[int, ...]
    first_link_body: int
    foot_eq: int

    def __repr__(self) -> str:
        return summary_repr(self)


def build_model(
    leg: Leg, height: float, *, timestep: float = 1e-5, supply: Supply | None = None
) -> MujocoLeg:
    """Compile :func:`leg_mjcf` into a MuJoCo model."""
    require_extra("validate", "mujoco", needed_by="build_model")
    import mujoco

    xml = leg_mjcf(leg, height, timestep=timestep, supply=supply)
    model = mujoco.MjModel.from_xml_string(xml)
    jnt = [model.joint(f"q{i}") for i in range(leg.n_links)]
    return MujocoLeg(
        leg=leg,
        height=float(height),
        xml=xml,
        model=model,
        carrier_dof=int(model.joint("carrier_x").dofadr[0]),
        joint_qpos=tuple(int(j.qposadr[0]) for j in jnt),
        joint_dof=tuple(int(j.dofadr[0]) for j in jnt),
        first_link_body=int(model.body(leg.links[0].name).id),
        foot_eq=int(model.equality("foot_pin").id),
    )


@dataclass(frozen=True, eq=False, repr=False)
class MujocoValidation:
    """Sample-wise measurements of a stride simulated in MuJoCo.

    Attributes:
        t: (s,) sample times since touchdown [s]; ``x``: (s,) planned shoulder positions [m].
        torques: (s, 2) actuator torques applied at the sample instants [N m].
        demanded: (s, 2) demanded body forces [N].
        body_force: (s, 2) measured body force (the leg on the shoulder) [N].
        foot_force: (s, 2) measured ground force on the foot [N].
        friction_ratio: (s,) ``|F_gx| / F_gy`` (inf where ``F_gy <= 0``).
        mu: the leg's friction coefficient.
        error: (s, 2) ``body_force - demanded`` [N].
        peak: largest ``|demanded|`` over the stride [N].
        foot_drift: largest distance of the foot from the origin at the samples [m].
        joint_error: largest difference of the actuated joints from the exact stride [rad].
        timestep: simulation step [s]; ``steps``: number of steps simulated.
        voltages: (s, 2) terminal voltages commanded at the samples [V] (those the torques need
            at MuJoCo's joint rates, before MuJoCo's clamp to ``|V| <= V_bus``), or None without
            a supply; ``max_voltage``: largest ``|V|`` commanded over every step [V] (0 without).
    """

    t: FloatArray
    x: FloatArray
    torques: FloatArray
    demanded: FloatArray
    body_force: FloatArray
    foot_force: FloatArray
    friction_ratio: FloatArray
    mu: float
    error: FloatArray
    peak: float
    foot_drift: float
    joint_error: float
    timestep: float
    steps: int
    voltages: FloatArray | None = None
    max_voltage: float = 0.0

    def __repr__(self) -> str:
        return summary_repr(
            self, max_error_pct=self.max_error_pct, max_friction_ratio=self.max_friction_ratio
        )

    @property
    def error_norm(self) -> FloatArray:
        """(s,) ``|body_force - demanded|`` [N]."""
        return np.asarray(np.linalg.norm(self.error, axis=1))

    @property
    def error_pct(self) -> FloatArray:
        """(s,) error as a percentage of the demanded profile's peak."""
        return np.asarray(100.0 * self.error_norm / self.peak)

    @property
    def max_error_pct(self) -> float:
        """Largest error over the samples, % of the peak demanded force."""
        return float(self.error_pct.max())

    @property
    def in_cone(self) -> NDArray[np.bool_]:
        """(s,) the foot force pushes on the ground inside the friction cone."""
        return np.asarray((self.foot_force[:, 1] > 0) & (self.friction_ratio <= self.mu))

    @property
    def max_friction_ratio(self) -> float:
        """Largest ``|F_gx| / F_gy`` over the samples."""
        return float(self.friction_ratio.max())

    def table(self) -> str:
        """The per-sample comparison as text."""
        head = (
            f"{'j':>3} {'t [s]':>8} {'x [m]':>8} {'tau_s':>8} {'tau_k':>8} "
            f"{'Fd_x':>9} {'Fd_y':>9} {'Fm_x':>9} {'Fm_y':>9} {'err %':>7} "
            f"{'Fg_x':>9} {'Fg_y':>9} {'|Fx|/Fy':>8}"
        )
        out = [head]
        for j in range(self.t.size):
            out.append(
                f"{j:>3} {self.t[j]:>8.4f} {self.x[j]:>+8.4f} {self.torques[j, 0]:>+8.2f} "
                f"{self.torques[j, 1]:>+8.2f} {self.demanded[j, 0]:>+9.2f} "
                f"{self.demanded[j, 1]:>+9.2f} {self.body_force[j, 0]:>+9.2f} "
                f"{self.body_force[j, 1]:>+9.2f} {self.error_pct[j]:>7.4f} "
                f"{self.foot_force[j, 0]:>+9.2f} {self.foot_force[j, 1]:>+9.2f} "
                f"{self.friction_ratio[j]:>8.3f}"
            )
        out.append(
            f"max error {self.max_error_pct:.4f} % of peak {self.peak:.1f} N; max |Fx|/Fy "
            f"{self.max_friction_ratio:.3f} (mu = {self.mu}); foot drift {self.foot_drift:.2e} m"
        )
        return "\n".join(out)


def validate_in_mujoco(
    leg: Leg,
    plan: PlanLike,
    forces: ArrayLike,
    height: float,
    velocity: float,
    *,
    timestep: float = 1e-5,
    torques: ArrayLike | None = None,
    supply: Supply | None = None,
) -> MujocoValidation:
    """Simulate the planned stride in MuJoCo and measure body and foot forces (module docstring).

    Args:
        leg: the leg.
        plan: a feasible :class:`strideplan.planner.Plan` or a
            :class:`strideplan.verify.StrideTorques` (``touchdown_x``, ``dt``, ``torques``).
        forces: (s, 2) the demanded body forces [N].
        height, velocity: shoulder height [m] and forward speed [m/s] of the stride.
        timestep: largest simulation step [s]; the step used divides ``dt`` exactly.
        torques: (s, 2) actuator torques to apply instead of the plan's [N m].
        supply: drive the joints by voltage through MuJoCo's back-EMF actuators: every step the
            voltage ``V = R i + k_e N qd`` that makes the (interpolated) torque at MuJoCo's
            current joint rate, clamped by MuJoCo to ``|V| <= V_bus``.

    Raises:
        ValueError: the plan has no touchdown or no torques.
        ShapeError: shapes disagree.
        UnreachableStateError: the touchdown state is not a valid leg state.
        MissingExtraError: mujoco is not installed (the ``validate`` extra).
    """
    require_extra("validate", "mujoco", needed_by="validate_in_mujoco")
    import mujoco

    f = np.asarray(forces, dtype=float)
    tau = np.asarray(plan.torques if torques is None else torques, dtype=float)
    if plan.touchdown_x is None or tau is None or tau.ndim != 2:
        raise ValueError(
            "the plan has no touchdown or torques (it is infeasible); to simulate a forced "
            "touchdown pass strideplan.verify.stride_torques(leg, forces, height, velocity, "
            "touchdown_x, dx)"
        )
    if f.ndim != 2 or f.shape[1] != 2 or tau.shape != f.shape:
        raise ShapeError(f"forces {f.shape} and torques {tau.shape} must both be (s, 2)")
    v = float(velocity)
    h = float(height)
    dt = float(plan.dt)
    s = f.shape[0]
    n_sub = max(1, int(np.ceil(dt / float(timestep) - 1e-9)))
    step = dt / n_sub
    ml = build_model(leg, h, timestep=step, supply=supply)
    model = ml.model
    data = mujoco.MjData(model)
    x0 = float(plan.touchdown_x)
    t = np.asarray(dt * np.arange(s), dtype=np.float64)
    xs = np.asarray(x0 + v * t, dtype=np.float64)
    exact = stance_state(leg, xs, h, v)
    if not exact.valid[0]:
        raise UnreachableStateError(f"the touchdown x = {x0} m is not a valid state at h = {h} m")
    q0, qd0 = exact.Q[0, 2:], exact.Qd[0, 2:]
    data.qpos[0] = x0
    data.qvel[ml.carrier_dof] = v
    for i in range(leg.n_links):
        data.qpos[ml.joint_qpos[i]] = q0[i]
        data.qvel[ml.joint_dof[i]] = qd0[i]
    body = np.zeros((s, 2))
    foot = np.zeros((s, 2))
    drift = 0.0
    jerr = 0.0
    foot_site = model.site("foot").id
    u_adr = [ml.joint_qpos[0], ml.joint_qpos[1]]
    u_dof = [ml.joint_dof[0], ml.joint_dof[1]]
    volts = np.zeros((s, 2))
    vmax = 0.0

    def command(torque: FloatArray) -> FloatArray:
        # The control that makes `torque`: itself, or the voltage at MuJoCo's joint rates.
        nonlocal vmax
        if supply is None:
            return torque
        u = supply.voltages(torque, data.qvel[u_dof])
        vmax = max(vmax, float(np.abs(u).max()))
        return u

    def measure(j: int) -> None:
        nonlocal drift, jerr
        data.ctrl[:] = command(tau[j])
        volts[j] = data.ctrl
        mujoco.mj_forward(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        body[j] = -data.cfrc_int[ml.first_link_body, 3:5]
        rows = np.flatnonzero(
            (data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (data.efc_id == ml.foot_eq)
        )
        foot[j] = data.efc_force[rows[:2]]
        drift = max(drift, float(np.linalg.norm(data.site_xpos[foot_site][:2])))
        jerr = max(jerr, float(np.abs(data.qpos[u_adr] - exact.u[j]).max()))

    steps = 0
    for j in range(s):
        measure(j)
        if j == s - 1:
            break
        for i in range(n_sub):
            a = i / n_sub
            data.ctrl[:] = command((1.0 - a) * tau[j] + a * tau[j + 1])
            tk = t[j] + i * step
            data.qpos[0] = x0 + v * tk
            data.qvel[ml.carrier_dof] = v
            mujoco.mj_step(model, data)
            steps += 1
        data.qpos[0] = xs[j + 1]
        data.qvel[ml.carrier_dof] = v
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(foot[:, 1] > 0, np.abs(foot[:, 0]) / foot[:, 1], np.inf)
    return MujocoValidation(
        t=t,
        x=xs,
        torques=tau.copy(),
        demanded=f.copy(),
        body_force=body,
        foot_force=foot,
        friction_ratio=ratio,
        mu=leg.friction,
        error=body - f,
        peak=float(np.linalg.norm(f, axis=1).max()),
        foot_drift=drift,
        joint_error=jerr,
        timestep=step,
        steps=steps,
        voltages=volts if supply is not None else None,
        max_voltage=vmax,
    )
