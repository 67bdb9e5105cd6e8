"""What a forgotten surface still says: a bound kept in sigma until the creepage is back at
it, a fallen peak that holds a model re-opened on the new falling branch, and the fall
exponent recomputed from Polach's sets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheel_rail_adhesion.estimation.after_change import (
    FALL_EXPONENT,
    FALLEN_SPREAD,
    FORGOTTEN_BOUND_SPREAD,
    FallenPeak,
    ForgottenBound,
)
from wheel_rail_adhesion.estimation.demonstrated import REVISIT_BAND
from wheel_rail_adhesion.estimation.limit_propagation import LimitEstimate
from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.physics.friction_laws import make_friction_law
from wheel_rail_adhesion.physics.peak import model_adhesion_limit
from wheel_rail_adhesion.physics.polach import PolachModel
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG
from wheel_rail_adhesion.sim.true_contact import POLACH_DRY, POLACH_WET


@pytest.mark.parametrize("above", [True, False])
def test_a_forgotten_bound_is_reached_only_from_its_own_side(above: bool) -> None:
    """Forgotten beyond it (``above``), the bound is reached once the creepage has come down
    into its revisit band; forgotten below it, once the creepage is back up into it."""
    bound = ForgottenBound(0.3, 0.01, above)
    far_below, far_above = 0.01 / (2.0 * REVISIT_BAND), 0.01 * 2.0 * REVISIT_BAND
    assert bound.reached(far_below) is above
    assert bound.reached(far_above) is not above
    assert bound.reached(0.01)


def test_a_forgotten_bound_spreads_its_gap_and_nothing_above_it() -> None:
    """Sigma carries FORGOTTEN_BOUND_SPREAD of the limit's gap below the bound, whatever the
    limit's sign (traction), and nothing for a limit at or above it."""
    bound = ForgottenBound(0.3, 0.01, False)
    assert bound.spread(0.2) == pytest.approx(FORGOTTEN_BOUND_SPREAD * 0.1)
    assert bound.spread(-0.2) == pytest.approx(FORGOTTEN_BOUND_SPREAD * 0.1)
    assert bound.spread(0.35) == 0.0


def test_a_fallen_peak_lies_below_by_more_than_the_branch_fell() -> None:
    """The branch falling to 0.6 of what it transmitted puts the peak at 0.6**FALL_EXPONENT
    of the old one; a ratio that says nothing (<= 0) gives no fallen peak."""
    fallen = FallenPeak.across(0.4, 0.6, 0.01)
    assert fallen is not None
    assert fallen.peak == pytest.approx(0.4 * 0.6**FALL_EXPONENT)
    assert fallen.peak < 0.4 * 0.6
    assert FallenPeak.across(0.4, 0.0, 0.01) is None


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_model_above_the_fallen_peaks_band_is_held_there(sign: float) -> None:
    """A model limit above the fallen peak's 2-sigma band is held at the fallen peak with
    FALLEN_SPREAD's sigma (the sign kept: braking +, traction -); one inside the band, or
    a demonstrated bound above the fallen peak, sets what is held."""
    fallen = FallenPeak.across(0.4, 0.6, 0.01)
    assert fallen is not None
    spread = FALLEN_SPREAD * abs(math.log(0.6))
    high = LimitEstimate(sign * 0.4, 0.01, sign * 0.01, 0.001)
    held = fallen.hold(high, 0.0)
    assert held.adhesion_limit == pytest.approx(sign * fallen.peak)
    assert held.adhesion_limit_std == pytest.approx(spread * fallen.peak)
    inside = LimitEstimate(sign * 0.95 * fallen.peak * math.exp(2.0 * spread), 0.01, 0.01, 0.001)
    assert fallen.hold(inside, 0.0) == inside
    bound = 1.1 * fallen.peak  # the rails showed more than the fallen peak since
    assert fallen.hold(high, bound).adhesion_limit == pytest.approx(sign * bound)


def test_a_fallen_peak_is_located_by_a_bracket_or_by_the_old_bounds_creepage() -> None:
    """Until a new bracket, or the creepage back down at the old bound's revisit band, the
    data do not locate the new peak."""
    fallen = FallenPeak.across(0.4, 0.6, 0.01)
    assert fallen is not None
    assert not fallen.located(0.2, False)
    assert fallen.located(0.2, True)
    assert fallen.located(0.01 * REVISIT_BAND, False)


def test_the_fall_exponent_is_how_far_polachs_peak_moves_against_its_falling_branch() -> None:
    """FALL_EXPONENT and FALLEN_SPREAD from Polach's (2005) dry and wet sets on the bundled
    rig's contact: ln(peak ratio) / ln(branch ratio) over s = 0.03-0.3 at 80-300 km/h has
    its median at FALL_EXPONENT, and 2 FALLEN_SPREAD either side span its range."""

    rig = BUNDLED_RIG
    patch = ContactPatch(rig.contact_semi_axis_a, rig.contact_semi_axis_b, rig.normal_load)
    sets = [
        (PolachModel(patch, k_A=c.k_A, k_S=c.k_S), make_friction_law(c.law, **c.parameters))
        for c in (POLACH_DRY, POLACH_WET)
    ]
    exponents = []
    for kmh in (80, 140, 200, 260, 300):
        v = kmh / 3.6
        (dry, dry_law), (wet, wet_law) = sets
        peaks = (
            model_adhesion_limit(dry, dry_law, v).adhesion_max
            / model_adhesion_limit(wet, wet_law, v).adhesion_max
        )
        for s in (0.03, 0.05, 0.1, 0.15, 0.2, 0.3):
            branch = float(dry.adhesion(s, v, dry_law)) / float(wet.adhesion(s, v, wet_law))
            exponents.append(math.log(float(peaks)) / math.log(branch))
    assert float(np.median(exponents)) == pytest.approx(FALL_EXPONENT, abs=0.01)
    assert max(exponents) - min(exponents) == pytest.approx(4.0 * FALLEN_SPREAD, abs=0.05)
