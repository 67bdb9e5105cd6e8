"""The estimator-guided creepage target: back-off by sigma and status, reliability of an
estimate, release on a loss of adhesion, the measured elasticity, fallbacks."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from wheel_rail_adhesion.control.slip_target import (
    EstimateGuidedTarget,
    FixedTarget,
    TargetParameters,
    backed_off_creepage,
)
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate, AxleStatus

PERIOD = 0.004


def _estimate(**kwargs: object) -> AdhesionEstimate:
    values: dict[str, object] = {
        "stamp": 0.0,
        "axle": "wheelset_1",
        "vehicle_speed": 30.0,
        "creepage": 0.012,
        "adhesion": 0.34,
        "adhesion_limit": 0.35,
        "adhesion_limit_std": 0.007,
        "optimal_creepage": 0.02,
        "optimal_creepage_std": 0.002,
        "friction_law": "polach_exponential",
        "law_probability": 1.0,
        "status": "ok",
    }
    values.update(kwargs)
    return AdhesionEstimate(**values)  # type: ignore[arg-type]


def test_back_off_by_sigma_and_min_back_off() -> None:
    p = TargetParameters()
    # sigma_s = 0.002: s_opt - 0.5 sigma = 0.019 > 0.9 s_opt = 0.018 -> 0.018,
    # then * (1 - 0.5 * 0.007/0.35) = 0.99
    assert backed_off_creepage(_estimate(), p) == pytest.approx(0.018 * 0.99)
    wide = _estimate(optimal_creepage_std=0.01)  # 0.02 - 0.005 = 0.015
    assert backed_off_creepage(wide, p) == pytest.approx(0.015 * 0.99)
    huge = _estimate(optimal_creepage_std=1.0)  # floored at (1 - max_backoff) s_opt
    assert backed_off_creepage(huge, p) == pytest.approx(0.02 * (1.0 - p.max_backoff))
    low = _estimate(status="low_confidence")
    assert backed_off_creepage(low, p) == pytest.approx(0.018 * 0.99 * p.low_confidence_factor)


def test_traction_estimates_give_the_same_magnitude() -> None:
    p = TargetParameters()
    traction = _estimate(creepage=-0.012, adhesion=-0.34, optimal_creepage=-0.02)
    assert backed_off_creepage(traction, p) == pytest.approx(backed_off_creepage(_estimate(), p))


def test_level_follows_a_reliable_goal_down_at_once_and_up_rate_limited() -> None:
    p = TargetParameters(dither_amplitude=0.0)
    target = EstimateGuidedTarget(p)
    target.observe(_estimate(), 0.0)
    first = target.target(0.0, PERIOD)
    assert first == pytest.approx(
        p.fallback_creepage
        + p.fallback_creepage * p.probe_rate * PERIOD
        + p.probe_floor_rate * PERIOD
    )
    for k in range(1, 2000):  # estimates at 50 Hz, the controller at 250 Hz
        now = k * PERIOD
        if k % 5 == 0:
            target.observe(_estimate(stamp=now), now)
        target.target(now, PERIOD)
    assert target.level == pytest.approx(backed_off_creepage(_estimate(), p))
    t = 2000 * PERIOD
    target.observe(_estimate(optimal_creepage=0.01), t)
    assert target.target(t, PERIOD) == pytest.approx(0.009 * 0.99)


@pytest.mark.parametrize(
    "unreliable",
    [
        {"status": "not_excited"},
        {"status": "low_confidence"},
        {"optimal_creepage": 0.4},  # no peak inside the search range
        {"adhesion": 0.40},  # the limit below the adhesion it was made from
    ],
)
def test_unreliable_estimates_set_no_goal(unreliable: dict[str, object]) -> None:
    target = EstimateGuidedTarget()
    target.observe(_estimate(**unreliable), 0.0)
    assert target.goal is None


def test_surface_change_with_lost_adhesion_releases() -> None:
    p = TargetParameters(dither_amplitude=0.0)
    target = EstimateGuidedTarget(p)
    target.observe(_estimate(), 0.0)
    target.level = 0.018
    target.observe(_estimate(stamp=0.02, adhesion=0.15, surface_change=True), 0.02)
    assert target.level == pytest.approx(0.018 * p.surface_change_factor)
    assert target.surface_changes == 1
    gained = EstimateGuidedTarget(p)
    gained.observe(_estimate(adhesion=0.2), 0.0)
    gained.level = 0.018
    gained.observe(_estimate(stamp=0.02, adhesion=0.34, surface_change=True), 0.02)
    assert gained.level == pytest.approx(0.018)


def test_elasticity_is_measured_from_the_reported_pairs() -> None:
    """mu = 0.3 (s/0.01)^0.3 with a 1 Hz creepage dither and a slow drift of mu: the
    regression returns the exponent."""
    target = EstimateGuidedTarget()
    rng = np.random.default_rng(1)
    for k in range(60):
        t = k * 0.02
        s = 0.01 * (1.0 + 0.1 * math.sin(2.0 * math.pi * t))
        mu = 0.3 * (s / 0.01) ** 0.3 * (1.0 + 0.01 * t) * (1.0 + 5e-4 * rng.standard_normal())
        target.observe(_estimate(stamp=t, creepage=s, adhesion=mu, status="not_excited"), t)
    assert target.elasticity == pytest.approx(0.3, abs=0.03)


def test_elasticity_lost_in_noise_is_none() -> None:
    target = EstimateGuidedTarget()
    rng = np.random.default_rng(2)
    for k in range(60):
        t = k * 0.02
        s = 0.01 * (1.0 + 0.1 * math.sin(2.0 * math.pi * t))
        mu = 0.3 * (1.0 + 0.05 * rng.standard_normal())
        target.observe(_estimate(stamp=t, creepage=s, adhesion=mu, status="not_excited"), t)
    assert target.elasticity is None


def test_seeking_rises_on_gain_falls_past_the_peak() -> None:
    p = TargetParameters(dither_amplitude=0.0)
    target = EstimateGuidedTarget(p)
    target.level, target.elasticity, target._last_estimate = 0.02, 0.3, 0.0
    assert target.target(0.0, PERIOD) > 0.02
    target.level, target.elasticity = 0.02, -0.2
    assert target.target(0.0, PERIOD) < 0.02
    target.level, target.elasticity = 0.02, 0.02
    assert target.target(0.0, PERIOD) == pytest.approx(0.02)


def test_no_estimate_falls_back_to_commissioning_creepage() -> None:
    p = TargetParameters(fallback_creepage=0.01, dither_amplitude=0.0)
    target = EstimateGuidedTarget(p)
    target.level = 0.03
    target.observe(AxleStatus(0.0, "wheelset_1", "stale"), 0.0)
    assert target.target(0.0, PERIOD) == pytest.approx(0.01)
    timed_out = EstimateGuidedTarget(p)
    timed_out.observe(_estimate(), 0.0)
    timed_out.level = 0.03
    assert timed_out.target(p.estimate_timeout + 0.1, PERIOD) == pytest.approx(0.01)


def test_dither_multiplies_the_level() -> None:
    p = replace(TargetParameters(), dither_amplitude=0.1, dither_frequency=1.0)
    target = EstimateGuidedTarget(p)
    target.observe(_estimate(), 0.0)
    target.level = target.goal or 0.0
    assert target.target(0.25, PERIOD) == pytest.approx(1.1 * target.level)


def test_fixed_target_ignores_estimates() -> None:
    fixed = FixedTarget(0.02)
    fixed.observe(_estimate(optimal_creepage=0.1), 0.0)
    assert fixed.target(1.0, PERIOD) == 0.02


def test_parameters_are_checked() -> None:
    with pytest.raises(ValueError, match="backoff"):
        TargetParameters(min_backoff=0.6, max_backoff=0.5)
    with pytest.raises(ValueError, match="fallback_creepage"):
        TargetParameters(fallback_creepage=0.5, max_creepage=0.25)
