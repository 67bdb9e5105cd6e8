"""Acceptance of the analyser (issue 5) on simulated recordings with an undeclared effect.

Each recording is made by the project's own roller-rig simulator (``simulate``), whose
effect models (rig_effects.py) are written independently of the analyser's candidates
(effects.py). The rig.yaml of each recording does not mention the effect, and the folder
has a neutral name.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from wheel_rail_adhesion.analysis.report import run_analysis
from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.bag.truth import limit_errors, load_truth
from wheel_rail_adhesion.cli.main import main
from wheel_rail_adhesion.config.rig_sheet import RigParameters, load_params_file
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimate,
    AdhesionEstimator,
    EstimatorConfig,
)

SCENARIOS = {
    "sweep_with_cleaning": "cleaning",
    "sweep_with_thermal": "thermal",
    "sweep_with_creepage_offset": "creepage_offset",
    "sweep_with_sensor_delay": "sensor_delay",
    "speed_ramp_wet": "speed_dependence",
    "sweep_no_effect": "none",
}


@pytest.fixture(scope="module")
def recordings(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("rig")
    out = {}
    for i, scenario in enumerate(SCENARIOS):
        path = root / f"test_{i}"  # neutral name: the analyser sees only the data
        assert main(["simulate", scenario, "--out", str(path)]) == 0
        assert "effect" not in (path / "rig.yaml").read_text()
        out[scenario] = path
    return out


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_analyze_names_the_undeclared_effect(
    recordings: dict[str, Path], scenario: str, tmp_path: Path
) -> None:
    expected = SCENARIOS[scenario]
    analysis = run_analysis(recordings[scenario], out_dir=tmp_path)
    report = json.loads((tmp_path / "report.json").read_text())
    assert analysis.effect == report["effect"] == expected
    if expected == "none":
        assert report["cv_rmse_after"] == report["cv_rmse_before"]
        return
    assert report["cv_rmse_after"] <= 0.5 * report["cv_rmse_before"]
    assert report["truth_rmse_after"] < report["truth_rmse_before"]  # against the simulator


def test_replay_with_model_yaml_lowers_the_limit_error_under_adhesion_recovery(
    recordings: dict[str, Path], tmp_path: Path
) -> None:
    bag = recordings["sweep_with_cleaning"]
    assert main(["analyze", str(bag), "--out", str(tmp_path / "an")]) == 0
    truth = load_truth(bag / "truth.csv")
    samples = list(open_recording(bag).samples())
    rig = RigParameters.from_file(bag / "rig.yaml")

    def mean_limit_error(params_file: Path) -> float:
        estimator = AdhesionEstimator(
            rig, EstimatorConfig.from_params(load_params_file(params_file))
        )
        out = []
        for s in samples:
            out.extend(estimator.add(s))
        errors, _ = limit_errors([o for o in out if isinstance(o, AdhesionEstimate)], truth)
        return float(np.mean(errors))

    before = mean_limit_error(bag / "rig.yaml")
    after = mean_limit_error(tmp_path / "an" / "model.yaml")
    assert after < before
    # and the replay CLI accepts the params file
    assert (
        main(
            [
                "replay",
                str(bag),
                "--params",
                str(tmp_path / "an" / "model.yaml"),
                "--out",
                str(tmp_path / "replay"),
                "--no-progress",
            ]
        )
        == 0
    )
    assert "cleaning" in (tmp_path / "an" / "model.yaml").read_text()
