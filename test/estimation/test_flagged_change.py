"""A flagged change of surface judged by the falling branch's adhesion across the flag."""

from __future__ import annotations

import pytest

from wheel_rail_adhesion.estimation.flagged_change import (
    BEFORE_WINDOW,
    CHANGE_RATIO,
    CREEPAGE_BAND,
    FlaggedChange,
    Verdict,
)

READINGS = 3
S = 0.2  # the creepage the wheel slides at [-]


def _before(check: FlaggedChange, adhesion: float, until: float = 2.0) -> None:
    """Readings of ``adhesion`` at s = S, 50 Hz, from 0 to ``until`` [s]."""
    for i in range(int(until / 0.02)):
        check.add(0.02 * i, S, adhesion)


@pytest.mark.parametrize(
    ("factor", "verdict"),
    [
        (1.0, Verdict.SAME),
        (1.0 + 0.5 * CHANGE_RATIO, Verdict.SAME),
        (1.0 + 2.0 * CHANGE_RATIO, Verdict.ROSE),
        (1.0 - 2.0 * CHANGE_RATIO, Verdict.FELL),
    ],
)
def test_the_verdict_is_the_move_of_the_falling_branch_across_the_flag(
    factor: float, verdict: Verdict
) -> None:
    check = FlaggedChange(READINGS)
    _before(check, 0.2)
    assert check.open(2.0, 0.0)
    said = [check.add(2.0 + 0.02 * i, S, factor * 0.2) for i in range(READINGS)]
    assert said[:-1] == [None] * (READINGS - 1)  # the verdict waits for its readings
    assert said[-1] is not None
    assert said[-1][0] is verdict
    assert said[-1][1] == pytest.approx(factor)
    assert not check.checking and check.add(2.1, S, 0.2) is None  # judged once


@pytest.mark.parametrize(
    ("creepage", "factor", "verdict"),
    [
        (1.5 * S, 1.0 + 2.0 * CHANGE_RATIO, Verdict.ROSE),  # rose although the branch fell
        (1.5 * S, 1.0 - 2.0 * CHANGE_RATIO, Verdict.FELL),
        (S / (1.5 * CREEPAGE_BAND), 1.0 + 2.0 * CHANGE_RATIO, Verdict.UNKNOWN),  # the slope
        (S / (0.9 * CREEPAGE_BAND), 1.0 + 2.0 * CHANGE_RATIO, Verdict.ROSE),
        (S / (1.5 * CREEPAGE_BAND), 1.0 - 2.0 * CHANGE_RATIO, Verdict.FELL),
        (S / (1.5 * CREEPAGE_BAND), 1.0, Verdict.UNKNOWN),  # may hide a fall
        (1.5 * S, 1.0, Verdict.SAME),
    ],
)
def test_on_a_creepage_that_came_down_only_a_fall_tells_the_surface(
    creepage: float, factor: float, verdict: Verdict
) -> None:
    """The falling branch rises as the creepage comes down: a rise across the flag, or an
    adhesion as high as before, then says nothing of the surface; on a creepage that went
    up every verdict stands, and a fall on one that came down does too."""
    check = FlaggedChange(READINGS)
    _before(check, 0.2)
    assert check.open(2.0, 0.0)
    said = [check.add(2.0 + 0.02 * i, creepage, factor * 0.2) for i in range(READINGS)][-1]
    assert said is not None and said[0] is verdict


def test_the_reference_is_the_stretch_before_the_detectors_lag() -> None:
    """The last 0.5 s before the flag may already be on the new surface: a jump in them
    is compared with the adhesion before it, not with itself."""
    check = FlaggedChange(READINGS)
    _before(check, 0.2, until=1.7)
    for i in range(15):  # 0.3 s on the new surface before the flag
        check.add(1.7 + 0.02 * i, S, 0.3)
    assert BEFORE_WINDOW[1] > 0.3
    assert check.open(2.0, 0.0)
    said = [check.add(2.0 + 0.02 * i, S, 0.3) for i in range(READINGS)][-1]
    assert said is not None and said[0] is Verdict.ROSE


def test_nothing_to_compare_with_opens_no_check() -> None:
    check = FlaggedChange(READINGS)
    assert not check.open(1.0, 0.0)  # no readings at all
    _before(check, 0.2, until=1.0)
    assert not check.open(5.0, 0.0)  # the last reading lies 4 s before the flag
    check.reset()
    assert not check.open(1.0, 0.0)


def test_while_judged_the_move_so_far_is_pending_and_a_close_drops_it() -> None:
    check = FlaggedChange(READINGS)
    _before(check, 0.2)
    assert check.pending_move == 0.0
    assert check.open(2.0, 0.0)
    check.add(2.0, S, 0.12)
    assert check.pending_move == pytest.approx(0.4)
    check.close()
    assert check.pending_move == 0.0 and not check.checking
