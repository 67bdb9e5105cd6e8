"""Changes of surface: a jump of the adhesion is a change, a drift is not."""

from __future__ import annotations

import numpy as np
from conftest import CONTACT

from wheel_rail_adhesion.analysis.fit import MeasuredSeries
from wheel_rail_adhesion.analysis.segments import find_surface_changes, step_statistics
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve

CURVE = CreepCurve("polach_exponential", CONTACT)


def series(adhesion_of_t) -> MeasuredSeries:
    t = np.arange(0.0, 16.0, 0.02)
    s = np.full(t.size, 0.003)
    rng = np.random.default_rng(2)
    mu = adhesion_of_t(t) + rng.normal(0.0, 0.002, t.size)
    return MeasuredSeries("a", t, np.full(t.size, 44.0), s, mu, np.full(t.size, 4e-6), 63765.0)


def test_a_jump_of_the_adhesion_is_found_within_a_tenth_of_a_second() -> None:
    changes = find_surface_changes(CURVE, series(lambda t: np.where(t < 9.0, 0.25, 0.1)))
    assert len(changes) == 1 and abs(changes[0] - 9.0) <= 0.1


def test_a_drift_of_the_adhesion_is_no_change() -> None:
    assert find_surface_changes(CURVE, series(lambda t: 0.25 - 0.1 * (1 - np.exp(-t / 4)))) == ()


def test_step_statistics_name_the_step_and_its_size() -> None:
    t = np.arange(0.0, 4.0, 0.02)
    r = np.where(t < 2.0, 0.0, 0.05) + np.random.default_rng(3).normal(0.0, 0.001, t.size)
    step, stat = step_statistics(t, r, 25)
    k = int(np.nanargmax(np.abs(stat)))
    assert abs(t[k] - 2.0) <= 0.021 and abs(step[k] - 0.05) < 0.005
