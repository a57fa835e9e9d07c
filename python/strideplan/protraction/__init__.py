"""Protraction (swing) simulation and optimisation (thesis 4.2.3, figures 4-18 to 4-21).

* :mod:`.model`: the swing dynamics (eq. 4.32) on the compiled chain dynamics, the shoulder
  reaction force ``F_b`` (fig 4-18);
* :mod:`.endpoints`: lift-off and touchdown states from shoulder positions and the stride speed,
  by default the gait's stance end points;
* :mod:`.simulate`: the swing simulator (DOP853) and its :class:`SwingTrajectory`;
* :mod:`.optimize`: the minimum ``t_f + w * effort`` swing from many random seeds (SLSQP), with
  the foot kept above the ground, a mid-swing clearance, a ceiling under the shoulder line and,
  given a supply, the torques within the drives' interval; continuation in speed;
* the figure, :func:`plot_protraction`, lives in :mod:`strideplan.plot.protraction`.
"""

from __future__ import annotations

from ..errors import ClearanceError, ProtractionError
from ..plot.protraction import plot_protraction
from .endpoints import default_endpoints, swing_endpoint
from .model import shoulder_reaction, swing_accelerations
from .optimize import (
    ProtractionOptimum,
    ProtractionResult,
    optimize_protraction,
    protraction_speeds,
    reachable_clearance,
)
from .simulate import SwingTrajectory, simulate_swing

__all__ = [
    "ClearanceError",
    "ProtractionError",
    "ProtractionOptimum",
    "ProtractionResult",
    "SwingTrajectory",
    "default_endpoints",
    "optimize_protraction",
    "plot_protraction",
    "protraction_speeds",
    "reachable_clearance",
    "shoulder_reaction",
    "simulate_swing",
    "swing_accelerations",
    "swing_endpoint",
]
