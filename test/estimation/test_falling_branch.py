"""The falling branch's record: references at a creepage no smaller, and ceilings at a
creepage no larger, once old enough."""

from __future__ import annotations

import pytest

from wheel_rail_adhesion.estimation.falling_branch import FALLING_AGE, FallingBranch


def test_a_reading_is_a_reference_only_once_it_is_old_enough() -> None:
    branch = FallingBranch()
    branch.record(0.2, 1.0, 0.25, 1.0, 2.0, 7.5)
    assert branch.reference(0.2, 1.0 + 0.5 * FALLING_AGE) is None
    ref = branch.reference(0.2, 1.0 + FALLING_AGE)
    assert ref is not None
    assert (ref.lower, ref.decline, ref.age, ref.heat_rise) == (0.25, 1.0, 2.0, 7.5)


def test_the_reference_is_the_highest_at_a_creepage_no_smaller() -> None:
    """Readings at s = 0.1 (0.30), 0.2 (0.25), 0.3 (0.20): at s = 0.15 the reference is
    the one at 0.2 (the one at 0.1 lies below, where a falling branch is higher); above
    every creepage recorded there is none."""
    branch = FallingBranch()
    for i, (s, lower) in enumerate(((0.1, 0.30), (0.2, 0.25), (0.3, 0.20))):
        branch.record(s, 0.1 * i, lower, 0.9 + 0.01 * i, float(i), 0.0)
    later = 10.0
    ref = branch.reference(0.15, later)
    assert ref is not None
    assert ref.lower == 0.25 and ref.decline == pytest.approx(0.91) and ref.age == 1.0
    assert branch.reference(0.5, later) is None
    within_a_bin = branch.reference(0.1 * 1.005, later)  # the same bin as s = 0.1
    assert within_a_bin is not None and within_a_bin.lower == 0.30


def test_the_ceiling_is_the_lowest_upper_bound_at_a_creepage_no_larger() -> None:
    """Upper bounds at s = 0.1 (0.32), 0.2 (0.27), 0.3 (0.22): at s = 0.25 a stationary
    branch transmits no more than at 0.2; below every creepage recorded nothing caps it."""
    branch = FallingBranch()
    for i, (s, upper) in enumerate(((0.1, 0.32), (0.2, 0.27), (0.3, 0.22))):
        branch.record(s, float(i), upper - 0.02, 1.0, 0.0, 0.0, upper)
    assert branch.ceiling(0.25, 1.0 + 0.5 * FALLING_AGE) == 0.32  # 0.2 not yet of age
    assert branch.ceiling(0.25, 10.0) == 0.27
    assert branch.ceiling(0.05, 10.0) == float("inf")
