"""Tests of the matrix's scores on cases whose answer is known by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheel_rail_adhesion.evaluation.metrics import (
    GAUSSIAN_OVERCLAIM,
    RunMetrics,
    excitation,
    follow_time,
    score_run,
    verdict,
)

T = np.linspace(0.0, 10.0, 1001)


def truth(limit: np.ndarray | float = 0.4) -> dict[str, np.ndarray]:
    """A truth whose creepage crosses half of s_opt = 0.01 at t = 2 s; mu = 0.3."""
    s = np.clip(0.005 * (T - 1.0), 0.0, None)  # |s| > 0.005 from t = 2 s on
    return {
        "t": T,
        "s": s,
        "mu": np.full_like(T, 0.3),
        "mu_max": np.broadcast_to(limit, T.shape).astype(float),
        "s_opt": np.full_like(T, 0.01),
    }


def test_excitation_starts_at_half_s_opt_and_stays() -> None:
    s = np.array([0.0, 0.004, 0.006, 0.001, 0.0])
    assert excitation(s, np.full(5, 0.01)).tolist() == [False, False, True, True, True]
    assert excitation(-s, np.full(5, 0.01)).tolist() == [False, False, True, True, True]


def test_a_test_held_below_the_peak_is_scored_from_half_its_target() -> None:
    """With an excitation fraction of 0.125 (the low slip control's: half of its 0.25
    s_opt), a creepage held at 0.25 s_opt counts from when it passed 0.125 s_opt."""
    s = np.array([0.0, 0.001, 0.002, 0.0025, 0.0025])
    assert excitation(s, np.full(5, 0.01)).tolist() == [False] * 5
    assert excitation(s, np.full(5, 0.01), 0.125).tolist() == [False, False, True, True, True]


def test_a_perfect_estimator_scores_zero_error_and_full_coverage() -> None:
    est = np.full_like(T, 0.4)
    m = score_run(T, est, 0.01 * est, truth())
    assert m.excited == int((T > 2.0).sum())
    assert m.median_error == 0.0
    assert m.coverage == 1.0
    assert m.refuted == 0.0
    assert m.overclaimed == 0.0
    assert m.sharpness == pytest.approx(0.01)
    assert m.z_spread == 0.0
    assert math.isnan(m.follow_time)
    assert verdict(m, clean=True).failures == ("z_spread",)  # sigma far wider than the errors
    assert verdict(m, clean=False).passed


def test_gaussian_errors_with_their_own_sigma_are_calibrated() -> None:
    rng = np.random.default_rng(1)
    std = np.full_like(T, 0.008)
    est = 0.4 + std * rng.standard_normal(T.size)
    m = score_run(T, est, std, truth())
    assert m.coverage == pytest.approx(0.954, abs=0.02)  # 2-sigma share of a Gaussian
    assert m.z_spread == pytest.approx(1.0, abs=0.06)
    assert m.median_error == pytest.approx(0.6745 * 0.008 / 0.4, rel=0.1)
    assert m.sharpness == pytest.approx(0.02, rel=0.01)
    assert verdict(m, clean=True).passed


def test_an_overconfident_estimator_fails_coverage() -> None:
    est = np.full_like(T, 0.4 * 1.03)  # 3 % high: within the error target
    m = score_run(T, est, np.full_like(T, 0.001), truth())
    assert m.median_error == pytest.approx(0.03)
    assert m.coverage == 0.0
    assert m.z_mean == pytest.approx(0.012 / 0.001)
    v = verdict(m, clean=True)
    assert not v.trust and v.failures[0] == "coverage" and "error" not in v.failures


def test_a_lower_edge_above_the_truth_is_overclaimed_and_one_below_is_not() -> None:
    """Over-claimed counts the unsafe side of a coverage miss only: 5 % high with a 1 %
    sigma from 6 s on (limit - 2 sigma above the truth) over-claims; 5 % low with the same
    sigma misses the coverage as much but asks for less than the rails have."""
    high = np.where(T < 6.0, 0.4, 0.42)
    m = score_run(T, high, 0.004 * np.ones_like(T), truth())
    share = ((T >= 6.0).sum()) / (T > 2.0).sum()
    assert m.overclaimed == pytest.approx(share, abs=0.002)
    assert m.coverage == pytest.approx(1.0 - share, abs=0.002)
    low = np.where(T < 6.0, 0.4, 0.38)
    m = score_run(T, low, 0.004 * np.ones_like(T), truth())
    assert m.overclaimed == 0.0
    assert m.coverage == pytest.approx(1.0 - share, abs=0.002)


def test_a_calibrated_gaussian_sigma_overclaims_by_one_tail() -> None:
    """The reference the over-claimed share is read against: one tail beyond 2 sigma."""
    rng = np.random.default_rng(2)
    t = np.linspace(0.0, 10.0, 200001)
    limit = np.full_like(t, 0.4)
    tr = {
        "t": t,
        "s": np.full_like(t, 0.02),
        "mu": np.full_like(t, 0.3),
        "mu_max": limit,
        "s_opt": np.full_like(t, 0.01),
    }
    std = np.full_like(t, 0.008)
    m = score_run(t, limit + std * rng.standard_normal(t.size), std, tr)
    assert m.overclaimed == pytest.approx(GAUSSIAN_OVERCLAIM, abs=0.002)


def test_a_limit_below_the_transmitted_adhesion_is_refuted() -> None:
    est = np.where(T < 6.0, 0.4, 0.25)  # below mu = 0.3 from 6 s on
    m = score_run(T, est, np.full_like(T, 0.01), truth())
    assert m.refuted == pytest.approx(((T >= 6.0).sum()) / (T > 2.0).sum(), abs=0.002)
    assert "refuted" in verdict(m, clean=False).failures


def test_only_the_excited_part_counts() -> None:
    est = np.where(T <= 2.0, 0.1, 0.4)  # wrong only before excitation
    m = score_run(T, est, np.full_like(T, 0.004), truth())
    assert m.median_error == 0.0 and m.coverage == 1.0


def test_follow_time_of_a_surface_change() -> None:
    true = np.where(T < 5.0, 0.4, 0.2)
    est = np.where(T < 5.0, 0.4, np.where(T < 6.5, 0.3, 0.2))  # follows 1.5 s late
    m = score_run(T, est, np.full_like(T, 0.01), truth(true), change_stamps=(5.0,))
    assert m.follow_time == pytest.approx(1.5, abs=0.011)
    never = np.where(T < 5.0, 0.4, 0.3)
    assert score_run(T, never, never * 0.01, truth(true), change_stamps=(5.0,)).follow_time == (
        math.inf
    )


def test_follow_time_needs_the_limit_to_stay() -> None:
    error = np.zeros_like(T)
    error[(T > 7.0) & (T < 7.2)] = 0.2  # a late excursion: followed only after it
    assert follow_time(T, error, (5.0,)) == pytest.approx(2.2, abs=0.011)
    assert follow_time(T, np.zeros_like(T), (5.0,)) == pytest.approx(0.0, abs=0.011)
    assert math.isnan(follow_time(T, error, ()))


def test_nothing_excited_fails_every_criterion() -> None:
    tr = truth()
    tr["s"] = np.zeros_like(T)
    m = score_run(T, np.full_like(T, 0.4), np.full_like(T, 0.01), tr)
    assert m.excited == 0 and math.isnan(m.coverage)
    assert set(verdict(m, clean=True).failures) == {
        "coverage",
        "error",
        "refuted",
        "sharpness",
        "z_spread",
    }


def test_sharpness_thresholds_depend_on_clean() -> None:
    m = RunMetrics(100, 100, 0.01, 0.95, 0.0, math.nan, 0.10, 1.0, 0.0, 0, 0.0)
    assert verdict(m, clean=False).passed
    assert verdict(m, clean=True).failures == ("sharpness",)
    wide = RunMetrics(100, 100, 0.01, 0.95, 0.0, math.nan, 0.16, 1.0, 0.0, 0, 0.0)
    assert verdict(wide, clean=False).failures == ("sharpness",)


def test_lengths_must_match() -> None:
    with pytest.raises(ValueError, match="differ in length"):
        score_run(T, T[:-1], T, truth())
