"""The replay's estimates on the bundled recordings are pinned (test/golden.py): the same
rows, texts and stamps, every number within 1e-9 of the pinned copy."""

from __future__ import annotations

import pytest
from golden import RUNS, TOLERANCE, differences, estimates_text, pinned_text, run_key


@pytest.mark.parametrize(("name", "law"), RUNS, ids=[run_key(n, law) for n, law in RUNS])
def test_estimates_match_their_pin(name: str, law: str | None) -> None:
    assert differences(estimates_text(name, law), pinned_text(name, law)) == []


def test_the_comparison_catches_a_changed_number_a_text_and_a_missing_row() -> None:
    pinned = "t,adhesion_limit,friction_law\n1.5,0.25,rational\n2.5,0.26,rational\n"
    assert differences(pinned.replace("0.25,", f"{0.25 + 0.5 * TOLERANCE},"), pinned) == []
    assert differences(pinned.replace("0.25,", f"{0.25 + 2 * TOLERANCE},"), pinned)
    assert differences(pinned.replace("1.5,", "1.5000000001,"), pinned)  # stamps exact
    assert differences(pinned.replace("rational\n2", "auto\n2"), pinned)
    assert differences(pinned.rsplit("2.5", 1)[0], pinned)
