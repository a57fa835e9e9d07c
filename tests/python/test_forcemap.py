"""Force maps (thesis 5.1, fig 5-4) and the along-stride envelopes (4.2.2).

Cross-validated: the C++ weighted counts against a brute force made with ``Leg.envelope(...)``
and ``Envelope.contains`` (``reference.forcemap.brute_force_counts``, exact equality),
and against a numpy brute force with its own SDFE test on random and degenerate SDFEs
(``reference.forcemap.numpy_counts``, exact equality); the metrics against their definitions; the maximum-speed
estimate against the sign change of the propulsive reach. Thesis trends at the seed parameters:
the propulsive area falls with speed (5.1, figs 4-14..4-17), a higher shoulder narrows the force
cone (figs 4-10..4-13), added distal mass lowers the maximum-speed estimate.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from reference.forcemap import brute_force_counts, numpy_counts

import strideplan as sp
from strideplan import _core
from strideplan import forcemap as fmod
from strideplan.errors import NonFiniteError, ShapeError, StrideplanError
from strideplan.studies import add_point_mass


@pytest.fixture(scope="module")
def leg() -> sp.Leg:
    return sp.Leg.front()


@pytest.fixture(scope="module")
def workspace(leg: sp.Leg) -> np.ndarray:
    return fmod.workspace_states(leg, 400)[1]


# ------------------------------------------------------------------------- exact counting
@pytest.mark.parametrize(
    ("velocity", "limits", "friction"),
    [(2.0, None, None), (9.0, (15.0, 60.0), 0.6)],
)
def test_counts_equal_envelope_contains_brute_force(
    leg: sp.Leg, velocity: float, limits: tuple[float, float] | None, friction: float | None
) -> None:
    fm = fmod.force_map(
        leg, velocity, grid=(41, 33), n_configs=60, limits=limits, friction=friction
    )
    ref = brute_force_counts(leg, fm)
    assert fm.counts.dtype == np.int32
    assert fm.counts.shape == (33, 41)
    assert fm.counts.max() > 1  # overlapping envelopes: a real weighting
    np.testing.assert_array_equal(fm.counts, ref)


def test_stride_map_equals_brute_force(leg: sp.Leg) -> None:
    fm = fmod.stride_map(leg, 0.45, 5.0, n=20, grid=(37, 29))
    np.testing.assert_array_equal(fm.counts, brute_force_counts(leg, fm))


def test_core_equals_numpy_on_the_full_workspace(leg: sp.Leg, workspace: np.ndarray) -> None:
    fm = fmod.force_map(leg, 2.0, grid=(250, 250), shoulder=workspace)
    ref = numpy_counts(fm.F_zf, fm.F_za, fm.Tinv, fm.ts_max, fm.tk_max, fm.mu, fm.fx, fm.fy)
    np.testing.assert_array_equal(fm.counts, ref)
    assert 350 <= fm.n_configs <= 450


def _random_sdfes(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    zf = rng.normal(0, 20, (n, 2))
    za = zf + rng.normal(0, 30, (n, 2))
    ti = rng.normal(0, 0.3, (n, 2, 2))
    ti[: n // 4, 0, 0] = 0.0  # torque rows independent of F_x: whole-row slabs
    ti[n // 4 : n // 2, 1, 0] = 0.0
    return zf, za, ti


@pytest.mark.parametrize("mu", [0.0, 0.35, 0.9, 3.0])
def test_core_equals_numpy_on_random_sdfes(mu: float) -> None:
    rng = np.random.default_rng(int(mu * 100) + 7)
    zf, za, ti = _random_sdfes(rng, 120)
    fx0, dfx, nx, fy0, dfy, ny = -200.0, 2.5, 161, -40.0, 2.0, 131
    # Put some apexes exactly on grid points: with mu = 0 the cone is the single column fx = zfx.
    zf[::3, 0] = fx0 + dfx * rng.integers(0, nx, zf[::3].shape[0])
    zf[::5, 1] = fy0 + dfy * rng.integers(0, ny, zf[::5].shape[0])
    counts = fmod.count_forces(
        zf, za, ti, ts_max=8.0, tk_max=5.0, mu=mu, fx0=fx0, dfx=dfx, nx=nx, fy0=fy0, dfy=dfy, ny=ny
    )
    fx = fx0 + dfx * np.arange(nx, dtype=float)
    fy = fy0 + dfy * np.arange(ny, dtype=float)
    ref = numpy_counts(zf, za, ti, 8.0, 5.0, mu, fx, fy)
    np.testing.assert_array_equal(counts, ref)
    assert counts.sum() > 0


def test_single_cell_and_thin_envelopes() -> None:
    # A parallelogram far thinner than a cell that still holds exactly one grid point.
    zf = np.array([[0.0, -10.0]])
    za = np.array([[3.0, 4.0]])
    ti = np.array([[[1e3, 0.0], [0.0, 1e3]]])  # |F - F_za| <= 1e-3 N per axis
    counts = fmod.count_forces(
        zf, za, ti, ts_max=1.0, tk_max=1.0, mu=1.0, fx0=0.0, dfx=1.0, nx=10, fy0=0.0, dfy=1.0, ny=10
    )
    expected = np.zeros((10, 10), np.int32)
    expected[4, 3] = 1
    np.testing.assert_array_equal(counts, expected)
    empty = fmod.count_forces(
        np.empty((0, 2)),
        np.empty((0, 2)),
        np.empty((0, 2, 2)),
        ts_max=1,
        tk_max=1,
        mu=1,
        fx0=0,
        dfx=1,
        nx=3,
        fy0=0,
        dfy=1,
        ny=2,
    )
    np.testing.assert_array_equal(empty, np.zeros((2, 3), np.int32))


def test_bad_input_is_reported() -> None:
    z = np.zeros((2, 2))
    t = np.tile(np.eye(2), (2, 1, 1))
    grid = {"fx0": 0.0, "dfx": 1.0, "nx": 4, "fy0": 0.0, "dfy": 1.0, "ny": 4}
    with pytest.raises(ShapeError):
        fmod.count_forces(z, z[:1], t, ts_max=1, tk_max=1, mu=1, **grid)
    bad = z.copy()
    bad[0, 0] = np.nan
    with pytest.raises(NonFiniteError):
        fmod.count_forces(bad, z, t, ts_max=1, tk_max=1, mu=1, **grid)
    with pytest.raises(StrideplanError, match="check the arguments"):
        fmod.count_forces(z, z, t, ts_max=1, tk_max=1, mu=1, **(grid | {"dfx": 0.0}))
    with pytest.raises(StrideplanError):
        fmod.count_forces(z, z, t, ts_max=-1, tk_max=1, mu=1, **grid)
    # The binding itself returns a status, never throws, on wrong shapes or sizes.
    status, _ = _core.force_map_counts(t, z[:1], z, 1.0, 1.0, 1.0, 0.0, 1.0, 4, 0.0, 1.0, 4)
    assert status == _core.Status.ErrorInvalidArgument
    status, _ = _core.force_map_counts(t, z, z, 1.0, 1.0, 1.0, 0.0, 1.0, 0, 0.0, 1.0, 4)
    assert status == _core.Status.ErrorInvalidArgument
    status, _ = _core.force_map_counts(t, z, z, 1.0, 1.0, math.inf, 0.0, 1.0, 4, 0.0, 1.0, 4)
    assert status == _core.Status.ErrorInvalidArgument


# -------------------------------------------------------------------------------- metrics
def test_metrics_follow_their_definitions(leg: sp.Leg, workspace: np.ndarray) -> None:
    fm = fmod.force_map(leg, 2.0, grid=(200, 180), shoulder=workspace, stance_time=0.1)
    cell = (fm.fx[1] - fm.fx[0]) * (fm.fy[1] - fm.fy[0])
    assert fm.cell_area == pytest.approx(cell)
    assert fm.envelope_area == pytest.approx((fm.counts > 0).sum() * cell)
    right = (fm.counts > 0)[:, fm.fx > 0]
    assert fm.propulsive_area_any == pytest.approx(right.sum() * cell)
    assert fm.propulsive_area == pytest.approx(right[fm.fy > 0].sum() * cell)
    assert 0 < fm.propulsive_area <= fm.propulsive_area_any < fm.envelope_area
    assert fm.vertical_impulse == pytest.approx(2.0 / 3.0 * fm.Fby_max * 0.1)
    # F_by,max is the top of the union on F_bx = 0: just below is inside some SDFE, above none.
    envs = fm.envelopes()
    below = np.array([0.0, fm.Fby_max * (1 - 1e-6)])
    above = np.array([0.0, fm.Fby_max * (1 + 1e-6)])
    assert any(e.contains(below) for e in envs)
    assert not any(e.contains(above) for e in envs)
    # Default stance time: the reachable stride length at 45 cm over the speed.
    lo, hi = leg.reachable_x(0.45)
    fm2 = fmod.force_map(leg, 4.0, grid=(20, 20), shoulder=workspace[:50])
    assert fm2.stance_time == pytest.approx((hi - lo) / 4.0)


def test_every_metric_has_one_unit(leg: sp.Leg, workspace: np.ndarray) -> None:
    """METRIC_UNITS names ForceMap.metrics() in its order (then the speed estimate), and the
    sweep's force-map columns declare those units."""
    from strideplan.sweep.metrics import column_unit

    fm = fmod.force_map(leg, 2.0, grid=(20, 20), shoulder=workspace[:20])
    assert list(fmod.METRIC_UNITS) == [*fm.metrics(), "max_speed_estimate"]
    for key, unit in fmod.METRIC_UNITS.items():
        if key not in ("velocity", "max_speed_estimate"):
            assert column_unit(f"{key}_v2") == unit, key


def test_regear_knee_refuses_a_ratio_that_is_not_a_positive_number() -> None:
    from strideplan.studies import regear_knee

    leg = sp.Leg.front()
    for ratio in (0.0, -5.8, math.inf, math.nan):
        with pytest.raises(StrideplanError, match="gear ratio must be"):
            regear_knee(leg, ratio)
    assert regear_knee(leg, 11.6).torque_limits[1] == pytest.approx(2 * leg.torque_limits[1])


def test_comparison_rows_are_the_change_and_relative_change() -> None:
    from strideplan.studies import comparison_rows

    rows = comparison_rows({"area": 2.0, "top": 0.0}, {"area": 3.0, "top": 1.0}, ("A", "B"))
    assert [r["design"] for r in rows] == ["A", "B", "change (B - A)", "relative change"]
    assert rows[1] == {"design": "B", "area": 3.0, "top": 1.0}
    assert (rows[2]["area"], rows[2]["top"]) == (1.0, 1.0)
    assert rows[3]["area"] == 0.5
    assert math.isnan(rows[3]["top"])  # relative to zero: undefined, not inf


def test_sdfe_vertices_bound_the_polygon(leg: sp.Leg) -> None:
    envs = fmod.stride_envelopes(leg, 0.45, 3.0, n=12)
    zf = np.array([e.F_zf for e in envs])
    za = np.array([e.F_za for e in envs])
    ti = np.array([e.Tinv for e in envs])
    pts, feas = fmod.sdfe_vertices(zf, za, ti, *leg.torque_limits, leg.friction)
    for i, e in enumerate(envs):
        poly = e.polygon()
        np.testing.assert_allclose(pts[i][feas[i]][:, 0].max(), poly[:, 0].max(), rtol=1e-9)
        np.testing.assert_allclose(pts[i][feas[i]][:, 1].min(), poly[:, 1].min(), atol=1e-6)


# --------------------------------------------------------------------------- thesis trends
def test_propulsive_area_falls_with_speed(leg: sp.Leg, workspace: np.ndarray) -> None:
    areas = [
        fmod.force_map(
            leg,
            v,
            grid=(200, 200),
            shoulder=workspace,
            fx_range=(-2500, 2500),
            fy_range=(-500, 4000),
        ).propulsive_area
        for v in (2.0, 5.0, 10.0, 15.0)
    ]
    assert all(a > b for a, b in itertools.pairwise(areas)), areas
    assert areas[-1] < 0.3 * areas[0]


def test_higher_shoulder_narrows_the_force_cone(leg: sp.Leg) -> None:
    spreads = [
        fmod.cone_spread(fmod.stride_envelopes(leg, h, 2.0)) for h in (0.35, 0.40, 0.45, 0.50)
    ]
    assert all(a > b for a, b in itertools.pairwise(spreads)), np.degrees(spreads)
    assert math.degrees(spreads[0] - spreads[-1]) > 20


def test_max_speed_is_where_the_propulsive_area_vanishes(
    leg: sp.Leg, workspace: np.ndarray
) -> None:
    vmax = fmod.max_speed(leg, shoulder=workspace)
    assert 5.0 < vmax < 100.0
    lim = (*leg.torque_limits, leg.friction)
    for v, positive in ((vmax - 0.05, True), (vmax + 0.05, False)):
        p = sp.sdfe_points(leg, workspace[:, 0], workspace[:, 1], v)
        ok = p["valid"]
        reach = fmod.propulsive_reach(p["F_zf"][ok], p["F_za"][ok], p["Tinv"][ok], *lim)
        assert (reach > 0) is positive
    past = fmod.force_map(leg, vmax + 0.5, grid=(300, 300), shoulder=workspace)
    assert past.propulsive_area == 0.0
    assert past.envelope_area > 0.0


def test_added_distal_mass_lowers_the_max_speed(leg: sp.Leg) -> None:
    heavy = add_point_mass(leg, 0.1)
    assert heavy.mass == pytest.approx(leg.mass + 0.1)
    assert fmod.max_speed(heavy) < fmod.max_speed(leg) - 0.1


def test_large_results_have_short_reprs() -> None:
    """A ForceMap, a Study and a Table print in one line, not their arrays."""
    from strideplan import studies

    leg = sp.Leg.front()
    fm = fmod.force_map(leg, 2.0, grid=(300, 300), n_configs=60)
    assert len(repr(fm)) < 300
    assert "ForceMap(velocity=2 m/s" in repr(fm)
    st = studies.compare_designs(
        leg, studies.add_point_mass(leg, 0.1), n_configs=40, grid=(60, 60), progress=False
    )
    assert len(repr(st)) < 300
    assert repr(st).count("\n") == 0
    table = sp.tabulate(
        leg,
        heights=np.linspace(0.4, 0.5, 20),
        velocities=[0, 5],
        x=np.linspace(-0.2, 0.2, 10),
        progress=False,
    )
    assert len(repr(table)) < 300
    assert "(20 rows)" in repr(table)


def test_nonsense_inputs_are_refused() -> None:
    """A backward speed would give an infinite stance time; an empty stride no envelopes."""
    leg = sp.Leg.front()
    with pytest.raises(StrideplanError, match=">= 0 m/s"):
        fmod.force_map(leg, -2.0, grid=(20, 20), n_configs=20)
    with pytest.raises(StrideplanError, match="n >= 2"):
        fmod.stride_envelopes(leg, 0.45, 5.0, n=0)


def test_one_default_speed_and_grid_for_every_map() -> None:
    """force_map, stride_map, the studies and the CLI share DEFAULT_VELOCITY and DEFAULT_GRID."""
    import inspect

    from strideplan import studies
    from strideplan.cli import common

    def default(func: object, name: str) -> object:
        return inspect.signature(func).parameters[name].default  # type: ignore[arg-type]

    for func in (fmod.force_map, studies.compare_designs, studies.height_sweep):
        assert default(func, "velocity") == fmod.DEFAULT_VELOCITY, func
    for func in (fmod.force_map, fmod.stride_map, studies.compare_designs, studies.speed_sweep):
        assert default(func, "grid") == fmod.DEFAULT_GRID, func
    assert common.DEFAULT_VELOCITY == fmod.DEFAULT_VELOCITY == 5.0


def test_a_comparison_reports_the_areas_of_its_own_maps(leg: sp.Leg) -> None:
    """A design's row holds the metrics of the map the study keeps for it (one area per leg)."""
    from strideplan import studies

    st = studies.compare_designs(
        leg, studies.add_point_mass(leg, 0.1), n_configs=60, grid=(80, 80), progress=False
    )
    for row, fm in zip(st.rows[:2], st.maps, strict=True):
        assert row["propulsive_area"] == fm.propulsive_area
        assert row["envelope_area"] == fm.envelope_area
        assert fm.velocity == fmod.DEFAULT_VELOCITY
