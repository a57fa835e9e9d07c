"""strideplan: real-time stride planning from state dependent force production envelopes.

The offline step (:func:`tabulate`) computes the four points of each state's force production
envelope over a leg's workspace; the C++ core (:class:`Planner`) loads the table and, every control
step, finds the feasible touchdown of largest effort (least torque for the limits) and its torque
profile (thesis chapter 5).
Around it: leg dynamics, stride profiles, force maps and design studies, the motor thermal model,
protraction optimisation, the one-legged hopper study, and validation in MuJoCo.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from . import constraints, errors
from ._core import __version__
from .envelope import Envelope, sdfe_points
from .leg import Leg, Link
from .planner import Plan, Planner
from .profiles import (
    StrideProfile,
    TableSampling,
    cubic_fore_aft,
    for_table,
    from_gait,
    parabolic_vertical,
)
from .tabulate import Table, load_table, shipped_table, tabulate
from .thermal import (
    CurrentProfile,
    MotorThermal,
    ThermalEstimator,
    ThermalFit,
    TorqueLimit,
    gallop_current,
    half_sine_rms,
    thermal_torque_limits,
)

# Studies that pull in scipy.integrate/optimize load on first use (PEP 562), so that
# `import strideplan` and the CLI stay quick.
_LAZY = {
    "hopper": (
        "Hop",
        "HopperDesign",
        "HopperStudy",
        "design_hopper",
        "hopper_study",
        "plot_hopper_study",
        "simulate_hop",
    ),
    "mujoco_model": ("MujocoValidation", "validate_in_mujoco"),
    "protraction": (
        "ProtractionOptimum",
        "ProtractionResult",
        "SwingTrajectory",
        "optimize_protraction",
        "plot_protraction",
        "simulate_swing",
    ),
    "verify": ("Refinement", "StrideTorques", "Verification", "stride_torques", "verify_plan"),
}
_LAZY_NAMES = {name: module for module, names in _LAZY.items() for name in names}

if TYPE_CHECKING:
    from .hopper import (
        Hop,
        HopperDesign,
        HopperStudy,
        design_hopper,
        hopper_study,
        plot_hopper_study,
        simulate_hop,
    )
    from .mujoco_model import MujocoValidation, validate_in_mujoco
    from .protraction import (
        ProtractionOptimum,
        ProtractionResult,
        SwingTrajectory,
        optimize_protraction,
        plot_protraction,
        simulate_swing,
    )
    from .verify import Refinement, StrideTorques, Verification, stride_torques, verify_plan


def __getattr__(name: str) -> Any:
    module = _LAZY_NAMES.get(name)
    if module is None:
        raise AttributeError(f"module 'strideplan' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "CurrentProfile",
    "Envelope",
    "Hop",
    "HopperDesign",
    "HopperStudy",
    "Leg",
    "Link",
    "MotorThermal",
    "MujocoValidation",
    "Plan",
    "Planner",
    "ProtractionOptimum",
    "ProtractionResult",
    "Refinement",
    "StrideProfile",
    "StrideTorques",
    "SwingTrajectory",
    "Table",
    "TableSampling",
    "ThermalEstimator",
    "ThermalFit",
    "TorqueLimit",
    "Verification",
    "__version__",
    "constraints",
    "cubic_fore_aft",
    "design_hopper",
    "errors",
    "for_table",
    "from_gait",
    "gallop_current",
    "half_sine_rms",
    "hopper_study",
    "load_table",
    "optimize_protraction",
    "parabolic_vertical",
    "plot_hopper_study",
    "plot_protraction",
    "sdfe_points",
    "shipped_table",
    "simulate_hop",
    "simulate_swing",
    "stride_torques",
    "tabulate",
    "thermal_torque_limits",
    "validate_in_mujoco",
    "verify_plan",
]
