"""SDFE halfspaces ``A F <= b`` (``Envelope.halfspaces``, ``Planner.constraints``,
``Plan.constraints``) and their OSQP layout (``strideplan.constraints.osqp_layout``).

Cross-validated: the rows against the point-in-envelope test they restate (thesis 5.2.2-5.2.3):
``all(A F <= b)`` equals ``Envelope.contains(F)`` on >= 10,000 random forces in random states of
both legs (speeds between table speeds), and equals the planner's own capability matrix entry
``R[k + j, j]`` (``Plan.capability``, full R) for every sample of random strides, heights on and
between rows, with and without a load limit (the load row along the leg ``u . d <= load_max``,
``b = +inf`` without a limit: always eight rows, their names from one list); forces within 1e-9 (relative) of
a boundary are exempt. The scaled slacks
``(b - A F) / |A row|`` against ``Envelope.margin`` and ``Plan.margins``: their minimum is the
margin and its row names the binding constraint. The OSQP layout against the per-sample rows
(closed form of the block structure) and an OSQP solve; every bad argument against its exception.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import osqp
import pytest
import scipy.sparse

import strideplan as sp
from strideplan import _core, errors
from strideplan.constraints import (
    ROW_CONSTRAINT_CODES,
    ROW_CONSTRAINTS,
    ROW_NAMES,
    Halfspaces,
    osqp_layout,
)
from strideplan.envelope import CONSTRAINTS, leg_axis

BOUNDARY = 1e-9
M = 8
LOAD = ROW_NAMES.index("load")


@pytest.fixture(scope="module")
def planner(table):
    return sp.Planner(table, max_samples=50)


def _slack(A, b, F):
    """Scaled slack (b - A F) / |A row| per row (..., m): the signed distance to each line."""
    raw = b - np.einsum("...rc,...c->...r", A, F)
    norm = np.linalg.norm(A, axis=-1)
    return raw / np.where(norm > 0, norm, 1.0), raw  # A = 0: an unreachable state


def _near(raw, F, b):
    """Forces within BOUNDARY (relative) of some row's line (..., ); a row with ``b = +inf``
    (the load row without a limit) is never near."""
    scale = 1 + np.abs(F).sum(-1)[..., None] + np.abs(b)
    return (np.isfinite(b) & (np.abs(raw) <= BOUNDARY * scale)).any(axis=-1)


def _load_only(raw):
    """Forces (..., ) that only the load row refuses: every other row holds."""
    others = np.delete(raw, LOAD, axis=-1)
    return (raw[..., LOAD] < 0) & (others >= 0).all(axis=-1)


def _parabola(s, peak):
    t = (np.arange(s) + 0.5) / s
    return np.column_stack([0.1 * peak * (2 * t - 1), 4 * peak * t * (1 - t)])


# --------------------------------------------------------------------------- names
def test_row_names_are_one_vocabulary():
    assert len(ROW_NAMES) == M == _core.CONSTRAINT_ROWS
    assert ROW_NAMES == (
        "shoulder_torque_max",
        "shoulder_torque_min",
        "knee_torque_max",
        "knee_torque_min",
        "contact",
        "friction_forward",
        "friction_backward",
        "load",
    )
    assert ROW_CONSTRAINTS == (
        "shoulder_torque",
        "shoulder_torque",
        "knee_torque",
        "knee_torque",
        "contact",
        "friction",
        "friction",
        "load",
    )
    # The same codes as the C++ Constraint enum (what Plan.binding names) and Envelope.margin's
    # names.
    for code, name in zip(ROW_CONSTRAINT_CODES, ROW_CONSTRAINTS, strict=True):
        assert CONSTRAINTS[code] == name
        assert _core.Constraint(code).name.lower() == name.replace("_", "")


# --------------------------------------------------------------------------- one envelope
def test_halfspaces_closed_form():
    """A hand-made envelope: Tinv = diag(2, 4), F_za = (1, 2), F_zf = (0, -10), limits 3, 5."""
    env = sp.Envelope(
        F_zf=np.array([0.0, -10.0]),
        F_za=np.array([1.0, 2.0]),
        T=np.diag([0.5, 0.25]),
        Tinv=np.diag([2.0, 4.0]),
        ts_max=3.0,
        tk_max=5.0,
        mu=0.5,
    )
    A, b = env.halfspaces()
    rows = [[2, 0], [-2, 0], [0, 4], [0, -4], [0, -1], [1, -0.5], [-1, -0.5], [0, 1]]
    np.testing.assert_array_equal(A, rows)
    # tau_s = 2 (F_x - 1) <= 3, -2 (F_x - 1) <= 3, tau_k = 4 (F_y - 2) <= 5, ... contact
    # F_y >= -10, friction +-F_x - 0.5 (F_y + 10) <= 0, i.e. +-F_x - 0.5 F_y <= 5; no load
    # limit: F_y <= +inf.
    np.testing.assert_array_equal(b, [5, 1, 13, -3, 10, 5, 5, np.inf])
    h = env.halfspaces()
    assert isinstance(h, Halfspaces)
    assert h.names == ROW_NAMES
    assert len(h.names) == h.A.shape[0] == h.b.shape[0]
    assert h.constraints == ROW_CONSTRAINTS
    # A load limit of 12 N: d_y = F_y + 10 <= 12, the same A.
    loaded = dataclasses.replace(env, load_max=12.0).halfspaces()
    np.testing.assert_array_equal(loaded.A, rows)
    np.testing.assert_array_equal(loaded.b, [5, 1, 13, -3, 10, 5, 5, 2])
    assert loaded.names == ROW_NAMES
    # The force of the load row's example: d_y = 400 N against a 300 N limit.
    env300 = dataclasses.replace(env, load_max=300.0, ts_max=1e6, tk_max=1e6, mu=1.0)
    F = np.array([0.0, -10.0 + 400.0])
    assert not env300.contains(F)
    A3, b3 = env300.halfspaces()
    assert not (b3 >= A3 @ F).all()
    assert (b3 >= A3 @ F).tolist() == [r != LOAD for r in range(M)]
    # Along an inclined leg u = (0.6, 0.8): u . F <= u . F_zf + 12 = -8 + 12 = 4.
    tilted = dataclasses.replace(env, load_max=12.0, axis=np.array([0.6, 0.8])).halfspaces()
    np.testing.assert_array_equal(tilted.A, [*rows[:7], [0.6, 0.8]])
    np.testing.assert_array_equal(tilted.b, [5, 1, 13, -3, 10, 5, 5, 4])


def _random_envelopes(rng, n):
    out = []
    for leg in (sp.Leg.front(), sp.Leg.rear()):
        while len(out) < n * (1 if leg.name == sp.Leg.front().name else 2):
            h = float(rng.uniform(0.35, 0.50))
            try:
                lo, hi = leg.reachable_x(h)
            except errors.UnreachableStateError:
                continue
            x = float(rng.uniform(lo, hi))
            v = float(rng.uniform(0.5, 12.0))  # between any table's speed columns
            try:
                out.append(leg.envelope(x, h, v))
            except errors.UnreachableStateError:
                continue
    return out


@pytest.mark.parametrize("load", [False, True])
def test_halfspaces_agree_with_contains_and_margin(load):
    rng = np.random.default_rng(11)
    envs = _random_envelopes(rng, 10)
    assert len(envs) == 20
    checked = inside = load_only = 0
    for free in envs:
        env = free
        if load:  # a limit inside the reach of u . d, so that it cuts the envelope
            box = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]]) * free.interval[1]
            dy = float(((free.force(box) - free.F_zf) @ free.axis).max())
            env = dataclasses.replace(free, load_max=max(0.4 * dy, 1.0))
        A, b = env.halfspaces()
        # Forces around the torque parallelogram and the cone apex, inside and out.
        tau = rng.uniform(-1.3, 1.3, size=(600, 2)) * [env.ts_max, env.tk_max]
        F = np.vstack(
            [
                env.F_za + tau @ env.T.T,
                env.F_zf + rng.normal(0, 50, size=(400, 2)) + [0, 30],
            ]
        )
        slack, raw = _slack(A, b, F)
        rows_inside = (raw >= 0).all(axis=1)
        contains = env.contains(F)
        near = _near(raw, F, b)
        assert near.mean() < 0.01
        np.testing.assert_array_equal(rows_inside[~near], contains[~near])
        load_only += int(_load_only(raw).sum())
        # Binding: the row of least scaled slack names Envelope.margin's constraint.
        margin, names = env.margin(F)
        r = np.argmin(slack, axis=1)
        np.testing.assert_allclose(slack[np.arange(len(F)), r], margin, rtol=1e-9, atol=1e-9)
        gap = np.sort(slack, axis=1)
        tie = gap[:, 1] - gap[:, 0] <= 1e-9 * (1 + np.abs(gap[:, 0]))
        same = [ROW_CONSTRAINTS[i] == n for i, n in zip(r, names, strict=True)]
        assert all(s for s, t in zip(same, tie, strict=True) if not t)
        checked += len(F)
        inside += int(contains.sum())
    assert checked >= 10_000
    assert 0.05 * checked < inside < 0.9 * checked
    assert (load_only > 500) == load  # forces only the load row refuses, when there is one


def test_halfspaces_bad_limits():
    env = sp.Envelope(
        F_zf=np.zeros(2),
        F_za=np.zeros(2),
        T=np.eye(2),
        Tinv=np.eye(2),
        ts_max=float("nan"),
        tk_max=1.0,
        mu=0.5,
    )
    with pytest.raises(errors.InvalidArgumentError):
        env.halfspaces()
    ok = dataclasses.replace(env, ts_max=1.0)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(errors.InvalidArgumentError, match="load_max"):
            dataclasses.replace(ok, load_max=bad).halfspaces()


# --------------------------------------------------------------------------- a stride
@pytest.mark.parametrize("load_limit", [None, 150.0])
def test_stride_rows_are_the_planners_capability(table, load_limit):
    """Every sample's rows decide exactly what the planner's R entry decides, with and without a
    load limit (a limit inside the pushes below, so the load row decides many entries)."""
    planner = sp.Planner(table, max_samples=50, load_limit=load_limit)
    rng = np.random.default_rng(5)
    checked = feasible = load_only = 0
    for trial in range(120):
        h = float(rng.choice([0.40, 0.45, 0.50, rng.uniform(0.40, 0.50)]))
        v = float(rng.uniform(1.0, 15.0))
        s = int(rng.integers(5, 25))
        k = int(rng.integers(0, table.n_positions - s + 1))
        zf = table.f_zf(h, v)[k : k + s]
        if trial % 2:  # mostly outside: random pushes around F_zf
            F = zf + rng.normal([0, 120], [60, 90], size=(s, 2))
        else:  # mostly feasible: a small parabolic push along F_zf
            t = (np.arange(s) + 0.5) / s
            F = zf + np.column_stack([rng.normal(0, 2, s), 1 + 60 * t * (1 - t)])
        plan = planner.plan(F, height=h, velocity=v, capability=True)
        hs = planner.constraints(k, s, height=h, velocity=v)
        A, b = hs
        assert A.shape == (s, M, 2)
        assert b.shape == (s, M)
        assert len(hs.names) == M
        _, raw = _slack(A, b, F)
        rows_inside = (raw >= 0).all(axis=1)
        R = plan.capability[k + np.arange(s), np.arange(s)]
        near = _near(raw, F, b)
        np.testing.assert_array_equal(rows_inside[~near], R[~near], err_msg=f"trial {trial}")
        checked += int((~near).sum())
        load_only += int(_load_only(raw)[~near].sum())
        if plan.feasible:
            feasible += 1
            A2, b2 = plan.constraints()
            ref = planner.constraints(plan.touchdown, s, height=h, velocity=v)
            np.testing.assert_array_equal(A2, ref.A)
            np.testing.assert_array_equal(b2, ref.b)
            sl, _ = _slack(A2, b2, F)
            r = np.argmin(sl, axis=1)
            np.testing.assert_allclose(sl.min(axis=1), plan.margins, rtol=1e-9, atol=1e-9)
            gap = np.sort(sl, axis=1)
            tie = gap[:, 1] - gap[:, 0] <= 1e-9 * (1 + np.abs(gap[:, 0]))
            got = np.array(ROW_CONSTRAINTS)[r]
            np.testing.assert_array_equal(got[~tie], np.array(plan.binding)[~tie])
    assert checked >= 1000
    assert feasible >= 10
    assert (load_only >= 100) == (load_limit is not None)


def test_the_load_row_without_a_limit_is_inf(planner, table):
    A, b = planner.constraints(10, 20, height=0.437, velocity=3.0)
    # The load row's normal: the unit vector along the leg at each sample's (x_i, h).
    u = leg_axis(table.x[10:30], 0.437)
    np.testing.assert_array_equal(A[:, LOAD], u)
    assert np.all(b[:, LOAD] == np.inf)
    loaded = sp.Planner(table, max_samples=50, load_limit=300.0)
    A2, b2 = loaded.constraints(10, 20, height=0.437, velocity=3.0)
    np.testing.assert_array_equal(A2, A)  # only the load row's bound changes
    np.testing.assert_array_equal(np.delete(b2, LOAD, axis=1), np.delete(b, LOAD, axis=1))
    zf = table.f_zf(0.437, 3.0)[10:30]
    np.testing.assert_allclose(b2[:, LOAD], np.sum(u * zf, axis=1) + 300.0, rtol=1e-12)


def test_unreachable_samples_meet_no_row(planner, table):
    valid = np.asarray(table.valid)
    r, i = (int(a[0]) for a in np.nonzero(~valid))
    h = float(table.heights[r])
    A, b = planner.constraints(i, 1, height=h, velocity=3.0)
    np.testing.assert_array_equal(A[0], 0.0)
    np.testing.assert_array_equal(b[0], -1.0)
    # Between rows the blend of an unreachable cell is unreachable too.
    h2 = h + 0.01 if r + 1 < len(table.heights) else h - 0.01
    A, b = planner.constraints(i, 1, height=h2, velocity=3.0)
    np.testing.assert_array_equal(b[0], -1.0)


def test_infeasible_plan_has_no_constraints(planner):
    plan = planner.plan(_parabola(20, 5000.0), height=0.45, velocity=2.0)
    assert not plan.feasible
    with pytest.raises(errors.InfeasiblePlanError, match="infeasible"):
        plan.constraints()


@pytest.mark.parametrize(
    ("k", "s", "h", "v", "exc"),
    [
        (-1, 5, 0.45, 3.0, errors.TouchdownOutOfRangeError),
        (46, 5, 0.45, 3.0, errors.TouchdownOutOfRangeError),
        (0, 51, 0.45, 3.0, errors.TouchdownOutOfRangeError),
        (0, 0, 0.45, 3.0, errors.EmptyProfileError),
        (0, 5, 0.7, 3.0, errors.HeightOutOfRangeError),
        (0, 5, float("nan"), 3.0, errors.HeightOutOfRangeError),
        (0, 5, 0.45, 20.0, errors.VelocityOutOfRangeError),
        (0, 5, 0.45, float("inf"), errors.VelocityOutOfRangeError),
        (0, 5, 0.45, -1.0, errors.VelocityOutOfRangeError),
        (2**31, 5, 0.45, 3.0, errors.TouchdownOutOfRangeError),  # beyond the core's int
        (-(2**64), 5, 0.45, 3.0, errors.TouchdownOutOfRangeError),
        (0, 2**64, 0.45, 3.0, errors.TouchdownOutOfRangeError),
        (0, -(2**64), 0.45, 3.0, errors.EmptyProfileError),
        (1.5, 5, 0.45, 3.0, TypeError),
        (0, "5", 0.45, 3.0, TypeError),
    ],
)
def test_bad_arguments_raise_their_error(planner, k, s, h, v, exc):
    with pytest.raises(exc):
        planner.constraints(k, s, height=h, velocity=v)


def test_last_touchdown_is_in_range(planner, table):
    A, b = planner.constraints(table.n_positions - 5, 5, height=0.45, velocity=3.0)
    assert A.shape == (5, M, 2)
    assert b.shape == (5, M)


def test_rows_capacity_status_maps_to_its_error(planner):
    small = _core.ConstraintRows(2)
    status = planner._core.constraints(0, 5, 0.45, 3.0, small)
    assert status == _core.Status.ErrorRowsCapacity
    with pytest.raises(errors.RowsCapacityError):
        errors.raise_for_status(status, _core.to_string(status))


# --------------------------------------------------------------------------- OSQP layout
def test_osqp_layout_block_structure(planner, table):
    h, v, s = 0.4321, 4.2, 12
    hs = planner.constraints(20, s, height=h, velocity=v)
    lay = osqp_layout(hs)
    assert isinstance(lay.A, scipy.sparse.csc_matrix)
    assert lay.A.shape == (s * M, 2 * s)
    assert lay.A.nnz == 2 * s * M  # dense blocks, zeros kept: the pattern depends on s only
    dense = lay.A.toarray()
    for j in range(s):
        np.testing.assert_array_equal(dense[M * j : M * j + M, 2 * j : 2 * j + 2], hs.A[j])
        rest = np.delete(dense[M * j : M * j + M], [2 * j, 2 * j + 1], axis=1)
        assert not rest.any()
    np.testing.assert_array_equal(lay.u, hs.b.reshape(-1))
    assert np.all(lay.l == -np.inf)
    assert lay.names[0] == "shoulder_torque_max[0]"
    assert lay.names[M * 3 + 4] == "contact[3]"
    assert lay.names[M * 3 + 7] == "load[3]"
    assert lay.names == tuple(f"{n}[{j}]" for j in range(s) for n in hs.names)
    np.testing.assert_array_equal(lay.sample, np.repeat(np.arange(s), M))
    np.testing.assert_array_equal(lay.row, np.tile(np.arange(M), s))
    # A_qp z <= u is the per-sample test.
    rng = np.random.default_rng(3)
    F = table.f_zf(h, v)[20 : 20 + s] + rng.normal([0, 100], [50, 50], size=(s, 2))
    per_sample = (np.einsum("jrc,jc->jr", hs.A, F) <= hs.b).all(axis=1)
    stacked = (lay.A @ F.reshape(-1) <= lay.u).reshape(s, M).all(axis=1)
    np.testing.assert_array_equal(per_sample, stacked)
    # Same pattern for another stride: values can be swapped into a set-up solver.
    lay2 = osqp_layout(*planner.constraints(3, s, height=0.45, velocity=2.0))
    np.testing.assert_array_equal(lay2.A.indices, lay.A.indices)
    np.testing.assert_array_equal(lay2.A.indptr, lay.A.indptr)


def test_osqp_projects_a_demand_into_the_envelopes(planner, table):
    """The nearest force sequence to an infeasible demand, under the rows, is one plan() takes."""
    h, v, s = 0.45, 2.0, 20
    plan = planner.plan(_parabola(s, 100.0), height=h, velocity=v)
    assert plan.feasible
    demand = _parabola(s, 100.0) * 4.0  # beyond the envelopes
    lay = osqp_layout(plan.constraints())
    P = scipy.sparse.identity(2 * s, format="csc")
    prob = osqp.OSQP()
    prob.setup(
        P,
        -demand.reshape(-1),
        lay.A,
        lay.l,
        lay.u - 1e-3,
        verbose=False,
        eps_abs=1e-9,
        eps_rel=1e-9,
    )
    res = prob.solve(raise_error=True)
    assert res.info.status == "solved"
    F = res.x.reshape(s, 2)
    assert (lay.A @ res.x <= lay.u).all()
    again = planner.plan(F, height=h, velocity=v)
    assert again.feasible
    assert again.capability[plan.touchdown + np.arange(s), np.arange(s)].all()


def test_osqp_layout_names_come_from_the_rows_given(planner):
    hs = planner.constraints(5, 4, height=0.45, velocity=3.0)
    foot = (4, 5, 6)
    lay = osqp_layout(hs.A[:, foot], hs.b[:, foot], rows=foot)
    assert lay.names[:4] == (
        "contact[0]",
        "friction_forward[0]",
        "friction_backward[0]",
        "contact[1]",
    )
    np.testing.assert_array_equal(lay.row, np.tile(foot, 4))
    # Without rows=, only the full set is named: no name is guessed from a count.
    for m in (3, 7, 9):
        with pytest.raises(errors.ShapeError, match="rows"):
            osqp_layout(np.zeros((2, m, 2)), np.zeros((2, m)))
    with pytest.raises(errors.ShapeError, match="rows"):
        osqp_layout(hs.A[:, foot], hs.b[:, foot], rows=(4, 5))
    for bad in ((4, 4, 5), (0, 8, 1), ("a", 1, 2)):
        with pytest.raises(errors.ShapeError, match="rows must be"):
            osqp_layout(hs.A[:, :3], hs.b[:, :3], rows=bad)


def test_osqp_layout_bad_input():
    with pytest.raises(errors.ShapeError):
        osqp_layout(np.zeros((3, M)), np.zeros((3, M)))
    with pytest.raises(errors.ShapeError):
        osqp_layout(np.zeros((3, M, 2)), np.zeros((3, M - 1)))
    with pytest.raises(errors.ShapeError):
        osqp_layout(np.zeros((0, M, 2)), np.zeros((0, M)))
    with pytest.raises(errors.ShapeError):
        osqp_layout(np.zeros((3, M, 2)))
    with pytest.raises(errors.NonFiniteError):
        osqp_layout(np.full((1, M, 2), np.nan), np.zeros((1, M)))
    for bad in (np.nan, -np.inf):
        with pytest.raises(errors.NonFiniteError):
            osqp_layout(np.zeros((1, M, 2)), np.full((1, M), bad))
    assert osqp_layout(np.zeros((1, M, 2)), np.full((1, M), np.inf)).u.tolist() == [np.inf] * M
    with pytest.raises(errors.ShapeError):
        osqp_layout(np.array([["a", "b"]] * M)[None], np.zeros((1, M)))
