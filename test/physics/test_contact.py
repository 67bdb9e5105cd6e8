"""Hertz semi-axes and Kalker's coefficients against closed forms and published numbers."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from wheel_rail_adhesion.physics.contact import (
    ContactPatch,
    hertz_contact,
    kalker_c11,
    kalker_coefficient,
    kalker_coefficients,
)

G_NODES = np.round(np.arange(1, 11) / 10.0, 10)

# Kalker 1990, table E.3 at nu = 0.25
NOTES_C11_A_LE_B = [3.31, 3.37, 3.44, 3.53, 3.62, 3.72, 3.81, 3.91, 4.01, 4.12]
NOTES_C22_A_LE_B = [2.52, 2.63, 2.75, 2.88, 3.01, 3.14, 3.28, 3.41, 3.54, 3.67]
NOTES_C11_A_GT_B = [11.7, 7.78, 6.34, 5.57, 5.10, 4.78, 4.54, 4.36, 4.22, 4.12]


def _axes(g: float, branch: str) -> tuple[float, float]:
    """Semi-axes (a, b) [m] with a/b = g (branch 'le') or b/a = g (branch 'gt')."""
    return (0.004 * g, 0.004) if branch == "le" else (0.004, 0.004 * g)


# -- Hertz ----------------------------------------------------------------------------


def test_hertz_wheel_on_rail_matches_the_notes() -> None:
    c = hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=65e3)
    assert c.semi_axis_a == pytest.approx(6.2e-3, rel=0.05)
    assert c.semi_axis_b == pytest.approx(4.7e-3, rel=0.05)


def test_hertz_wheel_on_roller_matches_the_notes() -> None:
    c = hertz_contact(wheel_radius=0.46, rail_radius=0.3, roller_radius=0.5, normal_load=65e3)
    assert c.semi_axis_a == pytest.approx(4.5e-3, rel=0.05)
    assert c.semi_axis_b == pytest.approx(5.2e-3, rel=0.05)


def test_hertz_equal_curvatures_give_the_circle_of_hertz_theory() -> None:
    # equal cylinders crossed at right angles act as a sphere of radius R on a plane:
    # contact radius a = (3 Q R/(4 E*))^(1/3), E* = E/(2(1 - nu^2))  (Johnson 1985, §4.2)
    r, q, e, nu = 0.4, 50e3, 2.1e11, 0.3
    c = hertz_contact(
        wheel_radius=r, rail_radius=r, normal_load=q, young_modulus=e, poisson_ratio=nu
    )
    radius = (3.0 * q * r / (4.0 * e / (2.0 * (1.0 - nu**2)))) ** (1.0 / 3.0)
    assert c.semi_axis_a == pytest.approx(radius, rel=1e-9)
    assert c.semi_axis_b == pytest.approx(radius, rel=1e-9)
    assert c.shear_modulus == pytest.approx(e / (2.0 * (1.0 + nu)))


def test_hertz_area_and_pressure_scale_with_the_load() -> None:
    # semi-axes grow as Q^(1/3) at fixed geometry (Hertz), the ratio a/b does not change
    small = hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=20e3)
    large = hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=160e3)
    assert large.semi_axis_a / small.semi_axis_a == pytest.approx(2.0, rel=1e-9)
    assert large.semi_axis_b / small.semi_axis_b == pytest.approx(2.0, rel=1e-9)


def test_hertz_major_axis_lies_along_the_smaller_curvature() -> None:
    along = hertz_contact(wheel_radius=0.3, rail_radius=0.46, normal_load=65e3)
    across = hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=65e3)
    assert along.semi_axis_a == pytest.approx(across.semi_axis_b, rel=1e-9)
    assert along.semi_axis_b == pytest.approx(across.semi_axis_a, rel=1e-9)
    assert across.semi_axis_a > across.semi_axis_b


def test_hertz_concave_wheel_tread_lowers_the_lateral_curvature() -> None:
    conical = hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=65e3)
    worn = hertz_contact(
        wheel_radius=0.46, rail_radius=0.3, wheel_profile_radius=-0.5, normal_load=65e3
    )
    assert worn.semi_axis_b > conical.semi_axis_b


@pytest.mark.parametrize(
    "kwargs",
    [
        {"normal_load": 0.0},
        {"normal_load": -1.0},
        {"wheel_radius": 0.0},
        {"rail_radius": -0.3},
        {"roller_radius": 0.0},
        {"poisson_ratio": 0.5},
        {"young_modulus": 0.0},
        {"wheel_profile_radius": -0.3},
    ],
)
def test_hertz_rejects_non_physical_input(kwargs: dict) -> None:
    args = {"wheel_radius": 0.46, "rail_radius": 0.3, "normal_load": 65e3, **kwargs}
    with pytest.raises(ValueError):
        hertz_contact(**args)


# -- Kalker's table -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "branch", "expected"),
    [
        ("c11", "le", NOTES_C11_A_LE_B),
        ("c22", "le", NOTES_C22_A_LE_B),
        ("c11", "gt", NOTES_C11_A_GT_B),
    ],
)
def test_table_is_exact_at_the_nodes_for_nu_quarter(
    name: str, branch: str, expected: list[float]
) -> None:
    got = [kalker_coefficient(name, *_axes(g, branch), 0.25) for g in G_NODES]
    assert got == expected


def test_table_properties_of_the_elastic_solution() -> None:
    # nu = 0: longitudinal and lateral directions are equivalent, c11 = c22 at every node
    for branch in ("le", "gt"):
        for g in G_NODES:
            a, b = _axes(g, branch)
            assert kalker_coefficient("c11", a, b, 0.0) == kalker_coefficient("c22", a, b, 0.0)
    # the two branches meet at the circle
    for nu in (0.0, 0.25, 0.5):
        on_le = kalker_coefficients(0.004, 0.004 * (1 + 1e-12), nu)  # a < b: g = a/b
        on_gt = kalker_coefficients(0.004 * (1 + 1e-12), 0.004, nu)  # a > b: g = b/a
        assert on_le == pytest.approx(on_gt, rel=1e-9)
    # slender ellipse across the rolling direction: c11 -> pi^2/(4(1 - nu)) (Kalker 1990)
    for nu in (0.0, 0.25, 0.5):
        assert kalker_coefficient("c11", *_axes(0.1, "le"), nu) == pytest.approx(
            math.pi**2 / (4.0 * (1.0 - nu)), rel=0.02
        )


@pytest.mark.parametrize("name", ["c11", "c22", "c23"])
@pytest.mark.parametrize("branch", ["le", "gt"])
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.5])
def test_interpolation_in_g_is_linear_and_monotone_between_nodes(
    name: str, branch: str, nu: float
) -> None:
    for g0, g1 in itertools.pairwise(G_NODES):
        c0 = kalker_coefficient(name, *_axes(g0, branch), nu)
        c1 = kalker_coefficient(name, *_axes(g1, branch), nu)
        inner = [
            kalker_coefficient(name, *_axes(g0 + t * (g1 - g0), branch), nu)
            for t in (0.25, 0.5, 0.75)
        ]
        assert min(c0, c1) <= min(inner) and max(inner) <= max(c0, c1)
        assert inner[1] == pytest.approx(0.5 * (c0 + c1), rel=1e-12)


@pytest.mark.parametrize("name", ["c11", "c22", "c23"])
def test_poisson_interpolation_hits_the_tables_and_is_quadratic_in_one_over_c(name: str) -> None:
    a, b = 0.005, 0.0042
    at_nodes = [kalker_coefficient(name, a, b, nu) for nu in (0.0, 0.25, 0.5)]
    # continuous onto each tabulated nu
    for nu, c in zip((0.0, 0.25, 0.5), at_nodes, strict=True):
        near = kalker_coefficient(
            name, a, b, min(max(nu + 1e-9, 0.0), 0.5) if nu < 0.5 else nu - 1e-9
        )
        assert near == pytest.approx(c, rel=1e-7)
    # 1/c is the quadratic through the three tables
    inv = 1.0 / np.array(at_nodes)
    quad = np.polyfit([0.0, 0.25, 0.5], inv, 2)
    for nu in (0.1, 0.3, 0.42):
        assert 1.0 / kalker_coefficient(name, a, b, nu) == pytest.approx(
            np.polyval(quad, nu), rel=1e-12
        )


def test_contact_patch_exposes_the_coefficients_and_linear_stiffness() -> None:
    c = ContactPatch(semi_axis_a=0.0065, semi_axis_b=0.0055, normal_load=63765.0)
    assert (c.c11, c.c22, c.c23) == kalker_coefficients(0.0065, 0.0055, 0.25)
    assert c.c11 == kalker_c11(0.0065, 0.0055)
    assert c.creep_stiffness == pytest.approx(8.1e10 * 0.0065 * 0.0055 * c.c11)
    assert c.peak_pressure == pytest.approx(1.5 * 63765.0 / (math.pi * 0.0065 * 0.0055))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"semi_axis_a": 0.0},
        {"normal_load": -1.0},
        {"semi_axis_a": 0.0001},
        {"poisson_ratio": 0.6},
        {"shear_modulus": float("nan")},
    ],
)
def test_contact_patch_rejects_non_physical_or_untabulated_input(kwargs: dict) -> None:
    args = {"semi_axis_a": 0.0065, "semi_axis_b": 0.0055, "normal_load": 63765.0, **kwargs}
    with pytest.raises(ValueError):
        ContactPatch(**args)
