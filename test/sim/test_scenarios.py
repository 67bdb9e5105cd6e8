"""Traction end to end: the motoring scenarios simulated, replayed and scored.

In traction the motor drives the wheel (negative brake torque), the wheel runs faster than
the roller: creepage s < 0 and adhesion mu < 0 (docs/bag-format.md's signs), in the recording
and in the estimates. The published adhesion limit and optimal creepage are magnitudes,
positive in braking and traction alike: the peak |mu| and the |s| where it lies.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from wheel_rail_adhesion.bag.truth import truth_beside
from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator, EstimatorConfig
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.evaluation.metrics import score_run
from wheel_rail_adhesion.replay.run import replay
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG, apply_overrides, get_scenario
from wheel_rail_adhesion.sim.simulate import recording_samples, simulate_to_bag
from wheel_rail_adhesion.sim.simulator import simulate

TRUTH_KEYS = ("t", "s", "mu", "mu_max", "s_opt")


@pytest.fixture(scope="module")
def traction_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The dry motoring sweep (15 s rehearsal) as a recording, and its replay."""
    root = tmp_path_factory.mktemp("traction")
    bag = simulate_to_bag("sweep_traction_dry_120", root / "bag", overrides={"duration": 15.0})
    summary = replay(bag, params=None, law=None, out_dir=root / "out", progress=False)
    return bag, summary.estimates_csv


def test_the_recording_is_motoring(traction_sweep: tuple[Path, Path]) -> None:
    truth = truth_beside(traction_sweep[0])
    assert truth is not None
    torque, s, mu = (truth.columns[k] for k in ("Tb", "s", "mu"))
    assert torque.min() < -20e3 and torque.max() <= 100.0  # drives, never brakes (noise aside)
    assert s.min() == pytest.approx(-0.3, abs=0.01) and s.max() < 1e-3
    spinning = s < -0.05  # far past the peak: the wheel spins
    assert np.all(mu[spinning] < 0.0) and np.all(
        np.abs(mu[spinning]) < truth.columns["mu_max"][spinning]
    )


NUMBERS = ("t", "creepage", "adhesion", "adhesion_limit", "adhesion_limit_std", "optimal_creepage")
"""The numeric columns of estimates.csv this rehearsal reads."""


def test_replayed_estimates_keep_the_signs_and_match_the_truth(
    traction_sweep: tuple[Path, Path],
) -> None:
    bag, estimates_csv = traction_sweep
    rows = list(csv.DictReader(estimates_csv.open()))
    est = {k: np.array([float(r[k]) for r in rows]) for k in NUMBERS}
    assert len(rows) == pytest.approx(750, abs=5)  # 50 Hz for 15 s: no stale traction input
    motoring = est["creepage"] < -0.005
    assert motoring.sum() > 450
    assert np.all(est["adhesion"][motoring] < 0.0)
    assert np.all(est["adhesion_limit"] > 0.0) and np.all(est["optimal_creepage"] > 0.0)
    truth = truth_beside(bag)
    assert truth is not None
    m = score_run(
        est["t"],
        est["adhesion_limit"],
        est["adhesion_limit_std"],
        {k: truth.columns[k] for k in TRUTH_KEYS},
    )
    # figures of this rehearsal with the default estimator: median error 0.2 %, 2-sigma
    # coverage 90 %, refuted 1 % (limit + 2 sigma below |mu| in the sharp torque steps)
    assert m.excited > 550
    assert m.median_error < 0.005
    assert m.coverage >= 0.85
    assert m.refuted <= 0.03


def test_anti_slip_cycling_in_traction_is_followed() -> None:
    """Wet anti-slip cycling past the peak (12 s rehearsal), in process."""
    config = apply_overrides(get_scenario("anti_slip_cycling_wet_160").config, {"duration": 12.0})
    result = simulate(config)
    values = {k.name: k.default for k in ESTIMATOR_KEYS} | BUNDLED_RIG.to_params()
    estimator = AdhesionEstimator(
        RigParameters.from_params(values), EstimatorConfig.from_params(values)
    )
    out = []
    for sample in recording_samples(result, axle=BUNDLED_RIG.axles[0]):
        out += [o for o in estimator.add(sample) if isinstance(o, AdhesionEstimate)]
    assert len(out) == pytest.approx(600, abs=6)
    s_true = result.truth["s"]
    assert s_true.min() < -2.0 * result.truth["s_opt"].max()  # spins past the peak
    m = score_run(
        np.array([e.stamp for e in out]),
        np.array([e.adhesion_limit for e in out]),
        np.array([e.adhesion_limit_std for e in out]),
        {k: result.truth[k] for k in TRUTH_KEYS},
    )
    # default estimator: median error 0.4 %, coverage 99.8 %, sigma 16 % of the limit
    assert m.median_error < 0.01
    assert m.coverage >= 0.95
    assert m.refuted == 0.0
