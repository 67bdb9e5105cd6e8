"""The falling branch of a bracketed peak, as the rails showed it: the reference against
which a later reading tells whether the surface has declined.

A stationary falling branch transmits at least as much at |s| as at any creepage above it
(Polach 2005: past the peak the adhesion falls with the sliding speed). So the highest
|mu| - 2 sigma measured earlier at a creepage no smaller than the present one is what the
rails must transmit now, unless the surface changed. The record keeps, per bin of ln|s|,
the highest such lower bound with the decline factor and the bracket's age it was measured
under (what it knew of the surface then), and lets a reading count as a reference only
once it is :data:`FALLING_AGE` old: a drift shows over seconds, not between the
neighbouring readings of a creepage sweep.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

FALLING_BIN = 0.02
"""Width of the creepage bins, in ln|s| [-]: within 2 % of creepage a falling branch
changes by ~0.2 % of its adhesion, a tenth of the 4 sigma a decline must show."""
FALLING_RANGE = (1e-3, 1.0)
"""|s| range of the record [-] (creepages outside are clipped to its ends)."""
FALLING_AGE = 0.5
"""Age a reading reaches before it is a reference [s]."""

_LN = (math.log(FALLING_RANGE[0]), math.log(FALLING_RANGE[1]))
_BINS = int((_LN[1] - _LN[0]) / FALLING_BIN) + 1


def _bin(s: float) -> int:
    """Bin of |s| [-]."""
    ln = math.log(min(max(s, FALLING_RANGE[0]), FALLING_RANGE[1]))
    return int((ln - _LN[0]) / FALLING_BIN)


@dataclass(frozen=True, slots=True)
class Reference:
    """The highest earlier lower bound ``lower`` = |mu| - 2 sigma [-] at a creepage no
    smaller, with the ``decline`` factor [-], the bracket ``age`` [s] and its ``heat_rise``
    (how much hotter the contact was than when the surface was shown [W]) it was measured
    under."""

    lower: float
    decline: float
    age: float
    heat_rise: float


class FallingBranch:
    """The record of one bracketed peak's falling branch (module docstring)."""

    def __init__(self) -> None:
        self._lower = np.full(_BINS, -math.inf)
        self._decline = np.ones(_BINS)
        self._age = np.zeros(_BINS)
        self._heat_rise = np.zeros(_BINS)
        self._upper = np.full(_BINS, math.inf)
        self._maturing: deque[tuple[float, int, float, float, float, float, float]] = deque()

    def reference(self, s: float, stamp: float) -> Reference | None:
        """The reference for a reading at |s| = ``s`` [-] at ``stamp`` [s]: the highest
        lower bound at a creepage no smaller among the readings at least
        :data:`FALLING_AGE` old, None if there is none."""
        self._mature(stamp)
        k = _bin(s)
        best = k + int(np.argmax(self._lower[k:]))
        if not self._lower[best] > 0.0:
            return None
        return Reference(
            float(self._lower[best]),
            float(self._decline[best]),
            float(self._age[best]),
            float(self._heat_rise[best]),
        )

    def ceiling(self, s: float, stamp: float) -> float:
        """The lowest earlier upper bound |mu| + 2 sigma [-] at a creepage no larger than
        ``s`` [-] among the readings at least :data:`FALLING_AGE` old at ``stamp`` [s]
        (inf if there is none): a stationary falling branch transmits no more at ``s``."""
        self._mature(stamp)
        return float(np.min(self._upper[: _bin(s) + 1]))

    def _mature(self, stamp: float) -> None:
        """Take the readings that have come of age into the record."""
        maturing = self._maturing
        while maturing and maturing[0][0] <= stamp - FALLING_AGE:
            _, k, lower, decline, age, heat_rise, upper = maturing.popleft()
            if lower > self._lower[k]:
                self._lower[k], self._decline[k] = lower, decline
                self._age[k], self._heat_rise[k] = age, heat_rise
            self._upper[k] = min(self._upper[k], upper)

    def record(
        self,
        s: float,
        stamp: float,
        lower: float,
        decline: float,
        age: float,
        heat_rise: float,
        upper: float = math.inf,
    ) -> None:
        """Keep a reading at |s| = ``s`` [-] and ``stamp`` [s]: its ``lower`` and
        ``upper`` bounds [-], and the ``decline`` [-], bracket ``age`` [s] and
        ``heat_rise`` [W] the surface was known by then."""
        self._maturing.append((stamp, _bin(s), lower, decline, age, heat_rise, upper))
