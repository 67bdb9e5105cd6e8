"""The adhesion limit of an uncertain creep curve: the compiled kernels against filterpy and
numpy, and the propagated limit against the full analysis of adhesion_limit."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONTACT
from filterpy.kalman import MerweScaledSigmaPoints, unscented_transform
from scipy.stats import truncnorm

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.limit_propagation import (
    PLATEAU_SHARE,
    LimitEstimate,
    LimitPropagator,
    peak_moments,
    sigma_points,
)
from wheel_rail_adhesion.physics.friction_laws import make_friction_law
from wheel_rail_adhesion.physics.peak import model_adhesion_limit
from wheel_rail_adhesion.physics.polach import PolachModel, polach_adhesion

RNG = np.random.default_rng(20261212)


def _random_covariance(n: int, scale: float = 0.3) -> np.ndarray:
    a = RNG.normal(size=(n, n)) * scale
    return a @ a.T + 1e-3 * np.eye(n)


def _unbounded(curve: CreepCurve, values: dict[str, float]) -> np.ndarray:
    return np.array([p.to_unbounded(values[p.name]) for p in curve.parameters])


@pytest.mark.parametrize("n", [1, 4, 7])
def test_sigma_points_are_filterpys(n: int) -> None:
    mean, cov = RNG.normal(size=n), _random_covariance(n)
    points = MerweScaledSigmaPoints(n, alpha=1.0, beta=2.0, kappa=0.0)
    expected = points.sigma_points(mean, cov)
    assert sigma_points(mean, cov, float(n)) == pytest.approx(expected, rel=1e-12, abs=1e-14)


def test_sigma_points_refuse_an_indefinite_covariance() -> None:
    cov = _random_covariance(3)
    cov[0, 0] = -1.0
    with pytest.raises(np.linalg.LinAlgError):
        sigma_points(np.zeros(3), cov, 3.0)


def _reference_moments(friction, grid, ratio, k_a, k_s, wm, wc):
    """The same quantities, the slow way: numpy's argmax, the vertex of np.polyfit through
    the three points around it in ln s, and filterpy's unscented_transform."""
    mu = polach_adhesion(grid, friction, ratio, k_a[:, None], k_s[:, None])
    peaks = []
    for row in mu:
        i = int(np.clip(np.argmax(row), 1, len(row) - 2))
        x = np.log(grid[i - 1 : i + 2])
        c2, c1, c0 = np.polyfit(x - x[1], row[i - 1 : i + 2], 2)
        d = np.clip(-c1 / (2.0 * c2), x[0] - x[1], x[2] - x[1])
        peaks.append((max(c0 + c1 * d + c2 * d * d, row[i]), grid[i] * np.exp(d)))
    mean, cov = unscented_transform(np.array(peaks), wm, wc)
    return mean, np.diag(cov)


def test_peak_moments_match_numpy_and_filterpys_unscented_transform() -> None:
    n, rows = 4, 9
    grid = np.geomspace(1e-4, 0.4, 48)
    points = MerweScaledSigmaPoints(n, alpha=1.0, beta=2.0, kappa=0.0)
    law = make_friction_law("polach_exponential", mu0=0.4, A=0.4, B=0.5)
    mu0 = RNG.uniform(0.2, 0.5, size=(rows, 1))
    friction = np.ascontiguousarray(mu0 / 0.4 * law.value(grid * 30.0))
    k_a = RNG.uniform(0.2, 1.0, size=rows)
    k_s = RNG.uniform(0.05, 0.4, size=rows)
    ratio = CreepCurve("polach_exponential", CONTACT).stiffness_ratio
    step = float(np.log(grid[1] / grid[0]))
    (limit, limit_var), (creep, creep_var), plateau = peak_moments(
        friction, grid, ratio, k_a, k_s, step, points.Wm, points.Wc, PLATEAU_SHARE
    )
    mean, var = _reference_moments(friction, grid, ratio, k_a, k_s, points.Wm, points.Wc)
    assert (limit, creep) == pytest.approx(tuple(mean), rel=1e-9)
    assert (limit_var, creep_var) == pytest.approx(tuple(var), rel=1e-7)
    assert limit_var > 0.0 and creep_var > 0.0
    # the mean curve's (row 0) plateau: where it first reaches the share of its peak,
    # interpolated in ln s between the grid points around it
    row = polach_adhesion(grid, friction[0], ratio, k_a[0], k_s[0])
    level = (
        PLATEAU_SHARE
        * _reference_moments(friction[:1], grid, ratio, k_a[:1], k_s[:1], np.ones(1), np.ones(1))[
            0
        ][0]
    )
    j = int(np.argmax(row >= level))
    expected = np.exp(np.interp(level, row[j - 1 : j + 1], np.log(grid[j - 1 : j + 1])))
    assert plateau == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize(
    ("law", "values"),
    [
        ("polach_exponential", {"mu0": 0.42, "A": 0.35, "B": 0.6}),
        ("rational", None),
        ("savkoor", None),
    ],
)
def test_a_certain_curve_has_the_limit_of_the_full_analysis(law: str, values) -> None:
    curve = CreepCurve(law, CONTACT)
    params = {p.name: p.default for p in curve.parameters} | (values or {})
    params |= {"k_A": 0.7, "k_S": 0.25}
    propagator = LimitPropagator(curve)
    lim = propagator.propagate(_unbounded(curve, params), np.eye(curve.dim) * 1e-12, 35.0)
    friction = make_friction_law(
        law, **{k: v for k, v in params.items() if k not in ("k_A", "k_S")}
    )
    full = model_adhesion_limit(
        PolachModel(CONTACT, 0.7, 0.25), friction, 35.0, creepage_min=1e-4, creepage_max=0.4
    )
    assert lim.adhesion_limit == pytest.approx(float(full.adhesion_max), rel=2e-4)
    assert lim.optimal_creepage == pytest.approx(float(full.optimal_creepage), rel=0.05)
    assert lim.adhesion_limit_std < 1e-5


def test_a_flat_topped_curve_reaches_its_limit_well_before_s_opt() -> None:
    """The plateau creepage of a certain curve is where the full analysis's curve, on a fine
    grid, first transmits PLATEAU_SHARE of its peak (to a tenth of a grid step), below
    s_opt; the further below, the flatter the curve's top (friction that hardly falls with
    the sliding speed, B small, against one that falls quickly)."""
    curve = CreepCurve("polach_exponential", CONTACT)
    propagator = LimitPropagator(curve)
    fine = np.geomspace(1e-4, 0.4, 20_000)
    shares = []
    for falling in (0.02, 2.0):
        params = {"mu0": 0.4, "A": 0.4, "B": falling, "k_A": 0.7, "k_S": 0.25}
        lim = propagator.propagate(_unbounded(curve, params), np.eye(curve.dim) * 1e-12, 35.0)
        law = make_friction_law("polach_exponential", mu0=0.4, A=0.4, B=falling)
        mu = PolachModel(CONTACT, 0.7, 0.25).adhesion(fine, 35.0, law)
        expected = float(fine[int(np.argmax(mu >= PLATEAU_SHARE * mu.max()))])
        assert lim.plateau_creepage == pytest.approx(expected, rel=0.02)
        shares.append(lim.plateau_creepage / lim.optimal_creepage)
    flat, steep = shares
    assert flat < steep < 1.0


def test_the_plateau_share_is_a_brackets_spread() -> None:
    """Within PLATEAU_SHARE of its peak the curve counts as at its peak, as a bracketed peak
    counts as shown within BRACKET_SPREAD."""
    from wheel_rail_adhesion.estimation.trust import BRACKET_SPREAD

    assert pytest.approx(1.0 - BRACKET_SPREAD) == PLATEAU_SHARE


def test_spread_of_the_limit_grows_with_the_covariance() -> None:
    curve = CreepCurve("polach_exponential", CONTACT)
    propagator = LimitPropagator(curve)
    mean = curve.prior_mean()
    stds = [
        propagator.propagate(mean, np.eye(curve.dim) * v, 30.0).adhesion_limit_std
        for v in (1e-6, 1e-4, 1e-2)
    ]
    assert stds[0] < stds[1] < stds[2]
    assert stds[1] / stds[0] == pytest.approx(10.0, rel=0.05)  # linear for small spreads


def test_a_law_constant_in_sliding_speed_broadcasts_to_the_grid() -> None:
    curve = CreepCurve("coulomb", CONTACT)
    params = {"c": 0.3, "k_A": 0.7, "k_S": 0.25}
    lim = LimitPropagator(curve).propagate(
        _unbounded(curve, params), np.eye(curve.dim) * 1e-12, 30.0
    )
    # Coulomb's curve never falls: the limit lies at the grid's last creepage, just below c,
    # the curve's own numpy value there (to the rounding of the compiled kernel)
    assert lim.optimal_creepage == pytest.approx(0.4)
    grid = propagator_grid(curve)
    last_two = curve.adhesion(_unbounded(curve, params), grid[-2:], 30.0)
    assert last_two[0] < last_two[1] < 0.3
    assert lim.adhesion_limit == pytest.approx(last_two[1], rel=1e-9)
    assert lim.adhesion_limit_std < 1e-5
    # no peak on the grid: s_opt is only bounded below, and its sigma says so
    assert lim.optimal_creepage_std >= lim.optimal_creepage


def propagator_grid(curve: CreepCurve) -> np.ndarray:
    """The creepage grid [-] of the propagator's peak search."""
    return LimitPropagator(curve)._grid


def test_a_curve_rising_to_the_grid_end_has_its_last_grid_value_as_limit() -> None:
    curve = CreepCurve("coulomb", CONTACT)
    u = _unbounded(curve, {"c": 0.3, "k_A": 0.7, "k_S": 0.25})
    lim = LimitPropagator(curve).propagate(u, np.eye(curve.dim) * 1e-12, 30.0)
    expected = float(curve.adhesion(u, propagator_grid(curve)[-1], 30.0))
    assert lim.adhesion_limit == pytest.approx(expected, rel=1e-6)


def test_a_covariance_made_indefinite_by_rounding_is_nudged() -> None:
    curve = CreepCurve("polach_exponential", CONTACT)
    propagator = LimitPropagator(curve)
    mean = curve.prior_mean()
    v = np.full(curve.dim, 0.1)
    singular = np.outer(v, v) - 1e-15 * np.eye(curve.dim)  # rank one, a hair below zero
    lim = propagator.propagate(mean, singular, 30.0)
    exact = propagator.propagate(mean, np.outer(v, v), 30.0)  # the same, exactly rank one
    assert lim.adhesion_limit == pytest.approx(exact.adhesion_limit, rel=1e-6)
    assert lim.adhesion_limit_std == pytest.approx(exact.adhesion_limit_std, rel=1e-6)
    assert lim.adhesion_limit_std > 0.01  # the spread along v is kept, not nudged away


def test_friction_scale_is_a_law_with_scaled_friction() -> None:
    curve = CreepCurve("coulomb", CONTACT)
    propagator = LimitPropagator(curve)
    params = {"c": 0.3, "k_A": 0.55, "k_S": 0.25}
    halved = params | {"c": 0.15}
    cov = np.eye(curve.dim) * 1e-10
    scaled = propagator.propagate(_unbounded(curve, params), cov, 30.0, friction_scale=0.5)
    expected = propagator.propagate(_unbounded(curve, halved), cov, 30.0)
    assert scaled.adhesion_limit == pytest.approx(expected.adhesion_limit, rel=1e-9)
    assert scaled.optimal_creepage == pytest.approx(expected.optimal_creepage, rel=1e-9)
    assert scaled.adhesion_limit < 0.15


def test_a_scaled_limit_scales_its_std_and_adds_a_spread_in_quadrature() -> None:
    lim = LimitEstimate(-0.2, 0.01, 0.01, 0.002)
    assert lim.scaled(1.0) is lim
    out = lim.scaled(1.5, spread=0.02)
    assert out.adhesion_limit == pytest.approx(-0.3)
    assert out.adhesion_limit_std == pytest.approx(np.hypot(0.015, 0.02))
    assert (out.optimal_creepage, out.optimal_creepage_std) == (0.01, 0.002)


@pytest.mark.parametrize(("mean", "std"), [(0.9, 0.3), (1.3, 1.3), (0.98, 0.05), (-0.8, 0.5)])
def test_a_limit_cut_to_its_physical_range_has_the_truncated_normals_moments(
    mean: float, std: float
) -> None:
    """Known answer: scipy's truncated normal on 0 <= |mu_max| <= 1 (the sign kept)."""
    lim = LimitEstimate(mean, std, 0.01, 0.002)
    cut = lim.below(1.0)
    a, b = (0.0 - abs(mean)) / std, (1.0 - abs(mean)) / std
    expected_mean, expected_var = truncnorm.stats(a, b, loc=abs(mean), scale=std, moments="mv")
    assert abs(cut.adhesion_limit) == pytest.approx(float(expected_mean), rel=1e-9)
    assert cut.adhesion_limit_std == pytest.approx(float(np.sqrt(expected_var)), rel=1e-9)
    assert np.sign(cut.adhesion_limit) == np.sign(mean)
    assert 0.0 < abs(cut.adhesion_limit) < min(abs(mean), 1.0) and cut.adhesion_limit_std < std
    assert (cut.optimal_creepage, cut.optimal_creepage_std) == (0.01, 0.002)


def test_a_limit_far_below_the_ceiling_is_not_cut_and_one_beyond_it_is_the_ceiling() -> None:
    inside = LimitEstimate(0.4, 0.5, 0.01, 0.002)
    assert inside.below(1.0) is inside  # the ceiling more than one sigma away
    beyond = LimitEstimate(3.0, 0.01, 0.01, 0.002).below(1.0)
    assert beyond.adhesion_limit == 1.0 and beyond.adhesion_limit_std == 0.01
