"""Structural load limit ``d_y <= F_max`` (docs/structural-load.md): off it changes nothing, bit
for bit; a force just above the limit is outside and just below inside, by the direct dynamics
and by the C++ planner alike; ``"load"`` binds where it is the nearest constraint; the force
map's counted area shrinks as the limit drops and equals the unlimited one above the envelopes'
largest ``d_y``; bad limits raise :class:`LoadLimitError`."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

import strideplan as sp
from strideplan import forcemap
from strideplan.cli.validate import stride_demand
from strideplan.constraints import osqp_layout
from strideplan.envelope import RATED_LOAD_FRONT, RATED_LOAD_REAR, sdfe_contains, sdfe_margins
from strideplan.errors import LoadLimitError
from strideplan.planner import Planner
from strideplan.tabulate import Table, tabulate

LEG = sp.Leg.front()
HEIGHTS = (0.40, 0.425, 0.45)


@pytest.fixture(scope="module")
def table() -> Table:
    return tabulate(LEG, HEIGHTS, (0.0, 15.0), np.linspace(-0.30, 0.30, 50))


def _demand(table: Table, h: float, v: float, s: int, peak: float) -> np.ndarray:
    c = (table.x.size - s) // 2
    return stride_demand(LEG, table.x[c : c + s], h, v, peak=peak)


def _same_plan(a: sp.Plan, b: sp.Plan) -> bool:
    if (a.feasible, a.touchdown, a.effort) != (b.feasible, b.touchdown, b.effort):
        return False
    if not np.array_equal(a.capability, b.capability):
        return False
    if not a.feasible:
        return True
    return (
        np.array_equal(a.torques, b.torques)
        and np.array_equal(a.margins, b.margins)
        and a.binding == b.binding
    )


def test_rated_loads_are_the_thesis_values():
    # Tables 3.2 and 3.4: rated force 1000 N (front), 1250 N (rear).
    assert (RATED_LOAD_FRONT, RATED_LOAD_REAR) == (1000.0, 1250.0)


def test_off_is_bit_identical(table):
    rng = np.random.default_rng(3)
    env = LEG.envelope(0.05, 0.42, 3.0)
    F = env.F_zf + rng.normal(0.0, 400.0, (2000, 2))
    args = (F, env.F_zf, env.F_za, env.Tinv, env.ts_max, env.tk_max, env.mu)
    assert np.array_equal(sdfe_contains(*args), sdfe_contains(*args, load_max=math.inf))
    m0, i0 = sdfe_margins(*args)
    m1, i1 = sdfe_margins(*args, load_max=math.inf)
    assert np.array_equal(m0, m1)
    assert np.array_equal(i0, i1)
    plain = Planner(table, max_samples=20)
    cleared = Planner(table, max_samples=20, load_limit=300.0)
    cleared.set_load_limit(None)
    assert cleared.load_limit is None
    for h, v, peak in ((0.425, 2.0, 300.0), (0.4123, 6.0, 700.0), (0.45, 12.0, 150.0)):
        f = _demand(table, h, v, 13, peak)
        assert _same_plan(
            plain.plan(f, height=h, velocity=v), cleared.plan(f, height=h, velocity=v)
        )


def test_direct_dynamics_just_above_outside_just_below_inside():
    rng = np.random.default_rng(5)
    checked = 0
    for x in np.linspace(-0.15, 0.15, 7):
        env = LEG.envelope(float(x), 0.42, 4.0)
        F = env.F_zf + rng.uniform([-300.0, 0.0], [300.0, 2500.0], (400, 2))
        inside = env.contains(F)
        for f in F[inside][:5]:
            dy = float(f[1] - env.F_zf[1])
            above = dataclasses.replace(env, load_max=dy * (1 - 1e-9))
            below = dataclasses.replace(env, load_max=dy * (1 + 1e-9))
            assert below.contains(f)
            assert not above.contains(f)
            margin, name = above.margin(f)
            assert name == "load"
            assert margin == pytest.approx(-1e-9 * dy, rel=1e-4)
            checked += 1
    assert checked >= 20


def test_planner_decides_as_the_python_envelope(table):
    # The C++ capability matrix with a load limit against Envelope.contains with that limit,
    # entry by entry (on a row and between rows), away from the boundaries.
    for h, v, L in ((0.425, 3.0, 500.0), (0.4123, 8.0, 300.0)):
        pl = Planner(table, max_samples=20, load_limit=L)
        f = _demand(table, h, v, 13, 700.0)
        R = pl.plan(f, height=h, velocity=v, capability=True).capability
        checked = removed = 0
        _c, ok = table.cells(h)
        for i in range(table.n_positions):
            if not ok[i]:
                assert not R[i].any()
                continue
            env = table.envelope(h, i, v, load_limit=L)
            assert env.load_max == L
            inside = env.contains(f)
            margin, _ = env.margin(f)
            sure = np.abs(margin) > 1e-6
            assert np.array_equal(R[i][sure], inside[sure])
            checked += int(sure.sum())
            plain = dataclasses.replace(env, load_max=math.inf).contains(f)
            removed += int((plain & ~inside).sum())
        assert checked > 100
        assert removed > 0  # the limit binds somewhere


def test_planner_just_above_keeps_the_stride_and_binds_load(table):
    h, v, s = 0.425, 3.0, 13
    f = _demand(table, h, v, s, 700.0)
    plain = Planner(table, max_samples=20).plan(f, height=h, velocity=v)
    assert plain.feasible
    k = plain.touchdown
    # The chosen stride's vertical foot forces, from the direct dynamics at its positions.
    dy = np.array([f[j, 1] - LEG.envelope(float(table.x[k + j]), h, v).F_zf[1] for j in range(s)])
    j_max = int(np.argmax(dy))
    assert dy[j_max] > 0
    above = Planner(table, max_samples=20, load_limit=dy[j_max] * (1 + 1e-7)).plan(
        f, height=h, velocity=v
    )
    assert above.feasible
    assert above.touchdown == k
    assert above.binding is not None
    assert above.binding[j_max] == "load"
    assert above.margins is not None
    assert above.margins[j_max] == pytest.approx(1e-7 * dy[j_max], rel=1e-3)
    below = Planner(table, max_samples=20, load_limit=dy[j_max] * (1 - 1e-7)).plan(
        f, height=h, velocity=v
    )
    assert below.touchdown != k


@pytest.mark.parametrize("bad", [0.0, -5.0, math.nan, math.inf, -math.inf])
def test_bad_load_limits_raise(table, bad):
    with pytest.raises(LoadLimitError):
        Planner(table, load_limit=bad)
    pl = Planner(table, load_limit=RATED_LOAD_FRONT)
    with pytest.raises(LoadLimitError):
        pl.set_load_limit(bad)
    assert pl.load_limit == RATED_LOAD_FRONT  # unchanged
    with pytest.raises(LoadLimitError):
        forcemap.force_map(LEG, 2.0, grid=(20, 20), n_configs=20, load_limit=bad)
    with pytest.raises(LoadLimitError):
        table.envelope(0.425, 25, 3.0, load_limit=bad)
    with pytest.raises(LoadLimitError):
        LEG.envelope(0.0, 0.42, load_limit=bad)
    if not bad > 0:  # the core itself: NaN or <= 0 (inf there means no limit)
        env = LEG.envelope(0.0, 0.42)
        with pytest.raises(LoadLimitError):
            forcemap.count_forces(
                env.F_zf, env.F_za, env.Tinv, ts_max=23.2, tk_max=134.56, mu=0.9, fx0=-10,
                dfx=1.0, nx=20, fy0=0.0, dfy=1.0, ny=20, load_max=bad,
            )  # fmt: skip
    with pytest.raises(LoadLimitError):
        pl.set_load_limit("1000")  # type: ignore[arg-type]
    with pytest.raises(LoadLimitError):
        table.envelope(0.425, 25, 3.0, load_limit="1000")  # type: ignore[arg-type]


def test_leg_envelope_with_a_limit_is_the_plain_one_with_load_max():
    L = 50.0
    plain = LEG.envelope(0.02, 0.43, 4.0)
    limited = LEG.envelope(0.02, 0.43, 4.0, load_limit=L)
    assert limited.load_max == L
    for field in ("F_zf", "F_za", "T", "Tinv"):
        assert np.array_equal(getattr(limited, field), getattr(plain, field))
    F = plain.F_zf + np.array([0.0, L])  # straight down, d_y = L exactly: admitted
    above = F + np.array([0.0, 1e-9 * L])
    assert plain.contains(F)
    assert plain.contains(above)
    assert limited.contains(F)
    assert not limited.contains(above)


def test_force_map_shrinks_with_the_limit_and_matches_the_direct_test():
    shoulder = forcemap.workspace_states(LEG, 120)[1]
    kw = {"grid": (120, 120), "shoulder": shoulder}
    free = forcemap.force_map(LEG, 2.0, **kw)
    pts, feas = forcemap.sdfe_vertices(
        free.F_zf, free.F_za, free.Tinv, free.ts_max, free.tk_max, free.mu
    )
    dy_max = float(np.max(np.where(feas, pts[..., 1] - free.F_zf[:, None, 1], -np.inf)))
    # Near a straight leg the envelopes reach several kN of foot force, far above the rating.
    assert dy_max > 2 * RATED_LOAD_FRONT
    areas = []
    for L in (dy_max * 1.01, 2000.0, RATED_LOAD_FRONT, 500.0, 200.0):
        m = forcemap.force_map(LEG, 2.0, load_limit=L, **kw)
        assert np.array_equal(m.fx, free.fx)
        assert np.array_equal(m.fy, free.fy)
        areas.append(m.envelope_area)
        # Counts agree with the direct test (sdfe_contains with the limit) cell by cell.
        FX, FY = np.meshgrid(m.fx, m.fy)
        grid = np.stack([FX, FY], axis=-1)[..., None, :]
        direct = sdfe_contains(grid, m.F_zf, m.F_za, m.Tinv, m.ts_max, m.tk_max, m.mu, load_max=L)
        assert np.array_equal(m.counts, direct.sum(axis=-1))
    assert areas[0] == free.envelope_area
    assert all(a > b for a, b in itertools.pairwise(areas))


def test_constraint_rows_with_the_load_row_hold_iff_contains(table):
    h, v, s, L = 0.425, 3.0, 13, 400.0
    pl = Planner(table, max_samples=20, load_limit=L)
    k = (table.x.size - s) // 2
    A, b = pl.constraints(k, s, height=h, velocity=v)
    assert A.shape == (s, 8, 2)
    assert b.shape == (s, 8)
    assert osqp_layout(A, b).names[7] == "load[0]"
    rng = np.random.default_rng(11)
    checked = binds = 0
    for j in range(s):
        env = dataclasses.replace(table.envelope(h, k + j, v), load_max=L)
        F = env.F_zf + rng.uniform([-600.0, -100.0], [600.0, 1500.0], (500, 2))
        rows = np.all(b[j] >= F @ A[j].T, axis=1)
        margin, names = env.margin(F)
        sure = np.abs(margin) > 1e-6
        assert np.array_equal(rows[sure], env.contains(F)[sure])
        checked += int(sure.sum())
        binds += sum(n == "load" for n in names)
    assert checked > 5000
    assert binds > 0
    # Without the limit the same eight rows, the load row's bound +inf.
    A0, b0 = Planner(table, max_samples=20).constraints(k, s, height=h, velocity=v)
    np.testing.assert_array_equal(A0, A)
    assert np.all(b0[:, 7] == np.inf)
