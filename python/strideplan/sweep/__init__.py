"""Design-space sweeps on Dask: many leg designs, their metrics, the best of them.

* :mod:`.space`: :class:`Parameter`, :class:`DesignSpace` (ranges around a base leg, sampled on a
  grid or a scrambled Sobol/Halton sequence), :class:`Design` (stable hash), :func:`build_leg`;
* :mod:`.motors`: the motor catalogue (:data:`MOTORS`) and its thermal constants;
* :mod:`.metrics`: the metric registry (:func:`register_metric`, :data:`METRICS`),
  :class:`Settings`, :func:`evaluate` (one design's row);
* :mod:`.execution`: :func:`run` (a local Dask cluster or a running scheduler; rows streamed to a
  Parquet dataset, resumable);
* :mod:`.results`: :func:`read_results`, :class:`SweepResults` (Pareto set, sensitivities, the
  comparisons of :func:`strideplan.studies.compare_designs` as slices);
* :mod:`.config`: TOML configurations of ``strideplan sweep`` (docs/sweeps.md).

The figures are in :mod:`strideplan.plot.sweep`.
"""

from __future__ import annotations

from .config import SweepConfig, load_config, parse_config
from .execution import SweepReport, default_force_range, run
from .metrics import METRICS, Context, Metric, Settings, evaluate, register_metric
from .motors import MOTORS
from .results import SweepResults, pareto_mask, read_results
from .space import Design, DesignSpace, Parameter, build_leg, parameter_names

__all__ = [
    "METRICS",
    "MOTORS",
    "Context",
    "Design",
    "DesignSpace",
    "Metric",
    "Parameter",
    "Settings",
    "SweepConfig",
    "SweepReport",
    "SweepResults",
    "build_leg",
    "default_force_range",
    "evaluate",
    "load_config",
    "parameter_names",
    "pareto_mask",
    "parse_config",
    "read_results",
    "register_metric",
    "run",
]
