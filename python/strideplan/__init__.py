"""strideplan: real-time stride planning from state dependent force production envelopes."""

from __future__ import annotations

from . import errors
from ._core import __version__

__all__ = ["__version__", "errors"]
