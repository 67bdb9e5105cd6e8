"""The README prints the figures of test/claims.py, and the tests hold them within 2x.

test/claims.py is the one table of the README's figures; the tests and benchmarks that
back a figure take their bounds from it. Here: every figure of the table is in README.md
as written, every bound derived from a claim is at most TOLERANCE_FACTOR (<= 2) times
looser, and the tests that back the accuracy figures use the table (no literal bound of
their own).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import claims
import pytest

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text(encoding="utf-8")
TEXT = " ".join(README.split())  # sentences wrap: compare with single spaces


def percent(value: float, digits: int) -> str:
    return f"{value * 100:.{digits}f} %"


def test_the_tolerance_rule_is_at_most_twice_the_claim() -> None:
    assert 1.0 <= claims.TOLERANCE_FACTOR <= 2.0
    for claim in (0.0026, 0.0245, 0.016, 0.13):
        assert claims.error_bound(claim) <= 2.0 * claim
    for claim in (1.0, 0.98, 0.95):
        miss = max(1.0 - claim, claims.PERCENT_STEP / 2)
        assert 1.0 - claims.coverage_bound(claim) <= 2.0 * miss + 1e-12
    assert claims.coverage_bound(0.5) == claims.COVERAGE_REQUIRED  # never below the floor
    for held in claims.TUNE_HELD_OUT:
        assert claims.tune_gain_bound(held) >= (held.before - held.after) / 2.0
    for figure in claims.SCENARIO_FIGURES:
        low, high = figure.bounds()
        assert low >= figure.low / 2.0 and high <= 2.0 * figure.high


@pytest.mark.parametrize("row", claims.ACCURACY, ids=lambda a: f"{a.recording}-{a.law}")
def test_the_accuracy_table_prints_the_claims(row: claims.Accuracy) -> None:
    line = (
        f"| {row.recording} | {row.law} | {percent(row.median_error_excited, 2)} | "
        f"{percent(row.coverage_excited, 0)} / {percent(row.coverage_before, 0)} |"
    )
    assert line in README.splitlines()


def test_the_dry_to_wet_sentence_prints_the_claims() -> None:
    default, auto = claims.dry_to_wet("polach_exponential"), claims.dry_to_wet("auto")
    assert (
        f"within {percent(default.error_one_second_after, 1)} of the new (wet) truth 1 s "
        f"after the water comes on (default law; `auto`: {percent(auto.error_one_second_after, 1)})"
        f" and stays within {percent(default.error_max_after, 1)} "
        f"({percent(auto.error_max_after, 1)}) thereafter" in TEXT
    )
    assert f"flagged {claims.SURFACE_FLAG_DELAY:g} s after the water comes on" in TEXT
    words = {0: "the recording raises no other flag", 1: "one false flag"}
    assert words[claims.FALSE_SURFACE_FLAGS_MAX] in TEXT


def test_the_spike_sentence_prints_the_claims() -> None:
    assert claims.SPIKES == 60  # "Sixty"
    assert (
        f"Sixty +-{claims.SPIKE_SIZE:g} rad/s spikes on single wheel-speed samples move the "
        f"published limits (status ok) by less than {claims.SPIKE_DEVIATION:.0%}".replace("%", " %")
        in TEXT
    )


def test_the_tuning_scores_print_the_claims() -> None:
    pairs = ", ".join(f"{h.before:.2f} -> {h.after:.2f} ({h.label})" for h in claims.TUNE_HELD_OUT)
    assert pairs in TEXT


def test_the_serialiser_figures_print_the_claims() -> None:
    assert (
        f"~{claims.SERIALISER_US:.0f} us against ~{claims.SERIALISER_RCLPY_US:.0f} us "
        "with rclpy messages" in TEXT
    )


def test_the_limits_paragraph_prints_the_claims() -> None:
    sets, free, slip = claims.POLACH_SETS, claims.POLACH_SETS_K_S_FREE, claims.SLIP_CONTROL
    assert f"is within {sets.low * 100:.2f}–{sets.high * 100:.2f} %" in TEXT
    assert all(f"`{name}`" in TEXT or f"`simulate {name}`" in TEXT for name in sets.scenarios)
    assert f"brings the wet sweeps to {free.low * 100:.2f}–{free.high * 100:.2f} %" in TEXT
    assert f"its error can reach {percent(slip.high, 0)}" in TEXT


def _functions(path: Path) -> dict[str, str]:
    """Source of each test function of a test file."""
    source = path.read_text(encoding="utf-8")
    tree = ast.parse(source)
    return {
        node.name: ast.get_source_segment(source, node) or ""
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef)
    }


@pytest.mark.parametrize(
    ("path", "function", "uses"),
    [
        (
            "estimation/test_estimator.py",
            "test_limit_accuracy_and_honest_sigma",
            ("claims.error_bound", "claims.coverage_bound"),
        ),
        ("estimation/test_estimator.py", "test_follows_dry_to_wet_within_one_second", ("claims.",)),
        (
            "estimation/test_estimator.py",
            "test_the_water_is_reported_as_a_change_of_surface",
            ("claims.SURFACE_FLAG_DELAY", "claims.FALSE_SURFACE_FLAGS_MAX"),
        ),
        (
            "estimation/test_estimator.py",
            "test_wheel_speed_spikes_move_the_limit_less_than_one_percent",
            ("claims.SPIKE_DEVIATION",),
        ),
        (
            "tuning/test_tune.py",
            "test_tuned_settings_lower_the_score_on_the_held_out_recording",
            ("claims.tune_gain_bound",),
        ),
    ],
)
def test_the_backing_tests_take_their_bounds_from_the_table(
    path: str, function: str, uses: tuple[str, ...]
) -> None:
    source = _functions(REPO / "test" / path)[function]
    for name in uses:
        assert name in source, f"{path}::{function} does not use {name}"
    if path.startswith("estimation/"):  # no bound of its own beside the table's (0.03, ...)
        asserts = "\n".join(x for x in source.splitlines() if x.strip().startswith("assert"))
        literal = re.search(r"[<>]=?\s*0\.\d+", asserts)
        assert literal is None, f"{path}::{function} has a literal bound {literal.group()}"
