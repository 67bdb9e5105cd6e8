"""Sigma for what the model extrapolates beyond the data.

The law filters' covariance speaks for the curve family; where the data stop short of the
peak it claims more than they hold (with few points on the rising branch, the filter's
covariance alone is an extrapolation's). :func:`widen_for_extrapolation` adds what the
data do not show: the part of the limit above the adhesion the rails have demonstrated,
the share of the way to the model's peak the creepage has not travelled (to where its
curve comes within 1 % of the limit: a flat top shows the limit before s_opt; some of the
way still counts where the data end at the model's own peak, which they do not confirm
there), and a peak the data do not locate (:mod:`~wheel_rail_adhesion.estimation.trust`).
"""

from __future__ import annotations

import math

from wheel_rail_adhesion.estimation.demonstrated import REVISIT_BAND
from wheel_rail_adhesion.estimation.limit_propagation import LimitEstimate

EXTRAPOLATION_SPREAD = 0.5
"""Std of the limit per unit of its extrapolation above the adhesion actually measured
[-]: with 0.5 the 2-sigma band always reaches down to the demonstrated adhesion it is
given (trust gives the bound's lower edge as it may have aged:
:func:`~wheel_rail_adhesion.estimation.trust.ageing`)."""
UNLOCATED_SPREAD = 0.3
"""Relative std of the limit while the data do not locate the peak [-]
(:attr:`~wheel_rail_adhesion.estimation.demonstrated.DemonstratedAdhesion.peak_unlocated`: the
falling branch rose past a bracketed peak): the new peak lies at a creepage below every
one seen since, where only the model speaks, and a falling branch hardly tells how high it
rises (cleaning during a sweep at s = 0.2: the model's limit 33 % low)."""
CREEPAGE_REACH_SPREAD = 0.15
"""Relative std of the limit while the creepage has not reached the model's peak at all
[-]; it shrinks linearly to 0 as the largest creepage seen approaches the creepage from
which the model's curve transmits its limit (its plateau, within
:data:`~.limit_propagation.PLATEAU_SHARE` of the peak, else s_opt): a flat-topped curve
shows its limit's adhesion well before s_opt. Measured to the plateau rather than to
s_opt, side by side on the matrix: sharpness failures 23 -> 18 (the clean slip control
T02's sigma 13.9 -> 3.7 % of the limit at a 0.9 % error; accept part A03 13.7 -> 2.4 %),
no run's coverage across the 90 % bound (the lowest on the tune part: T15 98.0 -> 93.3 %,
T25 93.6 -> 92.1 %)."""
UNCONFIRMED_REACH = 0.2
"""Share of the way to the model's peak counted as not travelled [-] while the data end at
it (the largest creepage seen within :data:`REVISIT_BAND` of the plateau, or s_opt) and no
fall has bracketed it: a curve that saturates at the data's end fits a slip controller's
readings as well as one still rising, so the peak's place there is the model's word alone. Chosen
on the matrix's tune part: the noisy dry-to-wet slip control T15, whose model put s_opt at
the controlled creepage (sigma 0.5 % on a 2.7 % error), 79 -> 98 % coverage, and the
wet-to-dry slip control T21's median sigma 5.00 -> 5.05 % of the limit (over the 5 %
bound); no run on the accept part changes, and nothing beyond the revisit band (there the
data went past the model's peak, and 0.2 everywhere cost three clean runs their
error/sigma spread)."""


def widen_for_extrapolation(
    lim: LimitEstimate, demonstrated: float, peak_creepage_seen: float, unlocated: bool = False
) -> LimitEstimate:
    """Widen sigma by what the model extrapolates: the part of the limit above the
    adhesion ``demonstrated`` [-] since the last surface change, and the share of the way
    to the model's peak (its plateau, else s_opt: :func:`_reach_target`) the creepage
    (largest |s| seen, ``peak_creepage_seen`` [-]) has not yet travelled. The data bound
    the peak from below; beyond, only the model speaks, and with few points on the lower
    branch the filter's covariance alone claims more than the data hold (and where the
    data end at the model's peak, they do not confirm it there:
    :data:`UNCONFIRMED_REACH`). ``unlocated``: the data do not locate the peak
    (:data:`UNLOCATED_SPREAD`). Trust publishes this where no fall has bracketed the peak."""
    gap = max(abs(lim.adhesion_limit) - demonstrated, 0.0)
    peak_at = _reach_target(lim)
    at_peak = peak_creepage_seen <= REVISIT_BAND * peak_at  # the data end at the model's peak
    reach = min(max(1.0 - peak_creepage_seen / peak_at, UNCONFIRMED_REACH if at_peak else 0.0), 1.0)
    std = math.sqrt(
        lim.adhesion_limit_std**2
        + (EXTRAPOLATION_SPREAD * gap) ** 2
        + (CREEPAGE_REACH_SPREAD * reach * lim.adhesion_limit) ** 2
        + (UNLOCATED_SPREAD * lim.adhesion_limit if unlocated else 0.0) ** 2
    )
    return LimitEstimate(lim.adhesion_limit, std, lim.optimal_creepage, lim.optimal_creepage_std)


def _reach_target(lim: LimitEstimate) -> float:
    """|s| [-] the creepage must reach to show the model's limit: where the mean curve
    comes within :data:`~.limit_propagation.PLATEAU_SHARE` of its peak (a flat-topped curve
    transmits its limit's adhesion well before s_opt), else s_opt itself."""
    plateau = abs(lim.plateau_creepage)
    s_opt = abs(lim.optimal_creepage)
    target = plateau if plateau <= s_opt else s_opt  # NaN compares False: s_opt
    return max(target, 1e-9)
