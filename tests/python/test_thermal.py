"""Motor thermal model (thesis 4.1).

Cross-validated against: the thesis's numbers (gallop RMS 20.1 A / 318 W, 300 W test 39 s -> +41.6 C),
closed forms of eq. 4.2/4.3 (half-sine RMS, steady state, time to limit), a fit to a synthetic noisy
trace, brute-force stepping, and the C++ ThermalEstimator through the binding (1e-9).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from strideplan.errors import ThermalInputError
from strideplan.thermal import (
    CurrentProfile,
    MotorThermal,
    ThermalEstimator,
    gallop_current,
    half_sine_rms,
    thermal_torque_limits,
)

HT = MotorThermal.ht05001()


def test_gallop_rms_and_dissipation() -> None:
    g = gallop_current(69.5, 0.065, 0.390)
    assert g.rms() == pytest.approx(20.1, abs=0.1)
    assert g.rms() == pytest.approx(half_sine_rms(69.5, 0.065, 0.390), rel=1e-6)
    assert g.rms() == pytest.approx(69.5 * math.sqrt(0.065 / 0.780), rel=1e-6)
    assert g.mean_dissipation(0.791) == pytest.approx(318.0, rel=0.01)


def test_300w_test_reproduced() -> None:
    rise = HT.step_response(39.0, 300.0)[0] - HT.T_ambient
    assert rise == pytest.approx(41.6, abs=0.2)
    # the discrete solution at constant current equals eq. 4.3 exactly (to rounding)
    i = math.sqrt(300.0 / HT.R)
    T = HT.simulate(np.full(390, i), 0.1)
    assert T[-1] - HT.T_ambient == pytest.approx(rise, abs=1e-9)


def test_temperature_from_resistance_eq41() -> None:
    assert HT.temperature_from_resistance(HT.R) == pytest.approx(HT.T_ambient)
    r = HT.resistance_at(100.0)
    assert HT.temperature_from_resistance(r) == pytest.approx(100.0)
    assert HT.temperature_from_resistance(1.1 * 0.791, 0.791, 20.0) == pytest.approx(
        20.0 + 0.1 / 0.00393
    )


@pytest.mark.parametrize("duration", [300.0, 39.0])
def test_fit_recovers_C_and_H(duration: float) -> None:
    rng = np.random.default_rng(7)
    t = np.arange(0.0, duration + 1e-9, 0.75)  # LabView's 750 ms
    T = HT.step_response(t, 300.0) + rng.normal(0.0, 0.05, t.size)
    fit = MotorThermal.fit(t, T, 300.0, T0=HT.T_ambient)
    assert abs(fit.C / 170.7 - 1.0) < 0.01
    assert abs(fit.H / 4.802 - 1.0) < 0.01
    fit3 = MotorThermal.fit(t, T, 300.0, fit_T0=True)
    assert abs(fit3.C / 170.7 - 1.0) < 0.01
    assert abs(fit3.H / 4.802 - 1.0) < 0.01
    assert abs(fit3.T0 - 23.6) < 0.1


def test_five_minute_claim() -> None:
    """Thesis: gallop 'may be sustained for up to 5 min'. The model: the limit is never reached."""
    g = gallop_current()
    p = g.mean_dissipation(HT.R)
    # independent closed form: steady state of eq. 4.2 is T_amb + P/H
    steady = HT.T_ambient + p / HT.H
    assert steady == pytest.approx(89.9, abs=0.1)
    assert steady < 155.0
    assert math.isinf(HT.time_to_limit(p, 23.6))
    assert math.isinf(HT.time_to_limit_profile(g, 23.6, method="simulate"))
    assert math.isinf(HT.time_to_limit(p, 23.6, tempco=True))
    assert HT.ht05001().T_ambient + p / (HT.H - HT.alpha * p) == pytest.approx(113.3, abs=0.1)
    # the exact solution over an hour peaks at the steady state plus a sub-kelvin ripple
    _, T = HT.simulate_periodic(gallop_current(dt=1e-3), 3600.0)
    assert steady < T.max() < steady + 1.0
    # after 5 min the winding is within 0.05 K of steady state: nothing happens at 5 min
    assert HT.step_response(300.0, p)[0] == pytest.approx(steady, abs=0.05)
    # adiabatic bound and the power that would give exactly 5 min
    assert HT.C * (155.0 - 23.6) / p == pytest.approx(70.4, abs=0.1)
    p5 = (155.0 - 23.6) * HT.H / (-math.expm1(-300.0 / HT.tau))
    assert HT.time_to_limit(p5, 23.6) == pytest.approx(300.0, rel=1e-9)


def test_time_to_limit_closed_form_vs_stepping() -> None:
    p = 800.0
    t = HT.time_to_limit(p, 23.6)
    assert HT.step_response(t, p)[0] == pytest.approx(155.0, abs=1e-9)
    assert HT.time_to_limit(p, 160.0) == 0.0
    # exact periodic crossing == brute-force stepping
    g = gallop_current(dt=1e-3).scaled(1.5)
    tl = HT.time_to_limit_profile(g, 23.6, method="simulate")
    T = HT.simulate(np.tile(g.currents, math.ceil(1.2 * tl / g.duration)), g.dt)
    k = int(np.argmax(T >= 155.0))
    assert (k - 1) * g.dt <= tl <= k * g.dt
    # mean-dissipation estimate is close (ripple ~ 1 K) and slightly later
    assert HT.time_to_limit_profile(g, 23.6) == pytest.approx(tl, rel=0.05)


def test_thermal_limit_curve() -> None:
    i = np.array([10.0, HT.continuous_current() * 0.999, 40.0, 69.5, 100.0])
    t = HT.thermal_limit_curve(i)
    assert math.isinf(t[0])
    assert math.isinf(t[1])
    assert np.all(np.diff(t[2:]) < 0)
    for c, tt in zip(i[2:], t[2:], strict=True):
        assert HT.step_response(tt, c * c * HT.R)[0] == pytest.approx(155.0, abs=1e-9)


def test_torque_limits() -> None:
    # gallop: demagnetisation binds, 23.2 N m shoulder and 134.6 N m knee
    ts, tk = thermal_torque_limits(65 / 390, 300.0, 23.6)
    assert ts == pytest.approx(23.213)
    assert tk == pytest.approx(23.213 * 5.8)
    # long duty at high start temperature: thermal binds and lands exactly on the limit
    lim = HT.torque_limits(0.5, 60.0, 100.0)
    assert lim.limited_by == "thermal"
    assert lim.rms_current == pytest.approx(lim.peak_current * 0.5)
    assert HT.step_response(60.0, lim.power, 100.0)[0] == pytest.approx(155.0, abs=1e-9)
    ex = HT.torque_limits(0.5, 60.0, 100.0, method="simulate")
    assert ex.peak_current < lim.peak_current  # ripple costs a little
    assert ex.peak_current == pytest.approx(lim.peak_current, rel=0.01)
    sq = HT.torque_limits(0.5, 60.0, 100.0, shape="square")
    assert sq.rms_current == pytest.approx(lim.rms_current)
    assert HT.torque_limits(0.5, 60.0, 160.0).torque == 0.0


def test_cpp_estimator_matches_python() -> None:
    rng = np.random.default_rng(42)
    i = rng.uniform(-90.0, 90.0, 100_000)
    est = HT.estimator(1e-3)
    T_cpp = est.run(i)
    T_py = HT.simulate(i, 1e-3)[1:]
    np.testing.assert_allclose(T_cpp, T_py, rtol=0, atol=1e-9)
    # variable step
    dt = rng.uniform(1e-4, 5e-3, 20_000)
    est2 = ThermalEstimator(HT.C, HT.H, HT.R, HT.T_ambient, 1e-3)
    T2 = np.array([est2.update(c, d) for c, d in zip(i[:20_000], dt, strict=True)])
    np.testing.assert_allclose(T2, HT.simulate(i[:20_000], dt)[1:], rtol=0, atol=1e-9)
    est2.reset(80.0)
    assert est2.temperature == 80.0


@pytest.mark.parametrize(
    "call",
    [
        lambda: HT.simulate([1.0, float("nan")], 1e-3),
        lambda: HT.simulate([[1.0, 2.0]], 1e-3),
        lambda: HT.simulate([1.0, 2.0], -1e-3),
        lambda: HT.simulate([1.0, 2.0], [1e-3]),
        lambda: HT.step_response([1.0, -1.0], 10.0),
        lambda: HT.time_to_limit(float("inf")),
        lambda: HT.time_to_limit(-1.0),
        lambda: MotorThermal(C=-1.0),
        lambda: MotorThermal(H=float("nan")),
        lambda: MotorThermal(T_limit=10.0),
        lambda: CurrentProfile(np.array([]), 1e-3),
        lambda: gallop_current(contact=0.5, stride=0.39),
        lambda: MotorThermal.fit([0.0, 1.0, 2.0], [20.0, 21.0], 300.0),
        lambda: HT.torque_limits(1.5, 60.0),
        lambda: HT.torque_limits(0.5, 0.0),
        lambda: HT.torque_limits(0.5, 60.0, shape="triangle"),  # type: ignore[arg-type]
        lambda: HT.estimator(1e-3).update(float("nan")),
        lambda: HT.estimator(1e-3).update(1.0, -1.0),
        lambda: HT.estimator(1e-3).update(float("inf"), 1e-3),
        lambda: HT.estimator(1e-3).reset(float("nan")),
        lambda: ThermalEstimator(170.7, 4.802, 0.791, 23.6, 0.0),
        lambda: ThermalEstimator(float("nan"), 4.802, 0.791, 23.6, 1e-3),
    ],
)
def test_bad_input_raises(call: object) -> None:
    with pytest.raises(ThermalInputError):
        call()  # type: ignore[operator]


def test_estimator_error_leaves_state() -> None:
    est = HT.estimator(1e-3)
    est.update(50.0)
    before = est.temperature
    with pytest.raises(ThermalInputError):
        est.update(float("nan"))
    assert est.temperature == before


def test_plot_and_cli(tmp_path: object) -> None:
    import argparse
    from pathlib import Path

    from strideplan.cli import thermal as cli_thermal

    out = Path(str(tmp_path)) / "run.png"
    parser = argparse.ArgumentParser()
    cli_thermal.add_parser(parser.add_subparsers())
    args = parser.parse_args(["thermal", "--plot", str(out), "--duration", "60"])
    assert cli_thermal.run(args) == 0
    assert out.stat().st_size > 1000
    svg = Path(str(tmp_path)) / "run.svg"
    args = parser.parse_args(["thermal", "--plot", str(svg), "--duration", "20", "--peak", "120"])
    assert cli_thermal.run(args) == 0
    assert svg.read_text().lstrip().startswith("<?xml")
    assert cli_thermal.run(parser.parse_args(["thermal", "--stride", "-1"])) == 2


def test_steady_temperature_is_where_the_simulation_settles() -> None:
    # The closed form against eq. 4.2 stepped exactly for 20 time constants of the gallop, with
    # and without the copper coefficient: the last stride's mean temperature.
    g = gallop_current(dt=1e-3)
    n = round(20 * HT.tau / (g.currents.size * g.dt))
    run = np.tile(g.currents, n)
    for tempco, want in ((True, 113.3), (False, 89.9)):
        temps = HT.simulate(run, g.dt, tempco=tempco)
        settled = float(np.mean(temps[-g.currents.size :]))
        steady = HT.steady_temperature(g, tempco=tempco)
        assert steady == pytest.approx(settled, abs=0.05)
        assert steady == pytest.approx(want, abs=0.05)
    # A dissipation that grows with temperature faster than H removes it: no steady state.
    with pytest.raises(ThermalInputError, match="runaway"):
        HT.steady_temperature(g.scaled(2.0))
