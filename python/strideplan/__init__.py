"""strideplan: real-time stride planning from state dependent force production envelopes.

The offline step (:func:`tabulate`) computes the four points of each state's force production
envelope over a leg's workspace; the C++ core (:class:`Planner`) loads the table and, every control
step, finds the feasible touchdown of least effort and its torque profile (thesis chapter 5).
"""

from __future__ import annotations

from . import errors
from ._core import __version__
from .envelope import Envelope, sdfe_points
from .leg import Leg, Link
from .tabulate import Table, load_table, tabulate

__all__ = [
    "Envelope",
    "Leg",
    "Link",
    "Table",
    "__version__",
    "errors",
    "load_table",
    "sdfe_points",
    "tabulate",
]
