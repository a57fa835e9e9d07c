"""The C++ planner (``strideplan.Planner``) against a plain numpy reference planner.

Cross-validated: the capability matrix R, the touchdown (largest summed effort, ties to the smallest
k), the torque profile, effort and margins of the C++ core (thesis 5.2.3-5.2.4) against
``reference_plan`` below, written here from the thesis and docs/design.md and tables/README.md only
(it reads the Python ``Table``'s arrays and shares no code with the core). Hypothesis drives >=
10,000 random cases on the real front-leg table: heights on and between rows, speeds in range, force
profiles sized from F_zf along a touchdown (mostly feasible) and free parabolic profiles (mostly
infeasible), under its ``large`` profile (a fresh draw each run); the default profile runs a tenth
of them, the same ones every run (tests/python/conftest.py).
"""

from __future__ import annotations

import copy
import itertools
import pickle
from dataclasses import dataclass

import numpy as np
import pytest
from conftest import examples
from hypothesis import given, settings
from hypothesis import strategies as st

import strideplan as sp
from strideplan import _core
from strideplan.errors import StrideplanError
from strideplan.planner import Plan, Planner
from strideplan.supply import Supply

HEIGHT_TOL = 1e-9
BOUNDARY = 1e-9  # entries this close (relative) to an SDFE boundary may legitimately differ


# --------------------------------------------------------------------------- reference planner
@dataclass
class RefPlan:
    R: np.ndarray  # (P, s) bool
    near: np.ndarray  # (P, s) bool: within BOUNDARY of a constraint
    touchdown: int | None
    efforts: np.ndarray  # (P - s + 1,) summed effort, -inf where infeasible
    torques: np.ndarray | None
    margins: np.ndarray | None


def _cells(table, h):
    """Blended coefficients (P, 32) and validity (P,) at height h (tables/README.md rule)."""
    hs = np.asarray(table.heights)
    on = np.flatnonzero(np.abs(hs - h) <= HEIGHT_TOL)
    if on.size:
        return table.coeffs[on[0]], table.valid[on[0]]
    r = int(np.searchsorted(hs, h)) - 1
    w = (h - hs[r]) / (hs[r + 1] - hs[r])
    return (1 - w) * table.coeffs[r] + w * table.coeffs[r + 1], table.valid[r] & table.valid[r + 1]


def f_zf(table, h, v):
    """F_zf (P, 2) on the stride primitive at height h and speed v."""
    c, _ = _cells(table, h)
    return c[:, 8:10] + v * v * c[:, 10:12]


def reference_plan(table, forces, h, v, limits=None) -> RefPlan:
    """Brute force over every (position, sample): thesis 5.2.3 with the conventions of
    docs/design.md."""
    ts_max, tk_max = limits if limits is not None else (table.ts_max, table.tk_max)
    mu = table.mu
    c, ok = _cells(table, h)
    p, s = c.shape[0], forces.shape[0]
    tinv = c[:, 0:4].reshape(p, 2, 2)
    f_za = c[:, 4:6] + v * v * c[:, 6:8]
    zf = c[:, 8:10] + v * v * c[:, 10:12]
    tau = np.einsum("pab,psb->psa", tinv, forces[None, :, :] - f_za[:, None, :])  # (P, s, 2)
    d = forces[None, :, :] - zf[:, None, :]
    g = np.stack(
        [
            ts_max - np.abs(tau[..., 0]),
            tk_max - np.abs(tau[..., 1]),
            d[..., 1],
            mu * d[..., 1] - np.abs(d[..., 0]),
        ]
    )
    R = (g[0] >= 0) & (g[1] >= 0) & (g[2] > 0) & (g[3] >= 0) & ok[:, None]
    scale = np.stack(
        [
            np.full(R.shape, ts_max),
            np.full(R.shape, tk_max),
            1 + np.abs(forces[None, :, 1]) + np.abs(zf[:, None, 1]),
            1 + np.abs(forces[None, :, :]).sum(-1) + np.abs(zf[:, None, :]).sum(-1),
        ]
    )
    near = (np.abs(g) <= BOUNDARY * scale).any(axis=0) & ok[:, None]
    e = (ts_max**2 - tau[..., 0] ** 2) / (2 * ts_max**2) + (tk_max**2 - tau[..., 1] ** 2) / (
        2 * tk_max**2
    )
    js = np.arange(s)
    efforts = np.full(p - s + 1, -np.inf)
    for k in range(p - s + 1):
        if R[k + js, js].all():
            efforts[k] = e[k + js, js].sum()
    if not np.isfinite(efforts).any():
        return RefPlan(R, near, None, efforts, None, None)
    k = int(np.argmax(efforts))  # first maximum: ties to the smallest k
    i = k + js
    row_norm = np.linalg.norm(tinv[i], axis=2)  # (s, 2): ||Tinv row 0||, ||Tinv row 1||
    m = np.stack(
        [
            g[0][i, js] / row_norm[:, 0],
            g[1][i, js] / row_norm[:, 1],
            g[2][i, js],
            g[3][i, js] / np.sqrt(1 + mu * mu),
        ]
    ).min(axis=0)
    return RefPlan(R, near, k, efforts, tau[i, js].copy(), m)


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def planner(table):
    return Planner(table, max_samples=50)


def heights_strategy():
    return st.one_of(
        st.sampled_from([0.40, 0.45, 0.50]),
        st.floats(0.40, 0.50),
        st.sampled_from([0.45 + 0.5e-9, 0.45 - 0.5e-9, 0.40 + 0.5e-9, 0.50 - 0.5e-9]),
    )


speeds = st.one_of(st.floats(1.0, 15.0), st.sampled_from([1.0, 15.0]))


class Stats:
    """Counts over a hypothesis run, checked after it (so the cases were not all trivial)."""

    def __init__(self) -> None:
        self.n = 0
        self.feasible = 0
        self.compared = 0
        self.distinct: set[bytes] = set()  # the cases as bytes (forces, height, speed)


def _check_against_reference(planner, table, forces, h, v, stats, limits=None) -> None:
    plan = planner.plan(forces, height=h, velocity=v)
    ref = reference_plan(table, forces, h, v, limits)
    stats.n += 1
    stats.distinct.add(np.ascontiguousarray(forces).tobytes() + np.array([h, v]).tobytes())
    assert isinstance(plan, Plan)
    assert plan.capability.shape == ref.R.shape
    assert plan.dt == pytest.approx(table.dx / v, rel=1e-15)
    far = ~ref.near
    np.testing.assert_array_equal(plan.capability[far], ref.R[far])
    # The touchdown is only determined when no entry on a diagonal is at a boundary and the
    # best two efforts are not a numerical tie.
    s = forces.shape[0]
    js = np.arange(s)
    diag_near = np.array([ref.near[k + js, js].any() for k in range(len(ref.efforts))])
    finite = np.sort(ref.efforts[np.isfinite(ref.efforts)])
    tie = finite.size >= 2 and finite[-1] - finite[-2] <= 1e-9 * s
    if diag_near.any() or tie:
        return
    stats.compared += 1
    assert plan.touchdown == ref.touchdown
    assert plan.feasible == (ref.touchdown is not None)
    quick = planner.plan(forces, height=h, velocity=v, capability=False)
    assert quick.capability is None
    assert quick.touchdown == ref.touchdown
    if ref.touchdown is None:
        assert plan.torques is None
        assert plan.effort is None
        assert plan.touchdown_x is None
        return
    stats.feasible += 1
    assert plan.touchdown_x == pytest.approx(table.x[ref.touchdown], abs=1e-12)
    np.testing.assert_allclose(plan.torques, ref.torques, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(quick.torques, plan.torques)
    assert plan.effort == pytest.approx(ref.efforts[ref.touchdown], rel=1e-12)
    np.testing.assert_allclose(plan.margins, ref.margins, rtol=1e-9, atol=1e-9)
    assert np.all(plan.margins >= 0)
    assert len(plan.binding) == s
    assert set(plan.binding) <= {"shoulder_torque", "knee_torque", "contact", "friction"}
    # one vocabulary: the C++ enumerator of each code, in snake_case, is the Python name
    # (plan._codes: the codes the binding returned, private; read here to check their names)
    for code, name in zip(plan._codes, plan.binding, strict=True):
        camel = "".join(w.capitalize() for w in name.split("_"))
        assert _core.Constraint(code).name == camel


# --------------------------------------------------------------------------- hypothesis
# Cases of each property under the large profile (together >= 10,000, each test checks it ran
# them and that few repeat); the loaded profile runs examples(N) of them.
N_SIZED = 6000
N_FREE = 4500


def test_profiles_sized_from_F_zf_agree(planner, table):
    """Profiles F_zf(x_{k0+j}) + a parabolic push inside the cone: many are feasible."""
    stats = Stats()
    n = examples(N_SIZED)

    @settings(max_examples=n)
    @given(
        h=heights_strategy(),
        v=speeds,
        s=st.integers(1, 50),
        k0=st.floats(0.0, 1.0),
        peak=st.floats(0.5, 400.0),
        lean=st.floats(-1.0, 1.0),
        noise=st.floats(0.0, 5.0),
        seed=st.integers(0, 2**32 - 1),
    )
    def case(h, v, s, k0, peak, lean, noise, seed):
        rng = np.random.default_rng(seed)
        k = round(k0 * (table.n_positions - s))
        t = (np.arange(s) + 0.5) / s
        fy = peak * 4 * t * (1 - t) + 0.5
        push = np.c_[lean * table.mu * fy * (1 - t), fy] + noise * rng.standard_normal((s, 2))
        forces = f_zf(table, h, v)[k : k + s] + push
        _check_against_reference(planner, table, forces, h, v, stats)

    case()
    assert stats.n >= n * 0.99
    assert len(stats.distinct) >= 0.85 * n  # few repeats (large profile: 92 % distinct)
    assert stats.compared >= 0.95 * stats.n
    assert stats.feasible >= 0.3 * stats.n


def test_free_parabolic_profiles_agree(planner, table):
    """Free parabolic vertical and quadratic fore-aft profiles: mostly infeasible."""
    stats = Stats()
    n = examples(N_FREE)

    @settings(max_examples=n)
    @given(
        h=heights_strategy(),
        v=speeds,
        s=st.integers(1, 40),
        fy_peak=st.floats(-50.0, 800.0),
        fy0=st.floats(-30.0, 60.0),
        fx=st.tuples(st.floats(-200, 200), st.floats(-300, 300), st.floats(-300, 300)),
    )
    def case(h, v, s, fy_peak, fy0, fx):
        t = (np.arange(s) + 0.5) / s
        forces = np.c_[fx[0] + fx[1] * t + fx[2] * t * t, fy0 + fy_peak * 4 * t * (1 - t)]
        _check_against_reference(planner, table, forces, h, v, stats)

    case()
    assert stats.n >= n * 0.99
    assert len(stats.distinct) >= 0.85 * n  # few repeats (large profile: 95 % distinct)
    assert stats.compared >= 0.95 * stats.n
    assert stats.feasible >= 10
    assert stats.compared - stats.feasible >= 0.3 * stats.n


# --------------------------------------------------------------------------- plain tests
def _parabola(s, peak, fx=0.0):
    t = (np.arange(s) + 0.5) / s
    return np.c_[np.full(s, fx), peak * 4 * t * (1 - t) + 1.0]


def test_torque_limit_override_matches_reference(table):
    weak = Planner(table, max_samples=40, limits=(8.0, 40.0))
    assert weak.limits == (8.0, 40.0)
    stats = Stats()
    rng = np.random.default_rng(1)
    for _ in range(200):
        s = int(rng.integers(5, 30))
        k = int(rng.integers(0, 50 - s + 1))
        h = float(rng.uniform(0.40, 0.50))
        v = float(rng.uniform(1, 6))
        t = (np.arange(s) + 0.5) / s
        forces = (
            f_zf(table, h, v)[k : k + s] + np.c_[np.zeros(s), rng.uniform(5, 200) * t * (1 - t)]
        )
        _check_against_reference(weak, table, forces, h, v, stats, limits=(8.0, 40.0))
    assert stats.compared >= 190
    assert 0 < stats.feasible < stats.compared


def test_plan_fields(planner, table):
    plan = planner.plan(_parabola(20, 100.0), height=0.45, velocity=2.0)
    assert plan.feasible
    assert isinstance(plan.touchdown, int)
    assert plan.touchdown_x == pytest.approx(table.x[plan.touchdown])
    assert plan.torques.shape == (20, 2)
    assert plan.torques.dtype == np.float64
    assert plan.margins.shape == (20,)
    assert plan.capability.shape == (50, 20)
    assert plan.capability.dtype == np.bool_
    assert plan.capability[plan.touchdown + np.arange(20), np.arange(20)].all()
    assert 0 < plan.effort <= 20
    assert plan.velocity == 2.0
    assert plan.height == 0.45
    assert plan.dt == pytest.approx(table.dx / 2.0)
    with pytest.raises(AttributeError):
        plan.touchdown = 3  # frozen


PUBLIC = {
    "feasible",
    "touchdown",
    "touchdown_x",
    "torques",
    "effort",
    "capability",
    "margins",
    "binding",
    "velocity",
    "height",
    "dt",
    "constraints",
    "joint_rates",
    "required_bus_voltage",
}


def test_plan_exposes_only_its_documented_attributes(planner):
    plan = planner.plan(_parabola(20, 100.0), height=0.45, velocity=2.0)
    assert {n for n in dir(plan) if not n.startswith("_")} == PUBLIC
    assert not hasattr(plan, "__dict__")  # no attributes beyond the slots
    with pytest.raises(TypeError):
        iter(plan)  # not a tuple: no internals through indexing or unpacking
    with pytest.raises(TypeError, match=r"Planner\.plan"):
        Plan()


def test_plan_is_immutable(planner):
    plan = planner.plan(_parabola(20, 100.0), height=0.45, velocity=2.0)
    names = (*sorted(PUBLIC), "_capability", "_codes", "_planner", "_settings", "__class__")
    for name in (*names, "extra"):
        with pytest.raises(AttributeError, match="immutable"):
            setattr(plan, name, None)
        with pytest.raises(AttributeError, match="immutable"):
            delattr(plan, name)
    assert plan.touchdown is not None
    assert plan.capability is not None  # the lazy matrix still evaluates


def test_plan_copies_compare_and_pickle(planner):
    plan = planner.plan(_parabola(20, 100.0), height=0.45, velocity=2.0)
    again = planner.plan(_parabola(20, 100.0), height=0.45, velocity=2.0)
    assert copy.copy(plan) is plan  # immutable: a copy is the plan itself
    assert plan == copy.copy(plan)
    assert plan != again  # equal only to itself: arrays have no single truth value
    assert len({plan, again, copy.copy(plan)}) == 2  # hashable
    deep = copy.deepcopy(plan)
    assert type(deep) is Plan
    assert deep is not plan
    assert deep.torques is not plan.torques
    np.testing.assert_array_equal(deep.torques, plan.torques)
    np.testing.assert_array_equal(deep.margins, plan.margins)
    assert (deep.touchdown, deep.effort, deep.binding) == (
        plan.touchdown,
        plan.effort,
        plan.binding,
    )
    np.testing.assert_array_equal(deep.capability, plan.capability)  # evaluated in the copy
    np.testing.assert_array_equal(deep.constraints().b, plan.constraints().b)  # same planner
    with pytest.raises(AttributeError, match="immutable"):
        deep.touchdown = 0
    with pytest.raises(TypeError, match="pickle the attributes"):
        pickle.dumps(plan)


def test_capability_is_evaluated_on_first_access(planner):
    """The default plan takes the early-exit search; R comes on first access, once, from the
    forces as they were planned (the caller may reuse the array), equal to the eager one."""
    forces = _parabola(20, 100.0)
    lazy = planner.plan(forces, height=0.45, velocity=2.0)
    eager = planner.plan(forces, height=0.45, velocity=2.0, capability=True)
    assert type(lazy._capability) is bytes  # not evaluated yet: the forces R comes from
    kept = forces.copy()
    forces[:] = 1e6  # the caller reuses its buffer
    planner.plan(forces, height=0.45, velocity=2.0)  # and the planner plans something else
    np.testing.assert_array_equal(lazy.capability, eager.capability)
    assert lazy.capability is lazy.capability  # evaluated once
    assert lazy.touchdown == eager.touchdown
    np.testing.assert_array_equal(lazy.torques, eager.torques)
    listed = planner.plan(kept.tolist(), height=0.45, velocity=2.0)  # converted inputs too
    np.testing.assert_array_equal(listed.capability, eager.capability)
    assert planner.plan(kept, height=0.45, velocity=2.0, capability=False).capability is None


@pytest.fixture(scope="module")
def table_v2():
    """The planner tests' table in format version 2 (joint rates: a supply limit applies)."""
    return sp.tabulate(
        sp.Leg.front(),
        heights=[0.40, 0.45, 0.50],
        velocities=[1, 15],
        x=np.linspace(-0.25, 0.25, 50),
        format_version=2,
    )


def test_lazy_results_use_the_settings_of_their_own_call(table_v2):
    """A plan is a value: its lazy capability matrix, constraints and default supply are those of
    the planner's limits, load limit and supply when it was planned, whatever is set since."""
    table = table_v2
    forces = _parabola(20, 100.0)
    free = Planner(table, max_samples=50)
    pl = Planner(table, max_samples=50)
    eager = free.plan(forces, height=0.45, velocity=2.0, capability=True)
    assert eager.feasible
    rows = free.constraints(eager.touchdown, 20, height=0.45, velocity=2.0)
    diag = eager.touchdown + np.arange(20), np.arange(20)
    for change in ("load", "supply", "both"):
        pl.set_load_limit(None)
        pl.set_supply(None)
        lazy = pl.plan(forces, height=0.45, velocity=2.0)
        later = pl.plan(forces, height=0.45, velocity=2.0)
        assert lazy.touchdown == eager.touchdown
        if change != "supply":
            pl.set_load_limit(30.0)  # far below the stride's foot force
        if change != "load":
            pl.set_supply(Supply.thesis("front", 3.0))  # too few volts for this stride
        # The settings since do change the plans made from now on ...
        now = pl.plan(forces, height=0.45, velocity=2.0, capability=True)
        assert not now.capability[diag].all()
        # ... not the lazy results of the plans made before.
        np.testing.assert_array_equal(lazy.capability, eager.capability)
        assert lazy.capability[diag].all()
        got = later.constraints()
        np.testing.assert_array_equal(got.A, rows.A)
        np.testing.assert_array_equal(got.b, rows.b)
        assert got.names == rows.names
        with pytest.raises(StrideplanError, match="had none"):
            later.required_bus_voltage()
    # The reverse: a plan under a load limit and a supply keeps them after they are removed.
    limited = pl.plan(forces, height=0.45, velocity=2.0)
    pl.set_load_limit(None)
    pl.set_supply(None)
    assert not limited.capability[diag].all()
    sup = Supply.thesis("front", 48.0)
    pl.set_supply(sup)
    pl.set_load_limit(150.0)
    with_supply = pl.plan(forces, height=0.45, velocity=2.0)
    pl.set_supply(None)
    pl.set_load_limit(None)
    assert with_supply.feasible
    assert with_supply.required_bus_voltage() == with_supply.required_bus_voltage(sup)
    assert np.all(with_supply.constraints().b[:, -1] < np.inf)  # its 150 N load row
    np.testing.assert_array_equal(
        pl.plan(forces, height=0.45, velocity=2.0).capability, eager.capability
    )


def test_plan_repr_is_short(planner):
    plan = planner.plan(_parabola(60, 100.0)[:40], height=0.45, velocity=2.0)
    text = repr(plan)
    assert len(text) < 200
    assert text.startswith("Plan(feasible=")
    assert "samples=40" in text


def test_infeasible_plan_has_no_stride(planner):
    plan = planner.plan(_parabola(20, 5000.0), height=0.45, velocity=2.0)
    assert not plan.feasible
    assert plan.touchdown is None
    assert plan.torques is None
    assert plan.margins is None
    assert plan.binding is None
    assert plan.capability.shape == (50, 20)


def test_window_closes_with_speed(planner):
    """Thesis fig. 5-6: the range of feasible touchdowns shrinks as the speed rises."""
    f = _parabola(20, 150.0)
    js = np.arange(20)
    counts = []
    for v in (1.0, 3.0, 4.0, 5.0, 6.0, 8.0):
        plan = planner.plan(f, height=0.45, velocity=v)
        counts.append(int(sum(plan.capability[k + js, js].all() for k in range(31))))
        assert plan.feasible == (counts[-1] > 0)
    assert all(a >= b for a, b in itertools.pairwise(counts))
    assert counts[0] > counts[3] > counts[4] == 0


def test_path_and_table_give_the_same_plan(table, tmp_path):
    path = table.save(tmp_path / "front.sptable")
    a = Planner(table).plan(_parabola(15, 80.0), height=0.43, velocity=3.0)
    b = Planner(path).plan(_parabola(15, 80.0), height=0.43, velocity=3.0)
    c = Planner(str(path)).plan(_parabola(15, 80.0), height=0.43, velocity=3.0)
    assert a.touchdown == b.touchdown == c.touchdown
    np.testing.assert_array_equal(a.torques, b.torques)
    np.testing.assert_array_equal(a.capability, c.capability)


def test_inputs_that_need_a_copy_give_the_same_plan(planner):
    f = _parabola(12, 120.0, fx=3.0)
    base = planner.plan(f, height=0.46, velocity=2.5)
    fortran = np.asfortranarray(f)
    strided = np.c_[f, np.zeros(12)][:, :2]
    as_list = f.tolist()
    as_int = np.round(f).astype(np.int64)
    for g in (fortran, strided, as_list, f.astype(np.float32)):
        plan = planner.plan(g, height=0.46, velocity=2.5)
        assert plan.touchdown == base.touchdown
    assert planner.plan(as_int, height=0.46, velocity=2.5).capability.shape == (50, 12)


def test_c_contiguous_float64_is_passed_without_copy():
    from strideplan.planner import _as_forces

    f = np.zeros((7, 2))
    assert _as_forces(f) is f
    assert _as_forces(np.asfortranarray(np.zeros((7, 2)))).flags.c_contiguous


def test_planners_share_one_table_across_threads(table):
    from concurrent.futures import ThreadPoolExecutor

    f = _parabola(18, 90.0)
    want = Planner(table).plan(f, height=0.44, velocity=2.0)

    def run(_):
        p = Planner(table)
        return [p.plan(f, height=0.44, velocity=2.0).touchdown for _ in range(200)]

    with ThreadPoolExecutor(4) as ex:
        results = list(ex.map(run, range(4)))
    assert all(r == [want.touchdown] * 200 for r in results)


def test_core_envelope_matches_python_table_envelope(table):
    core = Planner(table).table
    for h, i, v in [(0.45, 10, 2.0), (0.43, 25, 7.5), (0.50, 40, 15.0)]:
        status, env = core.envelope(h, i, v)
        assert status.name == "Ok"
        ref = table.envelope(h, i, v)
        np.testing.assert_allclose(env.F_zf, ref.F_zf, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(env.F_za, ref.F_za, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(env.Tinv, ref.Tinv, rtol=1e-12, atol=1e-12)
        F = env.F_zf + np.array([0.0, 30.0])
        assert env.contains(F) == bool(ref.contains(F))
        np.testing.assert_allclose(env.torques(F), ref.torques(F), rtol=1e-10, atol=1e-10)


def test_required_bus_voltage_is_the_supply_formula_at_the_stride(table_v2):
    """Plan.required_bus_voltage reads the rates at the stride's positions only; it is
    strideplan.supply.required_bus_voltage of the plan's torques and the table's rates at
    x[k..k+s-1] bit for bit: on and between height rows, at several speeds, with and without
    drive friction, and inf where a current exceeds its drive's limit."""
    from strideplan.supply import Drive, required_bus_voltage

    thesis = Supply.thesis("front", 48.0)
    rubbing = Supply(
        48.0,
        Drive(0.334, 0.791, 1.0, 69.5, friction=0.02),
        Drive(0.3, 0.9, 5.8, 60.0, ke=0.31, friction=0.05),
    )
    starved = Supply(48.0, Drive(0.334, 0.791, 1.0, 2.0), Drive(0.334, 0.791, 5.8, 2.0))
    planner = Planner(table_v2, max_samples=50)
    seen = {"finite": 0, "inf": 0}
    for h, v, s, peak in itertools.product(
        (0.40, 0.425, 0.45, 0.4731, 0.50), (1.0, 2.0, 4.5, 9.0), (1, 7, 20, 35), (60.0, 180.0)
    ):
        plan = planner.plan(_parabola(s, peak, fx=5.0), height=h, velocity=v)
        if not plan.feasible:
            continue
        k = plan.touchdown
        rates = table_v2.joint_rates(h, v)[k : k + s]
        for sup in (thesis, rubbing, starved):
            got = plan.required_bus_voltage(sup)
            want = required_bus_voltage(sup, plan.torques, rates)
            assert np.float64(got).tobytes() == np.float64(want).tobytes(), (h, v, s, peak)
            seen["inf" if want == float("inf") else "finite"] += 1
    assert seen["finite"] > 50
    assert seen["inf"] > 10


def test_lazy_capability_is_its_own_matrix_through_the_reused_result(planner):
    """The lazy matrices are evaluated through the result the planner reuses: each equals the
    eager matrix of its own plan, whatever was planned or read in between, and stays so."""
    cases = [
        (_parabola(s, peak), h, v)
        for s, peak, h, v in itertools.product((5, 20, 33), (40.0, 160.0), (0.42, 0.45), (1.5, 4.0))
    ]
    lazy = [planner.plan(f, height=h, velocity=v) for f, h, v in cases]
    eager = [planner.plan(f, height=h, velocity=v, capability=True).capability for f, h, v in cases]
    read = []
    for plan, want in zip(reversed(lazy), reversed(eager), strict=True):
        got = plan.capability
        np.testing.assert_array_equal(got, want)
        read.append(got)
    assert len({id(r) for r in read}) == len(read)  # no matrix shared between plans
    for got, want in zip(reversed(read), eager, strict=True):
        np.testing.assert_array_equal(got, want)  # unchanged by the reads after it
    assert sum(bool(m.any()) for m in eager) > len(eager) // 2


def test_inputs_the_binding_refuses_plan_alike_after_conversion(planner):
    """The binding makes the Plan from float64 C-contiguous forces and float height and speed
    only; anything else goes through the checked path: the same plan, bit for bit, its height
    and speed Python floats; the errors raised there carry nothing of the binding's refusal."""
    f = _parabola(20, 100.0)
    want = planner.plan(f, height=0.45, velocity=2.0)
    assert want.feasible
    assert want.dt == planner.table.dx / 2.0  # dx / v, as Python divides
    for forces, h, v in [
        (f.tolist(), 0.45, 2.0),
        (f.astype(f.dtype.newbyteorder()), np.float64(0.45), 2),  # the other byte order
        (np.asfortranarray(f), 0.45, np.float64(2.0)),
        (f, np.int64(0) + 0.45, 2.0),
    ]:
        got = planner.plan(forces, height=h, velocity=v)
        assert type(got.height) is float
        assert type(got.velocity) is float
        assert (got.height, got.velocity, got.dt) == (want.height, want.velocity, want.dt)
        assert (got.touchdown, got.touchdown_x, got.effort) == (
            want.touchdown,
            want.touchdown_x,
            want.effort,
        )
        assert got.torques.tobytes() == want.torques.tobytes()
        assert got.margins.tobytes() == want.margins.tobytes()
        assert got.binding == want.binding
    bad = [
        ({"forces": np.zeros((3, 3))}, sp.errors.ShapeError),
        ({"height": 9.0}, sp.errors.HeightOutOfRangeError),
        ({"forces": np.zeros((60, 2))}, sp.errors.CapacityError),
        ({"capability": 1}, sp.errors.PlanOptionError),
        ({"forces": np.full((5, 2), np.nan)}, sp.errors.NonFiniteForceError),
    ]
    for change, error in bad:
        kwargs = {"forces": f, "height": 0.45, "velocity": 2.0} | change
        with pytest.raises(error) as info:
            planner.plan(kwargs.pop("forces"), **kwargs)
        assert info.value.__context__ is None  # no "during handling of" TypeError/PlanError


def test_plan_maker_takes_only_the_plans_own_slots(planner):
    """The binding stores into the Plan's slots by their descriptors' offsets: it refuses a class
    whose slots are not exactly the Plan's, so no slot is left unset or written wrongly."""
    names = list(Plan.__slots__)

    class Fewer:
        __slots__ = tuple(names[:-1])

    class Renamed:
        __slots__ = (*names[:-1], "_other")

    class Inherited(Plan):
        __slots__ = ()

    for cls in (Fewer, Renamed, Inherited, int):
        with pytest.raises(TypeError, match="slots"):
            _core.PlanMaker(planner._core, cls)
    maker = _core.PlanMaker(planner._core, Plan)
    f = _parabola(20, 100.0)
    plan = maker.plan(f, 0.45, 2.0, None, planner, planner._settings)
    assert type(plan) is Plan
    assert plan.touchdown == planner.plan(f, height=0.45, velocity=2.0).touchdown
    # Its contract: anything but float64 C-contiguous forces, floats and True/False/None is a
    # TypeError; a failed plan is a PlanError holding the Status.
    for args in [
        (f.tolist(), 0.45, 2.0, None),
        (f, np.float64(0.45), 2.0, None),
        (f, 0.45, 2, None),
        (f, 0.45, 2.0, 1),
    ]:
        with pytest.raises(TypeError):
            maker.plan(*args, planner, planner._settings)
    with pytest.raises(_core.PlanError) as info:
        maker.plan(f, 0.45, 99.0, None, planner, planner._settings)
    assert info.value.args == (int(_core.Status.ErrorVelocityOutOfRange),)


def test_required_bus_voltage_needs_the_tables_rates(planner):
    """A version-1 table has no joint rates: Plan.required_bus_voltage with a given supply raises
    the error naming the fix, as Planner.joint_rates does."""
    plan = planner.plan(_parabola(20, 100.0), height=0.45, velocity=2.0)
    assert plan.feasible
    with pytest.raises(sp.errors.TableNoJointRatesError, match="format_version"):
        plan.required_bus_voltage(Supply.thesis("front", 48.0))
