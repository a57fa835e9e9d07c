"""Stride force profiles: the body force one leg is asked to deliver over its stance.

The shapes are those of the thesis's profile designer (Appendix B, ``profDesign``, line ~1334),
written in normalised stance time ``tau = t / t_s`` (``0 <= tau <= 1``):

* vertical, a parabola of unit mean: ``F_y = Fy_mean * p(tau)``, ``p(tau) = 6 tau (1 - tau)``,
  so ``F_y = 4 F_peak tau (1 - tau)`` with ``F_peak = 1.5 Fy_mean`` and the vertical impulse
  ``Fy_mean t_s = (2/3) F_peak t_s``;
* fore-aft, a cubic of zero mean plus an asymmetry term:
  ``F_x = A c(tau) + Fx_mean p(tau)``, ``c(tau) = -12 tau^3 + 18 tau^2 - 6 tau
  = -6 tau (1 - tau) (1 - 2 tau)``. ``c`` brakes in the first half and propels in the second with
  equal impulses (its extremes are ``-+1/sqrt(3)`` at ``tau = 1/2 -+ 1/(2 sqrt(3))``); the
  asymmetry term (``profDesign``'s ``u5``) sets the net fore-aft impulse ``Fx_mean t_s``.

Both start and end at zero force. Forces are body forces (docs/design.md, "Conventions": the force
the leg applies to the body at the shoulder; ``x`` forward, ``y`` up), so a braking-then-propulsion
stride has ``F_x < 0`` first.

Sizing from the gait uses the thesis's impulse balance (eq. 1.1 and 1.2, section 1.2.4): over a
stride of period ``T = 1/f`` gravity takes ``m g T`` of vertical momentum and drag
``0.5 rho C_D A v^2 T`` of forward momentum; the legs give it back over a summed contact time
``B T``, where ``B`` (the combined duty factor, the sum of the legs' duty factors, i.e. the mean
number of legs in stance) gives the mean force of one leg while it is in stance::

    Fy_mean = m g / B                          (eq. 1.1)
    Fx_mean = 0.5 rho v^2 C_D A / B            (eq. 1.2)

:class:`MpcGait` is such a gait for one leg of a four-legged runner (the studies' default
stride): its :meth:`MpcGait.profile` is the nominal demand at a speed on a table's grid.

Samples are taken every ``dt`` from touchdown to lift-off, ``t_j = j dt`` (``j = 0 .. s-1``,
``(s - 1) dt = t_s``), the grid ``Planner.plan`` expects when ``dt = dx / v`` for a table whose
positions are ``dx`` apart (docs/design.md, "Planning").
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .chain import GRAVITY
from .errors import NonFiniteError, ProfileError, ShapeError, as_finite, as_positive
from .summary import summary_repr

__all__ = [
    "DEFAULT_SAMPLES",
    "FORE_AFT_RATIO",
    "MpcGait",
    "ProfileError",
    "StrideProfile",
    "TableSampling",
    "cubic_fore_aft",
    "for_table",
    "from_gait",
    "parabolic_vertical",
    "read_forces",
]

#: Number of samples when neither ``n_samples`` nor ``dt`` is given (``profDesign``: 20 steps).
DEFAULT_SAMPLES = 21
#: Default ratio of the fore-aft cubic's amplitude ``A`` to the mean vertical force
#: (``profDesign``: ``u4 / u3 = 75 / 250``).
FORE_AFT_RATIO = 0.3
_CUBIC_PEAK = 1.0 / math.sqrt(3.0)  # max |c(tau)|
_CUBIC_BRAKING = 3.0 / 16.0  # integral of -c over the braking half, tau in [0, 1/2]


def _unit_parabola(tau: NDArray[np.float64]) -> NDArray[np.float64]:
    return 6.0 * tau * (1.0 - tau)


def _unit_cubic(tau: NDArray[np.float64]) -> NDArray[np.float64]:
    return -6.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)


def _grid(stance_time: float, n_samples: int | None, dt: float | None) -> tuple[int, float]:
    """Sample count and spacing for a stance of ``stance_time`` (samples at both ends)."""
    if n_samples is not None and dt is not None:
        raise ProfileError("give n_samples or dt, not both")
    if dt is None:
        n = DEFAULT_SAMPLES if n_samples is None else n_samples
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
            raise ProfileError(f"n_samples must be an integer >= 2, got {n_samples!r}")
        return int(n), stance_time / (int(n) - 1)
    step = as_positive(dt, "dt", ProfileError)
    ratio = stance_time / step
    steps = round(ratio)
    if steps < 1 or abs(ratio - steps) > 1e-9 * max(1.0, ratio):
        raise ProfileError(
            f"stance_time={stance_time!r} s is not a whole number of dt={step!r} s steps "
            f"({ratio:.9g}); snap it with for_table(table_dx, velocity, stance_time=...) or "
            "StrideProfile.for_table(...)"
        )
    return steps + 1, step


@dataclass(frozen=True)
class TableSampling:
    """A stance snapped to a table's grid: ``n_samples`` samples ``dt = dx / v`` apart.

    ``stance_time = (n_samples - 1) dt`` and ``stance_length = v stance_time`` (the shoulder
    travel over the stance, a whole number of table steps).
    """

    n_samples: int
    dt: float
    stance_time: float
    stance_length: float


def for_table(
    table_dx: float,
    velocity: float,
    *,
    stance_length: float | None = None,
    stance_time: float | None = None,
) -> TableSampling:
    """Snap a stance (given by its length or its duration) to a table's x spacing.

    The samples must fall on the table's positions (docs/design.md, "Planning": sample ``j`` at
    ``x_{k+j}``), so ``dt = table_dx / velocity`` and the stance covers a whole number of steps,
    the one nearest the request (at least one).
    """
    dx = as_positive(table_dx, "table_dx", ProfileError)
    v = as_positive(velocity, "velocity", ProfileError)
    if (stance_length is None) == (stance_time is None):
        raise ProfileError("give exactly one of stance_length and stance_time")
    length = (
        as_positive(stance_length, "stance_length", ProfileError)
        if stance_length is not None
        else v * as_positive(stance_time, "stance_time", ProfileError)
    )
    steps = max(1, round(length / dx))
    dt = dx / v
    return TableSampling(
        n_samples=steps + 1, dt=dt, stance_time=steps * dt, stance_length=steps * dx
    )


def _as_samples(name: str, values: ArrayLike, n: int) -> NDArray[np.float64]:
    try:
        arr = np.array(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name} must be a real ({n}, 2) array") from exc
    if arr.shape != (n, 2):
        raise ShapeError(f"{name} must have shape ({n}, 2) (one row per sample), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name} holds NaN or infinity")
    return arr


def _readonly(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False, repr=False)
class StrideProfile:
    """A sampled stance force profile (body forces, N) and, when known, its analytic form.

    Attributes:
        t: sample times from touchdown, shape ``(s,)``, ``t_j = j dt``.
        forces: demanded body force samples ``(F_x, F_y)``, shape ``(s, 2)``: what
            ``Planner.plan(forces, height=, velocity=)`` takes.
        stance_time: ``t_s = (s - 1) dt`` [s].
        dt: sample spacing [s].
        vertical_mean, fore_aft_amplitude, fore_aft_mean: the analytic foot-force profile
            ``F_y = Fy_mean p(tau)``, ``F_x = A c(tau) + Fx_mean p(tau)`` (module docstring);
            ``None`` for a profile built from arbitrary samples.
        offset: the ``(s, 2)`` array added by :meth:`relative_to` (``F_zf``), else ``None``.

    Build one with :func:`parabolic_vertical`, :func:`cubic_fore_aft` (add them with ``+``) or
    :func:`from_gait`; the constructor itself accepts any samples.
    """

    t: NDArray[np.float64]
    forces: NDArray[np.float64]
    stance_time: float
    dt: float
    vertical_mean: float | None = None
    fore_aft_amplitude: float | None = None
    fore_aft_mean: float | None = None
    offset: NDArray[np.float64] | None = None

    def __repr__(self) -> str:
        return summary_repr(self, n_samples=self.n_samples, peak_vertical=self.peak_vertical)

    def __post_init__(self) -> None:
        t = np.array(self.t, dtype=np.float64)
        if t.ndim != 1 or t.size < 2:
            raise ShapeError(f"t must be a 1-D array of at least 2 times, got shape {t.shape}")
        n = t.size
        forces = _as_samples("forces", self.forces, n)
        ts = as_positive(self.stance_time, "stance_time", ProfileError)
        dt = as_positive(self.dt, "dt", ProfileError)
        if not np.all(np.isfinite(t)):
            raise NonFiniteError("t holds NaN or infinity")
        if not np.allclose(t, dt * np.arange(n), rtol=0.0, atol=1e-9 * max(ts, 1.0)):
            raise ProfileError("t must be the uniform grid j * dt starting at touchdown (t=0)")
        if abs((n - 1) * dt - ts) > 1e-9 * max(ts, 1.0):
            raise ProfileError(
                f"stance_time={ts!r} must equal (len(t) - 1) * dt = {(n - 1) * dt!r}"
            )
        coeffs = (self.vertical_mean, self.fore_aft_amplitude, self.fore_aft_mean)
        if any(c is not None for c in coeffs):
            if any(c is None for c in coeffs):
                raise ProfileError(
                    "give all of vertical_mean, fore_aft_amplitude, fore_aft_mean, or none"
                )
            for name, c in zip(
                ("vertical_mean", "fore_aft_amplitude", "fore_aft_mean"), coeffs, strict=True
            ):
                object.__setattr__(self, name, as_finite(c, name, ProfileError))
        offset = None if self.offset is None else _readonly(_as_samples("offset", self.offset, n))
        object.__setattr__(self, "t", _readonly(t))
        object.__setattr__(self, "forces", _readonly(forces))
        object.__setattr__(self, "stance_time", ts)
        object.__setattr__(self, "dt", dt)
        object.__setattr__(self, "offset", offset)

    # -- construction helpers -------------------------------------------------------------
    @classmethod
    def _analytic(
        cls,
        stance_time: float,
        n_samples: int | None,
        dt: float | None,
        vertical_mean: float,
        fore_aft_amplitude: float,
        fore_aft_mean: float,
    ) -> StrideProfile:
        ts = as_positive(stance_time, "stance_time", ProfileError)
        n, step = _grid(ts, n_samples, dt)
        t = step * np.arange(n, dtype=np.float64)
        forces = _evaluate(t / ts, vertical_mean, fore_aft_amplitude, fore_aft_mean)
        return cls(t, forces, ts, step, vertical_mean, fore_aft_amplitude, fore_aft_mean)

    @property
    def is_analytic(self) -> bool:
        """Whether the profile carries its analytic form (so it can be resampled exactly)."""
        return self.vertical_mean is not None

    @property
    def n_samples(self) -> int:
        """Number of samples ``s``."""
        return int(self.t.size)

    @property
    def foot_forces(self) -> NDArray[np.float64]:
        """``forces`` without the :meth:`relative_to` offset: the part due to the foot force."""
        if self.offset is None:
            return self.forces
        return _readonly(self.forces - self.offset)

    @property
    def peak_vertical(self) -> float:
        """Largest vertical foot force (analytic ``1.5 Fy_mean`` when known) [N]."""
        if self.vertical_mean is not None:
            return 1.5 * self.vertical_mean
        return float(np.max(self.foot_forces[:, 1]))

    @property
    def impulse(self) -> NDArray[np.float64]:
        """Foot-force impulse ``(J_x, J_y)`` over the stance [N s]: exact for an analytic
        profile (``(Fx_mean, Fy_mean) t_s``), the trapezoid rule otherwise."""
        if self.is_analytic:
            means: NDArray[np.float64] = np.array([self.fore_aft_mean, self.vertical_mean])
            return means * self.stance_time
        f = self.foot_forces
        out: NDArray[np.float64] = np.asarray(
            self.dt * (f[1:] + f[:-1]).sum(axis=0) / 2.0, dtype=np.float64
        )
        return out

    def evaluate(self, t: ArrayLike) -> NDArray[np.float64]:
        """Analytic foot-force profile at times ``t`` since touchdown, shape ``t.shape + (2,)``;
        zero outside ``[0, stance_time]``."""
        if not self.is_analytic:
            raise ProfileError("this profile was built from samples and has no analytic form")
        tt = np.asarray(t, dtype=np.float64)
        tau = tt / self.stance_time
        out = _evaluate(
            np.clip(tau, 0.0, 1.0),
            self.vertical_mean,  # type: ignore[arg-type]
            self.fore_aft_amplitude,  # type: ignore[arg-type]
            self.fore_aft_mean,  # type: ignore[arg-type]
        )
        out[(tau < 0.0) | (tau > 1.0)] = 0.0
        return out

    def resample(self, n_samples: int | None = None, *, dt: float | None = None) -> StrideProfile:
        """The same stance on another grid (``n_samples`` samples, or a ``dt`` dividing
        ``stance_time``). Exact for analytic profiles, linear interpolation otherwise. A profile
        made by :meth:`relative_to` cannot be resampled: ``F_zf`` depends on the leg's state, so
        resample the foot profile and add the new ``F_zf`` samples."""
        if self.offset is not None:
            raise ProfileError(
                "a profile relative to F_zf cannot be resampled; resample the foot-force profile "
                "and call relative_to() with F_zf at the new samples"
            )
        if n_samples is None and dt is None:
            return self
        if self.is_analytic:
            return StrideProfile._analytic(
                self.stance_time,
                n_samples,
                dt,
                self.vertical_mean,  # type: ignore[arg-type]
                self.fore_aft_amplitude,  # type: ignore[arg-type]
                self.fore_aft_mean,  # type: ignore[arg-type]
            )
        n, step = _grid(self.stance_time, n_samples, dt)
        t = step * np.arange(n, dtype=np.float64)
        forces = np.column_stack([np.interp(t, self.t, self.forces[:, i]) for i in range(2)])
        return StrideProfile(t, forces, self.stance_time, step)

    def sample(
        self, n_samples: int | None = None, *, dt: float | None = None
    ) -> NDArray[np.float64]:
        """The ``(s, 2)`` force array for ``Planner.plan`` (a copy), optionally on a new grid
        (see :meth:`resample`)."""
        return np.array(self.resample(n_samples, dt=dt).forces)

    def for_table(self, table_dx: float, velocity: float) -> StrideProfile:
        """This profile on a table's grid: ``dt = table_dx / velocity``, the stance time snapped
        to the nearest whole number of steps (:func:`for_table`), the impulses kept (so the
        mean forces scale by ``old / new`` stance time and weight support stays exact)."""
        if not self.is_analytic or self.offset is not None:
            raise ProfileError("for_table() needs an analytic profile without an F_zf offset")
        grid = for_table(table_dx, velocity, stance_time=self.stance_time)
        scale = self.stance_time / grid.stance_time
        return StrideProfile._analytic(
            grid.stance_time,
            None,
            grid.dt,
            self.vertical_mean * scale,  # type: ignore[operator]
            self.fore_aft_amplitude * scale,  # type: ignore[operator]
            self.fore_aft_mean * scale,  # type: ignore[operator]
        )

    def relative_to(self, F_zf: ArrayLike) -> StrideProfile:
        """The demanded body force ``F_zf + foot profile``.

        A leg with mass cannot deliver zero body force at touchdown at speed: the body force with
        zero foot force, ``F_zf`` (from ``leg.envelope(...)`` or a table, one row per sample), is
        what moving the leg alone costs. Adding the foot-force profile to it makes the foot force
        ``F - F_zf`` follow the profile, starting and ending at zero. ``F_zf`` must have shape
        ``(s, 2)``; it replaces any earlier offset.
        """
        offset = _as_samples("F_zf", F_zf, self.n_samples)
        return StrideProfile(
            self.t,
            self.foot_forces + offset,
            self.stance_time,
            self.dt,
            self.vertical_mean,
            self.fore_aft_amplitude,
            self.fore_aft_mean,
            offset,
        )

    def __add__(self, other: Any) -> StrideProfile:
        """Sum of two profiles on the same grid (e.g. vertical + fore-aft)."""
        if not isinstance(other, StrideProfile):
            return NotImplemented
        if other.n_samples != self.n_samples or not math.isclose(
            other.stance_time, self.stance_time, rel_tol=1e-12
        ):
            raise ProfileError(
                "profiles to add must share the grid: same stance_time and number of samples"
            )
        coeffs: list[float | None] = [None, None, None]
        if self.is_analytic and other.is_analytic:
            coeffs = [
                self.vertical_mean + other.vertical_mean,  # type: ignore[operator]
                self.fore_aft_amplitude + other.fore_aft_amplitude,  # type: ignore[operator]
                self.fore_aft_mean + other.fore_aft_mean,  # type: ignore[operator]
            ]
        offsets = [o for o in (self.offset, other.offset) if o is not None]
        offset = None if not offsets else np.sum(offsets, axis=0)
        if offset is not None and not (self.is_analytic and other.is_analytic):
            coeffs = [None, None, None]
        return StrideProfile(
            self.t,
            self.forces + other.forces,
            self.stance_time,
            self.dt,
            vertical_mean=coeffs[0],
            fore_aft_amplitude=coeffs[1],
            fore_aft_mean=coeffs[2],
            offset=offset,
        )


def _evaluate(
    tau: NDArray[np.float64], vertical_mean: float, amplitude: float, fore_aft_mean: float
) -> NDArray[np.float64]:
    p = _unit_parabola(tau)
    out = np.empty((*np.shape(tau), 2))
    out[..., 0] = amplitude * _unit_cubic(tau) + fore_aft_mean * p
    out[..., 1] = vertical_mean * p
    # The analytic form is exactly zero at both ends; keep the samples so despite rounding.
    out[(tau == 0.0) | (tau == 1.0)] = 0.0
    return out


def _mean_from(
    name: str, peak: float | None, impulse: float | None, stance_time: float, peak_per_mean: float
) -> float:
    if (peak is None) == (impulse is None):
        raise ProfileError(f"give exactly one of {name} peak and impulse")
    if peak is not None:
        return as_positive(peak, "peak", ProfileError, allow_zero=True) / peak_per_mean
    return as_positive(impulse, "impulse", ProfileError, allow_zero=True) / stance_time


def parabolic_vertical(
    *,
    stance_time: float,
    peak: float | None = None,
    impulse: float | None = None,
    n_samples: int | None = None,
    dt: float | None = None,
) -> StrideProfile:
    """Vertical body force ``F_y(t) = 4 F_peak (t/t_s)(1 - t/t_s)``, ``F_x = 0``.

    Set by its ``peak`` [N] or its ``impulse`` [N s] (``impulse = (2/3) peak stance_time``, the
    vertical impulse estimate of docs/design.md, "Stride profiles"; ``profDesign``'s ``f1y``).
    Sampled at ``n_samples`` points (default 21) or every ``dt`` (which must divide ``stance_time``;
    see :func:`for_table`).
    """
    ts = as_positive(stance_time, "stance_time", ProfileError)
    mean = _mean_from("vertical", peak, impulse, ts, 1.5)
    return StrideProfile._analytic(ts, n_samples, dt, mean, 0.0, 0.0)


def cubic_fore_aft(
    *,
    stance_time: float,
    peak: float | None = None,
    braking_impulse: float | None = None,
    impulse: float | None = None,
    mean: float | None = None,
    n_samples: int | None = None,
    dt: float | None = None,
) -> StrideProfile:
    """Fore-aft body force: braking then propulsion, ``F_x = A c(tau) + Fx_mean p(tau)``.

    The zero-impulse cubic ``c`` (``profDesign``'s ``f1x_nom``) is set by ``peak``, its braking
    (= propulsive) peak ``A / sqrt(3)`` [N], or by ``braking_impulse``, the impulse of its braking
    half ``(3/16) A t_s`` [N s] (one of them; neither means no cubic). The asymmetry term
    (``profDesign``'s ``u5``) adds the net fore-aft ``impulse`` [N s], e.g. the drag impulse
    (or give ``mean = impulse / stance_time`` [N]; default 0). ``F_y = 0``.
    """
    ts = as_positive(stance_time, "stance_time", ProfileError)
    if peak is not None and braking_impulse is not None:
        raise ProfileError("give peak or braking_impulse, not both")
    if peak is not None:
        amplitude = as_positive(peak, "peak", ProfileError, allow_zero=True) / _CUBIC_PEAK
    elif braking_impulse is not None:
        amplitude = as_positive(
            braking_impulse, "braking_impulse", ProfileError, allow_zero=True
        ) / (_CUBIC_BRAKING * ts)
    else:
        amplitude = 0.0
    if impulse is not None and mean is not None:
        raise ProfileError("give impulse or mean, not both")
    fx_mean = (
        as_finite(impulse, "impulse", ProfileError) / ts
        if impulse is not None
        else (as_finite(mean, "mean", ProfileError) if mean is not None else 0.0)
    )
    return StrideProfile._analytic(ts, n_samples, dt, 0.0, amplitude, fx_mean)


def from_gait(
    body_mass: float,
    legs_in_stance: float,
    duty_factor: float,
    stride_frequency: float,
    *,
    speed: float = 0.0,
    drag: tuple[float, float, float] | None = None,
    fore_aft_ratio: float = FORE_AFT_RATIO,
    gravity: float = GRAVITY,
    n_samples: int | None = None,
    dt: float | None = None,
    table_dx: float | None = None,
) -> StrideProfile:
    """Profile of one leg sized from the gait by the impulse balance of eq. 1.1/1.2.

    Args:
        body_mass: total mass ``m`` [kg].
        legs_in_stance: ``B``, the mean number of legs in stance over the stride = the combined
            duty factor (the sum of all legs' duty factors; thesis 1.2.4). ``B / duty_factor``
            stance phases of this shape share the stride's impulse.
        duty_factor: this leg's ``beta`` in (0, 1): stance time ``t_s = beta / f``.
        stride_frequency: ``f`` [Hz]; stride period ``T = 1 / f``.
        speed: forward speed ``v`` [m/s] (for drag, and for ``table_dx``).
        drag: ``(rho [kg/m^3], C_D, A [m^2])``; ``None`` for no drag.
        fore_aft_ratio: braking/propulsion cubic amplitude as a fraction of the mean vertical
            force (``profDesign``'s 75/250 = 0.3 by default); 0 for none.
        gravity: ``g`` [m/s^2].
        n_samples, dt: sampling (see :func:`parabolic_vertical`).
        table_dx: snap to a table's grid instead: ``dt = table_dx / speed`` and the stance time
            rounded to whole steps, impulses kept (:meth:`StrideProfile.for_table`).

    Mean forces while in stance (thesis eq. 1.1, 1.2)::

        Fy_mean = m g / B,   Fx_mean = 0.5 rho v^2 C_D A / B

    so the vertical impulse of all ``B / beta`` stance phases is ``m g T`` (weight support) and the
    net fore-aft one is ``0.5 rho C_D A v^2 T`` (drag). Peaks: ``F_y,peak = 1.5 Fy_mean``; the
    cubic amplitude is ``fore_aft_ratio * Fy_mean``.
    """
    m = as_positive(body_mass, "body_mass", ProfileError)
    b_total = as_positive(legs_in_stance, "legs_in_stance", ProfileError)
    beta = as_finite(duty_factor, "duty_factor", ProfileError)
    if not 0.0 < beta < 1.0:
        raise ProfileError(f"duty_factor must be in (0, 1), got {beta!r}")
    if b_total < beta:
        raise ProfileError(
            f"legs_in_stance (combined duty factor, {b_total!r}) cannot be less than this leg's "
            f"duty_factor ({beta!r})"
        )
    f = as_positive(stride_frequency, "stride_frequency", ProfileError)
    v = as_positive(speed, "speed", ProfileError, allow_zero=True)
    ratio = as_positive(fore_aft_ratio, "fore_aft_ratio", ProfileError, allow_zero=True)
    g = as_positive(gravity, "gravity", ProfileError)
    drag_force = 0.0
    if drag is not None:
        try:
            rho, cd, area = drag
        except (TypeError, ValueError) as exc:
            raise ProfileError("drag must be a (rho, C_D, A) triple") from exc
        drag_force = (
            0.5
            * as_positive(rho, "drag rho", ProfileError, allow_zero=True)
            * as_positive(cd, "drag C_D", ProfileError, allow_zero=True)
            * as_positive(area, "drag A", ProfileError, allow_zero=True)
            * v**2
        )
    fy_mean = m * g / b_total  # eq. 1.1
    fx_mean = drag_force / b_total  # eq. 1.2
    ts = beta / f
    if table_dx is not None:
        if n_samples is not None or dt is not None:
            raise ProfileError("give table_dx or n_samples/dt, not both")
        if v <= 0.0:
            raise ProfileError("table_dx needs a positive speed (dt = table_dx / speed)")
        prof = StrideProfile._analytic(ts, 2, None, fy_mean, ratio * fy_mean, fx_mean)
        return prof.for_table(table_dx, v)
    return StrideProfile._analytic(ts, n_samples, dt, fy_mean, ratio * fy_mean, fx_mean)


@dataclass(frozen=True)
class MpcGait:
    """A gait's stance for one leg of an ``legs``-legged runner (thesis 1.2.4, eq. 1.1): the
    stride of the MPC, top-speed, supply-voltage and sweep studies.

    The stance covers ``stance_length`` [m] of shoulder travel (fixed by the leg's geometry), so
    at speed ``v`` it lasts ``t_s = L / v`` and the duty factor is ``beta = f t_s``; the combined
    duty factor ``B = legs * beta`` sizes the vertical profile (eq. 1.1: ``Fy_mean = m g / B``, so
    each stance delivers ``m g T / legs``). ``fore_aft_impulse`` [N s] is the demanded net
    fore-aft foot impulse of the stance (0: steady speed, no drag); ``fore_aft_ratio`` the
    braking/propulsion cubic of the nominal shape (:func:`from_gait`).

    Attributes:
        body_mass: ``m`` [kg]; legs: number of legs sharing the weight;
        stride_frequency: ``f`` [Hz]; stance_length: ``L`` [m]; preload: least vertical foot
        force [N] of every sample.
    """

    body_mass: float = 30.0
    legs: int = 4
    stride_frequency: float = 2.5
    stance_length: float = 0.30
    fore_aft_impulse: float = 0.0
    fore_aft_ratio: float = FORE_AFT_RATIO
    preload: float = 20.0

    def profile(self, table_dx: float, velocity: float) -> StrideProfile:
        """The nominal foot-force profile at ``velocity`` on a table's grid (eq. 1.1/1.2).

        Raises:
            ProfileError: the duty factor ``f L / v`` is outside (0, 1).
        """
        v = float(velocity)
        t_s = self.stance_length / v
        beta = self.stride_frequency * t_s
        if not 0.0 < beta < 1.0:
            msg = (
                f"at {v:g} m/s a {self.stance_length:g} m stance at {self.stride_frequency:g} Hz "
                f"has duty factor {beta:.3g}, outside (0, 1); raise the speed or the frequency"
            )
            raise ProfileError(msg)
        vertical = from_gait(
            self.body_mass,
            self.legs * beta,
            beta,
            self.stride_frequency,
            speed=v,
            fore_aft_ratio=self.fore_aft_ratio,
            table_dx=table_dx,
        )
        fore_aft = cubic_fore_aft(
            stance_time=vertical.stance_time, impulse=self.fore_aft_impulse, dt=vertical.dt
        )
        return vertical + fore_aft

    def weight_impulse(self) -> float:
        """Vertical foot impulse of one stance, ``m g T / legs`` [N s] (eq. 1.1)."""
        return self.body_mass * GRAVITY / (self.stride_frequency * self.legs)


def _number(text: str) -> float | None:
    """``text`` as a float, or None if it is not a number."""
    try:
        return float(text)
    except ValueError:
        return None


def read_forces(path: str | os.PathLike[str]) -> NDArray[np.float64]:
    """Demanded body forces (s, 2) [N] from a CSV file of ``Fx,Fy`` rows, one per sample.

    Blank lines and lines starting with ``#`` are skipped; a first row of no numbers (such as
    ``Fx,Fy``) is a header. Every other row must hold exactly two finite numbers.

    Raises:
        ProfileError: the file cannot be read, holds no sample, or a row is not two finite
            numbers; the message names the file and the line (counted from 1, as an editor does).
    """
    name = os.fspath(path)
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ProfileError(f"cannot read forces from {name!r}: {exc}") from exc
    numbered = [
        (i, ln) for i, ln in enumerate(lines, 1) if ln.strip() and not ln.lstrip().startswith("#")
    ]
    if numbered and all(_number(f) is None for f in numbered[0][1].split(",")):
        numbered = numbered[1:]  # a header such as "Fx,Fy"
    if not numbered:
        raise ProfileError(f"{name!r} holds no force samples: write one Fx,Fy row [N] per sample")
    forces = np.empty((len(numbered), 2))
    for j, (line, text) in enumerate(numbered):
        fields = text.split(",")
        if len(fields) != 2:
            raise ProfileError(
                f"{name!r}, line {line}: {len(fields)} field{'s' * (len(fields) != 1)} in "
                f"{text.strip()!r}; every row must be two numbers Fx,Fy [N]"
            )
        values = [_number(f) for f in fields]
        for axis, field, value in zip(("Fx", "Fy"), fields, values, strict=True):
            if value is None or not math.isfinite(value):
                what = "not a number" if value is None else "not finite"
                raise ProfileError(
                    f"{name!r}, line {line}: {axis} = {field.strip()!r} is {what}; every row "
                    "must be two finite numbers Fx,Fy [N]"
                )
        forces[j] = values
    return forces
