"""The sagittal half of the thesis's quadruped in MuJoCo: one front and one rear leg on a trunk.

Model (:func:`robot_mjcf`), generated from :class:`strideplan.Leg` objects, never written by hand.
The robot moves in MuJoCo's ``x-y`` plane exactly as :mod:`strideplan.mujoco_model`'s leg does
(docs/design.md, "Conventions"): ``x`` forward, ``y`` up, gravity ``(0, -g, 0)``, every hinge
about ``+z``, so a leg's MuJoCo joint angles are strideplan's coordinates *relative to the trunk*
and a positive torque turns the distal link counter-clockwise.

* ``trunk``: free in the plane, joints ``root_x`` (slide ``x``), ``root_y`` (slide ``y``) and
  ``pitch`` (hinge ``z``, counter-clockwise = nose up), the body frame at the trunk's centre of
  mass, so ``qpos[:3]`` are the trunk COM and its pitch. Its mass and pitch inertia are
  :attr:`RobotSpec.body_mass` and :attr:`RobotSpec.pitch_inertia` (below).
* the legs hang from the shoulders, ``hip_spacing`` apart on the trunk's ``x`` axis: the links of
  ``Leg.front()`` / ``Leg.rear()`` (:func:`strideplan.mujoco_model.link_bodies`: lengths, COMs,
  masses, inertias; each drive's reflected rotor inertia as the joint's ``armature``; the Legs'
  joint limits as ``limited`` joint ranges, so a bad command cannot fold a leg through itself).
  The rear leg's four-bar ``q3 = -q2`` is a joint equality (as in
  :func:`strideplan.mujoco_model.leg_mjcf`), made stiff: time constant two steps, ``solimp``
  0.9999. The armature acts on the joint rate relative to the trunk (the rotor's gyroscopic
  coupling to the trunk's pitch rate is neglected, as in strideplan's chain dynamics).
* feet: a sphere of radius :attr:`RobotSpec.foot_radius` (15 mm) centred on the Leg's foot point
  (the last link's distal end, the site ``<leg>_foot``). The ground's surface lies one radius
  below ``y = 0``, so a foot resting on the ground has its foot point at ``y = 0`` (less the
  contact's sub-millimetre penetration): :meth:`Robot.foot` is the Leg's foot point, and the
  stance height of the planner (shoulder above the foot point) is the shoulder's ``y``.
  ``ground_step = (x_step, drop)``: for ``x > x_step`` the ground is ``drop`` metres lower (a box
  whose top is the upper level ends at ``x_step``; a plane lies ``drop`` below it).
* contacts: the feet collide with the ground only (no link, trunk or foot-foot collisions:
  ``contype``/``conaffinity``), ``condim`` 3 with the elliptic friction cone (in the plane the
  tangential force is along ``x`` alone, so the cone is ``|F_x| <= mu F_y``, the planner's),
  ``mu`` = :attr:`RobotSpec.friction` (0.9). Soft contacts: ``solref = (2 ms, 1)`` (a critically
  damped contact whose time constant is four 0.5 ms steps; MuJoCo needs at least two) and
  ``solimp = (0.9, 0.95, 1 mm)``: standing, each foot sinks 0.06-0.1 mm under the robot's weight;
  dropped 10 cm at 1 m/s onto stiffly held legs, the feet sink at most 1 mm (about 570 N). Soft
  friction lets a loaded foot creep (a standing robot's feet push apart with ~15 N and slid 5 to
  9 mm in 3 s); ten ``noslip`` iterations after each solve hold them (0.3 mm in 3 s).
* actuators: four ``motor`` actuators, gear 1, on ``front_q0``, ``front_q1``, ``rear_q0``,
  ``rear_q1`` (front shoulder, front knee, rear shoulder, rear knee); no ``ctrlrange``: the drive
  limits are the job of :class:`strideplan.sim.motors.MotorBank`, MuJoCo applies what it is given.
  No joint damping or friction loss (the drives' viscous friction, zero for the thesis's, is in
  the MotorBank's drive law).
* time step :attr:`RobotSpec.timestep` (0.5 ms) with MuJoCo's ``implicitfast`` integrator (with no
  joint damping it is the semi-implicit Euler step, stable on these stiff contacts at 0.5 ms, and
  deterministic), the Newton solver. A control tick (:meth:`Robot.step`, 1 ms) is two steps.

Masses (:meth:`RobotSpec.thesis`). The thesis's weight budget (Table 3.1) for the 35 kg robot:
front legs 3.50 kg each, rear legs 3.75 kg each, ad/abduction 1.25 kg, body structure 5.25 kg,
computation 3.50 kg, batteries 10.50 kg. The half robot has one front and one rear leg and half
of the rest: 3.50 + 3.75 + (1.25 + 5.25 + 3.50 + 10.50) / 2 = 17.5 kg. The moving links are the
Legs' own (front 0.38 kg, rear 0.50 kg); the rest of each leg's budget, its motors, is a point
mass on the trunk at its shoulder (front 3.12 kg, rear 3.25 kg); the half of the shared budget,
10.25 kg, is a uniform thin rod between the shoulders. The hip spacing ``s = 0.60 m`` is an
assumption (the thesis gives no body length; 0.60 m is about the MIT Cheetah's). Then, with
``m_f, m_r`` the motor masses and ``m_b`` the rod, the trunk has

    m_t = m_b + m_f + m_r = 16.62 kg
    d   = (m_f - m_r) (s / 2) / m_t = -2.35 mm          (its COM ahead of the shoulders' midpoint)
    I_t = m_b s^2 / 12 + (m_f + m_r) s^2 / 4 - m_t d^2 = 0.8807 kg m^2   (pitch, about its COM)

and the shoulders lie at ``x = +s/2 - d`` (front) and ``-s/2 - d`` (rear) in the trunk frame. The
rod's height is neglected (a 0.1 m tall trunk would add ``m_b h^2 / 12 = 0.009 kg m^2``, 1 %).
``body_mass_scale`` (or ``body_mass``) scales the whole trunk, rod and motors alike, keeping its
mass distribution: ``d`` stays, ``I_t`` scales with the mass.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._extras import require_extra
from ..chain import GRAVITY
from ..errors import SimInputError, UnreachableStateError
from ..leg import Leg
from ..mujoco_model import coupling_rows, link_bodies
from ..stance import foot_rel, solve_ik

__all__ = [
    "ACTUATORS",
    "CONTROL_PERIOD",
    "LEGS",
    "BodyState",
    "Robot",
    "RobotSpec",
    "robot_mjcf",
]

FloatArray = NDArray[np.float64]
#: The legs, in the order of the actuators.
LEGS = ("front", "rear")
#: The actuated joints, the order of every torque vector (4,).
ACTUATORS = ("front_shoulder", "front_knee", "rear_shoulder", "rear_knee")
#: The control tick [s]: :meth:`Robot.step` advances this long.
CONTROL_PERIOD = 1e-3

#: Half robot's weight budget (thesis Table 3.1, half of the 35 kg robot) [kg].
_FRONT_LEG_BUDGET = 3.50
_REAR_LEG_BUDGET = 3.75
_SHARED_BUDGET = (1.25 + 5.25 + 3.50 + 10.50) / 2.0
_HIP_SPACING = 0.60
_MAX_MASS = 1e3  # kg: a trunk heavier than a tonne is a unit mistake
_CONTACT_SOLREF = (2e-3, 1.0)
_CONTACT_SOLIMP = (0.9, 0.95, 1e-3, 0.5, 2.0)


def _real(name: str, value: object, lo: float, hi: float, *, open_lo: bool = True) -> float:
    """``value`` as a finite float in ``(lo, hi]`` (``[lo, hi]`` unless ``open_lo``)."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise SimInputError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v) or v > hi or v < lo or (open_lo and v == lo):
        bra = "(" if open_lo else "["
        raise SimInputError(f"{name} must be finite and in {bra}{lo:g}, {hi:g}], got {v!r}")
    return v


def _check_leg(name: str, leg: object) -> Leg:
    if not isinstance(leg, Leg):
        raise SimInputError(f"{name} must be a strideplan.Leg, got {type(leg).__name__}")
    if any(lk.joint != "revolute" for lk in leg.links):
        raise SimInputError(f"the {name} leg has a prismatic link; the robot models revolute ones")
    try:
        coupling_rows(leg)
    except NotImplementedError as exc:
        raise SimInputError(f"the {name} leg's coupling: {exc}") from None
    return leg


@dataclass(frozen=True)
class RobotSpec:
    """The half robot: its legs, trunk and simulation constants (module docstring).

    Attributes:
        front, rear: the legs.
        body_mass: the trunk's mass, its motors included [kg] (16.62 kg for the thesis's).
        pitch_inertia: the trunk's pitch inertia about its COM [kg m^2].
        hip_spacing: distance between the shoulders [m].
        friction: foot-ground friction coefficient.
        timestep: MuJoCo step [s]; a control tick (1 ms) is a whole number of steps.
        nominal_height: shoulder height of a standing start [m].
        com_offset: the trunk COM's distance ahead of the shoulders' midpoint [m].
        foot_radius: radius of the foot spheres [m].
    """

    front: Leg
    rear: Leg
    body_mass: float
    pitch_inertia: float
    hip_spacing: float
    friction: float = 0.9
    timestep: float = 5e-4
    nominal_height: float = 0.42
    com_offset: float = 0.0
    foot_radius: float = 0.015

    def __post_init__(self) -> None:
        _check_leg("front", self.front)
        _check_leg("rear", self.rear)
        checks = (
            ("body_mass", 0.0, _MAX_MASS),
            ("pitch_inertia", 0.0, 1e3),
            ("hip_spacing", 0.05, 5.0),
            ("friction", 0.0, 10.0),
            ("timestep", 0.0, CONTROL_PERIOD),
            ("nominal_height", 0.0, 5.0),
            ("foot_radius", 0.0, 0.1),
        )
        for name, lo, hi in checks:
            object.__setattr__(self, name, _real(name, getattr(self, name), lo, hi))
        half = 0.5 * self.hip_spacing
        object.__setattr__(
            self, "com_offset", _real("com_offset", self.com_offset, -half, half, open_lo=False)
        )
        steps = CONTROL_PERIOD / self.timestep
        if abs(steps - round(steps)) > 1e-9 * steps:
            raise SimInputError(
                f"timestep {self.timestep!r} s must divide the 1 ms control tick (e.g. 5e-4, 2.5e-4)"
            )

    @classmethod
    def from_budget(
        cls,
        front: Leg,
        rear: Leg,
        *,
        front_leg_mass: float,
        rear_leg_mass: float,
        shared_mass: float,
        hip_spacing: float,
        **options: Any,
    ) -> RobotSpec:
        """The robot of a weight budget (module docstring): each leg's budget less its links is
        a point mass at its shoulder, ``shared_mass`` a uniform thin rod between the shoulders;
        ``options``: the other fields (``friction``, ``timestep``, ...).

        Raises:
            SimInputError: a mass or the spacing is not finite and positive, or a leg's links
                weigh more than its budget.
        """
        s = _real("hip_spacing", hip_spacing, 0.05, 5.0)
        rod = _real("shared_mass", shared_mass, 0.0, _MAX_MASS)
        motors = []
        for name, leg, budget in (("front", front, front_leg_mass), ("rear", rear, rear_leg_mass)):
            b = _real(f"{name}_leg_mass", budget, 0.0, _MAX_MASS)
            links = _check_leg(name, leg).mass
            if b < links:
                raise SimInputError(
                    f"{name}_leg_mass {b!r} kg is less than the {name} leg's links ({links!r} kg)"
                )
            motors.append(b - links)
        m_f, m_r = motors
        m_t = rod + m_f + m_r
        d = (m_f - m_r) * (0.5 * s) / m_t
        inertia = rod * s * s / 12.0 + (m_f + m_r) * s * s / 4.0 - m_t * d * d
        return cls(
            front, rear, m_t, inertia, s, **{"com_offset": d, "friction": front.friction, **options}
        )

    @classmethod
    def thesis(cls, body_mass_scale: float = 1.0, *, body_mass: float | None = None) -> RobotSpec:
        """The thesis's half robot (Table 3.1, ``Leg.front()``, ``Leg.rear()``, 0.60 m hip
        spacing): 17.5 kg. ``body_mass_scale`` multiplies the trunk's mass and pitch inertia;
        ``body_mass`` [kg] sets the trunk's mass instead (the same scaling).

        Raises:
            SimInputError: a scale or mass that is not finite and positive (or above a tonne).
        """
        spec = cls.from_budget(
            Leg.front(),
            Leg.rear(),
            front_leg_mass=_FRONT_LEG_BUDGET,
            rear_leg_mass=_REAR_LEG_BUDGET,
            shared_mass=_SHARED_BUDGET,
            hip_spacing=_HIP_SPACING,
        )
        scale = _real("body_mass_scale", body_mass_scale, 0.0, 1e2)
        if body_mass is not None:
            scale = _real("body_mass", body_mass, 0.0, _MAX_MASS) / spec.body_mass
        if scale == 1.0:
            return spec
        return cls(
            spec.front,
            spec.rear,
            spec.body_mass * scale,
            spec.pitch_inertia * scale,
            spec.hip_spacing,
            com_offset=spec.com_offset,
            friction=spec.friction,
        )

    @property
    def total_mass(self) -> float:
        """The robot's mass: trunk and both legs' links [kg]."""
        return self.body_mass + self.front.mass + self.rear.mass

    def leg(self, name: str) -> Leg:
        """The leg ``"front"`` or ``"rear"``."""
        if name == "front":
            return self.front
        if name == "rear":
            return self.rear
        raise SimInputError(f"leg must be 'front' or 'rear', got {name!r}")

    def shoulder_x(self, name: str) -> float:
        """The shoulder's ``x`` in the trunk frame (origin at the trunk COM) [m]."""
        half = 0.5 * self.hip_spacing
        self.leg(name)
        return (half if name == "front" else -half) - self.com_offset


def _ground_step(ground_step: Any) -> tuple[float, float] | None:
    if ground_step is None:
        return None
    try:
        x_step, drop = ground_step
    except (TypeError, ValueError):
        raise SimInputError(
            f"ground_step must be (x_step, drop) in metres, got {ground_step!r}"
        ) from None
    return (_real("ground_step x_step", x_step, -1e4, 1e4), _real("ground_step drop", drop, 0, 1))


def _v(*values: float) -> str:
    return " ".join(repr(float(v)) for v in values)


def _stand(spec: RobotSpec) -> list[float]:
    """``qpos`` of the standing start: trunk level at ``(0, nominal_height)``, feet under the
    shoulders on the ground (the Legs' inverse kinematics)."""
    qpos = [0.0, spec.nominal_height, 0.0]
    for name in LEGS:
        leg = spec.leg(name)
        u, ok = solve_ik(leg, [0.0], [spec.nominal_height])
        if not ok[0]:
            raise SimInputError(
                f"the {name} leg cannot stand with its foot under the shoulder at the nominal "
                f"height {spec.nominal_height!r} m; choose a nominal_height in its workspace"
            )
        qpos += (leg.C @ u[0]).tolist()
    return qpos


def robot_mjcf(spec: RobotSpec, *, ground_step: tuple[float, float] | None = None) -> str:
    """The MJCF text of the half robot (module docstring); deterministic for equal arguments.

    Raises:
        SimInputError: ``spec`` is not a RobotSpec, or a ground step that is not finite with
            ``0 < drop <= 1`` m.
    """
    if not isinstance(spec, RobotSpec):
        raise SimInputError(f"spec must be a RobotSpec, got {type(spec).__name__}")
    step = _ground_step(ground_step)
    r = spec.foot_radius
    mu = spec.friction
    contact = (
        f'condim="3" friction="{_v(mu, 0.0, 0.0)}" solref="{_v(*_CONTACT_SOLREF)}" '
        f'solimp="{_v(*_CONTACT_SOLIMP)}"'
    )
    ground = f'contype="0" conaffinity="1" group="0" {contact}'
    eq_tc = 2.0 * spec.timestep
    it = spec.pitch_inertia
    xf, xr = spec.shoulder_x("front"), spec.shoulder_x("rear")
    lines = [
        '<mujoco model="strideplan_half_robot">',
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        (
            f'  <option timestep="{spec.timestep!r}" gravity="0 {-GRAVITY!r} 0" '
            'integrator="implicitfast" cone="elliptic" solver="Newton" iterations="100" '
            'tolerance="1e-10" noslip_iterations="10"/>'
        ),
        "  <default>",
        '    <geom contype="0" conaffinity="0" group="1"/>',
        f'    <equality solref="{_v(eq_tc, 1.0)}" solimp="0.9999 0.9999 0.001 0.5 2"/>',
        "  </default>",
        "  <worldbody>",
    ]
    if step is None:
        lines.append(
            f'    <geom name="ground" type="plane" pos="0 {-r!r} 0" zaxis="0 1 0" '
            f'size="0 0 0.05" {ground}/>'
        )
    else:
        x_step, drop = step
        half_y = 0.5 * drop + 0.05
        lines += [
            (
                f'    <geom name="ground" type="plane" pos="0 {-r - drop!r} 0" zaxis="0 1 0" '
                f'size="0 0 0.05" {ground}/>'
            ),
            (
                f'    <geom name="ground_upper" type="box" '
                f'pos="{_v(x_step - 500.0, -r - half_y, 0)}" size="{_v(500.0, half_y, 1.0)}" '
                f"{ground}/>"
            ),
        ]
    lines += [
        '    <body name="trunk" pos="0 0 0">',
        '      <joint name="root_x" type="slide" axis="1 0 0"/>',
        '      <joint name="root_y" type="slide" axis="0 1 0"/>',
        '      <joint name="pitch" type="hinge" axis="0 0 1"/>',
        f'      <inertial pos="0 0 0" mass="{spec.body_mass!r}" diaginertia="{_v(it, it, it)}"/>',
        f'      <geom type="capsule" fromto="{_v(xr, 0, 0, xf, 0, 0)}" size="0.03"/>',
    ]
    for name in LEGS:
        leg = spec.leg(name)
        foot = (
            (
                f'<geom name="{name}_foot" type="sphere" pos="{leg.links[-1].length!r} 0 0" '
                f'size="{r!r}" contype="1" conaffinity="0" {contact}/>'
            ),
        )
        lines += link_bodies(
            leg,
            "      ",
            prefix=f"{name}_",
            origin=_v(spec.shoulder_x(name), 0, 0),
            limited=True,
            foot=foot,
        )
    lines += ["    </body>", "  </worldbody>", "  <equality>"]
    for name in LEGS:
        for i, (m, c) in enumerate(coupling_rows(spec.leg(name))):
            if i >= 2:
                lines.append(
                    f'    <joint joint1="{name}_q{i}" joint2="{name}_q{m}" '
                    f'polycoef="0 {c!r} 0 0 0"/>'
                )
    lines += ["  </equality>", "  <actuator>"]
    for act in ACTUATORS:
        leg_name, _, joint = act.partition("_")
        lines.append(
            f'    <motor name="{act}" joint="{leg_name}_q{0 if joint == "shoulder" else 1}" '
            'gear="1"/>'
        )
    lines += [
        "  </actuator>",
        "  <keyframe>",
        f'    <key name="stand" qpos="{_v(*_stand(spec))}"/>',
    ]
    lines += ["  </keyframe>", "</mujoco>"]
    return "\n".join(lines) + "\n"


class BodyState(NamedTuple):
    """The trunk's COM, pitch and their rates in the world [m, rad, m/s, rad/s]."""

    x: float
    y: float
    pitch: float
    vx: float
    vy: float
    wz: float


class _LegIndex(NamedTuple):
    qpos: int  # address of the shoulder angle (the knee's follows)
    dof: int  # the shoulder's dof (the knee's follows)
    dofs: NDArray[np.intp]  # every chain joint's dof
    coupling: FloatArray  # C (n, 2)
    select: FloatArray  # (nv, 2): d qvel / d u_dot, the coupling placed at the leg's dofs
    shoulder_body: int  # the first link's body (its origin is the shoulder)
    foot_site: int
    foot_geom: int


def _select(nv: int, dofs: list[int], coupling: FloatArray) -> FloatArray:
    out = np.zeros((nv, 2))
    out[dofs] = coupling
    return out


class Robot:
    """The compiled half robot and its state, with the accessors a controller calls every tick.

    Ids and addresses are found once at construction; the accessors read MuJoCo's arrays. After
    :meth:`reset` and :meth:`step` MuJoCo's position and velocity stages (positions, Jacobians,
    contacts) belong to the present state; its constraint forces are brought up to it when
    :meth:`contact_force` first asks (``data.efc_force`` and ``qacc`` are the last step's until
    then).

    Raises:
        SimInputError: as :func:`robot_mjcf`.
        MissingExtraError: mujoco is not installed (the ``sim`` extra).
    """

    def __init__(self, spec: RobotSpec, *, ground_step: tuple[float, float] | None = None) -> None:
        require_extra("sim", "mujoco", needed_by="strideplan.sim.Robot")
        import mujoco

        self._mj = mujoco
        self.spec = spec
        self.xml = robot_mjcf(spec, ground_step=ground_step)
        self.ground_step = _ground_step(ground_step)
        self.model: Any = mujoco.MjModel.from_xml_string(self.xml)
        self.data: Any = mujoco.MjData(self.model)
        m = self.model
        self._substeps = round(CONTROL_PERIOD / spec.timestep)
        idx = {}
        for name in LEGS:
            leg = spec.leg(name)
            joints = [m.joint(f"{name}_q{i}") for i in range(leg.n_links)]
            idx[name] = _LegIndex(
                qpos=int(joints[0].qposadr[0]),
                dof=int(joints[0].dofadr[0]),
                dofs=np.array([int(j.dofadr[0]) for j in joints], dtype=np.intp),
                coupling=leg.C,
                select=_select(m.nv, [int(j.dofadr[0]) for j in joints], leg.C),
                shoulder_body=int(m.body(f"{name}_{leg.links[0].name}").id),
                foot_site=int(m.site(f"{name}_foot").id),
                foot_geom=int(m.geom(f"{name}_foot").id),
            )
            assert int(joints[1].qposadr[0]) == idx[name].qpos + 1
            assert int(joints[1].dofadr[0]) == idx[name].dof + 1
        self._idx = idx
        self._jacp = {name: np.zeros((3, m.nv)) for name in LEGS}
        self._jac_ok = dict.fromkeys(LEGS, False)
        self._contacts: dict[str, tuple[float, float] | None] | None = None
        self._foot_of = {ix.foot_geom: name for name, ix in idx.items()}
        self._touching: set[str | None] | None = None
        self._f6 = np.zeros(6)
        self._solved = False  # MuJoCo's acceleration stage belongs to the present state
        self.reset()

    # ------------------------------------------------------------------ state
    @property
    def time(self) -> float:
        """Simulated time since :meth:`reset` [s]."""
        return float(self.data.time)

    def ground_height(self, x: float) -> float:
        """The foot point's height [m] when a foot rests on the ground at ``x`` (no penetration):
        0, or ``-drop`` past a ground step."""
        if self.ground_step is not None and x > self.ground_step[0]:
            return -self.ground_step[1]
        return 0.0

    def reset(
        self,
        x: float = 0.0,
        height: float | None = None,
        pitch: float = 0.0,
        vx: float = 0.0,
        feet: Mapping[str, float] | None = None,
        *,
        joints: Mapping[str, ArrayLike] | None = None,
    ) -> None:
        """Start again (time 0) with the trunk COM at ``(x, height)``, ``pitch``, moving forward at
        ``vx`` (no vertical or pitch rate).

        Standing start (``joints`` None): each foot on the ground (foot point at
        :meth:`ground_height`) at ``feet[leg]`` metres ahead of its shoulder (default 0: under
        it), the joint angles from the Leg's inverse kinematics on its knee branch, the joint
        rates those that hold the feet still. Flight start: ``joints[leg]`` the actuated angles
        ``(u1, u2)`` of each leg [rad], joint rates zero (``feet`` must then be None).
        ``height`` defaults to :attr:`RobotSpec.nominal_height`; it is the shoulders' height when
        the trunk is level.

        Raises:
            SimInputError: a value that is not finite, an unknown leg, both ``feet`` and ``joints``.
            UnreachableStateError: a foot the leg cannot reach within its joint limits.
        """
        mj = self._mj
        h = self.spec.nominal_height if height is None else height
        x0 = _real("x", x, -1e4, 1e4, open_lo=False)
        y0 = _real("height", h, 0.0, 5.0)
        th = _real("pitch", pitch, -math.pi, math.pi, open_lo=False)
        v = _real("vx", vx, -100.0, 100.0, open_lo=False)
        if joints is not None and feet is not None:
            raise SimInputError("give either feet (a standing start) or joints (flight), not both")
        d = self.data
        mj.mj_resetData(self.model, d)
        d.qpos[:3] = (x0, y0, th)
        d.qvel[:3] = (v, 0.0, 0.0)
        c, s = math.cos(th), math.sin(th)
        for name in LEGS:
            leg = self.spec.leg(name)
            ix = self._idx[name]
            sx = self.spec.shoulder_x(name)
            shoulder = (x0 + c * sx, y0 + s * sx)
            if joints is not None:
                u = np.asarray(joints.get(name, ()), dtype=float)
                if u.shape != (2,) or not np.all(np.isfinite(u)):
                    raise SimInputError(f"joints[{name!r}] must be two finite angles, got {u}")
                ud = np.zeros(2)
            else:
                dx = _real(f"feet[{name!r}]", (feet or {}).get(name, 0.0), -5.0, 5.0, open_lo=False)
                rel = (dx, self.ground_height(shoulder[0] + dx) - shoulder[1])
                rel_t = (c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1])  # in the trunk frame
                uu, ok = solve_ik(leg, [-rel_t[0]], [-rel_t[1]])
                if not ok[0]:
                    raise UnreachableStateError(
                        f"the {name} leg cannot reach a foot {dx:+.3f} m ahead of its shoulder on "
                        f"the ground (shoulder at {shoulder[1]:.3f} m, pitch {th:.3f} rad); choose "
                        "a foot position or height inside its workspace"
                    )
                u = uu[0]
                jac = foot_rel(leg, uu)[2][0]
                # Feet at rest: the shoulder's velocity (vx, 0) in the trunk frame plus J ud = 0.
                ud = -np.linalg.solve(jac, np.array([c * v, -s * v]))
            d.qpos[ix.qpos + np.arange(leg.n_links)] = ix.coupling @ u
            d.qvel[ix.dofs] = ix.coupling @ ud
        mj.mj_forward(self.model, d)
        self._invalidate()
        self._solved = True

    def step(self, tau: ArrayLike) -> None:
        """Apply the actuator torques ``tau`` (4,) [N m] (order :data:`ACTUATORS`) for one
        control tick (1 ms, a whole number of MuJoCo steps).

        Raises:
            SimInputError: ``tau`` is not four finite numbers.
        """
        t = np.asarray(tau, dtype=np.float64)
        if t.shape != (4,) or not math.isfinite(float(t.sum())):
            raise SimInputError(f"tau must be four finite torques [N m], got {tau!r}")
        mj, m, d = self._mj, self.model, self.data
        d.ctrl[:] = t
        # The present state's position and velocity stages are done (the last mj_step1 or
        # mj_forward): the first step needs only its second half.
        mj.mj_step2(m, d)
        for _ in range(self._substeps - 1):
            mj.mj_step(m, d)
        # The new state's positions, velocities and contacts for the accessors; the contact
        # forces (the acceleration stage) only when asked, as the next mj_step2 redoes that stage.
        mj.mj_step1(m, d)
        self._invalidate()
        self._solved = False

    def _invalidate(self) -> None:
        self._jac_ok["front"] = self._jac_ok["rear"] = False
        self._contacts = None
        self._touching = None

    # -------------------------------------------------------------- accessors
    def _leg(self, leg: str) -> _LegIndex:
        try:
            return self._idx[leg]
        except KeyError:
            raise SimInputError(f"leg must be 'front' or 'rear', got {leg!r}") from None

    def body(self) -> BodyState:
        """The trunk's COM position, pitch and rates (world)."""
        q, v = self.data.qpos, self.data.qvel
        return BodyState(
            float(q[0]), float(q[1]), float(q[2]), float(v[0]), float(v[1]), float(v[2])
        )

    def com(self) -> FloatArray:
        """The whole robot's centre of mass (2,) (world) [m]."""
        return np.array(self.data.subtree_com[1, :2])

    def joints(self, leg: str) -> FloatArray:
        """The actuated joint angles ``u`` (2,) of ``leg`` (relative to the trunk) [rad]."""
        a = self._leg(leg).qpos
        return np.array(self.data.qpos[a : a + 2])

    def joint_rates(self, leg: str) -> FloatArray:
        """The actuated joint rates ``u_dot`` (2,) of ``leg`` [rad/s]."""
        a = self._leg(leg).dof
        return np.array(self.data.qvel[a : a + 2])

    def shoulder(self, leg: str) -> FloatArray:
        """The shoulder's position (2,) (world) [m]."""
        return np.array(self.data.xpos[self._leg(leg).shoulder_body, :2])

    def shoulder_velocity(self, leg: str) -> FloatArray:
        """The shoulder's velocity (2,) (world) [m/s]: the trunk COM's plus ``w x r``."""
        b = self._leg(leg).shoulder_body
        q, v, p = self.data.qpos, self.data.qvel, self.data.xpos
        rx, ry = p[b, 0] - q[0], p[b, 1] - q[1]
        return np.array([v[0] - v[2] * ry, v[1] + v[2] * rx])

    def foot(self, leg: str) -> FloatArray:
        """The foot point (2,) (world) [m]: the Leg's foot, the foot sphere's centre."""
        return np.array(self.data.site_xpos[self._leg(leg).foot_site, :2])

    def _jac(self, leg: str) -> FloatArray:
        ix = self._leg(leg)
        jac = self._jacp[leg]
        if not self._jac_ok[leg]:
            self._mj.mj_jacSite(self.model, self.data, jac, None, ix.foot_site)
            self._jac_ok[leg] = True
        return jac

    def foot_velocity(self, leg: str) -> FloatArray:
        """The foot point's velocity (2,) (world) [m/s]."""
        jac = self._jac(leg)
        return np.asarray(jac[:2] @ self.data.qvel)

    def foot_jacobian(self, leg: str) -> FloatArray:
        """``d(foot - shoulder) / d u`` (2, 2) in the world at the present state: the leg's
        Jacobian (the rear's coupling included) turned by the trunk's pitch."""
        return np.asarray(self._jac(leg)[:2] @ self._idx[leg].select)

    def _contact_forces(self) -> dict[str, tuple[float, float] | None]:
        if self._contacts is None:
            mj, d = self._mj, self.data
            if not self._solved:  # the rest of mj_forward: the constraint forces of this state
                mj.mj_fwdActuation(self.model, d)
                mj.mj_fwdAcceleration(self.model, d)
                mj.mj_fwdConstraint(self.model, d)
                self._solved = True
            out: dict[str, tuple[float, float] | None] = dict.fromkeys(LEGS)
            if d.ncon:
                frames = None
                for i, (g1, g2) in enumerate(d.contact.geom.tolist()):
                    name = self._foot_of.get(g2) or self._foot_of.get(g1)
                    if name is None:
                        continue
                    if frames is None:
                        frames = d.contact.frame
                    mj.mj_contactForce(self.model, d, i, self._f6)
                    fn, f1, f2 = self._f6[:3].tolist()
                    fr = frames[i].tolist()  # rows: the normal, two tangents
                    # The force acts on geom2 (the normal points from geom1 to geom2).
                    sign = 1.0 if self._foot_of.get(g2) == name else -1.0
                    fx = sign * (fn * fr[0] + f1 * fr[3] + f2 * fr[6])
                    fy = sign * (fn * fr[1] + f1 * fr[4] + f2 * fr[7])
                    prev = out[name]
                    out[name] = (fx, fy) if prev is None else (prev[0] + fx, prev[1] + fy)
            self._contacts = out
        return self._contacts

    def in_contact(self, leg: str) -> bool:
        """Whether ``leg``'s foot touches the ground (MuJoCo has a contact for it)."""
        self._leg(leg)
        if self._touching is None:
            geoms = self.data.contact.geom.tolist() if self.data.ncon else []
            self._touching = {self._foot_of.get(g) for pair in geoms for g in pair}
        return leg in self._touching

    def contact_force(self, leg: str) -> FloatArray:
        """The ground's force on ``leg``'s foot (2,) (world) [N]; zero without contact."""
        self._leg(leg)
        f = self._contact_forces()[leg]
        return np.zeros(2) if f is None else np.array(f)
