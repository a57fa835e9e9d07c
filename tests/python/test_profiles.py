# Stride profiles (strideplan.profiles) cross-validated against closed forms: the parabola's
# impulse (2/3) F_peak t_s by numerical quadrature of a finely sampled profile, the impulse balance
# of thesis eq. 1.1/1.2 (weight support m g T, drag 0.5 rho C_D A v^2 T), the zero end forces of
# profDesign's shapes, and the dt = dx / v grid of docs/design.md, "Planning".
from __future__ import annotations

import math

import numpy as np
import pytest

from strideplan import errors
from strideplan.profiles import (
    DEFAULT_SAMPLES,
    ProfileError,
    StrideProfile,
    cubic_fore_aft,
    for_table,
    from_gait,
    parabolic_vertical,
    read_forces,
)

G = 9.81


def _integral(prof: StrideProfile) -> np.ndarray:
    """Simpson's rule over the samples (exact for the cubic shapes)."""
    from scipy.integrate import simpson

    return np.array([simpson(prof.forces[:, i], x=prof.t) for i in range(2)])


def test_parabola_closed_form_peak_and_impulse() -> None:
    ts, peak = 0.2, 375.0
    prof = parabolic_vertical(peak=peak, stance_time=ts, n_samples=20001)
    assert prof.forces[:, 0] == pytest.approx(0.0, abs=0.0)
    tau = prof.t / ts
    np.testing.assert_allclose(prof.forces[:, 1], 4 * peak * tau * (1 - tau), rtol=1e-13, atol=1e-9)
    assert prof.forces[:, 1].max() == pytest.approx(peak, rel=1e-8)
    # trapezoid rule on a fine grid, independent of the analytic impulse property
    assert np.trapezoid(prof.forces[:, 1], prof.t) == pytest.approx(2 / 3 * peak * ts, rel=1e-8)
    assert prof.impulse[1] == pytest.approx(2 / 3 * peak * ts, rel=1e-14)


def test_parabola_from_impulse_matches_peak() -> None:
    a = parabolic_vertical(impulse=50.0, stance_time=0.2)
    b = parabolic_vertical(peak=50.0 * 1.5 / 0.2, stance_time=0.2)
    np.testing.assert_allclose(a.forces, b.forces, rtol=1e-14)
    assert a.peak_vertical == pytest.approx(375.0)


def test_cubic_braking_then_propulsion_and_net_impulse() -> None:
    ts = 0.25
    sym = cubic_fore_aft(peak=40.0, stance_time=ts, n_samples=4001)
    fx = sym.forces[:, 0]
    assert np.all(fx[(sym.t > 0) & (sym.t < ts / 2)] < 0)  # brakes,
    assert np.all(fx[(sym.t > ts / 2) & (sym.t < ts)] > 0)  # then propels
    assert fx.min() == pytest.approx(-40.0, rel=1e-6)
    assert fx.max() == pytest.approx(40.0, rel=1e-6)
    assert _integral(sym)[0] == pytest.approx(0.0, abs=1e-10)
    # braking impulse (3/16) A t_s with A = sqrt(3) peak
    braking = -np.trapezoid(np.minimum(fx, 0.0), sym.t)
    assert braking == pytest.approx(3 / 16 * math.sqrt(3) * 40.0 * ts, rel=1e-6)
    by_impulse = cubic_fore_aft(braking_impulse=braking, stance_time=ts, n_samples=4001)
    np.testing.assert_allclose(by_impulse.forces, sym.forces, rtol=1e-5, atol=1e-6)
    asym = cubic_fore_aft(peak=40.0, impulse=1.5, stance_time=ts, n_samples=4001)
    assert _integral(asym)[0] == pytest.approx(1.5, rel=1e-10)
    assert asym.forces[:, 1] == pytest.approx(0.0, abs=0.0)


@pytest.mark.parametrize(
    ("mass", "legs", "beta", "freq", "speed"),
    [(30.0, 1.2, 0.3, 2.5, 6.0), (20.0, 2.0, 0.5, 2.0, 3.0), (45.0, 0.9, 0.25, 3.0, 12.0)],
)
def test_from_gait_weight_support_and_drag(
    mass: float, legs: float, beta: float, freq: float, speed: float
) -> None:
    rho, cd, area = 1.2, 0.9, 0.12
    prof = from_gait(
        mass, legs, beta, freq, speed=speed, drag=(rho, cd, area), n_samples=DEFAULT_SAMPLES
    )
    period = 1.0 / freq
    phases = legs / beta  # stance phases per stride sharing the impulse
    assert prof.stance_time == pytest.approx(beta * period, rel=1e-15)
    impulse = phases * _integral(prof)  # Simpson is exact for these cubics
    assert impulse[1] == pytest.approx(mass * G * period, abs=1e-9)
    assert impulse[0] == pytest.approx(0.5 * rho * cd * area * speed**2 * period, abs=1e-9)
    # eq. 1.1 / 1.2 mean forces and the 1.5 peak ratio
    assert prof.vertical_mean == pytest.approx(mass * G / legs)
    assert prof.fore_aft_mean == pytest.approx(0.5 * rho * cd * area * speed**2 / legs)
    assert prof.forces[:, 1].max() == pytest.approx(1.5 * mass * G / legs, rel=1e-12)
    np.testing.assert_array_equal(prof.forces[0], [0.0, 0.0])
    np.testing.assert_array_equal(prof.forces[-1], [0.0, 0.0])


def test_from_gait_no_drag_has_zero_net_fore_aft() -> None:
    prof = from_gait(30.0, 1.2, 0.3, 2.5)
    assert _integral(prof)[0] == pytest.approx(0.0, abs=1e-12)
    assert prof.forces[:, 0].min() < 0  # still brakes and propels (fore_aft_ratio)


@pytest.mark.parametrize(("dx", "v"), [(0.005, 2.0), (0.01, 7.5), (0.0125, 15.0)])
def test_sampling_matches_table_spacing(dx: float, v: float) -> None:
    prof = from_gait(30.0, 1.2, 0.3, 2.5, speed=v, drag=(1.2, 1.0, 0.1), table_dx=dx)
    assert prof.dt == pytest.approx(dx / v, rel=1e-14)
    np.testing.assert_allclose(np.diff(prof.t) * v, dx, rtol=1e-12)
    steps = round(0.3 / 2.5 * v / dx)
    assert prof.n_samples == steps + 1
    assert prof.sample().shape == (steps + 1, 2)
    np.testing.assert_array_equal(prof.forces[[0, -1]], 0.0)
    # impulses survive the snapping: weight support exact
    assert 1.2 / 0.3 * _integral(prof)[1] == pytest.approx(30.0 * G / 2.5, abs=1e-9)
    grid = for_table(dx, v, stance_length=prof.stance_time * v)
    assert grid.n_samples == prof.n_samples
    assert grid.dt == pytest.approx(prof.dt)
    assert grid.stance_length == pytest.approx((grid.n_samples - 1) * dx)


def test_for_table_by_time_and_sample_on_its_grid() -> None:
    grid = for_table(0.01, 4.0, stance_time=0.1013)
    assert grid.n_samples == 42
    assert grid.stance_time == pytest.approx(41 * 0.0025)
    prof = parabolic_vertical(peak=300.0, stance_time=grid.stance_time, dt=grid.dt)
    assert prof.n_samples == grid.n_samples
    forces = prof.sample()
    assert forces.shape == (42, 2)
    assert forces.flags.c_contiguous
    assert forces.dtype == np.float64
    coarse = prof.sample(5)
    np.testing.assert_allclose(coarse[:, 1], [0, 225, 300, 225, 0], atol=1e-9)


def test_add_and_relative_to_F_zf() -> None:
    ts = 0.12
    prof = parabolic_vertical(peak=400.0, stance_time=ts, n_samples=13) + cubic_fore_aft(
        peak=50.0, impulse=0.6, stance_time=ts, n_samples=13
    )
    assert prof.is_analytic
    assert prof.impulse == pytest.approx([0.6, 2 / 3 * 400 * ts])
    rng = np.random.default_rng(3)
    f_zf = rng.normal(size=(13, 2)) * 20.0
    rel = prof.relative_to(f_zf)
    np.testing.assert_allclose(rel.forces, prof.forces + f_zf)
    np.testing.assert_allclose(rel.foot_forces, prof.forces)
    np.testing.assert_allclose(rel.forces[[0, -1]], f_zf[[0, -1]])  # zero foot force at the ends
    np.testing.assert_allclose(rel.relative_to(f_zf).forces, rel.forces)  # replaces, not stacks
    with pytest.raises(ProfileError, match="cannot be resampled"):
        rel.sample(7)
    with pytest.raises(errors.ShapeError, match=r"\(13, 2\)"):
        prof.relative_to(f_zf[:-1])
    bad = f_zf.copy()
    bad[4, 1] = np.nan
    with pytest.raises(errors.NonFiniteError):
        prof.relative_to(bad)


def test_profile_arrays_are_read_only() -> None:
    prof = parabolic_vertical(peak=1.0, stance_time=0.1)
    with pytest.raises(ValueError, match="read-only"):
        prof.forces[0, 0] = 1.0


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"body_mass": 0.0}, ProfileError, "body_mass must be positive"),
        ({"body_mass": -3.0}, ProfileError, "body_mass"),
        ({"stride_frequency": 0.0}, ProfileError, "stride_frequency must be positive"),
        ({"duty_factor": 1.0}, ProfileError, r"duty_factor must be in \(0, 1\)"),
        ({"duty_factor": 0.0}, ProfileError, "duty_factor"),
        ({"duty_factor": math.nan}, errors.NonFiniteError, "duty_factor must be finite"),
        ({"legs_in_stance": 0.1}, ProfileError, "cannot be less"),
        ({"legs_in_stance": -1.0}, ProfileError, "legs_in_stance must be positive"),
        ({"speed": -1.0}, ProfileError, "speed"),
        ({"drag": (1.2, 1.0)}, ProfileError, "triple"),
        ({"drag": (1.2, math.inf, 0.1)}, errors.NonFiniteError, "C_D"),
        ({"dt": 0.007}, ProfileError, "whole number"),
        ({"table_dx": 0.01}, ProfileError, "positive speed"),
        ({"n_samples": 1}, ProfileError, "n_samples"),
    ],
)
def test_from_gait_rejects_bad_input(kwargs: dict, exc: type[Exception], match: str) -> None:
    args = {"body_mass": 30.0, "legs_in_stance": 1.2, "duty_factor": 0.3, "stride_frequency": 2.5}
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        from_gait(**args)
    assert issubclass(exc, errors.StrideplanError)
    assert issubclass(exc, ValueError)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: parabolic_vertical(peak=1.0, stance_time=0.0), "stance_time must be positive"),
        (lambda: parabolic_vertical(peak=1.0, stance_time=-0.1), "stance_time"),
        (lambda: parabolic_vertical(stance_time=0.1), "exactly one"),
        (lambda: parabolic_vertical(peak=1.0, impulse=1.0, stance_time=0.1), "exactly one"),
        (lambda: parabolic_vertical(peak=-1.0, stance_time=0.1), "peak must be >= 0"),
        (lambda: parabolic_vertical(peak=1.0, stance_time=0.1, n_samples=5, dt=0.025), "not both"),
        (lambda: cubic_fore_aft(peak=1.0, braking_impulse=1.0, stance_time=0.1), "not both"),
        (lambda: for_table(0.0, 1.0, stance_time=0.1), "table_dx must be positive"),
        (lambda: for_table(0.01, 1.0), "exactly one"),
    ],
)
def test_constructors_reject_bad_input(call: object, match: str) -> None:
    with pytest.raises(ProfileError, match=match):
        call()  # type: ignore[operator]


def test_nan_inputs_raise_non_finite() -> None:
    with pytest.raises(errors.NonFiniteError):
        parabolic_vertical(peak=math.nan, stance_time=0.1)
    with pytest.raises(errors.NonFiniteError):
        cubic_fore_aft(peak=1.0, impulse=math.nan, stance_time=0.1)
    with pytest.raises(errors.NonFiniteError):
        StrideProfile(np.array([0.0, 0.1]), np.array([[0.0, np.nan], [0.0, 0.0]]), 0.1, 0.1)


def test_read_forces_reads_rows_after_a_header(tmp_path) -> None:
    path = tmp_path / "demand.csv"
    path.write_text("# demand [N]\nFx,Fy\n1.5, 20\n\n-3,4e2\n", encoding="utf-8")
    np.testing.assert_array_equal(read_forces(path), [[1.5, 20.0], [-3.0, 400.0]])


@pytest.mark.parametrize(
    ("text", "line", "what"),
    [
        ("Fx,Fy\n1,2\n3\n4,5\n", 3, "1 field in '3'"),  # ragged: a short row
        ("1,2\n3,4,5\n", 2, "3 fields"),  # ragged: a long row
        ("1,2\n\n# note\n3,x\n", 4, "Fy = 'x' is not a number"),
        ("1,2\nnan,3\n", 2, "Fx = 'nan' is not finite"),
    ],
)
def test_read_forces_names_the_file_and_line_of_a_bad_row(tmp_path, text, line, what) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ProfileError, match=f"line {line}: ") as info:
        read_forces(path)
    msg = str(info.value)
    assert "bad.csv" in msg
    assert what in msg
    assert "Fx,Fy" in msg  # what a row must be
    assert "sequence" not in msg  # no numpy internals


def test_read_forces_refuses_no_samples_and_a_missing_file(tmp_path) -> None:
    empty = tmp_path / "empty.csv"
    empty.write_text("Fx,Fy\n", encoding="utf-8")
    with pytest.raises(ProfileError, match="no force samples"):
        read_forces(empty)
    with pytest.raises(ProfileError, match="cannot read forces from"):
        read_forces(tmp_path / "missing.csv")
