"""Table readers at the edges: files that are no tables (a FIFO, /dev/zero, a directory, a huge
sparse file, a path with a NUL byte), fields outside their physical ranges, leg descriptions that
are no leg's, and envelope queries whose limits or states are out of range.

The file readers are ``strideplan.load_table`` (the C++ ``strideplan::load_table``) and the
reference's ``reference.table.load``; both must refuse a non-regular file at once and read no
more than the header's ``file_size`` and one byte. Each read that could hang or exhaust memory
runs in a subprocess under a timeout and an address-space limit, and reports its peak memory.
"""

from __future__ import annotations

import hashlib
import json
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

import strideplan as sp
from strideplan import _core, errors
from strideplan.__main__ import main
from strideplan.tabulate import SHIPPED_TABLES

TESTS = Path(__file__).resolve().parent
GiB = 1 << 30
# The reader in a subprocess: its verdict and how much its peak memory grew [KiB] (ru_maxrss).
_PROBE = """
import resource, sys
sys.path.insert(0, {tests!r})
resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))  # a runaway read fails, not the host
import strideplan as sp
from reference import table as ref
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
try:
    {call}(sys.argv[1])
    verdict = "Ok"
except Exception as exc:
    verdict = type(exc).__name__ + ": " + str(exc)
grew = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
print(grew, verdict)
"""
READERS = {"package": "sp.load_table", "reference": "ref.load"}


def _probe(reader: str, path: Path | str) -> tuple[int, str]:
    """``READERS[reader]`` on ``path`` in a subprocess (60 s at most): (KiB its peak memory grew,
    verdict). A reader that hangs fails the test through the timeout."""
    code = _PROBE.format(tests=str(TESTS), call=READERS[reader])
    done = subprocess.run(
        [sys.executable, "-c", code, str(path)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    grew, verdict = done.stdout.strip().split(" ", 1)
    return int(grew), verdict


def _reseal(b: bytearray) -> bytes:
    """The leg SHA-256 and the CRC-32 recomputed after an edit (so only the edit is wrong)."""
    h, p, nc, leg = struct.unpack_from("<IIII", b, 24)
    at = 136 + 8 * h + (h * p + 7) // 8 * 8 + 8 * nc * h * p
    b[104:136] = hashlib.sha256(bytes(b[at : at + leg])).digest()
    struct.pack_into("<I", b, len(b) - 8, zlib.crc32(bytes(b[:-8])) & 0xFFFFFFFF)
    return bytes(b)


def _with_leg_json(good: bytes, text: bytes) -> bytes:
    """``good`` with its leg description replaced by ``text`` (sizes, hash and CRC redone)."""
    h, p, nc = struct.unpack_from("<III", good, 24)
    at = 136 + 8 * h + (h * p + 7) // 8 * 8 + 8 * nc * h * p
    b = bytearray(good[:at] + text + bytes(-len(text) % 8) + bytes(8))
    struct.pack_into("<I", b, 36, len(text))
    struct.pack_into("<Q", b, 16, len(b))
    return _reseal(b)


def _with_real(good: bytes, at: int, value: float) -> bytes:
    b = bytearray(good)
    struct.pack_into("<d", b, at, value)
    return _reseal(b)


@pytest.fixture(scope="module")
def good() -> bytes:
    return sp.shipped_table("front").read_bytes()


# ------------------------------------------------------------------ files that are no tables
@pytest.mark.parametrize("reader", sorted(READERS))
def test_a_fifo_is_refused_at_once(reader: str, tmp_path: Path) -> None:
    """A FIFO without a writer: opening it to read blocks, reading it never ends."""
    fifo = tmp_path / "table.sptable"
    os.mkfifo(fifo)
    _grew, verdict = _probe(reader, fifo)
    assert verdict.startswith("TableFileError"), verdict
    if reader == "package":
        assert "is a FIFO, not a table file" in verdict


@pytest.mark.parametrize("reader", sorted(READERS))
def test_dev_zero_and_a_directory_are_refused_unread(reader: str, tmp_path: Path) -> None:
    grew, verdict = _probe(reader, "/dev/zero")
    assert verdict.startswith("TableFileError"), verdict
    assert grew < 32 * 1024, grew  # not a byte of the endless device held
    _grew, verdict = _probe(reader, tmp_path)
    assert verdict.startswith("TableFileError"), verdict
    if reader == "package":
        assert "'/dev/zero' is a character device" in _probe(reader, "/dev/zero")[1]
        assert "is a directory" in verdict


@pytest.mark.parametrize("reader", sorted(READERS))
def test_a_huge_file_costs_its_header_and_file_size(
    reader: str, good: bytes, tmp_path: Path
) -> None:
    """A sparse 1 GiB file: a good table and zeros after it (trailing bytes: a shape error after
    reading file_size + 1 bytes), and zeros alone (judged on the header's magic)."""
    trailing = tmp_path / "trailing.sptable"
    trailing.write_bytes(good)
    os.truncate(trailing, GiB)
    grew, verdict = _probe(reader, trailing)
    assert verdict.startswith("TableShapeError"), verdict
    assert grew < 64 * 1024, grew  # KiB: file_size is 90 KB, the file 1 GiB
    zeros = tmp_path / "zeros.sptable"
    zeros.write_bytes(b"")
    os.truncate(zeros, GiB)
    grew, verdict = _probe(reader, zeros)
    assert verdict.startswith("TableMagicError"), verdict
    assert grew < 64 * 1024, grew


def test_a_path_with_a_nul_byte_names_no_file(tmp_path: Path) -> None:
    """The C++ reader takes a NUL-terminated name: "front.sptable\\0junk" would load
    front.sptable. The binding refuses the name, the package says why."""
    real = tmp_path / "front.sptable"
    real.write_bytes(sp.shipped_table("front").read_bytes())
    named = f"{real}\0junk"
    status, table = _core.load_table(named)
    assert status == _core.Status.ErrorFileIO
    assert not table.loaded
    with pytest.raises(errors.TableFileError, match="NUL byte"):
        sp.load_table(named)
    with pytest.raises(errors.TableFileError):
        sp.Planner(named)
    assert main(["plan", "--table", named]) == 2


def test_a_name_that_is_not_utf8_loads_as_the_file_system_spells_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A file name that is not valid UTF-8 reaches Python as surrogate escapes (os.fsdecode);
    the binding encodes it back to the file's own bytes (it was a TypeError traceback)."""
    raw = os.fsencode(tmp_path) + b"/g\xff.sptable"
    Path(os.fsdecode(raw)).write_bytes(sp.shipped_table("front").read_bytes())
    for name in (os.fsdecode(raw), raw, Path(os.fsdecode(raw))):
        status, table = _core.load_table(name)
        assert status == _core.Status.Ok
        assert table.loaded
    assert sp.load_table(os.fsdecode(raw)).to_bytes() == sp.shipped_table("front").read_bytes()
    assert sp.Planner(os.fsdecode(raw)).table.leg_json_bytes == sp.load_table(raw).leg_json
    header = tmp_path / "table.h"
    assert main(["export-c", os.fsdecode(raw), "-o", str(header)]) == 0
    assert "g\\xff.sptable" in header.read_text(encoding="ascii")
    capsys.readouterr()


def test_a_missing_or_unreadable_file_says_why(tmp_path: Path) -> None:
    with pytest.raises(errors.TableFileError, match="No such file"):
        sp.load_table(tmp_path / "missing.sptable")


# ------------------------------------------------------------------ fields outside their ranges
# Header offsets (tables/README.md, "Layout"), and a value just outside each range.
_OUT_OF_RANGE = {
    "x0 1e308 (touchdown_x = 1e308)": (40, 1e308),
    "dx 1e308 (x_P-1 = inf)": (48, 1e308),
    "dx below 1e-6 m": (48, 5e-7),
    "v_max 1e300 (v^2 = inf)": (64, 1e300),
    "v_max above 1e3 m/s": (64, 1000.5),
    "mu 1e200 (every margin 0)": (88, 1e200),
    "mu above 10": (88, 10.5),
    "mu below 1e-3": (88, 5e-4),
    "gravity negative": (96, -9.81),
    "a height of 1e200 m": (136 + 8 * 6, 1e200),
    "a coefficient of 1e13": (136 + 8 * 7 + 352 + 8 * 40, 1e13),
}


@pytest.mark.parametrize("name", sorted(_OUT_OF_RANGE))
def test_a_field_outside_its_range_is_refused_by_both_readers(
    name: str, good: bytes, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from reference import table as ref

    at, value = _OUT_OF_RANGE[name]
    data = _with_real(good, at, value)
    status, _t = _core.load_table_from_memory(data)
    assert status == _core.Status.ErrorTableShape
    with pytest.raises(errors.TableShapeError):
        ref.parse(data, whole_file=True)
    with pytest.raises(errors.TableShapeError) as info:
        sp.Table.from_bytes(data)
    if at < 136:  # a header real: the message names it with its range
        assert "out_of_range=" in str(info.value)
    path = tmp_path / "bad.sptable"
    path.write_bytes(data)
    assert main(["plan", "--table", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "Traceback" not in err


def test_the_ends_of_the_ranges_are_accepted(good: bytes) -> None:
    from reference import table as ref

    for at, value in ((88, 10.0), (88, 1e-3), (96, 0.0), (96, 100.0), (64, 1e3)):
        data = _with_real(good, at, value)
        assert ref.parse(data, whole_file=True).n_heights == 7
        assert sp.Table.from_bytes(data).n_heights == 7


def test_the_shipped_tables_lie_inside_every_range() -> None:
    from reference import table as ref

    for name in SHIPPED_TABLES:
        path = sp.shipped_table(name)
        assert sp.load_table(path).leg.name == name
        assert ref.load(path).n_positions == 50


# ------------------------------------------------------------------ leg descriptions
_NOT_A_LEG = {
    "not JSON": b"{not json",
    "not UTF-8": b'{"name": "\xff"}',
    "a JSON array": b"[1, 2]",
    "an incomplete leg": b'{"name": "front"}',
    "nested too deep": b"[" * 100_000 + b"]" * 100_000,
    "links of the wrong type": b'{"links": 5, "name": "x"}',
}


@pytest.mark.parametrize("name", sorted(_NOT_A_LEG))
def test_a_leg_description_that_builds_no_leg_fails_the_load(
    name: str, good: bytes, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Hash and CRC recomputed, so steps 1-9 pass: step 10 (the Python readers') refuses it,
    where the table's repr, ``table.leg`` and ``strideplan plan`` crashed with tracebacks."""
    from reference import table as ref

    data = _with_leg_json(good, _NOT_A_LEG[name])
    status, _t = _core.load_table_from_memory(data)
    assert status == _core.Status.Ok  # the core carries the description, never reads it
    with pytest.raises(errors.TableLegError, match="leg_json"):
        sp.Table.from_bytes(data)
    with pytest.raises(errors.TableLegError):
        ref.parse(data, whole_file=True)
    path = tmp_path / "bad_leg.sptable"
    path.write_bytes(data)
    with pytest.raises(errors.TableLegError) as info:
        sp.load_table(path)
    assert isinstance(info.value, errors.TableFormatError)
    assert main(["plan", "--table", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "leg_json" in err


def test_a_loaded_table_has_its_leg_and_repr(good: bytes) -> None:
    t = sp.Table.from_bytes(good)
    assert t.leg == sp.Leg.from_dict(json.loads(t.leg_json))
    assert repr(t).startswith("Table(leg='front'")


# ------------------------------------------------------------------ envelope queries
_BAD_LIMITS: dict[str, object] = {
    "NaN": (float("nan"), 10.0),
    "infinite": (10.0, float("inf")),
    "negative": (-1.0, 10.0),
    "zero": (0.0, 10.0),
    "above the physical range": (1e300, 10.0),
    "one value": (10.0,),
    "three values": (1.0, 2.0, 3.0),
    "a string": ("10", 10.0),
    "a scalar": 10.0,
}


@pytest.mark.parametrize("name", sorted(_BAD_LIMITS))
def test_envelope_limits_are_checked(name: str, good: bytes) -> None:
    t = sp.Table.from_bytes(good)
    with pytest.raises(errors.InvalidArgumentError, match="limits"):
        t.envelope(0.45, 20, 1.0, limits=_BAD_LIMITS[name])  # type: ignore[arg-type]
    assert t.envelope(0.45, 20, 1.0, limits=(10.0, 20.0)).ts_max == 10.0


def test_an_envelope_that_overflows_is_refused_never_nan(good: bytes) -> None:
    """Acceleration terms of 1e6 (inside the coefficient range) at accelerations of 1e303
    overflow the quadratic form to inf - inf: the C++ envelope() refuses the state
    (ErrorInvalidArgument) where it answered Ok with NaN points."""
    cell = 32 * (3 * 50 + 20)  # row 3 (0.425 m), position 20 of the front table
    data = bytearray(good)
    coeffs_at = 136 + 8 * 7 + 352
    struct.pack_into("<d", data, coeffs_at + 8 * (cell + 20), 1e6)  # F_za P_ax, x
    struct.pack_into("<d", data, coeffs_at + 8 * (cell + 22), -1e6)  # F_za P_ay, x
    t = sp.Table.from_bytes(_reseal(data))
    with pytest.raises(errors.InvalidArgumentError, match="ax=1e"):
        t.envelope(0.425, 20, 1.0, ax=1e303, ay=1e303)
    with pytest.raises(errors.InvalidArgumentError):
        t.envelope(0.43, 20, 1.0, ax=1e303, ay=0.0)  # between rows: inf alone
    e = t.envelope(0.425, 20, 1.0, ax=1e300, ay=1e300)  # large, finite
    assert np.all(np.isfinite(e.F_za))
    assert np.all(np.isfinite(e.F_10))


def test_a_speed_whose_sample_interval_overflows_is_out_of_range() -> None:
    """The shipped tables answer from rest (v_min = 0): a denormal speed passed ``v > 0`` and
    gave a plan with ``dt = dx / v = inf``; now the planner refuses it, speeds with a finite dt
    stay plannable."""
    planner = sp.Planner("front")
    forces = np.array([[0.0, 60.0]] * 3)
    for v in (5e-324, 1e-312):  # dx / v > 1.8e308 for dx = 0.012 m
        with pytest.raises(errors.VelocityOutOfRangeError):
            planner.plan(forces, height=0.45, velocity=v)
        with pytest.raises(errors.VelocityOutOfRangeError):
            planner.constraints(10, 3, height=0.45, velocity=v)
    plan = planner.plan(forces, height=0.45, velocity=1e-300)
    assert np.isfinite(plan.dt)


# ------------------------------------------------------------------ tabulate inside the ranges
def test_tabulate_keeps_inside_the_table_ranges() -> None:
    leg = sp.Leg.front()
    grid = {"heights": [0.45], "velocities": [0.0, 5.0], "x": np.linspace(-0.1, 0.1, 5)}
    with pytest.raises(errors.HeightOutOfRangeError, match="heights"):
        sp.tabulate(leg, **{**grid, "heights": [0.45, 150.0]})
    with pytest.raises(errors.VelocityOutOfRangeError, match="velocities"):
        sp.tabulate(leg, **{**grid, "velocities": [0.0, 2000.0]})
    with pytest.raises(errors.ShapeError, match="spacing"):
        sp.tabulate(leg, **{**grid, "x": np.linspace(0.0, 1e-6, 5)})
    with pytest.raises(errors.ShapeError, match="x must lie"):
        sp.tabulate(leg, **{**grid, "x": np.linspace(-0.1, 200.0, 5)})
    with pytest.raises(errors.InvalidLegError, match="friction"):
        sp.tabulate(leg.replace(friction=50.0), **grid)
