"""Every bad input to the planner and the C++ table loader gets its own exception.

Cross-validated: each C++ ``Status`` error is mapped to the exception of ``strideplan.errors``
named for it; the Python wrapper's own checks (shape, dtype) raise ``ShapeError`` before the core
is called; corrupt table bytes give the same exception class through the C++ loader (file and
memory) as through the Python reader ``strideplan.load_table``.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest

import strideplan as sp
from strideplan import _core, errors
from strideplan.planner import Planner


@pytest.fixture(scope="module")
def planner(table):
    return Planner(table, max_samples=64)


def good_forces(s=10):
    t = (np.arange(s) + 0.5) / s
    return np.c_[np.zeros(s), 100 * t * (1 - t) + 1.0]


def test_good_input_plans(planner):
    assert planner.plan(good_forces(), height=0.45, velocity=2.0).feasible


# ------------------------------------------------------------------ forces
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", [(0, 0), (4, 1), (9, 0)])
def test_non_finite_force(planner, bad, where):
    f = good_forces()
    f[where] = bad
    with pytest.raises(errors.NonFiniteForceError, match="sample"):
        planner.plan(f, height=0.45, velocity=2.0)


@pytest.mark.parametrize(
    "forces",
    [
        np.zeros(3),
        np.zeros((5, 3)),
        np.zeros((5, 1)),
        np.zeros((2, 5, 2)),
        np.zeros((2, 5)),
        np.float64(1.0),
        [[1.0, 2.0], [3.0]],
    ],
    ids=["(3,)", "(s,3)", "(s,1)", "3-D", "(2,s)", "scalar", "ragged"],
)
def test_wrong_shape(planner, forces):
    with pytest.raises(errors.ShapeError, match=r"\(s, 2\)"):
        planner.plan(forces, height=0.45, velocity=2.0)


@pytest.mark.parametrize(
    "forces",
    [
        np.array([["1", "2"], ["3", "4"]]),
        np.array([[1.0, None], [2.0, 3.0]], dtype=object),
        np.zeros((4, 2), dtype=complex),
        np.array([[b"a", b"b"]]),
    ],
    ids=["str", "object", "complex", "bytes"],
)
def test_wrong_dtype(planner, forces):
    with pytest.raises(errors.ShapeError, match="numeric"):
        planner.plan(forces, height=0.45, velocity=2.0)


def test_empty_profile(planner):
    with pytest.raises(errors.EmptyProfileError):
        planner.plan(np.zeros((0, 2)), height=0.45, velocity=2.0)


def test_more_samples_than_capacity(table):
    small = Planner(table, max_samples=10)
    small.plan(good_forces(10), height=0.45, velocity=2.0)
    with pytest.raises(errors.CapacityError, match="max_samples"):
        small.plan(good_forces(11), height=0.45, velocity=2.0)


def test_capacity_error_advises_a_max_samples_that_works(table):
    """Within the table's positions the advice names a max_samples that then plans; past them it
    says that no max_samples helps and names the table's cap."""
    small = Planner(table, max_samples=10)
    p = table.n_positions
    with pytest.raises(errors.CapacityError, match="max_samples >= 20") as info:
        small.plan(good_forces(20), height=0.45, velocity=2.0)
    assert f"{p} positions" in str(info.value)
    Planner(table, max_samples=20).plan(good_forces(20), height=0.45, velocity=2.0)
    with pytest.raises(errors.CapacityError, match="cannot help") as info:
        small.plan(good_forces(p + 5), height=0.45, velocity=2.0)
    assert f"at most {p} samples" in str(info.value)
    assert "larger max_samples" in str(info.value)  # ... "cannot help", not the advice


def test_planner_takes_a_shipped_tables_name(tmp_path, monkeypatch):
    """Planner("front") is the shipped front table, as `strideplan plan --table front`, even with
    a file of that name in the working folder; a misspelt name lists the shipped ones."""
    f = good_forces()
    by_path = Planner(sp.shipped_table("front")).plan(f, height=0.45, velocity=2.0)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "front").write_bytes(b"not a table")
    by_name = Planner("front").plan(f, height=0.45, velocity=2.0)
    assert (by_name.touchdown, by_name.effort) == (by_path.touchdown, by_path.effort)
    np.testing.assert_array_equal(by_name.torques, by_path.torques)
    assert Planner("rear").limits == Planner(sp.shipped_table("rear")).limits
    with pytest.raises(errors.TableMagicError):
        Planner("./front")  # a path still reads the file
    with pytest.raises(errors.TableFileError, match="'front', 'rear'"):
        Planner("fronts")


def test_more_samples_than_positions(planner):
    planner.plan(good_forces(50), height=0.45, velocity=2.0)
    with pytest.raises(errors.TooManySamplesError):
        planner.plan(good_forces(51), height=0.45, velocity=2.0)


# ------------------------------------------------------------------ speed and height
@pytest.mark.parametrize("v", [0.0, -2.0, np.nan, np.inf, -np.inf, 0.999, 15.0001, 100.0])
def test_speed_out_of_range(planner, v):
    with pytest.raises(errors.VelocityOutOfRangeError, match="velocity"):
        planner.plan(good_forces(), height=0.45, velocity=v)


@pytest.mark.parametrize("v", [1.0, 15.0])
def test_speed_range_is_inclusive(planner, v):
    planner.plan(good_forces(), height=0.45, velocity=v)


@pytest.mark.parametrize("h", [np.nan, np.inf, -np.inf, 0.0, 0.3999, 0.40 - 2e-9, 0.50 + 2e-9, 0.6])
def test_height_out_of_range(planner, h):
    with pytest.raises(errors.HeightOutOfRangeError, match="height"):
        planner.plan(good_forces(), height=h, velocity=2.0)


@pytest.mark.parametrize("h", [0.40 - 0.5e-9, 0.50 + 0.5e-9, 0.4321])
def test_height_tolerance_and_between_rows(planner, h):
    planner.plan(good_forces(), height=h, velocity=2.0)


def test_order_shape_before_range(planner):
    # several problems at once: the first check in the documented order wins
    with pytest.raises(errors.ShapeError):
        planner.plan(np.full((3,), np.nan), height=np.nan, velocity=-1.0)
    with pytest.raises(errors.HeightOutOfRangeError):
        planner.plan(np.full((3, 2), np.nan), height=np.nan, velocity=-1.0)
    with pytest.raises(errors.VelocityOutOfRangeError):
        planner.plan(np.full((3, 2), np.nan), height=0.45, velocity=-1.0)


@pytest.mark.parametrize("bad", [np.True_, np.False_, 1, 0, "yes", "", 1.0, [True], None])
def test_capability_takes_only_a_real_bool_or_none(planner, bad):
    if bad is None:  # the default: evaluated on first access, a bool matrix
        assert planner.plan(good_forces(), height=0.45, velocity=2.0).capability.dtype == bool
        return
    with pytest.raises(errors.PlanOptionError, match="capability must be True") as info:
        planner.plan(good_forces(), height=0.45, velocity=2.0, capability=bad)
    assert "pass a real bool" in str(info.value)
    assert isinstance(info.value, TypeError)  # a generic handler of a wrong type still catches it
    for good in (True, False):
        plan = planner.plan(good_forces(), height=0.45, velocity=2.0, capability=good)
        assert (plan.capability is None) == (not good)


@pytest.mark.parametrize("huge", [10**400, -(10**400), 10**5000], ids=["1e400", "-1e400", "1e5000"])
def test_numbers_too_large_for_a_float_get_a_strideplan_error(planner, table, huge):
    """A Python int (or Fraction) beyond the float range: a strideplan error naming the argument,
    never an OverflowError traceback."""
    from fractions import Fraction

    calls = {
        "height": lambda x: planner.plan(good_forces(), height=x, velocity=2.0),
        "velocity": lambda x: planner.plan(good_forces(), height=0.45, velocity=x),
        "height ": lambda x: planner.constraints(0, 5, height=x, velocity=2.0),
        "velocity ": lambda x: planner.constraints(0, 5, height=0.45, velocity=x),
        "load_limit": planner.set_load_limit,
    }
    for name, call in calls.items():
        for value in (huge, Fraction(huge, 3)):
            with pytest.raises(errors.StrideplanError, match=name.strip()) as info:
                call(value)
            assert "too large" in str(info.value)
            assert not isinstance(info.value, OverflowError)
    assert planner.load_limit is None  # the refused limit was not set
    for limits in ((huge, 1.0), (1.0, huge)):
        with pytest.raises(errors.InvalidArgumentError, match="limits"):
            Planner(table, limits=limits)
    with pytest.raises(errors.LoadLimitError, match="load_limit"):
        Planner(table, load_limit=huge)


def test_bad_limits_and_table_argument(table):
    for lim in [(0.0, 10.0), (10.0, -1.0), (np.nan, 5.0), (5.0, np.inf)]:
        with pytest.raises(errors.StrideplanError, match="limits"):
            Planner(table, limits=lim)
    with pytest.raises(TypeError):
        Planner(12345)
    with pytest.raises(ValueError, match="max_samples"):
        Planner(table, max_samples=0)


def test_core_binding_refuses_arrays_that_need_a_copy(table):
    """The raw binding takes forces with noconvert: no hidden copy inside plan()."""
    core = Planner(table)._core
    cap = core.capacity
    out = _core.PlanResult(cap)
    st = core.plan(good_forces(), 0.45, 2.0, out)
    assert st == _core.Status.Ok
    with pytest.raises(TypeError):
        core.plan(good_forces().astype(np.float32), 0.45, 2.0, out)
    with pytest.raises(TypeError):
        core.plan(good_forces().tolist(), 0.45, 2.0, out)
    f = good_forces()
    swapped = f.astype(f.dtype.newbyteorder())  # float64 with the other byte order
    raw = np.zeros(f.size * 8 + 1, dtype=np.uint8)
    misaligned = raw[1:].view(np.float64).reshape(f.shape)  # C-contiguous, not 8-byte aligned
    misaligned[...] = f
    ref = Planner(table).plan(f, height=0.45, velocity=2.0)
    for g in (swapped, misaligned, np.asfortranarray(f)):
        with pytest.raises(TypeError):
            core.plan(g, 0.45, 2.0, out)
        # The public planner converts them: the same plan as from the native array.
        plan = Planner(table).plan(g, height=0.45, velocity=2.0)
        assert (plan.touchdown, plan.effort) == (ref.touchdown, ref.effort)
    for g in (f[:, :1], f.ravel()[:2]):  # not (s, 2): refused here, a ShapeError in public
        with pytest.raises(TypeError):
            core.plan(g, 0.45, 2.0, out)
        with pytest.raises(errors.ShapeError):
            Planner(table).plan(g, height=0.45, velocity=2.0)


# ------------------------------------------------------------------ tables
def _reseal(b: bytearray) -> bytes:
    size = struct.unpack_from("<Q", b, 16)[0]
    struct.pack_into("<I", b, size - 8, zlib.crc32(bytes(b[: size - 8])) & 0xFFFFFFFF)
    return bytes(b)


def _corrupt(good: bytes, kind: str) -> bytes:
    b = bytearray(good)
    coeff0 = 136 + 8 * 3 + (3 * 50 + 7) // 8 * 8
    if kind == "magic":
        b[0:8] = b"NOTABLE\x00"
        return bytes(b)
    if kind == "short":
        return bytes(b[:100])
    if kind == "version":
        struct.pack_into("<I", b, 8, 3)
        return bytes(b)
    if kind == "truncated":
        return bytes(b[:-17])
    if kind == "checksum":
        b[coeff0 + 11] ^= 0x10
        return bytes(b)
    if kind == "shape_flags":
        struct.pack_into("<I", b, 12, 1)
        return _reseal(b)
    if kind == "shape_heights":
        struct.pack_into("<d", b, 136 + 8, 0.40)  # rows 0.40, 0.40, 0.50
        return _reseal(b)
    if kind == "shape_dx":
        struct.pack_into("<d", b, 48, -0.01)
        return _reseal(b)
    if kind == "nonfinite":
        struct.pack_into("<d", b, coeff0 + 8 * 40, float("nan"))
        return _reseal(b)
    if kind == "nonfinite_mu":
        struct.pack_into("<d", b, 88, float("inf"))
        return _reseal(b)
    if kind == "leg_hash":  # the leg description edited after tabulation, CRC recomputed
        at = bytes(b).index(b'"name":"') + len(b'"name":"')
        b[at] = ord(chr(b[at]).swapcase())
        return _reseal(b)
    raise AssertionError(kind)


CORRUPTIONS = {
    "magic": errors.TableMagicError,
    "short": errors.TableMagicError,
    "version": errors.TableVersionError,
    "truncated": errors.TableTruncatedError,
    "checksum": errors.TableChecksumError,
    "shape_flags": errors.TableShapeError,
    "shape_heights": errors.TableShapeError,
    "shape_dx": errors.TableShapeError,
    "nonfinite": errors.TableNonFiniteError,
    "nonfinite_mu": errors.TableNonFiniteError,
    "leg_hash": errors.TableShapeError,
}


class _Bytes:
    """A Table-like object whose bytes are given (goes through load_table_from_memory)."""

    def __init__(self, data: bytes) -> None:
        self.data = data

    def to_bytes(self) -> bytes:
        return self.data


@pytest.mark.parametrize("kind", sorted(CORRUPTIONS))
def test_corrupt_tables_raise_their_error(table, tmp_path, kind):
    data = _corrupt(table.to_bytes(), kind)
    cls = CORRUPTIONS[kind]
    path = tmp_path / f"{kind}.sptable"
    path.write_bytes(data)
    with pytest.raises(cls, match=str(path.name)):  # C++ file loader; the path is in the message
        Planner(path)
    with pytest.raises(cls):  # C++ memory loader
        Planner(_Bytes(data))
    with pytest.raises(cls):  # the Python reader agrees
        sp.load_table(path)
    status, core = _core.load_table_from_memory(data)
    assert errors.error_class_for(status.name) is cls
    assert not core.loaded


def test_missing_table_file(tmp_path):
    with pytest.raises(errors.TableFileError, match="missing"):
        Planner(tmp_path / "missing.sptable")
    with pytest.raises(errors.TableFileError):
        Planner(str(tmp_path))  # a directory


# ------------------------------------------------------------------ the status -> error map
NEGATIVE = [s for s in _core.Status.__members__.values() if int(s) < 0]


def test_status_map_is_total():
    assert len(NEGATIVE) >= 18
    for status in NEGATIVE:
        cls = errors.error_class_for(status.name)
        assert issubclass(cls, errors.StrideplanError)
        message = _core.to_string(status)
        assert message
        assert message != "unknown status"
        with pytest.raises(cls) as info:
            errors.raise_for_status(status, message, height=0.1)
        assert message in str(info.value)
        assert "height=0.1" in str(info.value)
    errors.raise_for_status(_core.Status.Ok, "ok")  # no error


def test_every_error_status_has_its_own_class():
    names = [
        "ErrorNonFiniteForce",
        "ErrorHeightOutOfRange",
        "ErrorVelocityOutOfRange",
        "ErrorEmptyProfile",
        "ErrorCapacity",
        "ErrorTooManySamples",
        "ErrorFileIO",
        "ErrorTableMagic",
        "ErrorTableVersion",
        "ErrorTableTruncated",
        "ErrorTableChecksum",
        "ErrorTableShape",
        "ErrorTableNonFinite",
        "ErrorTableMisaligned",
        "ErrorResultCapacity",
        "ErrorNoTable",
        "ErrorInvalidArgument",
        "ErrorThermalInput",
        "ErrorTouchdownOutOfRange",
        "ErrorRowsCapacity",
        "ErrorSupplyInvalid",
        "ErrorSupplyCurrent",
        "ErrorTableNoJointRates",
        "ErrorLoadInvalid",
    ]
    assert sorted(names) == sorted(s.name for s in NEGATIVE)
    classes = [errors.error_class_for(n) for n in names]
    assert len(set(classes)) == len(classes)
    assert errors.ShapeError not in classes  # shape/dtype is caught in Python, its own class
