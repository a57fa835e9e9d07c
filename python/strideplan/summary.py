"""Short reprs of the result objects: one line of shapes and key figures, never the arrays.

A result of a study holds arrays of thousands of samples (a protraction result's trajectories
printed in full come to megabytes); :func:`summary_repr` is the ``__repr__`` they share.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any

import numpy as np

__all__ = ["summary_repr"]

#: Longest text a field is shown as before it is summarised by its type and size.
_MAX_FIELD = 48


def _short(value: Any) -> str:
    """One field's value: a number, a shape, a length or a short text."""
    if isinstance(value, np.ndarray):
        return f"<{' x '.join(map(str, value.shape)) or 'scalar'} {value.dtype}>"
    if isinstance(value, (bool, np.bool_, int, np.integer, type(None))):
        return repr(value) if not isinstance(value, np.generic) else repr(value.item())
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.6g}"
    if isinstance(value, os.PathLike):
        text = os.fspath(value)
        return repr(text if len(text) <= 2 * _MAX_FIELD else f".../{os.path.basename(text)}")
    if (
        isinstance(value, (list, tuple))
        and len(value) <= 4
        and not any(
            isinstance(v, (dict, list, tuple)) or dataclasses.is_dataclass(v) for v in value
        )
    ):
        inner = ", ".join(_short(v) for v in value)
        text = f"({inner})" if isinstance(value, tuple) else f"[{inner}]"
        if len(text) <= _MAX_FIELD:
            return text
    if isinstance(value, (list, tuple, dict)):
        return f"<{len(value)} {'keys' if isinstance(value, dict) else 'items'}>"
    if dataclasses.is_dataclass(value):
        return f"<{type(value).__name__}>"
    text = str(value) if isinstance(value, str) else repr(value)
    if len(text) <= _MAX_FIELD:
        return repr(value) if isinstance(value, str) else text
    return f"<{type(value).__name__} of {len(text)} chars>"


def summary_repr(obj: Any, **figures: Any) -> str:
    """``Name(field=..., ...)`` of a dataclass in one line: numbers as numbers, arrays as their
    shape and dtype, long lists and texts as their size, nested results as their class name;
    ``figures`` (e.g. ``feasible=...``, derived from the fields) are shown first."""
    parts = [f"{k}={_short(v)}" for k, v in figures.items()]
    for f in dataclasses.fields(obj):
        if f.repr:
            parts.append(f"{f.name}={_short(getattr(obj, f.name))}")
    return f"{type(obj).__name__}({', '.join(parts)})"
