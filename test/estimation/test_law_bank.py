"""LawBank: model probabilities from the filters' likelihoods, the mixture of their limits,
and the bank of one law as the single-law estimator."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONTACT

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.law_bank import LawBank, _mixture
from wheel_rail_adhesion.estimation.limit_propagation import LimitPropagator
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement

SPEED = 30.0


def curves(*laws: str) -> list[CreepCurve]:
    return [CreepCurve(law, CONTACT, slip_area_ratio=1.0) for law in laws]


def measurements(
    curve: CreepCurve, values: dict[str, float], n: int = 300, seed: int = 3
) -> list[AdhesionMeasurement]:
    """A braking that sweeps the creepage up past the peak of ``curve`` at ``values``."""
    u = np.array([p.to_unbounded(values[p.name]) for p in curve.parameters])
    s = np.geomspace(2e-4, 0.05, n)
    mu = curve.adhesion(u, s, SPEED) + np.random.default_rng(seed).normal(0.0, 0.002, n)
    return [
        AdhesionMeasurement(0.02 * i, "a1", SPEED, float(si), 5e-9, float(mi), 4e-6)
        for i, (si, mi) in enumerate(zip(s, mu, strict=True))
    ]


RATIONAL = {"a": 0.6, "b": 0.12, "c": 0.15, "k_A": 0.8}  # f(0) = 0.35, falls to 0.15


def test_the_law_that_made_the_data_wins() -> None:
    bank = LawBank(curves("polach_exponential", "rational"))
    assert bank.probabilities == pytest.approx([0.5, 0.5])
    for m in measurements(bank.filters[1].curve, RATIONAL):
        bank.update(m)
    assert bank.probabilities.sum() == pytest.approx(1.0)
    assert bank.probabilities[1] > 0.9
    limit = bank.limit(SPEED)
    assert limit.friction_law == "rational" and limit.law_probability > 0.9


def test_a_law_that_lost_keeps_the_switching_floor() -> None:
    bank = LawBank(curves("polach_exponential", "rational", "coulomb"), switch_probability=0.003)
    for m in measurements(bank.filters[1].curve, RATIONAL):
        bank.update(m)
    assert bank.probabilities.min() >= 0.003 / 3 - 1e-15  # it can win again later


def test_the_bank_limit_is_the_mixture_of_the_filters_limits() -> None:
    bank = LawBank(curves("polach_exponential", "rational"))
    for m in measurements(bank.filters[1].curve, RATIONAL, n=40):
        bank.update(m)
    p = bank.probabilities
    assert 0.01 < p[0] < 0.99  # both still count
    singles = [
        LimitPropagator(f.curve).propagate(f.mean, f.covariance, SPEED) for f in bank.filters
    ]
    m = np.array([s.adhesion_limit for s in singles])
    sd = np.array([s.adhesion_limit_std for s in singles])
    mean = float(p @ m)
    std = float(np.sqrt(p @ (sd**2 + (m - mean) ** 2)))
    limit = bank.limit(SPEED).limit
    assert limit.adhesion_limit == pytest.approx(mean, rel=1e-12)
    assert limit.adhesion_limit_std == pytest.approx(std, rel=1e-12)
    assert limit.adhesion_limit_std >= min(sd)  # disagreement widens, never narrows


def test_mixture_of_gaussians() -> None:
    mean, std = _mixture([0.3, 0.4], [0.01, 0.02], np.array([0.25, 0.75]))
    assert mean == pytest.approx(0.375)
    var = 0.25 * (0.01**2 + 0.075**2) + 0.75 * (0.02**2 + 0.025**2)
    assert std == pytest.approx(np.sqrt(var))


def test_a_bank_of_one_law_is_the_single_law_filter() -> None:
    bank = LawBank(curves("polach_exponential"))
    for m in measurements(
        bank.filters[0].curve, {"mu0": 0.4, "A": 0.4, "B": 0.6, "k_A": 0.8}, n=60
    ):
        bank.update(m)
    f = bank.filters[0]
    limit = bank.limit(SPEED)
    assert (limit.friction_law, limit.law_probability) == ("polach_exponential", 1.0)
    assert limit.limit == LimitPropagator(f.curve).propagate(f.mean, f.covariance, SPEED)


def test_reset_returns_to_the_priors_and_equal_odds() -> None:
    bank = LawBank(curves("polach_exponential", "rational"))
    for m in measurements(bank.filters[1].curve, RATIONAL, n=50):
        bank.update(m)
    bank.reset()
    assert bank.probabilities == pytest.approx([0.5, 0.5])
    for f in bank.filters:
        assert f.mean == pytest.approx(f.curve.prior_mean())


def test_a_bank_needs_laws_and_a_sane_switching_probability() -> None:
    with pytest.raises(ValueError, match="at least one"):
        LawBank([])
    with pytest.raises(ValueError, match="switch_probability"):
        LawBank(curves("coulomb"), switch_probability=1.0)
