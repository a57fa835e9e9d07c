"""Heights between table rows: the blend's measured error (docs/tables.md) and the planner's
``between_rows="exact"`` mode, checked against the direct dynamics at the exact state."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import strideplan as sp
from strideplan import errors
from strideplan.blend import (
    REPORT_POSITIONS,
    REPORT_SPEEDS,
    _admitted_excess,
    blend_error,
    blend_report,
)
from strideplan.envelope import sdfe_contains, sdfe_margins, sdfe_points
from strideplan.supply import Supply
from strideplan.tabulate import SHIPPED_TABLES

ROOT = Path(__file__).resolve().parents[2]
N_POINTS = 10_000


@pytest.fixture(scope="module", params=SHIPPED_TABLES)
def table(request: pytest.FixtureRequest) -> sp.Table:
    return sp.load_table(sp.shipped_table(request.param))


def _random_points(table: sp.Table, n: int, seed: int) -> dict[str, np.ndarray]:
    """``n`` random states strictly between rows (height, grid index, speed) and a force for
    each, a third near the direct envelope's torque box, a third near its friction cone, a third
    near the blended envelope's torque box (where the blend errs), with the direct dynamics'
    envelope of each state."""
    rng = np.random.default_rng(seed)
    hs = table.heights
    gap = rng.integers(0, hs.size - 1, n)
    h = hs[gap] + (hs[gap + 1] - hs[gap]) * rng.uniform(1e-3, 1 - 1e-3, n)
    i = rng.integers(0, table.n_positions, n)
    v = rng.uniform(table.v_min, table.v_max, n)
    d = sdfe_points(table.leg, table.x[i], h, v)
    lim = np.array(table.limits)
    tau = rng.uniform(-1.1, 1.1, (n, 2)) * lim
    near_box = d["F_za"] + np.einsum("nij,nj->ni", d["T"], tau)
    side = rng.choice([-1.0, 1.0], n)
    push = rng.uniform(0.0, 3000.0, n)
    slant = table.mu * (1.0 + rng.normal(0.0, 0.05, n))
    near_cone = d["F_zf"] + push[:, None] * np.column_stack([side * slant, np.ones(n)])
    near_cone[:, 1] += rng.normal(0.0, 5.0, n)
    cells = np.stack([table.cells(float(hj))[0][ij] for hj, ij in zip(h, i, strict=True)])
    v2 = (v * v)[:, None]
    tinv_blend = cells[:, 0:4].reshape(-1, 2, 2)
    valid_blend = np.abs(np.linalg.det(tinv_blend)) > 0
    tinv_blend[~valid_blend] = np.eye(2)
    tau_blend = rng.uniform(-1.1, 1.1, (n, 2)) * lim
    near_blend = (cells[:, 4:6] + v2 * cells[:, 6:8]) + np.linalg.solve(
        tinv_blend, tau_blend[..., None]
    )[..., 0]
    family = np.arange(n) % 3
    force = np.where(
        (family == 0)[:, None], near_box, np.where((family == 1)[:, None], near_cone, near_blend)
    )
    inside = sdfe_contains(force, d["F_zf"], d["F_za"], d["Tinv"], *lim, table.mu)
    return {"h": h, "i": i, "v": v, "F": force, "inside": inside & d["valid"], "direct": d}


def _admitted(planner: sp.Planner, pts: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Per point: inside the planner's constraint rows at its state, and plan() finding the
    one-sample stride at its position feasible (the capability matrix's entry)."""
    n = pts["h"].size
    rows = np.zeros(n, dtype=bool)
    plans = np.zeros(n, dtype=bool)
    for j in range(n):
        h, v, i, f = float(pts["h"][j]), float(pts["v"][j]), int(pts["i"][j]), pts["F"][j]
        A, b = planner.constraints(i, 1, height=h, velocity=v)
        rows[j] = bool(np.all(A[0] @ f <= b[0]))
        cap = planner.plan(f[None], height=h, velocity=v, capability=True).capability
        assert cap is not None
        plans[j] = bool(cap[i, 0])
    return rows, plans


def test_exact_mode_admits_no_force_the_direct_dynamics_refuse(table: sp.Table) -> None:
    """10,000 random (height strictly between rows, speed, position, force) points: the exact
    mode's constraint rows and plans admit none of the forces the direct dynamics refuse at that
    state, and refuse none they admit (up to rounding at a boundary); the default blend admits
    some of them on the same points, so the check can fail."""
    pts = _random_points(table, N_POINTS, seed=26)
    assert 0.1 < pts["inside"].mean() < 0.9
    exact = sp.Planner(table, between_rows="exact")
    rows, plans = _admitted(exact, pts)
    assert np.count_nonzero(rows & ~pts["inside"]) == 0
    assert np.count_nonzero(plans & ~pts["inside"]) == 0
    # Nothing of the envelope given up: the only disagreements lie on a boundary (rounding).
    d = pts["direct"]
    margin, _ = sdfe_margins(pts["F"], d["F_zf"], d["F_za"], d["Tinv"], *table.limits, table.mu)
    differ = (rows != pts["inside"]) | (plans != pts["inside"])
    assert np.all(np.abs(margin[differ]) < 1e-9 * (1.0 + np.abs(pts["F"][differ]).max(axis=1)))
    blend_rows, blend_plans = _admitted(sp.Planner(table), pts)
    assert np.count_nonzero(blend_rows & ~pts["inside"]) > 0
    assert np.array_equal(blend_rows, blend_plans)


def _doc_rows() -> list[list[str]]:
    """The cells of the blend-error table in docs/tables.md (between its markers)."""
    text = (ROOT / "docs" / "tables.md").read_text(encoding="utf-8")
    block = text.split("<!-- blend-error:start -->")[1].split("<!-- blend-error:end -->")[0]
    lines = [ln for ln in block.strip().splitlines()[2:] if ln.startswith("|")]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in lines]


def _numbers(cells: list[str]) -> list[float]:
    return [float(m) for c in cells for m in re.findall(r"-?\d+(?:\.\d+)?(?:e[+-]\d+)?", c)]


def test_docs_quote_the_measured_blend_error() -> None:
    """docs/tables.md's figures of the default mode's error are what blend_error measures now
    (recomputed here; each figure within 1 % or 0.01 of its unit: the page rounds to 3-4
    significant digits)."""
    want = blend_report().splitlines()[2:]
    got = _doc_rows()
    assert len(got) == len(want) == len(SHIPPED_TABLES) * len(REPORT_POSITIONS) * len(REPORT_SPEEDS)
    for doc, line in zip(got, want, strict=True):
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert doc[0] == cells[0]
        a, b = np.array(_numbers(doc[1:])), np.array(_numbers(cells[1:]))
        assert a.shape == b.shape, (doc, cells)
        assert np.allclose(a, b, rtol=0.01, atol=0.01), (doc, cells)


def test_the_excess_is_the_largest_over_the_admitted_forces(table: sp.Table) -> None:
    """_admitted_excess (the vertices of the blended envelope) against brute force: 20,000
    forces sampled inside each blended envelope never exceed it, and their largest comes within
    2 % of the limit of it."""
    rng = np.random.default_rng(4)
    h = float(0.5 * (table.heights[-2] + table.heights[-1]))
    c, ok = table.cells(h)
    idx = np.flatnonzero(ok)[::6]
    lim = np.array(table.limits)
    for v in (table.v_min, 0.5 * (table.v_min + table.v_max)):
        d = sdfe_points(table.leg, table.x[idx], h, v)
        cc = c[idx]
        zf = cc[:, 8:10] + v * v * cc[:, 10:12]
        za = cc[:, 4:6] + v * v * cc[:, 6:8]
        tinv = cc[:, 0:4].reshape(-1, 2, 2)
        vertex = _admitted_excess(zf, za, tinv, d["Tinv"], d["F_za"], lim, table.mu)
        for n in range(idx.size):
            tau = rng.uniform(-1.0, 1.0, (20_000, 2)) * lim
            F = za[n] + tau @ np.linalg.inv(tinv[n]).T
            dd = F - zf[n]
            F = F[np.abs(dd[:, 0]) <= table.mu * dd[:, 1]]
            if len(F) < 100:
                continue
            brute = (np.abs((F - d["F_za"][n]) @ d["Tinv"][n].T) - lim).max(axis=0)
            assert np.all(brute <= vertex[n] + 1e-9 * lim)
            assert np.all(brute >= vertex[n] - 0.02 * lim)


def test_exact_mode_plans_on_the_exact_row(table: sp.Table) -> None:
    """Between rows an exact-mode plan is the plan on Table.exact_row at that height, bit for bit
    (touchdown, torques, capability, constraint rows); on a row both modes plan alike."""
    exact = sp.Planner(table, between_rows="exact")
    blend = sp.Planner(table)
    assert (exact.between_rows, blend.between_rows) == ("exact", "blend")
    s = 12
    t = (np.arange(s) + 0.5) / s
    forces = np.column_stack([30.0 * (2 * t - 1), 1200.0 * t * (1 - t)])  # 300 N peak
    for h in (float(table.heights[2]), float(np.mean(table.heights[2:4])), 0.4567):
        own = sp.Planner(table.exact_row(h)) if h not in table.heights else blend
        a = exact.plan(forces, height=h, velocity=2.0, capability=True)
        b = own.plan(forces, height=h, velocity=2.0, capability=True)
        assert a.feasible
        assert b.feasible
        assert a.touchdown == b.touchdown
        assert a.torques is not None
        assert b.torques is not None
        assert a.torques.tobytes() == b.torques.tobytes()
        assert np.array_equal(a.capability, b.capability)
        assert a.constraints().b.tobytes() == b.constraints().b.tobytes()
        rows = exact.constraints(3, s, height=h, velocity=2.0)
        assert rows.A.tobytes() == own.constraints(3, s, height=h, velocity=2.0).A.tobytes()
    between = 0.4567
    assert (
        exact.plan(forces, height=between, velocity=2.0).effort
        != blend.plan(forces, height=between, velocity=2.0).effort
    )


def test_exact_mode_keeps_the_settings() -> None:
    """The exact rows follow the planner's settings: a load limit set after a plan between rows
    bounds that height's rows from then on, and plans made before keep theirs; limits apply."""
    planner = sp.Planner("front", between_rows="exact", limits=(20.0, 100.0))
    forces = np.array([[0.0, 400.0]] * 4)
    h = 0.4311
    before = planner.plan(forces, height=h, velocity=1.0)
    assert np.all(np.isinf(before.constraints().b[:, 7]))
    planner.set_load_limit(300.0)
    rows = planner.constraints(10, 4, height=h, velocity=1.0)
    assert np.all(np.isfinite(rows.b[:, 7]))
    assert np.all(np.isinf(before.constraints().b[:, 7]))
    assert rows.b[0, 0] + rows.b[0, 1] == pytest.approx(2 * 20.0)


def test_bad_options_raise() -> None:
    with pytest.raises(errors.PlanOptionError, match="between_rows"):
        sp.Planner("front", between_rows="conservative")
    table = sp.load_table(sp.shipped_table("front"))
    with pytest.raises(errors.HeightOutOfRangeError):
        table.exact_row(0.6)
    with pytest.raises(errors.InvalidArgumentError, match="per_gap"):
        blend_error(table, per_gap=1)
    with pytest.raises(errors.VelocityOutOfRangeError):
        blend_error(table, speed_range=(0.0, 20.0))
    exact = sp.Planner(table, between_rows="exact")
    with pytest.raises(errors.HeightOutOfRangeError):
        exact.plan(np.zeros((3, 2)), height=0.6, velocity=1.0)
    with pytest.raises(errors.HeightOutOfRangeError):
        exact.constraints(0, 3, height=float("nan"), velocity=1.0)


def test_exact_mode_with_a_supply_uses_the_exact_rates() -> None:
    """A version-2 table with a supply: between rows the exact mode's joint rates and required
    bus voltage are those of the exact row, not the blend's."""
    leg = sp.Leg.front()
    table = sp.tabulate(
        leg,
        heights=[0.40, 0.45],
        velocities=[0, 6],
        x=np.linspace(-0.25, 0.25, 30),
        format_version=2,
    )
    supply = Supply.thesis(leg, 48.0)
    exact = sp.Planner(table, between_rows="exact", supply=supply)
    own = sp.Planner(table.exact_row(0.4234), supply=supply)
    rates = exact.joint_rates(height=0.4234, velocity=3.0)
    assert rates.tobytes() == own.joint_rates(height=0.4234, velocity=3.0).tobytes()
    blend = sp.Planner(table).joint_rates(height=0.4234, velocity=3.0)
    assert not np.array_equal(rates, blend)
    forces = np.array([[0.0, 300.0]] * 6)
    a = exact.plan(forces, height=0.4234, velocity=3.0)
    b = own.plan(forces, height=0.4234, velocity=3.0)
    assert a.touchdown == b.touchdown
    assert a.required_bus_voltage() == b.required_bus_voltage()
