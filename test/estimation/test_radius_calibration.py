"""Online rolling-radius calibration: learnt in free rolling, bounded, switchable, reset; a
worn wheel of +-3 mm moves the limit by the noise level of the clean case (issue 12, item 1)."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator, EstimatorConfig
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.estimation.radius_calibration import RadiusCalibration
from wheel_rail_adhesion.sim.scenarios import apply_overrides, get_scenario
from wheel_rail_adhesion.sim.simulate import recording_samples
from wheel_rail_adhesion.sim.simulator import simulate

RADIUS = 0.46


def free_rolling(e: float, n: int = 100, t0: float = 0.0, seed: int = 3) -> list:
    """Free-rolling measurements of a wheel whose true radius is R (1 + e)."""
    rng = np.random.default_rng(seed)
    s_m = e / (1.0 + e) + rng.normal(0.0, 5e-5, n)
    mu = rng.normal(0.0, 1.3e-3, n)
    return [
        AdhesionMeasurement(t0 + 0.02 * i, "a1", 33.3, float(s), 2.5e-9, float(m), 1.7e-6)
        for i, (s, m) in enumerate(zip(s_m, mu, strict=True))
    ]


def braking(s: float, mu: float, t: float) -> AdhesionMeasurement:
    return AdhesionMeasurement(t, "a1", 33.3, s, 2.5e-9, mu, 1.7e-6)


@pytest.mark.parametrize("e", [-0.0065, -0.0035, 0.0, 0.0065])
def test_learns_the_radius_error_in_free_rolling_and_corrects(e: float) -> None:
    cal = RadiusCalibration()
    for m in free_rolling(e):
        cal.correct(m)
    assert cal.radius_error == pytest.approx(e, abs=2e-5)  # 5e-5 noise / sqrt(100) ~ 5e-6
    assert cal.creepage_offset == pytest.approx(e / (1.0 + e), abs=2e-5)
    true_s, true_mu = 0.01, 0.3  # a braking point of the wheel with the true radius
    measured = braking((true_s + e) / (1.0 + e), true_mu * (1.0 + e), 2.5)
    corrected = cal.correct(measured)
    assert corrected.creepage == pytest.approx(true_s, abs=2e-5)
    assert corrected.adhesion == pytest.approx(true_mu, rel=1e-4)


def test_braking_does_not_teach_and_nothing_applies_before_enough_free_rolling() -> None:
    cal = RadiusCalibration()
    for i in range(200):  # braking at s_m = 0.005: no free rolling
        out = cal.correct(braking(0.005, 0.25, 0.02 * i))
        assert out.creepage == 0.005
    assert cal.radius_error == 0.0
    for m in free_rolling(0.005, n=5, t0=4.0):  # 0.08 s of free rolling: too little
        cal.correct(m)
    assert cal.radius_error == 0.0
    for m in free_rolling(0.005, n=20, t0=4.1):
        cal.correct(m)
    assert cal.radius_error == pytest.approx(0.005, abs=5e-5)


def test_bounded_switchable_and_reset() -> None:
    bounded = RadiusCalibration(bound=0.03)
    off = RadiusCalibration(enabled=False)
    for m in free_rolling(0.045):
        bounded.correct(m)
        assert off.correct(m) is m
    assert bounded.radius_error == 0.03
    assert off.radius_error == 0.0 and off.creepage_offset == 0.0
    bounded.reset()
    assert bounded.radius_error == 0.0
    with pytest.raises(ValueError):
        RadiusCalibration(bound=-0.01)


def test_follows_a_changed_radius_within_its_memory() -> None:
    cal = RadiusCalibration()
    for m in free_rolling(0.004, n=500):  # 10 s at +0.4 %
        cal.correct(m)
    for m in free_rolling(-0.002, n=1500, t0=10.0):  # then 30 s at -0.2 %
        cal.correct(m)
    assert cal.radius_error == pytest.approx(-0.002, abs=3e-4)  # e^-3 of the old left


DURATION = 15.0  # a 15 s version of the 30 s creepage sweep


@cache
def sweep_limits(radius_error_mm: float, calibrate: bool = True) -> tuple[float, float, tuple]:
    """(median relative limit error after excitation, learnt radius error, (stamps, limits,
    true limits) after excitation) on a dry sweep at 120 km/h whose true radius is R +
    radius_error_mm."""
    overrides = {"effects.creepage_offset.radius_error": radius_error_mm * 1e-3 / RADIUS}
    overrides["effects.creepage_offset.enabled"] = radius_error_mm != 0.0
    config = apply_overrides(get_scenario("sweep_dry_120").config, overrides).scaled(DURATION)
    result = simulate(config)
    estimator = AdhesionEstimator(config.rig, EstimatorConfig(radius_calibration=calibrate))
    out = [o for s in recording_samples(result, axle="wheelset_1") for o in estimator.add(s)]
    est = [o for o in out if isinstance(o, AdhesionEstimate)]
    t = np.array([o.stamp for o in est])
    truth = result.truth
    s_true = np.abs(np.interp(t, truth["t"], truth["s"]))
    excited = np.maximum.accumulate(s_true > 0.5 * np.interp(t, truth["t"], truth["s_opt"]))
    limit = np.array([o.adhesion_limit for o in est])
    true = np.interp(t, truth["t"], truth["mu_max"])
    error = np.abs(limit / true - 1.0)
    e = est[-1].creepage_offset / (1.0 - est[-1].creepage_offset)
    return float(np.median(error[excited])), e, (t[excited], limit[excited], true[excited])


@pytest.mark.parametrize("radius_error_mm", [-3.0, 3.0])
def test_worn_wheel_moves_the_limit_at_the_noise_level_only(radius_error_mm: float) -> None:
    clean_error, clean_e, (t, clean_limit, true) = sweep_limits(0.0)
    _, worn_e, (t_worn, worn_limit, _) = sweep_limits(radius_error_mm)
    assert abs(clean_e) < 1e-4
    assert worn_e == pytest.approx(radius_error_mm * 1e-3 / RADIUS, abs=1e-4)
    assert clean_error < 0.005
    moved = np.abs(np.interp(t, t_worn, worn_limit) - clean_limit) / true
    # measured: clean 0.12 %, moved 0.23 % (-3 mm) and 0.34 % (+3 mm), the level of the
    # balance's noise on one peak (sigma_mu / mu_max ~ 0.34 %); uncalibrated the limit
    # moves by tens of per cent (test below). Held to the bundled recordings' 0.5 %.
    assert np.median(moved) <= 0.005


def test_without_calibration_the_worn_wheel_bends_the_limit() -> None:
    clean_error, _, _ = sweep_limits(0.0)
    uncalibrated, e, _ = sweep_limits(-3.0, calibrate=False)
    assert e == 0.0
    assert uncalibrated > 5.0 * clean_error
