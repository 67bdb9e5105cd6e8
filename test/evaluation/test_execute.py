"""Tests of one matrix run: simulation (and its cache), the estimator's input, the scores."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wheel_rail_adhesion.bag.truth import Truth, score_limits
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.estimation.samples import WHEEL_SPEED, Sample
from wheel_rail_adhesion.evaluation.execute import (
    default_estimator,
    run_scenario,
    score_estimates,
    simulated,
)
from wheel_rail_adhesion.evaluation.matrix import build_matrix

SHORT = 9.0
"""Length of the tests' runs [s] (the matrix's are 20-30 s)."""


def short(index: int, part: str = "tune") -> object:
    return replace(build_matrix(part)[index], duration=SHORT)


DRY_SWEEP = short(0)  # T00: dry braking sweep, 80 km/h, no effect
DRY_TO_WET = short(13)  # T13: dry -> wet traction sweep


class TruthEstimator:
    """Publishes ``scale`` x the true limit with sigma ``rel_std`` x limit at 50 Hz (on the
    wheel-speed samples): a perfect estimator (scale 1) or a biased, overconfident one."""

    def __init__(self, truth: dict[str, np.ndarray], scale: float, rel_std: float) -> None:
        self.truth, self.scale, self.rel_std = truth, scale, rel_std
        self.next = -np.inf

    def add(self, sample: Sample) -> list[AdhesionEstimate]:
        if sample.channel != WHEEL_SPEED or sample.stamp < self.next:
            return []
        self.next = sample.stamp + 0.02
        limit = self.scale * float(np.interp(sample.stamp, self.truth["t"], self.truth["mu_max"]))
        return [
            AdhesionEstimate(
                stamp=sample.stamp,
                axle="wheelset_1",
                vehicle_speed=30.0,
                creepage=0.0,
                adhesion=0.0,
                adhesion_limit=limit,
                adhesion_limit_std=self.rel_std * limit,
                optimal_creepage=0.01,
                optimal_creepage_std=0.001,
                friction_law="polach_exponential",
                law_probability=1.0,
                status="ok",
            )
        ]

    def flush(self) -> list[AdhesionEstimate]:
        return []


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("simulations")


def test_cached_simulation_gives_the_same_input(cache: Path) -> None:
    samples, truth = simulated(DRY_SWEEP, cache)
    assert len(list(cache.glob("*.npz"))) == 1
    again, truth_again = simulated(DRY_SWEEP, cache)
    assert again == samples
    assert all(np.array_equal(truth[k], truth_again[k]) for k in truth)
    fresh, _ = simulated(DRY_SWEEP, None)
    assert fresh == samples


def test_a_perfect_estimator_passes_and_an_overconfident_one_fails(cache: Path) -> None:
    _, truth = simulated(DRY_TO_WET, cache)
    perfect = run_scenario(DRY_TO_WET, str(cache), TruthEstimator(truth, 1.0, 0.03))
    assert perfect["excited"] > 100
    assert perfect["median_error"] == 0.0 and perfect["coverage"] == 1.0
    assert perfect["refuted"] == 0.0
    assert perfect["follow_time"] == pytest.approx(0.0, abs=0.03)  # at once, to a sample
    assert perfect["sharpness"] == pytest.approx(0.03)
    assert perfect["pass_trust"] and perfect["pass_sharp"] is False  # z spread 0 on clean
    assert perfect["limit_sign"] == 1.0
    biased = run_scenario(DRY_TO_WET, str(cache), TruthEstimator(truth, 1.03, 0.002))
    assert biased["median_error"] == pytest.approx(0.03)
    assert biased["coverage"] == 0.0 and not biased["passed"]
    assert biased["failures"].split()[0] == "coverage" and "error" not in biased["failures"]
    assert biased["follow_time"] == pytest.approx(0.0, abs=0.03)  # 3 % is within 5 %
    late = run_scenario(DRY_TO_WET, str(cache), TruthEstimator(truth, 1.08, 0.03))
    assert late["follow_time"] == np.inf and "error" in late["failures"]


def test_default_estimator_scores_agree_with_the_truth_module(cache: Path) -> None:
    """The matrix's median error and coverage are bag/truth.py's on the same estimates."""
    samples, columns = simulated(DRY_SWEEP, cache)
    estimator = default_estimator(DRY_SWEEP)
    estimates = [o for s in samples for o in estimator.add(s) if isinstance(o, AdhesionEstimate)]
    estimates += [o for o in estimator.flush() if isinstance(o, AdhesionEstimate)]
    assert len(estimates) == pytest.approx(50 * SHORT, rel=0.03)
    mine = score_estimates(estimates, columns, ())
    truth = Truth(
        columns["t"], columns["s"], columns["mu"], columns["mu_max"], columns["s_opt"], columns
    )
    theirs = score_limits(estimates, truth)
    assert mine.excited == theirs.samples_excited
    assert mine.median_error == pytest.approx(theirs.median_error_excited, rel=1e-12)
    assert mine.coverage == pytest.approx(theirs.coverage_excited, rel=1e-12)
    row = run_scenario(DRY_SWEEP, str(cache))
    assert row["median_error"] == mine.median_error and row["coverage"] == mine.coverage
    assert row["clean"] and row["effects"] == "none" and row["name"] == DRY_SWEEP.name
