"""Matplotlib figures, one module per figure family (thesis 2.1.2, 4.1, 4.2.2, 4.2.3, 5.1, 5.2).

* :mod:`.envelope`: one SDFE, the envelopes along a stride, the weighted force map;
* :mod:`.plan`: the capability matrix, a torque profile, the leg's poses, a whole plan;
* :mod:`.thermal`: a winding's temperature over a run, the thermal limit curve;
* :mod:`.protraction`: the optimised swings;
* :mod:`.hopper`: the spring/damper hopper study;
* :mod:`.mpc`: the stance-force MPC study (torque / limit along the stride, both variants);
* :mod:`.sweep`: a design sweep's parallel coordinates and scatter matrix, Pareto set in colour;
* :mod:`.closedloop`: a closed-loop run in MuJoCo (speed, torques in the motor intervals, foot
  placements);
* :mod:`.common`: the shared helpers (:func:`~.common.figure`, :func:`~.common.finish`, ...).

matplotlib is imported inside each function and figures are built on the Agg canvas
(``matplotlib.figure.Figure``, no pyplot state), so importing :mod:`strideplan` never needs it.
The envelope and plan figures return the Figure and, given ``path``, save it as PNG or SVG (by
suffix); their artists carry gids (``set_gid``: the ``id`` of their ``<g>`` element in SVG) and
labels, so tests and users can find them. The thermal, protraction and hopper figures are saved to
the ``path`` they are given, which they return.
"""

from __future__ import annotations

from .closedloop import plot_closed_loop
from .envelope import plot_force_map, plot_sdfe, plot_stride_envelopes
from .hopper import plot_hopper_study
from .mpc import plot_mpc_study
from .plan import plot_capability, plot_leg, plot_plan, plot_torque_profile
from .protraction import plot_protraction
from .sweep import plot_parallel, plot_scatter_matrix
from .thermal import plot_limit_curve, plot_run

__all__ = [
    "plot_capability",
    "plot_closed_loop",
    "plot_force_map",
    "plot_hopper_study",
    "plot_leg",
    "plot_limit_curve",
    "plot_mpc_study",
    "plot_parallel",
    "plot_plan",
    "plot_protraction",
    "plot_run",
    "plot_scatter_matrix",
    "plot_sdfe",
    "plot_stride_envelopes",
    "plot_torque_profile",
]
