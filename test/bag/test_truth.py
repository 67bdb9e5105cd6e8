"""Ground truth files and the accuracy figures of the estimator against them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wheel_rail_adhesion.bag.truth import (
    TRUTH_COLUMNS,
    limit_errors,
    load_truth,
    score_limits,
    truth_beside,
)
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate


def write_truth(
    path: Path, t: np.ndarray, s: np.ndarray, mu_max: float = 0.4, s_opt: float = 0.01
) -> Path:
    rows = [",".join(TRUTH_COLUMNS)]
    rows += [f"{ti},30,65,1000,{si},0.2,{mu_max},{s_opt}" for ti, si in zip(t, s, strict=True)]
    path.write_text("\n".join(rows) + "\n")
    return path


def estimate(t: float, limit: float, std: float) -> AdhesionEstimate:
    return AdhesionEstimate(
        t, "a1", 30.0, 0.0, 0.0, limit, std, 0.01, 0.001, "polach_exponential", 1.0, "ok"
    )


def test_scores_split_at_the_first_excitation_and_count_the_2_sigma_band(tmp_path) -> None:
    t = np.arange(0.0, 10.0, 0.5)
    s = np.where(t < 5.0, 0.001, 0.008)  # |s| passes s_opt/2 = 0.005 at t = 5 s, for good
    s[-1] = 0.0  # falling back later does not un-excite
    truth = load_truth(write_truth(tmp_path / "truth.csv", t, s))
    estimates = [estimate(ti, 0.44 if ti < 5.0 else 0.404, 0.03 if ti < 5.0 else 0.001) for ti in t]
    error, inside = limit_errors(estimates, truth)
    assert error[0] == pytest.approx(0.1) and error[-1] == pytest.approx(0.01)
    assert inside[:10].all() and not inside[10:].any()  # 0.04 <= 2 * 0.03; 0.004 > 0.002
    scores = score_limits(estimates, truth)
    assert (scores.samples_unexcited, scores.samples_excited) == (10, 10)
    assert scores.median_error_excited == pytest.approx(0.01)
    assert (scores.coverage_unexcited, scores.coverage_excited) == (1.0, 0.0)
    assert scores.overclaimed_excited == 1.0  # 0.404 - 2 * 0.001 lies above the true 0.4


def test_an_estimate_below_the_truth_misses_coverage_without_overclaiming(tmp_path) -> None:
    """Under the truth by more than 2 sigma: outside the band, but on the safe side; a
    traction limit (negative) is judged by its magnitude."""
    t = np.arange(0.0, 2.0, 0.5)
    truth = load_truth(write_truth(tmp_path / "truth.csv", t, np.full_like(t, 0.008)))
    low = score_limits([estimate(ti, 0.39, 0.001) for ti in t], truth)
    assert low.coverage_excited == 0.0 and low.overclaimed_excited == 0.0
    traction = score_limits([estimate(ti, -0.41, 0.001) for ti in t], truth)
    assert traction.coverage_excited == 0.0 and traction.overclaimed_excited == 1.0


def test_truth_is_interpolated_on_the_sensor_clock(tmp_path) -> None:
    truth = load_truth(
        write_truth(tmp_path / "truth.csv", np.array([0.0, 1.0]), np.array([0.0, 0.01]))
    )
    assert truth.at(np.array([0.25]), "s") == pytest.approx([0.0025])


def test_a_truth_file_without_a_column_is_refused(tmp_path) -> None:
    (tmp_path / "truth.csv").write_text("t,V,s\n0,30,0.001\n")
    with pytest.raises(ValueError, match="lacks column"):
        load_truth(tmp_path / "truth.csv")


def test_only_simulated_recordings_have_a_truth(tmp_path) -> None:
    assert truth_beside(tmp_path) is None
    write_truth(tmp_path / "truth.csv", np.array([0.0, 1.0]), np.array([0.0, 0.02]), 0.35)
    truth = truth_beside(tmp_path)
    assert truth is not None
    assert truth.t.tolist() == [0.0, 1.0] and truth.creepage.tolist() == [0.0, 0.02]
    assert truth.adhesion_limit.tolist() == [0.35, 0.35]
    assert truth.optimal_creepage.tolist() == [0.01, 0.01] and truth.adhesion.tolist() == [0.2, 0.2]


def test_no_estimates_no_score(tmp_path) -> None:
    truth = load_truth(
        write_truth(tmp_path / "truth.csv", np.array([0.0, 1.0]), np.array([0.0, 0.0]))
    )
    with pytest.raises(ValueError, match="no estimates"):
        score_limits([], truth)
