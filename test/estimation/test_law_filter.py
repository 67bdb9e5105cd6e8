"""LawFilter: convergence on a known creep curve, outliers, surface changes, retune."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import CONTACT

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.law_filter import (
    CHANGE_HOLDOFF,
    CHANGE_MIN_CREEPAGE,
    FilterSettings,
    LawFilter,
)
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement

CURVE = CreepCurve("polach_exponential", CONTACT)
SPEED = 30.0


def true_u(
    mu0: float = 0.4, A: float = 0.4, B: float = 0.6, k: float = 0.8, k_s: float = 0.5
) -> np.ndarray:
    values = {"mu0": mu0, "A": A, "B": B, "k_A": k, "k_S": k_s}
    return np.array([p.to_unbounded(values[p.name]) for p in CURVE.parameters])


def sweep(u: np.ndarray, creepages: np.ndarray, t0: float = 0.0, seed: int = 1) -> list:
    rng = np.random.default_rng(seed)
    mu = CURVE.adhesion(u, creepages, SPEED)
    noisy = mu + rng.normal(0.0, 0.002, len(mu))
    return [
        AdhesionMeasurement(t0 + 0.02 * i, "a1", SPEED, float(s), 5e-9, float(m), 4e-6)
        for i, (s, m) in enumerate(zip(creepages, noisy, strict=True))
    ]


def predicted(f: LawFilter, s: np.ndarray) -> np.ndarray:
    return CURVE.adhesion(f.mean, s, SPEED)


CHECK = np.array([0.002, 0.005, 0.01, 0.03, 0.1])


def back_and_forth(top: float, n: int, cycles: int = 3) -> np.ndarray:
    """Creepage going up to ``top`` and back ``cycles`` times (log-spaced), n points each way."""
    up = np.geomspace(1e-4, top, n)
    return np.concatenate([np.concatenate([up, up[::-1]]) for _ in range(cycles)])


def test_converges_to_the_curve_it_measures() -> None:
    f = LawFilter(CURVE)
    u = true_u()
    for m in sweep(u, back_and_forth(0.12, 100)):
        f.update(m)
    assert predicted(f, CHECK) == pytest.approx(CURVE.adhesion(u, CHECK, SPEED), abs=0.006)
    assert f.surface_changes == 0


def test_single_outlier_barely_moves_the_estimate() -> None:
    f = LawFilter(CURVE)
    data = sweep(true_u(), np.linspace(1e-4, 0.12, 600))
    for m in data:
        f.update(m)
    before = predicted(f, CHECK)
    step = f.update(
        replace(data[-1], stamp=data[-1].stamp + 0.02, adhesion=data[-1].adhesion + 0.3)
    )
    assert not step.accepted
    assert np.max(np.abs(predicted(f, CHECK) - before) / before) < 0.01


def test_new_surface_is_detected_and_followed() -> None:
    f = LawFilter(CURVE)
    dry = sweep(true_u(), back_and_forth(0.12, 100))
    for m in dry:
        f.update(m)
    wet_u = true_u(mu0=0.2, k=0.3, k_s=0.2)
    wet = sweep(wet_u, back_and_forth(0.12, 50, cycles=2), t0=dry[-1].stamp + 0.02, seed=2)
    for m in wet:
        f.update(m)
    assert f.surface_changes >= 1
    assert predicted(f, CHECK) == pytest.approx(CURVE.adhesion(wet_u, CHECK, SPEED), abs=0.01)


def test_retune_keeps_the_state() -> None:
    f = LawFilter(CURVE)
    for m in sweep(true_u(), np.linspace(1e-4, 0.05, 100)):
        f.update(m)
    mean, cov = f.mean.copy(), f.covariance.copy()
    f.retune(FilterSettings(model_noise=0.01, gate_probability=0.99))
    assert np.array_equal(f.mean, mean) and np.array_equal(f.covariance, cov)
    assert f.settings.model_noise == 0.01
    with pytest.raises(ValueError):
        FilterSettings(gate_probability=1.5)


def test_no_change_of_surface_below_the_minimum_creepage() -> None:
    """At braking onset (|s| < 1e-3) data the curve misses give outliers, not a change: here
    mu = 0.3 at |s| < 1e-3 (a creepage biased low, as by a radius error), beyond any
    initial slope of the family."""
    f = LawFilter(CURVE)
    creepages = np.linspace(1e-4, 0.9 * CHANGE_MIN_CREEPAGE, 200)
    onset = [
        AdhesionMeasurement(0.02 * i, "a1", SPEED, float(s), 5e-9, 0.3, 4e-6)
        for i, s in enumerate(creepages)
    ]
    outliers = sum(not f.update(m).accepted for m in onset)
    assert outliers > 20 * FilterSettings().change_detection_count
    assert f.surface_changes == 0
    beyond = AdhesionMeasurement(4.0, "a1", SPEED, 2 * CHANGE_MIN_CREEPAGE, 5e-9, 0.6, 4e-6)
    for i in range(FilterSettings().change_detection_count + 1):  # above it, they count
        f.update(replace(beyond, stamp=4.0 + 0.02 * i))
    assert f.surface_changes == 1


def test_repeated_changes_cannot_run_away() -> None:
    """Changes in a row re-open the covariance to the prior's, never beyond."""
    f = LawFilter(CURVE)
    prior_var = f.settings.prior_spread**2
    rng = np.random.default_rng(4)
    for i in range(400):  # data no curve of the family fits: outliers all along
        s = 0.002 + 0.1 * rng.random()
        f.update(AdhesionMeasurement(0.02 * i, "a1", SPEED, s, 5e-9, float(rng.random()), 4e-6))
    # outliers all along: changes, but at most one per hold-off (8 s of data)
    assert 4 <= f.surface_changes <= 8.0 / CHANGE_HOLDOFF
    one_step = f.settings.parameter_drift**2 * 0.02  # the walk's last step may cross it
    assert np.max(np.diag(f.covariance)) <= prior_var + one_step
    for i in range(400, 1400):  # 20 s without data: the random walk stops at the prior
        f.predict(0.02 * i)
    assert np.max(np.diag(f.covariance)) <= prior_var + one_step
