"""Shared fixtures of the Python tests, and the Hypothesis profiles.

Two profiles: ``default`` (the unit suite: few examples, derandomized, so every run draws the same
cases) and ``large`` (ten times the examples, a fresh draw each run: the nightly run). Select one
with ``STRIDEPLAN_HYPOTHESIS_PROFILE=large`` or ``--hypothesis-profile=large``. A test that fixes
its own count (``@settings(max_examples=...)``, or a loop of random cases) writes the large
profile's count through :func:`examples`, which scales it to the loaded profile.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import strideplan as sp

_COMMON = {"deadline": None, "database": None, "suppress_health_check": [HealthCheck.too_slow]}
settings.register_profile("default", max_examples=100, derandomize=True, **_COMMON)
settings.register_profile("large", max_examples=1000, derandomize=False, print_blob=True, **_COMMON)
# --hypothesis-profile (Hypothesis's pytest plugin) loads after this and wins.
settings.load_profile(os.environ.get("STRIDEPLAN_HYPOTHESIS_PROFILE", "default"))


def pytest_report_header(config: pytest.Config) -> str:
    """The run's header names the Hypothesis profile (a nightly log shows which one ran)."""
    name = config.getoption("hypothesis_profile", None) or os.environ.get(
        "STRIDEPLAN_HYPOTHESIS_PROFILE", "default"
    )
    now = settings.default
    return (
        f"hypothesis profile: {name} ({now.max_examples} examples, derandomize={now.derandomize})"
    )


def examples(large: int, profile: str | None = None) -> int:
    """The number of cases for a test that runs ``large`` of them under the ``large`` profile,
    scaled by the examples of ``profile`` (the loaded one when None): a tenth by default."""
    current = settings.default if profile is None else settings.get_profile(profile)
    full = settings.get_profile("large").max_examples
    return max(1, large * current.max_examples // full)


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
