"""Supply (bus voltage, back-EMF) limits: the model's closed forms, the version-2 table, the
planner against the Python envelope test, the required bus voltage, MuJoCo's back-EMF actuators,
and bad input (docs/supply.md)."""

from __future__ import annotations

import json
import math

import mujoco  # a test dependency: a missing engine must fail the suite, never skip it
import numpy as np
import pytest
from reference import table as ref

import strideplan as sp
from strideplan import _core
from strideplan import supply as supply_mod
from strideplan.cli import main
from strideplan.cli.validate import stride_demand
from strideplan.envelope import sdfe_points
from strideplan.errors import (
    HeightOutOfRangeError,
    SupplyCurrentError,
    SupplyInputError,
    TableNoJointRatesError,
    TableShapeError,
    TableVersionError,
)
from strideplan.mujoco_model import validate_in_mujoco
from strideplan.planner import Planner
from strideplan.supply import Drive, Supply, joint_rates, required_bus_voltage, torque_interval
from strideplan.tabulate import Table, shipped_table, tabulate
from strideplan.thermal import MotorThermal

assert mujoco.__version__

LEG = sp.Leg.front()
HEIGHTS = (0.40, 0.425, 0.45)


@pytest.fixture(scope="module")
def table2() -> Table:
    return tabulate(LEG, HEIGHTS, (0.0, 15.0), np.linspace(-0.30, 0.30, 50), format_version=2)


@pytest.fixture(scope="module")
def table1() -> Table:
    return tabulate(LEG, HEIGHTS, (0.0, 15.0), np.linspace(-0.30, 0.30, 50))


def _demand(table: Table, h: float, v: float, s: int, peak: float) -> np.ndarray:
    c = (table.x.size - s) // 2
    return stride_demand(LEG, table.x[c : c + s], h, v, peak=peak)


# ----------------------------------------------------------------------------- the model
def test_thesis_supply_reuses_the_thermal_constants():
    sup = Supply.thesis("front", 48.0)
    m = MotorThermal.ht05001()
    assert (sup.shoulder.kt, sup.shoulder.resistance, sup.shoulder.i_max) == (m.kt, m.R, 69.5)
    assert sup.shoulder.gear_ratio == 1.0
    assert sup.knee.gear_ratio == 5.8
    assert sup.shoulder.ke == sup.shoulder.kt  # SI: back-EMF constant = torque constant
    assert Supply.thesis("rear").shoulder.gear_ratio == 5.8


def test_closed_forms_of_the_interval():
    lim = LEG.torque_limits
    sup = Supply.thesis("front", 48.0)
    # At rest the interval is |tau| <= min(tau_max, N kt i_max, N kt V / R): 48 V drive 60.7 A
    # into 0.791 ohm, so the shoulder gets 0.334 * 48 / 0.791 = 20.27 N m, less than 23.2.
    lo, hi = torque_interval(sup, np.zeros(2), lim, table_limits=lim)
    av = 0.334 * 48.0 / 0.791
    assert hi[0] == pytest.approx(av, rel=1e-12)
    assert lo[0] == -hi[0]
    assert hi[1] == pytest.approx(5.8 * av, rel=1e-12)
    # At rest with V_bus >= R tau_max / (N kt) (55 V) the supply changes nothing.
    lo, hi = torque_interval(sup.with_voltage(56.0), np.zeros(2), lim, table_limits=lim)
    assert np.array_equal(hi, np.array(lim))
    assert np.array_equal(lo, -np.array(lim))
    # At a motor speed V_bus / k_e the motoring torque is zero; braking keeps the current limit.
    w = np.array([48.0 / 0.334, 48.0 / 0.334 / 5.8])
    lo, hi = torque_interval(sup, w, lim, table_limits=lim)
    assert np.all(np.abs(hi) < 1e-12 * np.array(lim)), hi
    assert lo == pytest.approx(-np.array(lim), rel=0)
    # Beyond it motoring needs negative... the interval lies below zero: only braking is left.
    lo, hi = torque_interval(sup, 1.5 * w, lim, table_limits=lim)
    assert np.all(hi < 0)
    # V_bus -> inf leaves the torque and current limits only.
    lo, hi = torque_interval(sup.with_voltage(1e12), 1e3 * w, lim, table_limits=lim)
    assert np.array_equal(hi, np.array(lim))
    assert np.array_equal(lo, -np.array(lim))


def test_friction_shifts_the_interval_by_b_qd():
    lim = LEG.torque_limits
    base = Supply.thesis("front", 1e9)
    fr = Supply(1e9, Drive(0.334, 0.791, 1.0, 60.0, friction=0.1), base.knee)
    lo, hi = torque_interval(fr, np.array([10.0, 0.0]), lim, table_limits=lim)
    ic = 0.334 * 60.0
    assert hi[0] == pytest.approx(ic - 1.0, rel=1e-12)
    assert lo[0] == pytest.approx(-ic - 1.0)


def test_the_core_interval_is_the_reference_interval():
    """``torque_interval`` (the C++ ``detail::drive_interval``) against the numpy expressions of
    docs/supply.md on the constants of ``Supply.bounds``, bit for bit, over rates spanning
    braking, rest, motoring and beyond the no-load speed, with thermal limits below the peak."""
    lim = LEG.torque_limits
    rng = np.random.default_rng(2)
    rates = rng.uniform(-300.0, 300.0, (64, 3, 2))
    rates[0, 0] = 0.0
    for sup in (
        Supply.thesis("front", 48.0),
        Supply(30.0, Drive(0.3, 0.8, 2.0, 30.0, friction=0.05), Supply.thesis().knee),
    ):
        for limits in (lim, (0.6 * lim[0], 0.8 * lim[1])):
            lo, hi = torque_interval(sup, rates, limits, table_limits=lim)
            lo_ref, hi_ref = ref.torque_interval(sup.bounds(lim), rates, limits)
            assert lo.shape == hi.shape == rates.shape
            assert lo.tobytes() == lo_ref.tobytes()
            assert hi.tobytes() == hi_ref.tobytes()
            assert np.any(lo > hi)  # beyond the no-load speed: empty intervals
            assert np.any(hi == limits[0])


def test_the_core_joint_rates_are_the_reference_rates(table1, table2):
    """``supply.joint_rates`` and ``Planner.joint_rates`` (the C++ core's blend of the rates per
    unit speed) against the numpy blend, bit for bit, on and between rows; a version-1 table has
    none."""
    pl = Planner(table2)
    for h in (float(table2.heights[0]), 0.4123, 0.425, 0.4431):
        for v in (0.5, 3.7, 12.0):
            want = ref.joint_rates(table2, h, v)
            assert joint_rates(table2, h, v).tobytes() == want.tobytes()
            assert pl.joint_rates(height=h, velocity=v).tobytes() == want.tobytes()
    with pytest.raises(HeightOutOfRangeError):
        pl.joint_rates(height=0.1, velocity=1.0)
    with pytest.raises(TableNoJointRatesError):
        joint_rates(table1, 0.45, 1.0)
    with pytest.raises(TableNoJointRatesError):
        Planner(table1).joint_rates(height=0.45, velocity=1.0)


# ----------------------------------------------------------------------------- table v2
def test_version_2_table_round_trips_in_both_readers(table1, table2):
    data = table2.to_bytes()
    assert int.from_bytes(data[8:12], "little") == 2
    back = Table.from_bytes(data)
    assert back.format_version == 2
    assert np.array_equal(back.coeffs, table2.coeffs)
    status, core = _core.load_table_from_memory(data)
    assert status == _core.Status.Ok
    assert core.format_version == 2
    assert core.has_joint_rates
    assert np.array_equal(np.asarray(core.coeffs), table2.coeffs)
    # Version 2's first 32 coefficients are version 1's, bit for bit.
    assert np.array_equal(table2.coeffs[..., :32], table1.coeffs)
    assert table1.format_version == 1
    status, core1 = _core.load_table_from_memory(table1.to_bytes())
    assert status == _core.Status.Ok
    assert core1.format_version == 1


def test_version_2_rates_are_the_kinematic_derivative(table2):
    # Joint rates per unit forward speed = du/dx of the inverse kinematics (the shoulder moves
    # +x at v): central differences of the joint angles, an independent computation.
    h = 0.425
    x = table2.x
    ok = table2.valid[1]
    eps = 1e-6
    up = sdfe_points(LEG, x + eps, h)["u"]
    dn = sdfe_points(LEG, x - eps, h)["u"]
    fd = (up - dn) / (2 * eps)
    g = table2.coeffs[1][:, 32:34]
    inner = ok & np.roll(ok, 1) & np.roll(ok, -1)
    assert inner.sum() > 20
    assert np.allclose(g[inner], fd[inner], rtol=1e-6, atol=1e-6)
    assert np.all(g[~ok] == 0)


def test_readers_agree_on_bad_version_and_size(table2):
    data = bytearray(table2.to_bytes())

    def fix_crc(b: bytearray) -> bytes:
        import zlib

        n = int.from_bytes(b[16:24], "little")
        b[n - 8 : n - 4] = (zlib.crc32(bytes(b[: n - 8])) & 0xFFFFFFFF).to_bytes(4, "little")
        return bytes(b)

    v3 = bytearray(data)
    v3[8:12] = (3).to_bytes(4, "little")
    with pytest.raises(TableVersionError):
        Table.from_bytes(fix_crc(v3))
    assert _core.load_table_from_memory(fix_crc(v3))[0] == _core.Status.ErrorTableVersion
    # A version-2 header over version-1 sized cells (NC = 32): shape, in both readers.
    nc = bytearray(data)
    nc[32:36] = (32).to_bytes(4, "little")
    with pytest.raises(TableShapeError):
        Table.from_bytes(fix_crc(nc))
    assert _core.load_table_from_memory(fix_crc(nc))[0] == _core.Status.ErrorTableShape


# ----------------------------------------------------------------------------- hot windings
@pytest.mark.parametrize("temp", [-50.0, 20.0, 89.9, 155.0])
def test_hot_winding_resistance_follows_copper(temp):
    # R(T) = R0 (1 + alpha (T - T0)), alpha 0.00393 /K, R0 = 0.791 ohm at T0 = 23.6 C: written
    # out here, and bit for bit the thermal model's eq. 4.1 (MotorThermal.resistance_at).
    cold = Supply.thesis("front", 48.0)
    hot = Supply.thesis("front", 48.0, winding_temperature=temp)
    want = 0.791 * (1.0 + 0.00393 * (temp - 23.6))
    assert hot.shoulder.resistance == pytest.approx(want, rel=1e-15)
    assert hot.knee.resistance == MotorThermal.ht05001_knee().resistance_at(temp)
    # Only the resistances change.
    for a, b in zip(cold.drives, hot.drives, strict=True):
        assert (a.kt, a.ke, a.gear_ratio, a.i_max, a.friction) == (
            b.kt,
            b.ke,
            b.gear_ratio,
            b.i_max,
            b.friction,
        )
    assert hot.bus_voltage == cold.bus_voltage
    # Each winding its own temperature; linear: the midpoint temperature, the mean resistance.
    two = cold.at_winding_temperature(temp, 60.0)
    assert two.shoulder.resistance == hot.shoulder.resistance
    mid = cold.at_winding_temperature(0.5 * (temp + 60.0))
    assert mid.knee.resistance == pytest.approx(
        0.5 * (two.shoulder.resistance + two.knee.resistance), rel=1e-14
    )


def test_hot_winding_constants_are_the_thermal_models():
    m = MotorThermal.ht05001()
    assert supply_mod.COPPER_ALPHA == m.alpha == 0.00393
    assert supply_mod.REFERENCE_TEMPERATURE == m.T_ambient == 23.6
    assert supply_mod.WINDING_TEMPERATURE_MAX == m.T_limit == 155.0
    assert Supply.thesis("front", 48.0, winding_temperature=155.0).shoulder.resistance == (
        pytest.approx(1.1995, abs=1e-4)
    )
    # At the reference temperature: the cold supply, bit for bit (and the default).
    assert Supply.thesis("rear", 48.0, winding_temperature=23.6) == Supply.thesis("rear", 48.0)


def test_hot_winding_narrows_the_stall_interval():
    # At qd = 0 the interval is |tau| <= min(tau_max, N kt i_max, N kt V_bus / R(T)): at 48 V the
    # shoulder's av = 0.334 x 48 / R(T), 20.27 N m cold, 13.37 N m at 155 C.
    lim = (23.2, 134.56)
    for temp in (23.6, 100.0, 155.0):
        sup = Supply.thesis("front", 48.0, winding_temperature=temp)
        lo, hi = torque_interval(sup, np.zeros(2), lim, table_limits=lim)
        r = MotorThermal.ht05001().resistance_at(temp)
        assert hi[0] == pytest.approx(min(23.2, 0.334 * 48.0 / r), rel=1e-12)
        assert hi[1] == pytest.approx(min(134.56, 5.8 * 0.334 * 48.0 / r), rel=1e-12)
        assert lo[0] == -hi[0]
    assert hi[0] == pytest.approx(13.37, abs=0.01)


@pytest.mark.parametrize(
    ("temp", "alpha"),
    [(155.1, 0.00393), (-50.1, 0.00393), (math.nan, 0.00393), ("hot", 0.00393), (20.0, -1e-3)],
)
def test_hot_winding_bad_input(temp, alpha):
    with pytest.raises(SupplyInputError):
        Supply.thesis("front", 48.0).at_winding_temperature(temp, alpha=alpha)


def test_hot_winding_interval_within_the_cold_below_no_load_speed():
    # hi = min(ic, (N kt / R)(V - N ke qd)), lo = max(-ic, -(N kt / R)(V + N ke qd)) (b = 0):
    # below the no-load speed (N ke |qd| < V) a larger R narrows both ends; above it the
    # back-EMF's own current is smaller through the larger R, so that end widens.
    lim = (23.2, 134.56)
    cold = Supply.thesis("front", 48.0)
    hot = cold.at_winding_temperature(155.0)
    w0 = 48.0 / (0.334 * np.array([1.0, 5.8]))  # no-load joint rates [rad/s]
    frac = np.linspace(-0.999, 0.999, 41)[:, None]
    lo_c, hi_c = torque_interval(cold, frac * w0, lim, table_limits=lim)
    lo_h, hi_h = torque_interval(hot, frac * w0, lim, table_limits=lim)
    assert np.all(hi_h <= hi_c)
    assert np.all(lo_h >= lo_c)
    assert np.any(hi_h < hi_c)
    fast = np.array([[1.5, 1.5]]) * w0
    lo_c, hi_c = torque_interval(cold, fast, lim, table_limits=lim)
    lo_h, hi_h = torque_interval(hot, fast, lim, table_limits=lim)
    assert np.all(hi_h > hi_c)


def test_study_voltage_winding_temp_cli(capsys, tmp_path):
    # The hot windings need more volts at every speed; a temperature above class F: exit 2.
    out = {}
    for temp in ("20", "155"):
        code = main(
            [
                "study",
                "voltage",
                "--speeds",
                "2,3",
                "--winding-temp",
                temp,
                "--json",
                "--out",
                str(tmp_path),
            ]
        )
        assert code == 0
        out[temp] = json.loads(capsys.readouterr().out)
        assert out[temp]["winding_temperature"] == float(temp)
    v20 = [r["v_required"] for r in out["20"]["rows"]]
    v155 = [r["v_required"] for r in out["155"]["rows"]]
    assert all(b > a for a, b in zip(v20, v155, strict=True))
    assert main(["study", "voltage", "--winding-temp", "155.5", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "--winding-temp must lie in -50 to 155 C" in err


def test_study_top_speed_winding_temp_cli(capsys):
    # One supply column per temperature ('gallop': the thermal model's steady 113.3 C); hotter
    # windings, never a higher top speed, and 155 C lower than 20 C.
    code = main(
        ["study", "top-speed", "--step", "0.5", "--winding-temp", "20,gallop,155", "--json"]
    )
    assert code == 0
    row = json.loads(capsys.readouterr().out)["rows"][0]
    v = [row[f"planner_supply_48V_{t}C"] for t in ("20.0", "113.3", "155.0")]
    assert v[0] >= v[1] >= v[2]
    assert v[2] < v[0] - 0.5
    assert main(["study", "top-speed", "--winding-temp", "20,warm"]) == 2
    assert "'gallop'" in capsys.readouterr().err


# ----------------------------------------------------------------------------- the planner
@pytest.mark.parametrize("temp", [None, -50.0, 155.0])
def test_v_bus_to_infinity_is_the_planner_without_supply(table2, temp):
    # Any winding temperature: at V_bus = 1e12 the plans are today's, bit for bit.
    plain = Planner(table2, max_samples=20)
    inf = Planner(
        table2, max_samples=20, supply=Supply.thesis("front", 1e12, winding_temperature=temp)
    )
    for h, v, s, peak in ((0.45, 6.0, 13, 800.0), (0.4123, 11.0, 11, 600.0), (0.40, 2.0, 17, 500)):
        f = _demand(table2, h, v, s, peak)
        a = plain.plan(f, height=h, velocity=v, capability=True)
        b = inf.plan(f, height=h, velocity=v, capability=True)
        assert a.feasible == b.feasible
        assert a.touchdown == b.touchdown
        assert np.array_equal(a.capability, b.capability)
        if a.feasible:
            assert np.array_equal(a.torques, b.torques)
            assert np.array_equal(a.margins, b.margins)
            assert a.binding == b.binding
            assert a.effort == b.effort
            assert np.array_equal(a.constraints().b, b.constraints().b)


def test_planner_decides_as_the_python_envelope(table2):
    # The C++ capability matrix with a 48 V supply against Python's sdfe_contains with the
    # supply's interval, entry by entry (on a row and between rows), at high speed.
    sup = Supply.thesis("front", 48.0)
    pl = Planner(table2, max_samples=20, supply=sup)
    for h, v in ((0.45, 9.0), (0.4123, 12.0)):
        f = _demand(table2, h, v, 13, 700.0)
        plan = pl.plan(f, height=h, velocity=v, capability=True)
        R = plan.capability
        checked = 0
        for i in range(table2.n_positions):
            _c, ok = table2.cells(h)
            if not ok[i]:
                assert not R[i].any()
                continue
            env = table2.envelope(h, i, v, supply=sup)
            inside = env.contains(f)
            margin, _ = env.margin(f)
            sure = np.abs(margin) > 1e-6
            assert np.array_equal(R[i][sure], inside[sure])
            checked += int(sure.sum())
        assert checked > 100


# A stride the plain planner accepts at 10 m/s and the 48 V planner rejects (it needs 57.8 V).
REJECTED = (0.40, 10.0, 13, 700.0)
# A stride the 48 V planner accepts at 12 m/s (it needs 46.9 V).
ACCEPTED = (0.45, 12.0, 13, 700.0)


def test_supply_limit_rejects_what_the_plain_planner_accepts(table2):
    h, v, s, peak = REJECTED
    f = _demand(table2, h, v, s, peak)
    plain = Planner(table2, max_samples=20).plan(f, height=h, velocity=v)
    assert plain.feasible
    need = plain.required_bus_voltage(Supply.thesis("front"))
    assert need > 48.0
    limited = Planner(table2, max_samples=20, supply=Supply.thesis("front", 48.0))
    assert not limited.plan(f, height=h, velocity=v).feasible
    # With the bus it needs, the supply-limited planner finds that stride again.
    enough = Planner(table2, max_samples=20, supply=Supply.thesis("front", need * (1 + 1e-9)))
    again = enough.plan(f, height=h, velocity=v)
    assert again.feasible
    assert again.touchdown == plain.touchdown


def test_required_bus_voltage_is_the_threshold(table2):
    h, v, s, peak = ACCEPTED
    f = _demand(table2, h, v, s, peak)
    sup = Supply.thesis("front", 48.0)
    plan = Planner(table2, max_samples=20, supply=sup).plan(f, height=h, velocity=v)
    assert plan.feasible
    need = plan.required_bus_voltage()
    assert 0 < need <= 48.0
    # Just above it the same stride stays feasible (same choice: lowering V only removes
    # touchdowns); just below it that touchdown fails.
    above = Planner(table2, max_samples=20, supply=sup.with_voltage(need * (1 + 1e-9)))
    a = above.plan(f, height=h, velocity=v, capability=True)
    assert a.feasible
    assert a.touchdown == plan.touchdown
    below = Planner(table2, max_samples=20, supply=sup.with_voltage(need * (1 - 1e-6)))
    b = below.plan(f, height=h, velocity=v, capability=True)
    k = plan.touchdown
    assert not all(b.capability[k + j, j] for j in range(len(f)))
    # The closed form: max |R i + k_e N qd| of the plan's torques and rates.
    rates = plan.joint_rates()
    volts = [
        d.resistance * plan.torques[:, a] / (d.gear_ratio * d.kt)
        + d.kt * d.gear_ratio * rates[:, a]
        for a, d in enumerate(sup.drives)
    ]
    assert need == pytest.approx(np.abs(volts).max(), rel=1e-12)


def test_thermal_budget_and_supply_combine(table2):
    h, v = 0.45, 8.0
    f = _demand(table2, h, v, 13, 700.0)
    sup = Supply.thesis("front", 1e12)
    both = Planner(table2, max_samples=20, limits=(15.0, 90.0), supply=sup)
    thermal = Planner(table2, max_samples=20, limits=(15.0, 90.0))
    a = both.plan(f, height=h, velocity=v, capability=True)
    b = thermal.plan(f, height=h, velocity=v, capability=True)
    assert np.array_equal(a.capability, b.capability)
    env = table2.envelope(h, 20, v, supply=sup, limits=(15.0, 90.0))
    assert np.array_equal(env.interval[1], [15.0, 90.0])


# ----------------------------------------------------------------------------- MuJoCo
def test_mujoco_back_emf_reproduces_a_supply_feasible_stride(table2):
    h, v, s, peak = ACCEPTED
    f = _demand(table2, h, v, s, peak)
    sup = Supply.thesis("front", 48.0)
    plan = Planner(table2, max_samples=20, supply=sup).plan(f, height=h, velocity=v)
    assert plan.feasible
    val = validate_in_mujoco(LEG, plan, f, h, v, supply=sup, timestep=2e-5)
    assert val.max_error_pct < 1.0, val.table()
    assert val.voltages is not None
    assert val.max_voltage <= 48.0
    # The planner's own required voltage is what MuJoCo needed (its joint rates, to ~1e-3).
    assert val.max_voltage == pytest.approx(plan.required_bus_voltage(), rel=2e-2)


def test_mujoco_back_emf_cannot_make_a_stride_the_supply_rejects(table2):
    h, v, s, peak = REJECTED
    f = _demand(table2, h, v, s, peak)
    plain = Planner(table2, max_samples=20).plan(f, height=h, velocity=v)
    assert plain.feasible
    sup = Supply.thesis("front", 48.0)
    assert not Planner(table2, max_samples=20, supply=sup).plan(f, height=h, velocity=v).feasible
    val = validate_in_mujoco(LEG, plain, f, h, v, supply=sup, timestep=2e-5)
    assert val.max_voltage > 48.0
    # MuJoCo clamps the control at V_bus: the planned body force is not reproduced.
    assert val.max_error_pct > 1.0


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kw",
    [
        {"kt": math.nan},
        {"kt": 0.0},
        {"resistance": -1.0},
        {"gear_ratio": math.inf},
        {"i_max": 0.0},
        {"ke": math.nan},
        {"friction": -0.1},
    ],
)
def test_bad_drive_parameters_raise(kw):
    base = {"kt": 0.334, "resistance": 0.791, "gear_ratio": 1.0, "i_max": 69.5}
    with pytest.raises(SupplyInputError):
        Drive(**{**base, **kw})


def test_bad_supply_raises_and_the_core_returns_its_status(table2):
    with pytest.raises(SupplyInputError):
        Supply(0.0, *Supply.thesis().drives)
    with pytest.raises(SupplyInputError):
        Supply(math.nan, *Supply.thesis().drives)
    _status, core = _core.load_table_from_memory(table2.to_bytes())
    pl = _core.Planner(core, _core.Capacity(core.n_positions, 8))
    good = Supply.thesis().to_core()
    bad = Supply.thesis().to_core()
    bad.knee.resistance = math.nan
    assert pl.set_supply(bad) == _core.Status.ErrorSupplyInvalid
    assert not pl.has_supply
    bad = Supply.thesis().to_core()
    bad.shoulder.i_max = 100.0  # 33.4 N m > 23.2 N m
    assert pl.set_supply(bad) == _core.Status.ErrorSupplyCurrent
    assert not pl.has_supply
    assert pl.set_supply(good) == _core.Status.Ok
    assert pl.has_supply
    # A rejected supply leaves the one in use unchanged.
    assert pl.set_supply(bad) == _core.Status.ErrorSupplyCurrent
    assert pl.has_supply


def test_current_limit_above_the_torque_limit_is_an_error(table2):
    sup = Supply(48.0, Drive(0.334, 0.791, 1.0, 100.0), Supply.thesis().knee)
    with pytest.raises(SupplyCurrentError, match="current limit"):
        Planner(table2, supply=sup)
    with pytest.raises(SupplyCurrentError):
        table2.envelope(0.45, 20, 5.0, supply=sup)


def test_version_1_table_has_no_supply_limit():
    with pytest.raises(TableNoJointRatesError, match="version 2"):
        Planner(shipped_table("front"), supply=Supply.thesis())
    t = sp.load_table(shipped_table("front"))
    with pytest.raises(TableNoJointRatesError):
        t.envelope(0.45, 20, 5.0, supply=Supply.thesis())
    with pytest.raises(SupplyInputError):
        required_bus_voltage(Supply.thesis(), np.zeros((3, 2)), np.zeros((2, 2)))


# ----------------------------------------------------------------------------- the study
def test_voltage_study_rows_agree_with_the_supply_limited_planner(table2, tmp_path):
    from strideplan.voltage import voltage_study

    st = voltage_study(
        LEG,
        (2.0, 4.0, 5.0, 5.5),
        table=table2,
        figure_path=tmp_path / "v.png",
        csv_path=tmp_path / "v.csv",
    )
    need = st.column("v_required")
    assert np.all(np.diff(need) > 0)  # the knee's back-EMF grows with speed
    for r in st.rows:
        assert r["v_required"] == max(r["v_shoulder"], r["v_knee"])
        if r["v_required"] <= 48.0:  # the unlimited planner's stride fits: something fits
            assert r["feasible_at_bus"]
    assert not st.rows[-1]["feasible_at_bus"]  # 5.5 m/s needs more than 48 V
    assert (tmp_path / "v.png").stat().st_size > 0
    assert (tmp_path / "v.csv").read_text().startswith("velocity,")
    assert repr(st).startswith("VoltageStudy(rows=<4 items>, bus_voltage=48")  # not the rows
    # The figure's title names the windings' temperature (the reference one when none is given).
    import dataclasses

    from strideplan.plot.supply import _title

    assert "windings at 23.6 C" in _title(st)
    assert "windings at 113.3 C" in _title(dataclasses.replace(st, winding_temperature=113.3))


def test_study_voltage_cli(tmp_path, capsys):
    from strideplan.__main__ import main

    assert main(["study", "voltage", "--speeds", "2", "5", "--out", str(tmp_path)]) == 0
    assert "required bus voltage" in capsys.readouterr().out
    assert (tmp_path / "voltage_study.csv").is_file()
    assert main(["study", "voltage", "--bus-voltage", "-1", "--out", str(tmp_path)]) == 2
    assert "--bus-voltage" in capsys.readouterr().err
    assert main(["study", "height", "--bus-voltage", "40", "--out", str(tmp_path)]) == 2


def test_tabulate_cli_writes_version_2(tmp_path):
    from strideplan.__main__ import main

    out = tmp_path / "t.sptable"
    args = ["tabulate", "--heights", "0.45", "--velocities", "0,5", "--x=-0.1,0.1,5"]
    assert main([*args, "--format-version", "2", "-o", str(out), "--no-progress"]) == 0
    assert sp.load_table(out).format_version == 2
    assert main([*args, "-o", str(out), "--force", "--no-progress"]) == 0
    assert sp.load_table(out).format_version == 1
