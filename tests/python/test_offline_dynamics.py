"""The compiled offline path against the numpy references, which are validated against Pinocchio
in test_dynamics.py.

Cross-validated, to 1e-12 relative: the compiled chain terms (``strideplan.chain``:
``_core.chain_point``/``chain_dynamics``) against :mod:`reference.dynamics`; the
compiled closed-form IK, the stance state, the SDFE points (``_core.stance_sdfe``) and the table
coefficients (``_core.stance_coefficients``) against :mod:`reference.stance`. Bit for
bit: ``stance_coefficients`` against ``stance_sdfe`` at the six basis states. Also: the compiled
calls reject bad sizes.
"""

from __future__ import annotations

import numpy as np
import pytest
from reference import dynamics as ref_dyn
from reference import stance as ref_stance

import strideplan as sp
from strideplan import _core, stance
from strideplan import chain as compiled
from strideplan.chain import Chain, planar_chain
from strideplan.envelope import sdfe_points
from strideplan.stance import stance_chain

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


@pytest.mark.parametrize("name", sorted(CHAINS))
def test_compiled_chain_terms_match_numpy(name):
    chain = CHAINS[name]()
    rng = np.random.default_rng(7)
    q = rng.uniform(-1.5, 1.5, (300, chain.n))
    qd = rng.uniform(-3.0, 3.0, (4, 300, chain.n))
    fast = compiled.chain_dynamics_terms(chain, q, qd)
    ref = ref_dyn.chain_dynamics_terms(chain, q, qd)
    for a, b in zip(fast, ref, strict=True):
        assert a.shape == b.shape
        assert _rel(a, b) < TOL
    for link in range(chain.n):
        offset = 0.7 * chain.length[link] + 0.01
        fast = compiled.chain_point_terms(chain, q, qd, link, offset)
        ref = ref_dyn.chain_point_terms(chain, q, qd, link, offset)
        for a, b in zip(fast, ref, strict=True):
            assert a.shape == b.shape
            assert _rel(a, b) < TOL


def _random_states(n: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.25, 0.25, n)
    h = rng.uniform(0.35, 0.5, n)
    return x, h, rng.uniform(0, 15, n), rng.uniform(-2, 2, n), rng.normal(size=n), 0.5


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_compiled_sdfe_points_match_numpy(leg):
    args = _random_states(400, seed=3)
    fast = sdfe_points(leg, *args)
    ref = ref_stance.sdfe_points(leg, *args)
    assert np.array_equal(fast["valid"], ref["valid"])
    assert fast["valid"].any()
    assert fast.keys() == ref.keys()
    for key in ref.keys() - {"valid"}:
        assert _rel(fast[key], ref[key]) < TOL, key


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_stance_state_matches_numpy(leg):
    args = _random_states(400, seed=4)
    fast = stance.stance_state(leg, *args)
    ref = ref_stance.stance_state(leg, *args)
    assert np.array_equal(fast.valid, ref.valid)
    assert fast.valid.any()
    for key in ("U", "Ud", "Udd", "Q", "Qd", "Qdd", "jac_u"):
        assert _rel(getattr(fast, key), getattr(ref, key)) < TOL, key


@pytest.mark.parametrize("leg", [sp.Leg.front(), sp.Leg.rear()], ids=["front", "rear"])
def test_compiled_tabulate_matches_numpy(leg):
    heights, x = [0.38, 0.42, 0.47], np.linspace(-0.25, 0.25, 40)
    fast = sp.tabulate(leg, heights, [0, 15], x)
    ref, ok = ref_stance.cell_coefficients(leg, np.tile(fast.x, 3), np.repeat(heights, x.size))
    assert np.array_equal(fast.valid, ok.reshape(3, -1))
    assert _rel(fast.coeffs, ref.reshape(fast.coeffs.shape)) < TOL


def test_bad_sizes_return_invalid_argument():
    chain = planar_chain(prismatic_chain())
    q = np.zeros((5, 4))
    bad = _core.Status.ErrorInvalidArgument
    assert _core.chain_dynamics(chain, np.zeros((5, 3)), np.zeros((0, 5, 3)))[0] == bad
    assert _core.chain_dynamics(chain, q, np.zeros((2, 4, 4)))[0] == bad
    assert _core.chain_point(chain, 4, 0.1, q, np.zeros((0, 5, 4)))[0] == bad
    assert _core.chain_point(chain, -1, 0.1, q, np.zeros((0, 5, 4)))[0] == bad
    assert _core.chain_point(chain, 3, 0.1, q, np.zeros((1, 5, 4)))[0] == _core.Status.Ok
    chain5, b = stance_chain(sp.Leg.front())
    args = (planar_chain(chain5), b, chain5.n - 1, 0.2, np.zeros(2))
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
def test_compiled_closed_form_ik_matches_numpy(leg):
    rng = np.random.default_rng(11)
    n = 3000
    x = rng.uniform(-0.6, 0.6, n)  # includes unreachable and out-of-limit states
    h = rng.uniform(0.05, 0.7, n)
    u_fast, ok_fast = stance.solve_ik(leg, x, h)
    u_ref, ok_ref = ref_stance.solve_ik(leg, x, h)
    assert np.array_equal(ok_fast, ok_ref)
    assert ok_fast.any()
    assert not ok_fast.all()
    assert _rel(u_fast[ok_fast], u_ref[ok_ref]) < TOL


def _stance_cases() -> dict[str, tuple[Chain, np.ndarray]]:
    """Stance chains with their couplings B: the two legs, and carriers + revolute, prismatic
    (a telescoping member with a driven slide), revolute, which exercises every structural-zero
    rule of the compiled evaluator's sparse contractions."""
    cases = {name: stance_chain(getattr(sp.Leg, name)()) for name in ("front", "rear")}
    tele = Chain.make(
        ["prismatic", "prismatic", "revolute", "prismatic", "revolute"],
        [0.0, 0.0, 0.2, 0.1, 0.25],
        [0.0, 0.0, 0.1, 0.05, 0.12],
        [0.0, 0.0, 0.7, 0.3, 0.2],
        [0.0, 0.0, 0.004, 0.001, 0.002],
        axis_angle=[0.0, np.pi / 2, 0.0, 0.3, 0.0],
        armature=[0.0, 0.0, 2e-4, 1e-4, 3e-4],
    )
    b = np.zeros((5, 4))
    b[0, 0] = b[1, 1] = b[2, 2] = b[4, 3] = 1.0
    b[3, 3] = 0.05  # the slide follows the knee: 5 cm per radian
    cases["telescoping"] = (tele, b)
    return cases


@pytest.mark.parametrize("name", ["front", "rear", "telescoping"])
def test_stance_coefficients_equal_six_basis_evaluations_bit_for_bit(name):
    """``_core.stance_coefficients`` (the tabulation kernel) is ``stance_sdfe`` at the six basis
    states plus the subtractions of ``reference.stance.basis_coefficients``, to the last bit."""
    chain, b = _stance_cases()[name]
    rng = np.random.default_rng(5)
    n = 500
    q = np.concatenate(
        [rng.uniform(-0.3, 0.3, (n, 2)), rng.uniform(-2.0, 2.0, (n, chain.n - 2))], axis=1
    )
    valid = (rng.uniform(size=n) > 0.1).astype(np.uint8)
    last = chain.n - 1
    args = (planar_chain(chain), b, last, chain.length[last], np.array([3e-3, 2e-3]))
    status, coeffs = _core.stance_coefficients(*args, q, valid)
    assert status == _core.Status.Ok
    sd = np.repeat(ref_stance.BASIS[:, None, :2], n, axis=1)
    sdd = np.repeat(ref_stance.BASIS[:, None, 2:], n, axis=1)
    res = _core.stance_sdfe(*args, q, valid, np.ascontiguousarray(sd), np.ascontiguousarray(sdd))
    assert res[0] == _core.Status.Ok
    f_zf, f_za, t_mat, tinv = res[3], res[4], res[6], res[7]
    ref = ref_stance.basis_coefficients(f_za, f_zf, t_mat, tinv)
    ref[valid == 0] = 0.0
    assert np.abs(coeffs[valid == 1]).max() > 1.0  # a real answer, not zeros
    assert np.array_equal(coeffs.view(np.uint64), ref.view(np.uint64))


def test_stance_coefficients_match_the_numpy_dynamics():
    """The compiled cell coefficients of a telescoping member against the numpy stance equations
    (``reference.stance.stance_sdfe`` on reference/dynamics.py, validated against Pinocchio):
    F_zf and F_za at random shoulder velocities and accelerations, rebuilt from the coefficients,
    equal the stance equations (generalised force n = M_U U_ddot + B^T (c - tau_g),
    F_zf = -n_s, F_za = F_zf - T n_u)."""
    chain, b = _stance_cases()["telescoping"]
    rng = np.random.default_rng(8)
    n = 200
    q = np.concatenate(
        [rng.uniform(-0.3, 0.3, (n, 2)), rng.uniform(-2.0, 2.0, (n, chain.n - 2))], axis=1
    )
    last = chain.n - 1
    di = np.array([3e-3, 2e-3])
    args = (planar_chain(chain), b, last, chain.length[last], di)
    status, c = _core.stance_coefficients(*args, q, np.ones(n, np.uint8))
    assert status == _core.Status.Ok
    vx, vy, ax, ay = (rng.normal(0, s, n) for s in (5.0, 1.0, 20.0, 20.0))
    sd, sdd = np.stack([vx, vy], 1), np.stack([ax, ay], 1)
    ref = ref_stance.stance_sdfe(chain, b, di, q, np.ones(n, bool), sd, sdd)
    f_za, f_zf, t_mat = ref["F_za"], ref["F_zf"], ref["T"]
    for f, slot, xy in ((f_za, 4, 16), (f_zf, 8, 24)):
        rebuilt = (
            c[:, slot : slot + 2]
            + c[:, slot + 2 : slot + 4] * (vx**2)[:, None]
            + c[:, xy : xy + 2] * (vx * vy)[:, None]
            + c[:, xy + 2 : xy + 4] * (vy**2)[:, None]
            + c[:, xy + 4 : xy + 6] * ax[:, None]
            + c[:, xy + 6 : xy + 8] * ay[:, None]
        )
        assert _rel(rebuilt, f) < 1e-12
    assert np.allclose(c[:, 12:16].reshape(n, 2, 2), t_mat, rtol=1e-12, atol=1e-12)


def test_stance_coefficients_bad_sizes():
    chain, b = stance_chain(sp.Leg.front())
    args = (planar_chain(chain), b, chain.n - 1, 0.32, np.zeros(2))
    bad = _core.Status.ErrorInvalidArgument
    assert _core.stance_coefficients(*args, np.zeros((3, chain.n)), np.ones(2, np.uint8))[0] == bad
    assert _core.stance_coefficients(*args, np.zeros((3, 2)), np.ones(3, np.uint8))[0] == bad
    assert (
        _core.stance_coefficients(
            *args[:2], -1, *args[3:], np.zeros((3, chain.n)), np.ones(3, np.uint8)
        )[0]
        == bad
    )
    ok, coeffs = _core.stance_coefficients(*args, np.zeros((3, chain.n)), np.zeros(3, np.uint8))
    assert ok == _core.Status.Ok
    assert coeffs.shape == (3, 32)
    assert not coeffs.any()
