"""Shared fixtures of the Python tests."""

from __future__ import annotations

import numpy as np
import pytest

import strideplan as sp


@pytest.fixture(scope="session")
def table() -> sp.Table:
    """The front leg on three height rows (0.40, 0.45, 0.50 m), 1-15 m/s, 50 positions over
    +-0.25 m: the planner tests' table (a module may define its own ``table`` instead)."""
    return sp.tabulate(
        sp.Leg.front(),
        heights=[0.40, 0.45, 0.50],
        velocities=[1, 15],
        x=np.linspace(-0.25, 0.25, 50),
    )
