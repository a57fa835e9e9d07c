"""Same bytes, same verdict: the C++ reader (``strideplan::load_table_from_memory`` and
``strideplan::load_table``, which ``strideplan.Table.from_bytes`` and ``strideplan.load_table``
call) and an independent numpy reader (``reference.table.parse``, tests only) judge 10,000
mutated tables alike (the large Hypothesis profile's count; a tenth in the unit suite), and read the same arrays from the tables both accept. Both follow the
numbered checks of tables/README.md; the reference's exception maps to the C++ status by
``strideplan.errors`` (its class must be exactly the status's class), and so must the one the
package raises.

The C++ reader makes steps 1-9 (it carries the leg description, never reads it); the package then
makes step 10, the leg description builds a Leg (``TableLegError``): the C++ verdict is the
reference's of steps 1-9, the package's the reference's of all ten.

The tables mutated are the ones the package writes today (``tabulate(...).to_bytes()`` in format
versions 1 and 2, and the shipped tables). Mutations: random bytes, header fields set to edge values, reals set to NaN, inf,
denormals, negatives, the ends of the physical ranges, valid flags, sizes, truncations and
extensions, leg descriptions that are not a leg's; most of them with the CRC (and sometimes the
leg's SHA-256) recomputed so they reach the checks behind the checksum.
"""

from __future__ import annotations

import hashlib
import struct
import zlib
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from conftest import examples
from reference import table as ref

import strideplan as sp
from strideplan import _core
from strideplan.errors import _STATUS_ERRORS, StrideplanError, TableLegError

N_MUTATIONS = examples(10_000)  # scaled with the Hypothesis profile (conftest.examples)
HEADER = 136
# Header fields (tables/README.md, "Layout"): offset -> struct code.
U32_FIELDS = (8, 12, 24, 28, 32, 36)
F64_FIELDS = (40, 48, 56, 64, 72, 80, 88, 96)
EDGE_U32 = (0, 1, 2, 3, 31, 32, 33, 255, 2**16, 2**31 - 1, 2**31, 2**32 - 1)
EDGE_F64 = (
    0.0,
    -0.0,
    -1.0,
    1.0,
    5e-324,
    1e-7,
    1e-6,
    1e6,
    1.0000001e6,
    1e200,
    -1e200,
    # the ends of the physical ranges (tables/README.md, step 8): just inside and just outside
    1e-3,
    9.99e-4,
    10.0,
    10.01,
    100.0,
    -100.5,
    1e3,
    1000.5,
    1e12,
    -1.01e12,
    float("nan"),
    float("inf"),
    float("-inf"),
)

_CLASS_TO_STATUS = {cls: name for name, (cls, _hint) in _STATUS_ERRORS.items()}
_CLASS_TO_STATUS[TableLegError] = "TableLegError"  # step 10, the Python readers' alone
# Leg descriptions that are no leg's (written over the description, padded with spaces).
NOT_A_LEG = (b"[]", b"{}", b"\xff\xfe", b'{"links": 5}', b'{"name": "x"}', b"[" * 400, b"nul")


def _python_verdict(read: Callable[[], object]) -> str:
    try:
        read()
    except StrideplanError as exc:
        return _CLASS_TO_STATUS.get(type(exc), f"unmapped {type(exc).__name__}")
    except Exception as exc:  # noqa: BLE001  # a crash of a reader is a disagreement too
        return f"crash {type(exc).__name__}: {exc}"
    return "Ok"


def _cpp_verdict(data: bytes) -> str:
    status, _table = _core.load_table_from_memory(data)
    return str(status.name)


def _reseal(b: bytearray, *, sha: bool = False) -> None:
    """Recompute the leg SHA-256 (optionally) and the CRC where the header's file_size puts it."""
    if len(b) < HEADER:
        return
    fs = struct.unpack_from("<Q", b, 16)[0]
    if sha:
        h, p, _nc, leg = struct.unpack_from("<IIII", b, 24)
        json_at = HEADER + 8 * h + (h * p + 7) // 8 * 8 + 8 * 32 * h * p
        if json_at + leg <= len(b):
            b[104:136] = hashlib.sha256(bytes(b[json_at : json_at + leg])).digest()
    if 8 <= fs <= len(b) and fs - 8 >= 0:
        struct.pack_into("<I", b, fs - 8, zlib.crc32(bytes(b[: fs - 8])) & 0xFFFFFFFF)


def _mutate(base: bytes, rng: np.random.Generator) -> bytes:
    b = bytearray(base)
    h, p = struct.unpack_from("<II", base, 24)

    def put(fmt: str, at: int, value: float) -> None:  # a write inside what is left of b
        if at + struct.calcsize(fmt) <= len(b):
            struct.pack_into(fmt, b, at, value)

    heights_at = HEADER
    valid_at = heights_at + 8 * h
    coeffs_at = valid_at + (h * p + 7) // 8 * 8
    json_at = coeffs_at + 8 * 32 * h * p
    kind = int(rng.integers(0, 12))
    seal = rng.random() < 0.85
    sha = rng.random() < 0.5
    for _ in range(int(rng.integers(1, 3))):
        if kind == 0:  # random bytes anywhere
            for _ in range(int(rng.integers(1, 5))):
                if b:
                    b[int(rng.integers(0, len(b)))] = int(rng.integers(0, 256))
        elif kind == 1:  # an integer header field
            put("<I", int(rng.choice(U32_FIELDS)), int(rng.choice(EDGE_U32)))
        elif kind == 2:  # a real header field
            put("<d", int(rng.choice(F64_FIELDS)), float(rng.choice(EDGE_F64)))
        elif kind == 3:  # file_size
            fs = len(base)
            choices = (0, 8, 136, 143, 144, fs - 8, fs - 1, fs + 8, fs + 1, 2**64 - 1)
            put("<Q", 16, choices[int(rng.integers(0, len(choices)))])
        elif kind == 4:  # a height
            r = int(rng.integers(0, h))
            value = float(rng.choice((*EDGE_F64, 0.4, 0.45, 0.5)))
            put("<d", heights_at + 8 * r, value)
        elif kind == 5:  # a valid flag
            put("<B", valid_at + int(rng.integers(0, h * p)), int(rng.choice((0, 1, 2, 255))))
        elif kind == 6:  # a coefficient
            k = int(rng.integers(0, 32 * h * p))
            put("<d", coeffs_at + 8 * k, float(rng.choice(EDGE_F64)))
        elif kind == 7:  # cut short
            if b:
                del b[int(rng.integers(0, len(b))) :]
        elif kind == 8:  # bytes appended (a memory region may be larger than the table)
            b += bytes(rng.integers(0, 256, int(rng.integers(1, 64)), dtype=np.uint8))
        elif kind == 9:  # the leg description edited (SHA-256 resealed or not)
            if json_at < len(b) - 8:
                b[int(rng.integers(json_at, len(b) - 8))] = int(rng.integers(0, 256))
        elif kind == 11:  # a description that is no leg's, its SHA-256 resealed (step 10)
            leg = struct.unpack_from("<I", base, 36)[0]
            text = NOT_A_LEG[int(rng.integers(0, len(NOT_A_LEG)))][:leg]
            if json_at + leg <= len(b):
                b[json_at : json_at + leg] = text.ljust(leg)
            sha = True
        elif rng.random() < 0.5 and len(b) >= 8:  # magic
            b[int(rng.integers(0, 8))] ^= 1 << int(rng.integers(0, 8))
        else:  # version
            put("<I", 8, int(rng.choice((0, 2, 3, 2**32 - 1))))
        kind = int(rng.integers(0, 12)) if rng.random() < 0.3 else kind
    if seal:
        _reseal(b, sha=sha)
    return bytes(b)


@pytest.fixture(scope="module")
def tables() -> list[bytes]:
    """Tables as the package writes them: a small tabulation in format versions 1 and 2 (joint
    rates per unit speed) and a shipped table."""
    grid = {"heights": [0.42, 0.45], "velocities": [0.0, 10.0], "x": np.linspace(-0.1, 0.1, 5)}
    small = sp.tabulate(sp.Leg.front(), **grid)
    small2 = sp.tabulate(sp.Leg.front(), format_version=2, **grid)
    return [small.to_bytes(), sp.shipped_table("front").read_bytes(), small2.to_bytes()]


def _reference(data: bytes, *, whole_file: bool = False, leg: bool = True) -> Callable[[], object]:
    return lambda: ref.parse(data, whole_file=whole_file, leg=leg)


def _agree(cpp: str, py_core: str, py: str, package: str) -> bool:
    """The C++ verdict is the reference's of steps 1-9, the package's its verdict of all ten, and
    step 10 only judges what steps 1-9 accepted."""
    return cpp == py_core and py == package and cpp in {py, "Ok"}


def _same_arrays(a: sp.Table, b: sp.Table) -> bool:
    """Every field of two tables equal, the arrays bit for bit."""
    arrays = ("heights", "valid", "coeffs")
    scalars = ("x0", "dx", "n_positions", "v_min", "v_max", "ts_max", "tk_max", "mu", "gravity")
    return (
        all(
            getattr(a, f).dtype == getattr(b, f).dtype
            and getattr(a, f).tobytes() == getattr(b, f).tobytes()
            for f in arrays
        )
        and all(getattr(a, f) == getattr(b, f) for f in scalars)
        and a.leg_json == b.leg_json
    )


def test_both_readers_accept_the_package_tables(tables: list[bytes]) -> None:
    for data in tables:
        assert _cpp_verdict(data) == "Ok"
        assert _python_verdict(_reference(data)) == "Ok"
        assert _same_arrays(sp.Table.from_bytes(data), ref.parse(data, whole_file=True))


def test_same_bytes_same_verdict_in_memory(tables: list[bytes]) -> None:
    rng = np.random.default_rng(20261220)
    verdicts: Counter[str] = Counter()
    disagreements = []
    read_apart = []
    for n in range(N_MUTATIONS):
        # one in ten on the larger shipped table, the others alternately version 1 and 2
        base = tables[1] if n % 10 == 0 else tables[0 if n % 2 else 2]
        data = _mutate(base, rng)
        cpp = _cpp_verdict(data)
        py_core = _python_verdict(_reference(data, leg=False))  # steps 1-9
        py = _python_verdict(_reference(data))  # and step 10
        package = _python_verdict(lambda d=data: sp.Table.from_bytes(d))
        verdicts[cpp] += 1
        verdicts["package " + package] += 1
        if not _agree(cpp, py_core, py, package):
            disagreements.append((n, cpp, py_core, py, package))
        elif package == "Ok" and not _same_arrays(
            sp.Table.from_bytes(data), ref.parse(data, whole_file=False)
        ):
            read_apart.append(n)
    assert disagreements == [], disagreements[:10]
    assert read_apart == [], read_apart[:10]
    # The mutations reach every check, the ones behind the checksum included.
    for status in (
        "Ok",
        "ErrorTableMagic",
        "ErrorTableVersion",
        "ErrorTableTruncated",
        "ErrorTableChecksum",
        "ErrorTableShape",
        "ErrorTableNonFinite",
    ):
        # every verdict reached often (0.5 % of the mutations each: 50 of 10,000, 5 of 1,000)
        assert verdicts[status] >= N_MUTATIONS // 200, verdicts
    assert verdicts["package TableLegError"] >= N_MUTATIONS // 200, verdicts


def test_same_bytes_same_verdict_as_files(tables: list[bytes], tmp_path: Path) -> None:
    """As whole files (the reference's file reader vs ``strideplan::load_table``, and
    ``strideplan.load_table`` raising the class of the latter's status, or step 10's): bytes after
    ``file_size`` are rejected by both (the file-size rule)."""
    rng = np.random.default_rng(7)
    path = tmp_path / "m.sptable"
    disagreements = []
    rejected_longer = 0
    for n in range(300):
        data = _mutate(tables[0], rng)
        if n % 3 == 0:  # a good table with bytes after it
            data = tables[0] + bytes(int(rng.integers(1, 16)))
        path.write_bytes(data)
        status, _t = _core.load_table(str(path))
        py_core = _python_verdict(_reference(data, whole_file=True, leg=False))
        py = _python_verdict(lambda: ref.load(path))
        package = _python_verdict(lambda: sp.load_table(path))
        cpp = str(status.name)
        if not _agree(cpp, py_core, py, package):
            disagreements.append((n, cpp, py_core, py, package))
        if n % 3 == 0 and py == "ErrorTableShape":
            rejected_longer += 1
    assert disagreements == [], disagreements[:10]
    assert rejected_longer == 100


def test_the_verdicts_named_in_the_readme_order() -> None:
    """Cases where a reader looking at fields in another order would answer differently."""
    good = bytearray(sp.shipped_table("front").read_bytes())

    def case(edit: Callable[[bytearray], None]) -> tuple[str, str]:
        b = bytearray(good)
        edit(b)
        data = bytes(b)
        return _cpp_verdict(data), _python_verdict(_reference(data))

    def fs0(b: bytearray) -> None:  # file_size 0: no room for a CRC (step 4), not a checksum
        struct.pack_into("<Q", b, 16, 0)

    def nan_x0_negative_dx(b: bytearray) -> None:  # step 7 (finite) before step 8 (dx > 0)
        struct.pack_into("<dd", b, 40, float("nan"), -1.0)
        _reseal(b)

    def denormal_limit(b: bytearray) -> None:  # finite, positive, outside the physical range
        struct.pack_into("<d", b, 72, 5e-324)
        _reseal(b)

    assert case(fs0) == ("ErrorTableShape", "ErrorTableShape")
    assert case(nan_x0_negative_dx) == ("ErrorTableNonFinite", "ErrorTableNonFinite")
    assert case(denormal_limit) == ("ErrorTableShape", "ErrorTableShape")
