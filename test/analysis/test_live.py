"""Live loop closure (issue 13): ``replay --auto-effects`` on a 30 s recording with an
undeclared effect; the worker's effects adopted, the last third of the limit within 3 %."""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np
import pytest

from wheel_rail_adhesion.analysis.live import LiveAnalysis
from wheel_rail_adhesion.bag.truth import load_truth
from wheel_rail_adhesion.cli.main import main
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.estimator import EstimatorConfig
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.sim.simulate import simulate_to_bag


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate_to_bag("sweep_with_cleaning", tmp_path_factory.mktemp("live") / "rec")


@pytest.mark.loop_acceptance
def test_auto_effects_bring_the_last_third_within_3_percent(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "replay"
    args = ["replay", str(recording), "--out", str(out), "--no-progress", "--auto-effects"]
    assert main(args) == 0
    assert "auto effects:" in capsys.readouterr().err
    with (out / "estimates.csv").open() as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["t"]) for r in rows])
    limit = np.array([float(r["adhesion_limit"]) for r in rows])
    truth = load_truth(recording / "truth.csv")
    last = t >= t[0] + (t[-1] - t[0]) * 2.0 / 3.0
    true = truth.at(t[last], "mu_max")
    error = np.abs(limit[last] - true) / np.abs(true)
    assert float(np.median(error)) <= 0.03


def test_observe_never_waits_for_the_worker(recording: Path) -> None:
    rig = RigParameters.from_file(recording / "rig.yaml")
    live = LiveAnalysis(rig, EstimatorConfig(), window=2.0, period=0.1)
    try:
        slowest = 0.0
        for i in range(400):  # 8 s of estimates at 50 Hz: several submissions
            e = AdhesionEstimate(
                1.0 + 0.02 * i,
                rig.axles[0],
                33.3,
                0.01,
                0.2,
                0.3,
                0.01,
                0.01,
                0.001,
                "x",
                1.0,
                "ok",
            )
            started = time.perf_counter()
            live.observe([e])
            slowest = max(slowest, time.perf_counter() - started)
        assert slowest < 0.05  # a submission, never an analysis
    finally:
        live.close()
