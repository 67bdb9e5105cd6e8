"""Whether a surface change flagged beyond a bracketed peak changed the surface.

The law filters' change detector reads a misfit of the curve as a change of surface: a
torque channel that lags, frictional heating, a filter pushed against a parameter bound.
Past a bracketed peak such a false flag would forget the peak the data located, and the
published limit would then follow the falling branch (half the peak at s = 0.3 on a dry
sweep). The falling branch itself tells whether the surface changed: Polach's creep force
mu = (2 f/pi)(k_A eps/(1 + (k_A eps)^2) + arctan(k_S eps)) scales with the friction
coefficient f where eps is large, at the peak and beyond it alike (Polach 2005; the 2023
review, eqs. 14-15), so a change of the surface moves the adhesion at the creepage the
wheel slides at by about as much as it moves the peak.

:class:`FlaggedChange` compares the median |mu| of :data:`~wheel_rail_adhesion.estimation.
demonstrated.DEMONSTRATION_RUN` measurements after the flag with the median over
:data:`BEFORE_WINDOW` before it (the detector flags a change some readings after it, so
the readings just before the flag may already be on the new surface). Their ratio tells a
surface that rose, fell, or stayed as it was (within :data:`CHANGE_RATIO`). The branch
falls with the creepage, so on a creepage that rose across the flag its own slope can only
hide a rise or feign a fall: every verdict errs to the cautious side. On a creepage that
came down (a sweep on its way back, WSP cycling) the slope lifts |mu|: a rise may be the
slope's, and an adhesion as high as before may hide a fall, so only a fall counts and the
rest is unknown (:data:`CREEPAGE_BAND`).
"""

from __future__ import annotations

from collections import deque
from enum import Enum
from statistics import median

CHANGE_RATIO = 0.15
"""Relative move of the falling branch's adhesion across a flag that counts as a change of
surface [-]. Chosen on the flags judged in the scenario matrix's tune part: the true changes
moved it by factors of 0.67-0.84 (dry -> wet) and 1.16-1.38 (wet -> dry, while the peak rose
1.7-1.8 times); the false flags by 0.88-1.26, those above 1.15 with a torque channel 100 ms
late (T34) or on a creepage coming back down (then unknown). The bands overlap: a false
rise costs sharpness (sigma carries the rise whole), a false fall forgets the peak, as a
flag does where no peak is bracketed."""
CREEPAGE_BAND = 1.1
"""Factor by which the median creepage after the flag may lie below the one before it for a
rise, or no change, of the adhesion to speak of the surface [-]: on Polach's dry and wet
sets (Polach 2005; k_A, k_S, mu0, A, B as in the simulator) over s = 0.05-0.3 at 80-300
km/h, a creepage 10 % lower lifts |mu| by 3.4 % at most, well inside :data:`CHANGE_RATIO`."""
BEFORE_WINDOW = (1.0, 0.5)
"""Start and end of the reference stretch before the flag [s before it]: the matrix's true
changes were flagged 0.1 s after they began, so the last 0.5 s are left out."""


class Verdict(Enum):
    """What the falling branch says of a flagged change."""

    SAME = "same"  # the flag was false: the surface is as it was
    ROSE = "rose"  # the surface improved (wet -> dry, cleaned)
    FELL = "fell"  # the surface declined (dry -> wet, contaminated)
    UNKNOWN = "unknown"  # no fall on a creepage that came down: the branch cannot tell


class FlaggedChange:
    """The falling branch's adhesion around one flagged change (module docstring).

    ``readings``: how many measurements after the flag the verdict waits for [-].
    """

    def __init__(self, readings: int) -> None:
        self.readings = readings
        self._history: deque[tuple[float, float, float]] = deque()
        self._before = self._before_creepage = float("nan")
        self._after: list[tuple[float, float]] = []
        self.checking = False

    def reset(self) -> None:
        """Forget the history and any open check (a time jump)."""
        self._history.clear()
        self.close()

    def close(self) -> None:
        """End an open check: judged, or dropped because the surface was forgotten."""
        self.checking = False
        self._after = []

    def open(self, stamp: float, falling_from: float) -> bool:
        """Start checking a change flagged at ``stamp`` [s], against the readings of the
        reference stretch on the falling branch (|s| beyond ``falling_from`` [-]: the
        rising branch's adhesion is no reference, WSP cycling passes through it); False
        when there are none (nothing to compare with)."""
        start, end = stamp - BEFORE_WINDOW[0], stamp - BEFORE_WINDOW[1]
        before = [(s, mu) for t, s, mu in self._history if start <= t <= end and s > falling_from]
        if not before:
            return False
        self._before_creepage = median(s for s, _ in before)
        self._before = median(mu for _, mu in before)
        self._after = []
        self.checking = True
        return True

    @property
    def pending_move(self) -> float:
        """While a check is open: the relative move of the falling branch across the flag
        the readings so far show [-] (the surface may have moved the peak by as much before
        the verdict); 0 otherwise."""
        if not self.checking or not self._after or self._before <= 0.0:
            return 0.0
        return abs(median(mu for _, mu in self._after) / self._before - 1.0)

    def add(self, stamp: float, creepage: float, adhesion: float) -> tuple[Verdict, float] | None:
        """Take one measurement's |s| and |mu| [-] at ``stamp`` [s]; once an open check has
        its readings, its verdict and the ratio of the adhesion after the flag to before
        [-]."""
        self._history.append((stamp, creepage, adhesion))
        while self._history[0][0] < stamp - BEFORE_WINDOW[0]:
            self._history.popleft()
        if not self.checking:
            return None
        self._after.append((creepage, adhesion))
        if len(self._after) < self.readings:
            return None
        mu = median(mu for _, mu in self._after)
        ratio = mu / self._before if self._before > 0.0 else 1.0
        moved = median(s for s, _ in self._after) / max(self._before_creepage, 1e-12)
        self.close()
        if ratio < 1.0 - CHANGE_RATIO:
            return Verdict.FELL, ratio
        if moved < 1.0 / CREEPAGE_BAND:
            return Verdict.UNKNOWN, ratio
        if ratio > 1.0 + CHANGE_RATIO:
            return Verdict.ROSE, ratio
        return Verdict.SAME, ratio
