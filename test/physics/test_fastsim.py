"""FASTSIM against Kalker's linear theory, Polach's model and its own grid refinement."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheel_rail_adhesion.physics.contact import hertz_contact
from wheel_rail_adhesion.physics.fastsim import FastSim
from wheel_rail_adhesion.physics.friction_laws import (
    Coulomb,
    PolachExponential,
    StaticKineticCoulomb,
)
from wheel_rail_adhesion.physics.polach import PolachModel

CONTACT = hertz_contact(wheel_radius=0.46, rail_radius=0.3, normal_load=65e3)
DRY = PolachExponential(mu0=0.55, A=0.4, B=0.6)
V = 55.0


def test_flexibilities_are_kalkers() -> None:
    c, a, b = CONTACT, CONTACT.semi_axis_a, CONTACT.semi_axis_b
    l1, l2, l3 = FastSim(c).flexibilities
    assert l1 == pytest.approx(8.0 * a / (3.0 * c.c11 * c.shear_modulus))
    assert l2 == pytest.approx(8.0 * a / (3.0 * c.c22 * c.shear_modulus))
    assert l3 == pytest.approx(math.pi * a * math.sqrt(a / b) / (4.0 * c.c23 * c.shear_modulus))


def test_slope_equals_kalkers_linear_theory() -> None:
    s = 1e-7
    mu = FastSim(CONTACT).adhesion(s, V, Coulomb(c=0.3))
    assert mu / s == pytest.approx(CONTACT.creep_stiffness / CONTACT.normal_load, rel=1e-3)


def test_lateral_and_spin_slopes_equal_kalkers_linear_theory() -> None:
    c, ab = CONTACT, CONTACT.semi_axis_a * CONTACT.semi_axis_b
    fs, law = FastSim(c), Coulomb(c=0.3)
    eta, phi = 1e-7, 1e-5  # lateral creepage [-], spin [1/m]
    lateral = fs.traction(0.0, V, law, lateral_creepage=eta)
    assert lateral.force_y / eta == pytest.approx(c.shear_modulus * ab * c.c22, rel=2e-3)
    assert lateral.force_x == pytest.approx(0.0, abs=1e-12)
    spin = fs.traction(0.0, V, law, spin=phi)
    assert spin.force_y / phi == pytest.approx(
        c.shear_modulus * ab * math.sqrt(ab) * c.c23, rel=2e-3
    )


def test_constant_friction_agrees_with_polach_within_3_percent() -> None:
    s = np.geomspace(1e-4, 0.05, 30)
    law = Coulomb(c=0.3)
    fastsim = FastSim(CONTACT).adhesion(s, V, law)
    polach = PolachModel(CONTACT, 1.0, 1.0).adhesion(s, V, law)
    assert np.max(np.abs(fastsim / polach - 1.0)) < 0.03


def test_full_sliding_gives_exactly_the_friction_coefficient() -> None:
    assert FastSim(CONTACT).adhesion(1.0, V, Coulomb(c=0.3)) == pytest.approx(0.3, rel=1e-12)
    law = StaticKineticCoulomb(f_static=0.35, f_kinetic=0.3)
    assert FastSim(CONTACT).adhesion(1.0, V, law) == pytest.approx(0.3, rel=1e-12)


def test_converges_as_the_grid_is_refined() -> None:
    s = np.array([1e-4, 3e-4, 1e-3, 2e-3, 6e-3, 1e-2])
    law = Coulomb(c=0.3)
    fine = FastSim(CONTACT, grid=(320, 320)).adhesion(s, V, law)
    errors = [
        np.max(np.abs(FastSim(CONTACT, grid=(n, n)).adhesion(s, V, law) / fine - 1.0))
        for n in (10, 20, 40, 80, 160)
    ]
    assert errors == sorted(errors, reverse=True)
    assert errors[-1] < 1e-3 < errors[0]


def test_falling_friction_lowers_the_force_at_large_creepage() -> None:
    s = np.array([0.05, 0.1, 0.3])
    fs = FastSim(CONTACT)
    falling = fs.adhesion(s, V, DRY)
    constant = fs.adhesion(s, V, Coulomb(c=DRY.mu0))
    assert np.all(falling < constant - 0.1)
    # in full sliding every element slips at about s*V: mu -> f(s*V)
    assert falling[-1] == pytest.approx(DRY.value(s[-1] * V), rel=0.01)


def peak(friction: str, n: int, speed: float = 40.0) -> float:
    """Largest mu over 60 creepages in [1e-3, 0.1] of DRY on an n x n grid."""
    s = np.geomspace(1e-3, 0.1, 60)
    return float(np.max(FastSim(CONTACT, grid=(n, n), friction=friction).adhesion(s, speed, DRY)))


def test_falling_friction_depends_on_the_grid_near_the_peak_as_the_docstring_states() -> None:
    """The module docstring's figures: local falling friction 0.450 on 40 x 40, 0.381 on
    200 x 200 (18 %); constant friction converges (0.04 %)."""
    coarse, fine = peak("local", 40), peak("local", 200)
    assert coarse == pytest.approx(0.450, abs=0.002)
    assert fine == pytest.approx(0.381, abs=0.002)
    assert coarse / fine - 1.0 > 0.15
    coulomb = [
        FastSim(CONTACT, grid=(n, n)).adhesion(2e-3, 40.0, Coulomb(c=0.3)) for n in (40, 200)
    ]
    assert abs(coulomb[0] / coulomb[1] - 1.0) < 5e-4


def test_global_friction_regularises_falling_friction() -> None:
    """One friction value per contact at V*|s|: the peak converges as constant friction."""
    coarse, fine = peak("global", 40), peak("global", 200)
    assert coarse == pytest.approx(0.4749, abs=3e-4)
    assert abs(coarse / fine - 1.0) < 1e-3
    s = np.array([1e-5, 3e-3, 0.3])
    fs = FastSim(CONTACT, friction="global")
    for x in s:  # each case is the Coulomb problem with f = f(V*s)
        assert fs.adhesion(x, V, DRY) == pytest.approx(
            FastSim(CONTACT).adhesion(x, V, Coulomb(c=float(DRY.value(x * V)))), rel=1e-12
        )
    assert fs.adhesion(1.0, V, DRY) == pytest.approx(DRY.value(V), rel=1e-12)
    assert fs.adhesion(-s, V, DRY) == pytest.approx(-fs.adhesion(s, V, DRY), rel=1e-12)
    law = Coulomb(c=0.3)
    assert fs.adhesion(s, V, law) == pytest.approx(FastSim(CONTACT).adhesion(s, V, law), rel=1e-12)


def test_static_kinetic_friction_sticks_with_f_static_and_slides_with_f_kinetic() -> None:
    fs = FastSim(CONTACT)
    law = StaticKineticCoulomb(f_static=0.35, f_kinetic=0.3)
    small = fs.traction(1e-5, V, law)
    assert small.adhesion_area_fraction == 1.0
    assert small.adhesion_coefficient == pytest.approx(
        fs.adhesion(1e-5, V, Coulomb(c=0.35)), rel=1e-12
    )
    mid = fs.traction(3e-3, V, law)
    ratio = mid.traction_x / mid.normal_pressure
    assert np.all(ratio[mid.sliding] == pytest.approx(0.3, rel=1e-12))
    assert np.all(ratio[~mid.sliding] <= 0.35 + 1e-12)
    assert 0.0 < mid.adhesion_area_fraction < 1.0


def test_traction_respects_the_bound_and_the_adhesion_area_shrinks() -> None:
    fs = FastSim(CONTACT)
    fractions = []
    for s in (1e-4, 1e-3, 4e-3, 2e-2):
        field = fs.traction(s, V, DRY)
        bound = DRY.value(field.sliding_speed) * field.normal_pressure
        assert np.all(np.abs(field.traction_x) <= bound * (1.0 + 1e-9))
        assert np.all(field.sliding_speed[~field.sliding] == 0.0)
        fractions.append(field.adhesion_area_fraction)
    assert fractions == sorted(fractions, reverse=True) and fractions[-1] < fractions[0]


def test_odd_in_creepage_and_vectorised_like_a_loop() -> None:
    fs = FastSim(CONTACT)
    s = np.array([-0.02, -1e-3, 0.0, 5e-4, 0.01, 0.2])
    mu = fs.adhesion(s, V, DRY)
    assert mu == pytest.approx(-fs.adhesion(-s, V, DRY), rel=1e-12, abs=1e-15)
    assert mu == pytest.approx([float(fs.adhesion(x, V, DRY)) for x in s], rel=1e-12)
    speeds = np.array([10.0, 30.0, 55.0])
    assert fs.adhesion(0.01, speeds, DRY) == pytest.approx(
        [float(fs.adhesion(0.01, v, DRY)) for v in speeds], rel=1e-12
    )


def test_rejects_bad_configuration_and_parameter_sets() -> None:
    with pytest.raises(ValueError, match="grid"):
        FastSim(CONTACT, grid=(1, 40))
    with pytest.raises(ValueError, match="iterations"):
        FastSim(CONTACT, iterations=0)
    with pytest.raises(ValueError, match="friction must be one of local, global"):
        FastSim(CONTACT, friction="average")
    batch = PolachExponential.from_vector(np.array([[0.5, 0.4, 0.6], [0.4, 0.4, 0.6]]))
    with pytest.raises(ValueError, match="one friction parameter set"):
        FastSim(CONTACT).adhesion(0.01, V, batch)
    with pytest.raises(ValueError, match="vehicle speed"):
        FastSim(CONTACT).adhesion(0.01, -1.0, DRY)
