"""A design space: named leg parameters with ranges, sampled on a grid or a low-discrepancy
sequence, and the leg each sample describes.

Every parameter changes one aspect of a *base* leg (the thesis's front or rear leg, or any
:class:`~strideplan.leg.Leg`) through the library's own design variants where they exist
(:func:`~strideplan.studies.lengthen_link`, :func:`~strideplan.studies.add_point_mass`,
:func:`~strideplan.studies.regear_knee`), so a design of the sweep is exactly the leg the studies
would build. The vocabulary (``LINK`` is a link's name, e.g. ``humerus`` or ``radius``):

* ``length.LINK`` [m]: link length; mass kept, COM at the same fraction, inertia scaled by
  ``(L'/L)^2`` (a uniformly stretched link);
* ``mass.LINK`` [kg]: link mass; COM kept, inertia scaled with the mass;
* ``com.LINK`` [m]: COM distance from the proximal joint; inertia about it kept;
* ``point_mass`` [kg]: a point mass on the distal link (the thesis's "+100 g near the foot"), at
  ``point_mass_at`` (a fraction, default 0.9) of its length;
* ``drive_inertia.shoulder``, ``drive_inertia.knee`` [kg m^2]: reflected drive inertias (at the
  base ratios);
* ``gear.knee``: knee gear ratio; the knee torque limit scales with it, its drive inertia with its
  square (the same motor; thesis 4.1);
* ``motor``: a motor of the catalogue (:mod:`strideplan.sweep.motors`): both joints' torque limits become
  ``kt * ratio * peak_current``; its thermal constants drive the gallop temperature metric;
* ``torque_limit.shoulder``, ``torque_limit.knee`` [N m]: torque limits (not with ``motor``);
* ``friction``: foot friction coefficient;
* ``shoulder_height`` [m]: stride height of the metrics (stance length, constraints).

A design that cannot be built (a COM off its link, ...) or whose foot cannot stand under the
shoulder at ``shoulder_height`` within the joint limits (the middle of every stride) is
*invalid*: :func:`build_leg` raises :class:`~strideplan.errors.InvalidDesignError` with the
reason, and the sweep records it.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._core import __version__
from .._extras import require_extra
from ..errors import InvalidDesignError, StrideplanError, SweepConfigError
from ..forcemap import DEFAULT_HEIGHT
from ..leg import Leg, Link
from ..stance import solve_ik
from ..studies import SEED_KNEE_RATIO, add_point_mass, lengthen_link, regear_knee
from ..thermal import MotorThermal
from .motors import MOTORS, motor_to_dict

__all__ = [
    "Design",
    "DesignSpace",
    "Parameter",
    "build_leg",
    "parameter_names",
    "parameter_unit",
]

Value = float | str
Sampling = Literal["grid", "sobol", "halton"]

#: Parameters that take one value for the whole leg (no link name).
_SCALARS = {
    "point_mass": "kg",
    "point_mass_at": "1",
    "drive_inertia.shoulder": "kg m^2",
    "drive_inertia.knee": "kg m^2",
    "gear.knee": "1",
    "torque_limit.shoulder": "N m",
    "torque_limit.knee": "N m",
    "friction": "1",
    "shoulder_height": "m",
}
#: Per-link parameters: ``KIND.LINK``.
_PER_LINK = {"length": "m", "mass": "kg", "com": "m"}


def parameter_names(base: Leg) -> list[str]:
    """Every parameter name a space on ``base`` accepts (``motor`` included)."""
    links = [f"{kind}.{lk.name}" for kind in _PER_LINK for lk in base.links]
    return [*links, *_SCALARS, "motor"]


def parameter_unit(name: str) -> str:
    """A parameter's unit (``"1"`` for a ratio, ``"name"`` for ``motor``)."""
    if name == "motor":
        return "name"
    return _SCALARS.get(name) or _PER_LINK[name.split(".", 1)[0]]


@dataclass(frozen=True)
class Parameter:
    """One design parameter: a continuous range ``[lo, hi]`` or a list of ``values``.

    ``points`` is the number of grid points of a range (grid sampling). ``values`` (numbers, or
    motor names for ``motor``) are taken as given by every sampling; a low-discrepancy sequence
    picks among them uniformly.
    """

    name: str
    lo: float | None = None
    hi: float | None = None
    values: tuple[Value, ...] | None = None
    points: int = 5

    def __post_init__(self) -> None:
        where = f"parameter {self.name!r}"
        if self.values is not None:
            vals = tuple(self.values)
            if not vals:
                raise SweepConfigError(f"{where}: the list of values is empty")
            if self.name == "motor":
                if not all(isinstance(v, str) for v in vals):
                    raise SweepConfigError(f"{where}: motor values must be catalogue names")
            elif not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in vals
            ):
                raise SweepConfigError(f"{where}: values must be finite numbers, got {vals!r}")
            else:
                vals = tuple(float(v) for v in vals)
            if len(set(vals)) != len(vals):
                raise SweepConfigError(f"{where}: values repeat ({vals!r})")
            object.__setattr__(self, "values", vals)
            return
        if self.name == "motor":
            raise SweepConfigError(f"{where}: give motor names as a list of values")
        if self.lo is None or self.hi is None:
            raise SweepConfigError(f"{where}: give a range [lo, hi] or a list of values")
        lo, hi = float(self.lo), float(self.hi)
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise SweepConfigError(f"{where}: the range [{lo}, {hi}] must be finite")
        if not lo < hi:
            what = "empty" if lo == hi else "inverted"
            raise SweepConfigError(
                f"{where}: the range [{lo:g}, {hi:g}] is {what}; give lo < hi "
                "(a single value goes in values = [...])"
            )
        if int(self.points) < 2:
            raise SweepConfigError(f"{where}: a range needs points >= 2, got {self.points}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "points", int(self.points))

    @property
    def unit(self) -> str:
        """The parameter's unit."""
        return parameter_unit(self.name)

    def grid(self) -> tuple[Value, ...]:
        """The values of a grid sweep: the listed values, or ``points`` evenly spaced ones."""
        if self.values is not None:
            return self.values
        assert self.lo is not None
        assert self.hi is not None
        return tuple(float(v) for v in np.linspace(self.lo, self.hi, self.points))

    def at(self, u: float) -> Value:
        """The value at ``u`` in [0, 1) of a low-discrepancy sequence."""
        if self.values is not None:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        assert self.lo is not None
        assert self.hi is not None
        return float(self.lo + u * (self.hi - self.lo))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description."""
        if self.values is not None:
            return {"values": list(self.values)}
        return {"range": [self.lo, self.hi], "points": self.points}


@dataclass(frozen=True)
class Design:
    """One point of a design space: the base leg's name and hash and the parameter values."""

    base: str
    base_sha256: str
    params: tuple[tuple[str, Value], ...]
    hash: str = field(init=False)

    def __post_init__(self) -> None:
        text = json.dumps(
            {
                "base": self.base_sha256,
                "params": [[k, v] for k, v in self.params],
                "strideplan": __version__,
            },
            sort_keys=True,
            separators=(",", ":"),
        )
        object.__setattr__(self, "hash", hashlib.sha256(text.encode()).hexdigest()[:32])

    @property
    def values(self) -> dict[str, Value]:
        """The parameter values by name."""
        return dict(self.params)


class DesignSpace:
    """Named parameters around a base leg, with their ranges, and the motor catalogue.

    ``motors`` adds to (or replaces entries of) the built-in catalogue :data:`.motors.MOTORS`.
    Unknown parameter names, ``motor`` together with a torque limit, and motors missing from the
    catalogue raise :class:`~strideplan.errors.SweepConfigError` naming the parameter.
    """

    def __init__(
        self,
        parameters: Sequence[Parameter],
        *,
        base: Leg | None = None,
        base_name: str | None = None,
        motors: Mapping[str, MotorThermal] | None = None,
    ) -> None:
        self.base = Leg.front() if base is None else base
        self.base_name = base_name or self.base.name
        self.motors = dict(MOTORS) | dict(motors or {})
        self.parameters = tuple(parameters)
        known = parameter_names(self.base)
        names = [p.name for p in self.parameters]
        for name in names:
            if name not in known:
                links = ", ".join(lk.name for lk in self.base.links)
                raise SweepConfigError(
                    f"unknown parameter {name!r}; the {self.base_name} leg's parameters are "
                    f"{', '.join(known)} (links: {links})"
                )
        if len(set(names)) != len(names):
            raise SweepConfigError(f"a parameter is given twice: {names}")
        if "motor" in names:
            for clash in ("torque_limit.shoulder", "torque_limit.knee"):
                if clash in names:
                    raise SweepConfigError(
                        f"parameter {clash!r}: the motor sets the torque limits; give one or other"
                    )
            for p in self.parameters:
                if p.name == "motor":
                    for m in p.values or ():
                        if m not in self.motors:
                            raise SweepConfigError(
                                f"parameter 'motor': unknown motor {m!r}; the catalogue has "
                                f"{', '.join(sorted(self.motors))} (add one under [motors])"
                            )

    @property
    def names(self) -> list[str]:
        """The parameter names, in order."""
        return [p.name for p in self.parameters]

    def design(self, values: Mapping[str, Value]) -> Design:
        """The design with these parameter values (every parameter of the space, in order)."""
        missing = [n for n in self.names if n not in values]
        extra = [n for n in values if n not in self.names]
        if missing or extra:
            raise SweepConfigError(
                f"a design needs exactly the space's parameters {self.names}; "
                f"missing {missing}, unknown {extra}"
            )
        params = tuple((n, values[n] if n == "motor" else float(values[n])) for n in self.names)
        return Design(self.base_name, self.base.sha256(), params)

    def grid(self) -> list[Design]:
        """Every combination of the parameters' grid values (row-major in the given order)."""
        axes = [p.grid() for p in self.parameters]
        return [
            self.design(dict(zip(self.names, c, strict=True))) for c in itertools.product(*axes)
        ]

    def sample(self, n: int, method: Sampling = "sobol", *, seed: int = 0) -> list[Design]:
        """``n`` designs from a scrambled low-discrepancy sequence (``scipy.stats.qmc``:
        ``"sobol"`` or ``"halton"``), or the full grid for ``"grid"`` (``n`` ignored)."""
        if method == "grid":
            return self.grid()
        if int(n) < 1:
            raise SweepConfigError(f"n must be >= 1 designs, got {n}")
        if not self.parameters:
            return [self.design({})]
        require_extra(
            "sweep",
            "scipy",
            needed_by="DesignSpace.sample's Sobol and Halton sequences (method='grid': none)",
        )
        from scipy.stats import qmc

        d = len(self.parameters)
        if method == "sobol":
            # Powers of two keep the sequence's balance; the first n points of 2^m are used.
            m = max(0, math.ceil(math.log2(int(n))))
            u = qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)[: int(n)]
        elif method == "halton":
            u = qmc.Halton(d, scramble=True, seed=seed).random(int(n))
        else:
            raise SweepConfigError(f"sampling must be 'grid', 'sobol' or 'halton', got {method!r}")
        return [
            self.design({p.name: p.at(float(x)) for p, x in zip(self.parameters, row, strict=True)})
            for row in u
        ]

    def __iter__(self) -> Iterator[Parameter]:
        return iter(self.parameters)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description (stored beside the results)."""
        return {
            "base": self.base_name,
            "base_leg": self.base.to_dict(),
            "names": self.names,
            "parameters": {p.name: p.to_dict() for p in self.parameters},
            "motors": {k: motor_to_dict(m) for k, m in sorted(self.motors.items())},
        }


def base_ratios(leg: Leg) -> tuple[float, float]:
    """Gear ratios of a base leg's shoulder and knee: the front leg's shoulder is direct drive,
    every other geared joint of the presets has the knee's 5.8:1 planetary (thesis 3.2, 3.3.2)."""
    shoulder = 1.0 if leg.name == "front" else SEED_KNEE_RATIO
    return shoulder, SEED_KNEE_RATIO


def _link_index(leg: Leg, name: str) -> int:
    for i, lk in enumerate(leg.links):
        if lk.name == name:
            return i
    raise SweepConfigError(f"the leg has no link {name!r}")


def build_leg(space: DesignSpace, design: Design) -> tuple[Leg, MotorThermal, float]:
    """The leg a design describes, its motor and its stride height [m].

    Raises :class:`~strideplan.errors.InvalidDesignError` (with the reason) for a design that
    cannot be built, or whose foot cannot stand under the shoulder at ``shoulder_height`` within
    the joint limits (the middle of every stride).
    """
    v = design.values
    leg = space.base
    motor = space.motors[str(v.get("motor", "HT05001"))]
    height = float(v.get("shoulder_height", DEFAULT_HEIGHT))
    try:
        for i, lk in enumerate(space.base.links):
            if f"length.{lk.name}" in v:
                leg = lengthen_link(leg, i, float(v[f"length.{lk.name}"]) - lk.length)
        links = list(leg.links)
        for i, lk in enumerate(links):
            m, com = v.get(f"mass.{lk.name}"), v.get(f"com.{lk.name}")
            if m is None and com is None:
                continue
            mass = lk.mass if m is None else float(m)
            inertia = lk.inertia * mass / lk.mass if lk.mass > 0 else lk.inertia
            c = lk.com if com is None else float(com)
            links[i] = Link(lk.name, lk.length, c, mass, inertia, lk.joint, lk.axis_angle)
        if links != list(leg.links):
            leg = leg.replace(links=links)
        if float(v.get("point_mass", 0.0)) > 0.0:
            at = float(v.get("point_mass_at", 0.9)) * leg.links[-1].length
            leg = add_point_mass(leg, float(v["point_mass"]), at=at)
        ratio_s, ratio_k = base_ratios(space.base)
        d1, d2 = leg.drive_inertia
        if "drive_inertia.shoulder" in v or "drive_inertia.knee" in v:
            leg = leg.replace(
                drive_inertia=(
                    float(v.get("drive_inertia.shoulder", d1)),
                    float(v.get("drive_inertia.knee", d2)),
                )
            )
        if "gear.knee" in v:
            ratio_k = float(v["gear.knee"])
            leg = regear_knee(leg, ratio_k)
        ts, tk = leg.torque_limits
        if "motor" in v:
            ts = tk = motor.kt * motor.peak_current
            ts, tk = ts * ratio_s, tk * ratio_k
        leg = leg.replace(
            torque_limits=(
                float(v.get("torque_limit.shoulder", ts)),
                float(v.get("torque_limit.knee", tk)),
            ),
            friction=float(v.get("friction", leg.friction)),
            name=f"{space.base_name} {design.hash[:8]}",
        )
        _, ok = solve_ik(leg, 0.0, height)
    except StrideplanError as exc:
        raise InvalidDesignError(str(exc)) from exc
    if not ok[0]:
        raise InvalidDesignError(
            f"no stride at shoulder height {height:g} m: the foot cannot stand under the "
            "shoulder within the joint limits"
        )
    return leg, motor, height
