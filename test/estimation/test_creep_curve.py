"""CreepCurve: the estimator's view of a law inside Polach's model."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONTACT

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.physics.friction_laws import make_friction_law
from wheel_rail_adhesion.physics.polach import PolachModel


def test_rows_equal_polach_with_the_law_object() -> None:
    curve = CreepCurve("polach_exponential", CONTACT, slip_area_ratio=1.0)
    params = {"mu0": 0.42, "A": 0.42, "B": 0.55, "k_A": 0.8}
    u = np.array([p.to_unbounded(params[p.name]) for p in curve.parameters])
    s = np.array([-0.02, 1e-4, 0.003, 0.01, 0.3])
    law = make_friction_law("polach_exponential", mu0=0.42, A=0.42, B=0.55)
    expected = PolachModel(CONTACT, 0.8, 0.8).adhesion(s, 32.0, law)
    assert curve.adhesion(u, s, 32.0) == pytest.approx(expected, rel=1e-9)
    grid = curve.adhesion(np.stack([u, u])[:, None, :], s, 32.0)
    assert grid.shape == (2, 5) and grid[1] == pytest.approx(expected, rel=1e-9)


def test_free_slip_area_factor_adds_a_parameter() -> None:
    tied = CreepCurve("rational", CONTACT, slip_area_ratio=1.0)
    free = CreepCurve("rational", CONTACT)
    assert free.dim == tied.dim + 1
    assert [p.name for p in free.parameters][-2:] == ["k_A", "k_S"]
    with pytest.raises(ValueError, match="slip_area_ratio"):
        CreepCurve("rational", CONTACT, slip_area_ratio=1.5)


def test_prior_is_physical_and_unknown_law_is_named() -> None:
    curve = CreepCurve("polach_exponential", CONTACT)
    prior = curve.as_dict(curve.prior_mean())
    assert prior["mu0"] == pytest.approx(0.3) and 0 < prior["k_A"] < 1
    with pytest.raises(ValueError, match="unknown friction law 'nope'"):
        CreepCurve("nope", CONTACT)
