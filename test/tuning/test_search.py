"""tuning/search: the log-scaled search space and the seeded batch optimiser."""

from __future__ import annotations

import json
import math
from functools import cache
from typing import Any

import numpy as np
import pytest
from conftest import rig_of

from wheel_rail_adhesion.estimation.estimator import EstimatorConfig
from wheel_rail_adhesion.tuning.search import (
    CANDIDATE_KEYS,
    DEFAULT_KEYS,
    SearchResult,
    Trial,
    optimise,
    propose,
    search_space,
)

RECORDING = "rig_wet_200kmh"


def base_params(name: str = RECORDING, **changes: Any) -> dict[str, Any]:
    """Rig and default estimator keys of a bundled recording, with ``changes``."""
    return rig_of(name).to_params() | EstimatorConfig().to_params() | changes


@cache
# --- the search space and the optimiser --------------------------------------------------


def test_search_space_is_log_scaled_around_the_start_within_the_key_ranges() -> None:
    space = search_space(
        base_params(),
        ["model_noise", "gate_probability", "change_detection_count", "parameter_drift"],
    )
    box = {row["key"]: row for row in space.describe()}
    assert box["model_noise"]["lower"] == pytest.approx(4e-5)
    assert box["model_noise"]["upper"] == pytest.approx(0.2)  # the key's maximum
    assert box["gate_probability"]["lower"] == pytest.approx(0.9)
    assert box["gate_probability"]["upper"] == pytest.approx(0.99999)
    assert box["change_detection_count"]["lower"] == 1
    assert box["change_detection_count"]["upper"] == 100
    assert space.start() == {
        "model_noise": 0.004,
        "gate_probability": 0.999,
        "change_detection_count": 3,
        "parameter_drift": 0.02,
    }
    middle = space.candidate([0.5, 0.5, 0.5, 0.5])
    assert middle["parameter_drift"] == pytest.approx(0.02, rel=0.01)  # box not cut
    assert middle["model_noise"] == pytest.approx(math.sqrt(4e-5 * 0.2), rel=0.01)
    assert middle["gate_probability"] == pytest.approx(0.999, abs=1e-5)
    assert isinstance(middle["change_detection_count"], int)
    assert np.allclose(space.unit(middle), 0.5, atol=0.01)
    assert set(DEFAULT_KEYS) <= set(CANDIDATE_KEYS) and "stale_timeout" in CANDIDATE_KEYS
    assert DEFAULT_KEYS == ("model_noise", "parameter_drift")


@pytest.mark.parametrize(
    ("keys", "match"),
    [
        (["shear_modulus"], "cannot tune"),
        (["model_noise", "model_noise"], "repeated"),
        ([], "no keys"),
    ],
)
def test_search_space_refuses(keys: list[str], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        search_space(base_params(), keys)


def test_search_space_needs_a_positive_start() -> None:
    with pytest.raises(ValueError, match="log scale"):
        search_space(base_params(parameter_drift=0.0), ["parameter_drift"])


def bowl(candidates: list[dict[str, Any]]) -> list[float]:
    """A synthetic score with its minimum at model_noise 3e-4, parameter_drift 0.5."""
    return [
        math.log(c["model_noise"] / 3e-4) ** 2 + math.log(c["parameter_drift"] / 0.5) ** 2
        for c in candidates
    ]


def run_search(seed: int) -> tuple[list[Any], list[int]]:
    space = search_space(base_params(), ["model_noise", "parameter_drift"])
    batches: list[int] = []

    def score_batch(_round: int, batch: list[dict[str, Any]]) -> list[float]:
        batches.append(len(batch))
        return bowl(batch)

    result = optimise(space, score_batch, candidates=8, rounds=2, seed=seed)
    assert result.start.candidate == space.start() and result.start.index == 0
    return list(result.trials), batches


def test_optimiser_is_deterministic_for_a_seed_and_improves() -> None:
    trials, batches = run_search(seed=7)
    again, _ = run_search(seed=7)
    other, _ = run_search(seed=8)
    assert trials == again
    assert [t.candidate for t in trials] != [t.candidate for t in other]
    assert batches[0] == 9 and len(batches) == 3  # the start + 8, then 8 per round
    best = min(trials, key=lambda t: t.score)
    assert best.score < 0.1 * trials[0].score
    assert {t.round for t in trials} == {0, 1, 2}
    keys = [json.dumps(t.candidate, sort_keys=True) for t in trials]
    assert len(set(keys)) == len(keys)  # every candidate scored once


def test_tolerance_chooses_the_widest_setting_the_data_cannot_tell_from_the_best() -> None:
    space = search_space(base_params(), ["model_noise", "parameter_drift"])
    trials = (
        Trial(0, 0, space.start(), 0.0),
        Trial(1, 0, {"model_noise": 1e-4, "parameter_drift": 1e-3}, -1.0),
        Trial(2, 1, {"model_noise": 3e-4, "parameter_drift": 8e-3}, -0.99),
        Trial(3, 1, {"model_noise": 0.1, "parameter_drift": 1.0}, -0.5),
        Trial(4, 1, {"model_noise": 0.1, "parameter_drift": 1.0}, math.nan),
    )
    assert SearchResult(trials, space, tolerance=0.0).chosen == trials[1]  # the best
    widened = SearchResult(trials, space)  # default tolerance 0.02
    assert widened.best == trials[1] and widened.chosen == trials[2]
    assert SearchResult(trials, space, tolerance=10.0).chosen == trials[3]  # NaN never


def test_proposals_stay_in_the_box_around_the_centre() -> None:
    space = search_space(base_params(), ["model_noise", "parameter_drift"])
    near = propose(space, 16, seed=0, round_index=1, centre=[0.95, 0.5], width=0.25)
    units = np.array([space.unit(c) for c in near])
    assert units[:, 0].min() >= 0.75 - 1e-3 and units[:, 0].max() <= 1.0
    assert units[:, 1].min() >= 0.375 - 1e-3 and units[:, 1].max() <= 0.625 + 1e-3
    assert propose(space, 5, seed=0, round_index=0) == propose(space, 5, seed=0, round_index=0)
