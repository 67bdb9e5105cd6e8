"""The replay's estimates on the bundled recordings are pinned byte for byte (test/golden.py)."""

from __future__ import annotations

import pytest
from golden import RUNS, estimates_digest, load_pins, run_key


@pytest.mark.parametrize(("name", "law"), RUNS, ids=[run_key(n, law) for n, law in RUNS])
def test_estimates_match_their_pin(name: str, law: str | None) -> None:
    assert estimates_digest(name, law) == load_pins()[run_key(name, law)]
