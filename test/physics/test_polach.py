"""Polach's model against Kalker's linear theory, Coulomb saturation and Polach 2005."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheel_rail_adhesion.physics.contact import ContactPatch, hertz_contact
from wheel_rail_adhesion.physics.friction_laws import Coulomb, PolachExponential
from wheel_rail_adhesion.physics.peak import model_adhesion_limit
from wheel_rail_adhesion.physics.polach import PolachModel, polach_adhesion, polach_adhesion_scalar

CONTACT = hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=65e3)


def test_slope_at_small_creepage_is_kalkers_linear_theory() -> None:
    model = PolachModel(CONTACT, 1.0, 1.0)
    s = 1e-8
    linear = CONTACT.shear_modulus * CONTACT.semi_axis_a * CONTACT.semi_axis_b * CONTACT.c11
    slope = model.adhesion(s, 30.0, Coulomb(c=0.3)) / s
    assert slope == pytest.approx(linear / CONTACT.normal_load, rel=1e-9)
    assert model.initial_slope() == pytest.approx(linear / CONTACT.normal_load, rel=1e-12)


def test_reduction_factors_scale_the_initial_slope_as_k_a_plus_k_s_over_two() -> None:
    model = PolachModel(CONTACT, 0.8, 0.3)
    s = 1e-9
    slope = model.adhesion(s, 30.0, Coulomb(c=0.3)) / s
    assert slope == pytest.approx(
        0.5 * (0.8 + 0.3) * CONTACT.creep_stiffness / CONTACT.normal_load, rel=1e-7
    )


def test_stiffness_ratio_is_pi_g_a_b_c11_over_4q() -> None:
    c = CONTACT
    expected = (
        math.pi * c.shear_modulus * c.semi_axis_a * c.semi_axis_b * c.c11 / (4.0 * c.normal_load)
    )
    assert PolachModel(c).stiffness_ratio == pytest.approx(expected, rel=1e-14)


def test_coulomb_curve_tends_to_f_from_below() -> None:
    model, law = PolachModel(CONTACT, 1.0, 1.0), Coulomb(c=0.3)
    s = np.geomspace(1e-5, 1.0, 200)
    mu = model.adhesion(s, 30.0, law)
    assert np.all(np.diff(mu) > 0.0) and np.all(mu < 0.3)
    # mu/f = (2/pi)(eps/(1+eps^2) + arctan eps) = 1 - (4/(3 pi)) eps^-3 + ...
    eps = model.stiffness_ratio * 1.0 / 0.3
    assert 0.3 - mu[-1] == pytest.approx(0.3 * 4.0 / (3.0 * math.pi) / eps**3, rel=1e-3)


def test_adhesion_is_odd_in_creepage() -> None:
    model = PolachModel(CONTACT, 0.7, 0.2)
    law = PolachExponential(mu0=0.5, A=0.4, B=0.6)
    s = np.geomspace(1e-5, 0.5, 40)
    assert model.adhesion(-s, 40.0, law) == pytest.approx(-model.adhesion(s, 40.0, law), rel=1e-15)
    assert model.adhesion(0.0, 40.0, law) == 0.0


def test_depends_on_the_contact_only_through_the_stiffness_ratio() -> None:
    twin = ContactPatch(
        CONTACT.semi_axis_a,
        CONTACT.semi_axis_b,
        2.0 * CONTACT.normal_load,
        shear_modulus=2.0 * CONTACT.shear_modulus,
        poisson_ratio=CONTACT.poisson_ratio,
    )
    law = PolachExponential(mu0=0.5, A=0.4, B=0.6)
    s = np.geomspace(1e-5, 0.5, 40)
    assert PolachModel(twin, 0.9, 0.4).adhesion(s, 30.0, law) == pytest.approx(
        PolachModel(CONTACT, 0.9, 0.4).adhesion(s, 30.0, law), rel=1e-14
    )


def test_polach_2005_dry_and_wet_parameter_sets_give_plausible_peaks() -> None:
    # Polach 2005 (as widely reproduced): dry k_A = 1, k_S = 0.4, mu0 = 0.55, A = 0.4,
    # B = 0.6 s/m; wet k_A = 0.3, k_S = 0.1, mu0 = 0.3, A = 0.4, B = 0.2 s/m
    speeds = np.array([10.0, 30.0, 55.0])
    dry = model_adhesion_limit(
        PolachModel(CONTACT, 1.0, 0.4), PolachExponential(mu0=0.55, A=0.4, B=0.6), speeds
    )
    wet = model_adhesion_limit(
        PolachModel(CONTACT, 0.3, 0.1), PolachExponential(mu0=0.3, A=0.4, B=0.2), speeds
    )
    for limit, mu0, mu_inf in ((dry, 0.55, 0.22), (wet, 0.3, 0.12)):
        assert not limit.saturating.any()
        # an interior peak between the asymptote and the static value, at 0.1 %..10 %
        assert np.all((limit.adhesion_max > mu_inf) & (limit.adhesion_max < mu0))
        assert np.all((limit.optimal_creepage > 1e-3) & (limit.optimal_creepage < 0.1))
        # falling friction: the peak drops with speed and moves to smaller creepage
        assert np.all(np.diff(limit.adhesion_max) < 0.0)
        assert np.all(np.diff(limit.optimal_creepage) < 0.0)
    assert np.all(dry.adhesion_max > wet.adhesion_max + 0.1)


def test_compiled_formula_is_polach_2005_eq_12_and_14_and_broadcasts() -> None:
    rng = np.random.default_rng(7)
    s = rng.uniform(0.0, 0.5, size=(6, 1))
    f = rng.uniform(0.05, 0.6, size=(1, 5))
    ratio, k_a, k_s = 150.0, 0.7, 0.2
    eps = ratio * s / f
    expected = 2.0 * f / np.pi * (k_a * eps / (1.0 + (k_a * eps) ** 2) + np.arctan(k_s * eps))
    mu = polach_adhesion(s, f, ratio, k_a, k_s)
    assert mu.shape == (6, 5) and mu == pytest.approx(expected, rel=1e-14)
    assert polach_adhesion_scalar(float(s[2, 0]), float(f[0, 3]), ratio, k_a, k_s) == mu[2, 3]
    assert polach_adhesion(0, 1, 1, 1, 1) == 0.0  # integers cast
    assert 0.0 < polach_adhesion(0.1, 0.0, ratio, 1.0, 1.0) <= 1e-9  # f floored, no 0/0
