"""Independent numpy references for the runtime table concepts the C++ core computes: the
``.sptable`` reader (the numbered checks of tables/README.md), the height blend, a cell's SDFE
points, the point-in-SDFE test and margins (thesis 5.2.2-5.2.3), and a supply's torque interval
at joint rates (docs/supply.md). The library answers all of these through ``strideplan._core``;
the tests compare it with these, written from the format and the equations, not from the C++.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import struct
import zlib

import numpy as np
from numpy.typing import ArrayLike, NDArray

import strideplan as sp
from strideplan.envelope import TORQUE_LIMIT_RANGE
from strideplan.errors import (
    HeightOutOfRangeError,
    TableChecksumError,
    TableFileError,
    TableLegError,
    TableMagicError,
    TableNonFiniteError,
    TableShapeError,
    TableTruncatedError,
    TableVersionError,
)

FloatArray = NDArray[np.float64]
MAGIC = b"SPTABLE\x00"
FORMAT_VERSIONS = (1, 2)
NC = {1: 32, 2: 34}
HEADER_BYTES = 136
HEIGHT_TOL = 1e-9  # a height within this of a row uses that row alone [m]
HEADER = struct.Struct("<8sIIQIIII8d32s")
# Physical ranges of step 8, as tables/README.md states them.
MAX_LENGTH = 100.0  # |x0|, |x_{P-1}|, |height| [m]
MIN_SPACING = 1e-6  # dx [m]
MAX_SPEED = 1e3  # v_max [m/s]
FRICTION = (1e-3, 10.0)
MAX_GRAVITY = 100.0  # [m/s^2]
MAX_COEFFICIENT = 1e12
# Cell layout (tables/README.md): term -> first index of its (x, y) pair.
ZA = {"P0": 4, "xx": 6, "xy": 16, "yy": 18, "ax": 20, "ay": 22}
ZF = {"P0": 8, "xx": 10, "xy": 24, "yy": 26, "ax": 28, "ay": 30}


def _pad8(n: int) -> int:
    return (n + 7) // 8 * 8


def file_size(h: int, p: int, leg_len: int, version: int) -> int:
    """Bytes of a table of ``h`` rows, ``p`` positions and a leg description of ``leg_len``."""
    return HEADER_BYTES + 8 * h + _pad8(h * p) + 8 * h * p * NC[version] + _pad8(leg_len) + 8


def _limit_valid(limit: float) -> bool:
    lo, hi = TORQUE_LIMIT_RANGE
    return bool(lo <= limit <= hi)


def parse(data: bytes, *, whole_file: bool, leg: bool = True) -> sp.Table:
    """Read a table's bytes with the checks of tables/README.md in their numbered order, raising
    the ``Table*Error`` of the first that fails; ``whole_file``: bytes after ``file_size`` are a
    shape error (a file), else ignored (a memory region); ``leg``: make step 10 too (the leg
    description builds a Leg: the Python readers' step, which the C++ core does not make)."""
    if len(data) < HEADER_BYTES or data[:8] != MAGIC:
        raise TableMagicError("no magic")
    (_, version, flags, size, h, p, nc, leg_len, *reals, leg_sha) = HEADER.unpack_from(data)
    x0, dx, v_min, v_max, ts, tk, mu, grav = reals
    if version not in FORMAT_VERSIONS:
        raise TableVersionError(f"version {version}")
    if len(data) < size:  # 3. the bytes announced are present
        raise TableTruncatedError("truncated")
    if size < HEADER_BYTES + 8:  # 4. room for a header and the CRC trailer
        raise TableShapeError("file_size too small")
    crc = struct.unpack_from("<I", data, size - 8)[0]  # 5. checksum
    if zlib.crc32(data[: size - 8]) & 0xFFFFFFFF != crc:
        raise TableChecksumError("crc")
    # 6. structure: flags, sizes, file_size from them (and of the whole file)
    if (
        flags != 0
        or h < 1
        or p < 2
        or nc != NC[version]
        or size != file_size(h, p, leg_len, version)
        or (whole_file and len(data) != size)
    ):
        raise TableShapeError("structure")
    off = HEADER_BYTES
    heights = np.frombuffer(data, "<f8", h, off).astype(float)
    off += 8 * h
    valid = np.frombuffer(data, np.uint8, h * p, off)
    off += _pad8(h * p)
    coeffs = np.frombuffer(data, "<f8", h * p * nc, off).astype(float).reshape(h, p, nc)
    off += 8 * h * p * nc
    leg_json = data[off : off + leg_len]
    # 7. every real finite
    if not (
        np.all(np.isfinite(reals)) and np.all(np.isfinite(heights)) and np.all(np.isfinite(coeffs))
    ):
        raise TableNonFiniteError("non-finite")
    # 8. parameters in their physical ranges
    x_last = x0 + float(p - 1) * dx  # x_{P-1} = x0 + (P-1) dx, rounded as written
    if not (
        dx >= MIN_SPACING
        and abs(x0) <= MAX_LENGTH
        and abs(x_last) <= MAX_LENGTH
        and 0 <= v_min <= v_max <= MAX_SPEED
        and _limit_valid(ts)
        and _limit_valid(tk)
        and FRICTION[0] <= mu <= FRICTION[1]
        and 0 <= grav <= MAX_GRAVITY
        and np.all(np.abs(heights) <= MAX_LENGTH)
        and np.all(np.diff(heights) > 0)
        and np.all(np.abs(coeffs) <= MAX_COEFFICIENT)
        and np.all(valid <= 1)
    ):
        raise TableShapeError("parameters")
    # 9. the leg description matches its SHA-256
    if hashlib.sha256(leg_json).digest() != leg_sha:
        raise TableShapeError("leg SHA-256")
    # 10. the leg description is the UTF-8 JSON of a leg
    if leg:
        _check_leg(bytes(leg_json))
    return sp.Table(
        heights,
        float(x0),
        float(dx),
        int(p),
        float(v_min),
        float(v_max),
        float(ts),
        float(tk),
        float(mu),
        valid.astype(bool).reshape(h, p),
        coeffs,
        bytes(leg_json),
        float(grav),
    )


def _check_leg(leg_json: bytes) -> None:
    """Step 10: ``leg_json`` decodes as UTF-8 JSON of an object that ``Leg.from_dict`` takes."""
    try:
        d = json.loads(leg_json.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise TableLegError(f"leg_json is no UTF-8 JSON: {exc}") from None
    if not isinstance(d, dict):
        raise TableLegError(f"leg_json is a JSON {type(d).__name__}, not an object")
    try:
        sp.Leg.from_dict(d)
    except (ValueError, TypeError, LookupError, AttributeError, RecursionError) as exc:
        raise TableLegError(f"leg_json builds no leg: {exc}") from None


def load(path: str | os.PathLike[str]) -> sp.Table:
    """Read a table file as tables/README.md asks of a file reader: a regular file only (opened
    without blocking, so a FIFO without a writer does not hang), its header first, then at most
    ``file_size`` bytes and one more; then :func:`parse` with ``whole_file``."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise TableFileError(f"cannot open {path}: {exc.strerror}") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        raise TableFileError(f"{path} is not a regular file")
    with os.fdopen(fd, "rb") as fh:
        data = fh.read(HEADER_BYTES)
        if len(data) == HEADER_BYTES and data[:8] == MAGIC:
            (size,) = struct.unpack_from("<Q", data, 16)
            # no more than the file holds either: read(n) allocates n bytes first
            data += fh.read(min(max(size - HEADER_BYTES, 0), st.st_size) + 1)
    return parse(data, whole_file=True)


def row_blend(heights: FloatArray, h: float) -> tuple[int, int, float]:
    """Rows and weight ``(r0, r1, w)`` for height ``h``: the first row within HEIGHT_TOL alone,
    else the two rows strictly around ``h`` (tables/README.md, "Heights between rows")."""
    if np.isfinite(h):
        on_row = np.flatnonzero(np.abs(h - heights) <= HEIGHT_TOL)
        if on_row.size:
            r = int(on_row[0])
            return r, r, 0.0
        if heights[0] < h < heights[-1]:
            r0 = int(np.searchsorted(heights, h) - 1)
            return r0, r0 + 1, float((h - heights[r0]) / (heights[r0 + 1] - heights[r0]))
    raise HeightOutOfRangeError(f"height {h} outside the rows")


def cells(table: sp.Table, h: float) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Blended coefficient sets (P, NC) and validity (P,) at height ``h``."""
    r0, r1, w = row_blend(table.heights, h)
    if r0 == r1:
        return table.coeffs[r0].copy(), table.valid[r0].copy()
    c = (1.0 - w) * table.coeffs[r0] + w * table.coeffs[r1]
    return c, table.valid[r0] & table.valid[r1]


def envelope_points(
    cell: FloatArray, v: float, vy: float = 0.0, ax: float = 0.0, ay: float = 0.0
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(F_zf, F_za, T, Tinv)`` of one (blended) cell at a shoulder state: each point is
    ``P0 + Pxx vx^2 + Pxy vx vy + Pyy vy^2 + Pax ax + Pay ay`` (thesis 5.2.2)."""
    basis = {"P0": 1.0, "xx": v * v, "xy": v * vy, "yy": vy * vy, "ax": ax, "ay": ay}
    f_za = sum(basis[k] * cell[j : j + 2] for k, j in ZA.items())
    f_zf = sum(basis[k] * cell[j : j + 2] for k, j in ZF.items())
    return (
        np.asarray(f_zf),
        np.asarray(f_za),
        cell[12:16].reshape(2, 2).copy(),
        cell[0:4].reshape(2, 2).copy(),
    )


def joint_rates(table: sp.Table, h: float, v: float) -> FloatArray:
    """Joint rates (P, 2) [rad/s] of a version-2 table at height ``h`` and speed ``v``."""
    c, ok = cells(table, h)
    out: FloatArray = c[:, 32:34] * float(v)
    out[~ok] = 0.0
    return out


def sdfe_torques(F: ArrayLike, F_za: ArrayLike, Tinv: ArrayLike) -> FloatArray:
    """``tau = Tinv (F - F_za)`` (..., 2), broadcast over leading axes (eq. 5.2)."""
    e = np.subtract(F, F_za, dtype=np.float64)
    return np.asarray(np.einsum("...ij,...j->...i", np.asarray(Tinv, dtype=np.float64), e))


def sdfe_contains(
    F: ArrayLike,
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    ts_max: float,
    tk_max: float,
    mu: float,
    *,
    interval: tuple[ArrayLike, ArrayLike] | None = None,
    load_max: float = np.inf,
    axis: ArrayLike = (0.0, 0.0),
) -> NDArray[np.bool_]:
    """Whether forces are inside their SDFEs: torque box (or ``lo <= tau <= hi``), contact
    ``d_y > 0``, friction ``|d_x| <= mu d_y``, load along the leg ``u . d <= load_max`` with
    ``u`` = ``axis`` (..., 2), the unit vector from the foot to the shoulder,
    ``(x, h) / |(x, h)|`` (thesis 5.2.3; Tables 3.2, 3.4)."""
    tau = sdfe_torques(F, F_za, Tinv)
    d = np.subtract(F, F_zf, dtype=np.float64)
    if interval is None:
        box = (np.abs(tau[..., 0]) <= ts_max) & (np.abs(tau[..., 1]) <= tk_max)
    else:
        lo = np.asarray(interval[0], dtype=np.float64)
        hi = np.asarray(interval[1], dtype=np.float64)
        box = (
            (lo[..., 0] <= tau[..., 0])
            & (tau[..., 0] <= hi[..., 0])
            & (lo[..., 1] <= tau[..., 1])
            & (tau[..., 1] <= hi[..., 1])
        )
    return np.asarray(
        box
        & (d[..., 1] > 0)
        & (np.abs(d[..., 0]) <= mu * d[..., 1])
        & (axial_force(axis, d) <= load_max)
    )


def axial_force(axis: ArrayLike, d: ArrayLike) -> FloatArray:
    """The foot force ``d`` (..., 2) along the leg, ``u_x d_x + u_y d_y`` [N], ``u`` = ``axis``
    (..., 2): positive when the ground pushes the foot towards the shoulder (compression)."""
    u = np.asarray(axis, dtype=np.float64)
    dd = np.asarray(d, dtype=np.float64)
    return np.asarray(u[..., 0] * dd[..., 0] + u[..., 1] * dd[..., 1])


def sdfe_margins(
    F: ArrayLike,
    F_zf: ArrayLike,
    F_za: ArrayLike,
    Tinv: ArrayLike,
    ts_max: float,
    tk_max: float,
    mu: float,
    *,
    load_max: float = np.inf,
    axis: ArrayLike = (0.0, 0.0),
) -> tuple[FloatArray, NDArray[np.intp]]:
    """Signed margins [N] to the SDFE's constraint lines and the index of the binding one in
    ``strideplan.envelope.CONSTRAINTS`` (ties to the earlier; the load limit is index 5)."""
    tau = sdfe_torques(F, F_za, Tinv)
    d = np.subtract(F, F_zf, dtype=np.float64)
    rows = np.linalg.norm(np.asarray(Tinv, dtype=np.float64), axis=-1)
    m = np.stack(
        np.broadcast_arrays(
            (ts_max - np.abs(tau[..., 0])) / rows[..., 0],
            (tk_max - np.abs(tau[..., 1])) / rows[..., 1],
            d[..., 1],
            (mu * d[..., 1] - np.abs(d[..., 0])) / np.sqrt(1 + mu**2),
            load_max - axial_force(axis, d),
        ),
        axis=-1,
    )
    idx = np.argmin(m, axis=-1)
    val = np.take_along_axis(m, idx[..., None], axis=-1)[..., 0]
    return val, np.where(idx == 4, 5, idx)


def torque_interval(
    bounds: ArrayLike, rates: ArrayLike, limits: tuple[float, float]
) -> tuple[FloatArray, FloatArray]:
    """Torque interval ``(lo, hi)`` (..., 2) [N m] at joint rates (..., 2) [rad/s]: per actuator
    ``max(-ic - b qd, -av - kv qd) <= tau <= min(ic - b qd, av - kv qd)`` within ``|tau| <=
    limit``, from the constants ``(ic, av, kv, b)`` (2, 4) of ``Supply.bounds`` (docs/supply.md).
    """
    qd = np.asarray(rates, dtype=np.float64)
    bnd = np.asarray(bounds, dtype=np.float64)
    lo = np.empty(np.broadcast_shapes(qd.shape, (2,)))
    hi = np.empty_like(lo)
    for a in range(2):
        ic, av, kv, b = bnd[a]
        tmax = float(limits[a])
        q = qd[..., a]
        lo_i, lo_v = -ic - b * q, -av - kv * q
        hi_i, hi_v = ic - b * q, av - kv * q
        l1 = np.where(lo_i > -tmax, lo_i, -tmax)
        h1 = np.where(hi_i < tmax, hi_i, tmax)
        lo[..., a] = np.where(lo_v > l1, lo_v, l1)
        hi[..., a] = np.where(hi_v < h1, hi_v, h1)
    return lo, hi
