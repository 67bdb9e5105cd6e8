"""Friction laws against their equations (the review's eqs. 1-13, Polach 2005, Bochet)."""

from __future__ import annotations

import numpy as np
import pytest

from wheel_rail_adhesion.physics.friction_laws import (
    BOCHET_PRESETS,
    FRICTION_LAWS,
    Bochet,
    Coulomb,
    Exponential,
    FrictionLaw,
    Gimenez,
    KraftFingberg,
    LinearCoulomb,
    PolachExponential,
    Rational,
    Savkoor,
    StaticKineticCoulomb,
    Zhang,
    make_friction_law,
)

V = 30.0  # vehicle speed [m/s] for the speed-dependent law
W = np.array([0.0, 0.05, 0.3, 1.0, 2.5, 7.0, 15.0, 40.0])  # sliding speeds [m/s]

# One non-default parameter set per law, away from kinks for the derivative check.
SAMPLES: dict[str, FrictionLaw] = {
    "coulomb": Coulomb(c=0.27),
    "static_kinetic_coulomb": StaticKineticCoulomb(f_static=0.4, f_kinetic=0.31),
    "linear_coulomb": LinearCoulomb(a=0.35, b=0.02, c=0.2),
    "gimenez": Gimenez(f_s=0.35, f_d=0.2, v_c=7.5),
    "rational": Rational(a=4.0, b=0.6, c=0.12),
    "bochet": Bochet(f_s=0.31, k=0.05),
    "zhang": Zhang(),
    "kraft_fingberg": KraftFingberg(a1=3.0, a2=2.0, b1=0.4, b2=0.1, c=0.08),
    "exponential": Exponential(a=0.25, b=0.4, c=0.1),
    "polach_exponential": PolachExponential(mu0=0.5, A=0.35, B=0.7),
    "savkoor": Savkoor(f0=0.12, f_m=0.4, h=0.8, v_m=0.6),
}


def test_every_registered_law_has_a_sample() -> None:
    assert set(SAMPLES) == set(FRICTION_LAWS)


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_derivative_matches_numerical_derivative_of_value(name: str) -> None:
    law = SAMPLES[name]
    w = np.array([0.02, 0.4, 1.3, 3.1, 9.0, 25.0])  # no kink of the sample laws here
    h = 1e-6 * (1.0 + w)
    numeric = (law.value(w + h, V) - law.value(w - h, V)) / (2.0 * h)
    assert law.derivative(w, V) == pytest.approx(numeric, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_value_is_even_in_sliding_speed(name: str) -> None:
    law = SAMPLES[name]
    assert law.value(-W, V) == pytest.approx(law.value(W, V), rel=1e-15)


@pytest.mark.parametrize(
    "name",
    [
        "linear_coulomb",
        "gimenez",
        "rational",
        "bochet",
        "zhang",
        "kraft_fingberg",
        "exponential",
        "polach_exponential",
    ],
)
def test_falling_laws_never_rise(name: str) -> None:
    law = SAMPLES[name]
    w = np.linspace(0.0, 60.0, 601)
    assert np.all(law.derivative(w, V) <= 0.0)
    assert np.all(np.diff(law.value(w, V)) <= 1e-15)


def test_coulomb_is_constant() -> None:
    law = Coulomb(c=0.27)
    assert law.value(W) == pytest.approx(np.full(W.shape, 0.27))
    assert np.all(law.derivative(W) == 0.0)
    assert law.static_value == law.asymptote == pytest.approx(0.27)


def test_static_kinetic_coulomb_switches_at_the_onset_of_sliding() -> None:
    law = StaticKineticCoulomb(f_static=0.4, f_kinetic=0.31)
    assert law.value(0.0) == pytest.approx(0.4)
    assert law.value(W[1:]) == pytest.approx(np.full(W.size - 1, 0.31))
    with pytest.raises(ValueError, match="f_static"):
        StaticKineticCoulomb(f_static=0.2, f_kinetic=0.3)


def test_linear_coulomb_falls_linearly_then_stays_at_c() -> None:
    law = LinearCoulomb(a=0.35, b=0.02, c=0.2)
    v_c = (0.35 - 0.2) / 0.02
    assert law.characteristic_speed == pytest.approx(v_c)
    w = np.array([0.0, 1.0, 5.0, v_c - 1e-9])
    assert law.value(w) == pytest.approx(0.35 - 0.02 * w)
    assert law.value([v_c + 0.1, 100.0]) == pytest.approx([0.2, 0.2])
    assert law.derivative([1.0, v_c + 1.0]) == pytest.approx([-0.02, 0.0])
    with pytest.raises(ValueError, match="a"):
        LinearCoulomb(a=0.1, b=0.02, c=0.2)


def test_gimenez_is_linear_coulomb_with_a_fs_b_slope_c_fd() -> None:
    g = Gimenez(f_s=0.35, f_d=0.2, v_c=7.5)
    lin = g.to_linear_coulomb()
    assert (lin.a, lin.b, lin.c) == pytest.approx((0.35, (0.35 - 0.2) / 7.5, 0.2))
    w = np.linspace(0.0, 20.0, 81)
    assert g.value(w) == pytest.approx(lin.value(w), abs=1e-15)
    kink = np.array([7.5 - 1e-9, 7.5 + 1e-9])  # also the same slope on both sides of v_c
    assert g.derivative(kink) == pytest.approx(lin.derivative(kink), abs=1e-15)
    assert g.derivative(kink)[0] == pytest.approx(-0.02) and g.derivative(kink)[1] == 0.0
    assert lin.characteristic_speed == pytest.approx(7.5)
    flat = Gimenez(f_s=0.3, f_d=0.3, v_c=1e-3)  # no fall at all: Coulomb
    assert flat.value(w) == pytest.approx(np.full_like(w, 0.3), abs=1e-15)


def test_rational_static_value_asymptote_and_slope() -> None:
    law = Rational(a=4.0, b=0.6, c=0.12)
    assert law.value(0.0) == pytest.approx(0.12 + 0.6 / 4.0)
    assert law.asymptote == pytest.approx(0.12, abs=1e-9)
    assert law.derivative(0.0) == pytest.approx(-0.6 / 16.0)


def test_bochet_presets_and_rational_identity() -> None:
    assert BOCHET_PRESETS == {"very_dry": 0.31, "dry": 0.22, "moist": 0.14}
    for condition, f_s in BOCHET_PRESETS.items():
        law = Bochet.preset(condition)
        assert (law.f_s, law.k) == (f_s, 0.03)
        assert law.value(10.0) == pytest.approx(f_s / 1.3)
    with pytest.raises(ValueError, match="very_dry"):
        Bochet.preset("icy")
    law = Bochet(f_s=0.31, k=0.05)
    rational = law.to_rational()
    assert (rational.a, rational.b, rational.c) == pytest.approx((20.0, 6.2, 0.0))
    assert law.value(W) == pytest.approx(rational.value(W), rel=1e-14)


def test_exponential_static_value_asymptote_and_slope() -> None:
    law = Exponential(a=0.25, b=0.4, c=0.1)
    assert law.value(0.0) == pytest.approx(0.35)
    assert law.asymptote == pytest.approx(0.1)
    assert law.derivative(0.0) == pytest.approx(-0.25 * 0.4)


def test_polach_exponential_is_exponential_with_a_mu0_times_1_minus_a() -> None:
    law = PolachExponential(mu0=0.5, A=0.35, B=0.7)
    e = law.to_exponential()
    assert (e.a, e.b, e.c) == pytest.approx((0.5 * 0.65, 0.7, 0.5 * 0.35))
    assert law.value(W) == pytest.approx(e.value(W), rel=1e-14)
    assert law.static_value == pytest.approx(0.5)
    assert law.asymptote == pytest.approx(0.5 * 0.35)


def test_kraft_fingberg_limits() -> None:
    law = KraftFingberg(a1=3.0, a2=2.0, b1=0.4, b2=0.1, c=0.08)
    assert law.value(0.0) == pytest.approx(0.08 + 0.4 / 3.0 + 0.1 / 2.0)
    assert law.asymptote == pytest.approx(0.08, abs=1e-9)


def test_savkoor_peaks_at_v_m_and_returns_to_f0() -> None:
    law = Savkoor(f0=0.12, f_m=0.4, h=0.8, v_m=0.6)
    assert law.value(0.6) == pytest.approx(0.4)
    assert law.derivative(0.6) == pytest.approx(0.0, abs=1e-12)
    assert law.value([1e-12, 1e12]) == pytest.approx([0.12, 0.12], abs=1e-3)
    assert law.derivative(0.3) > 0.0 > law.derivative(1.2)


def test_zhang_needs_the_vehicle_speed_and_follows_its_terms() -> None:
    law = Zhang(
        c=0.05, f_s0=0.25, f_s1=-2e-3, f_s2=1e-5, alpha_0=0.05, alpha_1=2e-3, alpha_2=1e-3, v_b=30.0
    )
    with pytest.raises(ValueError, match="vehicle speed"):
        law.value(1.0)
    for speed in (10.0, 50.0):
        f_s = 0.25 - 2e-3 * speed + 1e-5 * speed**2
        alpha = 0.05 + 2e-3 * min(speed, 30.0) + 1e-3 * max(speed - 30.0, 0.0)
        assert law.value(0.0, speed) == pytest.approx(0.05 + f_s)
        assert law.value(4.0, speed) == pytest.approx(0.05 + f_s / (1.0 + alpha * 4.0))


@pytest.mark.parametrize(
    ("cls", "kwargs"),
    [
        (Coulomb, {"c": 2.0}),
        (Coulomb, {"c": -0.1}),
        (Coulomb, {"c": float("nan")}),
        (Exponential, {"b": -1.0}),
        (Rational, {"a": 0.0}),
        (PolachExponential, {"A": 1.5}),
    ],
)
def test_out_of_bounds_parameters_raise(cls: type[FrictionLaw], kwargs: dict) -> None:
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        cls(**kwargs)


def test_registry_builds_by_name_and_rejects_unknowns() -> None:
    law = make_friction_law("exponential", a=0.2, b=0.3, c=0.1)
    assert isinstance(law, Exponential) and law.b == 0.3
    with pytest.raises(ValueError, match=r"known laws: .*coulomb"):
        make_friction_law("stribeck")
    with pytest.raises(ValueError, match="unknown parameter"):
        make_friction_law("coulomb", mu=0.3)
    for name, cls in FRICTION_LAWS.items():
        assert cls.name == name and make_friction_law(name).name == name


def test_array_parameters_broadcast_like_a_loop_over_sets() -> None:
    sets = np.array([[0.4, 0.3, 0.5], [0.3, 0.5, 0.2], [0.25, 0.4, 1.5]])  # mu0, A, B
    w = np.linspace(0.0, 12.0, 7)
    batch = PolachExponential.from_vector(sets[:, None, :])
    values, slopes = batch.value(w), batch.derivative(w)
    assert values.shape == slopes.shape == (3, 7)
    for row, params in zip(values, sets, strict=True):
        assert row == pytest.approx(PolachExponential(*params).value(w), rel=1e-15)
    assert PolachExponential.from_vector(sets[0]).vector() == pytest.approx(sets[0])
