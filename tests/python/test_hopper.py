# One-legged hopper (strideplan.hopper), thesis 2.1.2: cross-validated against the thesis's
# qualitative claims (figs. 2-5 to 2-8: the spring leg's apex is disturbed less by body forces and by
# a velocity change, the damper's apex height less by a mass change; negative x forces raise the
# apex, negative y forces lower it), against closed forms (periodic orbit, ballistic energy), and
# against the model's constraints (foot forces start and end at zero and only push).
from __future__ import annotations

import math

import numpy as np
import pytest

from strideplan import errors
from strideplan.hopper import (
    DISTURBANCES,
    HopperError,
    HopperStudy,
    design_hopper,
    hopper_study,
    plot_hopper_study,
    simulate_hop,
)

PERIODIC_TOL = 1e-6  # m and m/s


@pytest.fixture(scope="module")
def studies() -> dict[str, HopperStudy]:
    return {kind: hopper_study(kind) for kind in DISTURBANCES}  # type: ignore[arg-type]


def test_nominal_design_parameters() -> None:
    d = design_hopper()
    assert d.mass == 20.0
    assert d.touchdown_angle == pytest.approx(math.radians(30.0))
    assert d.apex_height == 1.0
    assert d.speed == 3.0
    assert d.stiffness == pytest.approx(1550.43, abs=0.01)
    assert d.damping == pytest.approx(2.0 * math.sqrt(d.stiffness * d.mass))
    assert d.stance_time == pytest.approx(0.3841, abs=1e-4)
    assert d.max_compression < 0.4 * d.leg_length


@pytest.mark.parametrize("impedance", ["spring", "damper"])
def test_undisturbed_hop_is_a_periodic_orbit(impedance: str) -> None:
    d = design_hopper()
    hop = simulate_hop(impedance, design=d)  # type: ignore[arg-type]
    assert hop.apex_out[0] == pytest.approx(d.apex_height, abs=PERIODIC_TOL)
    assert hop.apex_out[1] == pytest.approx(d.speed, abs=PERIODIC_TOL)
    # symmetric stance: lift-off mirrors touchdown
    st = np.flatnonzero(hop.in_stance)
    v_td, v_lo = hop.velocity[st[0]], hop.velocity[st[-1]]
    assert v_lo[1] == pytest.approx(-v_td[1], abs=PERIODIC_TOL)
    assert hop.stance_time == pytest.approx(d.stance_time, abs=1e-9)
    # and the next hop repeats it again (apex-to-apex map at its fixed point)
    assert hop.position[-1, 1] == pytest.approx(d.apex_height, abs=PERIODIC_TOL)


def test_damper_reproduces_the_spring_force_profile_on_the_nominal_stride() -> None:
    d = design_hopper()
    spring = simulate_hop("spring", design=d)
    damper = simulate_hop("damper", design=d)
    st = spring.in_stance
    np.testing.assert_allclose(damper.t, spring.t, atol=1e-9)
    np.testing.assert_allclose(
        damper.foot_force[st], spring.foot_force[st], atol=1e-6 * d.peak_force
    )
    np.testing.assert_allclose(
        d.nominal_force(spring.t[st] - spring.touchdown_time),
        spring.leg_force[st],
        atol=1e-6 * d.peak_force,
    )


def test_spring_is_disturbed_less_by_body_forces(studies: dict[str, HopperStudy]) -> None:
    for kind in ("horizontal_force", "vertical_force"):
        r = studies[kind]
        assert r.max_deviation("spring") < 0.8 * r.max_deviation("damper"), kind
    # "forces in the negative x direction tended to result in higher apex states while forces in
    # the negative y direction tended to lower the apex"
    for imp in ("spring", "damper"):
        hx = getattr(studies["horizontal_force"], f"{imp}_height")
        hy = getattr(studies["vertical_force"], f"{imp}_height")
        neg_x = studies["horizontal_force"].magnitudes < 0
        neg_y = studies["vertical_force"].magnitudes < 0
        assert np.all(hx[neg_x] > 0), imp
        assert np.all(hy[neg_y] < 0), imp


def test_spring_is_disturbed_less_by_a_velocity_change(studies: dict[str, HopperStudy]) -> None:
    r = studies["velocity"]
    assert r.max_deviation("spring") < 0.8 * r.max_deviation("damper")
    assert r.max_deviation("spring", "speed") < r.max_deviation("damper", "speed")


def test_damper_apex_height_varies_less_under_a_mass_change(
    studies: dict[str, HopperStudy],
) -> None:
    r = studies["mass"]
    assert r.max_deviation("damper") < 0.95 * r.max_deviation("spring")
    # the thesis's mechanism: the damper's fixed-frequency command keeps its contact time nearly
    # constant, while the heavier body stretches the spring's stance
    assert np.ptp(r.damper_stance_time) < 0.5 * np.ptp(r.spring_stance_time)
    assert np.all(np.diff(r.spring_stance_time) > 0)


def test_zero_disturbance_gives_zero_deviation(studies: dict[str, HopperStudy]) -> None:
    for r in studies.values():
        zero = r.magnitudes == 0
        for arr in (r.spring_height, r.damper_height, r.spring_speed, r.damper_speed):
            assert np.all(np.abs(arr[zero]) < PERIODIC_TOL)


@pytest.mark.parametrize("impedance", ["spring", "damper"])
@pytest.mark.parametrize(
    "kwargs",
    [{}, {"velocity_change": 0.2}, {"velocity_change": -0.2}, {"mass_change": 3.0}],
)
def test_energy_is_conserved_in_flight(impedance: str, kwargs: dict) -> None:
    hop = simulate_hop(impedance, **kwargs)  # type: ignore[arg-type]
    flight = ~hop.in_stance
    energy = 0.5 * hop.mass * np.sum(hop.velocity**2, axis=1) + hop.mass * 9.81 * hop.position[:, 1]
    before = flight & (hop.t <= hop.touchdown_time)
    after = flight & (hop.t >= hop.liftoff_time)
    for phase in (before, after):
        assert np.ptp(energy[phase]) < 1e-9 * energy[phase].max()


def test_work_of_a_flight_disturbance_force_is_accounted() -> None:
    force = np.array([-10.0, 25.0])
    hop = simulate_hop("spring", horizontal_force=force[0], vertical_force=force[1])
    flight = ~hop.in_stance & (hop.t <= hop.touchdown_time)
    e = 0.5 * hop.mass * np.sum(hop.velocity**2, axis=1) + hop.mass * 9.81 * hop.position[:, 1]
    e -= hop.position @ force  # potential of the constant force
    assert np.ptp(e[flight]) < 1e-9 * np.abs(e[flight]).max()


@pytest.mark.parametrize("kind", list(DISTURBANCES))
@pytest.mark.parametrize("impedance", ["spring", "damper"])
def test_foot_force_only_pushes_and_starts_and_ends_at_zero(kind: str, impedance: str) -> None:
    key = {"velocity": "velocity_change", "mass": "mass_change"}.get(kind, kind)
    for value in DISTURBANCES[kind][2][::2]:
        hop = simulate_hop(impedance, **{key: value})  # type: ignore[arg-type]
        st = np.flatnonzero(hop.in_stance)
        f = hop.foot_force[st]
        # pushes along the leg, from the foot (at the origin) to the body: never pulls
        along = np.sum(f * hop.position[st], axis=1)
        assert np.all(along >= 0.0)
        assert np.all(f[:, 1] >= 0.0)
        np.testing.assert_allclose(f[-1], 0.0, atol=1e-6)  # lift-off at zero force
        law = hop.leg_force[st]
        if impedance == "spring" or (kind == "mass"):
            np.testing.assert_allclose(f[0], 0.0, atol=1e-9)  # touchdown at zero force
            assert law.min() > -1e-6
        else:
            # a disturbed damper may wait unloaded at touchdown; once loaded it never pulls
            loaded = np.argmax(law > 0)
            assert np.all(law[loaded:-1] > -1e-6)


def test_forces_in_stance_only_option() -> None:
    r = hopper_study("vertical_force", [-20.0, 0.0, 20.0], force_during="stance")
    assert r.spring_height[1] == pytest.approx(0.0, abs=PERIODIC_TOL)
    assert r.spring_height[0] < 0 < r.spring_height[2]
    hop = simulate_hop("spring", vertical_force=20.0, force_during="stance")
    assert hop.touchdown_time == pytest.approx(simulate_hop("spring").touchdown_time)


def test_bad_input_raises() -> None:
    with pytest.raises(HopperError, match="disturbance must be one of"):
        hopper_study("wind")  # type: ignore[arg-type]
    with pytest.raises(HopperError, match="impedance"):
        simulate_hop("inerter")  # type: ignore[arg-type]
    with pytest.raises(errors.NonFiniteError):
        simulate_hop("spring", vertical_force=math.nan)
    with pytest.raises(errors.NonFiniteError):
        hopper_study("mass", [0.0, math.inf])
    with pytest.raises(HopperError, match="non-positive body mass"):
        simulate_hop("spring", mass_change=-25.0)
    with pytest.raises(HopperError, match="never lands"):
        simulate_hop("spring", vertical_force=250.0)
    with pytest.raises(HopperError, match="failed"):
        simulate_hop("damper", mass_change=30.0)
    with pytest.raises(HopperError, match="not above the touchdown height"):
        design_hopper(leg_length=1.2)
    with pytest.raises(HopperError, match="mass must be positive"):
        design_hopper(mass=0.0)
    with pytest.raises(HopperError, match="mass must be a real number"):
        design_hopper(mass="20")  # type: ignore[arg-type]
    with pytest.raises(HopperError, match="vertical_force must be a real number"):
        simulate_hop("spring", vertical_force="up")  # type: ignore[arg-type]
    assert issubclass(HopperError, errors.StrideplanError)
    assert issubclass(HopperError, ValueError)


def test_plot_writes_a_figure(tmp_path, studies: dict[str, HopperStudy]) -> None:
    out = plot_hopper_study(studies["mass"], tmp_path / "mass.png")
    assert out.exists()
    assert out.stat().st_size > 10_000


def test_cli_runs_one_study_and_saves_its_figure(tmp_path, capsys) -> None:
    import argparse

    from strideplan.cli import hopper as cli_hopper

    parser = argparse.ArgumentParser(prog="strideplan")
    cli_hopper.add_parser(parser.add_subparsers())
    args = parser.parse_args(
        ["hopper", "--disturbance", "mass", "--no-progress", "--plot", str(tmp_path)]
    )
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "k = 1550.43 N/m" in out
    assert "damper disturbed less" in out
    assert (tmp_path / "hopper_mass.png").exists()
    bad = parser.parse_args(["hopper", "--leg-length", "1.5", "--no-progress"])
    assert bad.func(bad) == 2


def test_results_print_in_one_short_line(studies: dict[str, HopperStudy]) -> None:
    study = studies["horizontal_force"]
    text = repr(study)
    assert "\n" not in text
    assert len(text) < 600
    assert f"magnitudes=<{study.magnitudes.size} float64>" in text
    hop = simulate_hop("spring")
    assert repr(hop).startswith(f"Hop(stance_time={hop.stance_time:.6g}, impedance='spring'")
    assert len(repr(hop)) < 500
