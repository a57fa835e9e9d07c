"""Motor thermal model: one time constant winding model of thesis section 4.1.

* :mod:`.model`: :class:`MotorThermal` (eq. 4.1-4.3, time to the limit, torque limits, fits),
  :func:`thermal_torque_limits`;
* :mod:`.currents`: :class:`CurrentProfile`, :func:`gallop_current`, :func:`half_sine_rms`;
* :mod:`.estimator`: :class:`ThermalEstimator`, the online estimate on the C++ core;
* the figures live in :mod:`strideplan.plot.thermal`.

The winding is a heat capacity ``C`` [J/K] losing heat through a lumped dissipation factor ``H``
[W/K] (thesis Figure 4-3)::

    C dtheta/dt = I^2 R - H theta                       (eq. 4.2), theta = T - T_ambient
    theta(t)    = (I^2 R / H) (1 - exp(-t H / C))       (eq. 4.3), from theta(0) = 0
    T           = (R - R0) / (alpha R0) + T0            (eq. 4.1), temperature from resistance

For a current held constant over a step ``dt`` eq. 4.2 has the exact discrete solution
``theta' = theta a + (I^2 R / H)(1 - a)``, ``a = exp(-H dt / C)``; :meth:`MotorThermal.simulate`
and the C++ :class:`ThermalEstimator` both use it, with the same operation order.

What the model says about the thesis's numbers (HT05001, ``C = 170.7 J/K``, ``H = 4.802 W/K``,
``R = 0.791 ohm``; reproduced by ``tests/python/test_thermal.py``):

* gallop (half-sine current, 69.5 A peak for 65 ms of a 390 ms stride): RMS current
  ``69.5 sqrt(65/780) = 20.06 A``, mean dissipation ``318.4 W`` (thesis: 20.1 A, 318 W);
* 300 W for 39 s: ``+41.62 K`` (thesis: +41.6 C);
* the thesis says peak running "may be sustained for up to 5 min". The model it fitted does not
  predict that: from 23.6 C the gallop's steady-state rise is ``P / H = 66.3 K``, so the winding
  settles at **89.9 C and never reaches the 155 C class F limit** (time constant ``C/H = 35.5 s``;
  after 5 min it is within 0.02 K of 89.9 C). With the copper temperature coefficient (resistance
  rising with temperature, ``tempco=True``) it settles at 113.3 C, still below 155 C. Only the
  adiabatic bound (``H = 0``) gives a finite time, ``C (155 - 23.6) / P = 70.4 s``; reaching
  155 C in exactly 5 min would take about 631 W, twice the gallop's dissipation. So by the model,
  the gallop is thermally sustainable indefinitely, better than the thesis's "5 min".

Periodic profiles: :meth:`MotorThermal.time_to_limit_profile` offers ``method="mean"`` (closed
form with the profile's mean dissipation: ignores the within-stride ripple, about
``P_mean T_stride / C`` = 0.7 K for the gallop) and ``method="simulate"`` (exact, first crossing
of the limit including the ripple, by bisection over strides and a closed-form solve within the
step). :meth:`MotorThermal.torque_limits` uses the same choice.
"""

from __future__ import annotations

from .currents import CurrentProfile, gallop_current, half_sine_rms
from .estimator import ThermalEstimator
from .model import KNEE_GEAR_RATIO, MotorThermal, ThermalFit, TorqueLimit, thermal_torque_limits

__all__ = [
    "KNEE_GEAR_RATIO",
    "CurrentProfile",
    "MotorThermal",
    "ThermalEstimator",
    "ThermalFit",
    "TorqueLimit",
    "gallop_current",
    "half_sine_rms",
    "thermal_torque_limits",
]
