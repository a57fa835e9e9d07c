"""Motor thermal model: one time constant winding model (thesis 4.1, eq. 4.1-4.3), its fit to a
measured trace and the thermal torque limits of a stride pattern."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._extras import require_extra
from ..errors import ThermalInputError
from .checks import current_array, current_scalar, finite_array, finite_scalar
from .currents import CurrentProfile, gallop_current
from .estimator import ThermalEstimator

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = ["KNEE_GEAR_RATIO", "MotorThermal", "ThermalFit", "TorqueLimit", "thermal_torque_limits"]

#: Gear ratio of the thesis's knee drive: the HT05001 through a 5.8:1 planetary (thesis 3.2, 4.1).
KNEE_GEAR_RATIO = 5.8

Shape = Literal["half_sine", "square"]
Method = Literal["mean", "simulate"]


def _phi(x: float) -> float:
    """``(1 - exp(-x)) / x``, 1 at 0 (heat input factor of a step with effective decay rate)."""
    return 1.0 if x == 0.0 else -math.expm1(-x) / x


_SHAPE_FACTOR = {"half_sine": lambda d: math.sqrt(d / 2.0), "square": math.sqrt}


@dataclass(frozen=True)
class ThermalFit:
    """Least-squares fit of eq. 4.3 to a measured trace (see :meth:`MotorThermal.fit`)."""

    C: float  #: heat capacity [J/K]
    H: float  #: dissipation factor [W/K]
    T0: float  #: starting (ambient) temperature [deg C]
    C_std: float  #: one-sigma uncertainty of C from the fit covariance [J/K]
    H_std: float  #: one-sigma uncertainty of H [W/K]
    residual_rms: float  #: RMS of the fit residuals [K]

    @property
    def tau(self) -> float:
        """Thermal time constant ``C / H`` [s]."""
        return self.C / self.H


@dataclass(frozen=True)
class TorqueLimit:
    """Thermally allowed drive limits for one stride pattern (see :meth:`MotorThermal.torque_limits`)."""

    peak_current: float  #: largest current amplitude allowed [A]
    rms_current: float  #: RMS current of the stride at that amplitude [A]
    power: float  #: mean dissipation at that amplitude [W]
    torque: float  #: joint torque limit ``kt * gear_ratio * peak_current`` [N m]
    limited_by: str  #: "thermal" or "demagnetisation" (the peak-current cap)


@dataclass(frozen=True)
class MotorThermal:
    """One time constant thermal model of a motor winding (thesis 4.1, eq. 4.1-4.3).

    ``R`` is the winding resistance at ``T_ambient`` (the reference state of eq. 4.1), measured
    between the terminals that carry ``I``. Temperatures in deg C, rises in K.
    """

    C: float = 170.7  #: heat capacity [J/K]
    H: float = 4.802  #: lumped dissipation factor [W/K]
    R: float = 0.791  #: winding resistance at T_ambient [ohm]
    kt: float = 0.334  #: torque constant [N m/A]
    alpha: float = 0.00393  #: copper temperature coefficient of resistance [1/K]
    T_ambient: float = 23.6  #: ambient and reference temperature [deg C]
    T_limit: float = 155.0  #: winding limit, insulation class F [deg C]
    peak_current: float = 69.5  #: demagnetisation current [A]
    gear_ratio: float = 1.0  #: joint torque / motor torque
    name: str = ""

    def __post_init__(self) -> None:
        for f in ("C", "H"):
            object.__setattr__(
                self, f, finite_scalar(getattr(self, f), f, minimum=0.0, strict=True)
            )
        for f in ("R", "kt", "alpha", "peak_current"):
            object.__setattr__(self, f, finite_scalar(getattr(self, f), f, minimum=0.0))
        object.__setattr__(
            self,
            "gear_ratio",
            finite_scalar(self.gear_ratio, "gear_ratio", minimum=0.0, strict=True),
        )
        for f in ("T_ambient", "T_limit"):
            object.__setattr__(self, f, finite_scalar(getattr(self, f), f))
        if self.T_limit <= self.T_ambient:
            msg = f"T_limit ({self.T_limit}) must exceed T_ambient ({self.T_ambient})"
            raise ThermalInputError(msg)

    # presets ---------------------------------------------------------------------------------
    @classmethod
    def ht05001(cls, **overrides: Any) -> MotorThermal:
        """Allied Motion HT05001 (thesis Table 3.3, 4.1): direct-drive shoulder motor.

        C = 170.7 J/K and H = 4.802 W/K fitted to the 300 W test, 0.791 ohm terminal to terminal,
        0.334 N m/A, 69.5 A demagnetisation, class F 155 C, ambient 23.6 C. Its
        :attr:`peak_torque` is the product ``0.334 x 69.5 = 23.213 N m``; the thesis quotes it
        rounded, 23.2 N m (Table 4.1), and that is the leg presets' and the shipped tables'
        shoulder limit, 0.06 % lower.
        """
        return replace(cls(name="HT05001"), **overrides)

    @classmethod
    def ht05001_knee(cls, **overrides: Any) -> MotorThermal:
        """HT05001 through the knee's 5.8:1 planetary: :attr:`peak_torque`
        ``0.334 x 5.8 x 69.5 = 134.64 N m`` at the joint, where the leg presets and the shipped
        tables use the thesis's rounded ``23.2 x 5.8 = 134.56 N m`` (0.06 % lower)."""
        return replace(cls(name="HT05001 knee 5.8:1", gear_ratio=KNEE_GEAR_RATIO), **overrides)

    # basic quantities --------------------------------------------------------------------------
    @property
    def tau(self) -> float:
        """Thermal time constant ``C / H`` [s] (35.5 s for the HT05001)."""
        return self.C / self.H

    @property
    def peak_torque(self) -> float:
        """Demagnetisation-limited joint torque ``kt * gear_ratio * peak_current`` [N m]: 23.213
        (shoulder) and 134.64 N m (knee) for the HT05001, 0.06 % above the 23.2 / 134.56 N m of
        the leg presets (the thesis's rounded 23.2 N m); a budget limited by demagnetisation is
        those peak limits."""
        return self.kt * self.gear_ratio * self.peak_current

    def _start(self, T_start: float | None) -> float:
        return self.T_ambient if T_start is None else finite_scalar(T_start, "T_start")

    def _limit(self, T_limit: float | None) -> float:
        return self.T_limit if T_limit is None else finite_scalar(T_limit, "T_limit")

    def temperature_from_resistance(
        self, R: ArrayLike, R0: float | None = None, T0: float | None = None
    ) -> NDArray[np.float64] | float:
        """Winding temperature from its resistance, ``T = (R - R0)/(alpha R0) + T0`` (eq. 4.1).

        ``R0``/``T0`` default to this model's ``R`` and ``T_ambient``.
        """
        r = np.asarray(R, dtype=np.float64)
        if not np.all(np.isfinite(r)) or np.any(r < 0):
            msg = "resistances must be finite and >= 0"
            raise ThermalInputError(msg)
        r0 = self.R if R0 is None else finite_scalar(R0, "R0", minimum=0.0, strict=True)
        t0 = self.T_ambient if T0 is None else finite_scalar(T0, "T0")
        if r0 <= 0 or self.alpha <= 0:
            msg = "eq. 4.1 needs R0 > 0 and alpha > 0"
            raise ThermalInputError(msg)
        T = (r - r0) / (self.alpha * r0) + t0
        return float(T) if T.ndim == 0 else T

    def resistance_at(self, T: float) -> float:
        """Winding resistance [ohm] at temperature ``T`` (inverse of eq. 4.1)."""
        return self.R * (1.0 + self.alpha * (finite_scalar(T, "T") - self.T_ambient))

    def dissipation(self, current: float) -> float:
        """Joule heating ``I^2 R`` [W] at the reference resistance."""
        return current_scalar(current) ** 2 * self.R

    def steady_temperature(self, profile: CurrentProfile, *, tempco: bool = True) -> float:
        """Mean winding temperature [deg C] in the periodic steady state of ``profile`` repeated
        from ambient: ``T_ambient + P0 / H`` with ``P0`` its mean dissipation at ``R``, or with
        ``tempco`` (the resistance rising with temperature, ``P = P0 (1 + alpha theta)``)
        ``T_ambient + P0 / (H - alpha P0)``. The thesis's gallop (:func:`gallop_current`):
        113.3 C with ``tempco``, 89.9 C without; the within-stride ripple is under 1 K.

        Raises:
            ThermalInputError: with ``tempco``, ``alpha P0 >= H``: no steady state (runaway).
        """
        p = profile.mean_dissipation(self.R)
        hh = self.H - self.alpha * p if tempco else self.H
        if hh <= 0.0:
            msg = (
                f"no steady state: the dissipation {p:.4g} W grows with temperature faster "
                f"than H = {self.H:g} W/K removes it (thermal runaway)"
            )
            raise ThermalInputError(msg)
        return self.T_ambient + p / hh

    # time responses ---------------------------------------------------------------------------
    def step_response(
        self, t: ArrayLike, power: float, T_start: float | None = None
    ) -> NDArray[np.float64]:
        """Temperature [deg C] at times ``t`` [s] under constant ``power`` [W] (eq. 4.3).

        Generalised to a start above ambient: ``theta = theta0 e^{-t/tau} + (P/H)(1 - e^{-t/tau})``.
        """
        tt = finite_array(np.atleast_1d(t), "t", minimum=0.0)
        p = finite_scalar(power, "power", minimum=0.0)
        th0 = self._start(T_start) - self.T_ambient
        e = np.exp(-tt * self.H / self.C)
        out: NDArray[np.float64] = self.T_ambient + th0 * e + (p / self.H) * (1.0 - e)
        return out

    def simulate(
        self,
        currents: ArrayLike,
        dt: float | ArrayLike,
        T_start: float | None = None,
        *,
        tempco: bool = False,
    ) -> NDArray[np.float64]:
        """Winding temperature under a piecewise-constant current (exact solution of eq. 4.2).

        ``currents[i]`` [A] is held for ``dt`` (a scalar, or one value per step) [s]. Returns
        ``n + 1`` temperatures [deg C]: the start and the end of every step. Per step
        ``theta' = theta a + I^2 (R/H)(1 - a)``, ``a = exp(-H dt/C)`` (the C++ ThermalEstimator's
        exact arithmetic). With ``tempco`` the resistance follows ``R (1 + alpha theta)``; eq. 4.2
        stays linear, with effective dissipation ``H - alpha I^2 R``, and is still solved exactly.
        """
        i = current_array(currents)
        n = i.size
        if np.ndim(dt) == 0:
            h = np.full(n, finite_scalar(dt, "dt", minimum=0.0))
        else:
            h = finite_array(dt, "dt", minimum=0.0)
            if h.shape != i.shape:
                msg = f"dt must be a scalar or have the shape of currents {i.shape}, got {h.shape}"
                raise ThermalInputError(msg)
        out = np.empty(n + 1)
        theta = self._start(T_start) - self.T_ambient
        out[0] = theta
        C, H, R = self.C, self.H, self.R
        if not tempco:
            decay = np.exp(-H * h / C)
            gain = (R / H) * (1.0 - decay)
            sq = i * i
            for k, (d, g, s) in enumerate(
                zip(decay.tolist(), gain.tolist(), sq.tolist(), strict=True)
            ):
                theta = theta * d + s * g
                out[k + 1] = theta
        else:
            for k, (ik, hk) in enumerate(zip(i.tolist(), h.tolist(), strict=True)):
                p0 = ik * ik * R
                rate = (H - self.alpha * p0) / C
                try:
                    theta = theta * math.exp(-rate * hk) + (p0 / C) * hk * _phi(rate * hk)
                except OverflowError:
                    theta = math.inf
                if not math.isfinite(theta):
                    msg = (
                        f"thermal runaway: with the resistance's temperature coefficient, "
                        f"{ik:g} A held {hk:g} s heats the winding beyond any float temperature "
                        f"(step {k}); lower the current or the step"
                    )
                    raise ThermalInputError(msg)
                out[k + 1] = theta
        return out + self.T_ambient

    def _stride_response(self, profile: CurrentProfile) -> tuple[NDArray[Any], NDArray[Any]]:
        """Within one period: ``theta(t_k) = e_k theta_start + b_k`` at step ends k = 1..n."""
        e = np.exp(-self.H * profile.dt * np.arange(1, profile.currents.size + 1) / self.C)
        b = self.simulate(profile.currents, profile.dt, self.T_ambient)[1:] - self.T_ambient
        return e, b

    def simulate_periodic(
        self, profile: CurrentProfile, duration: float, T_start: float | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Times [s] and temperatures [deg C] over ``duration`` of a repeated ``profile``.

        Exact (the same values as :meth:`simulate` on the concatenated profile, to rounding) and
        vectorised over periods, so long runs at fine steps are cheap.
        """
        duration = finite_scalar(duration, "duration", minimum=0.0)
        n = profile.currents.size
        m = max(1, math.ceil(duration / profile.duration - 1e-12))
        e, b = self._stride_response(profile)
        a, bn = float(e[-1]), float(b[-1])
        th0 = self._start(T_start) - self.T_ambient
        starts = np.empty(m)
        th = th0
        for j in range(m):
            starts[j] = th
            th = th * a + bn
        theta = (starts[:, None] * e[None, :] + b[None, :]).ravel()
        times = profile.dt * np.arange(0, m * n + 1, dtype=np.float64)
        temps = np.concatenate(([th0], theta)) + self.T_ambient
        keep = times <= duration + 1e-9 * max(1.0, duration)
        return times[keep], temps[keep]

    # time to limit ------------------------------------------------------------------------
    def time_to_limit(
        self,
        power: float,
        T_start: float | None = None,
        T_limit: float | None = None,
        *,
        tempco: bool = False,
    ) -> float:
        """Time [s] for constant ``power`` [W] to take the winding from ``T_start`` to the limit.

        Closed form from eq. 4.2: ``t = tau ln((theta_ss - theta0) / (theta_ss - theta_lim))``
        with ``theta_ss = P / H``; ``inf`` when ``theta_ss <= theta_lim`` (never reached), 0 when
        already there. With ``tempco`` (``P = P0 (1 + alpha theta)``) the rate is
        ``(H - alpha P0)/C`` and a negative rate (thermal runaway) always reaches the limit.
        """
        p = finite_scalar(power, "power", minimum=0.0)
        th0 = self._start(T_start) - self.T_ambient
        thl = self._limit(T_limit) - self.T_ambient
        if th0 >= thl:
            return 0.0
        hh = self.H - self.alpha * p if tempco else self.H
        if hh == 0.0:  # linear heating
            return math.inf if p == 0.0 else self.C * (thl - th0) / p
        th_ss = p / hh
        if hh > 0.0 and th_ss <= thl:
            return math.inf
        return (self.C / hh) * math.log((th_ss - th0) / (th_ss - thl))

    def time_to_limit_current(
        self, current: float, T_start: float | None = None, T_limit: float | None = None
    ) -> float:
        """:meth:`time_to_limit` at a constant current [A] (``P = I^2 R``)."""
        return self.time_to_limit(self.dissipation(current), T_start, T_limit)

    def thermal_limit_curve(
        self, currents: ArrayLike, T_start: float | None = None, T_limit: float | None = None
    ) -> NDArray[np.float64]:
        """Time to the limit [s] versus constant current [A] (the thermal limit curve of 3.x/4.1).

        ``inf`` below the continuous current ``sqrt(H theta_lim / R)``.
        """
        i = current_array(np.atleast_1d(currents))
        return np.array([self.time_to_limit_current(float(c), T_start, T_limit) for c in i])

    def continuous_current(self, T_limit: float | None = None) -> float:
        """Largest constant current [A] that never reaches the limit from ambient: ``sqrt(H theta_lim / R)``."""
        if self.R == 0:
            return math.inf
        return math.sqrt(self.H * (self._limit(T_limit) - self.T_ambient) / self.R)

    def time_to_limit_profile(
        self,
        profile: CurrentProfile,
        T_start: float | None = None,
        T_limit: float | None = None,
        *,
        method: Method = "mean",
    ) -> float:
        """Time [s] for a periodically repeated ``profile`` to reach the limit (``inf`` if never).

        ``method="mean"``: :meth:`time_to_limit` with the profile's mean dissipation (smooths the
        within-period ripple). ``method="simulate"``: exact first crossing of the piecewise-
        constant solution, found by bisection over periods (the temperature at period starts is
        closed form) and solved in closed form inside the crossing step.
        """
        if method == "mean":
            return self.time_to_limit(profile.mean_dissipation(self.R), T_start, T_limit)
        if method != "simulate":
            msg = f"method must be 'mean' or 'simulate', got {method!r}"
            raise ThermalInputError(msg)
        th0 = self._start(T_start) - self.T_ambient
        thl = self._limit(T_limit) - self.T_ambient
        if th0 >= thl:
            return 0.0
        e, b = self._stride_response(profile)
        a, bn = float(e[-1]), float(b[-1])
        th_inf = bn / (1.0 - a)  # period-start temperature of the periodic steady state

        def start(m: int) -> float:
            return th_inf + (th0 - th_inf) * a**m

        def peak(ts: float) -> float:
            return float(np.max(e * ts + b))

        if th0 <= th_inf:  # heating: peaks grow with m
            if peak(th_inf) < thl:
                return math.inf
            lo, hi = -1, 1
            while peak(start(hi)) < thl:
                lo, hi = hi, 2 * hi
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if peak(start(mid)) >= thl:
                    hi = mid
                else:
                    lo = mid
            m = hi
        else:  # cooling: only the first period can cross
            if peak(th0) < thl:
                return math.inf
            m = 0
        ts = start(m)
        theta = e * ts + b
        k = int(np.argmax(theta >= thl))
        prev = ts if k == 0 else float(theta[k - 1])
        ss = profile.currents[k] ** 2 * self.R / self.H
        # inside step k: theta(s) = ss + (prev - ss) e^{-s/tau}; prev < thl <= theta(dt) => ss > thl
        s = self.tau * math.log((ss - prev) / (ss - thl))
        return m * profile.duration + k * profile.dt + min(max(s, 0.0), profile.dt)

    # torque budgets -----------------------------------------------------------------------
    def torque_limits(
        self,
        duty_cycle: float,
        run_time: float,
        T_start: float | None = None,
        *,
        shape: Shape = "half_sine",
        method: Method = "mean",
        stride: float = 0.390,
        T_limit: float | None = None,
    ) -> TorqueLimit:
        """Largest current amplitude (and joint torque) a stride pattern may use for ``run_time``.

        The stride draws a ``shape`` pulse ("half_sine" as in thesis Figure 4-1, or "square") for
        ``duty_cycle`` of each stride. ``method="mean"`` (the thesis's RMS argument): the mean
        dissipation that brings the winding from ``T_start`` exactly to the limit at ``run_time``,
        ``P = H (theta_lim - theta0 e^{-t/tau}) / (1 - e^{-t/tau})``, gives ``I_rms = sqrt(P/R)``
        and the amplitude ``I_rms / sqrt(d/2)`` (half sine) or ``I_rms / sqrt(d)`` (square).
        ``method="simulate"``: bisection on the amplitude with the exact
        :meth:`time_to_limit_profile` for a stride of ``stride`` seconds (includes the ripple).
        Either way the amplitude is capped at ``peak_current`` (demagnetisation). Torque =
        ``kt * gear_ratio * amplitude``; use it as the planner's ``ts_max``/``tk_max``.
        """
        d = finite_scalar(duty_cycle, "duty_cycle", minimum=0.0, strict=True)
        if d > 1.0:
            msg = f"duty_cycle must be in (0, 1], got {d}"
            raise ThermalInputError(msg)
        if shape not in _SHAPE_FACTOR:
            msg = f"shape must be 'half_sine' or 'square', got {shape!r}"
            raise ThermalInputError(msg)
        t = finite_scalar(run_time, "run_time", minimum=0.0, strict=True)
        th0 = self._start(T_start) - self.T_ambient
        thl = self._limit(T_limit) - self.T_ambient
        factor = _SHAPE_FACTOR[shape](d)
        if th0 >= thl:
            amp = 0.0
        elif self.R == 0.0:
            amp = math.inf
        elif method == "mean":
            a = math.exp(-t / self.tau)
            p = self.H * (thl - th0 * a) / (-math.expm1(-t / self.tau))
            amp = math.sqrt(p / self.R) / factor
        elif method == "simulate":
            stride = finite_scalar(stride, "stride", minimum=0.0, strict=True)
            if shape == "half_sine":
                unit = gallop_current(1.0, d * stride, stride, dt=min(1e-3, d * stride / 64))
            else:
                n = 1000
                unit = CurrentProfile((np.arange(n) < round(d * n)).astype(float), stride / n)

            def lasts(amp_: float) -> bool:
                tl = self.time_to_limit_profile(
                    unit.scaled(amp_), T_start, T_limit, method="simulate"
                )
                return tl >= t

            lo, hi = 0.0, self.peak_current
            if hi > 0.0 and lasts(hi):
                lo = hi  # the demagnetisation cap binds first
            else:
                for _ in range(50):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if lasts(mid) else (lo, mid)
            amp = lo
        else:
            msg = f"method must be 'mean' or 'simulate', got {method!r}"
            raise ThermalInputError(msg)
        limited_by = "thermal"
        if amp >= self.peak_current:
            amp, limited_by = self.peak_current, "demagnetisation"
        rms = amp * factor
        return TorqueLimit(
            peak_current=amp,
            rms_current=rms,
            power=rms * rms * self.R,
            torque=self.kt * self.gear_ratio * amp,
            limited_by=limited_by,
        )

    # fitting ----------------------------------------------------------------------------------
    @staticmethod
    def fit(
        t: ArrayLike,
        T: ArrayLike,
        power: float,
        T0: float | None = None,
        *,
        fit_T0: bool = False,
    ) -> ThermalFit:
        """Fit ``C`` and ``H`` of eq. 4.3 to a measured trace ``T(t)`` under constant ``power``.

        ``T0`` (the ambient/start temperature) defaults to ``T[0]``; with ``fit_T0`` it is fitted
        as a third parameter. Nonlinear least squares (``scipy.optimize.curve_fit``), started from
        the initial slope (``C ~ P / dT/dt``) and the largest rise; scipy is the ``studies``
        extra's.
        """
        require_extra("studies", "scipy", needed_by="MotorThermal.fit")
        from scipy.optimize import curve_fit

        tt = finite_array(t, "t")
        TT = finite_array(T, "T")
        if tt.shape != TT.shape or tt.size < 3:
            msg = f"t and T must have the same shape with >= 3 samples, got {tt.shape}, {TT.shape}"
            raise ThermalInputError(msg)
        p = finite_scalar(power, "power", minimum=0.0, strict=True)
        t0 = float(TT[0]) if T0 is None else finite_scalar(T0, "T0")
        rise = TT - t0
        k = max(2, tt.size // 20)
        slope = float(np.polyfit(tt[:k], rise[:k], 1)[0])
        C0 = p / slope if slope > 0 else p * (tt[-1] - tt[0]) / max(rise[-1], 1e-9)
        H0 = max(p / max(2.0 * float(rise.max()), 1e-9), 1e-6)

        def model(x: NDArray[Any], C: float, H: float, *T0f: float) -> NDArray[Any]:
            base = T0f[0] if T0f else t0
            out: NDArray[Any] = base + (p / H) * (-np.expm1(-x * H / C))
            return out

        p0 = [C0, H0, t0] if fit_T0 else [C0, H0]
        lower = [1e-12, 1e-12, -np.inf] if fit_T0 else [1e-12, 1e-12]
        popt, pcov = curve_fit(model, tt, TT, p0=p0, bounds=(lower, np.inf), maxfev=20000)
        std = np.sqrt(np.abs(np.diag(pcov)))
        res = TT - model(tt, *popt)
        return ThermalFit(
            C=float(popt[0]),
            H=float(popt[1]),
            T0=float(popt[2]) if fit_T0 else t0,
            C_std=float(std[0]),
            H_std=float(std[1]),
            residual_rms=float(np.sqrt(np.mean(res**2))),
        )

    def with_fit(self, fit: ThermalFit) -> MotorThermal:
        """This motor with ``C`` and ``H`` replaced by a fit's."""
        return replace(self, C=fit.C, H=fit.H)

    def estimator(self, dt: float, T_start: float | None = None) -> ThermalEstimator:
        """An online :class:`ThermalEstimator` (C++ core) for this motor at control period ``dt``."""
        est = ThermalEstimator(self.C, self.H, self.R, self.T_ambient, dt)
        if T_start is not None:
            est.reset(T_start)
        return est


def thermal_torque_limits(
    duty_cycle: float,
    run_time: float,
    T_start: float | None = None,
    *,
    shoulder: MotorThermal | None = None,
    knee: MotorThermal | None = None,
    **kwargs: Any,
) -> tuple[float, float]:
    """``(ts_max, tk_max)`` [N m] at the thermal limit for a stride pattern, for tabulate/planner.

    Defaults: HT05001 direct drive at the shoulder, HT05001 through 5.8:1 at the knee.
    ``kwargs`` go to :meth:`MotorThermal.torque_limits`.
    """
    s = shoulder or MotorThermal.ht05001()
    k = knee or MotorThermal.ht05001_knee()
    return (
        s.torque_limits(duty_cycle, run_time, T_start, **kwargs).torque,
        k.torque_limits(duty_cycle, run_time, T_start, **kwargs).torque,
    )
