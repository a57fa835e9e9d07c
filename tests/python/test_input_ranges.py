"""Inputs at the edges of their ranges: accepted ones give finite, checked results; rejected ones
raise the specific exception of ``strideplan.errors`` (never NaN, a bare built-in error or a
pybind11 signature message).

- torque limits: one physical range (``strideplan.envelope.TORQUE_LIMIT_RANGE``, the C++
  ``kMinTorqueLimit``/``kMaxTorqueLimit``) for tables, planners, legs, tabulation and force maps;
  inside it the effort is finite and equals its closed form (thesis 5.2.3);
- heights: one rule (tables/README.md, "Heights between rows") for ``Table`` and the C++ table,
  checked on heights a few ulps around every row and its tolerance;
- the force-map counter: zero friction, grids reaching beyond ``kMaxForce``, negative speeds;
- the thermal model: currents beyond ``MAX_CURRENT``;
- argument types and sizes of the planner.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest

import strideplan as sp
from strideplan import _core, errors
from strideplan import forcemap as fmod
from strideplan.envelope import TORQUE_LIMIT_RANGE, sdfe_contains
from strideplan.thermal.checks import MAX_CURRENT


@pytest.fixture(scope="module")
def table() -> sp.Table:
    return sp.tabulate(
        sp.Leg.front(),
        heights=[0.40, 0.45, 0.50],
        velocities=[0, 15],
        x=np.linspace(-0.25, 0.25, 40),
    )


def _forces(table: sp.Table, s: int = 10, h: float = 0.45, v: float = 3.0) -> np.ndarray:
    t = (np.arange(s) + 0.5) / s
    return table.f_zf(h, v)[5 : 5 + s] + np.c_[np.zeros(s), 200 * t * (1 - t) + 5.0]


def _with_limits(table: sp.Table, ts: float, tk: float) -> bytes:
    """The table's bytes with other torque limits, CRC recomputed (a table that passes it)."""
    b = bytearray(table.to_bytes())
    struct.pack_into("<dd", b, 72, ts, tk)
    struct.pack_into("<I", b, len(b) - 8, zlib.crc32(bytes(b[:-8])) & 0xFFFFFFFF)
    return bytes(b)


# ------------------------------------------------------------------ torque limits
@pytest.mark.parametrize("limits", [(5e-324, 100.0), (1e200, 1e200), (20.0, 1.1e6), (0.0, 1.0)])
def test_tables_with_limits_outside_the_physical_range_are_rejected(table, limits):
    data = _with_limits(table, *limits)
    with pytest.raises(errors.TableShapeError, match="torque limits"):
        sp.Table.from_bytes(data)
    with pytest.raises(errors.TableShapeError):  # the C++ reader
        sp.Planner(data)


@pytest.mark.parametrize("limits", [(1e200, 1e200), (5e-324, 20.0), (20.0, 2e6), (1e-7, 2.0)])
def test_planner_limits_outside_the_physical_range_are_rejected(table, limits):
    with pytest.raises(errors.InvalidArgumentError, match="physical range"):
        sp.Planner(table, limits=limits)
    core = sp.Planner(table)._core
    assert core.set_limits(_core.TorqueLimits(*limits)) == _core.Status.ErrorInvalidArgument
    with pytest.raises(errors.InvalidArgumentError):
        sp.tabulate(sp.Leg.front(), [0.45], [0, 5], np.linspace(-0.1, 0.1, 5), limits=limits)
    with pytest.raises(errors.InvalidLegError, match="physical range"):
        sp.Leg.front().replace(torque_limits=limits)
    with pytest.raises(errors.InvalidArgumentError):
        fmod.force_map(sp.Leg.front(), velocity=2.0, limits=limits, n_configs=20, grid=(20, 20))


def test_effort_at_the_top_of_the_range_is_finite_and_its_closed_form(table):
    """Demands of 1e5 N with 1e6 N m limits (the range's top): the effort is the thesis's
    ``sum_j (ts_max^2 - ts_j^2)/(2 ts_max^2) + (tk_max^2 - tk_j^2)/(2 tk_max^2)`` of the torques
    returned, not 0 * inf."""
    top = TORQUE_LIMIT_RANGE[1]
    f = _forces(table) + np.array([0.0, 1e5])
    plan = sp.Planner(table, limits=(top, top)).plan(f, height=0.45, velocity=3.0)
    assert plan.feasible
    ts, tk = plan.torques[:, 0], plan.torques[:, 1]
    closed = np.sum((top**2 - ts**2) / (2 * top**2) + (top**2 - tk**2) / (2 * top**2))
    assert np.isfinite(plan.effort)
    assert plan.effort == pytest.approx(closed, rel=1e-12)
    assert np.all(np.abs(plan.torques) <= top)


# ------------------------------------------------------------------ heights
def test_one_height_rule_for_python_and_cpp(table):
    """Heights a few ulps and tolerances around every row: Table and the C++ table agree on
    accepting them, and where accepted, on the envelope (the same blend of the same rows)."""
    core = sp.Planner(table).table
    tol = 1e-9
    heights = []
    for hr in table.heights:
        for off in (-2 * tol, -tol, -0.5 * tol, 0.0, 0.5 * tol, tol, 2 * tol, 1e-6, -1e-6):
            h = hr + off
            heights += [np.nextafter(h, -1.0), h, np.nextafter(h, 2.0)]
    accepted = rejected = 0
    for h in heights:
        status, env = core.envelope(float(h), 3, 2.0)
        try:
            py = table.envelope(float(h), 3, 2.0)
        except errors.HeightOutOfRangeError:
            assert status == _core.Status.ErrorHeightOutOfRange, h
            rejected += 1
            continue
        assert status == _core.Status.Ok, h
        np.testing.assert_allclose(py.F_za, env.F_za, rtol=1e-13, atol=1e-9)
        np.testing.assert_allclose(py.F_zf, env.F_zf, rtol=1e-13, atol=1e-9)
        accepted += 1
    assert accepted > 0
    assert rejected > 0
    # The case of the report: 1e-9 below the first row is out of range for both.
    h0 = table.heights[0] - 1e-9
    with pytest.raises(errors.HeightOutOfRangeError):
        table.row_blend(h0)
    with pytest.raises(errors.HeightOutOfRangeError):
        sp.Planner(table).plan(_forces(table), height=h0, velocity=3.0)


# ------------------------------------------------------------------ force maps
def test_force_map_with_zero_friction_counts_like_the_exact_test():
    rng = np.random.default_rng(3)
    n = 30
    zf = rng.normal(0.0, 50.0, (n, 2))
    za = zf + rng.normal(0.0, 50.0, (n, 2))
    ti = rng.normal(0.0, 0.3, (n, 2, 2))
    grid = {"fx0": -200.0, "dfx": 5.0, "nx": 81, "fy0": -200.0, "dfy": 5.0, "ny": 81}
    counts = fmod.count_forces(zf, za, ti, ts_max=20.0, tk_max=60.0, mu=0.0, **grid)
    fx = grid["fx0"] + grid["dfx"] * np.arange(grid["nx"])
    fy = grid["fy0"] + grid["dfy"] * np.arange(grid["ny"])
    F = np.stack(np.meshgrid(fx, fy), axis=-1).reshape(-1, 2)
    brute = sum(sdfe_contains(F, zf[c], za[c], ti[c], 20.0, 60.0, 0.0) for c in range(n))
    np.testing.assert_array_equal(counts.ravel(), brute)


@pytest.mark.parametrize(
    "grid",
    [
        {"fx0": -1e308, "dfx": 1e308, "nx": 4, "fy0": 0.0, "dfy": 1.0, "ny": 4},
        {"fx0": 0.0, "dfx": 1.0, "nx": 4, "fy0": -1e300, "dfy": 1e300, "ny": 3},
        {"fx0": 0.0, "dfx": 1e9, "nx": 3, "fy0": 0.0, "dfy": 1.0, "ny": 3},
    ],
)
def test_force_map_grids_beyond_the_force_range_are_rejected(grid):
    z = np.zeros((1, 2))
    t = np.eye(2)[None]
    with pytest.raises(errors.InvalidArgumentError):
        fmod.count_forces(z, z, t, ts_max=1.0, tk_max=1.0, mu=0.0, **grid)


def test_force_map_speeds_must_be_forward():
    leg = sp.Leg.front()
    for call in (
        lambda: fmod.stride_envelopes(leg, 0.45, -1.0),
        lambda: fmod.force_map(leg, velocity=-0.5, n_configs=20, grid=(20, 20)),
        lambda: fmod.max_speed(leg, v_max=-1.0, n_configs=20),
        lambda: fmod.stride_envelopes(leg, 0.45, b"2"),  # type: ignore[arg-type]
    ):
        with pytest.raises(errors.StrideplanError, match=r"velocity|v_max"):
            call()


def test_force_map_metrics_are_finite_at_the_top_of_the_limit_range():
    top = TORQUE_LIMIT_RANGE[1]
    fm = fmod.force_map(sp.Leg.front(), velocity=2.0, limits=(top, top), n_configs=30)
    assert all(np.isfinite(v) for v in fm.metrics().values())


# ------------------------------------------------------------------ thermal model
def test_thermal_currents_beyond_the_range_raise_thermal_input_error():
    m = sp.MotorThermal.ht05001()
    big = 2 * MAX_CURRENT
    for call in (
        lambda: m.dissipation(1e200),
        lambda: m.dissipation(big),
        lambda: m.simulate([10.0, 1e160], 0.01),
        lambda: m.simulate([10.0, big], 0.01, tempco=True),
        lambda: m.time_to_limit_current(1e155),
        lambda: m.thermal_limit_curve([1.0, big]),
        lambda: sp.thermal.CurrentProfile(np.array([1.0, big]), 0.01),
    ):
        with pytest.raises(errors.ThermalInputError, match="A"):
            call()
    est = _core.ThermalEstimator(m.C, m.H, m.R, m.T_ambient, 0.01)
    assert est.update(big) == _core.Status.ErrorThermalInput
    assert est.update(MAX_CURRENT) == _core.Status.Ok
    assert np.isfinite(est.temperature)
    # inside the range the answers are finite (the closed form I^2 R at the reference state)
    assert m.dissipation(MAX_CURRENT) == pytest.approx(1e12 * m.R)
    assert np.all(np.isfinite(m.simulate([MAX_CURRENT] * 3, 0.01)))
    # with the resistance's temperature coefficient such a current runs away: said, not inf/NaN
    with pytest.raises(errors.ThermalInputError, match="runaway"):
        m.simulate([MAX_CURRENT] * 3, 0.01, tempco=True)


# ------------------------------------------------------------------ planner arguments
def test_a_one_dimensional_force_pair_is_a_shape_error_however_it_is_laid_out(table):
    planner = sp.Planner(table)
    contiguous = np.array([0.0, 300.0])
    strided = np.array([[0.0, 300.0], [1.0, 1.0]]).T[0]  # the same values, not contiguous
    for f in (contiguous, strided, np.zeros((2, 2, 1)), np.zeros(0)):
        with pytest.raises(errors.ShapeError, match="shape"):
            planner.plan(f, height=0.45, velocity=3.0)
    # an (s, 2) profile plans the same contiguous or strided
    f = _forces(table)
    wide = np.zeros((f.shape[0], 4))
    wide[:, ::2] = f
    a = planner.plan(f, height=0.45, velocity=3.0)
    b = planner.plan(wide[:, ::2], height=0.45, velocity=3.0)
    assert a.touchdown == b.touchdown
    assert a.effort == b.effort


@pytest.mark.parametrize("bad", [b"0.45", "0.45", None, [0.45]])
def test_heights_and_speeds_must_be_real_numbers(table, bad):
    planner = sp.Planner(table)
    f = _forces(table)
    with pytest.raises(errors.StrideplanError, match="real number"):
        planner.plan(f, height=bad, velocity=3.0)
    with pytest.raises(errors.StrideplanError, match="real number"):
        planner.plan(f, height=0.45, velocity=bad)
    with pytest.raises(errors.StrideplanError, match="real number"):
        table.row_blend(bad)  # type: ignore[arg-type]
    # numpy scalars and ints are real numbers
    assert planner.plan(f, height=np.float32(0.45), velocity=np.int64(3)).feasible


@pytest.mark.parametrize("n", [2**31, 2**40, 0, -1, 2.5, "64"])
def test_max_samples_outside_its_range_is_a_size_limit_error(table, n):
    with pytest.raises(errors.SizeLimitError, match="max_samples"):
        sp.Planner(table, max_samples=n)
