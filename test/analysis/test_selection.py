"""Forward selection: a round scored on worker processes is the serial round; and the
acceptance of issue 13 (``loop_acceptance``, minutes) on simulated recordings whose rig.yaml
declares nothing: two effects at once, a late torque channel, a change of surface under slip
control; and with analyze's model.yaml the online limit within 2 % (median) and its +-2
sigma band holding the truth at least 90 % of the time on every case — with why the change
under slip control cannot meet the 2 %: a twin surface its readings cannot tell apart."""

from __future__ import annotations

import json
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import recording_samples, rig_of

from wheel_rail_adhesion.analysis.fit import measure
from wheel_rail_adhesion.analysis.report import run_analysis
from wheel_rail_adhesion.analysis.selection import analyze_samples
from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.bag.truth import load_truth
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimator,
    EstimatorConfig,
    make_contact,
)
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.sim.scenarios import get_scenario
from wheel_rail_adhesion.sim.simulate import simulate_to_bag
from wheel_rail_adhesion.sim.true_contact import POLACH_WET

acceptance = pytest.mark.loop_acceptance

WET_OPTIMAL_CREEPAGE = 0.042
"""s_opt [-] of Polach's (2005) wet set on the simulated rig at 160 km/h."""

CASES: dict[str, tuple[str, dict[str, Any]]] = {
    # cleaning and a worn wheel (1.2 mm on R = 0.46 m) together
    "two_effects": (
        "sweep_with_cleaning",
        {
            "duration": 20.0,
            "effects.creepage_offset.enabled": True,
            "effects.creepage_offset.radius_error": 0.0026,
        },
    ),
    # the brake-torque channel stamped 40 ms late
    "torque_lag": (
        "sweep_dry_120",
        {
            "duration": 20.0,
            "effects.sensor_delay.enabled": True,
            "effects.sensor_delay.channel": "brake_torque",
            "effects.sensor_delay.delay": 0.04,
        },
    ),
    # slip-controlled braking at s = 0.003 through a dry-to-wet change at 9 s
    "dry_to_wet": ("slip_control_dry_to_wet_160", {"creepage.knots": [[1.5, 0.0], [3.0, 0.003]]}),
}


def test_candidates_scored_on_worker_processes_are_scored_as_in_series() -> None:
    """The executor changes where a round's candidates are fitted, not the outcome: every
    round's scores equal, number for number and in order, those of the serial selection."""
    name = "rig_dry_to_wet_160kmh"
    samples, rig = recording_samples(name), rig_of(name)
    candidates = ["cleaning", "creepage_offset", "speed_dependence"]
    serial = analyze_samples(samples, rig, candidates=candidates)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(2, mp_context=context) as pool:
        parallel = analyze_samples(samples, rig, candidates=candidates, executor=pool)
    assert parallel.effects == serial.effects
    assert parallel.surface_changes == serial.surface_changes
    assert len(parallel.rounds) == len(serial.rounds) >= 1
    for ours, theirs in zip(parallel.rounds, serial.rounds, strict=True):
        assert list(ours) == list(theirs)
        for key in theirs:
            assert (ours[key].cv_rmse, ours[key].bic) == (theirs[key].cv_rmse, theirs[key].bic)
            assert ours[key].parameters == theirs[key].parameters


@pytest.fixture(scope="module")
def reports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    root = tmp_path_factory.mktemp("issue13")
    out = {}
    for i, (case, (scenario, overrides)) in enumerate(CASES.items()):
        bag = simulate_to_bag(scenario, root / f"rec_{i}", overrides=overrides)
        assert "effect" not in (bag / "rig.yaml").read_text()  # nothing declared
        run_analysis(bag, out_dir=root / f"an_{i}")
        out[case] = json.loads((root / f"an_{i}" / "report.json").read_text())
    return out


@acceptance
def test_two_effects_at_once_are_both_named(reports: dict[str, dict[str, Any]]) -> None:
    report = reports["two_effects"]
    names = [e["name"] for e in report["effects"]]
    assert sorted(names) == ["cleaning", "creepage_offset"]
    assert report["effect"] == names[0]
    for e in report["effects"]:
        assert set(e) == {"name", "parameters", "cv_rmse", "bic"}
        assert set(e["parameters"]) <= set(report["effect_parameters"])
    assert report["surface_changes"] == []


@acceptance
def test_a_torque_lag_is_found_relative_to_the_speed_channels(
    reports: dict[str, dict[str, Any]],
) -> None:
    report = reports["torque_lag"]
    assert [e["name"] for e in report["effects"]] == ["sensor_delay"]
    delays = report["delays"]
    assert delays["vehicle_speed_delay"] == 0.0  # pinned: only relative lags
    lag = delays["brake_torque_delay"] - 0.5 * (
        delays["wheel_speed_delay"] + delays["vehicle_speed_delay"]
    )
    assert abs(lag - 0.04) <= 0.005


@acceptance
def test_a_change_of_surface_is_a_segment_not_an_effect(
    reports: dict[str, dict[str, Any]],
) -> None:
    report = reports["dry_to_wet"]
    config = get_scenario("slip_control_dry_to_wet_160").config
    change = config.clock_start + config.supply.changes[0][0]
    assert report["effects"] == [] and report["effect"] == "none"
    assert len(report["surface_changes"]) == 1
    assert abs(report["surface_changes"][0] - change) <= 1.0


@acceptance
@pytest.mark.parametrize("case", list(CASES))
def test_model_yaml_brings_the_limit_within_2_percent(
    reports: dict[str, dict[str, Any]], case: str
) -> None:
    after = reports[case]["limit_after"]
    assert after["median_error"] <= 0.02
    assert after["coverage"] >= 0.90


TWIN_WET = {"mu0": 0.297, "A": 0.7758, "B": 0.7558, "k_A": 0.2962, "k_S": 0.1035}
"""A wet surface the dry-to-wet case's readings cannot tell from Polach's (2005) wet set:
on the rig's contact at 160 km/h its curve lies within 5e-5 of the wet set's up to
|s| = 0.023 (the largest creepage the slip controller lets the wheel reach after the
change), while its peak is 10 % higher (0.228 against 0.207): less falling friction
(A 0.78 against 0.4) and a steeper fall (B 0.76 against 0.2 s/m)."""


@acceptance
def test_the_readings_of_the_dry_to_wet_case_cannot_tell_its_wet_peak_to_2_percent(
    tmp_path: Path,
) -> None:
    """Why the dry-to-wet case under slip control misses the 2 % target: after the change
    the wheel shows the wet surface only up to |s| = 0.022, half its s_opt. The same test
    on a twin surface whose curve is the same there (:data:`TWIN_WET`) gives readings that
    differ by far less than their noise, while the true limits differ by 10 %: no estimate
    from those readings can be within 2 % of both (that takes limits within 4 %). The
    online estimator does what the readings allow: the same limit on both, to a fraction
    of the truths' difference."""
    scenario, overrides = CASES["dry_to_wet"]
    twin = {f"contaminated.parameters.{k}": v for k, v in TWIN_WET.items() if "k_" not in k}
    twin |= {"contaminated.k_A": TWIN_WET["k_A"], "contaminated.k_S": TWIN_WET["k_S"]}
    bags = [
        simulate_to_bag(scenario, tmp_path / name, overrides=overrides | extra)
        for name, extra in (("wet", {}), ("twin", twin))
    ]
    config = get_scenario(scenario).config
    change = config.clock_start + config.supply.changes[0][0]
    rig = RigParameters.from_file(bags[0] / "rig.yaml")
    truths = [load_truth(b / "truth.csv") for b in bags]
    curve = CreepCurve("polach_exponential", make_contact(rig, EstimatorConfig()))
    wet_set = dict(POLACH_WET.parameters) | {"k_A": POLACH_WET.k_A, "k_S": POLACH_WET.k_S}
    u = [_unbounded(curve, values) for values in (wet_set, TWIN_WET)]
    for truth, law in zip(truths, u, strict=True):  # the curves are the simulator's
        shown = (truth.t > change + 0.5) & (truth.creepage > 0.0)
        model = curve.adhesion_magnitude(law, truth.creepage[shown], truth.columns["V"][shown])
        assert np.allclose(model, truth.adhesion[shown], rtol=1e-3, atol=1e-5)
    for bag in bags:  # where the readings show the wet surface, the two curves are one
        readings = measure(open_recording(bag).samples(), rig)
        after = readings.t >= change
        s, speed = np.abs(readings.creepage[after]), readings.vehicle_speed[after]
        assert 0.02 < s.max() < 0.6 * WET_OPTIMAL_CREEPAGE  # the slide: half the wet s_opt
        apart = np.abs(np.subtract(*(curve.adhesion_magnitude(x, s, speed) for x in u)))
        assert apart.max() < 0.1 * np.sqrt(np.median(readings.adhesion_var[after]))
    limits = [float(np.median(t.adhesion_limit[t.t > change + 1.0])) for t in truths]
    assert limits[1] / limits[0] > 1.02 / 0.98  # no value within 2 % of both
    published = []
    for bag in bags:
        estimator = AdhesionEstimator(rig, EstimatorConfig())
        out = [o for sample in open_recording(bag).samples() for o in estimator.add(sample)]
        estimates = [o for o in out if isinstance(o, AdhesionEstimate) and o.stamp > change + 1.0]
        published.append(float(np.median([e.adhesion_limit for e in estimates])))
    assert abs(published[1] - published[0]) < 0.25 * (limits[1] - limits[0])


def _unbounded(curve: CreepCurve, values: dict[str, float]) -> np.ndarray:
    """The state vector u of ``curve`` for physical parameter ``values``."""
    return np.array([p.to_unbounded(values[p.name]) for p in curve.parameters])
