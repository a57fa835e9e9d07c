"""The offline step: tabulate the SDFE coefficient sets over a leg's workspace (thesis 5.2.2).

On the stride primitive the joint rates are proportional to ``v`` and the accelerations to ``v^2``,
so each of the four SDFE points is exactly affine in ``v^2``; with a general shoulder velocity
``(vx, vy)`` and acceleration ``(ax, ay)`` they are a quadratic form in the velocity plus a linear
term in the acceleration (docs/design.md, "A fact worth using"). A table therefore stores, per cell
``(height row, position)``, the configuration-only maps ``T``/``Tinv`` and the six coefficient
vectors of ``F_za`` and ``F_zf``: it answers any speed in its range exactly (to float64 rounding).
The binary format is documented byte by byte in ``tables/README.md``.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import struct
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .chain import GRAVITY
from .envelope import (
    TORQUE_LIMIT_RANGE,
    Envelope,
    load_limit_value,
    sdfe_points,
    torque_limits,
)
from .errors import (
    HeightOutOfRangeError,
    InvalidLegError,
    NonFiniteError,
    ShapeError,
    TableFileError,
    TableLegError,
    TableShapeError,
    TableVersionError,
    UnreachableStateError,
    VelocityOutOfRangeError,
    as_real,
    raise_for_status,
)
from .leg import Leg
from .outputs import atomic_write
from .progress import Progress, ProgressArg, check_progress
from .stance import stance_arguments

if TYPE_CHECKING:
    from .supply import Supply

__all__ = [
    "FORMAT_VERSION",
    "FORMAT_VERSIONS",
    "MAGIC",
    "N_COEFFS",
    "N_COEFFS_V2",
    "SHIPPED_TABLES",
    "TABLE_MAX_COEFFICIENT",
    "TABLE_MAX_FRICTION",
    "TABLE_MAX_GRAVITY",
    "TABLE_MAX_LENGTH",
    "TABLE_MAX_SPEED",
    "TABLE_MIN_FRICTION",
    "TABLE_MIN_SPACING",
    "Table",
    "load_table",
    "shipped_table",
    "tabulate",
]

FloatArray = NDArray[np.float64]
MAGIC = b"SPTABLE\x00"
FORMAT_VERSION = 2  # the newest format this strideplan reads and writes
FORMAT_VERSIONS = (1, 2)  # the versions it reads and writes
N_COEFFS = 32  # coefficients per cell in version 1
N_COEFFS_V2 = 34  # version 2: version 1's 32, then the joint rates per unit forward speed
_NC = {1: N_COEFFS, 2: N_COEFFS_V2}
HEADER_BYTES = 136  # the fixed header of the format (tables/README.md, "Layout")
HEIGHT_TOL = 1e-9  # a height within this of a row uses that row alone [m]
#: Names of the tables shipped with strideplan (:func:`shipped_table`): what ``Planner("front")``
#: and ``strideplan plan --table front`` accept in place of a path.
SHIPPED_TABLES = ("front", "rear")
_HEADER = struct.Struct("<8sIIQIIII8d32s")
assert _HEADER.size == HEADER_BYTES
# Physical ranges of a table's fields, the C++ reader's (table_io.hpp; tables/README.md, step 8):
# a leg's workspace, speeds and forces lie far inside them, and inside them the planner's
# arithmetic stays finite. The torque limits have theirs in strideplan.envelope.TORQUE_LIMIT_RANGE.
#: Largest ``abs(x0)``, ``abs(x_{P-1})`` (the ends of the position grid) and ``abs(height)`` of a
#: row [m].
TABLE_MAX_LENGTH = float(_core.TABLE_MAX_LENGTH)
#: Smallest position spacing dx [m].
TABLE_MIN_SPACING = float(_core.TABLE_MIN_SPACING)
#: Largest v_max [m/s] (v_min lies in [0, v_max]).
TABLE_MAX_SPEED = float(_core.TABLE_MAX_SPEED)
#: Friction coefficient range [-]: ``TABLE_MIN_FRICTION <= mu <= TABLE_MAX_FRICTION``.
TABLE_MIN_FRICTION = float(_core.TABLE_MIN_FRICTION)
TABLE_MAX_FRICTION = float(_core.TABLE_MAX_FRICTION)
#: Largest gravity [m/s^2] (gravity lies in [0, TABLE_MAX_GRAVITY]).
TABLE_MAX_GRAVITY = float(_core.TABLE_MAX_GRAVITY)
#: Largest ``abs(coefficient)`` of a cell (SI units: forces [N], their speed and acceleration terms, T,
#: Tinv, joint rates).
TABLE_MAX_COEFFICIENT = float(_core.TABLE_MAX_COEFFICIENT)


def _pad8(n: int) -> int:
    return (n + 7) // 8 * 8


@dataclass(frozen=True, eq=False, repr=False)
class Table:
    """A tabulated leg workspace: heights x positions x coefficient sets.

    Attributes:
        heights: shoulder heights of the rows (H,) [m], strictly increasing.
        x0, dx, n_positions: the position grid ``x_i = x0 + i dx`` [m].
        v_min, v_max: the speed range the table answers [m/s].
        ts_max, tk_max: actuator torque limits used by the envelope test [N m].
        mu: friction coefficient.
        valid: (H, P) bool, cells the leg reaches.
        coeffs: (H, P, NC) float64 coefficient sets (layout in tables/README.md): NC = 32 in
            format version 1; 34 in version 2, whose last two are the actuated joint rates per
            unit forward shoulder speed (shoulder, knee) [rad/m], what a supply limit needs
            (:mod:`strideplan.supply`).
        leg_json: canonical JSON of the leg (``Leg.to_json()``).
    """

    heights: FloatArray
    x0: float
    dx: float
    n_positions: int
    v_min: float
    v_max: float
    ts_max: float
    tk_max: float
    mu: float
    valid: NDArray[np.bool_]
    coeffs: FloatArray
    leg_json: bytes
    gravity: float = GRAVITY
    _leg: list[Leg] = field(default_factory=list, repr=False)
    # The table loaded in the C++ core (_core_table), made on first use; not an init field, so
    # dataclasses.replace() gives the new table its own.
    _core_cache: list[Any] = field(default_factory=list, init=False, repr=False)

    # ------------------------------------------------------------ accessors
    @property
    def x(self) -> FloatArray:
        """Shoulder positions of the grid (P,) [m]."""
        return np.asarray(self.x0 + self.dx * np.arange(self.n_positions), dtype=np.float64)

    @property
    def format_version(self) -> int:
        """Format version of the table: 1 (32 coefficients per cell) or 2 (34, joint rates)."""
        return 2 if self.coeffs.shape[-1] == N_COEFFS_V2 else 1

    @property
    def n_heights(self) -> int:
        """Number of height rows."""
        return int(self.heights.shape[0])

    @property
    def leg(self) -> Leg:
        """The leg the table was made for."""
        if not self._leg:
            self._leg.append(Leg.from_dict(json.loads(self.leg_json)))
        return self._leg[0]

    @property
    def limits(self) -> tuple[float, float]:
        """``(ts_max, tk_max)`` [N m]."""
        return (self.ts_max, self.tk_max)

    def __repr__(self) -> str:
        hs = self.heights
        heights = (
            str(hs.tolist()) if hs.size <= 8 else f"[{hs[0]:g} .. {hs[-1]:g}] ({hs.size} rows)"
        )
        return (
            f"Table(leg={self.leg.name!r}, heights={heights}, "
            f"x=[{self.x0:.4f} .. {self.x[-1]:.4f}] ({self.n_positions} positions), "
            f"v=[{self.v_min}, {self.v_max}] m/s, valid={int(self.valid.sum())}/{self.valid.size})"
        )

    def _core_table(self) -> Any:
        """The table loaded in the C++ core (``_core.EnvelopeTable``), which answers every
        blend and envelope; made once from :meth:`to_bytes` for a table tabulated here."""
        if not self._core_cache:
            data = self.to_bytes()
            status, core = _core.load_table_from_memory(data)
            raise_for_status(status, _core.to_string(status), table="Table")
            self._core_cache.append(core)
        return self._core_cache[0]

    def __getstate__(self) -> dict[str, Any]:
        """The fields without the core table (rebuilt from the bytes on first use)."""
        state = dict(self.__dict__)
        state["_core_cache"] = []
        return state

    def _height_error(self, h: float) -> HeightOutOfRangeError:
        hs = self.heights
        return HeightOutOfRangeError(
            f"height {h} m is outside the table's rows [{hs[0]}, {hs[-1]}] m (by more than "
            f"{HEIGHT_TOL:g} m); plan inside them or tabulate more heights"
        )

    def row_blend(self, height: float) -> tuple[int, int, float]:
        """Rows and weight ``(r0, r1, w)`` answering ``height`` (tables/README.md rule, the C++
        ``TableView::locate_height``): ``(r, r, 0.0)`` on a row, else the rows around it."""
        h = as_real(height, "height [m]", HeightOutOfRangeError)
        status, row, w = self._core_table().locate_height(h)
        if status != _core.Status.Ok:
            raise self._height_error(h)
        return int(row), int(row) if w == 0.0 else int(row) + 1, float(w)

    def cells(self, height: float) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Blended coefficient sets (P, NC) and validity (P,) at ``height`` (from the C++ core:
        the rows' own on a row, else ``(1 - w) c_r + w c_{r+1}``, valid where both are)."""
        h = as_real(height, "height [m]", HeightOutOfRangeError)
        status, c, ok = self._core_table().cells(h)
        if status != _core.Status.Ok:
            raise self._height_error(h)
        return c, ok

    def joint_rates(self, height: float, velocity: float) -> FloatArray:
        """Actuated joint rates (P, 2) [rad/s] along the x grid on the stride primitive at
        ``height`` and forward speed ``velocity``: a version-2 table's rates per unit speed
        (blended between rows as every coefficient) times ``velocity``; zeros at invalid cells.
        From the C++ core, as :meth:`strideplan.Planner.joint_rates`.

        Raises:
            TableNoJointRatesError: a version-1 table.
            HeightOutOfRangeError: ``height`` outside the table's rows.
        """
        h = as_real(height, "height [m]", HeightOutOfRangeError)
        status, rates = self._core_table().joint_rates(h, float(velocity))
        if status == _core.Status.ErrorHeightOutOfRange:
            raise self._height_error(h)
        raise_for_status(status, _core.to_string(status), format_version=self.format_version)
        return np.asarray(rates)

    def exact_row(self, height: float) -> Table:
        """A one-row table at ``height`` from the leg's direct dynamics: this table's leg, position
        grid, speeds, torque limits and format version, its row tabulated at exactly that height,
        so it answers that height as a row does (exact to float64 rounding) where this table
        blends two rows; what ``Planner(..., between_rows="exact")`` plans on between rows
        (docs/tables.md).

        Raises:
            HeightOutOfRangeError: ``height`` outside this table's rows.
        """
        h = as_real(height, "height [m]", HeightOutOfRangeError)
        self.row_blend(h)  # raises for a height outside the rows
        c, ok = _row_coefficients(self.leg, np.array([h]), self.x, self.format_version)
        return Table(
            np.array([h]),
            self.x0,
            self.dx,
            self.n_positions,
            self.v_min,
            self.v_max,
            self.ts_max,
            self.tk_max,
            self.mu,
            ok.reshape(1, self.n_positions),
            c.reshape(1, self.n_positions, -1),
            self.leg_json,
            self.gravity,
            [self.leg],
        )

    def check_velocity(self, v: float) -> None:
        """Raise :class:`VelocityOutOfRangeError` unless ``v_min <= v <= v_max``."""
        if not np.isfinite(v) or v < self.v_min or v > self.v_max:
            raise VelocityOutOfRangeError(
                f"speed {v} m/s is outside the table's range [{self.v_min}, {self.v_max}] m/s; "
                "tabulate a wider speed range"
            )

    def f_zf(self, height: float, velocity: float) -> FloatArray:
        """``F_zf`` on the stride primitive along the x grid (P, 2) [N] (zeros at invalid cells):
        ``F_zf,P0 + v^2 F_zf,Pxx`` of the core's blended cells, the planner's ``F_zf`` bit for bit.

        The body force that only moves the leg; add a foot-force profile to it to demand forces
        the leg can start and end a stride with (``demand = F_zf[k : k + s] + foot``).
        """
        velocity = as_real(velocity, "velocity [m/s]", VelocityOutOfRangeError)
        self.check_velocity(velocity)
        c, ok = self.cells(height)
        out = c[:, 8:10] + velocity * velocity * c[:, 10:12]
        out[~ok] = 0.0
        return out

    def envelope(
        self,
        height: float,
        i: int,
        v: float,
        vy: float = 0.0,
        ax: float = 0.0,
        ay: float = 0.0,
        *,
        supply: Supply | None = None,
        limits: tuple[float, float] | None = None,
        load_limit: float | None = None,
    ) -> Envelope:
        """The SDFE of cell ``i`` at ``height`` and shoulder state from the coefficient sets.

        ``limits``: torque limits in use (e.g. a thermal budget), default the table's: two
        numbers in :data:`strideplan.envelope.TORQUE_LIMIT_RANGE` [N m] (InvalidArgumentError
        otherwise).
        ``load_limit`` [N]: the structural load limit along the leg ``u . d <= load_limit``, as
        the planner's with the same limit, ``u`` from the stored state ``(x_i, height)``
        (docs/structural-load.md; LoadLimitError for a bad one).
        ``supply``: add the supply limit at this state's joint rates (a version-2 table, on the
        stride primitive: ``vy = ax = ay = 0``): the envelope's torque box becomes the interval of
        :func:`strideplan.supply.torque_interval`, as the planner's with the same supply.
        """
        load_max = load_limit_value(load_limit)
        ts, tk = torque_limits(limits, "limits") if limits is not None else self.limits
        self.check_velocity(float(np.hypot(v, vy)))
        if not 0 <= i < self.n_positions:
            raise IndexError(f"position index {i} outside 0..{self.n_positions - 1}")
        h = as_real(height, "height [m]", HeightOutOfRangeError)
        core = self._core_table()
        status, env = core.envelope(h, int(i), float(v), float(vy), float(ax), float(ay))
        if status == _core.Status.ErrorHeightOutOfRange:
            raise self._height_error(h)
        raise_for_status(status, _core.to_string(status), v=v, vy=vy, ax=ax, ay=ay)
        if not env.valid:
            raise UnreachableStateError(
                f"cell {i} (x = {self.x[i]:.4f} m) at height {height} m is not a valid state"
            )
        lo = hi = None
        if supply is not None:
            from .supply import torque_interval

            if vy != 0.0 or ax != 0.0 or ay != 0.0:
                raise ValueError("a supply limit is tabulated on the stride primitive only")
            rates = self.joint_rates(h, v)[i]
            lo, hi = torque_interval(supply, rates, (ts, tk), table_limits=self.limits)
        return Envelope(
            np.array(env.F_zf, dtype=np.float64),
            np.array(env.F_za, dtype=np.float64),
            np.array(env.T, dtype=np.float64),
            np.array(env.Tinv, dtype=np.float64),
            float(ts),
            float(tk),
            self.mu,
            lo,
            hi,
            load_max,
            np.array(env.axis, dtype=np.float64),
        )

    # ------------------------------------------------------------ file I/O
    def to_bytes(self) -> bytes:
        """The table file's bytes (format version 1 or 2 as :attr:`format_version`,
        tables/README.md)."""
        h, p = self.n_heights, self.n_positions
        version = self.format_version
        header = _HEADER.pack(
            MAGIC,
            version,
            0,
            _file_size(h, p, len(self.leg_json), version),
            h,
            p,
            _NC[version],
            len(self.leg_json),
            self.x0,
            self.dx,
            self.v_min,
            self.v_max,
            self.ts_max,
            self.tk_max,
            self.mu,
            self.gravity,
            hashlib.sha256(self.leg_json).digest(),
        )
        valid = self.valid.astype(np.uint8).tobytes()
        body = b"".join(
            [
                header,
                self.heights.astype("<f8").tobytes(),
                valid + b"\x00" * (_pad8(len(valid)) - len(valid)),
                np.ascontiguousarray(self.coeffs, dtype="<f8").tobytes(),
                self.leg_json + b"\x00" * (_pad8(len(self.leg_json)) - len(self.leg_json)),
            ]
        )
        return body + struct.pack("<II", zlib.crc32(body) & 0xFFFFFFFF, 0)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the table to ``path`` (conventionally ``*.sptable``) atomically, replacing an
        existing file; returns the path. The folder must exist
        (:class:`~strideplan.errors.OutputPathError`)."""
        data = self.to_bytes()
        return atomic_write(path, lambda fh: fh.write(data))

    @classmethod
    def from_bytes(cls, data: bytes) -> Table:
        """Parse a table's bytes, raising a specific ``Table*Error`` for each problem (the C++
        reader, ``strideplan::load_table_from_memory``: the numbered checks of tables/README.md),
        then the leg description (step 10: :class:`~strideplan.errors.TableLegError`).

        ``data`` may be longer than the table (a memory region): bytes after the header's
        ``file_size`` are ignored. :func:`load_table` rejects them in a file.
        """
        data = bytes(data)
        status, core = _core.load_table_from_memory(data)
        _raise_for_table_status(status, data[:HEADER_BYTES], bytes=len(data))
        return cls._from_core(core)

    @classmethod
    def _from_core(cls, core: Any) -> Table:
        """The Table of a loaded ``_core.EnvelopeTable``: its arrays, its leg (step 10 of
        tables/README.md) and itself for the blends."""
        leg_json = bytes(core.leg_json_bytes)
        leg = _leg_of(leg_json)
        table = cls(
            np.asarray(core.heights, dtype=np.float64),
            float(core.x0),
            float(core.dx),
            int(core.n_positions),
            float(core.v_min),
            float(core.v_max),
            float(core.ts_max),
            float(core.tk_max),
            float(core.mu),
            np.asarray(core.valid, dtype=bool),
            np.asarray(core.coeffs, dtype=np.float64),
            leg_json,
            float(core.gravity),
            [leg],
        )
        table._core_cache.append(core)
        return table


def _leg_of(leg_json: bytes) -> Leg:
    """The Leg a table's description builds (tables/README.md, step 10), else
    :class:`~strideplan.errors.TableLegError` naming the field and why."""
    try:
        description = json.loads(leg_json.decode("utf-8"))
        if not isinstance(description, dict):
            msg = f"a JSON {type(description).__name__}, not an object"
            raise InvalidLegError(msg)
        return Leg.from_dict(description)
    # Anything the bytes can make the decoder or Leg raise (the JSON nested too deep included).
    except (ValueError, TypeError, LookupError, AttributeError, RecursionError) as exc:
        msg = (
            f"the table's leg description (leg_json, {len(leg_json)} bytes) builds no leg: "
            f"{type(exc).__name__}: {exc}; regenerate the table (strideplan tabulate)"
        )
        raise TableLegError(msg) from None


def _file_size(h: int, p: int, leg_len: int, version: int = 1) -> int:
    nc = _NC[version]
    return HEADER_BYTES + 8 * h + _pad8(h * p) + 8 * h * p * nc + _pad8(leg_len) + 8


def load_table(path: str | os.PathLike[str]) -> Table:
    """Read a ``.sptable`` file (see :meth:`Table.from_bytes` for the errors it raises).

    The file must hold exactly ``file_size`` bytes (``TableShapeError`` otherwise): the C++
    ``strideplan::load_table``, which reads the header first and then at most ``file_size``
    bytes and one more. A path that is no regular file (a FIFO, a device, a directory) or holds
    a NUL byte raises :class:`~strideplan.errors.TableFileError` without reading it.
    """
    name = os.fspath(path)
    if isinstance(name, bytes):
        name = os.fsdecode(name)
    if "\0" in name:
        msg = f"table path {name!r} holds a NUL byte: no file has that name; check the path"
        raise TableFileError(msg)
    status, core = _core.load_table(name)
    if status != _core.Status.Ok:
        header, actual = _file_header(name)  # raises TableFileError for what cannot be read
        if status == _core.Status.ErrorTableShape and len(header) == HEADER_BYTES:
            size = _HEADER.unpack(header)[3]
            if actual > size:
                msg = (
                    f"{name!r} holds {actual} bytes: {actual - size} trailing bytes after the "
                    f"table's file_size {size}; a wrong or damaged file: regenerate it"
                )
                raise TableShapeError(msg)
        _raise_for_table_status(status, header, path=name)
    return Table._from_core(core)


_FILE_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _file_header(name: str) -> tuple[bytes, int]:
    """The first :data:`HEADER_BYTES` bytes of the file ``name`` and its size, to explain the C++
    reader's verdict; :class:`~strideplan.errors.TableFileError` if it is no regular file or
    cannot be read. Opened without blocking (a FIFO without a writer would block the open)."""
    try:
        fd = os.open(name, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        msg = f"cannot read table file {name!r}: {exc.strerror}"
        raise TableFileError(msg) from exc
    chunks: list[bytes] = []
    try:
        st = os.fstat(fd)
        regular = stat.S_ISREG(st.st_mode)
        while regular and sum(map(len, chunks)) < HEADER_BYTES:
            chunk = os.read(fd, HEADER_BYTES - sum(map(len, chunks)))
            if not chunk:
                break
            chunks.append(chunk)
    except OSError as exc:
        msg = f"cannot read table file {name!r}: {exc.strerror}"
        raise TableFileError(msg) from exc
    finally:
        os.close(fd)
    if not regular:
        kind = next((k for test, k in _FILE_KINDS if test(st.st_mode)), "not a regular file")
        msg = f"{name!r} is {kind}, not a table file; give the path of a .sptable file"
        raise TableFileError(msg)
    return b"".join(chunks), st.st_size


def _raise_for_table_status(status: Any, header: bytes, **context: object) -> None:
    """Raise the ``Table*Error`` of the C++ reader's ``status`` (nothing for Ok); a table the
    reader found inconsistent or non-finite also shows its header's fields, and the first of them
    outside its physical range (step 8), to say what is off."""
    if (
        status in (_core.Status.ErrorTableShape, _core.Status.ErrorTableNonFinite)
        and len(header) == HEADER_BYTES
    ):
        (_, _, flags, size, h, p, nc, leg_len, x0, dx, v_min, v_max, ts, tk, mu, grav, _) = (
            _HEADER.unpack(header)
        )
        if status == _core.Status.ErrorTableShape:
            problem = _header_range_problem(p, x0, dx, v_min, v_max, (ts, tk), mu, grav)
            if problem is not None:
                context["out_of_range"] = problem
        context["header"] = (
            f"flags {flags}, H={h}, P={p}, NC={nc}, L={leg_len}, file_size {size}, x0 {x0!r}, "
            f"dx {dx!r}, speeds [{v_min!r}, {v_max!r}] m/s, torque limits ({ts!r}, {tk!r}) N m, "
            f"friction {mu!r}, gravity {grav!r}"
        )
    raise_for_status(status, _core.to_string(status), **context)


def _header_range_problem(
    p: int,
    x0: float,
    dx: float,
    v_min: float,
    v_max: float,
    limits: tuple[float, float],
    mu: float,
    gravity: float,
) -> str | None:
    """The first header real outside its physical range (tables/README.md, step 8, in its
    order), said with the range; None when they all lie inside theirs."""
    length, (t_lo, t_hi) = TABLE_MAX_LENGTH, TORQUE_LIMIT_RANGE
    x_last = x0 + float(p - 1) * dx if p >= 1 else x0
    checks = (
        (dx >= TABLE_MIN_SPACING, f"dx {dx!r} m below {TABLE_MIN_SPACING:g} m"),
        (-length <= x0 <= length, f"x0 {x0!r} m outside [-{length:g}, {length:g}] m"),
        (-length <= x_last <= length, f"x_P-1 {x_last!r} m outside [-{length:g}, {length:g}] m"),
        (
            0.0 <= v_min <= v_max <= TABLE_MAX_SPEED,
            f"speeds [{v_min!r}, {v_max!r}] m/s not inside [0, {TABLE_MAX_SPEED:g}] m/s",
        ),
        (
            all(t_lo <= t <= t_hi for t in limits),
            f"torque limits {limits} N m outside [{t_lo:g}, {t_hi:g}] N m",
        ),
        (
            TABLE_MIN_FRICTION <= mu <= TABLE_MAX_FRICTION,
            f"friction {mu!r} outside [{TABLE_MIN_FRICTION:g}, {TABLE_MAX_FRICTION:g}]",
        ),
        (
            0.0 <= gravity <= TABLE_MAX_GRAVITY,
            f"gravity {gravity!r} m/s^2 outside [0, {TABLE_MAX_GRAVITY:g}] m/s^2",
        ),
    )
    return next((what for ok, what in checks if not ok), None)


def shipped_table(name: str = "front") -> Path:
    """Path of a table shipped with strideplan: ``"front"`` or ``"rear"`` (or a file name).

    Installed wheels carry them in ``strideplan/tables``; a source checkout in ``tables/``.
    """
    fname = name if name.endswith(".sptable") else f"{name}_leg.sptable"
    here = Path(__file__).resolve().parent
    for folder in (here / "tables", here.parents[1] / "tables"):
        if (folder / fname).is_file():
            return folder / fname
    names = " and ".join(repr(n) for n in SHIPPED_TABLES)
    files = ", ".join(f"tables/{n}_leg.sptable" for n in SHIPPED_TABLES)
    raise TableFileError(f"no shipped table {fname!r}; shipped tables are {names} ({files})")


def _cell_coefficients(
    leg: Leg, x: FloatArray, h: FloatArray
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Coefficient sets (N, 32) and validity (N,) of the table cells at states ``(x, h)``.

    ``P(s) = P0 + Pxx vx^2 + Pxy vx vy + Pyy vy^2 + Pax ax + Pay ay`` is recovered exactly from
    the SDFE points at rest, at ``vx = 1``, ``vy = 1``, ``vx = vy = 1``, ``ax = 1`` and ``ay = 1``:
    six evaluations of the stance equations and their differences, in the compiled core
    (``_core.stance_coefficients``; layout in tables/README.md).
    """
    _, valid, args = stance_arguments(leg, x, h)
    status, coeffs = _core.stance_coefficients(*args)
    if status != _core.Status.Ok:
        raise ValueError(f"stance_coefficients failed: {status}")
    return coeffs, np.asarray(valid, dtype=bool)


def _row_coefficients(
    leg: Leg, heights: FloatArray, grid: FloatArray, format_version: int
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Coefficient sets (rows * P, NC) and validity of the cells of some height rows."""
    hh = np.repeat(heights, grid.size)
    xx = np.tile(grid, heights.size)
    c, ok = _cell_coefficients(leg, xx, hh)
    if format_version == 2:
        # Joint rates per unit forward speed: the rates at vx = 1 (they are linear in v).
        rates = sdfe_points(leg, xx, hh, 1.0)["ud"]
        c = np.concatenate([c, np.where(ok[:, None], rates, 0.0)], axis=1)
    return c, ok


def _reachable_heights(leg: Leg, n: int = 301) -> tuple[float, float]:
    """The lowest and highest shoulder heights [m] at which ``leg`` reaches some position, on an
    ``n x n`` scan of ``(x, h)`` over its reach (a resolution of ``2 reach / (n - 1)``)."""
    from .stance import solve_ik

    reach = sum(lk.length for lk in leg.links)
    xs = np.linspace(-reach, reach, n)
    xx, hh = np.meshgrid(xs, xs)
    _, ok = solve_ik(leg, xx.ravel(), hh.ravel())
    rows = xs[np.asarray(ok, dtype=bool).reshape(n, n).any(axis=1)]
    return float(rows.min()), float(rows.max())


def _empty_row_error(leg: Leg, h: float, grid: FloatArray) -> UnreachableStateError:
    """The error of a height row none of whose positions the leg reaches: the height, the leg's
    reachable heights or, at a reachable height, its reachable positions against the grid's."""
    from .stance import reachable_x

    where = f"[{grid[0]:.4f}, {grid[-1]:.4f}] m"
    try:
        lo, hi = reachable_x(leg, h)
    except UnreachableStateError:
        h_lo, h_hi = _reachable_heights(leg)
        return UnreachableStateError(
            f"height {h:g} m: the {leg.name} leg reaches no shoulder position at that height "
            f"(it reaches heights of about {h_lo:.3f} to {h_hi:.3f} m), so its row would hold no "
            "valid cell; drop it from heights"
        )
    return UnreachableStateError(
        f"height {h:g} m: none of the {grid.size} positions x in {where} is reachable (the "
        f"{leg.name} leg reaches x in [{lo:.4f}, {hi:.4f}] m at that height), so its row would "
        "hold no valid cell; drop the height or tabulate an x range that overlaps the reachable one"
    )


def tabulate(
    leg: Leg,
    heights: Sequence[float] | ArrayLike,
    velocities: Sequence[float] | ArrayLike,
    x: ArrayLike,
    *,
    limits: tuple[float, float] | None = None,
    progress: ProgressArg = False,
    format_version: int = 1,
) -> Table:
    """Tabulate the SDFE of ``leg`` over shoulder heights and positions (the offline step).

    Args:
        leg: the leg design.
        heights: shoulder heights of the rows [m], strictly increasing.
        velocities: forward speeds the table must answer [m/s]; the table answers every speed in
            ``[min, max]`` exactly (the coefficient sets are exact in ``v^2``).
        x: shoulder positions, equally spaced and increasing (``np.linspace(a, b, p)``) [m].
        limits: actuator torque limits ``(ts_max, tk_max)`` [N m]; defaults to the leg's peak
            limits (pass thermal-limit torques from :mod:`strideplan.thermal` instead).
        progress: report the height rows done: True for a bar on stderr, or a callable
            ``progress(done, total)`` (:mod:`strideplan.progress`).
        format_version: 1 (default; the shipped tables' format) or 2, which adds per cell the
            actuated joint rates per unit forward speed that a supply limit needs
            (:mod:`strideplan.supply`).

    Raises:
        UnreachableStateError: the leg reaches none of the positions ``x`` at one of the heights
            (the message names it and the leg's reachable heights, or its positions there).
        ShapeError, NonFiniteError, HeightOutOfRangeError, VelocityOutOfRangeError,
            TableVersionError: bad arguments, or ones outside a table's physical ranges
            (:data:`TABLE_MAX_LENGTH` and the other ``TABLE_*`` constants, tables/README.md).
        InvalidLegError: the leg's friction or coefficients outside a table's ranges.
    """
    check_progress(progress)
    if format_version not in FORMAT_VERSIONS:
        raise TableVersionError(
            f"format_version must be one of {FORMAT_VERSIONS}, got {format_version!r}"
        )
    nc = _NC[format_version]
    hs = np.asarray(heights, dtype=float)
    vs = np.asarray(velocities, dtype=float)
    xs = np.asarray(x, dtype=float)
    for name, arr in (("heights", hs), ("velocities", vs), ("x", xs)):
        if arr.ndim != 1 or arr.size == 0:
            raise ShapeError(f"{name} must be a non-empty 1-D sequence, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise NonFiniteError(f"{name} must be finite")
    if np.any(np.diff(hs) <= 0):
        raise ShapeError("heights must be strictly increasing")
    length = TABLE_MAX_LENGTH
    if np.any(np.abs(hs) > length):
        msg = f"heights must lie in [-{length:g}, {length:g}] m (a table's range), got {hs}"
        raise HeightOutOfRangeError(msg)
    if np.any(vs < 0) or np.any(vs > TABLE_MAX_SPEED):
        msg = (
            f"velocities must lie in [0, {TABLE_MAX_SPEED:g}] m/s (forward speed of the "
            f"shoulder, a table's range), got {vs}"
        )
        raise VelocityOutOfRangeError(msg)
    if xs.size < 2:
        raise ShapeError("x needs at least 2 positions")
    steps = np.diff(xs)
    dx = float((xs[-1] - xs[0]) / (xs.size - 1))
    if dx <= 0 or np.max(np.abs(steps - dx)) > 1e-9 * max(1.0, abs(dx)):
        raise ShapeError("x must be equally spaced and increasing (use np.linspace)")
    x_last = float(xs[0]) + float(xs.size - 1) * dx  # the grid's end as the readers compute it
    if dx < TABLE_MIN_SPACING or abs(float(xs[0])) > length or abs(x_last) > length:
        msg = (
            f"x must lie in [-{length:g}, {length:g}] m with a spacing of at least "
            f"{TABLE_MIN_SPACING:g} m (a table's range), got [{xs[0]}, {x_last}] m every {dx} m"
        )
        raise ShapeError(msg)
    if not TABLE_MIN_FRICTION <= leg.friction <= TABLE_MAX_FRICTION:
        msg = (
            f"the leg's friction {leg.friction} is outside a table's range "
            f"[{TABLE_MIN_FRICTION:g}, {TABLE_MAX_FRICTION:g}]"
        )
        raise InvalidLegError(msg)
    ts, tk = torque_limits(limits if limits is not None else leg.torque_limits)
    coeffs = np.zeros((hs.size, xs.size, nc))
    valid = np.zeros((hs.size, xs.size), dtype=bool)
    grid = xs[0] + dx * np.arange(xs.size)  # the grid the file describes: x_i = x0 + i dx
    # Every row at once; with progress, batches of ~4096 cells so that the report moves.
    per_chunk = max(1, 4096 // xs.size) if progress else hs.size
    chunks = [range(r, min(r + per_chunk, hs.size)) for r in range(0, hs.size, per_chunk)]
    with Progress(progress, hs.size, f"tabulate {leg.name}", "row") as bar:
        for rows in chunks:
            c, ok = _row_coefficients(leg, hs[rows.start : rows.stop], grid, format_version)
            coeffs[rows.start : rows.stop] = c.reshape(len(rows), xs.size, nc)
            valid[rows.start : rows.stop] = ok.reshape(len(rows), xs.size)
            bar.step(len(rows))
    empty = np.flatnonzero(~valid.any(axis=1))
    if empty.size:
        raise _empty_row_error(leg, float(hs[empty[0]]), grid)
    largest = float(np.max(np.abs(coeffs)))
    if not largest <= TABLE_MAX_COEFFICIENT:
        msg = (
            f"the {leg.name} leg's coefficients reach {largest:g} (forces [N], lever arms), "
            f"beyond a table's range of {TABLE_MAX_COEFFICIENT:g}; check the leg's units"
        )
        raise InvalidLegError(msg)
    x0 = float(xs[0])
    return Table(
        hs.copy(),
        x0,
        dx,
        int(xs.size),
        float(vs.min()),
        float(vs.max()),
        float(ts),
        float(tk),
        leg.friction,
        valid,
        coeffs,
        leg.to_json(),
    )
