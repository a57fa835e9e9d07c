"""One-legged hopper with a spring or a damper leg impedance (thesis 2.1.2, lines 220-268).

The model of fig. 2-4: a point-mass body on a massless leg whose impedance is in series with a
prismatic actuator. The leg pushes along itself, from the foot (pinned at the origin during stance)
to the body, with the force (eq. 2.4, 2.5)::

    spring:  F_s = -k (l - l_c)            l_c = l_0, constant
    damper:  F_d = -b (ldot - ldot_c(t))   t: time since touchdown

``F > 0`` pushes. The foot only pushes: the stance ends (lift-off) when the force falls to zero.
Flight is ballistic (closed form); the leg is reset to length ``l_0`` at ``touchdown_angle`` from
the vertical (foot ahead of the body) and touches down when the body falls to ``l_0 cos(angle)``.

Nominal stride: the spring leg's stiffness ``k`` is found by root finding so that the stance is
symmetric and the apex state (height, forward speed) repeats: a periodic orbit of the SLIP model.
The damper's command is the thesis's: a fixed function of the time since touchdown chosen so the
damper delivers the spring's force profile on the nominal stride,
``ldot_c(t) = ldot_nom(t) + F_nom(t) / b``. Past the nominal lift-off the command follows the same
nominal spring-mass motion continued with the leg attached (up to ``COMMAND_HORIZON`` stance
times, then held), so the damper's force falls through zero at lift-off instead of touching it.
Both legs then fly the same nominal stride; they differ only in how they answer a disturbance.

Defaults (design_hopper): ``m = 20 kg``, ``l_0 = 1.0 m`` (the thesis gives no leg length),
touchdown 30 deg from the vertical, apex 1 m, 3 m/s, ``g = 9.81``. Root finding gives
``k = 1550.43 N/m`` (relative stiffness ``k l_0 / m g = 7.9``), a nominal stance of 0.384 s,
peak leg force 604 N and 0.39 m of compression. The damper gain is ``b = 2 zeta sqrt(k m)`` with
``zeta = 1`` (critical damping of the body on the spring's stiffness): 352 N s/m.

Disturbances (apex-to-apex, from the nominal apex), as in figs. 2-5 to 2-8:
``horizontal_force`` / ``vertical_force``: a constant force [N] on the body, by default over the
whole hop (``force_during="stride"``; ``"stance"`` applies it in stance only); ``velocity``: a
change [m/s] of the forward speed at the starting apex; ``mass``: a change [kg] of the body mass
(the leg is not retuned).

What reproduces the thesis's claims (spring less disturbed by body forces and by a velocity
change; damper's apex height less disturbed by a mass change): the thesis gives no ``b``, and the
outcome depends on it. A small ``b`` makes the damper a feed-forward force profile in time (mass
changes then hurt it most); a large ``b`` makes it a leg-length trajectory in time (which rejects
the radial part of body forces). Judged by the largest apex-height deviation over each default
sweep, with forces over the whole stride and ``l_0 = 1 m``, all four claims hold for ``zeta`` in
about [0.88, 1.15] (spring/damper ratios at ``zeta = 1``: 0.72, 0.74, 0.74 and 1.10); magnitude
by magnitude, only in about [0.985, 1.025]. With forces in stance only the windows just miss: the
spring wins the vertical-force case only below ``zeta ~ 0.86`` and loses the mass case only above
``zeta ~ 0.88``. The thesis's explanation of the mass case is reproduced at every ``zeta``: the
damper's fixed-frequency command keeps its contact time nearly constant, the spring's stretches
with mass.

Modelling notes. If a disturbed damper touches down with the leg compressing more slowly than
commanded, ``F_d`` would start negative; the foot then rests on the ground unloaded (zero force)
until the damper loads it (the stance ends only at a downward zero crossing after that). A damper
that touches down compressing faster than commanded starts with a force step (no impulse). Flight
does not depend on the mass, so only the velocity disturbance and forces acting in flight change
the touchdown state.

The study's figure, :func:`plot_hopper_study`, lives in :mod:`strideplan.plot.hopper`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._extras import require_extra
from .chain import GRAVITY
from .errors import HopperError, NonFiniteError, as_finite, as_positive
from .plot.hopper import plot_hopper_study
from .summary import summary_repr

__all__ = [
    "DISTURBANCES",
    "Hop",
    "HopperDesign",
    "HopperError",
    "HopperStudy",
    "design_hopper",
    "hopper_study",
    "plot_hopper_study",
    "simulate_hop",
]

Impedance = Literal["spring", "damper"]
Disturbance = Literal["horizontal_force", "vertical_force", "velocity", "mass"]
ForcePhase = Literal["stance", "stride"]

#: Disturbance kind -> (label, unit, default magnitudes).
DISTURBANCES: dict[str, tuple[str, str, tuple[float, ...]]] = {
    "horizontal_force": ("horizontal body force F_dbx", "N", (-20, -15, -10, -5, 0, 5, 10, 15, 20)),
    "vertical_force": ("vertical body force F_dby", "N", (-40, -30, -20, -10, 0, 10, 20, 30, 40)),
    "velocity": (
        "forward velocity change at apex",
        "m/s",
        (-0.2, -0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2),
    ),
    "mass": ("body mass change m_d", "kg", (-4, -3, -2, -1, 0, 1, 2, 3, 4)),
}

#: The damper command is defined up to this multiple of the nominal stance time.
COMMAND_HORIZON = 3.0
_RTOL = 1e-11
_ATOL = 1e-12


@dataclass(frozen=True, eq=False)
class HopperDesign:
    """The tuned nominal hopper: parameters, spring stiffness, damper gain and command.

    Attributes:
        mass: body mass [kg]. leg_length: ``l_0`` = the spring's ``l_c`` [m].
        touchdown_angle: leg angle from the vertical at touchdown [rad].
        apex_height, speed: the nominal apex state [m], [m/s]. gravity: [m/s^2].
        stiffness: ``k`` [N/m], root-found for the periodic orbit.
        damping: ``b`` [N s/m] = ``2 damping_ratio sqrt(k m)`` (critical damping of the body on
            the spring's stiffness when ``damping_ratio = 1``).
        stance_time: nominal stance duration [s]. peak_force: nominal peak leg force [N].
        max_compression: nominal ``l_0 - min l`` [m].
        command_horizon: the damper command ``ldot_c(t)`` follows the nominal spring-mass motion
            continued past lift-off (leg kept attached) up to this time [s], then is held.
    """

    mass: float
    leg_length: float
    touchdown_angle: float
    apex_height: float
    speed: float
    gravity: float
    stiffness: float
    damping: float
    stance_time: float
    peak_force: float
    max_compression: float
    command_horizon: float
    _nominal: Any = field(repr=False)  # OdeSolution of the nominal stance (foot at the origin)

    @property
    def touchdown_height(self) -> float:
        """Body height at touchdown, ``l_0 cos(angle)`` [m]."""
        return self.leg_length * math.cos(self.touchdown_angle)

    def commanded_rate(self, t: ArrayLike) -> NDArray[np.float64]:
        """The damper's command ``ldot_c`` [m/s] at ``t`` seconds after touchdown."""
        tt = np.clip(np.asarray(t, dtype=np.float64), 0.0, self.command_horizon)
        s = self._nominal(tt)
        l, ldot = _leg_kinematics(s[0], s[1], s[2], s[3])
        force = -self.stiffness * (l - self.leg_length)
        out: NDArray[np.float64] = ldot + force / self.damping
        return out

    def nominal_force(self, t: ArrayLike) -> NDArray[np.float64]:
        """The nominal (spring = damper) leg force [N] at ``t`` after touchdown (0 outside)."""
        tt = np.asarray(t, dtype=np.float64)
        s = self._nominal(np.clip(tt, 0.0, self.stance_time))
        l, _ = _leg_kinematics(s[0], s[1], s[2], s[3])
        out = np.maximum(-self.stiffness * (l - self.leg_length), 0.0)
        out = np.where((tt < 0.0) | (tt > self.stance_time), 0.0, out)
        return np.asarray(out, dtype=np.float64)


def _leg_kinematics(x: Any, y: Any, vx: Any, vy: Any) -> tuple[Any, Any]:
    l = np.hypot(x, y)
    return l, (x * vx + y * vy) / l


@dataclass(frozen=True, eq=False, repr=False)
class Hop:
    """One apex-to-apex hop.

    Attributes:
        impedance: ``"spring"`` or ``"damper"``.
        mass: body mass used [kg].
        apex_in: starting apex ``(height, forward speed)``. apex_out: the next apex.
        touchdown_time, liftoff_time: times from the starting apex [s].
        t: sample times [s]; position, velocity: body state ``(n, 2)`` (foot of this hop at
            ``x = 0``); foot_force: force of the ground on the foot = of the leg on the body
            (massless leg), ``(n, 2)`` [N], zero in flight; leg_force: the impedance law's value
            ``F_s`` / ``F_d`` [N] (``nan`` in flight; can be negative only while an unloaded
            damper waits at touchdown); in_stance: ``(n,)`` bool.
    """

    impedance: str
    mass: float
    apex_in: tuple[float, float]
    apex_out: tuple[float, float]
    touchdown_time: float
    liftoff_time: float
    t: NDArray[np.float64]
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    foot_force: NDArray[np.float64]
    leg_force: NDArray[np.float64]
    in_stance: NDArray[np.bool_]

    def __repr__(self) -> str:
        return summary_repr(self, stance_time=self.stance_time)

    @property
    def stance_time(self) -> float:
        """Stance duration [s]."""
        return self.liftoff_time - self.touchdown_time


def _stance(
    design: HopperDesign,
    impedance: str,
    mass: float,
    stiffness: float,
    start: NDArray[np.float64],
    body_force: tuple[float, float],
    dense: bool,
    continue_until: float | None = None,
) -> Any:
    """Integrate one stance from touchdown state ``start`` (foot at the origin).

    ``continue_until``: do not stop at lift-off but keep the leg attached (it may pull) until
    that time; used to extend the nominal force profile past lift-off for the damper command.
    """
    from scipy.integrate import solve_ivp

    l0, g = design.leg_length, design.gravity
    b = design.damping
    fdx, fdy = body_force

    def spring_force(_t: float, s: NDArray[np.float64]) -> float:
        return float(-stiffness * (math.hypot(s[0], s[1]) - l0))

    leg_force: Callable[[float, NDArray[np.float64]], float] = spring_force
    if impedance == "damper":
        nominal = design._nominal
        horizon = design.command_horizon
        k = design.stiffness

        def damper_force(t: float, s: NDArray[np.float64]) -> float:
            l = math.hypot(s[0], s[1])
            ldot = (s[0] * s[2] + s[1] * s[3]) / l
            sn = nominal(min(max(t, 0.0), horizon))
            ln = math.hypot(sn[0], sn[1])
            ldot_c = (sn[0] * sn[2] + sn[1] * sn[3]) / ln - k * (ln - l0) / b
            return float(-b * (ldot - ldot_c))

        leg_force = damper_force

    attached = continue_until is not None

    def rhs(t: float, s: NDArray[np.float64]) -> list[float]:
        f = leg_force(t, s) if attached else max(leg_force(t, s), 0.0)
        l = math.hypot(s[0], s[1])
        return [
            s[2],
            s[3],
            (f * s[0] / l + fdx) / mass,
            (f * s[1] / l + fdy) / mass - g,
        ]

    def liftoff(t: float, s: NDArray[np.float64]) -> float:
        return leg_force(t, s)

    liftoff.terminal = not attached  # type: ignore[attr-defined]
    liftoff.direction = -1  # type: ignore[attr-defined]

    def collapse(_t: float, s: NDArray[np.float64]) -> float:
        return float(s[1] - 0.1 * l0)

    collapse.terminal = True  # type: ignore[attr-defined]
    collapse.direction = -1  # type: ignore[attr-defined]

    t_max = 20.0 * design.stance_time if continue_until is None else continue_until
    sol = solve_ivp(
        rhs,
        (0.0, t_max),
        start,
        method="DOP853",
        rtol=_RTOL,
        atol=_ATOL,
        events=(liftoff, collapse),
        dense_output=dense,
    )
    if (sol.status != 1 and not attached) or sol.t_events[0].size == 0:
        raise HopperError(
            f"{impedance} hop failed: the body collapsed or never lifted off "
            f"(stance stopped at t={sol.t[-1]:.3g} s); use a smaller disturbance"
        )
    return sol, leg_force


def _touchdown_state(
    l0: float, angle: float, apex_height: float, speed: float, accel: tuple[float, float]
) -> tuple[float, NDArray[np.float64]]:
    """Flight time from apex to touchdown under the constant acceleration ``accel`` (gravity plus
    any disturbance force per mass), and the touchdown state (foot at the origin)."""
    y_td = l0 * math.cos(angle)
    drop = apex_height - y_td
    if drop <= 0.0:
        raise HopperError(
            f"apex height {apex_height!r} m is not above the touchdown height {y_td:.4g} m"
        )
    if accel[1] >= 0.0:
        raise HopperError("the vertical disturbance force cancels gravity: the body never lands")
    t_fall = math.sqrt(2.0 * drop / -accel[1])
    return t_fall, np.array(
        [-l0 * math.sin(angle), y_td, speed + accel[0] * t_fall, accel[1] * t_fall]
    )


def _apex_after(
    s_lo: NDArray[np.float64], accel: tuple[float, float], impedance: str
) -> tuple[float, float, float]:
    """Flight time from lift-off to apex, the apex height and the apex forward speed."""
    vy = float(s_lo[3])
    if vy <= 0.0:
        raise HopperError(
            f"{impedance} hop failed: lift-off with vy={vy:.3g} m/s <= 0 (no apex); use a smaller "
            "disturbance"
        )
    t_rise = vy / -accel[1]
    return t_rise, float(s_lo[1] + vy * t_rise / 2.0), float(s_lo[2] + accel[0] * t_rise)


def _spring_apex_error(
    k: float, l0: float, angle: float, mass: float, apex: float, speed: float, g: float
) -> float:
    _, start = _touchdown_state(l0, angle, apex, speed, (0.0, -g))
    stub = HopperDesign(mass, l0, angle, apex, speed, g, k, 1.0, 1.0, 0.0, 0.0, 0.0, None)
    sol, _ = _stance(stub, "spring", mass, k, start, (0.0, 0.0), dense=False)
    _, y_apex, _ = _apex_after(sol.y_events[0][0], (0.0, -g), "spring")
    return y_apex - apex


@lru_cache(maxsize=8)
def design_hopper(
    mass: float = 20.0,
    leg_length: float = 1.0,
    touchdown_angle: float = math.radians(30.0),
    apex_height: float = 1.0,
    speed: float = 3.0,
    *,
    gravity: float = GRAVITY,
    damping_ratio: float = 1.0,
    stiffness_bracket: tuple[float, float] = (500.0, 1.0e6),
) -> HopperDesign:
    """Tune the nominal hopper: the spring stiffness of the periodic orbit and the damper command.

    ``k`` is the root (brentq, in ``stiffness_bracket``) of ``apex height after one hop - apex
    height`` for the spring leg with ``l_c = leg_length``; the orbit is then symmetric and, the
    SLIP stance being conservative, the apex speed repeats too. The lowest stiffness in the
    bracket that gives a root is taken (scanning the bracket geometrically; for the defaults there
    is only one). The damper gain is ``b = 2 damping_ratio sqrt(k m)`` (default: critical
    damping of the body on the spring's stiffness) and its command ``ldot_c(t)`` reproduces the
    spring's force profile on the nominal stride.
    """
    require_extra("studies", "scipy", needed_by="design_hopper")
    from scipy.optimize import brentq

    m = as_positive(mass, "mass", HopperError)
    l0 = as_positive(leg_length, "leg_length", HopperError)
    angle = float(touchdown_angle)
    if not 0.0 < angle < math.pi / 2:
        raise HopperError(f"touchdown_angle must be in (0, pi/2) rad, got {angle!r}")
    apex = as_positive(apex_height, "apex_height", HopperError)
    v = as_positive(speed, "speed", HopperError)
    g = as_positive(gravity, "gravity", HopperError)
    zeta = as_positive(damping_ratio, "damping_ratio", HopperError)
    _touchdown_state(l0, angle, apex, v, (0.0, -g))  # validates the apex height

    def err(k: float) -> float:
        try:
            return _spring_apex_error(k, l0, angle, m, apex, v, g)
        except HopperError:
            return -math.inf

    lo, hi = (as_positive(s, "stiffness_bracket", HopperError) for s in stiffness_bracket)
    grid = np.geomspace(lo, hi, 40)
    values = [err(k) for k in grid]
    k_root = None
    for k_a, k_b, e_a, e_b in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True):
        if math.isfinite(e_a) and math.isfinite(e_b) and e_a * e_b <= 0.0:
            k_root = brentq(err, k_a, k_b, xtol=1e-12, rtol=1e-14, maxiter=200)
            break
    if k_root is None:
        raise HopperError(
            f"no spring stiffness in {stiffness_bracket} gives a periodic hop for leg_length={l0}, "
            f"angle={math.degrees(angle):.1f} deg, apex={apex} m, speed={v} m/s"
        )
    k = float(k_root)
    _, start = _touchdown_state(l0, angle, apex, v, (0.0, -g))
    stub = HopperDesign(m, l0, angle, apex, v, g, k, 1.0, 1.0, 0.0, 0.0, 0.0, None)
    sol, _ = _stance(stub, "spring", m, k, start, (0.0, 0.0), dense=False)
    ts = float(sol.t_events[0][0])
    # the nominal motion continued past lift-off (leg attached) for the damper command
    sol, _ = _stance(
        stub, "spring", m, k, start, (0.0, 0.0), dense=True, continue_until=COMMAND_HORIZON * ts
    )
    tt = np.linspace(0.0, ts, 2001)
    s = sol.sol(tt)
    l = np.hypot(s[0], s[1])
    return HopperDesign(
        mass=m,
        leg_length=l0,
        touchdown_angle=angle,
        apex_height=apex,
        speed=v,
        gravity=g,
        stiffness=k,
        damping=2.0 * zeta * math.sqrt(k * m),
        stance_time=ts,
        peak_force=float(np.max(-k * (l - l0))),
        max_compression=float(l0 - l.min()),
        command_horizon=float(sol.t[-1]),
        _nominal=sol.sol,
    )


def simulate_hop(
    impedance: Impedance = "spring",
    *,
    design: HopperDesign | None = None,
    horizontal_force: float = 0.0,
    vertical_force: float = 0.0,
    velocity_change: float = 0.0,
    mass_change: float = 0.0,
    force_during: ForcePhase = "stride",
    samples: int = 200,
) -> Hop:
    """Simulate one hop from the nominal apex, optionally disturbed.

    Args:
        impedance: ``"spring"`` (``F = -k (l - l_0)``) or ``"damper"``
            (``F = -b (ldot - ldot_c(t))``).
        design: the tuned hopper (default :func:`design_hopper` ()).
        horizontal_force, vertical_force: constant force on the body during stance [N].
        velocity_change: added to the forward speed at the starting apex [m/s].
        mass_change: added to the body mass [kg] (the leg is not retuned).
        force_during: ``"stride"`` (default: the disturbance forces act all the way from apex to
            apex, in flight too) or ``"stance"`` (in stance only).
        samples: stance samples in the returned trajectory (flight: ``samples // 4`` each).

    Stance is integrated by ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-11) with a terminal
    lift-off event (leg force falls to zero); flights are closed-form ballistic arcs.
    """
    require_extra("studies", "scipy", needed_by="simulate_hop")
    if impedance not in ("spring", "damper"):
        raise HopperError(f"impedance must be 'spring' or 'damper', got {impedance!r}")
    d = design if design is not None else design_hopper()
    fx, fy, dv, dm = (
        as_finite(value, name, HopperError)
        for name, value in (
            ("horizontal_force", horizontal_force),
            ("vertical_force", vertical_force),
            ("velocity_change", velocity_change),
            ("mass_change", mass_change),
        )
    )
    mass = d.mass + dm
    if mass <= 0.0:
        raise HopperError(f"mass_change={mass_change!r} leaves a non-positive body mass")
    if force_during not in ("stance", "stride"):
        raise HopperError(f"force_during must be 'stance' or 'stride', got {force_during!r}")
    v0 = d.speed + dv
    g = d.gravity
    body_force = (fx, fy)
    accel = (0.0, -g)
    if force_during == "stride":
        accel = (body_force[0] / mass, body_force[1] / mass - g)
    t_fall, start = _touchdown_state(d.leg_length, d.touchdown_angle, d.apex_height, v0, accel)
    sol, leg_force = _stance(d, impedance, mass, d.stiffness, start, body_force, dense=True)
    ts = float(sol.t_events[0][0])
    s_lo = np.asarray(sol.y_events[0][0], dtype=np.float64)
    t_rise, y_apex, vx_apex = _apex_after(s_lo, accel, impedance)

    nf = max(samples // 4, 2)
    ax, ay = accel
    # flight 1: apex -> touchdown (body x relative to this hop's foot)
    t1 = np.linspace(0.0, t_fall, nf)
    x_apex = start[0] - v0 * t_fall - 0.5 * ax * t_fall**2
    p1 = np.column_stack([x_apex + v0 * t1 + 0.5 * ax * t1**2, d.apex_height + 0.5 * ay * t1**2])
    v1 = np.column_stack([v0 + ax * t1, ay * t1])
    # stance
    t2 = np.linspace(0.0, ts, max(samples, 2))
    s2 = sol.sol(t2)
    s2[:, -1] = s_lo
    raw = np.array([leg_force(t, s2[:, i]) for i, t in enumerate(t2)])
    raw[-1] = 0.0
    push = np.maximum(raw, 0.0)
    l2 = np.hypot(s2[0], s2[1])
    f2 = np.column_stack([push * s2[0] / l2, push * s2[1] / l2])
    # flight 2: lift-off -> apex
    t3 = np.linspace(0.0, t_rise, nf)
    p3 = np.column_stack(
        [s_lo[0] + s_lo[2] * t3 + 0.5 * ax * t3**2, s_lo[1] + s_lo[3] * t3 + 0.5 * ay * t3**2]
    )
    v3 = np.column_stack([s_lo[2] + ax * t3, s_lo[3] + ay * t3])

    zeros = np.zeros((nf, 2))
    nan = np.full(nf, np.nan)
    return Hop(
        impedance=impedance,
        mass=mass,
        apex_in=(d.apex_height, v0),
        apex_out=(y_apex, vx_apex),
        touchdown_time=t_fall,
        liftoff_time=t_fall + ts,
        t=np.concatenate([t1, t_fall + t2, t_fall + ts + t3]),
        position=np.concatenate([p1, s2[:2].T, p3]),
        velocity=np.concatenate([v1, s2[2:].T, v3]),
        foot_force=np.concatenate([zeros, f2, zeros]),
        leg_force=np.concatenate([nan, raw, nan]),
        in_stance=np.concatenate([np.zeros(nf, bool), np.ones(t2.size, bool), np.zeros(nf, bool)]),
    )


@dataclass(frozen=True, eq=False, repr=False)
class HopperStudy:
    """Apex deviations after one hop, for a sweep of one disturbance (figs. 2-5 to 2-8).

    Deviations are from the nominal apex (``design.apex_height``, ``design.speed``): the state
    the next stride inherits. Arrays have the shape of ``magnitudes``.

    Attributes:
        disturbance: the kind (a key of :data:`DISTURBANCES`); label, unit: for plots.
        magnitudes: disturbance values.
        spring_height, damper_height: apex height deviation [m].
        spring_speed, damper_speed: apex forward speed deviation [m/s].
        spring_stance_time, damper_stance_time: stance durations [s].
        design: the tuned hopper.
    """

    disturbance: str
    label: str
    unit: str
    magnitudes: NDArray[np.float64]
    spring_height: NDArray[np.float64]
    spring_speed: NDArray[np.float64]
    damper_height: NDArray[np.float64]
    damper_speed: NDArray[np.float64]
    spring_stance_time: NDArray[np.float64]
    damper_stance_time: NDArray[np.float64]
    design: HopperDesign

    def __repr__(self) -> str:
        return summary_repr(self)

    def max_deviation(self, impedance: Impedance, quantity: str = "height") -> float:
        """Largest absolute apex deviation over the sweep (``quantity``: height or speed)."""
        return float(np.max(np.abs(getattr(self, f"{impedance}_{quantity}"))))


_KWARG = {
    "horizontal_force": "horizontal_force",
    "vertical_force": "vertical_force",
    "velocity": "velocity_change",
    "mass": "mass_change",
}


def hopper_study(
    disturbance: Disturbance,
    magnitudes: ArrayLike | None = None,
    *,
    design: HopperDesign | None = None,
    force_during: ForcePhase = "stride",
) -> HopperStudy:
    """Sweep one disturbance and record each leg's apex deviation after one hop.

    Args:
        disturbance: ``"horizontal_force"`` / ``"vertical_force"`` (constant body force during
            stance, N), ``"velocity"`` (forward speed change at apex, m/s) or ``"mass"`` (body
            mass change, kg).
        magnitudes: the values to try (default: :data:`DISTURBANCES`).
        design: the tuned hopper (default :func:`design_hopper` ()).
        force_during: for the force disturbances, ``"stride"`` (default) or ``"stance"``
            (:func:`simulate_hop`).
    """
    require_extra("studies", "scipy", needed_by="hopper_study")
    if disturbance not in DISTURBANCES:
        raise HopperError(f"disturbance must be one of {sorted(DISTURBANCES)}, got {disturbance!r}")
    label, unit, default = DISTURBANCES[disturbance]
    mags = np.atleast_1d(np.asarray(default if magnitudes is None else magnitudes, dtype=float))
    if mags.ndim != 1 or mags.size == 0:
        raise HopperError("magnitudes must be a non-empty 1-D sequence")
    if not np.all(np.isfinite(mags)):
        raise NonFiniteError("magnitudes hold NaN or infinity")
    d = design if design is not None else design_hopper()
    out: dict[str, list[float]] = {
        f"{imp}_{q}": [] for imp in ("spring", "damper") for q in ("height", "speed", "stance")
    }
    legs: tuple[Impedance, Impedance] = ("spring", "damper")
    for value in mags:
        for imp in legs:
            hop = simulate_hop(
                imp,
                design=d,
                samples=2,
                force_during=force_during,
                **{_KWARG[disturbance]: float(value)},
            )
            out[f"{imp}_height"].append(hop.apex_out[0] - d.apex_height)
            out[f"{imp}_speed"].append(hop.apex_out[1] - d.speed)
            out[f"{imp}_stance"].append(hop.stance_time)
    return HopperStudy(
        disturbance=disturbance,
        label=label,
        unit=unit,
        magnitudes=mags,
        spring_height=np.array(out["spring_height"]),
        spring_speed=np.array(out["spring_speed"]),
        damper_height=np.array(out["damper_height"]),
        damper_speed=np.array(out["damper_speed"]),
        spring_stance_time=np.array(out["spring_stance"]),
        damper_stance_time=np.array(out["damper_stance"]),
        design=d,
    )
