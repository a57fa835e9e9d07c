"""Table files: exactness in speed, the byte format, and every way a file can be bad.

References: the direct dynamics (``leg.envelope``, itself checked against Pinocchio in
test_dynamics.py) for the exact-in-v^2 claim; zlib's CRC-32 and the documented layout
(tables/README.md) for the format; the shipped MANIFEST.json for reproducibility; the numpy
height blend, SDFE points and membership test of ``reference.table`` for the C++ core's, which
the package's ``Table`` and ``Envelope`` answer with.
"""

from __future__ import annotations

import hashlib
import importlib.util
import re
import struct
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import table as ref

import strideplan as sp
from strideplan import errors
from strideplan.envelope import (
    CONSTRAINTS,
    leg_axis,
    sdfe_contains,
    sdfe_margins,
    sdfe_torques,
)

ROOT = Path(__file__).resolve().parents[2]
TABLES = ROOT / "tables"


@pytest.fixture(scope="module")
def table() -> sp.Table:
    return sp.tabulate(
        sp.Leg.front(),
        heights=[0.40, 0.45, 0.50],
        velocities=[1.0, 15.0],
        x=np.linspace(-0.28, 0.28, 29),
    )


def test_round_trip_is_bit_exact(table, tmp_path):
    path = table.save(tmp_path / "t.sptable")
    again = sp.load_table(path)
    assert again.to_bytes() == path.read_bytes()
    assert np.array_equal(again.coeffs, table.coeffs)
    assert np.array_equal(again.valid, table.valid)
    assert again.leg == table.leg


def test_layout_matches_the_documented_offsets(table):
    data = table.to_bytes()
    h, p = table.n_heights, table.n_positions
    assert data[:8] == b"SPTABLE\x00"
    assert struct.unpack_from("<I", data, 8)[0] == 1
    assert struct.unpack_from("<Q", data, 16)[0] == len(data)
    assert struct.unpack_from("<III", data, 24) == (h, p, 32)
    a = 136 + 8 * h
    b = a + (h * p + 7) // 8 * 8
    cell = np.frombuffer(data, "<f8", 32, b + 8 * 32 * (1 * p + 5))
    assert np.array_equal(cell, table.coeffs[1, 5])
    assert struct.unpack_from("<I", data, len(data) - 8)[0] == zlib.crc32(data[:-8])
    leg_json = data[b + 8 * h * p * 32 :][: struct.unpack_from("<I", data, 36)[0]]
    assert hashlib.sha256(leg_json).digest() == data[104:136]


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(1.0, 15.0),
    vy=st.floats(-1.0, 1.0),
    ax=st.floats(-30, 30),
    ay=st.floats(-30, 30),
    i=st.integers(0, 28),
    row=st.integers(0, 2),
)
def test_any_speed_in_range_is_exact(table, v, vy, ax, ay, i, row):
    """The table reproduces the direct dynamics at any state, to float64 rounding."""
    h = float(table.heights[row])
    if not table.valid[row, i]:
        return
    lim = np.sqrt(max(table.v_max**2 - v**2, 0.0))  # keep |(v, vy)| inside the range
    vy = float(np.clip(vy, -lim, lim))
    from_table = table.envelope(h, i, v, vy, ax, ay)
    direct = table.leg.envelope(float(table.x[i]), h, v, vy, ax, ay)
    for name in ("F_zf", "F_za", "F_10", "F_01"):
        a, b = getattr(from_table, name), getattr(direct, name)
        assert np.max(np.abs(a - b)) <= 1e-12 * max(1.0, np.max(np.abs(b))), name


def _test_heights(table: sp.Table) -> list[float]:
    """Heights on, next to, between and just outside the rows (the tolerance's edges)."""
    hs = []
    for r, hr in enumerate(table.heights):
        for off in (-2e-9, -1e-9, -0.5e-9, 0.0, 0.5e-9, 1e-9, 2e-9, 1e-6, -1e-6):
            hs += [np.nextafter(hr + off, -1.0), hr + off, np.nextafter(hr + off, 2.0)]
        if r + 1 < table.n_heights:
            hs += list(np.linspace(hr, table.heights[r + 1], 7)[1:-1])
    return [float(h) for h in hs]


def test_the_core_blends_rows_as_the_reference(table):
    """``Table.row_blend`` and ``Table.cells`` (the C++ core) against the numpy blend, bit for
    bit, at heights on, between and just outside the rows; out of range for both alike."""
    accepted = rejected = 0
    for h in _test_heights(table):
        try:
            want = ref.row_blend(table.heights, h)
        except errors.HeightOutOfRangeError:
            with pytest.raises(errors.HeightOutOfRangeError, match="rows"):
                table.row_blend(h)
            with pytest.raises(errors.HeightOutOfRangeError):
                table.cells(h)
            rejected += 1
            continue
        assert table.row_blend(h) == want, h
        c, ok = table.cells(h)
        c_ref, ok_ref = ref.cells(table, h)
        assert c.tobytes() == c_ref.tobytes(), h
        assert np.array_equal(ok, ok_ref), h
        accepted += 1
    assert accepted > 20
    assert rejected > 5


def test_f_zf_is_the_planners(table):
    """``Table.f_zf`` (the core's blended cells, ``F_zf,P0 + v^2 F_zf,Pxx``) is the planner's
    ``F_zf`` bit for bit: its contact rows ``-F_y <= -F_zf,y`` on and between rows."""
    contact = sp.constraints.ROW_NAMES.index("contact")
    planner = sp.Planner(table, max_samples=table.n_positions)
    for h in (0.40, 0.4137, 0.45, 0.4861):
        for v in (1.0, 3.3, 7.1, 14.9):
            _, ok = table.cells(h)
            b = planner.constraints(0, table.n_positions, height=h, velocity=v).b
            assert (-b[ok, contact]).tobytes() == table.f_zf(h, v)[ok, 1].tobytes(), (h, v)


def test_the_core_envelope_is_the_reference_points(table):
    """``Table.envelope`` (the C++ ``TableView::envelope``) against the numpy points of the
    blended cell: the maps bit for bit; the points to rounding (the products are grouped
    differently: the core's ``(P_xx v) v``, the reference's ``P_xx (v v)``)."""
    rng = np.random.default_rng(5)
    checked = 0
    for h in (0.40, 0.4137, 0.45, 0.4861):
        c_ref, ok = ref.cells(table, h)
        for i in np.flatnonzero(ok)[::3]:
            v, vy, ax, ay = rng.uniform(1.0, 10.0), rng.uniform(-1, 1), *rng.uniform(-30, 30, 2)
            env = table.envelope(h, int(i), v, vy, ax, ay)
            zf, za, t_map, tinv = ref.envelope_points(c_ref[i], v, vy, ax, ay)
            assert env.T.tobytes() == t_map.tobytes()
            assert env.Tinv.tobytes() == tinv.tobytes()
            for got, want in ((env.F_zf, zf), (env.F_za, za)):
                scale = np.abs(c_ref[i][4:32]).max() * max(1.0, v * v, abs(ax), abs(ay))
                assert np.max(np.abs(got - want)) <= 1e-14 * scale
            checked += 1
    assert checked > 20


def test_the_core_decides_membership_as_the_reference(table):
    """``sdfe_contains``, ``sdfe_margins`` and ``sdfe_torques`` (the C++ ``Envelope``, batched)
    against the numpy test on the same states, bit for bit, over forces near the boundaries,
    broadcast over (states, forces), with and without a load limit and a torque interval."""
    c, ok = table.cells(0.43)
    idx = np.flatnonzero(ok)
    v2 = 16.0
    za = c[idx, 4:6] + v2 * c[idx, 6:8]
    zf = c[idx, 8:10] + v2 * c[idx, 10:12]
    tinv = c[idx, 0:4].reshape(-1, 2, 2)
    t_map = c[idx, 12:16].reshape(-1, 2, 2)
    rng = np.random.default_rng(11)
    # Forces at torques near the limits and foot forces near the cone: every constraint binds.
    tau = rng.uniform(-1.1, 1.1, (200, idx.size, 2)) * np.array([table.ts_max, table.tk_max])
    F = za + np.einsum("pij,spj->spi", t_map, tau)
    F[::4] = zf + rng.uniform([-300, -20], [300, 800], (50, idx.size, 2))
    args = (F, zf, za, tinv, table.ts_max, table.tk_max, table.mu)
    assert np.array_equal(sdfe_torques(F, za, tinv), ref.sdfe_torques(F, za, tinv))
    lo = -np.array([table.ts_max, 0.5 * table.tk_max])
    hi = np.array([0.5 * table.ts_max, table.tk_max])
    # The load limit along each state's leg (x_i, 0.43), the axes the table's envelopes carry.
    axis = leg_axis(table.x[idx], 0.43)
    loaded: dict[str, Any] = {"load_max": 700.0, "axis": axis}
    for kw in ({}, loaded, {"interval": (lo, hi)}, {"interval": (lo, hi), **loaded}):
        inside = sdfe_contains(*args, **kw)
        assert np.array_equal(inside, ref.sdfe_contains(*args, **kw))
        assert 0.05 < inside.mean() < 0.95
    for kw in ({}, loaded):
        m, code = sdfe_margins(*args, **kw)
        m_ref, code_ref = ref.sdfe_margins(*args, **kw)
        assert m.tobytes() == m_ref.tobytes()
        assert np.array_equal(code, code_ref)
        assert {CONSTRAINTS[k] for k in np.unique(code)} >= {"shoulder_torque", "friction"}
    one = table.envelope(0.43, int(idx[3]), 4.0)
    assert one.contains(F[0, 3]) == bool(
        ref.sdfe_contains(F[0, 3], zf[3], za[3], tinv[3], *args[4:])
    )


def _blend_error(spacing: float) -> tuple[float, float]:
    """Worst torque error (fraction of the limit) at a mid-row height: for |x| <= 0.2 m, and over
    every cell valid in both rows."""
    leg = sp.Leg.front()
    x = np.linspace(-0.28, 0.28, 29)
    t = sp.tabulate(leg, heights=[0.45 - spacing / 2, 0.45 + spacing / 2], velocities=[1, 15], x=x)
    ok = np.flatnonzero(t.valid[0] & t.valid[1])
    interior, edge = 0.0, 0.0
    for i in ok:
        env = t.envelope(0.45, int(i), 8.0)
        ref = leg.envelope(float(t.x[i]), 0.45, 8.0)
        demand = ref.F_zf + np.array([0.0, 600.0])
        err = float(
            np.max(np.abs(env.torques(demand) - ref.torques(demand)) / np.array(leg.torque_limits))
        )
        if abs(t.x[i]) <= 0.2:
            interior = max(interior, err)
        edge = max(edge, err)
    return interior, edge


def test_height_between_rows_error_is_measured():
    """Heights between rows are blended linearly (tables/README.md). The torque error for a
    600 N demand, as a fraction of the limit, is small inside the workspace and falls as the
    square of the row spacing (linear interpolation); the README quotes these figures."""
    interior_5, edge_5 = _blend_error(0.05)
    interior_25, _ = _blend_error(0.025)
    assert 0 < interior_5 < 0.06
    assert edge_5 > interior_5  # near the reach limit the state changes fastest with height
    assert 3.0 < interior_5 / interior_25 < 5.0


def test_out_of_range_queries_raise(table):
    with pytest.raises(errors.VelocityOutOfRangeError, match=r"\[1.0, 15.0\]"):
        table.envelope(0.45, 10, 20.0)
    with pytest.raises(errors.HeightOutOfRangeError, match="rows"):
        table.envelope(0.30, 10, 5.0)
    with pytest.raises(errors.HeightOutOfRangeError):
        table.envelope(float("nan"), 10, 5.0)


def _rewrite_crc(data: bytearray) -> bytes:
    struct.pack_into("<I", data, len(data) - 8, zlib.crc32(bytes(data[:-8])))
    return bytes(data)


def test_each_bad_file_raises_its_own_error(table, tmp_path):
    good = table.to_bytes()
    bad_magic = bytearray(good)
    bad_magic[0:8] = b"NOTATABL"
    bad_version = bytearray(good)
    struct.pack_into("<I", bad_version, 8, 3)
    bad_crc = bytearray(good)
    bad_crc[200] ^= 0xFF
    bad_shape = bytearray(good)
    struct.pack_into("<I", bad_shape, 32, 31)
    bad_nan = bytearray(good)
    struct.pack_into("<d", bad_nan, 48, float("nan"))
    cases = {
        errors.TableMagicError: bytes(bad_magic),
        errors.TableVersionError: bytes(bad_version),
        errors.TableTruncatedError: good[:-100],
        errors.TableChecksumError: bytes(bad_crc),
        errors.TableShapeError: _rewrite_crc(bad_shape),
        errors.TableNonFiniteError: _rewrite_crc(bad_nan),
    }
    for cls, data in cases.items():
        path = tmp_path / f"{cls.__name__}.sptable"
        path.write_bytes(data)
        with pytest.raises(cls) as info:
            sp.load_table(path)
        assert type(info.value) is cls
        assert len(str(info.value)) > 30  # says what is wrong and what to do
    with pytest.raises(errors.TableFileError, match="cannot read"):
        sp.load_table(tmp_path / "missing.sptable")
    with pytest.raises(errors.TableMagicError):
        sp.Table.from_bytes(b"")


def test_tabulate_rejects_bad_grids():
    leg = sp.Leg.front()
    with pytest.raises(errors.ShapeError, match="equally spaced"):
        sp.tabulate(leg, heights=[0.45], velocities=[0, 5], x=[-0.1, 0.0, 0.2])
    with pytest.raises(errors.ShapeError, match="increasing"):
        sp.tabulate(leg, heights=[0.45, 0.40], velocities=[0, 5], x=np.linspace(-0.1, 0.1, 5))
    with pytest.raises(errors.NonFiniteError):
        sp.tabulate(leg, heights=[np.nan], velocities=[0, 5], x=np.linspace(-0.1, 0.1, 5))
    with pytest.raises(errors.UnreachableStateError):
        sp.tabulate(leg, heights=[0.9], velocities=[0, 5], x=np.linspace(-0.1, 0.1, 5))


def test_tabulate_refuses_a_height_row_with_no_reachable_cell():
    """One unreachable row among good ones is refused, naming its height and what the leg
    reaches: the heights when it reaches no position there, else its positions at that height."""
    leg = sp.Leg.front()
    x = np.linspace(-0.3, 0.3, 20)
    with pytest.raises(errors.UnreachableStateError, match=r"height -0\.4 m") as info:
        sp.tabulate(leg, heights=[-0.4, 0.45], velocities=[0, 5], x=x)
    lo, hi = (float(v) for v in re.findall(r"(-?\d\.\d+) to (-?\d\.\d+) m", str(info.value))[0])
    # The leg reaches some position just inside the range it reports, none just outside.
    assert leg.reachable_x(lo + 0.01)
    assert leg.reachable_x(hi - 0.01)
    for h in (lo - 0.01, hi + 0.01):
        with pytest.raises(errors.UnreachableStateError):
            leg.reachable_x(h)
    with pytest.raises(errors.UnreachableStateError, match=r"height 0\.45 m") as info:
        sp.tabulate(leg, heights=[0.45, 0.5], velocities=[0, 5], x=np.linspace(0.5, 0.6, 20))
    a, b = leg.reachable_x(0.45)
    assert f"reaches x in [{a:.4f}, {b:.4f}] m" in str(info.value)


def test_make_tables_regenerates_the_shipped_tables_and_manifest_byte_for_byte(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``python tables/make_tables.py`` (run here into a scratch folder) writes the shipped
    tables and MANIFEST.json again, to the byte, over the files it wrote before."""
    spec = importlib.util.spec_from_file_location("make_tables", TABLES / "make_tables.py")
    assert spec is not None
    assert spec.loader is not None
    make_tables = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_tables)
    monkeypatch.setattr(make_tables, "HERE", tmp_path)
    for _ in range(2):  # the second run replaces the first run's files
        manifest = make_tables.build()
    names = ["front_leg.sptable", "rear_leg.sptable"]
    assert sorted(manifest["tables"]) == names
    for name in names:
        shipped = (TABLES / name).read_bytes()
        assert hashlib.sha256(shipped).hexdigest() == manifest["tables"][name]["sha256"]
        assert (tmp_path / name).read_bytes() == shipped
    assert (tmp_path / "MANIFEST.json").read_bytes() == (TABLES / "MANIFEST.json").read_bytes()
    capsys.readouterr()
