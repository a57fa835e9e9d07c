"""Structural load limit along the leg ``u . d <= F_max`` (docs/structural-load.md; ``u`` the unit
vector from the foot to the shoulder, ``d = F - F_zf`` the foot force): off it changes nothing,
bit for bit; a force whose axial component is just above the limit is outside and just below
inside, by the direct dynamics and by the C++ planner alike, at a leg 30 deg from vertical with
the rated load; ``"load"`` binds where it is the nearest constraint; the force map's counted area
shrinks as the limit drops and equals the unlimited one above the envelopes' largest axial
force; bad limits raise :class:`LoadLimitError`."""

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
from strideplan.envelope import (
    RATED_LOAD_FRONT,
    RATED_LOAD_REAR,
    leg_axis,
    sdfe_contains,
    sdfe_margins,
)
from strideplan.errors import LoadLimitError, UnreachableStateError
from strideplan.planner import Planner
from strideplan.tabulate import Table, shipped_table, tabulate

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


def _axial(env: sp.Envelope, F: np.ndarray) -> np.ndarray:
    """The foot force along the leg, ``u . (F - F_zf)`` [N], written out."""
    d = np.asarray(F) - env.F_zf
    return np.asarray(env.axis[0] * d[..., 0] + env.axis[1] * d[..., 1])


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
        np.testing.assert_array_equal(env.axis, leg_axis(float(x), 0.42))
        for f in F[inside][:5]:
            a = float(_axial(env, f))
            above = dataclasses.replace(env, load_max=a * (1 - 1e-9))
            below = dataclasses.replace(env, load_max=a * (1 + 1e-9))
            assert below.contains(f)
            assert not above.contains(f)
            margin, name = above.margin(f)
            assert name == "load"
            assert margin == pytest.approx(-1e-9 * a, rel=1e-4)
            checked += 1
    assert checked >= 20


def test_rated_load_along_a_leg_30_deg_from_vertical():
    # The shipped front leg at the heights where a table position's stored state (x_i, h) puts
    # the leg 30 deg from vertical (between height rows: the blended envelope, the exact axis).
    front = sp.load_table(shipped_table("front"))
    L, v = RATED_LOAD_FRONT, 2.0
    planner = Planner(front, max_samples=1, load_limit=L)
    states = pairs = binds = vertical_admits = 0
    dx, dy = (
        g.ravel()
        for g in np.meshgrid(np.arange(-900.0, 901.0, 20.0), np.arange(500.0, 2001.0, 20.0))
    )
    for i, x in enumerate(front.x):
        h = abs(float(x)) / math.tan(math.radians(30.0))
        if not front.heights[0] <= h <= front.heights[-1]:
            continue
        try:
            env = front.envelope(h, i, v, load_limit=L)
        except UnreachableStateError:
            continue
        np.testing.assert_array_equal(env.axis, leg_axis(float(x), h))
        assert math.degrees(math.atan2(abs(env.axis[0]), env.axis[1])) == pytest.approx(30.0)
        states += 1
        plain = dataclasses.replace(env, load_max=math.inf)
        A, b = env.halfspaces()
        u = env.axis
        across = np.array([u[1], -u[0]])
        for off in np.arange(-600.0, 601.0, 25.0):
            # On the line u . d = L, > 1 N inside the envelope without a limit: only the load
            # decides between a force just over the rating along the leg and one just under.
            F = env.F_zf + L * u + off * across
            if not plain.margin(F)[0] > 1.0:
                continue
            over, under = F + 1e-6 * L * u, F - 1e-6 * L * u
            assert _axial(env, over) > L > _axial(env, under)
            assert not env.contains(over)
            assert env.contains(under)
            assert env.margin(over)[1] == "load"
            assert A[7] @ over > b[7]
            assert np.all(A @ under <= b)
            for f, admitted in ((over, False), (under, True)):
                plan = planner.plan(f[None], height=h, velocity=v, capability=True)
                assert plan.capability is not None
                assert bool(plan.capability[i, 0]) is admitted
                if admitted and plan.touchdown == i:
                    assert plan.binding == ["load"]  # 1 mN from the load row, > 1 N from others
                    binds += 1
            pairs += 1
        # What the vertical row got wrong here, over a grid of foot forces > 1 N inside the
        # envelope without a limit: d_y <= L admitted some over the rating along the leg (none
        # here has d_y > L under it); the row along the leg decides them by u . d.
        F = env.F_zf + np.column_stack([dx, dy])
        a = _axial(env, F)
        sure = (plain.margin(F)[0] > 1.0) & (np.abs(a - L) >= 1e-6 * L)
        np.testing.assert_array_equal(env.contains(F[sure]), a[sure] < L)
        vertical_admits += int(np.sum(sure & (dy <= L) & (a > L)))
    assert states >= 4
    assert pairs >= 10
    assert binds > 0
    assert vertical_admits > 0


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
    # The chosen stride's axial foot forces, from the direct dynamics at its positions.
    dy = np.array([_axial(LEG.envelope(float(table.x[k + j]), h, v), f[j]) for j in range(s)])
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
    for field in ("F_zf", "F_za", "T", "Tinv", "axis"):
        assert np.array_equal(getattr(limited, field), getattr(plain, field))
    F = plain.F_zf + (1 - 1e-9) * L * plain.axis  # along the leg, just under L: admitted
    above = plain.F_zf + (1 + 1e-9) * L * plain.axis
    assert float(_axial(plain, F)) < L < float(_axial(plain, above))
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
    u = leg_axis(free.shoulder[:, 0], free.shoulder[:, 1])
    d = pts - free.F_zf[:, None, :]
    axial = u[:, None, 0] * d[..., 0] + u[:, None, 1] * d[..., 1]
    dy_max = float(np.max(np.where(feas, axial, -np.inf)))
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
        direct = sdfe_contains(
            grid, m.F_zf, m.F_za, m.Tinv, m.ts_max, m.tk_max, m.mu, load_max=L, axis=u
        )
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
    # The load row's normal is the leg's axis at each sample's stored state (x_{k+j}, h).
    np.testing.assert_array_equal(A[:, 7], leg_axis(table.x[k : k + s], h))
    # Without the limit the same eight rows, the load row's bound +inf.
    A0, b0 = Planner(table, max_samples=20).constraints(k, s, height=h, velocity=v)
    np.testing.assert_array_equal(A0, A)
    assert np.all(b0[:, 7] == np.inf)


def test_leg_axis_is_the_cores_bit_for_bit() -> None:
    # numpy's leg_axis over arrays (force maps, reference planner) and the C++ leg_axis the
    # planner and TableView use: the same correctly rounded operations, the same bits.
    from strideplan import _core
    from strideplan.envelope import leg_axis as np_leg_axis

    rng = np.random.default_rng(3)
    xs = rng.uniform(-0.5, 0.5, 2000)
    hs = rng.uniform(0.05, 0.7, 2000)
    u = np_leg_axis(xs, hs)
    core = np.array([_core.leg_axis(float(x), float(h)) for x, h in zip(xs, hs, strict=True)])
    assert u.shape == (2000, 2)
    np.testing.assert_array_equal(u.view(np.uint64), core.view(np.uint64))
    np.testing.assert_allclose(np.hypot(u[:, 0], u[:, 1]), 1.0, rtol=0, atol=4.5e-16)  # 2 ulp
