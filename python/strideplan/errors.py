"""Exceptions of strideplan, and the map from the C++ core's ``Status`` codes to them.

Every error a user can cause has its own class with a message that says what to fix. They all
derive from :class:`StrideplanError`; most also derive from the matching built-in (``ValueError``,
``TypeError``, ``OSError``) so generic handlers keep working.
"""

from __future__ import annotations

import math
import numbers
import sys
from typing import Any

__all__ = [
    "CapacityError",
    "ClearanceError",
    "EmptyProfileError",
    "HeightOutOfRangeError",
    "HopperError",
    "InfeasiblePlanError",
    "InvalidArgumentError",
    "InvalidDesignError",
    "InvalidLegError",
    "LoadLimitError",
    "MissingExtraError",
    "NoTableError",
    "NonFiniteError",
    "NonFiniteForceError",
    "OutputPathError",
    "PlanOptionError",
    "ProfileError",
    "ProtractionError",
    "ResultCapacityError",
    "RowsCapacityError",
    "SchedulerLostError",
    "SchedulerUnreachableError",
    "ShapeError",
    "SimInputError",
    "SizeLimitError",
    "StrideplanError",
    "SupplyCurrentError",
    "SupplyInputError",
    "SweepConfigError",
    "SweepDatasetError",
    "TableChecksumError",
    "TableError",
    "TableFileError",
    "TableFormatError",
    "TableLegError",
    "TableMagicError",
    "TableMisalignedError",
    "TableNoJointRatesError",
    "TableNonFiniteError",
    "TableShapeError",
    "TableTruncatedError",
    "TableVersionError",
    "ThermalInputError",
    "TooManySamplesError",
    "TouchdownOutOfRangeError",
    "UnreachableStateError",
    "VelocityOutOfRangeError",
    "as_finite",
    "as_positive",
    "as_real",
    "raise_for_status",
]


class StrideplanError(Exception):
    """Base class of every strideplan error."""


class InvalidLegError(StrideplanError, ValueError):
    """A leg or link description is physically impossible (non-positive mass, COM off the link, ...)."""


class ShapeError(StrideplanError, ValueError):
    """An array has the wrong shape or dtype."""


class NonFiniteError(StrideplanError, ValueError):
    """An input holds NaN or infinity."""


class NonFiniteForceError(NonFiniteError):
    """A demanded force sample is NaN or infinite."""


class EmptyProfileError(StrideplanError, ValueError):
    """A force profile has no samples."""


class CapacityError(StrideplanError, ValueError):
    """More samples than the planner was built for."""


class ResultCapacityError(CapacityError):
    """The result buffer passed to the core is smaller than the planner's capacity."""


class RowsCapacityError(CapacityError):
    """The constraint-row buffer passed to the core holds fewer samples than asked for."""


class TouchdownOutOfRangeError(StrideplanError, ValueError):
    """A touchdown index k is negative or its stride runs past the table's last position."""


class InfeasiblePlanError(StrideplanError, ValueError):
    """The plan has no feasible touchdown, so it has no stride to constrain or follow."""


class InvalidArgumentError(StrideplanError, ValueError):
    """Another invalid argument to the core (index out of range, non-finite state, bad limits)."""


class PlanOptionError(InvalidArgumentError, TypeError):
    """An option of :meth:`strideplan.Planner.plan` of the wrong type (``capability`` must be
    True, False or None)."""


class TooManySamplesError(StrideplanError, ValueError):
    """More force samples than the table has positions: no touchdown can fit the stride."""


class HeightOutOfRangeError(StrideplanError, ValueError):
    """A shoulder height is outside the table's rows."""


class VelocityOutOfRangeError(StrideplanError, ValueError):
    """A forward speed is outside the table's range."""


class UnreachableStateError(StrideplanError, ValueError):
    """The leg cannot reach the requested shoulder position within its joint limits."""


class ThermalInputError(StrideplanError, ValueError):
    """A current, time step or temperature given to the thermal model is invalid."""


class ProtractionError(StrideplanError, ValueError):
    """Bad input to the protraction (swing) simulator, optimiser or its figure."""


class ClearanceError(ProtractionError):
    """A swing's foot clearance cannot be met: more than the leg can lift its foot above the
    ground within its joint limits, not finite, or negative."""


class ProfileError(StrideplanError, ValueError):
    """A stride profile parameter is invalid (non-positive stance time, duty factor outside
    (0, 1), a ``dt`` that does not divide the stance time, ...)."""


class HopperError(StrideplanError, ValueError):
    """A hopper parameter is invalid, or a disturbed hop fails (the body falls, no apex)."""


class SimInputError(StrideplanError, ValueError):
    """A parameter of the closed-loop simulation (:mod:`strideplan.sim`: its robot, controller or
    force MPC) is invalid: not finite, out of its range, or of the wrong type."""


class MissingExtraError(StrideplanError, ImportError):
    """An optional dependency is not installed; ``extra`` names the extra of the package that
    installs it (``pip install ".[extra]"``), ``missing`` the modules that were not found."""

    def __init__(self, message: str, extra: str, missing: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.extra = extra
        self.missing = missing

    def __reduce__(self) -> tuple[type[MissingExtraError], tuple[str, str, tuple[str, ...]]]:
        # Pickled as its three fields (a Dask worker's error reaches the client whole).
        return (type(self), (str(self), self.extra, self.missing))


class SizeLimitError(StrideplanError, ValueError):
    """A computation would need more cells, positions or samples than its limit allows."""


class OutputPathError(StrideplanError, OSError):
    """An output file cannot be written where asked (missing folder, unsupported file type)."""


class InvalidDesignError(StrideplanError, ValueError):
    """A design of a sweep cannot be built (a parameter breaks the leg's rules) or cannot reach
    its stride at its shoulder height; the sweep records it as invalid with this reason."""


class SweepConfigError(StrideplanError, ValueError):
    """A sweep's design space, metrics or settings are malformed (unknown parameter or metric,
    an empty or inverted range, a bad value); the message names the offending key."""


class SweepDatasetError(StrideplanError, ValueError):
    """A sweep's output folder holds another sweep's results, or cannot be read as a dataset."""


class SchedulerUnreachableError(StrideplanError, OSError):
    """No Dask scheduler answers at the address given to a sweep."""


class SchedulerLostError(SchedulerUnreachableError):
    """The Dask scheduler of a sweep stopped answering while it ran (its finished chunks stay)."""


class LoadLimitError(StrideplanError, ValueError):
    """A structural load limit is not finite or not positive (docs/structural-load.md)."""


class SupplyInputError(StrideplanError, ValueError):
    """A supply parameter is not finite or not positive (:mod:`strideplan.supply`)."""


class SupplyCurrentError(SupplyInputError):
    """A drive's current limit implies more torque than the torque limit it is used with."""


class TableError(StrideplanError):
    """Base class of table file problems."""


class TableFileError(TableError, OSError):
    """The table file cannot be opened or read."""


class TableFormatError(TableError, ValueError):
    """The bytes are not a valid strideplan table."""


class NoTableError(TableError, ValueError):
    """The core was asked to plan with an empty (never loaded) table."""


class TableMagicError(TableFormatError):
    """Bad magic bytes: not a strideplan table."""


class TableVersionError(TableFormatError):
    """The table's format version is not supported by this strideplan."""


class TableTruncatedError(TableFormatError):
    """The file is shorter than its header announces."""


class TableChecksumError(TableFormatError):
    """The CRC-32 does not match: the file is corrupt."""


class TableShapeError(TableFormatError):
    """Inconsistent sizes, grid or parameters in the header."""


class TableNonFiniteError(TableFormatError):
    """A stored real is NaN or infinite."""


class TableLegError(TableFormatError):
    """The table's leg description (``leg_json``) is not the JSON of a leg."""


class TableNoJointRatesError(TableError, ValueError):
    """A supply limit was asked of a table without joint rates (format version 1)."""


class TableMisalignedError(TableError, ValueError):
    """A buffer to be read in place is not 8-byte aligned (or the host is big-endian)."""


# Status name (as exposed by strideplan._core.Status) -> (exception class, fix-it hint).
_STATUS_ERRORS: dict[str, tuple[type[StrideplanError], str]] = {
    "ErrorNonFiniteForce": (
        NonFiniteForceError,
        "every force sample must be finite; check the profile for NaN/inf",
    ),
    "ErrorHeightOutOfRange": (
        HeightOutOfRangeError,
        "plan at a height inside the table's rows, or tabulate more heights",
    ),
    "ErrorVelocityOutOfRange": (
        VelocityOutOfRangeError,
        "plan at a positive speed inside the table's range, or tabulate a wider speed range",
    ),
    "ErrorEmptyProfile": (EmptyProfileError, "pass at least one force sample"),
    "ErrorCapacity": (CapacityError, "build the Planner with a larger max_samples"),
    "ErrorTooManySamples": (
        TooManySamplesError,
        "shorten the profile (fewer samples) or tabulate a longer/finer x grid",
    ),
    "ErrorResultCapacity": (
        ResultCapacityError,
        "use a PlanResult sized by the planner's capacity",
    ),
    "ErrorNoTable": (NoTableError, "load a table before planning"),
    "ErrorInvalidArgument": (InvalidArgumentError, "check the arguments"),
    "ErrorFileIO": (TableFileError, "check the path and its permissions"),
    "ErrorTableMagic": (TableMagicError, "the file is not a .sptable; regenerate it"),
    "ErrorTableVersion": (
        TableVersionError,
        "regenerate the table with this strideplan (strideplan tabulate)",
    ),
    "ErrorTableTruncated": (TableTruncatedError, "the file was cut short; copy or regenerate it"),
    "ErrorTableChecksum": (TableChecksumError, "the file is corrupt; copy or regenerate it"),
    "ErrorTableShape": (TableShapeError, "the header is inconsistent; regenerate the table"),
    "ErrorTableNonFinite": (TableNonFiniteError, "the table holds NaN/inf; regenerate it"),
    "ErrorTableMisaligned": (
        TableMisalignedError,
        "place the table at an 8-byte aligned address (alignas(8)) or load a copy",
    ),
    "ErrorThermalInput": (
        ThermalInputError,
        (
            "currents and time steps must be finite, time steps positive, winding temperatures "
            "within [-50, 155] C"
        ),
    ),
    "ErrorTouchdownOutOfRange": (
        TouchdownOutOfRangeError,
        "pick a touchdown k with 0 <= k <= positions - samples",
    ),
    "ErrorRowsCapacity": (
        RowsCapacityError,
        "use a ConstraintRows sized for at least as many samples as asked for",
    ),
    "ErrorSupplyInvalid": (
        SupplyInputError,
        "give finite positive supply parameters (friction may be 0)",
    ),
    "ErrorSupplyCurrent": (
        SupplyCurrentError,
        "lower the current limit to at most torque limit / (gear ratio x kt)",
    ),
    "ErrorTableNoJointRates": (
        TableNoJointRatesError,
        "tabulate the table in format version 2 (strideplan tabulate --format-version 2)",
    ),
    "ErrorLoadInvalid": (
        LoadLimitError,
        "give the load limit as a finite force > 0 [N] (None removes it)",
    ),
}


def error_class_for(status_name: str) -> type[StrideplanError]:
    """Exception class for a C++ ``Status`` name (``KeyError`` if it is not an error)."""
    return _STATUS_ERRORS[status_name][0]


def raise_for_status(status: Any, message: str | None = None, **context: object) -> None:
    """Raise the exception matching a C++ ``Status``; return quietly for ``Ok``.

    ``message`` is the core's own text (``strideplan._core.to_string``); ``context`` (height,
    velocity, table range, ...) is appended so the user sees the offending values.
    """
    name = getattr(status, "name", str(status))
    if int(status) >= 0:
        return
    cls, hint = _STATUS_ERRORS.get(name, (StrideplanError, "unexpected status"))
    parts = [message or name]
    if context:
        parts.append(", ".join(f"{k}={v!r}" for k, v in context.items()))
    parts.append(hint)
    raise cls("; ".join(parts))


def as_real(value: object, name: str, error: type[StrideplanError] = InvalidArgumentError) -> float:
    """``value`` as a float if it is a real number (a Python or numpy int/float, a 0-d array),
    else raise ``error`` naming ``name``: ``float()`` alone also takes ``"0.4"`` and ``b"0.4"``.
    A real number too large for a float (``10**400``, a huge ``Fraction``) raises ``error`` too,
    not ``OverflowError``."""
    if type(value) is float:
        return value
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        try:
            return float(value)
        except OverflowError:
            msg = (
                f"{name} must be a real number a float can hold (|x| <= {sys.float_info.max:.4g}),"
                f" got a value of type {type(value).__name__} too large for one"
            )
            raise error(msg) from None
    if getattr(value, "shape", None) == () and getattr(value, "dtype", None) is not None:
        kind = value.dtype.kind  # type: ignore[attr-defined]
        if kind in "iuf":
            return float(value)  # type: ignore[arg-type]
    msg = f"{name} must be a real number, got {type(value).__name__} {value!r}"
    raise error(msg)


def as_finite(
    value: object, name: str, error: type[StrideplanError] = InvalidArgumentError
) -> float:
    """:func:`as_real` of ``value``, refused with :class:`NonFiniteError` when NaN or infinite."""
    v = as_real(value, name, error)
    if not math.isfinite(v):
        msg = f"{name} must be finite, got {v!r}"
        raise NonFiniteError(msg)
    return v


def as_positive(
    value: object,
    name: str,
    error: type[StrideplanError] = InvalidArgumentError,
    *,
    allow_zero: bool = False,
) -> float:
    """:func:`as_finite` of ``value``, refused with ``error`` when not ``> 0`` (``>= 0`` with
    ``allow_zero``)."""
    v = as_finite(value, name, error)
    if v < 0.0 or (v == 0.0 and not allow_zero):
        msg = f"{name} must be {'>= 0' if allow_zero else 'positive'}, got {v!r}"
        raise error(msg)
    return v
