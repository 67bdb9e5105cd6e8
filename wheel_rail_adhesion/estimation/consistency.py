"""Whether a law filter's innovations are as large as the filter predicts them.

A consistent filter's normalised innovations squared average to 1 (chi-square with N
degrees of freedom over a window of N; Bar-Shalom, Li & Kirubarajan 2001, *Estimation with
Applications to Tracking and Navigation*, section 5.4.2, the time-average NIS test). A
window mean above the test's upper bound says the model does not fit the rig; the
published limit's sigma is then scaled by the root of the mean NIS, the innovations'
variance against the filter's prediction of it (:mod:`~wheel_rail_adhesion.estimation.trust`).
"""

from __future__ import annotations

import math
from collections import deque

from scipy.stats import chi2

NIS_WINDOW = 50
"""Measurements in the window of the NIS test [-] (1 s at the default 50 Hz)."""
NIS_TEST_PROBABILITY = 0.99
"""Probability of the NIS test's upper bound chi2(N)/N [-]."""


class InnovationConsistency:
    """Windowed NIS test of one filter's innovations (module docstring).

    ``gate``: NIS at which one innovation is clipped before it enters the mean (the
    filter's outlier gate), so that one spike does not decide the window.
    """

    def __init__(self, gate: float, window: int = NIS_WINDOW) -> None:
        self.gate = gate
        self.window = window
        self.bound = float(chi2.ppf(NIS_TEST_PROBABILITY, df=window)) / window
        self.reset()

    def reset(self) -> None:
        """Forget the window."""
        self._nis: deque[float] = deque(maxlen=self.window)
        self._sum = 0.0

    def add(self, nis: float) -> None:
        """Take one normalised innovation squared [-]."""
        value = min(nis, self.gate) if math.isfinite(nis) else self.gate
        if len(self._nis) == self.window:
            self._sum -= self._nis[0]
        self._nis.append(value)
        self._sum += value

    @property
    def mean_nis(self) -> float:
        """Mean NIS of the window [-] (1 when the window is not yet full)."""
        if len(self._nis) < self.window:
            return 1.0
        return max(self._sum / self.window, 0.0)

    @property
    def mismatch(self) -> bool:
        """The window's mean NIS lies above the test's upper bound."""
        return self.mean_nis > self.bound

    @property
    def sigma_factor(self) -> float:
        """Factor on the limit's sigma [-]: sqrt(mean NIS) while the test fails, else 1."""
        return math.sqrt(self.mean_nis) if self.mismatch else 1.0
