"""``strideplan study KIND``: the leg design studies, one sub-verb (and module) per kind.

``height`` and ``speed`` sweep the envelopes along a stride (thesis 4.2.2, figs 4-10..4-17),
``mpc`` is the stance-force MPC study (docs/mpc.md), ``top-speed`` the force-map and planner
top-speed estimates (docs/top-speed.md), ``voltage`` the bus voltage the gallop needs over speed
(docs/supply.md). Each kind has its own options (``strideplan study KIND --help``); another
kind's option is a usage error.
"""

from __future__ import annotations

import argparse

from ..common import HelpFormatter
from . import height, mpc, speed, top_speed, voltage

__all__ = ["add_parser"]


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``study`` verb and its kinds."""
    p = subparsers.add_parser(
        "study",
        help="design studies: height, speed (stride envelopes), mpc (stance-force MPC, OSQP), "
        "top-speed, voltage",
        description="""\
Design studies of a leg, one kind per sub-verb, each with its own options
(strideplan study KIND --help):
  height     the envelopes along a stride over shoulder heights (a figure and a CSV)
  speed      the envelopes along a stride over speeds, with the force map's metrics
  mpc        a stance-force MPC (OSQP) with a force box vs the SDFE halfspaces, over speed
  top-speed  the force-map and planner top-speed estimates of one or more legs
  voltage    the bus voltage the gallop's planned stride needs over speed""",
        formatter_class=HelpFormatter,
    )
    kinds = p.add_subparsers(dest="kind", metavar="KIND", required=True)
    for module in (height, speed, mpc, top_speed, voltage):
        module.add_parser(kinds)
