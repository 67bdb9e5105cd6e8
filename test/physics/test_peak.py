"""Adhesion limit on falling, recovering, monotone and plateau curves, one set or many."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.physics.fastsim import FastSim
from wheel_rail_adhesion.physics.friction_laws import Coulomb, PolachExponential
from wheel_rail_adhesion.physics.peak import adhesion_limit, model_adhesion_limit
from wheel_rail_adhesion.physics.polach import PolachModel

CONTACT = ContactPatch(semi_axis_a=0.0065, semi_axis_b=0.0055, normal_load=63765.0)
V = 55.0


def _sets(n: int = 15, seed: int = 3) -> np.ndarray:
    """n random (mu0, A, B) parameter sets of a falling law."""
    rng = np.random.default_rng(seed)
    return np.stack(
        [rng.uniform(0.2, 0.5, n), rng.uniform(0.3, 0.6, n), rng.uniform(0.1, 0.8, n)], axis=-1
    )


def _dense_peak(curve, lo: float = 1e-5, hi: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Reference: the maximum over 200 001 log-spaced points (0.005 % apart)."""
    s = np.geomspace(lo, hi, 200_001)
    mu = np.asarray(curve(s))
    return mu.max(axis=-1), s[mu.argmax(axis=-1)]


def _bumps(s: np.ndarray, peaks: list[tuple[float, float]], width: float = 1.0) -> np.ndarray:
    """Gaussian bumps in log s, far apart: maxima (value, creepage) exactly at ``peaks``."""
    x = np.log(s)
    return sum(h * np.exp(-(((x - math.log(c)) / width) ** 2)) for h, c in peaks)


def test_falling_curve_peak_matches_a_dense_search() -> None:
    model = PolachModel(CONTACT, 0.3, 0.1)
    law = PolachExponential.from_vector(_sets()[:, None, :])

    def curve(s: np.ndarray) -> np.ndarray:
        return model.adhesion(s, V, law)

    limit = adhesion_limit(curve)
    mu_ref, s_ref = _dense_peak(curve)
    assert limit.adhesion_max.shape == (15,) and not limit.saturating.any()
    assert limit.adhesion_max == pytest.approx(mu_ref, rel=1e-4)
    assert limit.optimal_creepage == pytest.approx(s_ref, rel=3e-3)
    assert limit.first_peak == pytest.approx(limit.adhesion_max, rel=0.0)
    assert limit.first_peak_creepage == pytest.approx(limit.optimal_creepage, rel=0.0)


def test_recovering_curve_reports_first_peak_below_the_global_one() -> None:
    peaks = [(0.30, 2e-3), (0.36, 0.1)]  # valley between, second peak higher

    def curve(s: np.ndarray) -> np.ndarray:
        return _bumps(s, peaks)

    limit = adhesion_limit(curve)
    assert not limit.saturating
    assert limit.first_peak == pytest.approx(0.30, rel=1e-4)
    assert limit.first_peak_creepage == pytest.approx(2e-3, rel=3e-3)
    assert limit.adhesion_max == pytest.approx(0.36, rel=1e-4)
    assert limit.optimal_creepage == pytest.approx(0.1, rel=3e-3)
    assert limit.first_peak < limit.adhesion_max


def test_lower_second_peak_leaves_the_first_one_global() -> None:
    limit = adhesion_limit(lambda s: _bumps(s, [(0.32, 3e-3), (0.25, 0.12)]))
    assert limit.adhesion_max == limit.first_peak == pytest.approx(0.32, rel=1e-4)
    assert limit.optimal_creepage == pytest.approx(3e-3, rel=3e-3)


def test_curve_still_rising_at_the_end_reports_the_end_as_global_maximum() -> None:
    def curve(s: np.ndarray) -> np.ndarray:
        return _bumps(s, [(0.3, 1e-3)]) + 0.8 * s  # recovers beyond 0.3 and keeps rising

    limit = adhesion_limit(curve, creepage_max=0.5)
    assert not limit.saturating
    assert limit.optimal_creepage == 0.5
    assert limit.adhesion_max == pytest.approx(float(curve(np.array([0.5]))[0]))
    assert limit.first_peak_creepage == pytest.approx(1e-3, rel=3e-3)


def test_monotone_coulomb_curve_saturates_at_its_end_value_and_99_percent_creepage() -> None:
    model, f = PolachModel(CONTACT, 1.0, 1.0), 0.3
    limit = model_adhesion_limit(model, Coulomb(c=f), V)
    end = float(model.adhesion(0.5, V, Coulomb(c=f)))
    assert limit.saturating
    assert limit.adhesion_max == pytest.approx(end, rel=1e-15)
    # 99 % creepage in closed form: (2/pi)(eps/(1+eps^2) + arctan eps) = 0.99 end/f
    eps = brentq(
        lambda e: 2.0 / math.pi * (e / (1 + e * e) + math.atan(e)) - 0.99 * end / f,
        1e-6,
        1e6,
        xtol=1e-15,
    )
    assert limit.optimal_creepage == pytest.approx(eps * f / model.stiffness_ratio, rel=1e-4)
    assert limit.first_peak_creepage == limit.optimal_creepage


def test_plateau_is_saturation_not_a_peak() -> None:
    limit = adhesion_limit(lambda s: np.minimum(50.0 * s, 0.3))
    assert limit.saturating and limit.adhesion_max == 0.3
    # kink at s = 0.006: the 99 % point 0.00594 within the refined bracket
    assert limit.optimal_creepage == pytest.approx(0.99 * 0.3 / 50.0, rel=0.01)


def test_curve_falling_from_the_start_reports_its_first_point() -> None:
    limit = adhesion_limit(lambda s: 0.3 - s, creepage_min=1e-3)
    assert not limit.saturating
    assert limit.optimal_creepage == pytest.approx(1e-3)
    assert limit.adhesion_max == pytest.approx(0.299) == limit.first_peak


def test_vectorised_over_sets_equals_a_loop() -> None:
    sets = _sets()
    model = PolachModel(CONTACT, 0.3, 0.1)
    batch = model_adhesion_limit(model, PolachExponential.from_vector(sets), V)
    for i, params in enumerate(sets):
        one = model_adhesion_limit(model, PolachExponential(*params), V)
        for field in (
            "adhesion_max",
            "optimal_creepage",
            "first_peak",
            "first_peak_creepage",
            "saturating",
        ):
            assert getattr(batch, field)[i] == pytest.approx(getattr(one, field), rel=1e-12)
    # mixed batch: saturating and falling curves side by side
    mixed = np.array([[0.3, 1.0, 0.5], [0.3, 0.4, 0.5]])  # A = 1: constant friction
    limit = model_adhesion_limit(
        PolachModel(CONTACT, 1.0, 1.0), PolachExponential.from_vector(mixed), V
    )
    assert limit.saturating.tolist() == [True, False]


def test_model_limit_works_for_fastsim_too() -> None:
    law = PolachExponential(mu0=0.3, A=0.4, B=0.2)
    fs = model_adhesion_limit(
        FastSim(CONTACT), law, V, creepage_max=0.2, points=32, flat_tolerance=1e-6
    )
    polach = model_adhesion_limit(PolachModel(CONTACT, 1.0, 1.0), law, V, creepage_max=0.2)
    assert not fs.saturating
    assert fs.adhesion_max == pytest.approx(polach.adhesion_max, rel=0.1)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"creepage_min": 0.0},
        {"creepage_min": 0.6},
        {"points": 4},
        {"saturation_fraction": 1.5},
    ],
)
def test_rejects_bad_arguments(kwargs: dict) -> None:
    with pytest.raises(ValueError):
        adhesion_limit(lambda s: s, **kwargs)


def test_rejects_curves_of_the_wrong_shape_or_non_finite() -> None:
    with pytest.raises(ValueError, match="shape"):
        adhesion_limit(lambda s: s[:-1])
    with pytest.raises(ValueError, match="non-finite"):
        adhesion_limit(lambda s: np.where(s > 0.1, np.nan, s))
