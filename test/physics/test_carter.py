"""Carter's 2-D creep law against its closed form, Johnson's strain relation and Kalker."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from wheel_rail_adhesion.physics.carter import (
    carter_adhesion,
    carter_saturation_creepage,
    carter_stick_fraction,
    relative_radius,
)
from wheel_rail_adhesion.physics.contact import kalker_c11

A, R, F = 0.006, 0.46, 0.3  # half-length [m], wheel radius [m], friction [-]


def test_saturates_at_f_beyond_the_saturation_creepage_f_a_over_r() -> None:
    s_sat = carter_saturation_creepage(friction=F, semi_axis_a=A, wheel_radius=R)
    assert s_sat == pytest.approx(F * A / R)
    s = np.array([1.0, 1.5, 10.0]) * s_sat
    assert carter_adhesion(s, friction=F, semi_axis_a=A, wheel_radius=R) == pytest.approx(
        [F, F, F], rel=1e-15
    )


def test_follows_one_minus_square_of_the_stick_fraction() -> None:
    s_sat = F * A / R
    # half the saturation creepage: stick zone c/a = 1/2, F/(fQ) = 1 - 1/4
    assert carter_adhesion(0.5 * s_sat, friction=F, semi_axis_a=A, wheel_radius=R) == pytest.approx(
        0.75 * F
    )
    x = np.linspace(0.0, 1.0, 11)
    assert carter_stick_fraction(
        x * s_sat, friction=F, semi_axis_a=A, wheel_radius=R
    ) == pytest.approx(1.0 - x, abs=1e-15)


def test_odd_in_creepage_and_monotone() -> None:
    s = np.linspace(0.0, 0.02, 201)
    mu = carter_adhesion(s, friction=F, semi_axis_a=A, wheel_radius=R)
    assert carter_adhesion(-s, friction=F, semi_axis_a=A, wheel_radius=R) == pytest.approx(-mu)
    assert np.all(np.diff(mu) >= 0.0) and mu[0] == 0.0


def _initial_slope(**kwargs: float) -> float:
    """d mu/ds at 0 by Richardson extrapolation of mu(h)/h (linear in h for Carter's law)."""
    h = 1e-5
    return float(
        2.0 * carter_adhesion(h / 2, **kwargs) / (h / 2) - carter_adhesion(h, **kwargs) / h
    )


def test_initial_slope_is_elastic_2r_over_a_whatever_the_friction() -> None:
    for f in (0.1, 0.3, 0.6):
        assert _initial_slope(friction=f, semi_axis_a=A, wheel_radius=R) == pytest.approx(
            2.0 * R / A, rel=1e-9
        )


def test_slope_matches_the_half_plane_strain_relation() -> None:
    # Hertz line contact: a^2 = 4 P' R/(pi E*), E* = G/(1 - nu); the stick condition of
    # two elastic half-planes gives dF'/ds = pi G a/(2(1 - nu)) per unit length (Johnson §8.2)
    g, nu, load = 8.1e10, 0.28, 4.0e6  # shear modulus [Pa], Poisson [-], P' [N/m]
    r = relative_radius(wheel_radius=0.46, roller_radius=0.5)
    a = math.sqrt(4.0 * load * r * (1.0 - nu) / (math.pi * g))
    slope = _initial_slope(friction=F, semi_axis_a=a, wheel_radius=0.46, roller_radius=0.5) * load
    assert slope == pytest.approx(math.pi * g * a / (2.0 * (1.0 - nu)), rel=1e-9)


@pytest.mark.parametrize("nu", [0.0, 0.25, 0.5])
def test_strips_of_a_slender_ellipse_add_up_to_kalkers_c11(nu: float) -> None:
    # Carter strip by strip over an ellipse with a(y) = a sqrt(1 - y^2/b^2):
    # F = integral of pi G a(y) s/(2(1 - nu)) dy = (pi^2/(4(1 - nu))) G a b s,
    # Kalker's c11 in the limit a/b -> 0; the table at a/b = 0.1 is within 2 %
    b = 1.0
    strips, _ = quad(lambda y: math.pi * math.sqrt(1.0 - y * y) / (2.0 * (1.0 - nu)), -b, b)
    assert strips == pytest.approx(math.pi**2 / (4.0 * (1.0 - nu)), rel=1e-9)
    assert kalker_c11(0.1, 1.0, nu) == pytest.approx(strips, rel=0.02)


def test_roller_adds_its_curvature() -> None:
    assert relative_radius(wheel_radius=0.46, roller_radius=0.5) == pytest.approx(
        1.0 / (1.0 / 0.46 + 1.0 / 0.5)
    )
    on_roller = carter_saturation_creepage(
        friction=F, semi_axis_a=A, wheel_radius=R, roller_radius=0.5
    )
    assert on_roller > carter_saturation_creepage(friction=F, semi_axis_a=A, wheel_radius=R)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"friction": 0.0},
        {"friction": -0.2},
        {"semi_axis_a": 0.0},
        {"wheel_radius": 0.0},
        {"roller_radius": -1.0},
        {"friction": float("nan")},
    ],
)
def test_rejects_non_physical_input(kwargs: dict) -> None:
    args = {"friction": F, "semi_axis_a": A, "wheel_radius": R, **kwargs}
    with pytest.raises(ValueError):
        carter_adhesion(0.001, **args)
