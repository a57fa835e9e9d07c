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
import struct
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .envelope import (
    TORQUE_LIMIT_RANGE,
    Envelope,
    load_limit_value,
    sdfe_points,
    torque_limit_valid,
    torque_limits,
)
from .errors import (
    HeightOutOfRangeError,
    NonFiniteError,
    ShapeError,
    TableChecksumError,
    TableFileError,
    TableMagicError,
    TableNonFiniteError,
    TableShapeError,
    TableTruncatedError,
    TableVersionError,
    UnreachableStateError,
    VelocityOutOfRangeError,
    as_real,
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
HEADER_BYTES = 136
HEIGHT_TOL = 1e-9  # a height within this of a row uses that row alone [m]
#: Names of the tables shipped with strideplan (:func:`shipped_table`): what ``Planner("front")``
#: and ``strideplan plan --table front`` accept in place of a path.
SHIPPED_TABLES = ("front", "rear")
_HEADER = struct.Struct("<8sIIQIIII8d32s")
assert _HEADER.size == HEADER_BYTES

# Cell layout (tables/README.md): (slice, key, term) for the coefficient vectors.
_ZA = {"P0": 4, "xx": 6, "xy": 16, "yy": 18, "ax": 20, "ay": 22}
_ZF = {"P0": 8, "xx": 10, "xy": 24, "yy": 26, "ax": 28, "ay": 30}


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
    gravity: float = 9.81
    _leg: list[Leg] = field(default_factory=list, repr=False)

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

    def row_blend(self, height: float) -> tuple[int, int, float]:
        """Rows and weight ``(r0, r1, w)`` answering ``height`` (tables/README.md rule)."""
        h = as_real(height, "height [m]", HeightOutOfRangeError)
        hs = self.heights
        # The C++ TableView::locate_height rule, step for step: the first row within HEIGHT_TOL
        # alone, else the two rows strictly around h, else out of range.
        if np.isfinite(h):
            on_row = np.flatnonzero(np.abs(h - hs) <= HEIGHT_TOL)
            if on_row.size:
                r = int(on_row[0])
                return r, r, 0.0
            if hs[0] < h < hs[-1]:
                r0 = int(np.searchsorted(hs, h) - 1)
                w = (h - hs[r0]) / (hs[r0 + 1] - hs[r0])
                return r0, r0 + 1, float(w)
        raise HeightOutOfRangeError(
            f"height {h} m is outside the table's rows [{hs[0]}, {hs[-1]}] m (by more than "
            f"{HEIGHT_TOL:g} m); plan inside them or tabulate more heights"
        )

    def cells(self, height: float) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Blended coefficient sets (P, NC) and validity (P,) at ``height``."""
        r0, r1, w = self.row_blend(height)
        if r0 == r1:
            return self.coeffs[r0].copy(), self.valid[r0].copy()
        c = (1.0 - w) * self.coeffs[r0] + w * self.coeffs[r1]
        return c, self.valid[r0] & self.valid[r1]

    def check_velocity(self, v: float) -> None:
        """Raise :class:`VelocityOutOfRangeError` unless ``v_min <= v <= v_max``."""
        if not np.isfinite(v) or v < self.v_min or v > self.v_max:
            raise VelocityOutOfRangeError(
                f"speed {v} m/s is outside the table's range [{self.v_min}, {self.v_max}] m/s; "
                "tabulate a wider speed range"
            )

    def f_zf(self, height: float, velocity: float) -> FloatArray:
        """``F_zf`` on the stride primitive along the x grid (P, 2) [N] (zeros at invalid cells).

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

        ``limits``: torque limits in use (e.g. a thermal budget), default the table's.
        ``load_limit`` [N]: the structural load limit ``d_y <= load_limit``, as the planner's
        with the same limit (docs/structural-load.md; LoadLimitError for a bad one).
        ``supply``: add the supply limit at this state's joint rates (a version-2 table, on the
        stride primitive: ``vy = ax = ay = 0``): the envelope's torque box becomes the interval of
        :func:`strideplan.supply.torque_interval`, as the planner's with the same supply.
        """
        load_max = load_limit_value(load_limit)
        self.check_velocity(float(np.hypot(v, vy)))
        if not 0 <= i < self.n_positions:
            raise IndexError(f"position index {i} outside 0..{self.n_positions - 1}")
        c, ok = self.cells(height)
        if not ok[i]:
            raise UnreachableStateError(
                f"cell {i} (x = {self.x[i]:.4f} m) at height {height} m is not a valid state"
            )
        cell = c[i]
        basis = {"P0": 1.0, "xx": v * v, "xy": v * vy, "yy": vy * vy, "ax": ax, "ay": ay}
        f_za = sum(basis[k] * cell[j : j + 2] for k, j in _ZA.items())
        f_zf = sum(basis[k] * cell[j : j + 2] for k, j in _ZF.items())
        ts, tk = limits if limits is not None else self.limits
        lo = hi = None
        if supply is not None:
            from .supply import joint_rates, torque_interval

            if vy != 0.0 or ax != 0.0 or ay != 0.0:
                raise ValueError("a supply limit is tabulated on the stride primitive only")
            rates = joint_rates(self, height, v)[i]
            lo, hi = torque_interval(supply, rates, (ts, tk), table_limits=self.limits)
        return Envelope(
            np.asarray(f_zf),
            np.asarray(f_za),
            cell[12:16].reshape(2, 2).copy(),
            cell[0:4].reshape(2, 2).copy(),
            float(ts),
            float(tk),
            self.mu,
            lo,
            hi,
            load_max,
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
        """Parse a table's bytes, raising a specific ``Table*Error`` for each problem.

        ``data`` may be longer than the table (a memory region): bytes after the header's
        ``file_size`` are ignored. :func:`load_table` rejects them in a file.
        """
        return cls._parse(bytes(data), whole_file=False)

    @classmethod
    def _parse(cls, data: bytes, *, whole_file: bool) -> Table:
        if len(data) < HEADER_BYTES or data[:8] != MAGIC:
            raise TableMagicError(
                "not a strideplan table: the file does not start with the magic bytes "
                "'SPTABLE\\0'; pass a .sptable written by strideplan"
            )
        fields = _HEADER.unpack_from(data)
        (
            _,
            version,
            flags,
            file_size,
            h,
            p,
            nc,
            leg_len,
            x0,
            dx,
            v_min,
            v_max,
            ts,
            tk,
            mu,
            grav,
            leg_sha,
        ) = fields
        if version not in FORMAT_VERSIONS:
            raise TableVersionError(
                f"table format version {version} is not supported (this strideplan reads "
                f"versions {FORMAT_VERSIONS}); regenerate the table with `strideplan tabulate`"
            )
        # The numbered checks of tables/README.md, in their order (the C++ reader's order).
        # 3. the bytes announced are present
        if len(data) < file_size:
            raise TableTruncatedError(
                f"the table is truncated: {len(data)} bytes, the header announces {file_size}; "
                "copy or regenerate the file"
            )
        # 4. room for a header and the CRC trailer
        if file_size < HEADER_BYTES + 8:
            raise TableShapeError(
                f"inconsistent table header: file_size {file_size} is smaller than a header and "
                f"its CRC trailer ({HEADER_BYTES + 8} bytes); regenerate the table"
            )
        # 5. checksum
        crc_stored = struct.unpack_from("<I", data, file_size - 8)[0]
        if zlib.crc32(data[: file_size - 8]) & 0xFFFFFFFF != crc_stored:
            raise TableChecksumError(
                "the table's CRC-32 does not match its contents: the file is corrupt; copy or "
                "regenerate it"
            )
        # 6. structure: flags, sizes, file_size from them (and of the whole file)
        problems = []
        if flags != 0:
            problems.append(f"flags = {flags} (must be 0)")
        if h < 1 or p < 2 or nc != _NC[version]:
            problems.append(
                f"sizes H={h}, P={p}, NC={nc} (need H >= 1, P >= 2, NC = {_NC[version]} in "
                f"version {version})"
            )
        elif file_size != _file_size(h, p, leg_len, version):
            problems.append(
                f"file_size {file_size} != {_file_size(h, p, leg_len, version)} from H, P, L"
            )
        elif whole_file and len(data) != file_size:
            problems.append(
                f"the file holds {len(data)} bytes, its header {file_size}: trailing bytes mean "
                "a wrong or damaged file"
            )
        if problems:
            raise TableShapeError("inconsistent table header: " + "; ".join(problems))
        off = HEADER_BYTES
        heights = np.frombuffer(data, "<f8", h, off).astype(float)
        off += 8 * h
        valid_raw = np.frombuffer(data, np.uint8, h * p, off)
        off += _pad8(h * p)
        coeffs = np.frombuffer(data, "<f8", h * p * nc, off).astype(float).reshape(h, p, nc)
        off += 8 * h * p * nc
        leg_json = data[off : off + leg_len]
        # 7. every real finite
        reals = np.array([x0, dx, v_min, v_max, ts, tk, mu, grav])
        if not (
            np.all(np.isfinite(reals))
            and np.all(np.isfinite(heights))
            and np.all(np.isfinite(coeffs))
        ):
            raise TableNonFiniteError("the table holds a NaN or infinite value; regenerate it")
        # 8. parameters
        if not (
            dx > 0
            and 0 <= v_min <= v_max
            and torque_limit_valid(ts)
            and torque_limit_valid(tk)
            and mu > 0
            and np.all(np.diff(heights) > 0)
            and np.all(valid_raw <= 1)
        ):
            raise TableShapeError(
                "inconsistent table parameters (dx > 0, increasing heights, 0 <= v_min <= v_max, "
                f"torque limits in [{TORQUE_LIMIT_RANGE[0]:g}, {TORQUE_LIMIT_RANGE[1]:g}] N m, "
                "positive "
                f"friction, valid flags 0/1 required; got dx={dx!r}, v=[{v_min!r}, {v_max!r}], "
                f"limits=({ts!r}, {tk!r}), mu={mu!r}); regenerate the table"
            )
        # 9. the leg description matches its SHA-256
        if hashlib.sha256(leg_json).digest() != leg_sha:
            raise TableShapeError("the leg description does not match its SHA-256 in the header")
        return cls(
            heights,
            float(x0),
            float(dx),
            int(p),
            float(v_min),
            float(v_max),
            float(ts),
            float(tk),
            float(mu),
            valid_raw.astype(bool).reshape(h, p),
            coeffs,
            bytes(leg_json),
            float(grav),
        )


def _file_size(h: int, p: int, leg_len: int, version: int = 1) -> int:
    nc = _NC[version]
    return HEADER_BYTES + 8 * h + _pad8(h * p) + 8 * h * p * nc + _pad8(leg_len) + 8


def load_table(path: str | os.PathLike[str]) -> Table:
    """Read a ``.sptable`` file (see :meth:`Table.from_bytes` for the errors it raises).

    The file must hold exactly ``file_size`` bytes (``TableShapeError`` otherwise), as for the
    C++ ``strideplan::load_table``.
    """
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise TableFileError(f"cannot read table file {os.fspath(path)!r}: {exc.strerror}") from exc
    return Table._parse(data, whole_file=True)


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
        ShapeError, NonFiniteError, VelocityOutOfRangeError, TableVersionError: bad arguments.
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
    if np.any(vs < 0):
        raise VelocityOutOfRangeError("velocities must be >= 0 (forward speed of the shoulder)")
    if xs.size < 2:
        raise ShapeError("x needs at least 2 positions")
    steps = np.diff(xs)
    dx = float((xs[-1] - xs[0]) / (xs.size - 1))
    if dx <= 0 or np.max(np.abs(steps - dx)) > 1e-9 * max(1.0, abs(dx)):
        raise ShapeError("x must be equally spaced and increasing (use np.linspace)")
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
