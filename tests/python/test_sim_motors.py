"""The robot's drives (strideplan.sim.motors): the clamp against the interval the motor law allows,
written out here from the drive's constants and checked by brute force, the saturation flags, the
recorded voltage, current and power, and the winding's first-order response to a constant
current."""

from __future__ import annotations

import math

import numpy as np
import pytest

from strideplan.errors import SimInputError, SupplyCurrentError
from strideplan.sim.motors import MotorBank
from strideplan.sim.robot import RobotSpec
from strideplan.supply import Drive, Supply

SPEC = RobotSpec.thesis()
LIMITS = np.array([*SPEC.front.torque_limits, *SPEC.rear.torque_limits])


def _drives(bank: MotorBank) -> list[Drive]:
    assert bank.supply is not None
    return [d for s in bank.supply for d in s.drives]


def _law_interval(d: Drive, u_bus: float, qd: float, tau_max: float) -> tuple[float, float]:
    """The motor law V = R i + k_e N qd, tau = N k_t i - b qd with |i| <= i_max, |V| <= U and
    |tau| <= tau_max, solved for the torque interval."""
    assert d.ke is not None
    emf = d.ke * d.gear_ratio * qd
    i_lo = max(-d.i_max, (-u_bus - emf) / d.resistance)
    i_hi = min(d.i_max, (u_bus - emf) / d.resistance)
    nkt = d.gear_ratio * d.kt
    lo = max(nkt * i_lo - d.friction * qd, -tau_max)
    hi = min(nkt * i_hi - d.friction * qd, tau_max)
    return lo, hi


def _feasible(d: Drive, u_bus: float, qd: float, tau_max: float, tau: np.ndarray) -> np.ndarray:
    assert d.ke is not None
    i = (tau + d.friction * qd) / (d.gear_ratio * d.kt)
    v = d.resistance * i + d.ke * d.gear_ratio * qd
    return (np.abs(i) <= d.i_max) & (np.abs(v) <= u_bus) & (np.abs(tau) <= tau_max)


def _with_friction(u_bus: float) -> tuple[Supply, Supply]:
    """The thesis's drives with a viscous drive friction, so ``b`` enters the interval."""
    out = []
    for leg in ("front", "rear"):
        s = Supply.thesis(leg, u_bus)
        out.append(
            Supply(
                u_bus,
                Drive(
                    s.shoulder.kt,
                    s.shoulder.resistance,
                    s.shoulder.gear_ratio,
                    s.shoulder.i_max,
                    friction=0.03,
                ),
                Drive(s.knee.kt, s.knee.resistance, s.knee.gear_ratio, s.knee.i_max, friction=0.2),
            )
        )
    return out[0], out[1]


@pytest.mark.parametrize("supply", ["thesis", "friction"])
@pytest.mark.parametrize("u_bus", [24.0, 48.0, 96.0])
def test_interval_is_the_motor_law(supply, u_bus):
    sup = (
        (Supply.thesis("front", u_bus), Supply.thesis("rear", u_bus))
        if supply == "thesis"
        else _with_friction(u_bus)
    )
    bank = MotorBank(SPEC, sup)
    drives = _drives(bank)
    rng = np.random.default_rng(int(u_bus))
    # Rates from rest past the no-load speed U / (k_e N) (about 144 rad/s direct at 48 V).
    for rates in [
        np.zeros(4),
        *rng.uniform(-200.0, 200.0, (30, 4)),
        *rng.uniform(-30, 30, (30, 4)),
    ]:
        lo, hi = bank.interval(rates)
        for k, d in enumerate(drives):
            e_lo, e_hi = _law_interval(d, u_bus, rates[k], LIMITS[k])
            assert lo[k] == pytest.approx(e_lo, rel=1e-12, abs=1e-9)
            assert hi[k] == pytest.approx(e_hi, rel=1e-12, abs=1e-9)
            if lo[k] <= hi[k]:
                # Brute force: every torque of a fine grid is feasible exactly inside [lo, hi].
                grid = np.linspace(-1.2 * LIMITS[k], 1.2 * LIMITS[k], 4001)
                ok = _feasible(d, u_bus, rates[k], LIMITS[k], grid)
                inside = (grid >= lo[k] - 1e-9) & (grid <= hi[k] + 1e-9)
                assert np.array_equal(ok, inside)


def test_at_rest_48_volts_limits_below_the_peak_torque():
    """The HT05001 at 48 V: at standstill the bus allows N k_t U / R, below the torque limits."""
    bank = MotorBank.thesis(SPEC, 48.0)
    lo, hi = bank.interval(np.zeros(4))
    kt, r = 0.334, 0.791
    expected = np.array([kt, 5.8 * kt, 5.8 * kt, 5.8 * kt]) * 48.0 / r
    np.testing.assert_allclose(hi, expected, rtol=1e-12)
    np.testing.assert_allclose(lo, -expected, rtol=1e-12)
    assert np.all(hi < LIMITS)


def test_clamp_saturation_and_records():
    u_bus = 48.0
    bank = MotorBank(SPEC, _with_friction(u_bus))
    drives = _drives(bank)
    rng = np.random.default_rng(1)
    seen_sat = seen_free = seen_empty = 0
    for _ in range(200):
        rates = rng.uniform(-60.0, 60.0, 4)
        cmd = rng.uniform(-1.3, 1.3, 4) * LIMITS
        lo, hi = bank.interval(rates)
        applied = bank.apply(cmd, rates)
        np.testing.assert_array_equal(bank.lo, lo)
        np.testing.assert_array_equal(bank.hi, hi)
        for k, d in enumerate(drives):
            e_lo, e_hi = _law_interval(d, u_bus, rates[k], LIMITS[k])
            outside = cmd[k] < e_lo or cmd[k] > e_hi
            assert bank.saturated[k] == outside
            if e_lo > e_hi:  # empty: the current limit's braking end
                seen_empty += 1
                assert applied[k] == (lo[k] if rates[k] > 0 else hi[k])
            elif outside:
                seen_sat += 1
                bound = e_lo if cmd[k] < e_lo else e_hi
                assert applied[k] == pytest.approx(bound, rel=1e-12, abs=1e-9)
            else:
                seen_free += 1
                assert applied[k] == cmd[k]
            assert d.ke is not None
            i = (applied[k] + d.friction * rates[k]) / (d.gear_ratio * d.kt)
            v = d.resistance * i + d.ke * d.gear_ratio * rates[k]
            assert bank.current[k] == pytest.approx(i, rel=1e-12, abs=1e-12)
            assert bank.voltage[k] == pytest.approx(v, rel=1e-12, abs=1e-12)
            if e_lo <= e_hi:  # the applied torque is one the drive can give
                assert abs(v) <= u_bus * (1 + 1e-12)
                assert abs(i) <= d.i_max * (1 + 1e-12)
        p = np.maximum(bank.voltage * bank.current, 0.0).sum()
        assert bank.power == pytest.approx(p, rel=1e-12)
    assert seen_sat > 50
    assert seen_free > 50
    assert seen_empty > 10


def test_unlimited_supply_only_clamps_to_the_torque_limits():
    bank = MotorBank.thesis(SPEC, math.inf)
    assert bank.supply is None
    for rates in (np.zeros(4), np.full(4, 300.0), np.array([-500.0, 80.0, 0.0, 40.0])):
        lo, hi = bank.interval(rates)
        np.testing.assert_array_equal(lo, -LIMITS)
        np.testing.assert_array_equal(hi, LIMITS)
        cmd = np.array([30.0, -140.0, 100.0, 0.5])
        applied = bank.apply(cmd, rates)
        np.testing.assert_array_equal(applied, np.clip(cmd, -LIMITS, LIMITS))
        np.testing.assert_array_equal(bank.saturated, [True, True, False, False])


def test_winding_follows_the_first_order_response():
    """A constant current I from ambient: T(t) = T_a + (I^2 R / H)(1 - exp(-t H / C)), the
    HT05001's C = 170.7 J/K, H = 4.802 W/K, R = 0.791 ohm (thesis 4.1, eq. 4.3)."""
    ambient = 25.0
    bank = MotorBank.thesis(SPEC, 48.0, ambient=ambient)
    c_th, h_th, r_w = 170.7, 4.802, 0.791
    current = np.array([40.0, 10.0, -25.0, 5.0])  # [A]
    torque = current * np.array([0.334, 0.334 * 5.8, 0.334 * 5.8, 0.334 * 5.8])
    energy = 0.0
    for n in range(1, 20001):
        bank.apply(torque, np.zeros(4))
        energy += (current**2 * r_w).sum() * 1e-3
        if n % 5000 == 0:
            t = n * 1e-3
            expected = ambient + current**2 * r_w / h_th * (1.0 - np.exp(-t * h_th / c_th))
            np.testing.assert_allclose(bank.current, current, rtol=1e-12)
            np.testing.assert_allclose(bank.temperature, expected, rtol=1e-9)
    assert bank.temperature[0] > ambient + 30.0  # 40 A for 20 s: a visible rise
    # At rest the power drawn is the Joule heating R i^2 (no back-EMF).
    assert bank.energy == pytest.approx(energy, rel=1e-9)


def test_bad_input():
    bank = MotorBank(SPEC)
    with pytest.raises(SimInputError, match="finite"):
        bank.apply([0.0, math.nan, 0.0, 0.0], np.zeros(4))
    with pytest.raises(SimInputError, match="finite"):
        bank.apply(np.zeros(4), [0.0, 0.0, math.inf, 0.0])
    with pytest.raises(SimInputError, match="four"):
        bank.apply(np.zeros(3), np.zeros(3))
    with pytest.raises(SimInputError, match="dt"):
        bank.apply(np.zeros(4), np.zeros(4), dt=-1e-3)
    with pytest.raises(SimInputError, match="ambient"):
        MotorBank(SPEC, ambient=math.nan)
    with pytest.raises(SimInputError, match="ambient"):
        MotorBank(SPEC, ambient=400.0)
    with pytest.raises(SimInputError, match="supply"):
        MotorBank(SPEC, (Supply.thesis("front"),))
    with pytest.raises(SimInputError, match="spec"):
        MotorBank("thesis")  # type: ignore[arg-type]
    strong = Supply(48.0, Drive(0.334, 0.791, 1.0, 200.0), Drive(0.334, 0.791, 5.8, 69.5))
    with pytest.raises(SupplyCurrentError):
        MotorBank(SPEC, (strong, Supply.thesis("rear")))
