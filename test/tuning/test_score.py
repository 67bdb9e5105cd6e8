"""tuning/score: the truth-free score of a run, and ``evaluate`` as a picklable task."""

from __future__ import annotations

import json
import math
import pickle
from functools import cache
from typing import Any

import numpy as np
import pytest
from conftest import BAGS, rig_of

from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate, EstimatorConfig, Innovation
from wheel_rail_adhesion.tuning.score import (
    NIS_CAP,
    InnovationScore,
    evaluate,
    predicting_innovations,
    score_innovations,
)

RECORDING = "rig_wet_200kmh"


def innovations(errors: np.ndarray, variance: float, law: str = "a") -> list[Innovation]:
    return [
        Innovation(float(k), "w1", law, float(y), variance, float(y * y / variance), True)
        for k, y in enumerate(errors)
    ]


def base_params(name: str = RECORDING, **changes: Any) -> dict[str, Any]:
    """Rig and default estimator keys of a bundled recording, with ``changes``."""
    return rig_of(name).to_params() | EstimatorConfig().to_params() | changes


@cache
def evaluated(**changes: Any) -> dict[str, Any]:
    return evaluate(BAGS / RECORDING, base_params(**changes))


# --- the score ---------------------------------------------------------------------------


def test_honest_sigma_scores_best_and_is_consistent() -> None:
    errors = np.random.default_rng(1).normal(0.0, 0.01, 4000)
    honest = score_innovations(innovations(errors, 1e-4))
    assert honest.count == 4000
    assert honest.mean_nis == pytest.approx(1.0, abs=0.05)
    assert honest.consistency < 0.05
    assert honest.rmse == pytest.approx(0.01, rel=0.03)
    for wrong in (1e-6, 1e-5, 1e-3, 1e-2):  # over- and under-confident by 10x, 100x
        dishonest = score_innovations(innovations(errors, wrong))
        assert dishonest.score > honest.score + 0.5
        assert dishonest.consistency > 2.0
        assert dishonest.rmse == honest.rmse  # same predictions, only the sigma differs


def test_the_cap_bounds_an_outlier_and_pooling_adds_sums() -> None:
    one = score_innovations(innovations(np.array([0.0, 1.0]), 1e-4))
    assert one.capped == 1
    assert one.nll_sum == pytest.approx(0.5 * (NIS_CAP + 2 * math.log(2 * math.pi * 1e-4)))
    two = one + score_innovations(innovations(np.array([0.01]), 1e-4))
    assert two.count == 3 and two.capped == 1
    assert InnovationScore.from_dict(two.to_dict()) == two
    assert math.isnan(InnovationScore().score)


def test_bank_is_scored_by_the_law_it_published_before_the_measurement() -> None:
    def estimate(stamp: float, law: str) -> AdhesionEstimate:
        return AdhesionEstimate(
            stamp, "w1", 30.0, 0.01, 0.2, 0.3, 0.01, 0.01, 0.001, law, 0.9, "ok"
        )

    laws = ("a", "b")
    inn = [
        Innovation(float(t), "w1", law, 0.1 * (t + 1) + (law == "b"), 1.0, 0.0, True)
        for t in range(3)
        for law in laws
    ]
    published = [estimate(0.0, "b"), estimate(1.0, "b"), estimate(2.0, "a")]
    chosen = predicting_innovations(published, inn, laws)
    # first measurement: the bank's first law; then the law published one step before
    assert [i.friction_law for i in chosen] == ["a", "b", "b"]
    assert predicting_innovations(published, inn[::2], ("a",)) == inn[::2]
    with pytest.raises(ValueError, match="innovations"):
        predicting_innovations(published, inn[:-1], laws)


def test_grossly_wrong_noise_scores_worse_on_a_recording() -> None:
    default = evaluated()
    assert default["count"] == default["estimates"] > 1000
    too_wide = evaluated(model_noise=0.2)  # 50x the default: sigma far too large
    too_narrow = evaluated(
        model_noise=1e-5, wheel_speed_noise=1e-4, vehicle_speed_noise=1e-4, brake_torque_noise=1.0
    )
    drifting = evaluated(parameter_drift=5.0)
    print(
        f"\n{RECORDING}: score default {default['score']:.3f} (mean NIS "
        f"{default['mean_nis']:.3f}), model noise x50 {too_wide['score']:.3f} "
        f"({too_wide['mean_nis']:.4f}), all noise /100 {too_narrow['score']:.3f} "
        f"({too_narrow['mean_nis']:.0f}), drift x250 {drifting['score']:.3f}"
    )
    for wrong in (too_wide, too_narrow, drifting):
        assert wrong["score"] > default["score"] + 1.0
        assert wrong["consistency"] > default["consistency"]
    assert too_wide["mean_nis"] < 0.01 and too_narrow["mean_nis"] > 100.0
    assert default["truth"]["median_error_excited"] < 0.05  # truth.csv is beside the bag


def test_auto_scores_one_innovation_per_measurement() -> None:
    result = evaluate(BAGS / RECORDING, base_params(friction_law="auto"))
    assert result["innovations"] == 2 * result["count"] == 2 * result["estimates"]
    assert math.isfinite(result["score"])


def test_evaluate_is_a_picklable_task_with_a_json_result() -> None:
    assert pickle.loads(pickle.dumps(evaluate)) is evaluate
    params = base_params()
    assert pickle.loads(pickle.dumps(params)) == params
    result = evaluated()
    assert json.loads(json.dumps(result)) == result
    assert evaluate(str(BAGS / RECORDING), params) == result  # str or Path, same numbers
