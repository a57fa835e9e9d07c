"""The planar single-rigid-body force MPC (strideplan.sim.srb_mpc) against independent references.

Checked against: the rigid body's continuous equations discretised here by the matrix exponential
of the augmented system (scipy.linalg.expm: exact zero-order hold, not the module's closed-form
``dt^2 / 2`` terms) for the predicted states; the QP rebuilt here densely over the forces alone
(states eliminated through that model) and solved in closed form (numpy.linalg) where no row is
active, by SciPy's SLSQP where rows are, and certified optimal by its KKT system on the rows the
solution holds with equality; the nominal forces of the cost from their own KKT system; the
static balance of a standing body (forces sum to ``m g``, no moment); every returned force
against the rows it was given. Determinism: one call sequence gives the same bits on two
instances.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from strideplan.errors import MissingExtraError, NonFiniteError, ShapeError, SimInputError
from strideplan.sim.srb_mpc import MpcWeights, SrbMpc

MASS = 17.5
INERTIA = 0.9
G = 9.81
DT = 0.025
N = 8
ROWS = 8
WEIGHT = MASS * G
#: Shoulders 0.3 m ahead of and behind the centre of mass, 0.42 m above the ground.
STANDING_LEVER = np.array([[0.3, -0.42], [-0.3, -0.42]])


def make_mpc(weights: MpcWeights | None = None, horizon: int = N) -> SrbMpc:
    return SrbMpc(
        mass=MASS,
        inertia=INERTIA,
        dt=DT,
        horizon=horizon,
        weights=weights if weights is not None else MpcWeights(),
        max_rows=ROWS,
    )


def zoh_model(lever: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Ad (6, 6), Bd (6, 5)) of one step at ``lever`` (2, 2): the continuous rigid body
    ``s' = A s + B (u, 1)`` (last input: gravity) discretised by ``expm`` of the augmented
    matrix."""
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    b = np.zeros((6, 5))
    for leg in range(2):
        b[3, 2 * leg] = 1.0 / MASS
        b[4, 2 * leg + 1] = 1.0 / MASS
        b[5, 2 * leg] = -lever[leg, 1] / INERTIA
        b[5, 2 * leg + 1] = lever[leg, 0] / INERTIA
    b[4, 4] = -G
    aug = np.zeros((11, 11))
    aug[:6, :6] = a
    aug[:6, 6:] = b
    e = scipy.linalg.expm(aug * DT)
    return e[:6, :6], e[:6, 6:]


def simulate(state: np.ndarray, forces: np.ndarray, lever: np.ndarray) -> np.ndarray:
    """States (n + 1, 6) of the rigid body under piecewise-constant ``forces`` (n, 2, 2)."""
    out = [np.asarray(state, dtype=np.float64)]
    for k in range(forces.shape[0]):
        ad, bd = zoh_model(lever[k])
        out.append(ad @ out[-1] + bd @ np.append(forces[k].ravel(), 1.0))
    return np.array(out)


def nominal(contact: np.ndarray, lever: np.ndarray, r: tuple[float, float]) -> np.ndarray:
    """(n, 4) forces of the contact legs holding the weight with no moment at least R-norm (one
    leg: it carries the weight), from the KKT system of that least-norm problem."""
    w = np.array([r[0], r[1], r[0], r[1]])
    out = np.zeros((contact.shape[0], 4))
    for k, on in enumerate(contact):
        if on.all():
            e = np.array(
                [
                    [1.0, 0.0, 1.0, 0.0],
                    [0.0, 1.0, 0.0, 1.0],
                    [-lever[k, 0, 1], lever[k, 0, 0], -lever[k, 1, 1], lever[k, 1, 0]],
                ]
            )
            kkt = np.block([[2.0 * np.diag(w), e.T], [e, np.zeros((3, 3))]])
            out[k] = np.linalg.solve(kkt, np.r_[np.zeros(4), 0.0, WEIGHT, 0.0])[:4]
        elif on.any():
            out[k, 2 * int(np.flatnonzero(on)[0]) + 1] = WEIGHT
    return out


class DenseQP:
    """The MPC's QP over the forces alone: ``J(u) = u^T H u / 2 + f^T u + c``, states
    eliminated through :func:`simulate` (linear in ``u``: its columns are unit responses)."""

    def __init__(self, weights: MpcWeights, state, reference, contact, lever) -> None:
        n = contact.shape[0]
        free = simulate(state, np.zeros((n, 2, 2)), lever)[1:].ravel()
        g = np.empty((free.size, 4 * n))
        for j in range(4 * n):
            unit = np.zeros(4 * n)
            unit[j] = 1.0
            g[:, j] = simulate(state, unit.reshape(n, 2, 2), lever)[1:].ravel() - free
        q = np.diag(np.tile(weights.q, n))
        rr = np.diag(np.tile([weights.r[0], weights.r[1]] * 2, n))
        d = np.zeros((4 * (n - 1), 4 * n))
        for k in range(n - 1):
            d[4 * k : 4 * k + 4, 4 * k : 4 * k + 4] = -np.eye(4)
            d[4 * k : 4 * k + 4, 4 * k + 4 : 4 * k + 8] = np.eye(4)
        nom = nominal(contact, lever, weights.r).ravel()
        err = free - np.asarray(reference)[1:].ravel()
        self.H = 2.0 * (g.T @ q @ g + rr + weights.smoothness * d.T @ d)
        self.f = 2.0 * (g.T @ q @ err - rr @ nom)
        self.c = err @ q @ err + nom @ rr @ nom
        self.free = np.repeat(contact, 2, axis=1).ravel()

    def cost(self, u: np.ndarray) -> float:
        return float(0.5 * u @ self.H @ u + self.f @ u + self.c)

    def unconstrained(self) -> np.ndarray:
        """The optimum with the forces of legs out of contact fixed at 0 and no other row."""
        u = np.zeros(self.free.size)
        idx = np.flatnonzero(self.free)
        u[idx] = np.linalg.solve(self.H[np.ix_(idx, idx)], -self.f[idx])
        return u


def inactive_rows() -> tuple[np.ndarray, np.ndarray]:
    return np.zeros((N, 2, ROWS, 2)), np.full((N, 2, ROWS), np.inf)


def random_case(rng: np.random.Generator) -> dict[str, np.ndarray]:
    """A bounding-like instance: state near the reference, random contacts and lever arms."""
    state = np.array([0.0, 0.42, 0.0, 2.0, 0.0, 0.0]) + rng.normal(0.0, 0.05, 6)
    ref = np.zeros((N + 1, 6))
    ref[:, 0] = 2.0 * DT * np.arange(N + 1)
    ref[:, 1] = 0.42
    ref[:, 3] = 2.0
    contact = rng.random((N, 2)) < 0.6
    lever = STANDING_LEVER + rng.normal(0.0, 0.08, (N, 2, 2))
    return {"state": state, "reference": ref, "contact": contact, "lever": lever}


def random_rows(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Rows of random directions, each met by a force that carries part of the weight (so the
    QP is feasible), some unused (``b = +inf``)."""
    a = rng.normal(size=(N, 2, ROWS, 2))
    inside = np.array([0.0, 0.4 * WEIGHT]) + rng.normal(0.0, 10.0, (N, 2, 1, 2))
    b = np.einsum("klrj,klj->klr", a, inside[:, :, 0, :]) + rng.uniform(0.0, 30.0, (N, 2, ROWS))
    b[rng.random((N, 2, ROWS)) < 0.25] = np.inf
    return a, b


@pytest.mark.parametrize(
    "weights", [MpcWeights(), MpcWeights(smoothness=2e-5)], ids=["default", "smooth"]
)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_inactive_rows_give_the_closed_form_optimum(weights: MpcWeights, seed: int) -> None:
    rng = np.random.default_rng(seed)
    case = random_case(rng)
    if seed == 0:
        case["contact"][:] = True  # both legs throughout: no force fixed at zero
    mpc = make_mpc(weights)
    sol = mpc.solve(**case, rows_A=inactive_rows()[0], rows_b=inactive_rows()[1])
    assert sol.status == "solved"
    qp = DenseQP(weights, **case)
    expected = qp.unconstrained().reshape(N, 2, 2)
    np.testing.assert_allclose(sol.forces, expected, rtol=0, atol=1e-6 * WEIGHT)
    assert qp.cost(sol.forces.ravel()) <= qp.cost(expected.ravel()) + 1e-9 * max(1.0, qp.c)


@pytest.mark.parametrize("seed", [3, 4])
def test_predicted_states_are_the_exact_zoh_motion(seed: int) -> None:
    rng = np.random.default_rng(seed)
    case = random_case(rng)
    mpc = make_mpc()
    sol = mpc.solve(**case, rows_A=inactive_rows()[0], rows_b=inactive_rows()[1])
    assert sol.status == "solved"
    assert np.abs(sol.forces).max() > 10.0  # a real push, so the check is not of free fall
    np.testing.assert_allclose(
        sol.states, simulate(case["state"], sol.forces, case["lever"]), rtol=0, atol=1e-9
    )


@pytest.mark.parametrize(
    "lever",
    [STANDING_LEVER, np.array([[0.22, -0.40], [-0.38, -0.44]])],
    ids=["centred", "off-centre"],
)
def test_standing_robot_is_held_by_its_weight_without_moment(lever: np.ndarray) -> None:
    state = np.array([0.1, 0.42, 0.0, 0.0, 0.0, 0.0])
    a = np.zeros((N, 2, ROWS, 2))
    b = np.full((N, 2, ROWS), np.inf)
    a[:, :, 0] = [1.0, -0.9]  # friction pyramid, 0 <= F_y <= 1000 N
    a[:, :, 1] = [-1.0, -0.9]
    a[:, :, 2] = [0.0, 1.0]
    a[:, :, 3] = [0.0, -1.0]
    b[:, :, :4] = [0.0, 0.0, 1000.0, 0.0]
    levers = np.broadcast_to(lever, (N, 2, 2))
    sol = make_mpc().solve(
        state, np.tile(state, (N + 1, 1)), np.ones((N, 2), dtype=bool), levers, a, b
    )
    assert sol.status == "solved"
    total = sol.forces.sum(axis=1)
    moment = (levers[..., 0] * sol.forces[..., 1] - levers[..., 1] * sol.forces[..., 0]).sum(1)
    np.testing.assert_allclose(total, np.tile([0.0, WEIGHT], (N, 1)), rtol=0, atol=1e-6 * WEIGHT)
    np.testing.assert_allclose(moment, 0.0, rtol=0, atol=1e-6 * WEIGHT)
    np.testing.assert_allclose(sol.states, np.tile(state, (N + 1, 1)), rtol=0, atol=1e-8)


@pytest.mark.parametrize("seed", range(5, 11))
def test_rows_are_honoured_and_swing_legs_push_nothing(seed: int) -> None:
    rng = np.random.default_rng(seed)
    case = random_case(rng)
    a, b = random_rows(rng)
    sol = make_mpc().solve(**case, rows_A=a, rows_b=b)
    assert sol.status == "solved"
    lhs = np.einsum("klrj,klj->klr", a, sol.forces)
    on = case["contact"]
    tol = 1e-6 * (1.0 + np.abs(b[on]) + np.linalg.norm(a[on], axis=-1) * WEIGHT)
    assert np.all(lhs[on] <= b[on] + np.where(np.isfinite(b[on]), tol, 0.0))
    assert np.all(sol.forces[~on] == 0.0)
    # Some rows bind, or the test would not test them.
    finite = np.isfinite(b[on])
    assert np.any(np.abs(lhs[on][finite] - b[on][finite]) < 1e-3 * WEIGHT)


@pytest.mark.parametrize("seed", [11, 12])
def test_constrained_optimum_matches_scipy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    case = random_case(rng)
    a, b = random_rows(rng)
    weights = MpcWeights()
    sol = make_mpc(weights).solve(**case, rows_A=a, rows_b=b)
    assert sol.status == "solved"
    qp = DenseQP(weights, **case)
    idx = np.flatnonzero(qp.free)
    on = case["contact"]
    # Rows of the legs in contact in the free variables, forces scaled by the weight.
    rows, rhs = [], []
    for k, leg, r in zip(*np.nonzero(on[:, :, None] & np.isfinite(b)), strict=True):
        full = np.zeros(qp.free.size)
        full[4 * k + 2 * leg : 4 * k + 2 * leg + 2] = a[k, leg, r]
        rows.append(full[idx] * WEIGHT)
        rhs.append(b[k, leg, r])
    mat, vec = np.array(rows), np.array(rhs)

    def expand(z: np.ndarray) -> np.ndarray:
        u = np.zeros(qp.free.size)
        u[idx] = z * WEIGHT
        return u

    res = scipy.optimize.minimize(
        lambda z: qp.cost(expand(z)),
        np.zeros(idx.size),
        jac=lambda z: (qp.H @ expand(z) + qp.f)[idx] * WEIGHT,
        constraints=[{"type": "ineq", "fun": lambda z: vec - mat @ z, "jac": lambda _z: -mat}],
        method="SLSQP",
        options={"ftol": 1e-12, "maxiter": 1000},
    )
    assert res.success, res.message
    ref_forces = expand(res.x)
    np.testing.assert_allclose(sol.forces.ravel(), ref_forces, rtol=0, atol=1e-4 * WEIGHT)
    ours, theirs = qp.cost(sol.forces.ravel()), qp.cost(ref_forces)
    assert ours == pytest.approx(theirs, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("seed", range(19, 25))
def test_constrained_optimum_has_a_kkt_certificate(seed: int) -> None:
    # Optimality without a second solver: on the rows the solution holds with equality, the dense
    # QP's KKT system gives the same forces, and its multipliers are >= 0 (a convex QP's
    # optimum is unique with R > 0, so this is the optimum).
    rng = np.random.default_rng(seed)
    case = random_case(rng)
    a, b = random_rows(rng)
    sol = make_mpc().solve(**case, rows_A=a, rows_b=b)
    assert sol.status == "solved"
    qp = DenseQP(MpcWeights(), **case)
    idx = np.flatnonzero(qp.free)
    on = case["contact"]
    lhs = np.einsum("klrj,klj->klr", a, sol.forces)
    active = on[:, :, None] & np.isfinite(b) & (lhs > b - 1e-6 * WEIGHT)
    assert active.any()
    rows = []
    for k, leg, r in zip(*np.nonzero(active), strict=True):
        full = np.zeros(qp.free.size)
        full[4 * k + 2 * leg : 4 * k + 2 * leg + 2] = a[k, leg, r]
        rows.append(full[idx])
    mat, vec = np.array(rows), b[active]
    h = qp.H[np.ix_(idx, idx)]
    kkt = np.block([[h, mat.T], [mat, np.zeros((len(rows), len(rows)))]])
    x = np.linalg.solve(kkt, np.r_[-qp.f[idx], vec])
    forces, multipliers = x[: idx.size], x[idx.size :]
    np.testing.assert_allclose(sol.forces.ravel()[idx], forces, rtol=0, atol=1e-6 * WEIGHT)
    assert multipliers.min() > -1e-9
    slack = (b - lhs)[on[:, :, None] & np.isfinite(b) & ~active]
    assert np.all(slack > 0.0)


def test_nominal_is_the_least_norm_weight_support() -> None:
    rng = np.random.default_rng(13)
    case = random_case(rng)
    mpc = make_mpc()
    got = mpc.nominal(case["contact"], case["lever"])
    want = nominal(case["contact"], case["lever"], MpcWeights().r).reshape(N, 2, 2)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)


def test_same_calls_give_the_same_bits() -> None:
    rng = np.random.default_rng(14)
    calls = []
    for _ in range(6):
        case = random_case(rng)
        a, b = random_rows(rng)
        calls.append({**case, "rows_A": a, "rows_b": b})
    infeasible = dict(calls[2])
    bad = np.array(infeasible["rows_b"])
    bad[:, :, 0] = -1.0  # with a zero row below: 0 <= -1 cannot hold at a leg in contact
    a_bad = np.array(infeasible["rows_A"])
    a_bad[:, :, 0] = 0.0
    infeasible["rows_A"], infeasible["rows_b"] = a_bad, bad
    calls.insert(3, infeasible)
    runs = []
    for _ in range(2):
        mpc = make_mpc()
        runs.append([mpc.solve(**c) for c in calls])
    statuses = [s.status for s in runs[0]]
    assert statuses[3] != "solved"
    assert statuses.count("solved") == len(calls) - 1
    for first, second in zip(*runs, strict=True):
        assert first.status == second.status
        assert first.iterations == second.iterations
        assert first.forces.tobytes() == second.forces.tobytes()
        assert first.states.tobytes() == second.states.tobytes()


def test_failed_solve_returns_finite_zero_forces_then_recovers() -> None:
    rng = np.random.default_rng(15)
    case = random_case(rng)
    case["contact"][:] = True
    a, b = inactive_rows()
    a[:, :, 0] = [0.0, 1.0]
    b[:, :, 0] = -1.0  # F_y <= -1 ...
    a[:, :, 1] = [0.0, -1.0]
    b[:, :, 1] = 0.0  # ... and F_y >= 0
    mpc = make_mpc()
    sol = mpc.solve(**case, rows_A=a, rows_b=b)
    assert sol.status == "primal infeasible"
    assert not sol.solved
    assert np.all(sol.forces == 0.0)
    np.testing.assert_allclose(
        sol.states, simulate(case["state"], sol.forces, case["lever"]), atol=1e-9
    )
    again = mpc.solve(**case, rows_A=inactive_rows()[0], rows_b=inactive_rows()[1])
    assert again.solved
    expected = DenseQP(MpcWeights(), **case).unconstrained().reshape(N, 2, 2)
    np.testing.assert_allclose(again.forces, expected, atol=1e-6 * WEIGHT)


def test_lever_entries_that_were_zero_take_new_values() -> None:
    # A lever with r_y = 0 writes zeros into the pattern; the next solve must use the new arms.
    rng = np.random.default_rng(16)
    case = random_case(rng)
    flat = dict(case)
    flat["lever"] = np.array(case["lever"])
    flat["lever"][:, :, 1] = 0.0
    flat["lever"][:, 0, 0] = 0.0
    rows = inactive_rows()
    mpc = make_mpc()
    assert mpc.solve(**flat, rows_A=rows[0], rows_b=rows[1]).solved
    sol = mpc.solve(**case, rows_A=rows[0], rows_b=rows[1])
    expected = DenseQP(MpcWeights(), **case).unconstrained().reshape(N, 2, 2)
    np.testing.assert_allclose(sol.forces, expected, atol=1e-6 * WEIGHT)


def test_reference_of_horizon_rows_is_the_steps_after_the_first() -> None:
    rng = np.random.default_rng(17)
    case = random_case(rng)
    rows = inactive_rows()
    full = make_mpc().solve(**case, rows_A=rows[0], rows_b=rows[1])
    short = dict(case)
    short["reference"] = case["reference"][1:]
    cut = make_mpc().solve(**short, rows_A=rows[0], rows_b=rows[1])
    assert full.forces.tobytes() == cut.forces.tobytes()


@pytest.mark.parametrize(
    ("change", "error"),
    [
        ({"state": np.zeros(5)}, ShapeError),
        ({"state": np.array([0.0, 0.4, 0.0, np.nan, 0.0, 0.0])}, NonFiniteError),
        ({"reference": np.zeros((N - 1, 6))}, ShapeError),
        ({"reference": np.full((N + 1, 6), np.inf)}, NonFiniteError),
        ({"contact": np.ones((N, 2), dtype=int)}, ShapeError),
        ({"contact": np.ones((N, 3), dtype=bool)}, ShapeError),
        ({"lever": np.zeros((N, 2, 3))}, ShapeError),
        ({"lever": np.full((N, 2, 2), np.nan)}, NonFiniteError),
        ({"rows_A": np.zeros((N, 2, ROWS - 1, 2))}, ShapeError),
        ({"rows_A": np.full((N, 2, ROWS, 2), np.inf)}, NonFiniteError),
        ({"rows_b": np.full((N, 2, ROWS), np.nan)}, NonFiniteError),
        ({"rows_b": np.full((N, 2, ROWS), -np.inf)}, NonFiniteError),
        ({"rows_b": "many"}, ShapeError),
    ],
)
def test_bad_solve_input_is_refused(change: dict[str, object], error: type[Exception]) -> None:
    args: dict[str, object] = {**random_case(np.random.default_rng(18))}
    args["rows_A"], args["rows_b"] = inactive_rows()
    args.update(change)
    with pytest.raises(error):
        make_mpc().solve(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kwargs",
    [
        {"mass": 0.0},
        {"mass": float("nan")},
        {"inertia": -1.0},
        {"dt": "0.02"},
        {"horizon": 0},
        {"horizon": 2.5},
        {"horizon": True},
        {"max_rows": 0},
        {"gravity": -9.81},
        {"weights": (1.0,) * 6},
    ],
)
def test_bad_parameters_are_refused(kwargs: dict[str, object]) -> None:
    args: dict[str, object] = {"mass": MASS, "inertia": INERTIA, "dt": DT, "horizon": N}
    args.update(kwargs)
    with pytest.raises(SimInputError):
        SrbMpc(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kwargs",
    [
        {"q": (1.0,) * 5},
        {"q": (1.0, 1.0, -1.0, 1.0, 1.0, 1.0)},
        {"r": (0.0, 1e-5)},
        {"r": (float("inf"), 1e-5)},
        {"smoothness": -1.0},
        {"q": "heavy"},
    ],
)
def test_bad_weights_are_refused(kwargs: dict[str, object]) -> None:
    with pytest.raises(SimInputError):
        MpcWeights(**kwargs)  # type: ignore[arg-type]


def test_missing_osqp_names_the_sim_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "osqp", None)
    with pytest.raises(MissingExtraError) as info:
        make_mpc()
    assert info.value.extra == "sim"
    assert info.value.missing == ("osqp",)
