"""One run of the matrix in process: simulate, estimate with the defaults, score.

    MatrixScenario -> simulate (sim/simulator) -> recording_samples (the replay's input,
    sim/simulate) -> AdhesionEstimator with the node's defaults and the declared rig sheet
    -> score_run against the truth

The estimator gets exactly what ``replay`` would give it for the recording
``simulate_to_bag`` writes with no params file: every estimator key at its config/keys
default, the rig keys of the declared sheet (no model.yaml, no effect declared).

Simulations do not depend on the estimator, so their samples and truth can be kept in a
cache directory (``cache_dir``; one ``.npz`` per run, keyed by the configuration and
:data:`SIMULATION_VERSION`): re-scoring the matrix after an estimator change then costs
the estimator's time only.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from wheel_rail_adhesion.estimation.samples import CHANNELS, VEHICLE_SPEED, Sample
from wheel_rail_adhesion.evaluation.matrix import MatrixScenario
from wheel_rail_adhesion.evaluation.metrics import (
    EXCITATION_FRACTION,
    RunMetrics,
    excited_at,
    score_run,
    verdict,
)

TRUTH_KEYS = ("t", "s", "mu", "mu_max", "s_opt")
"""Truth columns the scores need."""


SIMULATION_VERSION = 1
"""Version of the simulator's numbers in the cache key: raise it with any change to the
simulator, its contact or sensor models that changes what a configuration simulates."""


def simulation_key(scenario: MatrixScenario) -> str:
    """Cache key of a scenario's simulation: its configuration (every field, as JSON) and
    :data:`SIMULATION_VERSION`. Edits that do not change the numbers (messages, error
    types, names) leave the cache valid; a change of the numbers must raise the version."""
    config = json.dumps(asdict(scenario.config()), sort_keys=True, default=str)
    text = f"{SIMULATION_VERSION}\0{config}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def simulated(
    scenario: MatrixScenario, cache_dir: str | Path | None = None
) -> tuple[list[Sample], dict[str, np.ndarray]]:
    """The estimator's input samples and the truth columns of ``scenario``, simulated or
    taken from ``cache_dir``."""
    from wheel_rail_adhesion.sim.simulate import recording_samples
    from wheel_rail_adhesion.sim.simulator import simulate

    config = scenario.config()
    axle = config.rig.axles[0]
    path = Path(cache_dir) / f"{simulation_key(scenario)}.npz" if cache_dir else None
    if path is not None and path.is_file():
        data = np.load(path)
        channel, stamp, value = data["channel"], data["stamp"], data["value"]
        samples = [
            Sample(t, CHANNELS[c], None if CHANNELS[c] == VEHICLE_SPEED else axle, v)
            for t, c, v in zip(stamp.tolist(), channel.tolist(), value.tolist(), strict=True)
        ]
        return samples, {k: data[f"truth_{k}"] for k in TRUTH_KEYS}
    result = simulate(config)
    samples = recording_samples(result, axle=axle)
    truth = {k: np.asarray(result.truth[k], dtype=float) for k in TRUTH_KEYS}
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {f"truth_{k}": v for k, v in truth.items()}
        arrays |= {
            "channel": np.array([CHANNELS.index(s.channel) for s in samples], dtype=np.int8),
            "stamp": np.array([s.stamp for s in samples]),
            "value": np.array([s.value for s in samples]),
        }
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz")  # atomic for parallel runs
        with os.fdopen(fd, "wb") as out:
            np.savez(out, **arrays)  # type: ignore[arg-type]  # numpy's stub: allow_pickle
        os.replace(tmp, path)
    return samples, truth


def default_estimator(scenario: MatrixScenario) -> Any:
    """The AdhesionEstimator the replay would build for the scenario's recording."""
    from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS
    from wheel_rail_adhesion.config.rig_sheet import RigParameters
    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator, EstimatorConfig

    values = {k.name: k.default for k in ESTIMATOR_KEYS} | scenario.config().rig.to_params()
    return AdhesionEstimator(RigParameters.from_params(values), EstimatorConfig.from_params(values))


def run_scenario(
    scenario: MatrixScenario,
    cache_dir: str | None = None,
    estimator: Any = None,
    twins: bool = False,
) -> dict[str, Any]:
    """Run and score one scenario; a JSON-ready row: the scenario's settings, the
    :class:`~wheel_rail_adhesion.evaluation.metrics.RunMetrics`, the verdict and timings.

    ``estimator``: an object with the estimator's ``add``/``flush`` (default: the default
    AdhesionEstimator) - the tests score known estimators through the same path.
    ``twins``: also ``information_floor`` and ``sigma_floor``, the medians over the scored
    estimates of the error no estimator can avoid on the run or a twin of its surface, and
    of the smallest sigma that holds both (:func:`information_floors`; runs without
    effects, NaN otherwise and without ``twins``). A plain top-level function of
    picklable arguments, for the process pool and Dask.
    """
    from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate

    started = time.perf_counter()
    samples, truth = simulated(scenario, cache_dir)
    simulated_at = time.perf_counter()
    estimator = default_estimator(scenario) if estimator is None else estimator
    estimates: list[AdhesionEstimate] = []
    for sample in samples:
        estimates.extend(o for o in estimator.add(sample) if isinstance(o, AdhesionEstimate))
    estimates.extend(o for o in estimator.flush() if isinstance(o, AdhesionEstimate))
    estimated_at = time.perf_counter()
    clock = float(truth["t"][0])
    changes = () if scenario.change_time is None else (clock + scenario.change_time,)
    metrics = score_estimates(estimates, truth, changes, scenario.excitation_fraction)
    judged = verdict(metrics, clean=scenario.clean)
    floor = sigma_floor = float("nan")
    if twins and not scenario.effects:
        floor, sigma_floor = information_floors(scenario, samples, truth, estimates)
    floored_at = time.perf_counter()
    return {
        "name": scenario.name,
        "part": scenario.part,
        "speed_kmh": scenario.speed_kmh,
        "surface": scenario.surface,
        "test": scenario.test,
        "direction": scenario.direction,
        "slip_area_ratio": scenario.slip_area_ratio,
        "noise": scenario.noise,
        "effects": "+".join(scenario.effects) or "none",
        "rig": scenario.rig,
        "seed": scenario.seed,
        "clean": scenario.clean,
        **metrics.to_dict(),
        "limit_sign": _sign(estimates),
        "pass_trust": judged.trust,
        "pass_sharp": judged.sharp,
        "passed": judged.passed,
        "failures": " ".join(judged.failures),
        "information_floor": floor,
        "sigma_floor": sigma_floor,
        "simulate_s": round(simulated_at - started, 3),
        "estimate_s": round(estimated_at - simulated_at, 3),
        "twins_s": round(floored_at - estimated_at, 3),
    }


def information_floors(
    scenario: MatrixScenario,
    samples: list[Sample],
    truth: dict[str, np.ndarray],
    estimates: list[Any],
) -> tuple[float, float]:
    """Medians over the scored estimates (:func:`~.metrics.excited_at`) of the error no
    estimator can avoid on the run or a twin of its surface, and of the smallest sigma
    that holds the run's and its extreme twins' peaks [-, of the limit]
    (:func:`~wheel_rail_adhesion.evaluation.twins.run_floor`, on the default estimator's
    own readings); NaN without a scored estimate."""
    from wheel_rail_adhesion.evaluation.twins import run_floor

    stamps = np.array([e.stamp for e in estimates], dtype=float)
    excited = excited_at(stamps, truth, scenario.excitation_fraction)
    if not excited.any():
        return float("nan"), float("nan")
    axle = scenario.config().rig.axles[0]
    readings = list(default_estimator(scenario).measurements(samples, axle))
    floors = run_floor(scenario, readings, truth, stamps, float(stamps[np.argmax(excited)]))
    return float(np.median(floors.error[excited])), float(np.median(floors.sigma[excited]))


def score_estimates(
    estimates: list[Any],
    truth: dict[str, np.ndarray],
    change_stamps: tuple[float, ...],
    excitation_fraction: float = EXCITATION_FRACTION,
) -> RunMetrics:
    """:func:`score_run` of published estimates (AdhesionEstimate records)."""
    return score_run(
        np.array([e.stamp for e in estimates], dtype=float),
        np.array([e.adhesion_limit for e in estimates], dtype=float),
        np.array([e.adhesion_limit_std for e in estimates], dtype=float),
        truth,
        change_stamps=change_stamps,
        surface_changes_flagged=sum(bool(e.surface_change) for e in estimates),
        excitation_fraction=excitation_fraction,
    )


def _sign(estimates: list[Any]) -> float:
    """Sign of the published limits (+1 all positive, -1 all negative, 0 mixed/none)."""
    signs = {np.sign(e.adhesion_limit) for e in estimates}
    return float(signs.pop()) if len(signs) == 1 else 0.0
