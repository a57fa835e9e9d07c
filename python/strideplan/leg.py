"""Leg designs: planar serial chains of links, their drives, limits and couplings (thesis 4.2.1).

A :class:`Leg` is a chain that starts at the shoulder (the body, which does not rotate) and ends at
the foot (the distal end of the last link). Each :class:`Link` is attached to the previous one by a
revolute or a prismatic joint. The chain's joint coordinates ``q`` (one per link) follow from the
*actuated* coordinates ``u`` (two for a leg in stance) through a linear coupling ``q = C u``; this
models the rear leg's four-bar, which keeps the metatarsal parallel to the femur (thesis 3.3.2).

Conventions (docs/design.md, "Conventions"): SI units and radians; ``x`` forward, ``y`` up; a
revolute coordinate is the counter-clockwise angle of a link relative to the previous one (the first
link's angle is measured from the forward horizontal); actuated coordinates are ordered proximal to
distal (shoulder, knee).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .envelope import TORQUE_LIMIT_RANGE, Envelope, envelope_of_state, torque_limit_valid
from .errors import InvalidLegError
from .stance import reachable_x

__all__ = ["Leg", "Link"]

JointKind = Literal["revolute", "prismatic"]
FloatArray = NDArray[np.float64]


def _finite_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidLegError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise InvalidLegError(f"{name} must be finite, got {v}")
    if v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InvalidLegError(f"{name} must be {bound}, got {v}")
    return v


@dataclass(frozen=True)
class Link:
    """One rigid link and the joint at its proximal end.

    Attributes:
        name: label used in messages and plots.
        length: distance from the proximal joint to the distal point [m] (the next joint or the foot).
        com: distance of the centre of mass from the proximal joint along the link [m];
            ``0 <= com <= length``.
        mass: [kg], ``>= 0`` (a massless link is allowed; the whole leg must have mass only where
            the dynamics need it).
        inertia: rotational inertia about the centre of mass [kg m^2], ``>= 0``.
        joint: ``"revolute"`` (coordinate: angle relative to the previous link [rad]) or
            ``"prismatic"`` (coordinate: slide [m] along ``axis_angle`` relative to the previous
            link's direction; the link keeps the previous link's orientation).
        axis_angle: direction of a prismatic joint's axis relative to the previous link [rad].
    """

    name: str
    length: float
    com: float
    mass: float
    inertia: float
    joint: JointKind = "revolute"
    axis_angle: float = 0.0

    def __post_init__(self) -> None:
        if self.joint not in ("revolute", "prismatic"):
            raise InvalidLegError(
                f"link {self.name!r}: joint must be 'revolute' or 'prismatic', got {self.joint!r}"
            )
        length = _finite_positive(f"link {self.name!r} length", self.length)
        com = _finite_positive(f"link {self.name!r} com", self.com, allow_zero=True)
        _finite_positive(f"link {self.name!r} mass", self.mass, allow_zero=True)
        _finite_positive(f"link {self.name!r} inertia", self.inertia, allow_zero=True)
        if not math.isfinite(float(self.axis_angle)):
            raise InvalidLegError(f"link {self.name!r}: axis_angle must be finite")
        if com > length:
            raise InvalidLegError(
                f"link {self.name!r}: centre of mass at {com} m lies outside the link "
                f"(length {length} m); it must satisfy 0 <= com <= length"
            )


@dataclass(frozen=True, init=False)
class Leg:
    """A leg design: the chain, its actuated coordinates, drives, limits and friction.

    Attributes:
        links: the chain from shoulder to foot.
        coupling: ``C`` with ``q = C u`` (shape ``(len(links), 2)``); identity for a plain 2-link leg.
        drive_inertia: rotor inertia reflected to each actuated coordinate [kg m^2] (the armature:
            the actuator torque includes ``drive_inertia * u_ddot``).
        torque_limits: symmetric actuator limits ``(ts_max, tk_max)`` [N m].
        joint_limits: ``((u1_min, u1_max), (u2_min, u2_max))`` in actuated coordinates [rad or m].
        friction: Coulomb friction coefficient of the foot.
        knee_direction: ``+1`` if the knee (elbow) lies behind (``-x`` side of) the shoulder-foot
            line, as on the front leg; ``-1`` if it lies ahead, as on the rear leg. Selects the
            inverse-kinematics branch.
        singularity_tol: a state is invalid when the foot Jacobian's condition (smallest over
            largest singular value) falls below this; keeps the planner off the straight leg.
        name: label.
    """

    links: tuple[Link, ...]
    coupling: tuple[tuple[float, ...], ...]
    drive_inertia: tuple[float, float]
    torque_limits: tuple[float, float]
    joint_limits: tuple[tuple[float, float], tuple[float, float]]
    friction: float = 0.9
    knee_direction: int = 1
    singularity_tol: float = 0.05
    name: str = "leg"
    _cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False, hash=False)

    def __init__(
        self,
        links: Sequence[Link],
        *,
        drive_inertia: Sequence[float],
        torque_limits: Sequence[float],
        joint_limits: Sequence[Sequence[float]],
        coupling: ArrayLike | None = None,
        friction: float = 0.9,
        knee_direction: int = 1,
        singularity_tol: float = 0.05,
        name: str = "leg",
    ) -> None:
        links = tuple(links)
        if len(links) < 2:
            raise InvalidLegError(f"a leg needs at least 2 links, got {len(links)}")
        for link in links:
            if not isinstance(link, Link):
                raise InvalidLegError(f"links must be strideplan.Link objects, got {type(link)}")
        n = len(links)
        if coupling is None:
            if n != 2:
                raise InvalidLegError(
                    f"a {n}-link leg needs a coupling matrix C (q = C u, shape ({n}, 2))"
                )
            c = np.eye(2)
        else:
            c = np.asarray(coupling, dtype=float)
        if c.shape != (n, 2):
            raise InvalidLegError(f"coupling must have shape ({n}, 2), got {c.shape}")
        if not np.all(np.isfinite(c)):
            raise InvalidLegError("coupling must be finite")
        if np.linalg.matrix_rank(c) != 2:
            raise InvalidLegError("coupling must have rank 2 (two independent actuated joints)")
        di = tuple(_finite_positive("drive_inertia", v, allow_zero=True) for v in drive_inertia)
        tl = tuple(_finite_positive("torque_limits", v) for v in torque_limits)
        if len(di) != 2 or len(tl) != 2:
            raise InvalidLegError(
                "drive_inertia and torque_limits need one value per actuated joint (2)"
            )
        if not all(torque_limit_valid(v) for v in tl):
            lo, hi = TORQUE_LIMIT_RANGE
            raise InvalidLegError(
                f"torque_limits must lie in the physical range [{lo:g}, {hi:g}] N m, got {tl}"
            )
        jl_list = [tuple(float(v) for v in pair) for pair in joint_limits]
        if len(jl_list) != 2 or any(len(p) != 2 for p in jl_list):
            raise InvalidLegError("joint_limits must be ((u1_min, u1_max), (u2_min, u2_max))")
        for lo, hi in jl_list:
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
                raise InvalidLegError(f"joint limit ({lo}, {hi}) must be finite with min < max")
        mu = _finite_positive("friction", friction)
        if knee_direction not in (1, -1):
            raise InvalidLegError(f"knee_direction must be +1 or -1, got {knee_direction!r}")
        tol = _finite_positive("singularity_tol", singularity_tol, allow_zero=True)
        if sum(link.mass for link in links) <= 0:
            raise InvalidLegError("the leg's total mass must be > 0")
        object.__setattr__(self, "links", links)
        object.__setattr__(self, "coupling", tuple(tuple(float(v) for v in row) for row in c))
        object.__setattr__(self, "drive_inertia", di)
        object.__setattr__(self, "torque_limits", tl)
        object.__setattr__(self, "joint_limits", (jl_list[0], jl_list[1]))
        object.__setattr__(self, "friction", mu)
        object.__setattr__(self, "knee_direction", int(knee_direction))
        object.__setattr__(self, "singularity_tol", tol)
        object.__setattr__(self, "name", str(name))
        object.__setattr__(self, "_cache", {})

    # ---------------------------------------------------------------- presets
    @classmethod
    def front(cls) -> Leg:
        """The MIT Cheetah front leg (thesis Table 4.1, Table 3.3; docs/design.md,
        "Seed parameters: the front leg").

        Humerus 0.240 m / 0.200 kg / 9.7e-4 kg m^2, radius + foot 0.320 m / 0.180 kg / 1.5e-3 kg m^2,
        COMs at mid-length; drive inertias 4.7e-3 (shoulder) and 9.9e-4 (knee) kg m^2; HT05001 peak
        torque 23.2 N m (the thesis's rounding of 0.334 N m/A x 69.5 A = 23.213 N m, the thermal
        model's figure) direct at the shoulder and through 5.8:1 at the knee (134.56 N m); friction
        0.9; humerus angle -170..-20 deg, knee bend 10..117 deg (elbow behind the leg line).
        """
        return cls(
            [
                Link("humerus", 0.240, 0.120, 0.200, 9.7e-4),
                Link("radius", 0.320, 0.160, 0.180, 1.5e-3),
            ],
            drive_inertia=(4.7e-3, 9.9e-4),
            torque_limits=(23.2, 23.2 * 5.8),
            joint_limits=(
                (math.radians(-170.0), math.radians(-20.0)),
                (math.radians(10.0), math.radians(117.0)),
            ),
            friction=0.9,
            knee_direction=1,
            name="front",
        )

    @classmethod
    def rear(cls) -> Leg:
        """The rear leg (thesis 3.3.2, Table 3.4) with documented assumed link lengths.

        Table 3.4 gives a maximum leg length of 500 mm, a minimum of 232 mm, 150 deg of hip and 85 deg
        of knee motion, 134 N m at both joints (HT05001 through 5.8:1) and 3.60 kg in all, but no
        link lengths. We assume femur 0.200 m, tibia 0.246 m, metatarsal 0.095 m: the four-bar keeps
        the metatarsal parallel to the femur (``q3 = -q2``), so the foot sees an equivalent two-link
        leg of 0.295 m and 0.246 m, which spans 500 mm at a 45 deg knee bend and 232 mm at 130 deg
        (85 deg of motion, as in the table). Link masses (0.25, 0.15, 0.10 kg) and inertias
        (slender rods, m l^2 / 12) are assumptions; drive inertia 9.9e-4 kg m^2 at both geared
        joints (the front knee's value); the knee lies ahead of the hip-foot line.
        """
        femur, tibia, meta = 0.200, 0.246, 0.095
        return cls(
            [
                Link("femur", femur, femur / 2, 0.25, 0.25 * femur**2 / 12),
                Link("tibia", tibia, tibia / 2, 0.15, 0.15 * tibia**2 / 12),
                Link("metatarsal", meta, meta / 2, 0.10, 0.10 * meta**2 / 12),
            ],
            coupling=[[1.0, 0.0], [0.0, 1.0], [0.0, -1.0]],
            drive_inertia=(9.9e-4, 9.9e-4),
            torque_limits=(23.2 * 5.8, 23.2 * 5.8),
            joint_limits=(
                (math.radians(-160.0), math.radians(-10.0)),
                (math.radians(-130.0), math.radians(-45.0)),
            ),
            friction=0.9,
            knee_direction=-1,
            name="rear",
        )

    # ------------------------------------------------------------- utilities
    @property
    def n_links(self) -> int:
        """Number of links (joint coordinates ``q``)."""
        return len(self.links)

    @property
    def C(self) -> FloatArray:
        """Coupling matrix ``C`` (``q = C u``)."""
        return np.array(self.coupling, dtype=float)

    @property
    def mass(self) -> float:
        """Total mass of the leg [kg]."""
        return float(sum(link.mass for link in self.links))

    def replace(self, **changes: Any) -> Leg:
        """A copy with some parameters changed (``links``, ``torque_limits``, ``friction``, ...)."""
        kw: dict[str, Any] = {
            "links": self.links,
            "drive_inertia": self.drive_inertia,
            "torque_limits": self.torque_limits,
            "joint_limits": self.joint_limits,
            "coupling": self.coupling,
            "friction": self.friction,
            "knee_direction": self.knee_direction,
            "singularity_tol": self.singularity_tol,
            "name": self.name,
        }
        unknown = set(changes) - set(kw)
        if unknown:
            raise TypeError(f"unknown Leg parameters: {sorted(unknown)}")
        kw.update(changes)
        links = kw.pop("links")
        return Leg(links, **kw)

    def to_dict(self) -> dict[str, Any]:
        """All parameters as plain JSON-able values (stored in table files)."""
        return {
            "name": self.name,
            "links": [
                {
                    "name": lk.name,
                    "length": lk.length,
                    "com": lk.com,
                    "mass": lk.mass,
                    "inertia": lk.inertia,
                    "joint": lk.joint,
                    "axis_angle": lk.axis_angle,
                }
                for lk in self.links
            ],
            "coupling": [list(r) for r in self.coupling],
            "drive_inertia": list(self.drive_inertia),
            "torque_limits": list(self.torque_limits),
            "joint_limits": [list(p) for p in self.joint_limits],
            "friction": self.friction,
            "knee_direction": self.knee_direction,
            "singularity_tol": self.singularity_tol,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Leg:
        """Inverse of :meth:`to_dict`."""
        try:
            links = [Link(**lk) for lk in d["links"]]
            return cls(
                links,
                coupling=d["coupling"],
                drive_inertia=d["drive_inertia"],
                torque_limits=d["torque_limits"],
                joint_limits=d["joint_limits"],
                friction=d["friction"],
                knee_direction=d["knee_direction"],
                singularity_tol=d["singularity_tol"],
                name=d["name"],
            )
        except (KeyError, TypeError) as exc:
            raise InvalidLegError(f"incomplete leg description: {exc}") from exc

    def to_json(self) -> bytes:
        """Canonical JSON bytes (sorted keys, no spaces): stable across runs, hashed in tables."""
        cached = self._cache.get("json")
        if cached is None:  # a Leg is immutable: encode once
            cached = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":")).encode()
            self._cache["json"] = cached
        return bytes(cached)

    def sha256(self) -> str:
        """SHA-256 of :meth:`to_json` (hex)."""
        return hashlib.sha256(self.to_json()).hexdigest()

    # Methods implemented in the physics modules, offered on the leg itself (public API).
    def envelope(
        self,
        x: float,
        h: float,
        v: float = 0.0,
        vy: float = 0.0,
        ax: float = 0.0,
        ay: float = 0.0,
        *,
        load_limit: float | None = None,
    ) -> Envelope:
        """SDFE of one state computed directly from the dynamics (thesis 5.2.2).

        Shoulder at ``(x, h)`` relative to the foot, velocity ``(v, vy)``, acceleration
        ``(ax, ay)``; ``load_limit`` [N]: the structural load limit along the leg ``u . d <= load_limit``
        (:class:`~strideplan.errors.LoadLimitError` for a bad one). Raises :class:`~strideplan.errors.UnreachableStateError` for a state the leg
        cannot reach within its joint limits (:func:`strideplan.envelope.envelope_of_state`).
        """
        return envelope_of_state(self, x, h, v, vy, ax, ay, load_limit=load_limit)

    def reachable_x(self, h: float) -> tuple[float, float]:
        """The interval of shoulder positions ``x`` the leg reaches at height ``h`` [m]
        (:func:`strideplan.stance.reachable_x`)."""
        return reachable_x(self, h)
