"""Live loop closure (issue 13): ``replay --auto-effects`` on a 30 s recording with an
undeclared effect; the worker's effects adopted, the last third of the limit within 3 %."""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np
import pytest

from wheel_rail_adhesion.analysis.live import Adoption, LiveAnalysis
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
    sigma = np.array([float(r["adhesion_limit_std"]) for r in rows])[last]
    assert float(np.mean(np.abs(limit[last] - true) <= 2.0 * sigma)) >= 0.9  # honest meanwhile
    assert float(np.median(error)) <= 0.03


def _estimate(stamp: float, axle: str) -> AdhesionEstimate:
    return AdhesionEstimate(
        stamp, axle, 33.3, 0.01, 0.2, 0.3, 0.01, 0.01, 0.001, "x", 1.0, "ok"
    )  # fmt: skip


def slow_cleaning(
    rig_params: object, config_params: object, axle: str, columns: np.ndarray
) -> Adoption:
    """A worker task that takes 0.5 s and always finds cleaning (module level: the
    worker process imports it)."""
    time.sleep(0.5)
    return Adoption(axle, float(columns[-1, 0]), ("cleaning",), {})


def test_observe_never_waits_for_the_worker(recording: Path) -> None:
    rig = RigParameters.from_file(recording / "rig.yaml")
    live = LiveAnalysis(rig, EstimatorConfig(), window=2.0, period=0.1)
    try:
        slowest = 0.0
        for i in range(400):  # 8 s of estimates at 50 Hz: several submissions
            started = time.perf_counter()
            live.observe([_estimate(1.0 + 0.02 * i, rig.axles[0])])
            slowest = max(slowest, time.perf_counter() - started)
        assert slowest < 0.05  # a submission, never an analysis
    finally:
        live.close()


def test_with_a_latency_the_adoption_comes_on_the_data_clock(recording: Path) -> None:
    """Estimates fed far faster than real time (a replay), latency 1 s of data time, a
    worker that needs 0.5 s of wall time: the adoption comes exactly at the first estimate
    1 s of data after the submission - observe waits for the worker there - and at no
    other; without a latency it would come whenever the worker happened to finish."""
    rig = RigParameters.from_file(recording / "rig.yaml")
    axle = rig.axles[0]
    live = LiveAnalysis(
        rig, EstimatorConfig(), window=2.0, period=0.5, latency=1.0, task=slow_cleaning
    )
    try:
        got: list[tuple[float, Adoption, float]] = []
        for i in range(200):  # 4 s of data at 50 Hz, in well under a second of wall time
            stamp = 1.0 + 0.02 * i
            started = time.perf_counter()
            got += [
                (stamp, a, time.perf_counter() - started)
                for a in live.observe([_estimate(stamp, axle)])
            ]
        assert live.analyses >= 2 and live.failures == 0
        assert len(got) == 1  # the later analyses find the effects already adopted
        stamp, adoption, waited = got[0]
        assert adoption.effects == ("cleaning",) and live.adopted[axle] == ("cleaning",)
        # submitted at the first estimate with a 1 s window (stamp 2.0): due at 3.0
        assert stamp == pytest.approx(adoption.stamp + 1.0, abs=0.011)
        assert waited > 0.2  # the worker was not done: observe waited for it
    finally:
        live.close()
