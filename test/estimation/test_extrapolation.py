"""Sigma for what the model extrapolates: the way to s_opt not yet travelled, and a peak
the model places where the data end, which the data do not confirm."""

from __future__ import annotations

import math

import pytest

from wheel_rail_adhesion.estimation.demonstrated import REVISIT_BAND
from wheel_rail_adhesion.estimation.extrapolation import (
    CREEPAGE_REACH_SPREAD,
    UNCONFIRMED_REACH,
    widen_for_extrapolation,
)
from wheel_rail_adhesion.estimation.limit_propagation import LimitEstimate

LIMIT = LimitEstimate(0.40, 0.002, 0.010, 0.001)  # the model: peak 0.40 at s_opt = 0.01


def _reach_std(peak_creepage_seen: float) -> float:
    """The sigma's reach part [-] with the limit demonstrated (no gap) at that creepage."""
    widened = widen_for_extrapolation(LIMIT, LIMIT.adhesion_limit, peak_creepage_seen)
    return math.sqrt(widened.adhesion_limit_std**2 - LIMIT.adhesion_limit_std**2)


def test_the_way_to_s_opt_not_travelled_widens_sigma_in_proportion() -> None:
    half = _reach_std(0.5 * LIMIT.optimal_creepage)
    assert half == pytest.approx(CREEPAGE_REACH_SPREAD * 0.5 * LIMIT.adhesion_limit)


def test_a_peak_the_model_places_where_the_data_end_is_not_confirmed() -> None:
    # the creepage held at s_opt (a slip controller's set point): the model's peak is
    # where the data end, which a curve still rising would fit as well
    held = _reach_std(LIMIT.optimal_creepage)
    expected = CREEPAGE_REACH_SPREAD * UNCONFIRMED_REACH * LIMIT.adhesion_limit
    assert held == pytest.approx(expected)
    near = _reach_std(0.95 * REVISIT_BAND * LIMIT.optimal_creepage)
    assert near == pytest.approx(expected)
    # past the revisit band the data went beyond the model's peak: no reach left
    beyond = widen_for_extrapolation(
        LIMIT, LIMIT.adhesion_limit, 1.5 * REVISIT_BAND * LIMIT.optimal_creepage
    )
    assert beyond.adhesion_limit_std == pytest.approx(LIMIT.adhesion_limit_std)


def test_the_way_is_measured_to_where_the_curve_reaches_its_limit() -> None:
    """A flat-topped model (within PLATEAU_SHARE of its peak from s = 0.004 on, s_opt
    0.01): the way not travelled is measured to its plateau, so a creepage held at 0.004
    has shown the limit as the model has it (the unconfirmed reach only: the data end at
    that peak), and one at 0.002 has half the way to go; without a plateau (NaN) or one
    beyond s_opt, the way is to s_opt."""
    flat = LimitEstimate(0.40, 0.002, 0.010, 0.001, 0.004)
    held = widen_for_extrapolation(flat, flat.adhesion_limit, 0.004)
    reach = math.sqrt(held.adhesion_limit_std**2 - flat.adhesion_limit_std**2)
    assert reach == pytest.approx(CREEPAGE_REACH_SPREAD * UNCONFIRMED_REACH * 0.40)
    half = widen_for_extrapolation(flat, flat.adhesion_limit, 0.002)
    reach = math.sqrt(half.adhesion_limit_std**2 - flat.adhesion_limit_std**2)
    assert reach == pytest.approx(CREEPAGE_REACH_SPREAD * 0.5 * 0.40)
    for plateau in (math.nan, 0.02):
        to_s_opt = LimitEstimate(0.40, 0.002, 0.010, 0.001, plateau)
        widened = widen_for_extrapolation(to_s_opt, to_s_opt.adhesion_limit, 0.004)
        reach = math.sqrt(widened.adhesion_limit_std**2 - to_s_opt.adhesion_limit_std**2)
        assert reach == pytest.approx(CREEPAGE_REACH_SPREAD * 0.6 * 0.40)
