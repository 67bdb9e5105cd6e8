"""Tests of the roller-rig simulator: balance, integration, controller, effects, sensors."""

from __future__ import annotations

from functools import cache
from itertools import pairwise

import numpy as np
import pytest

from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED
from wheel_rail_adhesion.physics.wheelset import Wheelset
from wheel_rail_adhesion.sim.profiles import CreepageProfile, SpeedProfile, SupplySchedule
from wheel_rail_adhesion.sim.scenarios import (
    BUNDLED_RIG,
    KMH,
    SCENARIOS,
    apply_overrides,
    get_scenario,
)
from wheel_rail_adhesion.sim.sensors import SensorSuite
from wheel_rail_adhesion.sim.simulator import (
    TRUTH_COLUMNS,
    SimulationConfig,
    SimulationResult,
    build_contact,
    simulate,
)
from wheel_rail_adhesion.sim.true_contact import POLACH_WET, RigContact
from wheel_rail_adhesion.sim.true_effects import (
    RigCleaning,
    RigEffects,
    RigSpeedDependence,
    RigThermal,
)

RIG = BUNDLED_RIG
N_Q_R = RIG.contacts_per_axle * RIG.normal_load * RIG.wheel_radius


@cache
def run(name: str, duration: float | None = None, **overrides: object) -> SimulationResult:
    """A scenario's result (cached: several tests look at the same run)."""
    changes = dict(overrides)
    if duration is not None:
        changes["duration"] = duration
    return simulate(apply_overrides(get_scenario(name).config, changes))


def clock(result: SimulationResult) -> np.ndarray:
    """Truth time from the start of the test [s]."""
    return result.truth["t"] - result.clock_start


def hold_config(
    target: float, *, duration: float = 3.0, speed: float = 120.0 * KMH, **kw: object
) -> SimulationConfig:
    """Noise-free rig held at a constant creepage target from 0.7 s."""
    return SimulationConfig(
        rig=RIG,
        speed=SpeedProfile.constant(speed),
        creepage=CreepageProfile(((0.2, 0.0), (0.7, target)), start=0.2, stop=duration),
        duration=duration,
        sensors=SensorSuite().noiseless(),
        **kw,
    )


def measured_curve(
    result: SimulationResult,
    t0: float,
    t1: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Creepage and adhesion as an analyser sees them: from the sensor messages (stamps),
    declared radius, mu from the wheelset balance; 100 Hz grid, 0.1 s moving average."""
    grid = np.arange(t0, t1, 0.01)
    smooth = np.ones(10) / 10.0

    def channel(name: str) -> np.ndarray:
        record = result.channels[name]
        return np.convolve(np.interp(grid, record.stamp, record.value), smooth, "same")

    omega, speed, torque = channel(WHEEL_SPEED), channel(VEHICLE_SPEED), channel(BRAKE_TORQUE)
    wheelset = Wheelset(RIG.wheel_radius, RIG.wheel_inertia, RIG.normal_load, RIG.contacts_per_axle)
    mu = wheelset.adhesion(torque, np.gradient(omega, grid))
    s = (speed - omega * RIG.wheel_radius) / speed
    return s[10:-10], mu[10:-10]


def binned(s: np.ndarray, mu: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Median mu per creepage bin."""
    return np.array([np.median(mu[(s >= lo) & (s < hi)]) for lo, hi in pairwise(edges)])


# -- mechanics and integration -----------------------------------------------------------


def test_steady_state_satisfies_the_wheelset_balance() -> None:
    result = simulate(hold_config(0.005, duration=5.0))
    t, truth = clock(result), result.truth
    late = t > 4.0
    adhesion_torque = N_Q_R * truth["mu"][late]
    np.testing.assert_allclose(adhesion_torque, truth["Tb"][late], rtol=2e-3)
    np.testing.assert_allclose(truth["s"][late], 0.005, atol=3e-5)
    # the drive droops by the braking force over its speed gain (P-only speed loop)
    drive = get_scenario("sweep_dry_120").config.roller
    droop = 120.0 * KMH - truth["V"][late]
    expected = RIG.contacts_per_axle * RIG.normal_load * truth["mu"][late] / drive.speed_gain
    np.testing.assert_allclose(droop, expected, rtol=2e-3)


def test_energy_balance_closes() -> None:
    d = run("sweep_dry_120", 10.0).diagnostics
    assert abs(d["energy_residual"]) < 1e-5 * d["drive_work"]


def test_energy_residual_is_first_order_in_the_step() -> None:
    config = apply_overrides(get_scenario("speed_ramp_wet").config, {"duration": 4.0})
    coarse = simulate(apply_overrides(config, {"time_step": 1e-3})).diagnostics
    fine = simulate(apply_overrides(config, {"time_step": 5e-4})).diagnostics
    assert abs(fine["energy_residual"]) < 1e-2 * fine["drive_work"]
    assert 1.6 < coarse["energy_residual"] / fine["energy_residual"] < 2.4


def test_prescribed_roller_follows_the_profile() -> None:
    config = apply_overrides(hold_config(0.01), {"roller.prescribed": True})
    truth = simulate(config).truth
    np.testing.assert_allclose(truth["V"], 120.0 * KMH, rtol=1e-12)


def test_sweep_reaches_the_requested_creepage() -> None:
    result = run("sweep_dry_120", 10.0)
    t = clock(result)
    hold = (t > 5.3) & (t < 6.0)  # the 30 s sweep's hold 15-18 s, scaled to 10 s
    np.testing.assert_allclose(result.truth["s"][hold], 0.3, atol=0.01)
    s_measured, _ = measured_curve(result, 5.3, 6.0)
    assert abs(np.median(s_measured) - 0.3) < 0.005
    assert result.truth["Tb"][t > 9.5].max() < 1.0  # released at the end


def test_truth_columns_and_limit() -> None:
    result = run("sweep_dry_120", 10.0)
    assert tuple(result.truth) == TRUTH_COLUMNS
    truth = result.truth
    assert np.all(truth["mu"] <= truth["mu_max"] + 1e-6)
    # mu_max is the peak of the frozen curve: probe it
    contact = build_contact(get_scenario("sweep_dry_120").config)
    k = 1000
    grid = np.linspace(1e-4, 0.3, 3000)
    probe = contact.adhesion(grid, truth["V"][k], truth["h"][k], truth["T"][k])
    assert truth["mu_max"][k] == pytest.approx(probe.max(), rel=1e-4)
    assert truth["s_opt"][k] == pytest.approx(grid[probe.argmax()], rel=2e-2)


def test_determinism_with_a_seed() -> None:
    config = apply_overrides(get_scenario("sweep_dry_120").config, {"duration": 2.0})
    a, b, c = simulate(config, seed=7), simulate(config, seed=7), simulate(config, seed=8)
    for name in TRUTH_COLUMNS:
        np.testing.assert_array_equal(a.truth[name], b.truth[name])
    for channel in a.channels:
        np.testing.assert_array_equal(a.channels[channel].value, b.channels[channel].value)
        np.testing.assert_array_equal(a.channels[channel].stamp, b.channels[channel].stamp)
    assert not np.array_equal(a.channels[WHEEL_SPEED].value, c.channels[WHEEL_SPEED].value)


# -- effects -----------------------------------------------------------------------------


def test_cleaning_makes_the_measured_curve_rise_after_the_valley() -> None:
    edges = np.array([0.03, 0.06, 0.09, 0.12, 0.15, 0.18, 0.22, 0.26, 0.31])
    cleaned = binned(*measured_curve(run("sweep_with_cleaning"), 2.5, 15.2), edges)
    control = binned(*measured_curve(run("sweep_no_effect"), 2.5, 15.2), edges)
    valley = int(np.argmin(cleaned))
    assert 0 < valley < edges.size - 2  # a valley inside the sweep...
    assert cleaned[0] - cleaned[valley] > 0.01  # ...after the adhesion peak...
    assert cleaned[-1] - cleaned[valley] > 0.008  # ...and adhesion recovers beyond it
    assert np.all(np.diff(control) < 0.002)  # the falling-friction rail only falls
    assert cleaned[-1] - control[-1] > 0.04


def test_cleaning_layer_balance() -> None:
    cleaning = RigCleaning(enabled=True, threshold_energy=0.0)
    # steady layer h = 1/(1 + tau_r * P/(e_c * A_band)) with a full supply
    p, area = 20e3, 0.0346
    h = 1.0 / (1.0 + cleaning.recontamination_time * p / (cleaning.removal_energy * area))
    assert cleaning.layer_rate(h, 1.0, p, swept_area_rate=0.4, band_area=area) == (
        pytest.approx(0.0, abs=1e-12)
    )
    # below the threshold energy nothing is removed
    threshold = RigCleaning(enabled=True)
    assert threshold.layer_rate(1.0, 1.0, 10e3, swept_area_rate=0.011 * 33.3, band_area=area) == 0.0


def test_thermal_lowers_adhesion_with_dissipated_power() -> None:
    hot, cold = run("sweep_with_thermal", 15.0, seed=1), run("sweep_dry_120", 15.0, seed=1)
    t = clock(hot)
    early = (t > 1.5) & (t < 3.0)  # low creepage: little power, little heating
    np.testing.assert_allclose(hot.truth["mu"][early], cold.truth["mu"][early], atol=3e-3)
    hold = (t > 8.0) & (t < 9.0)
    assert hot.truth["T"][hold].min() > 100.0
    assert np.median(cold.truth["mu"][hold] - hot.truth["mu"][hold]) > 0.01
    assert np.all(hot.truth["mu_max"][hold] < cold.truth["mu_max"][hold] - 0.01)
    thermal = RigThermal(enabled=True)
    assert thermal.temperature_rate(thermal.thermal_resistance * 1e5, 1e5) == 0.0
    assert thermal.friction_factor(0.0) == 1.0
    assert thermal.friction_factor(1e4) == pytest.approx(thermal.hot_friction_ratio)


def test_creepage_offset_biases_measured_creepage_by_the_radius_ratio() -> None:
    result = run("sweep_with_creepage_offset", 6.0)
    error = get_scenario("sweep_with_creepage_offset").config.effects.creepage_offset
    assert result.true_wheel_radius == pytest.approx(RIG.wheel_radius * (1 + error.radius_error))
    s_measured, _ = measured_curve(result, 0.1, 0.35)  # free rolling
    expected = 1.0 - 1.0 / (1.0 + error.radius_error)
    assert abs(np.median(s_measured) - expected) < 2e-4
    assert np.all(np.abs(result.truth["s"][clock(result) < 0.35]) < 1e-9)


def lag_of(result: SimulationResult, channel: str, column: str) -> float:
    """Least-squares lag [s] of a channel's stamps behind the truth (value = truth(t - lag))."""
    record = result.channels[channel]
    t = result.truth["t"] - result.clock_start
    truth = result.truth[column]
    rate = np.gradient(truth, t)
    error = record.value - np.interp(record.stamp, t, truth)
    slope = np.interp(record.stamp, t, rate)
    busy = np.abs(slope) > np.percentile(np.abs(slope), 80)
    return float(-np.sum(error[busy] * slope[busy]) / np.sum(slope[busy] ** 2))


def test_sensor_delay_shifts_the_channel() -> None:
    delayed, plain = run("sweep_with_sensor_delay", 10.0), run("sweep_dry_120", 10.0)
    delay = get_scenario("sweep_with_sensor_delay").config.effects.sensor_delay
    assert delay.channel == WHEEL_SPEED
    assert lag_of(delayed, WHEEL_SPEED, "omega") == pytest.approx(delay.delay, abs=2e-3)
    assert abs(lag_of(plain, WHEEL_SPEED, "omega")) < 2e-3
    assert abs(lag_of(delayed, BRAKE_TORQUE, "Tb")) < 2e-3


def test_speed_dependence_lowers_the_limit_with_speed() -> None:
    result = run("speed_ramp_wet", 10.0)
    truth = result.truth
    slow, fast = np.argmin(truth["V"]), np.argmax(truth["V"])
    assert truth["V"][fast] > 2.2 * truth["V"][slow]
    config = get_scenario("speed_ramp_wet").config
    plain = RigContact(build_contact(config).patch, config.clean, POLACH_WET)
    plain_max, _ = plain.limit(truth["V"][[slow, fast]], 1.0, 0.0)
    ratio_effect = truth["mu_max"][fast] / truth["mu_max"][slow]
    ratio_plain = plain_max[1] / plain_max[0]
    assert ratio_effect < ratio_plain - 0.2
    phi = RigSpeedDependence(enabled=True)
    assert phi.friction_factor(phi.reference_speed) == pytest.approx(1.0)
    assert phi.friction_factor(300 * KMH) == pytest.approx(0.6, abs=0.06)


# -- configuration -----------------------------------------------------------------------


def test_scenarios_registry() -> None:
    expected = {
        "sweep_dry_120",
        "sweep_wet_200",
        "slip_control_dry_to_wet_160",
        "sweep_with_cleaning",
        "sweep_with_thermal",
        "sweep_with_creepage_offset",
        "sweep_with_sensor_delay",
        "speed_ramp_wet",
        "sweep_traction_dry_120",
        "anti_slip_cycling_wet_160",
        "sweep_no_effect",
    }
    assert set(SCENARIOS) == expected
    with pytest.raises(ValueError, match="known scenarios: sweep_dry_120"):
        get_scenario("sweep_on_ice")
    for name, scenario in SCENARIOS.items():
        assert 20.0 <= scenario.config.duration <= 30.0
        assert scenario.config.rig == RIG
        enabled = scenario.config.effects.enabled
        if name.startswith("sweep_with_"):
            assert enabled == (name.removeprefix("sweep_with_"),)
        elif name == "speed_ramp_wet":
            assert enabled == ("speed_dependence",)
        else:
            assert enabled == ()


def test_overrides() -> None:
    base = get_scenario("sweep_dry_120").config
    short = apply_overrides(
        base, {"duration": 10, "effects.thermal.enabled": True, "clean.parameters.mu0": 0.5}
    )
    assert short.duration == 10.0
    assert short.creepage.start == pytest.approx(base.creepage.start / 3.0)
    assert short.effects.thermal.enabled and short.clean.parameters["mu0"] == 0.5
    assert base.clean.parameters["mu0"] == 0.55  # the registry is untouched
    with pytest.raises(ValueError, match="no field 'therml'"):
        apply_overrides(base, {"effects.therml.enabled": True})


def test_dry_to_wet_change_in_slip_control() -> None:
    result = run("slip_control_dry_to_wet_160")
    t, truth = clock(result), result.truth
    dry, wet = (t > 6.0) & (t < 8.9), (t > 12.0) & (t < 18.0)
    assert np.all(truth["h"][dry] == 0.0) and np.all(truth["h"][wet] == 1.0)
    for window in (dry, wet):
        assert abs(np.median(truth["s"][window]) - 0.008) < 5e-4
    assert np.median(truth["mu_max"][wet]) < 0.65 * np.median(truth["mu_max"][dry])


def test_profiles() -> None:
    supply = SupplySchedule(0.0, ((9.0, 1.0),))
    np.testing.assert_array_equal(supply.supply([0.0, 8.99, 9.0, 20.0]), [0, 0, 1, 1])
    ramp = SpeedProfile(((0.0, 10.0), (2.0, 20.0)))
    np.testing.assert_allclose(ramp.acceleration([-1.0, 1.0, 3.0]), [0.0, 5.0, 0.0])
    with pytest.raises(ValueError):
        SpeedProfile(((0.0, 0.0),))
    with pytest.raises(ValueError):
        RigEffects(thermal=RigThermal(enabled=True, hot_friction_ratio=0.0))
