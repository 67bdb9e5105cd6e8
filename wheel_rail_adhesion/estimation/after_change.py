"""What a forgotten surface still says of the published limit after a flagged change.

A flagged change of surface forgets what the old surface showed (the demonstrated bound,
a bracketed peak). Two things the old surface showed still bound the new one for a while:

- :class:`ForgottenBound`: a bound forgotten where the data cannot tell whether it still
  holds (a change flagged on the rising branch below the bound's creepage, where the
  adhesion tells the friction little; a verdict the falling branch could not give). Until
  the creepage is back at the bound's, sigma reaches it (:data:`FORGOTTEN_BOUND_SPREAD`),
  whatever later flags forget meanwhile (a release flagged twice on its way down: the
  lower bound the second flag forgets does not settle the first).
- :class:`FallenPeak`: a peak the falling branch showed to have fallen. Polach's curve
  scales with the friction f at the peak and beyond alike, but a change of surface moves
  the falling friction too, so the peak falls further than the branch
  (:data:`FALL_EXPONENT`); a model re-opened on the new surface's falling branch alone
  keeps the old peak's friction, and is held at the fallen peak until the data locate the
  new one.

:class:`~wheel_rail_adhesion.estimation.trust.LimitGuard` decides when each applies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheel_rail_adhesion.estimation.demonstrated import REVISIT_BAND
from wheel_rail_adhesion.estimation.limit_propagation import LimitEstimate

FORGOTTEN_BOUND_SPREAD = 0.6
"""Std of the published limit per unit of its gap below a bound that a flagged change
forgot where the data cannot tell whether it still holds [-] (module docstring), until the
creepage is back at that bound's revisit band. The flag may be true (a WSP release onto wet
rail) or false (a creep curve that misfits the rising branch, a surface cooling as the
wheel comes down the falling branch): 2 sigma reaches 1.2 gaps, past the old bound, which
lay 2 measurement sigmas below the old peak. Chosen on the matrix's tune part, on the
rising branch: 0.5 lifts the coverage of the sweep whose release was flagged, T12, 88 ->
94.5 %, 0.6 to 99.8 % (the WSP cycling run T16 90 -> 98.5 %; accept part: A17 93 -> 96 %);
no run's coverage falls. For an unknown verdict too: the thermal sweep T24, flagged as it
cooled on the way down, 88 -> 100 %; no other run changes."""
FALL_EXPONENT = 1.44
"""How many times as far as the falling branch the peak moves, in log terms, across a change
of surface [-]: the fallen peak is the old peak times the branch's ratio to this power
(:class:`FallenPeak`). Polach's curve scales with f at the peak and beyond alike, but a
surface change moves the falling friction too: between Polach's (2005) dry and wet sets on
the rig's contact, ln(peak ratio) / ln(branch ratio) over s = 0.03-0.3 at 80-300 km/h
lies in 0.93-2.37, median 1.44 (the peak moves x1.77-1.79, the branch x1.28-1.86)."""
FALLEN_SPREAD = 0.36
"""Std of the fallen peak's log per unit of |ln(branch ratio)| [-]: a quarter of the
0.93-2.37 range of :data:`FALL_EXPONENT`, so that 2 sigma spans it."""


@dataclass(frozen=True, slots=True)
class ForgottenBound:
    """A bound that a flagged change forgot while the data cannot tell whether it still
    holds: its |mu| and |s| [-], and whether the creepage was beyond it (``above``: on the
    falling branch) or below it (on the rising branch) when it was forgotten."""

    value: float
    creepage: float
    above: bool

    def reached(self, s: float) -> bool:
        """Whether creepage ``s`` [-] has come to the bound's revisit band from its side."""
        if self.above:
            return s <= self.creepage * REVISIT_BAND
        return s * REVISIT_BAND >= self.creepage

    def spread(self, limit: float) -> float:
        """Std [-] the published ``limit`` [-] (on the base curve) carries while the bound is
        forgotten: :data:`FORGOTTEN_BOUND_SPREAD` of its gap below the bound."""
        return FORGOTTEN_BOUND_SPREAD * max(self.value - abs(limit), 0.0)


@dataclass(frozen=True, slots=True)
class FallenPeak:
    """A bracketed peak a flagged change was judged to have lowered: the old peak times the
    falling branch's ``ratio`` [-] across the flag to the power :data:`FALL_EXPONENT`
    (``peak`` [-]), and the old bound's |s| [-]."""

    peak: float
    ratio: float
    creepage: float

    @classmethod
    def across(cls, old_peak: float, ratio: float, creepage: float) -> FallenPeak | None:
        """The peak fallen from ``old_peak`` [-] by the branch's ``ratio`` [-], the old
        bound at ``creepage`` [-]; None for a ratio that says nothing (<= 0)."""
        if not ratio > 0.0:
            return None
        return cls(old_peak * ratio**FALL_EXPONENT, ratio, creepage)

    def located(self, s: float, bracketed: bool) -> bool:
        """Whether creepage ``s`` [-] (or a new ``bracketed`` peak) locates the new peak: the
        creepage back down at the old bound's, where the rising branch shows it."""
        return bracketed or s <= self.creepage * REVISIT_BAND

    def hold(self, lim: LimitEstimate, bound: float) -> LimitEstimate:
        """``lim`` held at the fallen peak (never below the demonstrated ``bound`` [-]),
        with :data:`FALLEN_SPREAD`'s sigma, where it lies above the fallen peak's 2-sigma
        band (the data refute it); ``lim`` as it is otherwise."""
        spread = FALLEN_SPREAD * abs(math.log(self.ratio))
        cap = max(self.peak, bound)
        if abs(lim.adhesion_limit) <= cap * math.exp(2.0 * spread):
            return lim
        sign = -1.0 if lim.adhesion_limit < 0 else 1.0
        std = spread * cap
        return LimitEstimate(sign * cap, std, lim.optimal_creepage, lim.optimal_creepage_std)
