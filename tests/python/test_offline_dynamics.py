"""The compiled offline dynamics (``_core.chain_dynamics``/``chain_point``) against the numpy
reference of :mod:`strideplan.dynamics` (itself validated against Pinocchio in test_dynamics.py)."""

from __future__ import annotations

import numpy as np
import pytest

import strideplan as sp
import strideplan.kinematics as kin
from strideplan import _core
from strideplan.dynamics import Chain
from strideplan.envelope import sdfe_points
from strideplan.kinematics import chain_dynamics_terms, chain_point_terms, stance_chain

TOL = 1e-12


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b), initial=0.0) / max(1.0, float(np.max(np.abs(b)))))


def prismatic_chain() -> Chain:
    return Chain.make(
        ["revolute", "prismatic", "revolute", "revolute"],
        [0.3, 0.25, 0.2, 0.15],
        [0.12, 0.1, 0.09, 0.05],
        [1.1, 0.6, 0.4, 0.2],
        [0.011, 0.004, 0.002, 0.001],
        axis_angle=[0.0, 0.35, 0.0, 0.0],
        armature=[3e-3, 1e-3, 5e-4, 2e-4],
        gravity=9.7,
    )


CHAINS = {
    "front": lambda: stance_chain(sp.Leg.front())[0],
    "rear": lambda: stance_chain(sp.Leg.rear())[0],
    "prismatic": prismatic_chain,
}


def _both(monkeypatch: pytest.MonkeyPatch, fn, *args):  # type: ignore[no-untyped-def]
    monkeypatch.setattr(kin, "USE_COMPILED", True)
    fast = fn(*args)
    monkeypatch.setattr(kin, "USE_COMPILED", False)
    ref = fn(*args)
    monkeypatch.setattr(kin, "USE_COMPILED", True)
    return fast, ref


@pytest.mark.parametrize("name", sorted(CHAINS))
def test_compiled_chain_terms_match_numpy(name, monkeypatch):
    chain = CHAINS[name]()
    rng = np.random.default_rng(7)
    q = rng.uniform(-1.5, 1.5, (300, chain.n))
    qd = rng.uniform(-3.0, 3.0, (4, 300, chain.n))
    fast, ref = _both(monkeypatch, chain_dynamics_terms, chain, q, qd)
    for a, b in zip(fast, ref):
        assert a.shape == b.shape
        assert _rel(a, b) < TOL
    for link in range(chain.n):
        offset = 0.7 * chain.length[link] + 0.01
        fast, ref = _both(monkeypatch, chain_point_terms, chain, q, qd, link, offset)
        for a, b in zip(fast, ref):
            assert a.shape == b.shape
            assert _rel(a, b) < TOL


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_compiled_sdfe_points_match_numpy(leg, monkeypatch):
    rng = np.random.default_rng(3)
    n = 400
    x = rng.uniform(-0.25, 0.25, n)
    h = rng.uniform(0.35, 0.5, n)
    args = (leg, x, h, rng.uniform(0, 15, n), rng.uniform(-2, 2, n), rng.normal(size=n), 0.5)
    fast, ref = _both(monkeypatch, sdfe_points, *args)
    assert np.array_equal(fast["valid"], ref["valid"])
    assert fast["valid"].any()
    for key in ref.keys() - {"valid"}:
        assert _rel(fast[key], ref[key]) < TOL, key


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_compiled_tabulate_matches_numpy(leg, monkeypatch):
    fast, ref = _both(
        monkeypatch,
        sp.tabulate,
        leg,
        [0.38, 0.42, 0.47],
        [0, 15],
        np.linspace(-0.25, 0.25, 40),
    )
    assert np.array_equal(fast.valid, ref.valid)
    assert _rel(fast.coeffs, ref.coeffs) < TOL


def test_bad_sizes_return_invalid_argument():
    chain = kin._planar_chain(prismatic_chain())
    q = np.zeros((5, 4))
    bad = _core.Status.ErrorInvalidArgument
    assert _core.chain_dynamics(chain, np.zeros((5, 3)), np.zeros((0, 5, 3)))[0] == bad
    assert _core.chain_dynamics(chain, q, np.zeros((2, 4, 4)))[0] == bad
    assert _core.chain_point(chain, 4, 0.1, q, np.zeros((0, 5, 4)))[0] == bad
    assert _core.chain_point(chain, -1, 0.1, q, np.zeros((0, 5, 4)))[0] == bad
    assert _core.chain_point(chain, 3, 0.1, q, np.zeros((1, 5, 4)))[0] == _core.Status.Ok
    chain5, b = stance_chain(sp.Leg.front())
    args = (kin._planar_chain(chain5), b, chain5.n - 1, 0.2, np.zeros(2))
    sd = np.zeros((2, 3, 2))
    ok = _core.stance_sdfe(*args, np.zeros((3, chain5.n)), np.ones(3, np.uint8), sd, sd)
    assert ok[0] == _core.Status.Ok
    assert _core.stance_sdfe(*args, np.zeros((3, chain5.n)), np.ones(2, np.uint8), sd, sd)[0] == bad
    assert _core.stance_sdfe(*args, np.zeros((3, 2)), np.ones(3, np.uint8), sd, sd)[0] == bad
    with pytest.raises(ValueError, match="joint kind"):
        _core.PlanarChain(
            [0, 2], [0.0] * 2, [1.0] * 2, [0.5] * 2, [1.0] * 2, [0.1] * 2, [0.0] * 2, 9.81
        )


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_compiled_closed_form_ik_matches_numpy(leg, monkeypatch):
    rng = np.random.default_rng(11)
    n = 3000
    x = rng.uniform(-0.6, 0.6, n)  # includes unreachable and out-of-limit states
    h = rng.uniform(0.05, 0.7, n)
    (u_fast, ok_fast), (u_ref, ok_ref) = _both(monkeypatch, kin.solve_ik, leg, x, h)
    assert np.array_equal(ok_fast, ok_ref)
    assert ok_fast.any()
    assert not ok_fast.all()
    assert _rel(u_fast[ok_fast], u_ref[ok_ref]) < TOL
