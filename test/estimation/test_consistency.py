"""The time-average NIS test of a law filter's innovations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2

from wheel_rail_adhesion.estimation.consistency import NIS_WINDOW, InnovationConsistency

GATE = float(chi2.ppf(0.999, df=1))


def test_consistent_innovations_pass_the_nis_test() -> None:
    rng = np.random.default_rng(5)
    c = InnovationConsistency(GATE)
    fired = 0
    for y in rng.normal(0.0, 1.0, 20 * NIS_WINDOW):
        c.add(float(y * y))
        fired += c.mismatch
    assert fired / (20 * NIS_WINDOW) < 0.02  # the test's 1 % false alarms, per window
    assert c.sigma_factor == 1.0 or c.mismatch


def test_sigma_grows_on_misfit_and_comes_back() -> None:
    rng = np.random.default_rng(6)
    c = InnovationConsistency(GATE)
    for y in rng.normal(0.0, 2.0, NIS_WINDOW):  # innovations twice the predicted std
        c.add(float(y * y))
    assert c.mismatch
    assert c.sigma_factor == pytest.approx(2.0, rel=0.25)
    for y in rng.normal(0.0, 1.0, NIS_WINDOW):
        c.add(float(y * y))
    assert not c.mismatch and c.sigma_factor == 1.0
    c.add(math.inf)  # a non-finite NIS counts as a gated one
    assert c.mean_nis <= 1.0 + GATE / NIS_WINDOW
