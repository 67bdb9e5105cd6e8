"""Benchmark behind the README's "Limits" figures: the default estimator on simulated rigs
that follow Polach's published parameter sets, with k_S estimated too, and under slip
control after a change of surface (test/claims.py: SCENARIO_FIGURES).

Each scenario of ``wheel-rail-adhesion simulate --list`` named by a figure is simulated
in-process at its own seed (the simulator's samples as a replay reads them,
``sim.simulate.recording_samples``), run through ``AdhesionEstimator`` with the figure's
``slip_area_ratio`` and every other key at its default, and scored against its truth
(bag/truth.py). A figure is met when every scenario's value lies within the claim's
bounds, [low / 2, 2 high]: outside them, the estimator regressed or the README's figure
is outdated (change test/claims.py and the README together).

    .venv/bin/python benchmarks/bench_limits.py

Prints a table; exits 1 when a figure is not met. Takes minutes (a simulation of 20-30 s
of rig time per scenario).
"""

from __future__ import annotations

import sys
from functools import cache
from pathlib import Path

import numpy as np
from machine import machine_line

from wheel_rail_adhesion.bag.truth import Truth, limit_errors, score_limits
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimate,
    AdhesionEstimator,
    EstimatorConfig,
)
from wheel_rail_adhesion.estimation.samples import Sample
from wheel_rail_adhesion.sim.scenarios import get_scenario
from wheel_rail_adhesion.sim.simulate import recording_samples
from wheel_rail_adhesion.sim.simulator import simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
import claims  # the README's figures (test/claims.py)


@cache
def simulated(name: str) -> tuple[tuple[Sample, ...], Truth]:
    """The samples and the truth of scenario ``name`` at its own seed."""
    config = get_scenario(name).config
    result = simulate(config)
    t = result.truth
    truth = Truth(t["t"], t["s"], t["mu"], t["mu_max"], t["s_opt"], dict(t))
    return tuple(recording_samples(result, axle=config.rig.axles[0])), truth


def figure_of(name: str, figure: claims.ScenarioFigure) -> float:
    """The figure's value [-] on scenario ``name``."""
    samples, truth = simulated(name)
    config = get_scenario(name).config
    settings = EstimatorConfig().to_params() | {"slip_area_ratio": figure.slip_area_ratio}
    estimator = AdhesionEstimator(config.rig, EstimatorConfig.from_params(settings))
    outputs = [o for s in samples for o in estimator.add(s)] + list(estimator.flush())
    estimates = [o for o in outputs if isinstance(o, AdhesionEstimate)]
    if figure.figure == "median_error_excited":
        return score_limits(estimates, truth).median_error_excited
    error, _ = limit_errors(estimates, truth)
    return float(np.max(error[len(error) // 2 :]))


def main() -> int:
    print(machine_line())
    print(f"{'scenario':30s} {'slip_area_ratio':>15s} {'figure':24s} {'measured':>9s}  bounds")
    failed = False
    for figure in claims.SCENARIO_FIGURES:
        low, high = figure.bounds()
        for name in figure.scenarios:
            value = figure_of(name, figure)
            ok = low <= value <= high
            failed |= not ok
            print(
                f"{name:30s} {figure.slip_area_ratio:15g} {figure.figure:24s} {value:9.2%}  "
                f"[{low:.2%}, {high:.2%}] (README {figure.low:.2%}-{figure.high:.2%}) "
                f"{'ok' if ok else 'MISSED'}",
                flush=True,
            )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
